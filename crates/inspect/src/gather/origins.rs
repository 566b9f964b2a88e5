//! Where a photon-map estimate's light came from: its photons grouped by the bounce
//! that sent each one to the gather point (the surface of the hit before the one that
//! stored it, or the light for a photon that came straight from it) and by its path
//! class (L D D, L S D, ...), with each group's share of the estimate.
//! The shares of a channel add up to 1. What sent a photon is found by tracing it again
//! (explain's `photon_origins`); this module only holds and words the result.

use super::GatherView;
use crate::text::{plural, sig};
use crate::values::{c3, t3, Num3};
use photonscope_core::material::Rgb;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Where one photon of an estimate came from.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct PhotonSource {
    /// The surface of the bounce that sent it here ("light 0 (area light)" when it came
    /// straight from a light).
    pub sent_by: String,
    /// The object of that bounce (−1: the light).
    pub object: i64,
    /// Its path class: L, then D or S for each bounce (a run of two or more alike written
    /// once with `+`: L D+ D), then the D that stored it.
    pub path: String,
}

/// One group of an estimate's photons: those sent by one surface along one path class.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PhotonOrigin {
    /// The surface of the bounce that sent them here (or the light).
    pub sent_by: String,
    /// Its object (−1: they came straight from a light).
    pub object: i64,
    /// Their path class (L D D: light, a diffuse bounce on `sent_by`, stored here).
    pub path: String,
    /// Photons in the group.
    pub photons: u32,
    /// The sum of their terms of the estimate (as a photon's `contribution`).
    pub sum: Num3,
    /// The group's share of the estimate per channel (r, g, b): each channel's shares
    /// add up to 1 over the rows.
    pub share: Num3,
    /// The row in words.
    pub text: String,
}

/// An estimate's photons by where they came from, largest share first.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PhotonOrigins {
    /// The groups; their photons add up to the photons used.
    pub rows: Vec<PhotonOrigin>,
    /// The table's heading.
    pub text: String,
}

impl PhotonOrigins {
    /// The heading and the rows, as lines of text.
    pub fn lines(&self) -> Vec<String> {
        let mut out = vec![self.text.clone()];
        out.extend(self.rows.iter().map(|r| format!("  {}", r.text)));
        out
    }
}

/// A share as a percentage with three significant digits (both origin tables').
pub(crate) fn percent(x: f64) -> String {
    format!("{}%", sig(100.0 * x))
}

impl GatherView {
    /// Sets where each used photon came from (`sources`, one per photon in the table's
    /// order, with the photon's term of the estimate) and the table of origins.
    pub fn set_origins(&mut self, sources: Vec<(PhotonSource, Rgb)>) {
        let mut groups: Vec<(PhotonSource, u32, Rgb)> = Vec::new();
        let mut total = Rgb::ZERO;
        for (p, (src, term)) in self.photons.iter_mut().zip(sources) {
            p.sent_by = src.sent_by.clone();
            p.path = src.path.clone();
            total += term;
            match groups.iter_mut().find(|g| g.0 == src) {
                Some(g) => {
                    g.1 += 1;
                    g.2 += term;
                }
                None => groups.push((src, 1, term)),
            }
        }
        groups.sort_by(|a, b| {
            b.2.element_sum()
                .total_cmp(&a.2.element_sum())
                .then_with(|| a.0.cmp(&b.0))
        });
        let t = total.to_array();
        let rows = groups
            .into_iter()
            .map(|(src, n, l)| {
                let s = l.to_array();
                let k = |c: usize| if t[c] > 0.0 { s[c] / t[c] } else { 0.0 };
                let (sum, share) = (c3(l), c3(Rgb::new(k(0), k(1), k(2))));
                let text = format!(
                    "{} {} from {}: terms {}, {} of the red, {} of the green, {} of the blue",
                    plural(n, "photon"),
                    src.path,
                    src.sent_by,
                    t3(&sum),
                    percent(share[0].get()),
                    percent(share[1].get()),
                    percent(share[2].get())
                );
                PhotonOrigin {
                    sent_by: src.sent_by,
                    object: src.object,
                    path: src.path,
                    photons: n,
                    sum,
                    share,
                    text,
                }
            })
            .collect();
        self.origins = Some(Box::new(PhotonOrigins {
            rows,
            text: format!(
                "where the light came from: the {} used, by the bounce that sent each here (each photon traced again) and its path class, with their share of the estimate",
                plural(self.found as u64, "photon")
            ),
        }));
    }
}
