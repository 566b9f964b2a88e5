//! Numbers as the debugger writes them: floats rounded to a fixed number of significant
//! digits, never NaN or infinity. Figures' descriptions and every dump use them, so a
//! number on a picture's manifest and in a dump are spelled alike.

use serde_json::Value;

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
