//! `photonscope check --photon-map FILE`: another renderer's photon map against
//! photonscope's for the same scene and photon count.

use crate::budget::Holds;
use crate::check::photon_file::{read_photon_file, FilePhoton};
use crate::check::photons::{compare, to_text};
use crate::cli::CheckArgs;
use crate::error::{Error, Result};
use std::path::Path;

/// Runs `photonscope check --photon-map FILE`: within the memory budget, and a Ctrl-C or
/// SIGTERM while it reads or compares exits 130 with no report.
pub fn check_photons(a: &CheckArgs, file: &Path) -> Result<()> {
    if a.out.is_some() {
        return Err(Error::input(
            "--out draws the image check's figures; with --photon-map use --json",
        ));
    }
    let (scene, settings) = a.scene.load()?;
    // photonscope's maps (both, with their traced photons, as `compare` builds them),
    // estimated before the file is read and again beside the file's photons.
    let budget = a.scene.budget();
    budget.check_run(&scene, &settings, Holds::Debug)?;
    let photons = read_photon_file(file, &scene)?;
    crate::interrupt::check()?;
    let held = photons.photons.len() as u64 * std::mem::size_of::<FilePhoton>() as u64;
    budget.check_run_holding(&scene, &settings, Holds::Debug, held)?;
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
    crate::output::fault::pause("check-photons");
    let report = a.scene.with_threads(|| {
        compare(
            &scene,
            &settings,
            &photons,
            &file.display().to_string(),
            crate::check::FIRST_SEED,
            a.significance,
            (budget, held),
        )
    })??;
    crate::interrupt::check()?;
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
