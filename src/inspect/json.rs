//! JSON for the dumps: numbers rounded to a fixed number of significant digits, never
//! NaN or infinity, and a layout that keeps one record per line.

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

/// Adds `"glossy": {exponent, cos_alpha, pdf, weight}` to event object `v` when the
/// lobe was glossy (events of the delta lobes keep their layout).
pub fn with_glossy(mut v: Value, g: Option<crate::material::GlossySample>) -> Value {
    if let (Some(g), Value::Object(m)) = (g, &mut v) {
        m.insert(
            "glossy".to_string(),
            obj([
                ("exponent", num(g.exponent as f64)),
                ("cos_alpha", num(g.cos_alpha as f64)),
                ("pdf", num(g.pdf as f64)),
                ("weight", num(g.weight as f64)),
            ]),
        );
    }
    v
}

/// `v` with a `"shading_normal"` after its `"normal"` when a hit has one of its own (a
/// smooth mesh triangle); flat surfaces show only `"normal"`, the geometric one.
pub fn with_shading_normal(mut v: Value, ns: Option<glam::Vec3>) -> Value {
    if let (Some(ns), Value::Object(m)) = (ns, &mut v) {
        m.insert("shading_normal".to_string(), vec3(ns));
    }
    v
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

/// A JSON document whose long lists are made one element at a time while it is
/// written, so that a dump of a million pixels never holds a million `Value`s.
/// [`write_doc`] lays it out exactly as [`to_text`] lays out the equivalent `Value`.
pub enum Doc<'a> {
    /// A value held whole (small).
    Value(Value),
    /// An object whose fields are documents.
    Object(Vec<(String, Doc<'a>)>),
    /// A list of scalars, made on the fly (written on one line).
    Scalars(Box<dyn Iterator<Item = Value> + 'a>),
    /// A list of records or vectors, made on the fly (one element per line).
    Records(Box<dyn Iterator<Item = Value> + 'a>),
}

impl<'a> Doc<'a> {
    /// An object from (key, document) pairs, in order.
    pub fn object(pairs: impl IntoIterator<Item = (&'a str, Doc<'a>)>) -> Self {
        Doc::Object(pairs.into_iter().map(|(k, d)| (k.to_string(), d)).collect())
    }

    /// An object whose first fields are those of the object `v` (nothing if `v` is not
    /// an object), followed by `more`.
    pub fn extend(v: Value, more: impl IntoIterator<Item = (&'a str, Doc<'a>)>) -> Self {
        let mut fields: Vec<(String, Doc<'a>)> = match v {
            Value::Object(m) => m.into_iter().map(|(k, x)| (k, Doc::Value(x))).collect(),
            _ => Vec::new(),
        };
        fields.extend(more.into_iter().map(|(k, d)| (k.to_string(), d)));
        Doc::Object(fields)
    }

    /// A list of scalars from an iterator.
    pub fn scalars(it: impl Iterator<Item = Value> + 'a) -> Self {
        Doc::Scalars(Box::new(it))
    }

    /// A list of records (or vectors) from an iterator.
    pub fn records(it: impl Iterator<Item = Value> + 'a) -> Self {
        Doc::Records(Box::new(it))
    }
}

impl From<Value> for Doc<'_> {
    fn from(v: Value) -> Self {
        Doc::Value(v)
    }
}

/// Writes `doc` followed by a newline, in the layout of [`to_text`].
pub fn write_doc(w: &mut dyn std::io::Write, doc: Doc) -> std::io::Result<()> {
    write_doc_at(w, doc, 0)?;
    w.write_all(b"\n")
}

fn write_doc_at(w: &mut dyn std::io::Write, doc: Doc, indent: usize) -> std::io::Result<()> {
    let pad = |n: usize| "  ".repeat(n);
    let mut buf = String::new();
    match doc {
        Doc::Value(v) => {
            write_value(&mut buf, &v, indent);
            w.write_all(buf.as_bytes())
        }
        Doc::Object(fields) if fields.is_empty() => w.write_all(b"{}"),
        Doc::Object(fields) => {
            w.write_all(b"{\n")?;
            let n = fields.len();
            for (i, (k, x)) in fields.into_iter().enumerate() {
                let key = serde_json::to_string(&k).unwrap_or_default();
                write!(w, "{}{key}: ", pad(indent + 1))?;
                write_doc_at(w, x, indent + 1)?;
                w.write_all(if i + 1 < n { b",\n" } else { b"\n" })?;
            }
            write!(w, "{}}}", pad(indent))
        }
        Doc::Scalars(it) => {
            w.write_all(b"[")?;
            for (i, x) in it.enumerate() {
                buf.clear();
                if i > 0 {
                    buf.push_str(", ");
                }
                write_compact(&mut buf, &x);
                w.write_all(buf.as_bytes())?;
            }
            w.write_all(b"]")
        }
        Doc::Records(mut it) => {
            let Some(first) = it.next() else {
                return w.write_all(b"[]");
            };
            w.write_all(b"[\n")?;
            let mut next = Some(first);
            while let Some(x) = next {
                next = it.next();
                // The same element layout as `write_value`'s list of records.
                buf.clear();
                buf.push_str(&pad(indent + 1));
                let start = buf.len();
                write_compact(&mut buf, &x);
                if buf.len() - start > 240 {
                    buf.truncate(start);
                    write_value(&mut buf, &x, indent + 1);
                }
                buf.push_str(if next.is_some() { ",\n" } else { "\n" });
                w.write_all(buf.as_bytes())?;
            }
            write!(w, "{}]", pad(indent))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streamed_documents_match_values() {
        let v = obj([
            ("a", Value::from(vec![1, 2])),
            (
                "b",
                Value::Array(vec![obj([("x", num(0.5))]), vec3(Vec3::ONE)]),
            ),
            ("c", Value::Array(vec![])),
            ("d", obj([("e", Value::from("f"))])),
        ]);
        let d = Doc::object([
            ("a", Doc::scalars([1, 2].into_iter().map(Value::from))),
            (
                "b",
                Doc::records([obj([("x", num(0.5))]), vec3(Vec3::ONE)].into_iter()),
            ),
            ("c", Doc::records(std::iter::empty())),
            ("d", Doc::object([("e", Value::from("f").into())])),
        ]);
        let mut out = Vec::new();
        write_doc(&mut out, d).unwrap();
        assert_eq!(String::from_utf8(out).unwrap(), to_text(&v));
    }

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
