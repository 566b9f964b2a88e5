//! What the pipeline records through: the [`Recorder`] trait, its no-op [`NoRecord`] and
//! the keeping [`EventLog`], and the typed [`Event`]s with the records they carry.
//!
//! This module is a leaf of the pipeline: photon tracing and the eye pass report to it,
//! and the debugger's views (the inspect crate) read what it kept. It imports only the
//! geometry and material vocabulary, never the stages above it.

mod event;
mod labels;
mod recorder;

pub use event::{
    CacheWeight, Decision, Event, GatherOutcome, GatherRecord, GatheredPhoton, SpecularKind,
    SpecularPasses,
};
pub use labels::{Bound, MapKind, PhotonFlags};
pub use recorder::{EventLog, GatherCounts, NoRecord, Recorder};
