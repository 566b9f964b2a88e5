//! One recorded kd-tree search — every node visited, every subtree pruned with the
//! numbers that pruned it, every heap insert and eviction — run by the renderer's own
//! `PhotonMap::locate` with a recorder attached.

use glam::Vec3;
use photonscope_core::photon::{
    admit, Consider, Found, MapKind, MapStage, NearestHeap, Neighbor, Photon, SearchRecorder, Use,
};

/// Which order a recorded search walks the photons in (all find the same photons):
/// the two kd-tree orders `--order` chooses between, and SPPM's grid, whose search
/// `query` records under `--method sppm`.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "kebab-case")]
pub enum SearchOrder {
    /// The renderer's own search: cell distances, nearest deferred cell first, the
    /// last levels read in runs (see `PhotonMap::locate`).
    Renderer,
    /// Jensen's `locate_photons` as the book writes it: near child, then the far
    /// child if its plane distance² is below d², then the node's own photon.
    Book,
    /// SPPM's search of an iteration's photons through its hash grid (no kd-tree).
    SppmGrid,
}

impl SearchOrder {
    /// The kd-tree's orders, in the order `--help` and the page list them.
    pub const ALL: [SearchOrder; 2] = [SearchOrder::Renderer, SearchOrder::Book];

    /// The order named `s` (`renderer`, `book`).
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|o| o.name() == s)
    }

    /// Short name (`renderer`, `book`, `sppm-grid`).
    pub fn name(self) -> &'static str {
        match self {
            SearchOrder::Renderer => "renderer",
            SearchOrder::Book => "book",
            SearchOrder::SppmGrid => "sppm-grid",
        }
    }

    /// What the order is, in words, for titles and text.
    pub fn describe(self) -> &'static str {
        match self {
            SearchOrder::Renderer => {
                "the renderer's search: nearest deferred cell first, last 4 levels read in runs"
            }
            SearchOrder::Book => {
                "Jensen's locate_photons: near child, far child if δ² < d², then the node's photon"
            }
            SearchOrder::SppmGrid => {
                "SPPM's hash grid: the cells the visible point's disc overlaps"
            }
        }
    }
}

impl std::fmt::Display for SearchOrder {
    /// The name, as the JSON and the text write it.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One step of a search.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Step {
    /// An interior node entered.
    Visit {
        /// Heap index.
        node: u32,
        /// Depth.
        depth: u32,
        /// Split axis.
        axis: u8,
        /// Split coordinate.
        split: f32,
        /// Query coordinate minus split.
        delta: f32,
        /// Whether the left child is searched first.
        left_first: bool,
    },
    /// A far child kept for later.
    Defer {
        /// The child.
        node: u32,
        /// Lower bound of its squared distance (plane distance in the book's order,
        /// cell distance in the renderer's).
        d2: f32,
    },
    /// The book's order: a deferred far child searched after all (δ² < d²).
    Resume {
        /// The child.
        node: u32,
        /// Its plane distance².
        delta2: f32,
        /// The squared radius it was compared with.
        r2: f32,
    },
    /// A subtree skipped.
    Prune {
        /// Root of the skipped subtree.
        node: u32,
        /// Its squared distance bound.
        delta2: f32,
        /// The squared radius it was compared with.
        r2: f32,
    },
    /// The subtree of a node read level by level (the renderer's last levels).
    Scan {
        /// The subtree's root.
        node: u32,
    },
    /// A photon tested.
    Consider {
        /// Heap index.
        node: u32,
        /// Squared distance.
        d2: f32,
        /// What happened.
        outcome: Consider,
        /// Squared radius after the test.
        r2: f32,
    },
}

/// Keeps every step; `BOOK` picks the book's order instead of the renderer's.
#[derive(Clone, Debug, Default)]
pub struct SearchLog<const BOOK: bool = false> {
    /// The steps, in order.
    pub steps: Vec<Step>,
}

impl<const BOOK: bool> SearchRecorder for SearchLog<BOOK> {
    const ENABLED: bool = true;
    const BOOK_ORDER: bool = BOOK;
    fn visit(&mut self, node: u32, depth: u32, axis: u8, split: f32, delta: f32, left_first: bool) {
        self.steps.push(Step::Visit {
            node,
            depth,
            axis,
            split,
            delta,
            left_first,
        });
    }
    fn defer(&mut self, node: u32, d2: f32) {
        self.steps.push(Step::Defer { node, d2 });
    }
    fn prune(&mut self, node: u32, delta2: f32, r2: f32) {
        self.steps.push(Step::Prune { node, delta2, r2 });
    }
    fn resume(&mut self, node: u32, delta2: f32, r2: f32) {
        self.steps.push(Step::Resume { node, delta2, r2 });
    }
    fn scan(&mut self, node: u32) {
        self.steps.push(Step::Scan { node });
    }
    fn consider(&mut self, node: u32, d2: f32, outcome: Consider, r2: f32) {
        self.steps.push(Step::Consider {
            node,
            d2,
            outcome,
            r2,
        });
    }
}

/// A recorded search.
pub struct Query {
    /// Map searched.
    pub map: MapKind,
    /// The order the search walked.
    pub order: SearchOrder,
    /// Query point.
    pub p: Vec3,
    /// Query normal, when photons are tested against a surface.
    pub normal: Option<Vec3>,
    /// Photons wanted.
    pub n: usize,
    /// Maximum radius.
    pub max_radius: f32,
    /// Which photons may be used.
    pub use_photons: Use,
    /// The steps.
    pub steps: Vec<Step>,
    /// The outcome.
    pub found: Found,
    /// The photons found, nearest first.
    pub photons: Vec<Neighbor>,
}

/// Runs one recorded search in `stage`'s map, in the renderer's order.
pub fn run_query(
    stage: &MapStage,
    map: MapKind,
    p: Vec3,
    normal: Option<Vec3>,
    n: usize,
    max_radius: f32,
    use_photons: Use,
) -> Query {
    run_query_in_order(
        stage,
        map,
        p,
        normal,
        n,
        max_radius,
        use_photons,
        SearchOrder::Renderer,
    )
}

/// Runs one recorded search in `stage`'s map, in `order`.
#[allow(clippy::too_many_arguments)]
pub fn run_query_in_order(
    stage: &MapStage,
    map: MapKind,
    p: Vec3,
    normal: Option<Vec3>,
    n: usize,
    max_radius: f32,
    use_photons: Use,
    order: SearchOrder,
) -> Query {
    let mut heap = NearestHeap::new();
    let accept = |ph: &Photon| normal.and_then(|nn| admit(ph, nn, use_photons));
    let r2 = max_radius * max_radius;
    let (found, steps) = match order {
        // A kd-tree has no grid order: asked for one, it walks the renderer's.
        SearchOrder::Renderer | SearchOrder::SppmGrid => {
            let mut log = SearchLog::<false>::default();
            let f = stage.map.locate(p, n, r2, accept, &mut heap, &mut log);
            (f, log.steps)
        }
        SearchOrder::Book => {
            let mut log = SearchLog::<true>::default();
            let f = stage.map.locate(p, n, r2, accept, &mut heap, &mut log);
            (f, log.steps)
        }
    };
    Query {
        map,
        order,
        p,
        normal,
        n,
        max_radius,
        use_photons,
        steps,
        found,
        photons: heap.sorted(),
    }
}

/// Number of nodes in the subtree of heap node `node` of a map of `len` photons.
pub fn subtree_size(node: u32, len: usize) -> usize {
    // Count the nodes of the complete-tree subtree rooted at `node`.
    let (mut lo, mut hi, mut count) = (node as usize, node as usize, 0usize);
    while lo < len {
        count += hi.min(len - 1) - lo + 1;
        lo = 2 * lo + 1;
        hi = 2 * hi + 2;
    }
    count
}

/// How often each thing happened in a search.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StepCounts {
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
}

impl Query {
    /// The counts of the steps.
    pub fn counts(&self) -> StepCounts {
        let mut c = StepCounts::default();
        for s in &self.steps {
            match s {
                Step::Visit { .. } => c.visits += 1,
                Step::Prune { .. } => c.pruned += 1,
                Step::Consider { outcome, .. } => {
                    c.tested += 1;
                    match outcome {
                        Consider::Outside => c.outside += 1,
                        Consider::Rejected(_) => c.refused += 1,
                        Consider::Inserted => c.inserted += 1,
                        Consider::Evicting(_) => {
                            c.inserted += 1;
                            c.evicted += 1;
                        }
                    }
                }
                Step::Defer { .. } | Step::Scan { .. } | Step::Resume { .. } => {}
            }
        }
        c
    }
}
