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
use photonscope_core::settings::{Estimator, Planted, Settings, SppmDirect, SURVIVAL_SCALE_UNIT};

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

    /// Whether photonscope offers the mistake for this method and scene: `Ok` when it
    /// plants it in every place the method evaluates it (see the module
    /// documentation), otherwise the sentence that says why not.
    pub fn offered(self, scene: &Scene, settings: &Settings) -> std::result::Result<(), String> {
        let m = method::get(settings.render.method);
        let name = m.name();
        if m.planted() != Planted::default() {
            return Err(format!(
                "not offered for {name}: the method plants the seed's mistakes itself"
            ));
        }
        let eye = m.shading(scene).eye;
        if eye == Eye::PathTrace || !(m.reads_global_map() || eye == Eye::SppmVisible) {
            return Err(format!(
                "not offered for {name}: it reads no photon map, so no photon-mapping mistake can happen in it"
            ));
        }
        let sppm = eye == Eye::SppmVisible;
        match self {
            Mistake::TwoPiR2 | Mistake::KdCos | Mistake::NoSurvivalDivision => Ok(()),
            Mistake::NMinusOne if sppm => Err(format!(
                "not offered for {name}: its estimate counts every photon within the pixel's radius, which no n-th photon sets"
            )),
            Mistake::NMinusOne => Ok(()),
            Mistake::CubeDirections => {
                if scene
                    .lights
                    .iter()
                    .any(|l| matches!(l, photonscope_core::light::Light::Point { .. }))
                {
                    Ok(())
                } else {
                    Err("not offered: the scene has no point light, and an area light's photons leave its surface by the cosine, not from a cube".to_string())
                }
            }
            Mistake::DirectTwice => match eye {
                Eye::Jensen => Ok(()),
                Eye::SppmVisible if settings.sppm.direct == SppmDirect::ShadowRays => Ok(()),
                Eye::SppmVisible => Err(format!(
                    "not offered for {name} --sppm-direct photons: direct light comes from the photons alone, with no shadow rays to count it again"
                )),
                _ => Err(format!(
                    "not offered for {name}: it reads direct light from the photons alone, with no shadow rays to count it again"
                )),
            },
            Mistake::SeedAsWritten if eye == Eye::GlobalMapAndAmbient => Ok(()),
            Mistake::SeedAsWritten => Err(format!(
                "not offered for {name}: the seed's pseudo-code is the seed method's"
            )),
        }
    }

    /// Whether the mistake is offered ([`Mistake::offered`]).
    pub fn applies(self, scene: &Scene, settings: &Settings) -> bool {
        self.offered(scene, settings).is_ok()
    }

    /// The renders that predict this mistake, each with the scene and settings that
    /// make it: one for a mistake of a fixed size; for a mistake with a free scale
    /// ([`Mistake::NoSurvivalDivision`]: the student's survival probability q), one at
    /// each of [`SURVIVAL_NODES`], with its q (q = 1 is the correct render).
    pub fn plants(self, scene: &Scene, settings: &Settings) -> Vec<(Option<f64>, Scene, Settings)> {
        if self == Mistake::NoSurvivalDivision {
            return SURVIVAL_NODES
                .iter()
                .map(|&q| {
                    let mut sc = scene.clone();
                    if q < 1.0 {
                        sc.planted.survival_scale =
                            Some((q * SURVIVAL_SCALE_UNIT as f64).round() as u16);
                    }
                    (Some(q), sc, settings.clone())
                })
                .collect();
        }
        let (sc, st) = self.plant(scene, settings);
        vec![(None, sc, st)]
    }

    /// The scene and settings that make this mistake (for the survival division,
    /// photonscope's own survival probability not divided by).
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

/// What photonscope rendered for one mistake: each render set's scale (`None` for a
/// mistake of a fixed size) and block means.
pub struct Prediction {
    /// The mistake.
    pub mistake: Mistake,
    /// Its render sets, in the order of [`Mistake::plants`].
    pub renders: Vec<(Option<f64>, Vec<f64>)>,
}

/// The student's survival probabilities q at which the survival division's renders are
/// made: the image is a polynomial in q (a photon of depth d carries q^d of its power,
/// and every estimate is linear in the powers), so its cubic through these four
/// renders (made with the same seeds, so their noise is shared) predicts any q between.
pub const SURVIVAL_NODES: [f64; 4] = [0.1, 0.4, 0.7, 1.0];

/// The values of q tried in the fit: 0.05 to 1 in steps of 0.01.
pub fn survival_grid() -> impl Iterator<Item = f64> {
    (5..=100).map(|k| k as f64 / 100.0)
}

/// A mistake with a fitted scale is named over one of a fixed size only when its misfit
/// is below this share of the fixed one's: with its free parameter it can always fit the
/// noise a little better. Under final gathering without caustics the two are close
/// (docs/check.md, "The diagnosis"): 2π r² halves every photon's light, a survival
/// probability q scales a photon of depth d by q^d, and the eye sees photons only at the
/// ends of gather rays, where most have depth 1. Measured on the Cornell box at 48×48
/// under jensen's defaults (tests/check_mistakes.rs): a 2π r² student's misfit 0.008
/// against 0.007 for the survival division at q = 0.67; a student at q = 0.5 or 0.8,
/// 0.006–0.007 against 0.039–0.043 for 2π r².
pub const FREE_SCALE_MARGIN: f64 = 0.75;

/// Lagrange's polynomial through `nodes` (q, value) at `q`.
pub fn interpolate(nodes: &[(f64, f64)], q: f64) -> f64 {
    let mut sum = 0.0;
    for (i, &(qi, vi)) in nodes.iter().enumerate() {
        let mut l = 1.0;
        for (j, &(qj, _)) in nodes.iter().enumerate() {
            if i != j {
                l *= (q - qj) / (qi - qj);
            }
        }
        sum += l * vi;
    }
    sum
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
        scale: None,
    }];
    for p in r.mistake_means()? {
        let m = p.mistake;
        let ratio = |means: &[f64], base: &[f64]| -> Vec<f64> {
            means
                .iter()
                .zip(base)
                .map(|(&c, &b)| if b > 0.0 { c / b } else { 1.0 })
                .collect()
        };
        let (pred, scale) = match p.renders.as_slice() {
            [(None, means)] => (ratio(means, &y), None),
            nodes => {
                // The free scale: each block's ratio to the q = 1 render of the same
                // seeds, interpolated in q, and the q whose ratios fit best.
                let one = &nodes.last().expect("the q = 1 render").1;
                let at = |q: f64| -> Vec<f64> {
                    let means: Vec<f64> = (0..y.len())
                        .map(|b| {
                            let pts: Vec<(f64, f64)> = nodes
                                .iter()
                                .map(|(s, v)| (s.unwrap_or(1.0), v[b]))
                                .collect();
                            interpolate(&pts, q)
                        })
                        .collect();
                    ratio(&means, one)
                };
                let (q, _) = survival_grid()
                    .map(|q| (q, misfit(&observed, &at(q), &y)))
                    .fold(
                        (1.0, f64::INFINITY),
                        |best, c| if c.1 < best.1 { c } else { best },
                    );
                (at(q), Some(q))
            }
        };
        candidates.push(Candidate {
            key: m.key().into(),
            name: m.name(estimator).into(),
            misfit: r6(misfit(&observed, &pred, &y)),
            predicted_ratio: r6(failing_mean(&pred)),
            scale,
        });
    }
    let none = candidates[0].misfit;
    candidates.sort_by(|a, b| a.misfit.total_cmp(&b.misfit));
    let best = choose(&candidates, none).cloned();
    let named = |c: &Candidate| match c.scale {
        Some(q) => format!(
            "{} (the student's survival probability fitted as q = {} at every bounce)",
            c.name,
            r6(q)
        ),
        None => c.name.clone(),
    };
    let sentence = match &best {
        Some(c) => format!(
            "the failing blocks look like {}: photonscope with that mistake planted predicts block ratios within {:.1}% (median) of the images', against {:.1}% for no mistake; observed ratio over the failing blocks {}, predicted {}{}",
            named(c),
            super::report::misfit_percent(c.misfit),
            super::report::misfit_percent(none),
            r6(failing_mean(&observed)),
            c.predicted_ratio,
            rival(&candidates, c, none)
        ),
        None => format!(
            "no classic mistake explains the failing blocks better than half the misfit of no mistake ({:.1}%): look at the failing surfaces with `photonscope explain`",
            super::report::misfit_percent(none)
        ),
    };
    let not_offered = Mistake::ALL
        .iter()
        .filter_map(|m| {
            m.offered(r.scene, r.settings)
                .err()
                .map(|reason| super::report::NotOffered {
                    key: m.key().into(),
                    name: m.name(estimator).into(),
                    reason,
                })
        })
        .collect();
    Ok(Diagnosis {
        mistake: best.as_ref().map(named),
        key: best.map(|c| c.key),
        sentence,
        candidates,
        not_offered,
    })
}

/// The candidate named, from `candidates` sorted by misfit: the best fit among the
/// mistakes, a fitted one counted at its misfit over [`FREE_SCALE_MARGIN`] against the
/// fixed ones, when it is below [`MATCH_SHARE`] of the misfit `none` of no mistake.
fn choose(candidates: &[Candidate], none: f64) -> Option<&Candidate> {
    let rank = |c: &Candidate| match c.scale {
        Some(_) => c.misfit / FREE_SCALE_MARGIN,
        None => c.misfit,
    };
    candidates
        .iter()
        .filter(|c| c.key != "none")
        .min_by(|a, b| rank(a).total_cmp(&rank(b)))
        .filter(|c| c.misfit < MATCH_SHARE * none)
}

/// The sentence's last clause when another mistake fits about as well as the one named
/// (within [`FREE_SCALE_MARGIN`]): images alone hardly tell the two apart.
fn rival(candidates: &[Candidate], named: &Candidate, none: f64) -> String {
    let close = candidates.iter().find(|c| {
        c.key != "none"
            && c.key != named.key
            && c.misfit < MATCH_SHARE * none
            && c.misfit * FREE_SCALE_MARGIN <= named.misfit
    });
    match close {
        Some(c) => format!(
            "; {} fits about as well (misfit {}), and images alone hardly tell them apart: `photonscope check --photon-map` compares the photons' powers",
            match c.scale {
                Some(q) => format!("{} with q = {}", c.name, r6(q)),
                None => c.name.clone(),
            },
            c.misfit
        ),
        None => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A block's value is a polynomial in q (q^d for a photon of depth d): the cubic
    /// through the four survival nodes is exact up to depth 3.
    #[test]
    fn the_cubic_through_the_survival_nodes_is_exact_to_depth_three() {
        let block = |q: f64| 0.6 + 0.25 * q + 0.1 * q * q + 0.05 * q * q * q;
        let nodes: Vec<(f64, f64)> = SURVIVAL_NODES.iter().map(|&q| (q, block(q))).collect();
        for q in survival_grid() {
            assert!((interpolate(&nodes, q) - block(q)).abs() < 1e-12, "{q}");
        }
        // Depth 4 is no longer exact, but close: 0.025 q⁴ off by at most 0.2%.
        let deep = |q: f64| block(q) + 0.025 * q.powi(4);
        let nodes: Vec<(f64, f64)> = SURVIVAL_NODES.iter().map(|&q| (q, deep(q))).collect();
        for q in survival_grid() {
            assert!((interpolate(&nodes, q) / deep(q) - 1.0).abs() < 2e-3, "{q}");
        }
    }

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
