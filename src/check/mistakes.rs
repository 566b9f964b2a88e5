//! The classic mistakes of a photon mapper, and the diagnosis that names one.
//!
//! photonscope can make each mistake itself (crates/core/src/settings/mod.rs, [`Planted`]): to say which
//! one an image shows, check renders photonscope's estimator with each applicable
//! mistake planted, and compares the ratio each predicts in every block with the ratio
//! the image shows. The mistake whose pattern fits best, and clearly better than no
//! mistake at all, is named.

use super::report::{r6, Candidate, Diagnosis};
use super::{Observed, Reference};
use photonscope_core::error::Result;
use photonscope_core::method;
use photonscope_core::render::Eye;
use photonscope_core::scene::Scene;
use photonscope_core::settings::{Estimator, Planted, Settings};

/// A classic mistake check can diagnose.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mistake {
    /// Dividing the estimate by 2π r² instead of π r².
    TwoPiR2,
    /// f_r = k_d (N·L) per photon instead of the Lambertian ρ/π.
    KdCos,
    /// Photon directions normalised from the cube [-1,1]³ instead of uniform.
    CubeDirections,
    /// Power not divided by the survival probability after Russian roulette.
    NoSurvivalDivision,
    /// Direct light counted twice: the global map's direct photons and shadow rays.
    DirectTwice,
    /// n photons where the estimate uses n − 1, or the other way round.
    NMinusOne,
    /// The seed's pseudo-code as written: cube directions, k_d (N·L) and 2π r².
    SeedAsWritten,
}

impl Mistake {
    /// Every mistake.
    pub const ALL: [Mistake; 7] = [
        Mistake::TwoPiR2,
        Mistake::KdCos,
        Mistake::CubeDirections,
        Mistake::NoSurvivalDivision,
        Mistake::DirectTwice,
        Mistake::NMinusOne,
        Mistake::SeedAsWritten,
    ];

    /// Its key in the report.
    pub fn key(self) -> &'static str {
        match self {
            Mistake::TwoPiR2 => "two-pi-r2",
            Mistake::KdCos => "kd-cos",
            Mistake::CubeDirections => "cube-directions",
            Mistake::NoSurvivalDivision => "no-survival-division",
            Mistake::DirectTwice => "direct-twice",
            Mistake::NMinusOne => "n-minus-one",
            Mistake::SeedAsWritten => "seed-as-written",
        }
    }

    /// Its name, for the reader, given the estimator photonscope used.
    pub fn name(self, estimator: Estimator) -> &'static str {
        match self {
            Mistake::TwoPiR2 => "dividing by 2π r² instead of π r²",
            Mistake::KdCos => "f_r = k_d (N·L) instead of ρ/π",
            Mistake::CubeDirections => "photon directions from the cube [-1,1]³, not uniform",
            Mistake::NoSurvivalDivision => {
                "power not divided by the survival probability after Russian roulette"
            }
            Mistake::DirectTwice => "direct light counted twice (global map and shadow rays)",
            Mistake::NMinusOne => match estimator {
                Estimator::Unbiased => "n photons where the unbiased estimate uses n − 1",
                Estimator::Jensen => "n − 1 photons where Jensen's estimate uses n",
            },
            Mistake::SeedAsWritten => "the seed's pseudo-code as written (2π r², k_d (N·L), cube)",
        }
    }

    /// Whether the mistake can happen with this method and scene.
    pub fn applies(self, scene: &Scene, settings: &Settings) -> bool {
        // The mistakes are planted in a photon mapper that makes none of its own: one
        // that reads the global map (Jensen's split or the seed's direct read).
        let m = method::get(settings.render.method);
        let eye = m.shading(scene).eye;
        let photons = m.reads_global_map() && m.planted() == Planted::default();
        match self {
            Mistake::TwoPiR2 | Mistake::KdCos | Mistake::NoSurvivalDivision => photons,
            Mistake::NMinusOne => photons,
            Mistake::CubeDirections => {
                photons
                    && scene
                        .lights
                        .iter()
                        .any(|l| matches!(l, photonscope_core::light::Light::Point { .. }))
            }
            Mistake::DirectTwice => photons && eye == Eye::Jensen,
            Mistake::SeedAsWritten => photons && eye == Eye::GlobalMapAndAmbient,
        }
    }

    /// The scene and settings that make this mistake.
    pub fn plant(self, scene: &Scene, settings: &Settings) -> (Scene, Settings) {
        let mut sc = scene.clone();
        let mut st = settings.clone();
        let p = &mut sc.planted;
        match self {
            Mistake::TwoPiR2 => p.two_pi_r2 = true,
            Mistake::KdCos => p.kd_cos = true,
            Mistake::CubeDirections => p.cube_directions = true,
            Mistake::NoSurvivalDivision => p.no_survival_division = true,
            Mistake::DirectTwice => p.direct_twice = true,
            Mistake::NMinusOne => {
                st.photons.estimator = match st.photons.estimator {
                    Estimator::Jensen => Estimator::Unbiased,
                    Estimator::Unbiased => Estimator::Jensen,
                }
            }
            Mistake::SeedAsWritten => *p = p.or(Planted::seed_as_written()),
        }
        (sc, st)
    }
}

/// How far the observed block ratios are from a mistake's predicted ones: the median
/// over the blocks of |ln(observed) − ln(predicted)|. Blocks darker than 1% of the
/// image's mean on photonscope's side are left out (their ratios are noise).
pub fn misfit(observed: &[f64], predicted: &[f64], reference: &[f64]) -> f64 {
    let mean = reference.iter().sum::<f64>() / reference.len().max(1) as f64;
    let mut d: Vec<f64> = observed
        .iter()
        .zip(predicted)
        .zip(reference)
        .filter(|(_, &r)| r > 0.01 * mean)
        .map(|((&o, &p), _)| (o.max(1e-9).ln() - p.max(1e-9).ln()).abs())
        .collect();
    if d.is_empty() {
        return 0.0;
    }
    d.sort_by(f64::total_cmp);
    let k = d.len();
    if k % 2 == 1 {
        d[k / 2]
    } else {
        0.5 * (d[k / 2 - 1] + d[k / 2])
    }
}

/// The share of the no-mistake misfit a mistake must stay below to be named.
pub const MATCH_SHARE: f64 = 0.5;

/// Tries each applicable mistake against the observed block ratios.
pub fn diagnose(r: &Reference, observed: &Observed, fail: &[bool]) -> Result<Diagnosis> {
    let y: Vec<f64> = r
        .means
        .iter()
        .map(|m| m.iter().sum::<f64>() / m.len() as f64)
        .collect();
    let observed: Vec<f64> = observed
        .means
        .iter()
        .zip(&y)
        .map(|(x, &ym)| {
            let xm = x.iter().sum::<f64>() / x.len() as f64;
            if ym > 0.0 {
                xm / ym
            } else {
                1.0
            }
        })
        .collect();
    let failing_mean = |v: &[f64]| {
        let (s, n) = v
            .iter()
            .zip(fail)
            .filter(|(_, &f)| f)
            .fold((0.0, 0), |(s, n), (v, _)| (s + v, n + 1));
        s / n.max(1) as f64
    };
    let estimator = r.settings.photons.estimator;
    let mut candidates = vec![Candidate {
        key: "none".into(),
        name: "no mistake (photonscope's own estimator)".into(),
        misfit: r6(misfit(&observed, &vec![1.0; y.len()], &y)),
        predicted_ratio: 1.0,
    }];
    for (m, means) in r.mistake_means()? {
        let pred: Vec<f64> = means
            .iter()
            .zip(&y)
            .map(|(&c, &ym)| if ym > 0.0 { c / ym } else { 1.0 })
            .collect();
        candidates.push(Candidate {
            key: m.key().into(),
            name: m.name(estimator).into(),
            misfit: r6(misfit(&observed, &pred, &y)),
            predicted_ratio: r6(failing_mean(&pred)),
        });
    }
    let none = candidates[0].misfit;
    candidates.sort_by(|a, b| a.misfit.total_cmp(&b.misfit));
    let best = candidates
        .iter()
        .find(|c| c.key != "none")
        .filter(|c| c.misfit < MATCH_SHARE * none)
        .cloned();
    let sentence = match &best {
        Some(c) => format!(
            "the failing blocks look like {}: photonscope with that mistake planted predicts block ratios within {:.1}% (median) of the images', against {:.1}% for no mistake; observed ratio over the failing blocks {}, predicted {}",
            c.name,
            100.0 * (c.misfit.exp() - 1.0),
            100.0 * (none.exp() - 1.0),
            r6(failing_mean(&observed)),
            c.predicted_ratio
        ),
        None => format!(
            "no classic mistake explains the failing blocks better than half the misfit of no mistake ({:.1}%): look at the failing surfaces with `photonscope explain`",
            100.0 * (none.exp() - 1.0)
        ),
    };
    Ok(Diagnosis {
        mistake: best.as_ref().map(|c| c.name.clone()),
        key: best.map(|c| c.key),
        sentence,
        candidates,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_misfit_is_the_median_log_distance_over_lit_blocks() {
        let o = [0.5, 0.5, 0.55, 0.45, 9.0];
        let ref_ = [1.0, 1.0, 1.0, 1.0, 0.001];
        let half = misfit(&o, &[0.5; 5], &ref_);
        assert!(half < 0.06, "{half}");
        let none = misfit(&o, &[1.0; 5], &ref_);
        assert!((none - 2f64.ln()).abs() < 0.1, "{none}");
    }
}
