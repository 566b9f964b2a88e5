//! What the generated schemas are made into before they are published: every object
//! schema closed (`additionalProperties: false`) and every set of names an `enum`.
//!
//! schemars writes an enum of unit variants with doc comments as a `oneOf` of string
//! `const`s; [`closed`] makes it one `enum` (the variants' docs join its description).
//! A struct that flattens an enum is an object whose properties sit beside a `oneOf`
//! (or `anyOf`, `allOf`) of the variants' objects: closing either part alone would
//! refuse the other's properties, so each branch gets the outer properties too and the
//! outer object lists every branch's property names (as `true`: the branch checks the
//! value), and then both are closed. A newtype variant of an internally tagged enum is
//! its tag's property beside a `$ref` to the inner struct: the struct's properties are
//! copied in beside the tag first, since a closed struct would refuse the tag.

use serde_json::{Map, Value};

/// The keywords whose branches an object's instance must also satisfy.
const COMPOSITIONS: [&str; 3] = ["oneOf", "anyOf", "allOf"];

/// `schema` with every object schema closed and every `oneOf` of string constants an
/// `enum`.
pub fn closed(mut schema: Value) -> Value {
    if let Some(defs) = schema.get("$defs").cloned() {
        inline_beside_properties(&mut schema, &defs);
    }
    close(&mut schema);
    schema
}

/// Every `$ref` that sits beside `properties` (a tag beside the struct it tags)
/// replaced by the referenced struct's properties and required keys, in `v` and below.
fn inline_beside_properties(v: &mut Value, defs: &Value) {
    match v {
        Value::Array(a) => a.iter_mut().for_each(|x| inline_beside_properties(x, defs)),
        Value::Object(m) => {
            m.values_mut()
                .for_each(|x| inline_beside_properties(x, defs));
            inline_ref(m, defs);
        }
        _ => {}
    }
}

/// `m`'s `$ref` inlined when `m` has properties of its own and the target is a plain
/// object schema (properties, no compositions).
fn inline_ref(m: &mut Map<String, Value>, defs: &Value) {
    if !m.contains_key("properties") {
        return;
    }
    let Some(name) = m
        .get("$ref")
        .and_then(Value::as_str)
        .and_then(|r| r.strip_prefix("#/$defs/"))
    else {
        return;
    };
    let Some(target) = defs.get(name).and_then(Value::as_object) else {
        return;
    };
    if COMPOSITIONS.iter().any(|k| target.contains_key(*k)) {
        return;
    }
    let Some(Value::Object(their)) = target.get("properties") else {
        return;
    };
    if let Some(Value::Object(props)) = m.get_mut("properties") {
        for (k, s) in their {
            props.entry(k.clone()).or_insert_with(|| s.clone());
        }
    }
    if let Some(Value::Array(their)) = target.get("required") {
        let required = m
            .entry("required")
            .or_insert_with(|| Value::Array(Vec::new()));
        if let Value::Array(required) = required {
            for k in their {
                if !required.contains(k) {
                    required.push(k.clone());
                }
            }
        }
    }
    m.shift_remove("$ref");
}

/// Closes `v` and everything below it, the parts first.
fn close(v: &mut Value) {
    match v {
        Value::Array(a) => a.iter_mut().for_each(close),
        Value::Object(m) => {
            m.values_mut().for_each(close);
            names_as_enum(m);
            if is_object(m) {
                close_object(m);
            }
        }
        _ => {}
    }
}

/// Whether `m` describes objects with listed properties (a map, whose
/// `additionalProperties` is a schema for every value, is left as it is).
fn is_object(m: &Map<String, Value>) -> bool {
    let typed = match m.get("type") {
        Some(Value::String(t)) => t == "object",
        Some(Value::Array(ts)) => ts.iter().any(|t| t == "object"),
        _ => false,
    };
    let map = matches!(m.get("additionalProperties"), Some(Value::Object(_)));
    (typed || m.contains_key("properties")) && !map
}

/// A string constant's value, when `v` is `{"type": "string", "const": …}` (and a
/// description at most).
fn string_const(v: &Value) -> Option<(&str, Option<&str>)> {
    let m = v.as_object()?;
    let only = m
        .keys()
        .all(|k| matches!(k.as_str(), "type" | "const" | "description"));
    if !only || m.get("type")? != "string" {
        return None;
    }
    let value = m.get("const")?.as_str()?;
    Some((value, m.get("description").and_then(Value::as_str)))
}

/// A `oneOf` of string constants made one `enum`; each documented value's sentence is
/// added to the description, one line each.
fn names_as_enum(m: &mut Map<String, Value>) {
    let Some(Value::Array(branches)) = m.get("oneOf") else {
        return;
    };
    let Some(values) = branches
        .iter()
        .map(string_const)
        .collect::<Option<Vec<_>>>()
    else {
        return;
    };
    let mut description = m
        .get("description")
        .and_then(Value::as_str)
        .unwrap_or_default()
        .to_string();
    for (value, doc) in &values {
        if let Some(doc) = doc {
            description.push_str(&format!("\n- `{value}`: {doc}"));
        }
    }
    let names: Vec<Value> = values.iter().map(|(v, _)| Value::from(*v)).collect();
    m.shift_remove("oneOf");
    if !description.is_empty() {
        m.insert("description".into(), description.into());
    }
    m.insert("type".into(), "string".into());
    m.insert("enum".into(), names.into());
}

/// Closes the object schema `m`, and the object branches of its compositions.
fn close_object(m: &mut Map<String, Value>) {
    let own = m
        .get("properties")
        .and_then(Value::as_object)
        .cloned()
        .unwrap_or_default();
    let mut branch_names = Vec::new();
    for key in COMPOSITIONS {
        let Some(Value::Array(branches)) = m.get_mut(key) else {
            continue;
        };
        for b in branches.iter_mut().filter_map(Value::as_object_mut) {
            if !b.contains_key("properties") {
                continue;
            }
            let props = b
                .entry("properties")
                .or_insert_with(|| Value::Object(Map::new()));
            if let Value::Object(props) = props {
                branch_names.extend(props.keys().cloned());
                for (k, s) in &own {
                    props.entry(k.clone()).or_insert_with(|| s.clone());
                }
            }
            b.insert("additionalProperties".into(), Value::Bool(false));
        }
    }
    if !branch_names.is_empty() {
        let props = m
            .entry("properties")
            .or_insert_with(|| Value::Object(Map::new()));
        if let Value::Object(props) = props {
            for k in branch_names {
                props.entry(k).or_insert(Value::Bool(true));
            }
        }
    }
    if !matches!(m.get("additionalProperties"), Some(Value::Object(_))) {
        m.insert("additionalProperties".into(), Value::Bool(false));
    }
}

#[cfg(test)]
mod tests {
    use super::closed;
    use serde_json::json;

    #[test]
    fn a_flattened_enum_is_closed_in_both_parts() {
        let s = closed(json!({
            "type": "object",
            "properties": {"text": {"type": "string"}},
            "oneOf": [
                {"type": "object", "properties": {"step": {"const": "visit"}, "node": {"type": "integer"}}},
                {"type": "object", "properties": {"step": {"const": "scan"}}}
            ]
        }));
        assert_eq!(s["additionalProperties"], false);
        assert_eq!(s["properties"]["node"], true);
        assert_eq!(s["oneOf"][0]["additionalProperties"], false);
        assert_eq!(s["oneOf"][1]["properties"]["text"]["type"], "string");
        let v = jsonschema::validator_for(&s).unwrap();
        assert!(v.is_valid(&json!({"text": "a", "step": "visit", "node": 1})));
        assert!(v.is_valid(&json!({"text": "a", "step": "scan"})));
        assert!(!v.is_valid(&json!({"text": "a", "step": "scan", "node": 1})));
        assert!(!v.is_valid(&json!({"text": "a", "step": "scan", "other": 1})));
    }

    #[test]
    fn a_tagged_newtype_variant_takes_its_structs_properties() {
        let s = closed(json!({
            "$defs": {"View": {"type": "object", "properties": {"n": {"type": "integer"}}, "required": ["n"]}},
            "oneOf": [{"type": "object", "properties": {"event": {"const": "gather"}}, "$ref": "#/$defs/View"}]
        }));
        assert!(s["oneOf"][0].get("$ref").is_none());
        assert_eq!(s["oneOf"][0]["required"], json!(["n"]));
        let v = jsonschema::validator_for(&s).unwrap();
        assert!(v.is_valid(&json!({"event": "gather", "n": 1})));
        assert!(!v.is_valid(&json!({"event": "gather"})));
        assert!(!v.is_valid(&json!({"event": "gather", "n": 1, "m": 2})));
    }

    #[test]
    fn string_constants_become_one_enum() {
        let s = closed(json!({
            "description": "Which map.",
            "oneOf": [
                {"description": "All.", "type": "string", "const": "global"},
                {"type": "string", "const": "caustic"}
            ]
        }));
        assert_eq!(s["type"], "string");
        assert_eq!(s["enum"], json!(["global", "caustic"]));
        assert_eq!(s["description"], "Which map.\n- `global`: All.");
        assert!(s.get("oneOf").is_none());
    }
}
