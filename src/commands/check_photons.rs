//! `photonscope check --photon-map FILE`: another renderer's photon map against
//! photonscope's for the same scene and photon count.

use crate::check::photons::{compare, to_text};
use crate::cli::CheckArgs;
use photonscope_core::error::{Error, Result};
use photonscope_core::input::shown_path;
use std::path::Path;

/// Runs `photonscope check --photon-map FILE`.
pub fn check_photons(a: &CheckArgs, file: &Path) -> Result<()> {
    if a.out.is_some() {
        return Err(Error::input(
            "--out draws the image check's figures; with --photon-map use --json",
        ));
    }
    let (scene, settings) = a.scene.load()?;
    super::photon_map::refuse_without_a_map(
        settings.render.method,
        "has no map of photonscope's to be compared with",
    )?;
    let report = a.scene.with_threads(|| -> Result<_> {
        // check holds the file's photons and builds photonscope's maps of the same photon
        // counts, which store about as many, their traced photons kept.
        let photons = super::photon_map::read_within(
            file,
            &scene,
            a.scene.budget(),
            0,
            photonscope_core::photon::file::BYTES_PER_FILE_PHOTON + photonscope_core::budget::BYTES_PER_KEPT_PHOTON,
        )?;
        for (kind, file_n, ours, flag) in [
            (
                "global",
                photons.global.emitted,
                settings.photons.global,
                "--photons",
            ),
            (
                "caustic",
                photons.caustic.emitted,
                settings.photons.caustic,
                "--caustic-photons",
            ),
        ] {
            if let Some(n) = file_n.filter(|&n| n != ours) {
                return Err(Error::input(format!(
                    "{}: the {kind} map was traced with {n} photons but photonscope would emit {ours}; pass {flag} {n}",
                    shown_path(file)
                )));
            }
        }
        let report = compare(
            &scene,
            &settings,
            &photons,
            &file.display().to_string(),
            crate::check::FIRST_SEED,
            a.significance,
        );
        // A comparison cut short by Ctrl-C is not reported as if it were complete.
        photonscope_core::interrupt::check()?;
        Ok(report)
    })??;
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report)
                .map_err(|e| Error::input(format!("internal: {e}")))?
        );
    } else {
        print!("{}", to_text(&report));
    }
    if report.pass {
        Ok(())
    } else {
        Err(Error::CheckFailed(format!(
            "check failed: {} photon-map tests failed",
            report.failures.len()
        )))
    }
}
