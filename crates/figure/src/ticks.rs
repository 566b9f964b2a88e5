//! Tick values for colour bars and axes: the range's ends plus 3 to 5 round values
//! between them (steps of 1, 2, 2.5 or 5 times a power of ten), or powers of ten on a
//! log scale; and the labels they are printed with.

/// How values map to positions along a bar.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    /// Position proportional to the value.
    Linear,
    /// Position proportional to log10 of the value.
    Log,
}

/// The ratio of highest to lowest value beyond which a colour bar is logarithmic.
pub const LOG_SPAN: f64 = 10.0;

impl Scale {
    /// Its name in the figure descriptions.
    pub fn name(self) -> &'static str {
        match self {
            Scale::Linear => "linear",
            Scale::Log => "log",
        }
    }

    /// The scale a colour bar from `lo` to `hi` should use (see [`LOG_SPAN`]): log when the values are
    /// positive and span more than a decade (a linear bar over a wider span paints all
    /// but the extreme tenth of the values in one colour: a caustic map's radius, small
    /// at the focus and at its maximum everywhere else, read as one flat yellow).
    pub fn for_range(lo: f64, hi: f64) -> Scale {
        if lo > 0.0 && hi / lo > LOG_SPAN {
            Scale::Log
        } else {
            Scale::Linear
        }
    }

    /// Position of `v` in [0, 1] between `lo` and `hi` (0.5 when the range is empty).
    pub fn t(self, v: f64, lo: f64, hi: f64) -> f32 {
        let (v, lo, hi) = match self {
            Scale::Linear => (v, lo, hi),
            Scale::Log => (
                v.max(lo.max(f64::MIN_POSITIVE)).log10(),
                lo.max(f64::MIN_POSITIVE).log10(),
                hi.max(f64::MIN_POSITIVE).log10(),
            ),
        };
        if !(hi > lo) {
            return 0.5;
        }
        ((v - lo) / (hi - lo)).clamp(0.0, 1.0) as f32
    }
}

/// The round step that puts between 3 and 5 ticks strictly inside a span of `span`.
pub fn nice_step(span: f64) -> f64 {
    if !(span > 0.0) || !span.is_finite() {
        return 1.0;
    }
    // Candidates from large to small; the first giving at least 3 inner ticks wins, and
    // with mantissas 5, 2.5, 2, 1 that is never more than 5.
    let p = 10f64.powf(span.log10().floor());
    for k in [10.0, 5.0, 2.5, 2.0, 1.0, 0.5, 0.25, 0.2, 0.1] {
        let step = k * p;
        if inner(0.0, span, step).len() >= 3 {
            return step;
        }
    }
    0.1 * p
}

/// Multiples of `step` strictly between `lo` and `hi`, away from the ends by a fifth of a step.
fn inner(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let mut v = Vec::new();
    let mut k = (lo / step).floor() as i64 + 1;
    loop {
        let x = k as f64 * step;
        if x >= hi - 0.2 * step {
            break;
        }
        if x > lo + 0.2 * step {
            // Rounded to the step's precision so that 0.1 * 3 prints as 0.3.
            v.push((x / step).round() * step);
        }
        k += 1;
        if v.len() > 12 {
            break;
        }
    }
    v
}

/// The ticks of a bar from `lo` to `hi` on `scale`: `lo`, the inner ticks, `hi`.
pub fn ticks(lo: f64, hi: f64, scale: Scale) -> Vec<f64> {
    if !(hi > lo) {
        return vec![lo];
    }
    let mid = match scale {
        Scale::Linear => inner(lo, hi, nice_step(hi - lo)),
        Scale::Log => {
            let (a, b) = (lo.log10(), hi.log10());
            let decades: Vec<f64> = ((a.floor() as i32 + 1)..=(b.ceil() as i32 - 1))
                .map(|e| 10f64.powi(e))
                .filter(|&x| x > lo * 1.15 && x < hi / 1.15)
                .collect();
            if decades.len() > 5 {
                // Every second decade when there are many.
                decades.into_iter().step_by(2).collect()
            } else {
                decades
            }
        }
    };
    let mut v = vec![lo];
    v.extend(mid);
    v.push(hi);
    v
}

/// A tick label: whole numbers without a fraction, others with 3 significant digits,
/// very large or small values in scientific notation.
pub fn label(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return "0".into();
    }
    let mag = v.abs().log10().floor() as i32;
    if !(-3..6).contains(&mag) {
        let s = format!("{v:.2e}");
        // 1.00e4 → 1e4
        return s.replace(".00e", "e").replace("0e", "e");
    }
    let decimals = (2 - mag).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_ticks_are_the_ends_and_3_to_5_round_values() {
        for (lo, hi) in [
            (0.0, 1.0),
            (3.7, 41.2),
            (100.0, 100.5),
            (-5.0, 12.0),
            (0.0, 548.8),
        ] {
            let t = ticks(lo, hi, Scale::Linear);
            assert_eq!((t[0], *t.last().unwrap()), (lo, hi));
            assert!((5..=7).contains(&t.len()), "{lo}..{hi}: {t:?}");
            assert!(t.windows(2).all(|w| w[0] < w[1]), "{t:?}");
        }
        assert_eq!(
            ticks(0.0, 1.0, Scale::Linear),
            vec![0.0, 0.25, 0.5, 0.75, 1.0]
        );
    }

    #[test]
    fn log_scale_for_more_than_a_decade() {
        assert_eq!(Scale::for_range(1.0, 10.0), Scale::Linear);
        assert_eq!(Scale::for_range(1.0, 50.0), Scale::Log);
        assert_eq!(Scale::for_range(0.0, 5000.0), Scale::Linear);
        assert_eq!(Scale::for_range(0.5, 5000.0), Scale::Log);
        assert_eq!(
            ticks(0.5, 5000.0, Scale::Log),
            vec![0.5, 1.0, 10.0, 100.0, 1000.0, 5000.0]
        );
        assert!((Scale::Log.t(10.0, 1.0, 100.0) - 0.5).abs() < 1e-6);
    }

    #[test]
    fn labels_are_short() {
        assert_eq!(label(0.25), "0.25");
        assert_eq!(label(100.0), "100");
        assert_eq!(label(548.8), "549");
        assert_eq!(label(0.3333), "0.333");
        assert_eq!(label(25000.0), "25000");
        assert_eq!(label(1.0e7), "1e7");
    }
}
