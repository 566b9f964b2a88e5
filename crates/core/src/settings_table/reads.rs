//! Which settings a method reads: what `check`'s report header prints, so that a
//! path tracer's check does not list photon counts it never uses. Decided from what the
//! method registry says a method does (the maps it reads, its eye path, whether it
//! final-gathers or supersamples edges), never from its name, so a new method's row
//! needs nothing here.

use super::SettingSpec;
use crate::method::Method;
use crate::render::Eye;
use crate::scene::Scene;
use crate::settings::{Settings, SppmDirect};

/// Whether `method` rendering `scene` at `settings` reads the setting `spec` when it
/// makes its estimate. The seed and the method are read by every method; the exposure
/// by none (it scales an 8-bit file when one is written, not the estimate).
pub fn reads(spec: &SettingSpec, method: &dyn Method, scene: &Scene, settings: &Settings) -> bool {
    let shading = method.shading(scene);
    let gathers = shading.final_gathers && settings.photons.final_gather > 0;
    let sppm = shading.eye == Eye::SppmVisible;
    match spec.flag {
        "photons" | "gather" | "radius" | "estimator" | "filter" => method.reads_global_map(),
        "caustic-photons" | "caustic-gather" | "caustic-radius" => method.reads_caustic_map(),
        "final-gather" => shading.final_gathers,
        "irradiance-cache" => gathers,
        "cache-error" | "cache-min-spacing" | "cache-max-spacing" => {
            gathers && settings.photons.cache.enabled
        }
        "shadow-rays" | "penumbra-rays" => {
            shading.eye == Eye::Jensen || (sppm && settings.sppm.direct == SppmDirect::ShadowRays)
        }
        "edge-samples" => shading.edge_supersamples,
        "iterations" | "photons-per-iteration" | "alpha" | "sppm-radius" | "sppm-direct" => sppm,
        "exposure" => false,
        // The image's size and samples, the depth limit, the seed and the method.
        _ => true,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::method::{get, registry::named};
    use crate::settings_table::SETTINGS;

    fn read_by(method: &str) -> Vec<&'static str> {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/cornell.json");
        let (scene, s) = crate::load::load_scene(&path).unwrap();
        let m = get(named(method));
        SETTINGS
            .iter()
            .filter(|spec| reads(spec, m, &scene, &s))
            .map(|spec| spec.flag)
            .collect()
    }

    /// The path tracer reads no photon setting; jensen reads the maps' and its shadow
    /// rays, not SPPM's; SPPM reads its own and no map's.
    #[test]
    fn each_method_reads_what_it_uses() {
        let pt = read_by("pathtrace");
        for f in [
            "photons",
            "gather",
            "final-gather",
            "caustic-photons",
            "iterations",
            "shadow-rays",
        ] {
            assert!(!pt.contains(&f), "pathtrace reads {f}: {pt:?}");
        }
        assert!(pt.contains(&"spp") && pt.contains(&"max-depth"), "{pt:?}");
        let j = read_by("jensen");
        for f in [
            "photons",
            "gather",
            "final-gather",
            "caustic-photons",
            "shadow-rays",
        ] {
            assert!(j.contains(&f), "jensen does not read {f}: {j:?}");
        }
        assert!(
            !j.contains(&"iterations") && !j.contains(&"exposure"),
            "{j:?}"
        );
        let sp = read_by("sppm");
        assert!(
            sp.contains(&"iterations") && !sp.contains(&"photons"),
            "{sp:?}"
        );
        let seed = read_by("seed");
        assert!(
            seed.contains(&"photons") && !seed.contains(&"shadow-rays"),
            "{seed:?}"
        );
    }
}
