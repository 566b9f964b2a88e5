//! JSON for the dumps: numbers rounded to a fixed number of significant digits, never
//! NaN or infinity, and a layout that keeps one record per line.

mod layout;
mod listing;

pub use layout::write_model;
pub use listing::Listing;

use crate::material::Rgb;
use glam::Vec3;
use serde_json::{Map, Value};
use std::fmt::Write;

/// Significant digits kept for every float in a dump.
pub const SIGNIFICANT_DIGITS: usize = 6;

/// A float rounded to [`SIGNIFICANT_DIGITS`] significant digits. NaN and infinities,
/// which JSON numbers cannot hold, become the strings `"NaN"`, `"inf"` and `"-inf"`,
/// so that a reader can tell them from zero (docs/dumps.md).
///
/// The rounding scales by an exact power of ten, rounds half away from zero and scales
/// back with one correctly rounded operation, so it is the same on every machine.
pub fn num(x: f64) -> Value {
    if x.is_nan() {
        return Value::from("NaN");
    }
    if x.is_infinite() {
        return Value::from(if x > 0.0 { "inf" } else { "-inf" });
    }
    let r = round_sig(x);
    // Whole numbers print without a fraction, as integers do.
    if r == r.trunc() && r.abs() < 1e15 {
        Value::from(r as i64)
    } else {
        Value::from(r)
    }
}

fn round_sig(x: f64) -> f64 {
    if x == 0.0 {
        return 0.0;
    }
    let digits = SIGNIFICANT_DIGITS as i32;
    let mut e = x.abs().log10().floor() as i32;
    for _ in 0..2 {
        let k = digits - 1 - e;
        if !(-22..=22).contains(&k) {
            // Far outside a dump's magnitudes: let the decimal formatter round.
            return format!("{:.*e}", SIGNIFICANT_DIGITS - 1, x)
                .parse()
                .unwrap_or(0.0);
        }
        let p = 10f64.powi(k.abs());
        let m = if k >= 0 {
            (x * p).round()
        } else {
            (x / p).round()
        };
        if m.abs() >= 10f64.powi(digits) {
            // log10 put x just below a power of ten that it reaches: one digit fewer.
            e += 1;
            continue;
        }
        return if k >= 0 { m / p } else { m * p };
    }
    x
}

/// A vector as a list of three rounded numbers.
pub fn vec3(v: Vec3) -> Value {
    Value::Array(v.to_array().iter().map(|&c| num(c as f64)).collect())
}

/// A colour as a list of three rounded numbers.
pub fn rgb(c: Rgb) -> Value {
    vec3(c)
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
