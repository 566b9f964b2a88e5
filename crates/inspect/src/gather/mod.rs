//! One photon-map estimate as the debugger shows it (Jensen, equation 7.6): the
//! search, what it refused and why, the photons it used and the formula with its
//! numbers. explain's text and JSON, the gather figures' captions and the page all
//! render this one model; the formula is worded here and nowhere else.

mod origins;
pub(crate) use origins::percent;

pub use origins::{PhotonOrigin, PhotonOrigins, PhotonSource};

use super::text::{count_of, ordinal, plural, Names};
use super::values::{c3, sum3, t3, v3, Num, Num3};
use photonscope_core::photon::{Bound, MapKind};
use photonscope_core::record::GatherRecord;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use std::f32::consts::PI;

/// The photons a search refused within r, by reason.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Refused {
    /// Arriving from behind the surface (ω_i · n ≤ 0).
    pub behind: u32,
    /// Stored on a surface whose normal disagrees with this one's.
    pub normal: u32,
    /// Of the classes this estimate leaves to another term (direct, caustic).
    pub excluded: u32,
}

/// One photon of the estimate, with its share of the sum.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct UsedPhoton {
    /// Its index among the map's stored photons (photons.json).
    pub photon: u32,
    /// Its emission index (`trace --photon`).
    pub emission: u32,
    /// Its kd-tree node.
    pub heap_index: u32,
    /// Distance from the gather point.
    pub distance: Num,
    /// Incoming direction ω_i (towards the surface's outside).
    pub wi: Num3,
    /// Power Φ_p.
    pub power: Num3,
    /// f_r(ω_i, ω_o).
    pub brdf: Num3,
    /// Filter weight w (1 without a filter).
    pub weight: Num,
    /// f_r · Φ_p · w.
    pub contribution: Num3,
    /// Percentage of the sum (channels summed).
    pub share: Num,
    /// The command that traces this photon again.
    pub trace: String,
    /// The surface of the bounce that sent it here, or the light (empty: not traced).
    #[serde(skip_serializing_if = "String::is_empty")]
    pub sent_by: String,
    /// Its path class, L D D, L D+ D, L S+ D, ... (runs of one kind written once with
    /// `+`; empty: not traced).
    #[serde(skip_serializing_if = "String::is_empty")]
    pub path: String,
}

/// The estimate's formula (Jensen, equation 7.6): its symbols, every factor, and the
/// result. The sum is divided by π r² (2π r² under the seed's planted mistake) and
/// multiplied by (n−1)/n (the unbiased estimator) and by the filter's normalisation.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Formula {
    /// π r² (or 2π r²), the area the sum is divided by.
    pub area: Num,
    /// The formula with its numbers, in one line.
    pub text: String,
    /// The same arithmetic one step a line (the gather figure's inset).
    pub lines: Vec<String>,
}

impl Formula {
    /// The formula of a recorded estimate, from its rounded numbers.
    pub fn of(g: &GatherRecord) -> Self {
        let (sum, estimate) = (c3(g.sum), c3(g.estimate));
        let (r, area) = (Num::new(g.r), Num::new(g.disc * PI * g.r * g.r));
        // The disc's area as the method wrote it: π r², or the seed's 2π r².
        let pi = match g.disc {
            1.0 => "π".to_string(),
            d if d.fract() == 0.0 => format!("{}π", d as u32),
            d => format!("{}π", Num::new(d)),
        };
        let (factor, norm) = (Num::new(g.estimator_factor), Num::new(g.filter_norm));
        let mut symbols = String::new();
        let mut values = String::new();
        let mut lines = vec![
            format!("n = {}, found {}", g.n_wanted, g.found),
            format!("Σ f_r·Φ_p·w = {}", t3(&sum)),
            format!("{pi} r² = {pi} × {r}² = {area}"),
        ];
        if factor.get() != 1.0 {
            symbols.push_str(" × (n−1)/n");
            values.push_str(&format!(" × {factor}"));
            lines.push(format!("× (n−1)/n = {factor}"));
        }
        if norm.get() != 1.0 {
            symbols.push_str(" × filter normalisation");
            values.push_str(&format!(" × {norm}"));
            lines.push(format!("× filter normalisation {norm}"));
        }
        lines.push(format!("L = Σ f_r·Φ_p·w / ({pi} r²){symbols} ="));
        lines.push(format!("   {}", t3(&estimate)));
        let text = format!(
            "L = Σ f_r·Φ_p·w / ({pi} r²){symbols} = {} / ({pi} × {r}²){values} = {} / {area}{values} = {}",
            t3(&sum),
            t3(&sum),
            t3(&estimate)
        );
        Formula { area, text, lines }
    }
}

/// What a table of photons needs of [`Names`]: whether its photons can be traced again
/// (they are photonscope's own) and the line above it; the explain model carries both,
/// so a saved answer prints its tables as the run did.
#[derive(Clone, Debug)]
pub struct PhotonTableNames {
    /// Whether `photonscope trace` follows the photons again (not another program's).
    pub traceable: bool,
    /// The line above the table: how to trace them, or why they cannot be.
    pub note: String,
}

impl PhotonTableNames {
    /// The table's names for a run's `names`.
    pub fn of(names: &Names) -> Self {
        PhotonTableNames {
            traceable: names.traceable(),
            note: names.trace_note(),
        }
    }

    /// The heading of the table's last column ([`Names::trace_column`]).
    fn column(&self) -> &'static str {
        if self.traceable {
            "trace flags"
        } else {
            ""
        }
    }

    /// The flags that pick a photon ([`Names::trace_flags`]).
    fn flags(&self, map: MapKind, emission: u32) -> String {
        if !self.traceable {
            return String::new();
        }
        format!("--map {} --photon {emission}", map.name())
    }
}

/// One photon-map estimate (explain's `gather` event).
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GatherView {
    /// The map searched: `global` or `caustic`.
    #[serde(rename = "map")]
    pub kind: MapKind,
    /// Photons in the map.
    pub map_photons: usize,
    /// The gather point.
    pub point: Num3,
    /// The surface normal there.
    pub normal: Num3,
    /// Photons asked for.
    pub n: usize,
    /// The maximum radius.
    pub max_radius: Num,
    /// The radius the estimate divides by.
    pub r: Num,
    /// Photons used.
    pub found: usize,
    /// What ended the search: `n` (n reached) or `radius` (maximum radius).
    pub bound: Bound,
    /// Photons within r refused, by reason.
    pub rejected: Refused,
    /// Admissible photons the search held for a while and pushed out for nearer ones.
    pub evicted: u32,
    /// Admissible photons between r and the maximum radius.
    pub beyond_r: u32,
    /// (n−1)/n for the unbiased estimator, else 1.
    pub estimator_factor: Num,
    /// The filter's normalisation (1 without a filter); the sum is multiplied by it.
    pub filter_norm: Num,
    /// Σ f_r · Φ_p · w.
    pub sum: Num3,
    /// The radiance estimate L.
    pub estimate: Num3,
    /// The formula with its numbers.
    pub formula: Formula,
    /// The search in sentences: what was asked, where it stopped, what was refused.
    pub search: Vec<String>,
    /// The photons used, nearest first.
    pub photons: Vec<UsedPhoton>,
    /// The photons by where they came from (absent for another program's photons,
    /// which photonscope cannot trace, and for an estimate that used none).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub origins: Option<Box<PhotonOrigins>>,
}

impl GatherView {
    /// The view of a recorded estimate; `names` names its photons.
    pub fn of(g: &GatherRecord, names: &Names) -> Self {
        let total = g.estimate.element_sum().max(f32::MIN_POSITIVE);
        let photons = g
            .photons
            .iter()
            .map(|p| {
                let (stored, emission) = names.photon(g.map, p.index);
                UsedPhoton {
                    photon: stored,
                    emission,
                    heap_index: p.index,
                    distance: Num::new(p.dist),
                    wi: v3(p.wi),
                    power: c3(p.power),
                    brdf: c3(p.brdf),
                    weight: Num::new(p.weight),
                    contribution: c3(p.contribution),
                    share: Num::new(p.contribution.element_sum() / total * 100.0),
                    trace: names.trace_command(g.map, emission),
                    sent_by: String::new(),
                    path: String::new(),
                }
            })
            .collect();
        let mut v = GatherView {
            kind: g.map,
            map_photons: g.map_photons,
            point: v3(g.p),
            normal: v3(g.n),
            n: g.n_wanted,
            max_radius: Num::new(g.max_radius),
            r: Num::new(g.r),
            found: g.found,
            bound: g.bound,
            rejected: Refused {
                behind: g.rejected_behind,
                normal: g.rejected_normal,
                excluded: g.rejected_excluded,
            },
            evicted: g.evicted,
            beyond_r: g.beyond_r,
            estimator_factor: Num::new(g.estimator_factor),
            filter_norm: Num::new(g.filter_norm),
            sum: c3(g.sum),
            estimate: c3(g.estimate),
            formula: Formula::of(g),
            search: Vec::new(),
            photons,
            origins: None,
        };
        v.search = v.search_text(g.map, g.bound);
        v
    }

    /// The map's name as a phrase ("global map").
    fn map_phrase(map: MapKind) -> &'static str {
        match map {
            MapKind::Global => "global map",
            MapKind::Caustic => "caustic map",
        }
    }

    /// The search in sentences.
    fn search_text(&self, map: MapKind, bound: Bound) -> Vec<String> {
        let mut out = vec![format!(
            "{}: looking for the n = {} nearest photons within the maximum radius {}",
            Self::map_phrase(map),
            self.n,
            self.max_radius
        )];
        let stop = match bound {
            Bound::Count => format!(
                "n reached: r is the distance to the {} photon",
                ordinal(self.found as u64)
            ),
            Bound::Radius => format!(
                "only {} within the maximum radius: r is the maximum radius",
                plural(self.found as u64, "photon")
            ),
        };
        out.push(format!(
            "  found {}, r = {} ({stop})",
            plural(self.found as u64, "photon"),
            self.r
        ));
        out.push(format!(
            "  refused within r: {} arriving from behind the surface, {} whose surface normal disagrees, {} of the classes counted elsewhere (direct/caustic)",
            self.rejected.behind, self.rejected.normal, self.rejected.excluded
        ));
        if bound == Bound::Count {
            out.push(format!(
                "  beyond r: {} between r and the maximum radius; the search held {} of them for a while and pushed {} out for nearer photons",
                count_of(self.beyond_r, "admissible photon lies", "admissible photons lie"),
                self.evicted,
                if self.evicted == 1 { "it" } else { "them" }
            ));
        }
        if self.found == 0 {
            out.push("  no photons: the estimate is 0".to_string());
        }
        out
    }

    /// The photons' table as text lines: at most `rows` rows, then a count of the rest.
    pub fn table_text(&self, names: &PhotonTableNames, rows: usize) -> Vec<String> {
        if self.found == 0 {
            return Vec::new();
        }
        let mut out = vec![
            format!("  {}", names.note),
            format!(
                "  {:>4} {:>8} {:>9} {:>9}  {:<26} {:<26} {:<26} {:>6}  {:<28} {:>6}  {}",
                "rank",
                "photon",
                "emission",
                "distance",
                "incoming direction wi",
                "power",
                "f_r",
                "weight",
                "contribution",
                "share",
                names.column()
            )
            .trim_end()
            .to_string(),
        ];
        let map = self.kind;
        for (i, p) in self.photons.iter().take(rows).enumerate() {
            out.push(
                format!(
                    "  {:>4} {:>8} {:>9} {:>9}  {:<26} {:<26} {:<26} {:>6}  {:<28} {:>5.1}%  {}",
                    i + 1,
                    p.photon,
                    p.emission,
                    // Rounded numbers print their digits whole: pad the text.
                    p.distance.to_string(),
                    t3(&p.wi),
                    t3(&p.power),
                    t3(&p.brdf),
                    p.weight.to_string(),
                    t3(&p.contribution),
                    p.share.get(),
                    names.flags(map, p.emission)
                )
                .trim_end()
                .to_string(),
            );
        }
        if self.photons.len() > rows {
            out.push(format!(
                "  ... {} (--rows to show them)",
                count_of(
                    (self.photons.len() - rows) as u64,
                    "more photon",
                    "more photons"
                )
            ));
        }
        out
    }

    /// The whole estimate as text lines: search, table, formula.
    pub fn lines(&self, names: &PhotonTableNames, rows: usize) -> Vec<String> {
        let mut out = self.search.clone();
        if self.found > 0 {
            out.extend(self.table_text(names, rows));
            out.push(format!("  {}", self.formula.text));
        }
        if let Some(o) = &self.origins {
            out.extend(o.lines().iter().map(|l| format!("  {l}")));
        }
        out
    }

    /// The sum of the estimate's channels.
    pub fn estimate_sum(&self) -> f64 {
        sum3(&self.estimate)
    }
}
