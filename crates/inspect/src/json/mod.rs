//! JSON for the dumps: numbers rounded to a fixed number of significant digits, never
//! NaN or infinity, and a layout that keeps one record per line.

mod layout;
mod listing;

pub use layout::write_model;
pub use listing::Listing;
// The rounding of every number the debugger writes lives with the figure kit, whose
// descriptions print numbers the same way.
pub use photonscope_figure::number::{num, SIGNIFICANT_DIGITS};

use serde_json::Value;
use std::fmt::Write;

/// An object from (key, value) pairs, in order (for tests of the JSON layout).
#[cfg(test)]
pub(crate) fn obj<const N: usize>(pairs: [(&str, Value); N]) -> Value {
    let mut m = serde_json::Map::new();
    for (k, v) in pairs {
        m.insert(k.to_string(), v);
    }
    Value::Object(m)
}

fn is_scalar(v: &Value) -> bool {
    !matches!(v, Value::Array(_) | Value::Object(_))
}

/// Serialises `v` with two-space indentation, lists of scalars on one line, and each
/// element of a list of records on a line of its own.
pub fn to_text(v: &Value) -> String {
    let mut out = String::new();
    write_value(&mut out, v, 0);
    out.push('\n');
    out
}

/// Appends `v` in serde_json's compact form, without going through a `String` per value.
fn write_compact(out: &mut String, v: &Value) {
    match v {
        Value::Null => out.push_str("null"),
        Value::Bool(b) => out.push_str(if *b { "true" } else { "false" }),
        Value::Number(n) => {
            let _ = write!(out, "{n}");
        }
        Value::String(s) => out.push_str(&serde_json::to_string(s).unwrap_or_default()),
        Value::Array(a) => {
            out.push('[');
            for (i, x) in a.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                write_compact(out, x);
            }
            out.push(']');
        }
        Value::Object(m) => {
            out.push('{');
            for (i, (k, x)) in m.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                out.push_str(&serde_json::to_string(k).unwrap_or_default());
                out.push(':');
                write_compact(out, x);
            }
            out.push('}');
        }
    }
}

fn write_value(out: &mut String, v: &Value, indent: usize) {
    let pad = |n: usize| "  ".repeat(n);
    match v {
        Value::Array(a) if a.iter().all(is_scalar) => {
            out.push('[');
            for (i, x) in a.iter().enumerate() {
                if i > 0 {
                    out.push_str(", ");
                }
                write_compact(out, x);
            }
            out.push(']');
        }
        Value::Array(a) => {
            out.push_str("[\n");
            for (i, x) in a.iter().enumerate() {
                out.push_str(&pad(indent + 1));
                let start = out.len();
                write_compact(out, x);
                if out.len() - start > 240 {
                    out.truncate(start);
                    write_value(out, x, indent + 1);
                }
                out.push_str(if i + 1 < a.len() { ",\n" } else { "\n" });
            }
            out.push_str(&pad(indent));
            out.push(']');
        }
        Value::Object(m) if m.is_empty() => out.push_str("{}"),
        Value::Object(m) => {
            out.push_str("{\n");
            for (i, (k, x)) in m.iter().enumerate() {
                out.push_str(&pad(indent + 1));
                out.push_str(&serde_json::to_string(k).unwrap_or_default());
                out.push_str(": ");
                write_value(out, x, indent + 1);
                out.push_str(if i + 1 < m.len() { ",\n" } else { "\n" });
            }
            out.push_str(&pad(indent));
            out.push('}');
        }
        _ => write_compact(out, v),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_and_non_finite() {
        assert_eq!(num(1.0 / 3.0), Value::from(0.333333));
        assert_eq!(num(123456789.0), Value::from(123457000i64));
        assert_eq!(num(f64::NAN), Value::from("NaN"));
        assert_eq!(num(f64::NEG_INFINITY), Value::from("-inf"));
        assert_eq!(num(2.0), Value::from(2));
        assert_eq!(num(0.1234565e-3), Value::from(0.000123457));
        assert_eq!(num(-999999.7), Value::from(-1000000));
        assert_eq!(num(548.8), Value::from(548.8));
        let t = to_text(&obj([
            ("a", Value::from(vec![1, 2])),
            ("b", Value::Array(vec![obj([("x", num(0.5))])])),
        ]));
        assert_eq!(
            t,
            "{\n  \"a\": [1, 2],\n  \"b\": [\n    {\"x\":0.5}\n  ]\n}\n"
        );
    }
}
