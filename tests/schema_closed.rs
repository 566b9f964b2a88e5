//! The closed schemas (issue 27 part 5, schema_version 3): no object schema in
//! docs/schema/ admits a key its model does not write, every name of a closed set is an
//! `enum`, and the answers the commands make on the Cornell box still validate, while
//! the same answers with one key more do not.

use crate::common::{cli, repo};
use crate::schema::{assert_valid, schema};
use serde_json::Value;

/// The maps whose keys are not the model's to list, with why: a refused render names
/// each field as the request gave it, a field no form has included.
const OPEN_MAPS: &[&str] = &["api-render-refused.schema.json/properties/errors"];

/// Where each object schema of `v` that is not closed sits (JSON pointer), under `at`.
fn open_objects(v: &Value, at: &str, out: &mut Vec<String>) {
    match v {
        Value::Object(m) => {
            let typed = match m.get("type") {
                Some(Value::String(t)) => t == "object",
                Some(Value::Array(ts)) => ts.iter().any(|t| t == "object"),
                _ => false,
            };
            if (typed || m.contains_key("properties"))
                && m.get("additionalProperties") != Some(&Value::Bool(false))
                && !OPEN_MAPS.contains(&at)
            {
                out.push(at.to_string());
            }
            for (k, x) in m {
                open_objects(x, &format!("{at}/{k}"), out);
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                open_objects(x, &format!("{at}/{i}"), out);
            }
        }
        _ => {}
    }
}

/// Where a `oneOf` of nothing but string constants sits: a set of names schemars
/// wrote that the generator should have made one `enum`.
fn const_lists(v: &Value, at: &str, out: &mut Vec<String>) {
    match v {
        Value::Object(m) => {
            if let Some(Value::Array(b)) = m.get("oneOf") {
                if b.iter()
                    .all(|x| x.get("const").is_some_and(Value::is_string))
                {
                    out.push(at.to_string());
                }
            }
            for (k, x) in m {
                const_lists(x, &format!("{at}/{k}"), out);
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                const_lists(x, &format!("{at}/{i}"), out);
            }
        }
        _ => {}
    }
}

#[test]
fn every_object_schema_is_closed() {
    let (mut files, mut open, mut lists) = (0, Vec::new(), Vec::new());
    for e in std::fs::read_dir(repo().join("docs/schema")).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        let s = schema(&name);
        open_objects(&s, &name, &mut open);
        const_lists(&s, &name, &mut lists);
        files += 1;
    }
    assert_eq!(files, 30, "docs/schema/ holds {files} schemas");
    assert!(open.is_empty(), "open object schemas: {}", open.join(", "));
    assert!(
        lists.is_empty(),
        "oneOf of constants, not enums: {}",
        lists.join(", ")
    );
}

/// The JSON a command prints, asserting that it succeeds.
fn json_of(args: &[&str]) -> Value {
    let out = cli().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// `v` with a key no model writes added to the object at `pointer`.
fn with_stray_key(v: &Value, pointer: &str) -> Value {
    let mut v = v.clone();
    let at = v
        .pointer_mut(pointer)
        .unwrap_or_else(|| panic!("no {pointer}"));
    at.as_object_mut()
        .unwrap_or_else(|| panic!("{pointer} is no object"))
        .insert("stray".into(), Value::from(1));
    v
}

/// Asserts that `v` fails docs/schema/`file` once a stray key is added at `pointer`.
fn refuses_stray_key(file: &str, v: &Value, pointer: &str) {
    let s = schema(file);
    let validator = jsonschema::validator_for(&s).unwrap();
    assert!(
        !validator.is_valid(&with_stray_key(v, pointer)),
        "{file} admits a stray key at {pointer}"
    );
}

#[test]
fn real_answers_validate_and_a_stray_key_does_not() {
    let scene = repo().join("scenes/cornell.json");
    let scene = scene.to_str().unwrap();
    let small = [
        "-q",
        "--json",
        "--width",
        "32",
        "--height",
        "24",
        "--photons",
        "2000",
        "--caustic-photons",
        "2000",
    ];
    let with = |cmd: &str, what: &[&str]| {
        let mut args = vec![cmd, scene];
        args.extend(what);
        args.extend(small);
        json_of(&args)
    };
    // explain with final gathering: its gather, its rays' outcomes and origins.
    let explain = with("explain", &["--pixel", "16,12"]);
    assert_valid("explain.schema.json", &explain);
    refuses_stray_key("explain.schema.json", &explain, "");
    refuses_stray_key("explain.schema.json", &explain, "/events/0");
    refuses_stray_key("explain.schema.json", &explain, "/settings/render");
    // query in both orders: steps of every kind, a flattened enum.
    for order in ["renderer", "book"] {
        let query = with("query", &["--pixel", "16,12", "--order", order]);
        assert_valid("query.schema.json", &query);
        assert_eq!(query["order"], order);
        assert!(["global", "caustic"].contains(&query["map"].as_str().unwrap()));
        assert!(["n", "radius"].contains(&query["bound"].as_str().unwrap()));
        refuses_stray_key("query.schema.json", &query, "");
        refuses_stray_key("query.schema.json", &query, "/steps/0");
        refuses_stray_key("query.schema.json", &query, "/counts");
    }
    // trace: a life's steps, roulette's decision and lobe.
    let trace = with("trace", &["--photon", "3"]);
    assert_valid("trace.schema.json", &trace);
    assert_eq!(trace["map"], "global");
    refuses_stray_key("trace.schema.json", &trace, "");
    refuses_stray_key("trace.schema.json", &trace, "/events/0");
    // A value outside a closed set is refused too.
    let mut bad = trace.clone();
    bad["map"] = Value::from("both");
    let s = schema("trace.schema.json");
    assert!(!jsonschema::validator_for(&s).unwrap().is_valid(&bad));
}
