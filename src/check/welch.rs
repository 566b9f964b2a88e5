//! Welch's t-test against a tolerance margin, and Holm's correction over many tests.
//!
//! The test follows Jung et al. 2020 ("Detecting Bias in Monte Carlo Renderers using
//! Welch's t-test", JCGT 9(2)): the other renderer's block means x₁…x_M and
//! photonscope's y₁…y_K over independent seeds are two samples whose means are compared
//! without assuming equal variances, with the Welch–Satterthwaite degrees of freedom.
//!
//! Departure from a plain t-test: two renderers of the same scene never agree to the
//! last bit, and with enough seeds any difference becomes significant. The null
//! hypothesis is therefore |μ_x − μ_y| ≤ T μ_y for a relative tolerance T. It is the
//! union of two one-sided hypotheses, μ_x ≤ (1 + T) μ_y and μ_x ≥ (1 − T) μ_y; each is
//! tested with the statistic of the contrast μ_x − (1 ± T) μ_y, and the p-value is twice
//! the smaller one-sided p-value (for T = 0 exactly the two-sided Welch test).
//!
//! With a single image (M = 1) the other renderer's variance cannot be estimated; it is
//! taken to be photonscope's (the same estimator at the same settings), so the test is
//! the prediction test of a new draw, t = (x − (1 ± T) ȳ) / (s_y √(1 + (1 ± T)²/K)) with
//! K − 1 degrees of freedom.
//!
//! With a few images (2 ≤ M < [`MIN_WELCH_IMAGES`]) their variance is pooled with
//! photonscope's likewise: s_p² = ((M − 1) s_x² + (K − 1) s_y²) / (M + K − 2), t with
//! M + K − 2 degrees of freedom, exact when the variances agree. Departure from Jung et
//! al.: Welch's test with so few images rejects far more often than its significance,
//! worst in the tail where Holm's correction reads it. Measured (K = 16, 20 000 normal
//! trials each, and checked by an independent simulation): with M = 2, 3, 4 images it
//! rejected 11.6%, 7.3%, 5.9% at α = 5% and 4.7%, 1.7%, 1.1% at 0.5%; with M = 8, 5.0%
//! and 0.57%; pooled, 4.9–5.0% and 0.46–0.53% at every M.

use statrs::distribution::{ContinuousCDF, StudentsT};

/// Mean and unbiased sample variance (n − 1 in the denominator) of `v`.
pub fn mean_var(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    if v.is_empty() {
        return (0.0, 0.0);
    }
    let m = v.iter().sum::<f64>() / n;
    if v.len() < 2 {
        return (m, 0.0);
    }
    let ss = v.iter().map(|x| (x - m) * (x - m)).sum::<f64>();
    (m, ss / (n - 1.0))
}

/// The upper tail P(T > t) of Student's t distribution with `df` degrees of freedom.
pub fn t_upper_tail(t: f64, df: f64) -> f64 {
    if t.is_nan() {
        return 1.0;
    }
    if t == f64::INFINITY {
        return 0.0;
    }
    if t == f64::NEG_INFINITY {
        return 1.0;
    }
    match StudentsT::new(0.0, 1.0, df.max(1e-9)) {
        Ok(d) => d.sf(t).clamp(0.0, 1.0),
        Err(_) => 1.0,
    }
}

/// One block's test.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Welch {
    /// x̄ − ȳ.
    pub diff: f64,
    /// The standard error of x̄ − ȳ.
    pub se: f64,
    /// z = (x̄ − ȳ) / se, the difference in standard errors (0 when se = 0 and x̄ = ȳ).
    pub z: f64,
    /// The p-value of "no difference at all" (T = 0), two-sided.
    pub p_zero: f64,
    /// The p-value of "the difference is within the tolerance T", two-sided.
    pub p_margin: f64,
    /// Degrees of freedom of the T = 0 contrast (Welch–Satterthwaite, or M + K − 2
    /// pooled).
    pub df: f64,
}

/// Fewer images than this and their variance is pooled with photonscope's instead of
/// estimated alone (see the module documentation).
pub const MIN_WELCH_IMAGES: usize = 8;

/// The contrast x̄ − c ȳ: its value, standard error and degrees of freedom, a single
/// image's variance taken as `scale` times photonscope's
/// per-image variance s_y² (src/check/noise.rs measures the scale from the image's
/// own pixel-to-pixel noise): se² = s_y² (scale + c²/K), still with K − 1 degrees of
/// freedom (the variance is photonscope's, scaled by a factor measured from hundreds
/// of pixel differences, whose own uncertainty is small beside s_y²'s). Several images
/// ignore `scale`: they measure their own variance.
fn contrast_scaled(x: &[f64], y: &[f64], c: f64, scale: f64) -> (f64, f64, f64) {
    let (mx, vx) = mean_var(x);
    let (my, vy) = mean_var(y);
    let (m, k) = (x.len() as f64, y.len() as f64);
    let d = mx - c * my;
    if x.len() >= MIN_WELCH_IMAGES {
        // Welch–Satterthwaite.
        let (a, b) = (vx / m, c * c * vy / k);
        let se2 = a + b;
        let den = a * a / (m - 1.0) + b * b / (k - 1.0);
        let df = if den > 0.0 {
            se2 * se2 / den
        } else {
            m + k - 2.0
        };
        (d, se2.sqrt(), df)
    } else {
        // Pooled: the same estimator has the same variance (one image adds no degree
        // of freedom, and the test is the prediction test of a new draw).
        let pooled = ((m - 1.0) * vx + (k - 1.0) * vy) / (m + k - 2.0);
        let se2 = if x.len() == 1 {
            vy * (scale + c * c / k)
        } else {
            pooled * (1.0 / m + c * c / k)
        };
        (d, se2.sqrt(), m + k - 2.0)
    }
}

/// One-sided p-value of μ_x − c μ_y > 0 (`sign` = 1) or < 0 (`sign` = −1).
fn one_sided(x: &[f64], y: &[f64], c: f64, sign: f64, scale: f64) -> f64 {
    let (d, se, df) = contrast_scaled(x, y, c, scale);
    if se > 0.0 {
        t_upper_tail(sign * d / se, df)
    } else if sign * d > 0.0 {
        0.0
    } else {
        1.0
    }
}

/// Welch's test of the other renderer's block means `x` against photonscope's `y`
/// (at least 2), with relative tolerance `tolerance` ≥ 0 (pooled below
/// [`MIN_WELCH_IMAGES`] images), a single image as noisy as photonscope.
#[cfg(test)]
pub fn welch(x: &[f64], y: &[f64], tolerance: f64) -> Welch {
    welch_scaled(x, y, tolerance, 1.0)
}

/// `welch` with a single image's variance `scale` times photonscope's
/// ([`contrast_scaled`]); several images ignore it. `scale` 1: the single image as noisy as photonscope.
pub fn welch_scaled(x: &[f64], y: &[f64], tolerance: f64, scale: f64) -> Welch {
    let (diff, se, df) = contrast_scaled(x, y, 1.0, scale);
    let z = if se > 0.0 {
        diff / se
    } else if diff == 0.0 {
        0.0
    } else {
        diff.signum() * f64::INFINITY
    };
    let (up0, dn0) = (
        one_sided(x, y, 1.0, 1.0, scale),
        one_sided(x, y, 1.0, -1.0, scale),
    );
    let up = one_sided(x, y, 1.0 + tolerance, 1.0, scale);
    let dn = one_sided(x, y, 1.0 - tolerance, -1.0, scale);
    Welch {
        diff,
        se,
        z,
        // Two one-sided tests at α each would reject 2α: twice the smaller p-value.
        p_zero: (2.0 * up0.min(dn0)).min(1.0),
        p_margin: (2.0 * up.min(dn)).min(1.0),
        df,
    }
}

/// The power at which check states the difference it can detect: a block biased by the
/// report's `detectable.difference` fails its test 80% of the time (docs/check.md).
pub const DETECTION_POWER: f64 = 0.8;

/// Quantiles of the χ² distribution over which [`power_shift`] averages.
const POWER_QUANTILES: usize = 400;

/// The shift λ, in standard errors, of a t statistic with `df` degrees of freedom at
/// which a one-sided test that rejects beyond the upper `level` quantile c of Student's
/// t rejects with probability `power`: the noncentrality of the noncentral t
/// distribution, P(Z + λ > c √(V/df)) = power for Z standard normal and V χ² with `df`
/// degrees of freedom. The probability is averaged over 400 evenly spaced quantiles of
/// V and λ found by bisection; for df → ∞ it tends to z₁₋ₗₑᵥₑₗ + z_power.
pub fn power_shift(df: f64, level: f64, power: f64) -> f64 {
    use statrs::distribution::{ChiSquared, Normal};
    let level = level.clamp(1e-300, 0.5);
    let normal = Normal::new(0.0, 1.0).expect("the standard normal");
    // sqrt(V/df) at evenly spaced quantiles: 1 when the degrees are beyond counting.
    let (c, s): (f64, Vec<f64>) = match (StudentsT::new(0.0, 1.0, df), ChiSquared::new(df)) {
        (Ok(t), Ok(chi)) if df < 1e7 => (
            t.inverse_cdf(1.0 - level),
            (0..POWER_QUANTILES)
                .map(|j| {
                    let q = (j as f64 + 0.5) / POWER_QUANTILES as f64;
                    (chi.inverse_cdf(q) / df).sqrt()
                })
                .collect(),
        ),
        _ => (normal.inverse_cdf(1.0 - level), vec![1.0]),
    };
    let rejects =
        |lambda: f64| s.iter().map(|&s| normal.cdf(lambda - c * s)).sum::<f64>() / s.len() as f64;
    let (mut lo, mut hi) = (0.0, c * s.iter().fold(1.0f64, |m, &v| m.max(v)) + 10.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if rejects(mid) < power {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

/// The smallest relative bias δ of the images over photonscope (x̄ = (1 ± δ) ȳ) that
/// fails this block's test against the tolerance with the power `shift` was made for:
/// δ = T + λ se / ȳ, with the standard error and degrees of freedom of the block's
/// contrast x̄ − (1 + T) ȳ (the noisier of the two sides, so that a block darker by δ
/// fails at least as often) and λ = `shift(df)`. `None` where photonscope's block mean
/// is not positive.
#[cfg(test)]
pub fn detectable(
    x: &[f64],
    y: &[f64],
    tolerance: f64,
    shift: impl FnOnce(f64) -> f64,
) -> Option<f64> {
    detectable_scaled(x, y, tolerance, 1.0, shift)
}

/// `detectable` with a single image's variance `scale` times photonscope's, as the
/// block's test ([`welch_scaled`]) takes it.
pub fn detectable_scaled(
    x: &[f64],
    y: &[f64],
    tolerance: f64,
    scale: f64,
    shift: impl FnOnce(f64) -> f64,
) -> Option<f64> {
    let (my, _) = mean_var(y);
    if !(my > 0.0) {
        return None;
    }
    let (_, se, df) = contrast_scaled(x, y, 1.0 + tolerance, scale);
    if !(se > 0.0) {
        return Some(tolerance);
    }
    Some(tolerance + shift(df) * se / my)
}

/// Holm's step-down correction: which of the p-values `p` are rejected at family-wise
/// significance `alpha`, and each one's adjusted p-value (monotone, at most 1).
pub fn holm(p: &[f64], alpha: f64) -> (Vec<bool>, Vec<f64>) {
    let m = p.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| p[a].total_cmp(&p[b]).then(a.cmp(&b)));
    let mut adjusted = vec![1.0; m];
    let mut running: f64 = 0.0;
    for (rank, &i) in order.iter().enumerate() {
        let a = ((m - rank) as f64 * p[i]).min(1.0);
        running = running.max(a);
        adjusted[i] = running;
    }
    let rejected = adjusted.iter().map(|&a| a <= alpha).collect();
    (rejected, adjusted)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Student's t quantiles from the standard tables: P(T > t) for (t, df) (the df = 1000
    /// value checked by numerical integration of the t density).
    #[test]
    fn t_tail_matches_the_tables() {
        for (t, df, p) in [
            (2.228_138_851_986, 10.0, 0.025),
            (1.812_461_122_811, 10.0, 0.05),
            (2.946_712_883_462, 15.0, 0.005),
            (1.962_339_080_8, 1000.0, 0.025),
            (12.706_204_736_17, 1.0, 0.025),
            (0.0, 7.0, 0.5),
        ] {
            let got = t_upper_tail(t, df);
            assert!((got - p).abs() < 1e-6 * p, "t {t} df {df}: {got} vs {p}");
        }
    }

    /// Samples with unequal variances (the third example of Wikipedia's "Welch's
    /// t-test" page); the reference numbers were computed independently in Python (the
    /// tail by numerical integration of the t density): x̄ = 19.37, s_x² = 1.449,
    /// ȳ = 21.59, s_y² = 17.003053, t = −2.225512, ν = 24.524635, p = 0.0354845.
    #[test]
    fn welch_matches_an_independent_computation() {
        let x = [19.8, 20.4, 19.6, 17.8, 18.5, 18.9, 18.3, 18.9, 19.5, 22.0];
        let y = [
            28.2, 26.6, 20.1, 23.3, 25.2, 22.1, 17.7, 27.6, 20.6, 13.7, 23.2, 17.5, 20.6, 18.0,
            23.9, 21.6, 24.3, 20.4, 23.9, 13.3,
        ];
        // Ten samples against twenty: Welch's test.
        assert!(x.len() >= MIN_WELCH_IMAGES);
        let w = welch(&x, &y, 0.0);
        assert!((w.diff - (19.37 - 21.59)).abs() < 1e-9);
        let se = (1.449_f64 / 10.0 + 17.003_052_631_578_95 / 20.0).sqrt();
        assert!((w.se - se).abs() < 1e-9, "{} vs {se}", w.se);
        assert!((w.z + 2.225_512_04).abs() < 1e-6, "{}", w.z);
        assert!((w.df - 24.524_634_94).abs() < 1e-6, "{}", w.df);
        assert!((w.p_zero - 0.035_484_53).abs() < 1e-6, "{}", w.p_zero);
    }

    #[test]
    fn a_margin_forgives_differences_within_it_and_not_beyond() {
        let y: Vec<f64> = (0..32)
            .map(|i| 1.0 + 0.001 * ((i * 7 % 11) as f64 - 5.0))
            .collect();
        // 3% brighter, measured very precisely: significant at T = 0, within T = 5%.
        let x = [1.03, 1.0301, 1.0299, 1.03];
        let w = welch(&x, &y, 0.05);
        assert!(w.p_zero < 1e-6 && w.p_margin > 0.5, "{w:?}");
        // 10% brighter: beyond the 5% margin, significantly.
        let x = [1.10, 1.1001, 1.0999, 1.10];
        let w = welch(&x, &y, 0.05);
        assert!(w.p_margin < 1e-6 && w.z > 0.0, "{w:?}");
        // 10% darker likewise, with a negative z.
        let x = [0.90, 0.9001, 0.8999, 0.90];
        let w = welch(&x, &y, 0.05);
        assert!(w.p_margin < 1e-6 && w.z < 0.0, "{w:?}");
    }

    /// One image: the prediction test t = (x − ȳ) / (s_y √(1 + 1/K)), K − 1 degrees.
    #[test]
    fn a_single_image_borrows_photonscopes_variance() {
        let y = [1.0, 2.0, 3.0, 4.0, 5.0];
        let w = welch(&[6.0], &y, 0.0);
        let s = 2.5_f64.sqrt();
        let t = 3.0 / (s * (1.0_f64 + 1.0 / 5.0).sqrt());
        assert!((w.z - t).abs() < 1e-12, "{} vs {t}", w.z);
        assert_eq!(w.df, 4.0);
        assert!((w.p_zero - 2.0 * t_upper_tail(t, 4.0)).abs() < 1e-12);
    }

    /// A single image whose variance is r times photonscope's: the prediction test
    /// t = (x − ȳ) / (s_y √(r + 1/K)), and it rejects equal means at α when the image
    /// really is that noisy (20 000 trials, r = 9, within 4 standard errors) where the
    /// unscaled test rejects far more often.
    #[test]
    fn a_noisier_single_image_is_tested_with_its_scaled_variance() {
        let y = [1.0, 2.0, 3.0, 4.0, 5.0];
        let w = welch_scaled(&[6.0], &y, 0.0, 4.0);
        let t = 3.0 / (2.5_f64.sqrt() * (4.0_f64 + 1.0 / 5.0).sqrt());
        assert!((w.z - t).abs() < 1e-12, "{} vs {t}", w.z);
        assert_eq!(w.df, 4.0);
        let (trials, alpha) = (20_000u64, 0.05);
        let (mut scaled, mut plain) = (0u32, 0u32);
        for t in 0..trials {
            let v = normals(3_000_000 + t, 17);
            let v: Vec<f64> = v.iter().map(|z| 1.0 + 0.03 * z).collect();
            // The image three times as noisy (variance nine times).
            let x = [1.0 + 3.0 * (v[16] - 1.0)];
            scaled += (welch_scaled(&x, &v[..16], 0.0, 9.0).p_zero < alpha) as u32;
            plain += (welch(&x, &v[..16], 0.0).p_zero < alpha) as u32;
        }
        let rate = scaled as f64 / trials as f64;
        let bound = 4.0 * (alpha * (1.0 - alpha) / trials as f64).sqrt();
        assert!((rate - alpha).abs() < bound, "scaled: {rate}");
        assert!(plain as f64 / trials as f64 > 0.3, "plain: {plain}");
    }

    /// Standard normal draws (Box–Muller) from photonscope's own generator.
    fn normals(seed: u64, k: usize) -> Vec<f64> {
        let mut s =
            photonscope_core::rng::Sampler::new(seed, photonscope_core::rng::Stream::Pixel, 0, 0);
        (0..k)
            .map(|_| {
                let (u, v) = (1.0 - s.next_f32() as f64, s.next_f32() as f64);
                (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
            })
            .collect()
    }

    /// The false-rejection rate of one block's test is its significance, for equal
    /// means: one image against K = 16 seeds (the prediction test), three images
    /// (pooled: Welch's test rejected 7.3% here) and eight (Welch), each at T = 0 (where the two one-sided tests together must give α, not
    /// 2α) — 40 000 trials each, within 4 standard errors of α = 0.05 (a single
    /// image's statistic without the 1/K term, s_y alone, is rejected about 5.6% of
    /// the time, at the edge of that band; without the image's own variance, s_y/√K,
    /// far more often). With T = 5% and the same means the rate is below α.
    #[test]
    fn equal_means_are_rejected_at_the_significance() {
        let trials = 40_000u64;
        let alpha = 0.05;
        let bound = 4.0 * (alpha * (1.0 - alpha) / trials as f64).sqrt();
        for m in [1usize, 3, 8] {
            let (mut zero, mut margin) = (0u32, 0u32);
            for t in 0..trials {
                let v = normals(t, 16 + m);
                // Block means near 1 with a few percent noise, as the renderers' are.
                let v: Vec<f64> = v.iter().map(|z| 1.0 + 0.03 * z).collect();
                let w = welch(&v[16..], &v[..16], 0.0);
                zero += (w.p_zero < alpha) as u32;
                margin += (welch(&v[16..], &v[..16], 0.05).p_margin < alpha) as u32;
            }
            let rate = zero as f64 / trials as f64;
            assert!((rate - alpha).abs() < bound, "{m} images: rate {rate}");
            assert!(
                margin as f64 / (trials as f64) < alpha,
                "{m} images: {margin}"
            );
        }
    }

    #[test]
    fn identical_constant_blocks_pass_and_different_ones_fail() {
        let w = welch(&[0.0], &[0.0, 0.0, 0.0], 0.0);
        assert_eq!((w.p_zero, w.p_margin, w.z), (1.0, 1.0, 0.0));
        let w = welch(&[1.0], &[0.0, 0.0, 0.0], 0.05);
        assert_eq!(w.p_margin, 0.0);
    }

    /// With unlimited degrees of freedom the shift is z₁₋ₗₑᵥₑₗ + z_power: 1.959964 +
    /// 0.841621 at a level of 2.5% and 80% power (normal tables).
    #[test]
    fn the_power_shift_tends_to_the_normal_one() {
        let l = power_shift(f64::INFINITY, 0.025, 0.8);
        assert!((l - 2.801_585).abs() < 1e-4, "{l}");
        let l = power_shift(1e6, 0.025, 0.8);
        assert!((l - 2.801_585).abs() < 1e-2, "{l}");
    }

    /// The shift rejects at the stated power: t′ = (Z + λ) / √(V/df) drawn 40 000 times
    /// (V a sum of df squared normals) exceeds the level's critical value about 80% of
    /// the time, within 4 standard errors, at 3 and 12 degrees of freedom. (With one
    /// degree the critical value of a level of 10⁻³ is 318, and λ about 1.28 × 318:
    /// |Z|'s 80% quantile is 1.2816.)
    #[test]
    fn the_power_shift_rejects_at_the_stated_power() {
        let trials = 40_000u64;
        for (df, level) in [(3usize, 0.01), (12, 0.001)] {
            let lambda = power_shift(df as f64, level, 0.8);
            let c = StudentsT::new(0.0, 1.0, df as f64)
                .unwrap()
                .inverse_cdf(1.0 - level);
            let mut hits = 0u64;
            for t in 0..trials {
                let v = normals(7_000_000 + t, df + 1);
                let chi: f64 = v[1..].iter().map(|z| z * z).sum();
                hits += ((v[0] + lambda) / (chi / df as f64).sqrt() > c) as u64;
            }
            let rate = hits as f64 / trials as f64;
            let bound = 4.0 * (0.8 * 0.2 / trials as f64).sqrt();
            assert!(
                (rate - 0.8).abs() < bound,
                "df {df}: rate {rate}, λ {lambda}"
            );
        }
        let c1 = StudentsT::new(0.0, 1.0, 1.0)
            .unwrap()
            .inverse_cdf(1.0 - 1e-3);
        let l1 = power_shift(1.0, 1e-3, 0.8);
        assert!((l1 / (1.2816 * c1) - 1.0).abs() < 0.01, "{l1} vs {c1}");
    }

    /// δ = T + λ se / ȳ with the contrast x̄ − (1 + T) ȳ's standard error: one image
    /// against photonscope's y (mean 3, s² 2.5) at T = 5%, se = √2.5 √(1 + 1.05²/5).
    #[test]
    fn the_detectable_difference_is_the_tolerance_plus_the_shifted_error() {
        let y = [1.0, 2.0, 3.0, 4.0, 5.0];
        let d = detectable(&[3.0], &y, 0.05, |df| {
            assert_eq!(df, 4.0);
            5.0
        });
        let se = 2.5_f64.sqrt() * (1.0 + 1.05 * 1.05 / 5.0_f64).sqrt();
        assert!(
            (d.unwrap() - (0.05 + 5.0 * se / 3.0)).abs() < 1e-12,
            "{d:?}"
        );
        // No light: nothing to detect; no noise: exactly the tolerance.
        assert_eq!(detectable(&[0.0], &[0.0, 0.0], 0.05, |_| 5.0), None);
        assert_eq!(detectable(&[2.0], &[2.0, 2.0], 0.05, |_| 5.0), Some(0.05));
    }

    /// Holm's adjusted p-values, computed by hand for p = (0.01, 0.04, 0.03, 0.005):
    /// sorted 0.005·4 = 0.02, 0.01·3 = 0.03, 0.03·2 = 0.06, 0.04·1 → max(0.06, 0.04).
    #[test]
    fn holm_matches_a_hand_computation() {
        let (rej, adj) = holm(&[0.01, 0.04, 0.03, 0.005], 0.05);
        let want = [0.03, 0.06, 0.06, 0.02];
        for (a, w) in adj.iter().zip(want) {
            assert!((a - w).abs() < 1e-12, "{adj:?}");
        }
        assert_eq!(rej, vec![true, false, false, true]);
    }
}
