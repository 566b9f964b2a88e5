//! The debugger's side of the pipeline: recorders that observe a computation while it
//! runs, and (in later modules) the dumps, overlays and explanations built on them.

mod event;
mod recorder;

pub use event::{Decision, Event, GatherRecord, GatheredPhoton, SpecularKind};
pub use recorder::{EventLog, NoRecord, Recorder};
