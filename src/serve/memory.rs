//! Refusing a run that would not fit in memory, before it starts, with the estimate
//! and the budget every command uses ([`photonscope_core::budget`]): `--max-memory`, or what the
//! system has available (MemAvailable, the cgroup's limit, the process's resource
//! limits). A run the estimate lets through still stops at the budget's photon limit
//! as its photons accrue (`Session`'s run checks [`Budget::check_maps`]).

use photonscope_core::budget::Budget;
use photonscope_core::error::Result;
use photonscope_core::estimate::{serve_bytes, Holds};
use photonscope_core::scene::Scene;
use photonscope_core::settings::Settings;

/// Bytes a run of the browser debugger holds besides its photons
/// ([`photonscope_core::estimate::serve_bytes`]: what `dump` holds per pixel, render.png, the
/// overlays kept drawn and, under SPPM, its per-pixel state and last iteration), and the
/// clicks' pictures it keeps ([`super::kept::KEPT_BYTES`]).
pub fn reserved(settings: &Settings) -> u64 {
    serve_bytes(settings).saturating_add(super::kept::KEPT_BYTES)
}

/// Refuses `settings` when its run would not fit in `budget`: the pixels and the view,
/// then the photons the maps would store, estimated as `dump` estimates them. `kept`
/// is what the finished runs the session keeps (the current one and the one before,
/// for the A/B toggle) hold while this one is made: counted against a `--max-memory`
/// budget, already counted in the memory in use when the budget is what the system
/// has available.
pub fn check(scene: &Scene, settings: &Settings, budget: Budget, kept: u64) -> Result<()> {
    let r = &settings.render;
    let kept = if budget.from_flag { kept } else { 0 };
    let what = match kept {
        0 => format!("a debugging run of {}x{} pixels", r.width, r.height),
        k => format!(
            "a debugging run of {}x{} pixels, with the {} held by the runs kept for the A/B toggle,",
            r.width,
            r.height,
            photonscope_core::budget::human(k)
        ),
    };
    budget.check(
        &what,
        reserved(settings).saturating_add(kept),
        "lower --width and --height",
    )?;
    let left = Budget {
        bytes: budget.bytes.saturating_sub(kept),
        ..budget
    };
    left.check_run(scene, settings, Holds::Serve)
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
        use photonscope_core::render::sppm::memory::sppm_bytes;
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
        let e = check(&scene, &s, b, 0).unwrap_err().to_string();
        assert!(e.contains("--max-memory") && e.contains("--photons"), "{e}");
        let (scene, s) = settings(1000, 64);
        assert!(check(&scene, &s, b, 0).is_ok());
        let (scene, s) = settings(1000, 16384);
        let e = check(&scene, &s, b, 0).unwrap_err().to_string();
        assert!(e.contains("--width"), "{e}");
    }
}
