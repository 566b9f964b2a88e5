//! A name that may be absent, written `"none"` when it is: trace's lobe at a hit that
//! followed no specular lobe. The JSON keeps one string field, the model an `Option`.

use schemars::{json_schema, JsonSchema, Schema, SchemaGenerator};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::borrow::Cow;

/// The word that stands for no value.
pub const NONE: &str = "none";

/// `Some(T)` as `T` serializes (a name), `None` as `"none"`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct OrNone<T>(pub Option<T>);

impl<T: Serialize> Serialize for OrNone<T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match &self.0 {
            Some(t) => t.serialize(s),
            None => s.serialize_str(NONE),
        }
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for OrNone<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let v = serde_json::Value::deserialize(d)?;
        if v == NONE {
            return Ok(OrNone(None));
        }
        T::deserialize(v)
            .map(|t| OrNone(Some(t)))
            .map_err(serde::de::Error::custom)
    }
}

impl<T: JsonSchema> JsonSchema for OrNone<T> {
    fn schema_name() -> Cow<'static, str> {
        format!("{}OrNone", T::schema_name()).into()
    }

    fn json_schema(g: &mut SchemaGenerator) -> Schema {
        let some = g.subschema_for::<T>();
        json_schema!({
            "description": "A name, or \"none\" where there is none",
            "anyOf": [some, {"type": "string", "const": NONE}]
        })
    }
}
