//! The settings echo of manifests and `--json` answers, typed: its JSON is
//! [`super::echo`]'s, and its JSON Schema is made from the one table of settings, so a
//! key the table lacks or a value of the wrong type or range fails validation.

use super::{section, Default, Kind, SECTIONS};
use schemars::{json_schema, JsonSchema, Schema, SchemaGenerator};
use serde::Serialize;
use serde_json::{Map, Value};
use std::borrow::Cow;

/// Every setting of a run by the scene file's sections and keys (`super::echo`).
#[derive(Clone, Debug, PartialEq, Serialize, serde::Deserialize)]
#[serde(transparent)]
pub struct SettingsEcho(pub Value);

impl SettingsEcho {
    /// The echo of `s`.
    pub fn of(s: &crate::settings::Settings) -> Self {
        SettingsEcho(super::echo(s))
    }
}

/// The schema of one setting's value, from its kind and range.
fn value_schema(kind: Kind) -> Value {
    match kind {
        Kind::Count { min, max, .. } => {
            serde_json::json!({ "type": "integer", "minimum": min, "maximum": max })
        }
        Kind::Positive { max: None } => {
            serde_json::json!({ "type": "number", "exclusiveMinimum": 0 })
        }
        Kind::Positive { max: Some(m) } => {
            let m: f64 = m.to_string().parse().unwrap_or(f64::from(m));
            serde_json::json!({ "type": "number", "exclusiveMinimum": 0, "maximum": m })
        }
        Kind::OpenUnit => {
            serde_json::json!({ "type": "number", "exclusiveMinimum": 0, "exclusiveMaximum": 1 })
        }
        Kind::Flag => serde_json::json!({ "type": "boolean" }),
        Kind::Choice { names, .. } => {
            let names: Vec<&str> = names().into_iter().map(|(n, _)| n).collect();
            serde_json::json!({ "type": "string", "enum": names })
        }
    }
}

/// The schema of one section: each key of the table's rows in it, required unless the
/// renderer may choose its value (then the echo leaves it out).
fn section_schema(name: &str) -> Value {
    let mut props = Map::new();
    let mut required = Vec::new();
    for spec in section(name) {
        let mut v = value_schema(spec.kind);
        v["description"] = Value::from(format!("--{}", spec.flag));
        props.insert(spec.key.to_string(), v);
        if !matches!(spec.default, Default::Chosen) {
            required.push(spec.key);
        }
    }
    serde_json::json!({
        "type": "object",
        "properties": props,
        "required": required,
        "additionalProperties": false
    })
}

impl JsonSchema for SettingsEcho {
    fn schema_name() -> Cow<'static, str> {
        "SettingsEcho".into()
    }

    fn json_schema(_: &mut SchemaGenerator) -> Schema {
        let props: Map<String, Value> = SECTIONS
            .iter()
            .map(|s| (s.to_string(), section_schema(s)))
            .collect();
        json_schema!({
            "description": "Every setting after the command line's overrides, by the scene file's sections and keys (the one table of settings)",
            "type": "object",
            "properties": props,
            "required": SECTIONS,
            "additionalProperties": false
        })
    }
}
