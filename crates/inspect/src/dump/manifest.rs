//! manifest.json: what was dumped, from what, with which settings.

use super::model::{DrawnMaps, DumpManifest, DumpManifestOptions, DumpStage, MapBooks, MapsBooks};
use super::{DumpOptions, MapChoice, Run};
use crate::figures::ManifestFile;
use crate::values::to_text;
use photonscope_core::settings::Settings;
use photonscope_core::settings_table::SettingsEcho;

/// All settings after overrides, by the scene file's sections and keys: the one
/// table's echo ([`photonscope_core::settings_table::echo`]).
pub fn settings_json(s: &Settings) -> SettingsEcho {
    SettingsEcho::of(s)
}

/// The model of manifest.json, listing `files` (every other file of the dump).
pub fn model(run: &Run, opts: &DumpOptions, files: &[ManifestFile]) -> DumpManifest {
    let s = &opts.stages;
    let stages = [
        (s.photons, DumpStage::Photons),
        (s.kdtree, DumpStage::Kdtree),
        (s.gather, DumpStage::Gather),
    ];
    DumpManifest {
        schema_version: super::SCHEMA_VERSION,
        photonscope_version: env!("CARGO_PKG_VERSION").to_string(),
        scene: run.scene.path.display().to_string(),
        seed: run.settings.photons.seed,
        stages: stages
            .iter()
            .filter(|(on, _)| *on)
            .map(|(_, s)| *s)
            .collect(),
        options: DumpManifestOptions {
            dump_limit: opts.dump_limit,
            depth: opts.depth,
            show_hidden: opts.show_hidden,
            maps: match opts.maps {
                MapChoice::Global => DrawnMaps::Global,
                MapChoice::Caustic => DrawnMaps::Caustic,
                MapChoice::Both => DrawnMaps::Both,
            },
            steps: opts.steps,
        },
        settings: settings_json(run.settings),
        maps: MapsBooks {
            global: MapBooks {
                emitted: run.maps.global.pass.emitted,
                stored: run.maps.global.stored,
            },
            caustic: MapBooks {
                emitted: run.maps.caustic.pass.emitted,
                stored: run.maps.caustic.stored,
            },
        },
        photon_map: run.origin.clone(),
        compare: run.own.as_ref().map(|own| super::compare::model(own, run)),
        files: files.to_vec(),
    }
}

/// manifest.json, listing `files` (every other file of the dump).
pub fn json(run: &Run, opts: &DumpOptions, files: &[ManifestFile]) -> String {
    to_text(&model(run, opts, files))
}
