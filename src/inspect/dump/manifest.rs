//! manifest.json: what was dumped, from what, with which settings.

use super::{DumpOptions, Run};
use crate::inspect::figures::manifest_entry;
use crate::inspect::json::{obj, to_text};
use crate::settings::Settings;
use serde_json::Value;

/// All settings after overrides, as JSON (the scene file's sections and keys): the
/// one table's echo ([`crate::settings::echo`]).
pub fn settings_json(s: &Settings) -> Value {
    crate::settings::echo(s)
}

/// manifest.json, listing `files` (every other file of the dump).
pub fn json(run: &Run, opts: &DumpOptions, files: &[super::ManifestEntry]) -> String {
    let list: Vec<Value> = files
        .iter()
        .map(|(n, b, f)| manifest_entry(n, *b as usize, f.clone()))
        .collect();
    let v = obj([
        ("schema_version", Value::from(super::SCHEMA_VERSION)),
        (
            "photonscope_version",
            Value::from(env!("CARGO_PKG_VERSION")),
        ),
        ("scene", Value::from(run.scene.path.display().to_string())),
        ("seed", Value::from(run.settings.photons.seed)),
        ("stages", Value::from(opts.stages.names())),
        (
            "options",
            obj([
                ("dump_limit", Value::from(opts.dump_limit)),
                ("depth", Value::from(opts.depth)),
                ("show_hidden", Value::from(opts.show_hidden)),
                ("maps", Value::from(opts.maps.name())),
                ("steps", Value::from(opts.steps)),
            ]),
        ),
        ("settings", settings_json(run.settings)),
        (
            "maps",
            obj([
                (
                    "global",
                    obj([
                        ("emitted", Value::from(run.maps.global.pass.emitted)),
                        ("stored", Value::from(run.maps.global.stored)),
                    ]),
                ),
                (
                    "caustic",
                    obj([
                        ("emitted", Value::from(run.maps.caustic.pass.emitted)),
                        ("stored", Value::from(run.maps.caustic.stored)),
                    ]),
                ),
            ]),
        ),
        ("files", Value::Array(list)),
    ]);
    to_text(&v)
}
