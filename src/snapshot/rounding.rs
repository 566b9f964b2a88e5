//! The snapshot's numbers as text, and how far two rounded numbers may lie apart.
//!
//! The rule is the dump's (`photonscope_figure::number::num`, docs/dumps.md,
//! "Numbers"): every float is rounded to [`SIGNIFICANT_DIGITS`] significant digits, half
//! away from zero, by scaling with an exact power of ten, and NaN and infinities are
//! written as strings. The stage files of a snapshot are the dump's files byte for byte;
//! the snapshot's own manifest goes through [`rounded`] too. The same bits therefore give
//! the same text on every machine and with any thread count, and two runs that differ
//! only below the sixth digit print the same text.

use photonscope_figure::number::num;
pub use photonscope_figure::number::SIGNIFICANT_DIGITS;
use serde_json::Value;

/// `v` with every float rounded as the dump rounds it (integers, strings and booleans
/// as they are).
pub fn rounded(v: &Value) -> Value {
    match v {
        Value::Number(n) if !(n.is_i64() || n.is_u64()) => num(n.as_f64().unwrap_or(0.0)),
        Value::Array(a) => Value::Array(a.iter().map(rounded).collect()),
        Value::Object(o) => Value::Object(o.iter().map(|(k, v)| (k.clone(), rounded(v))).collect()),
        other => other.clone(),
    }
}

/// The text of `v` as a snapshot file holds it: rounded, two-space indented, with a
/// final newline.
pub fn text(v: &Value) -> String {
    let mut s = serde_json::to_string_pretty(&rounded(v)).unwrap_or_default();
    s.push('\n');
    s
}

/// One unit of the last digit kept at the size of the larger of `a` and `b`: two values
/// that straddle a rounding boundary print that far apart, so every tolerance allows it
/// on top of its own.
pub fn last_digit(a: f64, b: f64) -> f64 {
    let m = a.abs().max(b.abs());
    if !(m > 0.0) || !m.is_finite() {
        return 0.0;
    }
    10f64.powi(m.log10().floor() as i32 - (SIGNIFICANT_DIGITS as i32 - 1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_are_rounded_to_six_digits_and_integers_kept() {
        let v = serde_json::json!({"a": 1.0 / 3.0, "b": [123456789, 2.5e-7], "c": "x"});
        assert_eq!(
            serde_json::to_string(&rounded(&v)).unwrap(),
            r#"{"a":0.333333,"b":[123456789,2.5e-7],"c":"x"}"#
        );
        assert_eq!(last_digit(548.8, 548.801), 0.001);
        assert_eq!(last_digit(0.0, 0.0), 0.0);
    }
}
