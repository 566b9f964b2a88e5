//! The models of the files `dump` writes: one serialisable type per file, from which
//! the file is written (one element at a time, [`crate::json::write_model`])
//! and its schema generated (docs/schema/).

mod cache;
mod gather;
mod kdtree;
mod manifest;
mod photons;

pub use gather::{gathers_of, GatherFile};
pub use kdtree::{Axis, KdtreeFile, TreeDump};

pub use cache::CacheFile;
pub use manifest::{DrawnMaps, DumpManifest, DumpManifestOptions, DumpStage, MapBooks, MapsBooks};
pub use photons::{stride, MapPhotons, PhotonRecord, PhotonsFile};
