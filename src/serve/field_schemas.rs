//! The schemas of the server's answers that are keyed by the form's fields (a row of
//! the one table of settings each): every field is a listed property, so the schema is
//! closed like every other, and it follows the table when a field is added.

use schemars::{json_schema, Schema, SchemaGenerator};
use serde_json::{Map, Value};

/// Every form field's id, in the form's order.
fn every_field() -> Vec<String> {
    super::form::fields().map(|s| s.id()).collect()
}

/// An object with one property per id of `ids`, each of schema `value`; every one
/// required when `required`.
fn by_field(description: &str, value: Value, ids: Vec<String>, required: bool) -> Schema {
    let props: Map<String, Value> = ids.iter().map(|id| (id.clone(), value.clone())).collect();
    let required: Vec<String> = if required { ids } else { Vec::new() };
    json_schema!({
        "description": description,
        "type": "object",
        "properties": props,
        "required": required,
        "additionalProperties": false
    })
}

/// A run's settings as the form shows them (`RunSettings`): counts as numbers,
/// switches as booleans, the rest as typed; null where the method reads no such
/// setting.
pub fn run_settings(_: &mut SchemaGenerator) -> Schema {
    let value = serde_json::json!({"type": ["number", "boolean", "string", "null"]});
    by_field("Each form field's value", value, every_field(), true)
}

/// The settings of a run in progress, or null.
pub fn running(g: &mut SchemaGenerator) -> Schema {
    let mut s = run_settings(g);
    s.insert("type".into(), serde_json::json!(["object", "null"]));
    s
}

/// Each field's label.
pub fn labels(_: &mut SchemaGenerator) -> Schema {
    let value = serde_json::json!({"type": "string"});
    by_field("Each field's label", value, every_field(), true)
}

/// The choices of the fields that take one of a few names, and of the search's `order`.
pub fn choices(_: &mut SchemaGenerator) -> Schema {
    let value = serde_json::json!({"type": "array", "items": {"type": "string"}});
    let ids = super::form::fields()
        .filter(|s| s.choices().is_some())
        .map(|s| s.id())
        .chain(std::iter::once("order".to_string()))
        .collect();
    by_field(
        "The names each field of a few names may take",
        value,
        ids,
        true,
    )
}
