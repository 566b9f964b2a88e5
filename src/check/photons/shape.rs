//! The shape of stored power over bins (a surface's cells, the incoming directions' cos θ)
//! in two maps: a two-sample χ² of power-weighted histograms.
//!
//! Counts depend on how a renderer samples (its Russian-roulette policy, its emission
//! pdf); the power in a bin does not: power per cell is irradiance times the cell's area,
//! power per cos θ bin (equal widths in cos θ are equal solid angles) the flux arriving
//! from those directions. The file's bins are scaled by k = S/S' (photonscope's total
//! over the file's, over the compared bins), so that the test is of the shape alone
//! (the totals have their own z-test), and
//!
//!   χ² = Σ_b (k S'_b − S_b)² / (k² M'_b + M_b),
//!
//! with M_b = Σ s_pb² each bin's second moment from the per-path sums (src/check/photons/
//! sums.rs: the file's from its own photons), with one degree of freedom fewer than bins.
//! With unit weights this is Numerical Recipes' `chstwo` with unequal totals (its
//! denominator is the same in expectation). Bins with fewer than [`MIN_CELL`] photons in
//! both maps together are pooled into one.

use super::sums::{Bins, Pair};
use statrs::distribution::{ChiSquared, ContinuousCDF};

/// Bins with fewer photons (both maps together) are pooled into one.
pub const MIN_CELL: u64 = 10;

/// The statistic, its degrees of freedom and its p-value; (0, 0, 1) when there is
/// nothing to compare (a side without power, fewer than two bins).
pub fn chi2_weighted(
    file: &Bins,
    ours: &Bins,
    range: std::ops::Range<usize>,
    n: u64,
) -> (f64, u32, f64) {
    let pairs: Vec<Pair> = range.map(|k| Pair::at(file, ours, k, n)).collect();
    let (sf, so): (f64, f64) = (
        pairs.iter().map(|p| p.file).sum(),
        pairs.iter().map(|p| p.ours).sum(),
    );
    if !(sf > 0.0 && so > 0.0) {
        return (0.0, 0, 1.0);
    }
    // (file sum, photonscope's, file's M', photonscope's M) per bin, small bins pooled.
    let mut bins: Vec<[f64; 4]> = Vec::new();
    let mut rest = [0.0; 4];
    for p in &pairs {
        let b = [p.file, p.ours, p.file_sq, p.ours_sq];
        if p.counts.0 + p.counts.1 >= MIN_CELL {
            bins.push(b);
        } else if p.counts.0 + p.counts.1 > 0 {
            for (r, x) in rest.iter_mut().zip(b) {
                *r += x;
            }
        }
    }
    if rest[0] + rest[1] > 0.0 {
        bins.push(rest);
    }
    if bins.len() < 2 {
        return (0.0, 0, 1.0);
    }
    let k = so / sf;
    let chi2: f64 = bins
        .iter()
        .map(|b| {
            let var = k * k * b[2] + b[3];
            if var > 0.0 {
                (k * b[0] - b[1]).powi(2) / var
            } else {
                0.0
            }
        })
        .sum();
    let df = bins.len() as u32 - 1;
    let p = ChiSquared::new(df as f64).map_or(1.0, |d| d.sf(chi2));
    (chi2, df, p)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Unit weights, one photon a path: the statistic is `chstwo`'s in expectation, and
    /// equal to Σ (a − b)² / (a + b) when the totals are equal: (10, 20, 30) against (20,
    /// 20, 20) gives 100/30 + 0 + 100/50 = 5.3333 on 2 degrees of freedom, p = e^(−χ²/2).
    fn unit(counts: &[u64]) -> Bins {
        Bins {
            sum: counts.iter().map(|&c| c as f64).collect(),
            photon_sq: counts.iter().map(|&c| c as f64).collect(),
            path_sq: counts.iter().map(|&c| c as f64).collect(),
            count: counts.to_vec(),
        }
    }

    #[test]
    fn unit_weights_match_a_hand_computation() {
        let (c, df, p) = chi2_weighted(&unit(&[10, 20, 30]), &unit(&[20, 20, 20]), 0..3, 1000);
        assert!((c - 16.0 / 3.0).abs() < 1e-9, "{c}");
        assert_eq!(df, 2);
        assert!((p - (-c / 2.0).exp()).abs() < 1e-9, "{p}");
    }

    /// The same power in fewer, heavier photons (a roulette that kills half and doubles
    /// the survivors) is the same shape: χ² 0, however the counts differ.
    #[test]
    fn the_shape_of_power_not_of_counts() {
        let heavy = Bins {
            sum: vec![10.0, 20.0, 30.0],
            photon_sq: vec![20.0, 40.0, 60.0],
            path_sq: vec![20.0, 40.0, 60.0],
            count: vec![5, 10, 15],
        };
        let (c, df, p) = chi2_weighted(&heavy, &unit(&[10, 20, 30]), 0..3, 1000);
        assert!(c.abs() < 1e-9 && df == 2 && (p - 1.0).abs() < 1e-9, "{c}");
    }
}
