//! What a search reports: its outcome, what happened to each photon it looked at, and
//! the recorder that watches it step by step; and the nodes as the dumps draw them.

use super::heap::Neighbor;
use crate::geometry::Aabb;
use crate::record::Bound;

/// Why a photon within reach was not taken.
#[derive(
    Clone,
    Copy,
    Debug,
    PartialEq,
    Eq,
    Hash,
    serde::Serialize,
    serde::Deserialize,
    schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum Reject {
    /// It arrived from behind the query surface (ω_i · n ≤ 0).
    Behind,
    /// Its surface normal disagrees with the query's.
    Normal,
    /// The estimate does not use its class (direct or caustic photons in the jensen
    /// method's indirect estimate).
    Excluded,
}

impl Reject {
    /// Short name for dumps.
    pub fn name(self) -> &'static str {
        match self {
            Reject::Behind => "behind",
            Reject::Normal => "normal",
            Reject::Excluded => "excluded",
        }
    }
}

/// The outcome of a search.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Found {
    /// Squared radius of the gather disc.
    pub r2: f32,
    /// The limit that set it.
    pub bound: Bound,
    /// Photons found.
    pub count: usize,
}

/// What happened to one photon the search looked at.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Consider {
    /// Not closer than the current radius.
    Outside,
    /// Within the radius but refused by the caller's test.
    Rejected(Reject),
    /// Added to the heap.
    Inserted,
    /// Added to the full heap, evicting the farthest photon held.
    Evicting(Neighbor),
}

/// Observes a kd-tree search step by step (for `photonscope query`, and for explain's
/// count of evicted photons). The default methods do nothing and [`NoSearchRecord`]
/// compiles to nothing.
pub trait SearchRecorder {
    /// Whether anything is recorded.
    const ENABLED: bool = false;
    /// Whether the search walks the book's order (Jensen's `locate_photons`: near
    /// child, far child if its plane distance² is below d², then the node's own photon)
    /// instead of the renderer's nearest-first search. Both find the same photons.
    const BOOK_ORDER: bool = false;
    /// An interior node was entered: its split, the query's signed distance to the
    /// plane, and whether the left child is searched first.
    fn visit(
        &mut self,
        _node: u32,
        _depth: u32,
        _axis: u8,
        _split: f32,
        _delta: f32,
        _left_first: bool,
    ) {
    }
    /// The far child `node` was kept for later with the lower bound `d2` of its squared
    /// distance (the plane distance in the book's order, the distance to the child's
    /// cell in the renderer's).
    fn defer(&mut self, _node: u32, _d2: f32) {}
    /// A subtree was skipped: its squared distance bound was not below the squared
    /// radius. In the renderer's order the parent's photon is skipped with it.
    fn prune(&mut self, _node: u32, _delta2: f32, _r2: f32) {}
    /// The book's order only: back from the near child, the far child `node` is
    /// searched after all, its plane distance² `delta2` being below the squared radius
    /// `r2` as the near child's search left it.
    fn resume(&mut self, _node: u32, _delta2: f32, _r2: f32) {}
    /// The renderer's order reads the subtree of `node` level by level (its last
    /// `SCAN_LEVELS` levels) instead of walking it; the photons follow as `consider`s.
    fn scan(&mut self, _node: u32) {}
    /// A photon was tested; `r2` is the squared radius after the test.
    fn consider(&mut self, _node: u32, _d2: f32, _outcome: Consider, _r2: f32) {}
}

/// The recorder that records nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoSearchRecord;
impl SearchRecorder for NoSearchRecord {}

/// One node of the tree as the stage dumps draw it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NodeInfo {
    /// Heap index.
    pub index: u32,
    /// Depth (the root is 0).
    pub depth: u32,
    /// Split axis, `None` for a node without children.
    pub axis: Option<u8>,
    /// The photon's coordinate along the split axis (the splitting plane).
    pub split: f32,
    /// The node's cell: the region of space its subtree covers.
    pub cell: Aabb,
}
