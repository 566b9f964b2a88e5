//! The debugger's views, above the pipeline: dumps (JSON), figures (tiny-skia) and the
//! explain / trace / query explanations. Each question has a model (plain serde types
//! that carry every number and sentence shown) and renderings of it; they read the
//! pipeline's values and the events recorded through [`crate::record`]; nothing below
//! this module imports it.

pub mod answers;
pub mod dump;
pub mod explain;
pub mod figures;
pub mod final_gather_figure;
pub mod gather;
pub mod gather_figure;
pub mod json;
pub mod ortho;
pub mod pixel_gather;
pub mod query;
pub mod set_manifest;
pub mod sppm;
pub mod text;
pub mod trace;
pub mod values;

/// The version of every JSON the debugger writes (dumps, explain, trace, query, the
/// server's API). It goes up with every incompatible change; docs/schema/ holds the
/// schema of each.
pub const SCHEMA_VERSION: u32 = 2;
