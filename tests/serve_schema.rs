//! The server tests' requests, each JSON answer validated against its schema in
//! docs/schema/ by its route and status: every /api answer the tests fetch is checked.

use crate::http::Answer;

/// The schema (docs/schema/) of the API's answer `a` to `method` `path`, by its route
/// and status; `None` for an answer that is not JSON.
fn answer_schema(method: &str, path: &str, a: &Answer) -> Option<&'static str> {
    let json = a
        .header("content-type")
        .is_some_and(|t| t.starts_with("application/json"));
    if !json {
        return None;
    }
    let route = path.split('?').next().unwrap_or(path);
    // A refused settings form lists its fields' messages; every other refusal is one.
    let fields = a.json().get("errors").is_some();
    Some(match (method, route, a.status) {
        ("POST", "/api/render", 202) => "api-render-started.schema.json",
        ("POST", "/api/render", 422) if fields => "api-render-refused.schema.json",
        (_, _, 400..) => "api-error.schema.json",
        (_, "/api/info", _) => "api-info.schema.json",
        (_, "/api/status", _) => "api-status.schema.json",
        (_, "/api/explain", _) => "explain.schema.json",
        (_, "/api/trace", _) => "trace.schema.json",
        (_, "/api/query", _) => "query.schema.json",
        (_, "/api/overlay.json" | "/api/step.json", _) => "figure.schema.json",
        (_, "/api/gather.json" | "/api/path.json", _) => "api-legend.schema.json",
        (_, "/api/photon-at", _) => "api-photon-at.schema.json",
        _ => panic!("{method} {path}: a JSON answer no schema describes"),
    })
}

/// Validates a JSON answer of the API against its schema.
fn validated(method: &str, path: &str, a: Answer) -> Answer {
    if let Some(file) = answer_schema(method, path, &a) {
        crate::schema::assert_valid_text(file, &a.text());
    }
    a
}

/// GET, its JSON answer validated against its schema.
pub fn get(addr: &str, path: &str) -> Answer {
    validated("GET", path, crate::http::get(addr, path))
}

/// POST as the page does, the JSON answer validated against its schema.
pub fn post_json(addr: &str, path: &str, body: &serde_json::Value) -> Answer {
    validated("POST", path, crate::http::post_json(addr, path, body))
}

/// Any request, its JSON answer validated against its schema.
pub fn raw(
    addr: &str,
    method: &str,
    path: &str,
    host: Option<&str>,
    headers: &[(&str, &str)],
    body: &[u8],
) -> Answer {
    let a = crate::http::raw(addr, method, path, host, headers, body);
    validated(method, path, a)
}
