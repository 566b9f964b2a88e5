//! A list in a dump's model that is made while it is written: the model names the
//! element type (so the schema lists it), and the elements come from an iterator, one
//! at a time, so a dump of every pixel never holds every pixel's record.

use schemars::{JsonSchema, Schema, SchemaGenerator};
use serde::ser::{Error, Serialize, Serializer};
use std::borrow::Cow;
use std::cell::RefCell;

/// A list of `T` made on the fly. It can be written once.
pub struct Listing<'a, T>(RefCell<Option<Box<dyn Iterator<Item = T> + 'a>>>);

impl<'a, T> Listing<'a, T> {
    /// The list of the elements `it` yields.
    pub fn new(it: impl Iterator<Item = T> + 'a) -> Self {
        Listing(RefCell::new(Some(Box::new(it))))
    }
}

impl<T: Serialize> Serialize for Listing<'_, T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self.0.borrow_mut().take() {
            Some(it) => s.collect_seq(it),
            None => Err(S::Error::custom("a listing was written twice")),
        }
    }
}

impl<T: JsonSchema> JsonSchema for Listing<'_, T> {
    fn inline_schema() -> bool {
        true
    }

    fn schema_name() -> Cow<'static, str> {
        <Vec<T>>::schema_name()
    }

    fn json_schema(g: &mut SchemaGenerator) -> Schema {
        <Vec<T>>::json_schema(g)
    }
}
