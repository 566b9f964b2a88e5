//! The schemas of the server's answers that are keyed by the form's fields (a row of
//! the one table of settings each): every field is a listed property, so the schema is
//! closed like every other, and it follows the table when a field is added.

use schemars::{json_schema, Schema, SchemaGenerator};
use serde_json::{Map, Value};

/// An object with one property per form field, each of schema `value` (and `extra`
/// keys beside them); every field required when `required`.
fn by_field(description: &str, value: Value, extra: &[&str], required: bool) -> Schema {
    let ids: Vec<String> = super::form::fields()
        .map(|s| s.id())
        .chain(extra.iter().map(|e| e.to_string()))
        .collect();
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
    by_field("Each form field's value", value, &[], true)
}

/// The settings of a run in progress, or null.
pub fn running(g: &mut SchemaGenerator) -> Schema {
    let mut s = run_settings(g);
    s.insert("type".into(), serde_json::json!(["object", "null"]));
    s
}

/// Each field's label.
pub fn labels(_: &mut SchemaGenerator) -> Schema {
    by_field(
        "Each field's label",
        serde_json::json!({"type": "string"}),
        &[],
        true,
    )
}

/// The choices of the fields that take one of a few names, and of the search's `order`.
pub fn choices(_: &mut SchemaGenerator) -> Schema {
    let value = serde_json::json!({"type": "array", "items": {"type": "string"}});
    by_field(
        "The names each field of a few names may take",
        value,
        &["order"],
        false,
    )
}
