//! The debugger's side of the pipeline: recorders that observe a computation while it
//! runs, and (in later modules) the dumps, overlays and explanations built on them.

pub mod canvas;
pub mod dump;
mod event;
pub mod explain;
pub mod font;
pub mod json;
pub mod pixel_gather;
pub mod query;
mod recorder;
pub mod text;
pub mod trace;

pub use event::{Decision, Event, GatherRecord, GatheredPhoton, SpecularKind};
pub use recorder::{EventLog, NoRecord, Recorder};
