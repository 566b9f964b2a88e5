//! JSON for the dumps: numbers rounded to a fixed number of significant digits, never
//! NaN or infinity, and a layout that keeps one record per line.

use crate::material::Rgb;
use glam::Vec3;
use serde_json::{Map, Value};
use std::fmt::Write;

/// Significant digits kept for every float in a dump.
pub const SIGNIFICANT_DIGITS: usize = 6;

/// A float rounded to [`SIGNIFICANT_DIGITS`] significant digits; NaN and infinities,
/// which a dump must never hold, become 0 (the renderer counts them elsewhere).
pub fn num(x: f64) -> Value {
    if !x.is_finite() {
        return Value::from(0);
    }
    let s = format!("{:.*e}", SIGNIFICANT_DIGITS - 1, x);
    let r: f64 = s.parse().unwrap_or(0.0);
    // Whole numbers print without a fraction, as integers do.
    if r == r.trunc() && r.abs() < 1e15 {
        Value::from(r as i64)
    } else {
        Value::from(r)
    }
}

/// A vector as a list of three rounded numbers.
pub fn vec3(v: Vec3) -> Value {
    Value::Array(v.to_array().iter().map(|&c| num(c as f64)).collect())
}

/// A colour as a list of three rounded numbers.
pub fn rgb(c: Rgb) -> Value {
    vec3(c)
}

/// A double-precision vector as a list of three rounded numbers.
pub fn dvec3(v: glam::DVec3) -> Value {
    Value::Array(v.to_array().iter().map(|&c| num(c)).collect())
}

/// An object from (key, value) pairs, in order.
pub fn obj<const N: usize>(pairs: [(&str, Value); N]) -> Value {
    let mut m = Map::new();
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

fn compact(v: &Value) -> String {
    serde_json::to_string(v).unwrap_or_default()
}

fn write_value(out: &mut String, v: &Value, indent: usize) {
    let pad = |n: usize| "  ".repeat(n);
    match v {
        Value::Array(a) if a.iter().all(is_scalar) => {
            let items: Vec<String> = a.iter().map(compact).collect();
            let _ = write!(out, "[{}]", items.join(", "));
        }
        Value::Array(a) => {
            out.push_str("[\n");
            for (i, x) in a.iter().enumerate() {
                out.push_str(&pad(indent + 1));
                let c = compact(x);
                if c.len() <= 240 {
                    out.push_str(&c);
                } else {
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
                let _ = write!(
                    out,
                    "{}{}: ",
                    pad(indent + 1),
                    compact(&Value::String(k.clone()))
                );
                write_value(out, x, indent + 1);
                out.push_str(if i + 1 < m.len() { ",\n" } else { "\n" });
            }
            out.push_str(&pad(indent));
            out.push('}');
        }
        _ => out.push_str(&compact(v)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounding_and_non_finite() {
        assert_eq!(num(1.0 / 3.0), Value::from(0.333333));
        assert_eq!(num(123456789.0), Value::from(123457000i64));
        assert_eq!(num(f64::NAN), Value::from(0));
        assert_eq!(num(2.0), Value::from(2));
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
