//! The models of an SPPM dump's JSON: sppm.json (the settings and every iteration's
//! figures, the convergence plot's data) and sppm-iter-K.json (every pixel's R, N and τ
//! after iteration K), and the dump's manifest.json.

use crate::figures::ManifestFile;
use crate::values::{c3, Num, Num3};
use photonscope_core::render::sppm::{IterationStats, Snapshot};
use photonscope_core::settings::{Settings, SppmDirect};
use photonscope_core::settings_table::SettingsEcho;
use schemars::JsonSchema;
use serde::Serialize;

/// How sppm.json defines its change and its error.
pub const ERROR_DEFINITION: &str = "change: RMS over pixels and channels of (image_i - image_(i-1)) / RMS of image_i; error: RMS of (image_i - reference) / RMS of reference over the pixels whose centre ray sees no light and that lie more than 2 pixels from one that does (lights masked)";

/// sppm.json.
#[derive(Serialize, JsonSchema, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SppmFile {
    /// The dumps' schema version (docs/dumps.md).
    pub schema_version: u32,
    /// The SPPM settings of the run.
    pub sppm: SppmSettings,
    /// The reference image the error is measured against, if one was given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reference: Option<String>,
    /// How change and error are defined.
    pub error_definition: String,
    /// Why the iterations have no error though a reference was given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error_undefined: Option<String>,
    /// Every iteration's figures.
    pub iterations: Vec<IterationRecord>,
}

/// The SPPM settings of a run.
#[derive(Serialize, JsonSchema, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SppmSettings {
    /// Iterations (--iterations).
    pub iterations: u32,
    /// Photons emitted per iteration (--photons-per-iteration).
    pub photons_per_iteration: u64,
    /// The radius reduction α (--alpha).
    pub alpha: Num,
    /// R_0, the radius every pixel starts with.
    pub initial_radius: Num,
    /// How direct light is counted: "shadow rays" or "photons".
    pub direct: String,
}

/// One iteration's figures.
#[derive(Serialize, JsonSchema, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct IterationRecord {
    /// The iteration (1 is the first).
    pub iteration: u32,
    /// Wall-clock seconds since the run began, at its end.
    pub seconds: Num,
    /// Photons emitted so far.
    pub emitted: u64,
    /// Photons this iteration stored at visible points.
    pub photons: usize,
    /// Pixels with a visible point.
    pub visible: usize,
    /// The mean radius R_i over the visible points.
    pub mean_radius: Num,
    /// The mean accumulated photon count N_i.
    pub mean_n: Num,
    /// The relative RMS change of the image since the previous iteration.
    pub change: Num,
    /// The relative RMS error against the reference (lights masked); only with one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<Num>,
}

/// sppm-iter-K.json.
#[derive(Serialize, JsonSchema, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SppmSnapshotFile {
    /// The dumps' schema version (docs/dumps.md).
    pub schema_version: u32,
    /// The iteration K after which it was taken.
    pub iteration: u32,
    /// Pixels per row.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// How the per-pixel lists are ordered.
    pub pixel_order: String,
    /// Each pixel's radius R.
    pub radius: Vec<Num>,
    /// Each pixel's accumulated photon count N.
    pub n: Vec<Num>,
    /// Each pixel's accumulated flux τ.
    pub tau: Vec<Num3>,
}

impl SppmSettings {
    /// The SPPM settings of `settings`, with the run's R_0.
    pub fn of(settings: &Settings, initial_radius: f32) -> Self {
        let q = &settings.sppm;
        SppmSettings {
            iterations: q.iterations,
            photons_per_iteration: q.photons_per_iteration,
            alpha: Num::new(q.alpha),
            initial_radius: Num::new(initial_radius),
            direct: match q.direct {
                SppmDirect::ShadowRays => "shadow rays",
                SppmDirect::Photons => "photons",
            }
            .to_string(),
        }
    }
}

impl IterationRecord {
    /// The record of iteration `s`.
    pub fn of(s: &IterationStats) -> Self {
        IterationRecord {
            iteration: s.iteration,
            seconds: Num::new(s.seconds),
            emitted: s.emitted,
            photons: s.photons,
            visible: s.visible,
            mean_radius: Num::new(s.mean_radius),
            mean_n: Num::new(s.mean_n),
            change: Num::new(s.change),
            error: s.error.map(Num::new),
        }
    }
}

impl SppmSnapshotFile {
    /// The file of snapshot `s` of a `width` × `height` image.
    pub fn of(s: &Snapshot, width: u32, height: u32) -> Self {
        SppmSnapshotFile {
            schema_version: crate::SCHEMA_VERSION,
            iteration: s.iteration,
            width,
            height,
            pixel_order: "row-major from the top-left pixel; index = y * width + x".to_string(),
            radius: s.radius.iter().map(|&r| Num::new(r)).collect(),
            n: s.n.iter().map(|&n| Num::new(n)).collect(),
            tau: s.tau.iter().map(|&t| c3(t)).collect(),
        }
    }
}

impl SppmFile {
    /// sppm.json of `run` under `settings`, measured against `reference` if given.
    /// Against a reference that is black everywhere the relative error is undefined:
    /// the iterations then have no `error`, and `error_undefined` says why.
    pub fn of(
        run: &photonscope_core::render::sppm::SppmRun,
        settings: &Settings,
        reference: Option<&std::path::Path>,
    ) -> Self {
        let undefined = reference.is_some() && run.stats.iter().all(|s| s.error.is_none());
        SppmFile {
            schema_version: crate::SCHEMA_VERSION,
            sppm: SppmSettings::of(settings, run.initial_radius),
            reference: reference.map(|p| p.display().to_string()),
            error_definition: ERROR_DEFINITION.to_string(),
            error_undefined: undefined.then(|| {
                "the reference is black everywhere (its RMS is 0): the relative error is undefined"
                    .to_string()
            }),
            iterations: run.stats.iter().map(IterationRecord::of).collect(),
        }
    }
}

/// manifest.json of `dump --method sppm`.
#[derive(Serialize, JsonSchema, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SppmManifest {
    /// The dumps' schema version (docs/dumps.md).
    pub schema_version: u32,
    /// The scene path as given on the command line.
    pub scene: String,
    /// Every setting after the command line's overrides.
    pub settings: SettingsEcho,
    /// The run's SPPM settings, as sppm.json has them.
    pub sppm: SppmSettings,
    /// Every K-th iteration was dumped (--dump-every).
    pub dump_every: u32,
    /// Every other file of the dump, in the order written.
    pub files: Vec<ManifestFile>,
}
