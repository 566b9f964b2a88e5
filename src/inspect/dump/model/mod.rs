//! The models of the files `dump` writes: one serialisable type per file, from which
//! the file is written (one element at a time, [`crate::inspect::json::write_model`])
//! and its schema generated (docs/schema/).

mod cache;
mod gather;
mod kdtree;
mod photons;
mod sppm;

pub use gather::{gathers_of, BoundName, GatherFile, GatherStats, MapGathers, PixelCounts, Stats};
pub use kdtree::{
    subtree_sizes, top_levels, Axis, AxisCounts, Cell, KdtreeFile, NodeRecord, TopNode, TreeDump,
    TreeSummary, DETAILED_LEVELS,
};

pub use cache::{CacheFile, PlacementPass, RecordDump};
pub use photons::{stride, MapPhotons, PhotonFlag, PhotonRecord, PhotonsFile};
pub use sppm::{IterationRecord, SppmFile, SppmSettings, SppmSnapshotFile, ERROR_DEFINITION};
