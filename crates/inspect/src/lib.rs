//! The debugger's views, above the pipeline: dumps (JSON), figures (tiny-skia) and the
//! explain / trace / query explanations. Each question has a model (plain serde types
//! that carry every number and sentence shown) and renderings of it; they read the
//! pipeline's values and the events recorded through [`photonscope_core::record`]; the
//! core crate below knows nothing of it, and the application above renders its models.

#![forbid(unsafe_code)]
#![warn(missing_docs)]
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod answers;
pub mod backdrop;
pub mod dump;
pub mod explain;
pub mod figures;
pub mod final_gather_figure;
mod flat;
pub mod gather;
pub mod gather_figure;
pub mod glossy;
pub mod json;
pub mod or_none;
pub mod origin;
pub mod ortho;
pub mod plan;
pub mod pool;
pub mod query;
pub mod saved;
pub mod set_manifest;
pub mod sppm;
pub mod text;
pub mod trace;
pub mod values;

/// The version of every JSON the debugger writes (dumps, explain, trace, query, the
/// server's API). It goes up with every incompatible change; docs/schema/ holds the
/// schema of each.
pub const SCHEMA_VERSION: u32 = 3;

/// The figure kit's errors as photonscope's: a figure that cannot be made is bad input
/// (exit code 2). The kit knows nothing of photonscope's error type, so the conversion
/// is made here, where the two layers meet.
pub trait OrInput<T> {
    /// The result, with a figure error turned into [`photonscope_core::Error::Input`].
    fn or_input(self) -> photonscope_core::Result<T>;
}

impl<T> OrInput<T> for photonscope_figure::Result<T> {
    fn or_input(self) -> photonscope_core::Result<T> {
        self.map_err(|e| photonscope_core::Error::Input(e.0))
    }
}
