//! How far a number of a new run may lie from the recorded one: a rule for each kind of
//! field, from what the estimator's noise allows.
//!
//! A tolerance is k standard deviations σ of the field's noise plus one unit of the
//! last digit kept (rounding.rs). k is one number for the whole check, chosen by
//! Bonferroni's rule so that a run of the same estimator with other random numbers
//! (another `--seed`) fails by chance in at most 1 check in 1,000: k = Φ⁻¹(1 − α/2M)
//! with α = 0.001 and M the numbers compared. The rules (docs/dumps.md, "Snapshots of
//! your own scenes"):
//!
//! | field | σ | why |
//! |---|---|---|
//! | the seed (`--seed` on the check) | not judged | another sample of the same estimator: the way to see the tolerances hold |
//! | settings, strings, the image's size | exact | no random number decides them |
//! | the eye pass's geometry (`hit[i]`, `position[i]`) | exact for the same seed, not judged for another | a pixel's sample point is drawn from the seed's stream |
//! | pixels that meet a diffuse surface or search a map (`diffuse_hits`, `searched`, `bound_n`, `bound_radius`) | √max(a, b, 1) | a count of pixels |
//! | stored photon counts (`stored`, `stored_direct`, `stored_caustic`) | √(N_s · max(1, N_s/N_e)) | a sum over N_e emitted paths of how many times each was stored; Russian roulette makes each path's count geometric, whose variance is at most its mean times N_s/N_e |
//! | stored power (`stored_power[c]`) | max(a, b)/√N_e | a total over N_e emitted paths, each path's stored power one random draw with a coefficient of variation below 1 |
//! | a pixel's estimate (`estimate[i][c]`) | max(a, b)/√n | Jensen's estimate from n photons has a relative error of about 1/√n (n = the smaller `found[i]` of the two, at least 1) |
//! | a pixel's radius (`r[i]`) | max(a, b)/(2√n) | r² ∝ n/density, so r's relative error is half the density's |
//! | a pixel's count (`found[i]`) | √max(a, b, 1) | the photons in a disc are a Poisson count |
//! | the gather's summaries (`summary.r`, `found`, `estimate_mean`, `bound_n`, ...) | as the pixel's, with n = `found.mean` | as loose as one pixel: the pixels share photons, so their mean is no less noisy than one of them in general |
//! | the kd-tree (kdtree.json), the photon lists, the cache's records | exact when the photon sets are identical, not judged otherwise | the tree and the records follow from the photons, which are judged by their counts and totals; one photon is one random draw and has no tolerance |
//! | render.png's pixels (linear light) | max(a, b)/√n, n = the gather's n, plus half an 8-bit step | the noisiest term of a photon-mapping pixel; final gathering averages many such estimates, so this is loose for it |
//! | anything else | exact | |

use serde_json::Value;

/// One step of a path into a JSON file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Step<'a> {
    /// A key of an object.
    Key(&'a str),
    /// An index into a list.
    Index(usize),
}

/// What the rules say about one field.
#[derive(Clone, Debug, PartialEq)]
pub enum Rule {
    /// Equal as written.
    Exact(&'static str),
    /// Within k σ (plus the last digit).
    Noise {
        /// The standard deviation of the field's noise.
        sigma: f64,
        /// The formula with its numbers, for the report.
        why: String,
    },
    /// Not judged, for this reason.
    Unjudged(&'static str),
}

/// What a rule needs beyond the field itself: both runs' whole file and whether the two
/// photon sets are identical.
pub struct Context<'a> {
    /// The file's name (photons.json, ...).
    pub file: &'a str,
    /// The recorded file.
    pub old: &'a Value,
    /// The new run's file.
    pub new: &'a Value,
    /// photons.json's photons are the same in both runs.
    pub photons_identical: bool,
    /// Both runs have the same seed (so that the pixels' samples are the same).
    pub same_seed: bool,
}

/// Why a list of random draws is not judged one element at a time.
const SAMPLES: &str =
    "follows from the photons, which differ: judged through photons.json's counts and totals";

fn at<'v>(v: &'v Value, path: &[Step]) -> Option<&'v Value> {
    path.iter().try_fold(v, |v, s| match s {
        Step::Key(k) => v.get(k),
        Step::Index(i) => v.get(i),
    })
}

fn number(v: &Value, path: &[Step]) -> f64 {
    at(v, path).and_then(Value::as_f64).unwrap_or(0.0)
}

impl Context<'_> {
    /// The larger of the field at `path` in the two runs.
    fn both_max(&self, path: &[Step]) -> f64 {
        number(self.old, path).max(number(self.new, path))
    }

    fn both_min(&self, path: &[Step]) -> f64 {
        number(self.old, path).min(number(self.new, path))
    }

    /// Exact when the photon sets are identical, not judged otherwise.
    fn derived(&self) -> Rule {
        if self.photons_identical {
            Rule::Exact("the photon sets are identical, so what follows from them is too")
        } else {
            Rule::Unjudged(SAMPLES)
        }
    }

    /// The rule for the field at `path` whose values are `ab` (`None` for a list or
    /// object that differs in its shape).
    pub fn rule(&self, path: &[Step], ab: Option<(f64, f64)>) -> Rule {
        let key = |i: usize| match path.get(i) {
            Some(Step::Key(k)) => *k,
            _ => "",
        };
        let (a, b) = ab.unwrap_or((0.0, 0.0));
        let big = a.abs().max(b.abs());
        match self.file {
            "photons.json" => {
                let map = key(0);
                let emitted = self.both_max(&[Step::Key(map), Step::Key("emitted")]).max(1.0);
                match key(1) {
                    "stored" | "stored_direct" | "stored_caustic" => {
                        let stored = big;
                        let var = stored * (stored / emitted).max(1.0);
                        Rule::Noise {
                            sigma: var.sqrt(),
                            why: format!(
                                "√(N_s·max(1, N_s/N_e)), N_s = {stored}, N_e = {emitted}: Russian roulette's spread"
                            ),
                        }
                    }
                    "stored_power" => Rule::Noise {
                        sigma: big / emitted.sqrt(),
                        why: format!("max/√N_e, N_e = {emitted} emitted photons"),
                    },
                    "listed" | "every" | "photons" => self.derived(),
                    _ => Rule::Exact("a setting or a fact of the scene"),
                }
            }
            "kdtree.json" => match key(1) {
                "" | "bytes_per_photon" | "listing" => Rule::Exact("the layout"),
                _ => self.derived(),
            },
            "cache.json" => match key(0) {
                "records" => self.derived(),
                "passes" if key(2) == "records" => Rule::Noise {
                    sigma: big.max(1.0).sqrt(),
                    why: "√max(a, b): the records a pass places are a count".into(),
                },
                _ => Rule::Exact("a setting or the eye pass's geometry"),
            },
            "gather.json" => self.gather_rule(path, big),
            "manifest.json" if key(1) == "photons" && key(2) == "seed" => Rule::Unjudged(
                "another seed is another sample of the same estimator: the results are judged within its noise",
            ),
            "manifest.json" => Rule::Exact("a setting"),
            _ => Rule::Exact("no rule for this file: exact"),
        }
    }

    fn gather_rule(&self, path: &[Step], big: f64) -> Rule {
        let key = |i: usize| match path.get(i) {
            Some(Step::Key(k)) => *k,
            _ => "",
        };
        let map = key(0);
        let geometry = || {
            if self.same_seed {
                Rule::Exact("the eye pass's geometry uses no photon")
            } else {
                Rule::Unjudged("another seed puts the pixel's sample elsewhere in the pixel")
            }
        };
        if map != "global" && map != "caustic" {
            return match key(0) {
                "summary" if key(1) == "diffuse_hits" => Rule::Noise {
                    sigma: big.max(1.0).sqrt(),
                    why: "√max(a, b): the pixels whose sample meets a diffuse surface are a count"
                        .into(),
                },
                "hit" | "position" => geometry(),
                _ => Rule::Exact("the image's layout"),
            };
        }
        let pixel = match path.get(2) {
            Some(Step::Index(i)) => Some(*i),
            _ => None,
        };
        // n: the photons behind the value (the smaller of the two runs', at least 1).
        let n = match pixel {
            Some(i) => self
                .both_min(&[Step::Key(map), Step::Key("found"), Step::Index(i)])
                .max(1.0),
            None => self
                .both_min(&[
                    Step::Key(map),
                    Step::Key("summary"),
                    Step::Key("found"),
                    Step::Key("mean"),
                ])
                .max(1.0),
        };
        let relative = |what: &str| Rule::Noise {
            sigma: big / n.sqrt(),
            why: format!("max/√n, n = {n} photons{what}"),
        };
        let count = || Rule::Noise {
            sigma: big.max(1.0).sqrt(),
            why: "√max(a, b): a Poisson count".into(),
        };
        match (key(1), pixel) {
            ("estimate", Some(_)) => relative(" found"),
            ("r", Some(_)) => Rule::Noise {
                sigma: big / (2.0 * n.sqrt()),
                why: format!("max/(2√n), n = {n} photons found"),
            },
            ("found", Some(_)) => count(),
            ("bound", Some(_)) => Rule::Unjudged(
                "a pixel's bound flips where the count and the radius limits cross: judged by the summary's bound_n and bound_radius",
            ),
            ("summary", None) => match key(2) {
                "searched" | "bound_n" | "bound_radius" => count(),
                "r" => Rule::Noise {
                    sigma: big / (2.0 * n.sqrt()),
                    why: format!("max/(2√n), n = found.mean = {n}"),
                },
                _ => relative(" (found.mean)"),
            },
            _ => geometry(),
        }
    }
}

/// Bonferroni's k for `m` numbers compared at a family-wise false-alarm rate `alpha`:
/// Φ⁻¹(1 − α/2m).
pub fn bonferroni_k(m: usize, alpha: f64) -> f64 {
    use statrs::distribution::{ContinuousCDF, Normal};
    let normal = Normal::new(0.0, 1.0).expect("the standard normal exists");
    normal.inverse_cdf(1.0 - alpha / (2.0 * m.max(1) as f64))
}

/// The family-wise false-alarm rate every check is held to.
pub const ALPHA: f64 = 0.001;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn k_grows_with_the_numbers_compared() {
        assert!((bonferroni_k(1, 0.05) - 1.959964).abs() < 1e-5);
        assert!((bonferroni_k(100_000, ALPHA) - 5.73).abs() < 0.01);
    }

    #[test]
    fn a_pixel_estimate_is_judged_by_the_photons_it_found() {
        let old = serde_json::json!({"global": {"found": [16, 3], "estimate": [[2.0, 1.0, 1.0]]}});
        let new = serde_json::json!({"global": {"found": [25, 0], "estimate": [[1.5, 1.0, 1.0]]}});
        let c = Context {
            file: "gather.json",
            old: &old,
            new: &new,
            photons_identical: false,
            same_seed: true,
        };
        let p = [
            Step::Key("global"),
            Step::Key("estimate"),
            Step::Index(0),
            Step::Index(0),
        ];
        match c.rule(&p, Some((2.0, 1.5))) {
            Rule::Noise { sigma, .. } => assert_eq!(sigma, 0.5),
            r => panic!("{r:?}"),
        }
        // A pixel with no photon in one run is judged as one photon.
        let p = [
            Step::Key("global"),
            Step::Key("estimate"),
            Step::Index(1),
            Step::Index(0),
        ];
        match c.rule(&p, Some((1.0, 0.0))) {
            Rule::Noise { sigma, .. } => assert_eq!(sigma, 1.0),
            r => panic!("{r:?}"),
        }
        let p = [Step::Key("hit"), Step::Index(0)];
        assert!(matches!(c.rule(&p, None), Rule::Exact(_)));
    }
}
