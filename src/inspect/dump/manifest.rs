//! manifest.json: what was dumped, from what, with which settings.

use super::{DumpOptions, Run};
use crate::inspect::figures::manifest_entry;
use crate::inspect::json::{num, obj, to_text};
use crate::settings::Settings;
use serde_json::Value;

/// All settings after overrides, as JSON (the scene file's field names).
pub fn settings_json(s: &Settings) -> Value {
    let p = &s.photons;
    let r = &s.render;
    obj([
        (
            "camera",
            obj([
                ("width", Value::from(r.width)),
                ("height", Value::from(r.height)),
                ("spp", Value::from(r.spp)),
            ]),
        ),
        (
            "photons",
            obj([
                ("global", Value::from(p.global)),
                ("caustic", Value::from(p.caustic)),
                ("gather", Value::from(p.gather)),
                ("caustic_gather", Value::from(p.caustic_gather)),
                ("max_radius", num(p.max_radius as f64)),
                ("caustic_max_radius", num(p.caustic_max_radius as f64)),
                ("final_gather", Value::from(p.final_gather)),
                ("irradiance_cache", Value::from(p.cache.enabled)),
                ("cache_error", num(p.cache.error as f64)),
                ("cache_min_spacing", num(p.cache.min_spacing as f64)),
                ("cache_max_spacing", num(p.cache.max_spacing as f64)),
                ("seed", Value::from(p.seed)),
                ("estimator", Value::from(p.estimator.name())),
                ("filter", Value::from(p.filter.name())),
            ]),
        ),
        (
            "render",
            obj([
                ("method", Value::from(r.method.name())),
                ("exposure", num(r.exposure as f64)),
                ("max_depth", Value::from(r.max_depth)),
                ("shadow_rays", Value::from(r.shadow_rays)),
                ("penumbra_rays", Value::from(r.penumbra_rays)),
                ("edge_samples", Value::from(r.edge_samples)),
            ]),
        ),
    ])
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
