//! The models of a dump's manifest.json: what was dumped, from what, with which
//! settings, and every file with each picture's description (`dump`, and `dump --method
//! sppm`).

use crate::figures::ManifestFile;
use photonscope_core::settings_table::SettingsEcho;
use schemars::JsonSchema;
use serde::Serialize;

/// manifest.json of `dump`.
#[derive(Serialize, JsonSchema, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DumpManifest {
    /// The dumps' schema version (docs/dumps.md).
    pub schema_version: u32,
    /// The crate version that wrote the dump.
    pub photonscope_version: String,
    /// The scene path as given on the command line.
    pub scene: String,
    /// `photons.seed` after overrides.
    pub seed: u64,
    /// The stages dumped.
    pub stages: Vec<DumpStage>,
    /// The dump's own flags.
    pub options: DumpManifestOptions,
    /// Every setting after the command line's overrides.
    pub settings: SettingsEcho,
    /// Each map's photon counts.
    pub maps: MapsBooks,
    /// Another program's photon map, when the dump is of one (`--photon-map`): its
    /// provenance; absent for photonscope's own maps.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub photon_map: Option<crate::origin::OtherMap>,
    /// With `--compare`: per stage, photonscope's map against the other one, and the
    /// surfaces where the two disagree most; absent otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub compare: Option<crate::dump::compare::CompareModel>,
    /// Every other file of the dump, in the order written.
    pub files: Vec<ManifestFile>,
}

/// A stage of the dump.
#[derive(Serialize, JsonSchema, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum DumpStage {
    /// photons.json and photons.png.
    Photons,
    /// kdtree.json and the kd-tree pictures.
    Kdtree,
    /// gather.json and the heatmaps.
    Gather,
}

/// The maps the pictures show (`--maps`).
#[derive(Serialize, JsonSchema, Clone, Copy, Debug, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum DrawnMaps {
    /// The global map only.
    Global,
    /// The caustic map only.
    Caustic,
    /// Both maps.
    Both,
}

/// The dump's own flags.
#[derive(Serialize, JsonSchema, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DumpManifestOptions {
    /// Most photons and nodes listed per map (--dump-limit).
    pub dump_limit: usize,
    /// kd-tree levels drawn (--depth).
    pub depth: u32,
    /// Whether photons hidden from the camera are drawn (--show-hidden).
    pub show_hidden: bool,
    /// The maps drawn (--maps).
    pub maps: DrawnMaps,
    /// Whether the kd-tree is drawn level by level (--steps).
    pub steps: bool,
}

/// Both maps' photon counts.
#[derive(Serialize, JsonSchema, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MapsBooks {
    /// The global map.
    pub global: MapBooks,
    /// The caustic map.
    pub caustic: MapBooks,
}

/// One map's photon counts.
#[derive(Serialize, JsonSchema, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MapBooks {
    /// Photons emitted for the pass.
    pub emitted: u64,
    /// Photons stored in the map.
    pub stored: usize,
}
