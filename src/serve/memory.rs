//! Refusing a run that would not fit in memory, before it starts, with the estimate
//! and the budget every command uses ([`photonscope_core::budget`]): `--max-memory`, or what the
//! system has available (MemAvailable, the cgroup's limit, the process's resource
//! limits). A run the estimate lets through still stops at the budget's photon limit
//! as its photons accrue (`Session`'s run checks [`Budget::check_maps`]).

use photonscope_core::budget::{dump_bytes, sppm_bytes, Budget, Holds};
use photonscope_core::error::Result;
use photonscope_core::scene::Scene;
use photonscope_core::settings::Settings;

/// Bytes a run of the browser debugger holds besides its photons: what `dump` holds per
/// pixel, the 8-bit view behind the overlays (at least 384 pixels on its longer side)
/// and, under SPPM, what its render holds with the last iteration's R, N and τ kept
/// for the SPPM layers ([`photonscope_core::method::render_frame_keeping`]).
pub fn reserved(settings: &Settings) -> u64 {
    let r = &settings.render;
    let pixels = r.width as u64 * r.height as u64;
    let scale = 384u64.div_ceil(r.width.max(r.height) as u64).max(1);
    // A per-frame method (SPPM) keeps its per-pixel state, and the last iteration's.
    let sppm = if photonscope_core::method::get(settings.render.method).renders_whole_frames() {
        sppm_bytes(settings, Some(photonscope_core::method::SPPM_KEEP_LAST))
    } else {
        0
    };
    dump_bytes(settings)
        .saturating_add(pixels.saturating_mul(3 * scale * scale))
        .saturating_add(sppm)
}

/// Refuses `settings` when its run would not fit in `budget`: the pixels and the view,
/// then the photons the maps would store, estimated as `dump` estimates them.
pub fn check(scene: &Scene, settings: &Settings, budget: Budget) -> Result<()> {
    let r = &settings.render;
    budget.check(
        &format!("a debugging run of {}x{} pixels", r.width, r.height),
        reserved(settings),
        "lower --width and --height",
    )?;
    budget.check_run(scene, settings, Holds::Serve)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings(global: u64, w: u32) -> (Scene, Settings) {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/cornell.json");
        let (scene, mut s) = photonscope_core::load::load_scene(&path).unwrap();
        s.photons.global = global;
        s.photons.caustic = 0;
        s.render.width = w;
        s.render.height = w;
        (scene, s)
    }

    #[test]
    fn estimate_grows_with_pixels() {
        let small = reserved(&settings(1000, 64).1);
        assert!(reserved(&settings(1000, 128).1) > small);
    }

    #[test]
    fn an_sppm_run_counts_its_kept_state() {
        let (_, mut s) = settings(1000, 64);
        let others = reserved(&s);
        s.render.method = photonscope_core::method::named("sppm");
        // The render's per-pixel state and one snapshot: R, N, τ and the image.
        assert_eq!(
            reserved(&s) - others,
            sppm_bytes(&s, Some(photonscope_core::method::SPPM_KEEP_LAST))
        );
        assert!(
            sppm_bytes(&s, Some(photonscope_core::method::SPPM_KEEP_LAST)) > sppm_bytes(&s, None)
        );
    }

    #[test]
    fn a_run_beyond_the_budget_is_refused_with_the_reason() {
        let b = Budget::new(Some(64 << 20));
        let (scene, s) = settings(100_000_000, 64);
        let e = check(&scene, &s, b).unwrap_err().to_string();
        assert!(e.contains("--max-memory") && e.contains("--photons"), "{e}");
        let (scene, s) = settings(1000, 64);
        assert!(check(&scene, &s, b).is_ok());
        let (scene, s) = settings(1000, 16384);
        let e = check(&scene, &s, b).unwrap_err().to_string();
        assert!(e.contains("--width"), "{e}");
    }
}
