//! The model of one search (`photonscope query`): every step with its numbers and its
//! sentence, the counts, and the photons found. The text, `query --json`, `/api/query`,
//! the step pictures' notes and the page's stepper all render this model.

use super::outcome::TestOutcome;
use super::search::SearchOrder;
use crate::dump::model::Axis;
use crate::values::{Num, Num3};
use photonscope_core::photon::{Bound, MapKind};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// The data of one step; `step` names its kind.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[serde(tag = "step", rename_all = "snake_case")]
pub enum StepData {
    /// An interior node entered.
    Visit {
        /// Heap index.
        node: u32,
        /// Depth.
        depth: u32,
        /// Split axis (`x`, `y`, `z`).
        axis: Axis,
        /// Split coordinate.
        split: Num,
        /// δ = query coordinate − split.
        delta: Num,
        /// The child searched first.
        first: u32,
    },
    /// A far child kept for later.
    Defer {
        /// The child.
        node: u32,
        /// Its squared distance bound (plane distance in the book's order, cell
        /// distance in the renderer's).
        d2: Num,
    },
    /// The book's order: back from the near child, the deferred far child is searched
    /// after all, its plane distance² being below d² as the near child left it.
    Resume {
        /// The child.
        node: u32,
        /// Photons in its subtree.
        photons: usize,
        /// Its plane distance².
        bound_d2: Num,
        /// The squared radius it was compared with.
        r2: Num,
    },
    /// A subtree skipped.
    Prune {
        /// Root of the skipped subtree.
        node: u32,
        /// Photons in it.
        photons: usize,
        /// Its squared distance bound.
        bound_d2: Num,
        /// The squared radius it was compared with.
        r2: Num,
    },
    /// The subtree of a node read level by level (the renderer's last levels).
    Scan {
        /// The subtree's root.
        node: u32,
        /// Photons in it.
        photons: usize,
    },
    /// A photon tested.
    Consider {
        /// Heap index (kd-tree node) or, for SPPM, the index among the iteration's photons.
        node: u32,
        /// Squared distance.
        d2: Num,
        /// `outside`, `inserted`, `inserted_evicting` or `rejected_` + the reason.
        outcome: TestOutcome,
        /// The photon pushed out (−1: none).
        evicted: i64,
        /// Squared radius after the test.
        r2: Num,
    },
}

/// One step: its data, its indentation (the node's depth) and its sentence.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct StepView {
    /// The step's data.
    #[serde(flatten)]
    pub data: StepData,
    /// Depth of the node it concerns, for indentation.
    pub indent: u32,
    /// The step in a sentence.
    pub text: String,
}

/// How often each thing happened.
#[derive(Clone, Debug, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Counts {
    /// Interior nodes entered.
    pub visits: usize,
    /// Photons tested.
    pub tested: usize,
    /// Tested photons not closer than the radius at the time.
    pub outside: usize,
    /// Tested photons refused by the surface test.
    pub refused: usize,
    /// Photons taken into the heap.
    pub inserted: usize,
    /// Of which pushed out later by nearer ones.
    pub evicted: usize,
    /// Subtrees skipped.
    pub pruned: usize,
    /// Far children deferred.
    pub deferred: usize,
    /// Deferred far children searched after all (the book's order).
    pub resumed: usize,
    /// Subtrees read level by level.
    pub scanned: usize,
    /// Photons of the map never looked at.
    pub never_looked_at: usize,
}

/// One photon found.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FoundPhoton {
    /// Its kd-tree node (SPPM: its index among the iteration's photons).
    pub node: u32,
    /// Its stored index.
    pub photon: u32,
    /// Its emission index.
    pub emission: u32,
    /// Distance from the query point.
    pub distance: Num,
    /// Where it is.
    pub position: Num3,
    /// The command that traces it again (empty under SPPM, whose iterations' photon
    /// passes `trace` does not follow).
    pub trace: String,
}

/// One recorded search (`photonscope query`).
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct QueryAnswer {
    /// The JSON's schema version.
    pub schema_version: u32,
    /// The scene file, as given on the command line.
    pub scene: String,
    /// The pixel whose diffuse hit was searched at (absent for a search at a point).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub pixel: Option<[u32; 2]>,
    /// The render method of the run.
    pub method: String,
    /// The map searched.
    pub map: MapKind,
    /// The order walked: `renderer`, `book`, or `sppm-grid`.
    pub order: SearchOrder,
    /// The query point.
    pub point: Num3,
    /// Whether photons are tested against a surface normal.
    pub has_normal: bool,
    /// That normal (zero without).
    pub normal: Num3,
    /// Photons wanted.
    pub n: usize,
    /// The maximum radius.
    pub max_radius: Num,
    /// Which photons may be used.
    pub uses: String,
    /// The radius found.
    pub r: Num,
    /// Photons found.
    pub found: usize,
    /// What ended the search (`n` or `radius`).
    pub bound: Bound,
    /// Photons pushed out of the heap for nearer ones.
    pub evicted: usize,
    /// The counts of the steps.
    pub counts: Counts,
    /// The sentences before the steps: what is searched, in which order, and (for
    /// SPPM) which search of the method this is.
    pub header: Vec<String>,
    /// Every step.
    pub steps: Vec<StepView>,
    /// The sentences after the steps: the totals and the result.
    pub result: Vec<String>,
    /// The photons found, nearest first.
    pub photons: Vec<FoundPhoton>,
    /// Another program's photon map searched in place of photonscope's (`--photon-map`):
    /// its provenance; absent for photonscope's own map.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub photon_map: Option<crate::origin::OtherMap>,
}

impl<'de> Deserialize<'de> for StepView {
    /// Its own fields and its flattened data, each refusing a field it does not know
    /// (`crate::flat`).
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        /// The fields beside the flattened data.
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Own {
            indent: u32,
            text: String,
        }
        let (Own { indent, text }, data): (Own, StepData) =
            crate::flat::read_flat(d, &["indent", "text"])?;
        Ok(StepView { data, indent, text })
    }
}
