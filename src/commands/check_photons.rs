//! `photonscope check --photon-map FILE`: another renderer's photon map against
//! photonscope's for the same scene and photon count.

use crate::check::photon_file::read_photon_file;
use crate::check::photons::{compare, to_text};
use crate::cli::CheckArgs;
use photonscope_core::error::{Error, Result};
use std::path::Path;

/// Runs `photonscope check --photon-map FILE`.
pub fn check_photons(a: &CheckArgs, file: &Path) -> Result<()> {
    if a.out.is_some() {
        return Err(Error::input(
            "--out draws the image check's figures; with --photon-map use --json",
        ));
    }
    let (scene, settings) = a.scene.load()?;
    let photons = read_photon_file(file, &scene)?;
    if let Some((g, c)) = photons.emitted {
        for (kind, file_n, ours, flag) in [
            ("global", g, settings.photons.global, "--photons"),
            ("caustic", c, settings.photons.caustic, "--caustic-photons"),
        ] {
            if file_n > 0 && file_n != ours {
                return Err(Error::input(format!(
                    "{}: the {kind} map was traced with {file_n} photons but photonscope would emit {ours}; pass {flag} {file_n}",
                    file.display()
                )));
            }
        }
    }
    let report = a.scene.with_threads(|| {
        compare(
            &scene,
            &settings,
            &photons,
            &file.display().to_string(),
            crate::check::FIRST_SEED,
            a.significance,
        )
    })?;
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
