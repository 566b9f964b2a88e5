//! What each command's figure set says about itself in its manifest.json (`about`,
//! before the files): one type per command, so each manifest has a precise schema
//! ([`crate::figures::FigureSetManifest`] of it).

use crate::figures::FigureSetManifest;
use crate::values::Num3;
use photonscope_core::photon::MapKind;
use photonscope_core::settings_table::SettingsEcho;
use schemars::JsonSchema;
use serde::Serialize;

/// The crate version, as every manifest records it.
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

/// `explain`, the command that wrote an explain set.
#[derive(Serialize, JsonSchema, Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExplainCommand {
    /// explain --out.
    #[serde(rename = "explain")]
    Explain,
}

/// `trace`, the command that wrote a trace set.
#[derive(Serialize, JsonSchema, Clone, Copy, Debug, PartialEq, Eq)]
pub enum TraceCommand {
    /// trace --out.
    #[serde(rename = "trace")]
    Trace,
}

/// `query`, the command that wrote a query set.
#[derive(Serialize, JsonSchema, Clone, Copy, Debug, PartialEq, Eq)]
pub enum QueryCommand {
    /// query --out.
    #[serde(rename = "query")]
    Query,
}

/// `check`, the command that wrote a check set.
#[derive(Serialize, JsonSchema, Clone, Copy, Debug, PartialEq, Eq)]
pub enum CheckCommand {
    /// check --out.
    #[serde(rename = "check")]
    Check,
}

/// explain --out's pictures of one pixel's gathers.
#[derive(Serialize, JsonSchema, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ExplainSet {
    /// The crate version.
    pub photonscope_version: String,
    /// The command.
    pub command: ExplainCommand,
    /// The scene path as given on the command line.
    pub scene: String,
    /// Pixel column and row.
    pub pixel: [u32; 2],
    /// The sample drawn.
    pub sample: usize,
    /// The pixel's radiance.
    pub radiance: Num3,
    /// Every setting after the command line's overrides.
    pub settings: SettingsEcho,
}

/// trace --out's pictures of one photon's path.
#[derive(Serialize, JsonSchema, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TraceSet {
    /// The crate version.
    pub photonscope_version: String,
    /// The command.
    pub command: TraceCommand,
    /// The scene path as given on the command line.
    pub scene: String,
    /// The map whose pass traced the photon.
    pub map: MapKind,
    /// The photon's emission index.
    pub photon: u32,
    /// Every setting after the command line's overrides.
    pub settings: SettingsEcho,
}

/// query --out's pictures of one kd-tree search.
#[derive(Serialize, JsonSchema, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct QuerySet {
    /// The crate version.
    pub photonscope_version: String,
    /// The command.
    pub command: QueryCommand,
    /// The scene path as given on the command line.
    pub scene: String,
    /// The map searched.
    pub map: MapKind,
    /// The order walked: `renderer`, `book` or `sppm-grid`.
    pub order: crate::query::SearchOrder,
    /// The query point.
    pub point: Num3,
    /// Steps of the search.
    pub steps: usize,
    /// Step pictures drawn.
    pub step_pictures: usize,
    /// Every setting after the command line's overrides.
    pub settings: SettingsEcho,
}

/// check --out's pictures of one check.
#[derive(Serialize, JsonSchema, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CheckSet {
    /// The command.
    pub command: CheckCommand,
    /// The scene checked.
    pub scene: String,
    /// The images checked.
    pub images: Vec<String>,
    /// Whether every image passed.
    pub pass: bool,
}

/// explain --out's manifest.json.
pub type ExplainManifest = FigureSetManifest<ExplainSet>;
/// trace --out's manifest.json.
pub type TraceManifest = FigureSetManifest<TraceSet>;
/// query --out's manifest.json.
pub type QueryManifest = FigureSetManifest<QuerySet>;
/// check --out's manifest.json.
pub type CheckManifest = FigureSetManifest<CheckSet>;
