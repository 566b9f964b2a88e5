//! `photonscope check --photon-map FILE`: another renderer's photon map against
//! photonscope's for the same scene and photon count.

use crate::check::photons::figure::{file_name, power_figure};
use crate::check::photons::{compare, to_text};
use crate::cli::CheckArgs;
use photonscope_core::budget::BYTES_PER_KEPT_PHOTON;
use photonscope_core::error::{Error, Result};
use photonscope_core::estimate::Holds;
use photonscope_core::input::shown_path;
use photonscope_core::photon::file::BYTES_PER_FILE_PHOTON;
use std::path::Path;

/// Runs `photonscope check --photon-map FILE`: within the memory budget, and a Ctrl-C or
/// SIGTERM while it reads or compares exits 130 with no report.
pub fn check_photons(a: &CheckArgs, file: &Path) -> Result<()> {
    let (scene, settings) = a.scene.load()?;
    if let Some(dir) = &a.out {
        photonscope_core::output::check_folder_target(dir)?;
    }
    crate::photon_map::refuse_without_a_map(
        settings.render.method,
        "has no map of photonscope's to be compared with",
    )?;
    // photonscope's maps (both, with their traced photons, as `compare` builds them),
    // estimated before the file is read and again beside the file's photons.
    let budget = a.scene.budget();
    budget.check_run(&scene, &settings, Holds::Debug)?;
    let report = a.scene.with_threads(|| -> Result<_> {
        // check holds the file's photons and builds photonscope's maps of the same photon
        // counts, which store about as many, their traced photons kept.
        let photons = crate::photon_map::read_within(
            file,
            &scene,
            budget,
            0,
            BYTES_PER_FILE_PHOTON + BYTES_PER_KEPT_PHOTON,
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
        let held = (photons.global.photons.len() + photons.caustic.photons.len()) as u64
            * BYTES_PER_FILE_PHOTON;
        budget.check_run_holding(&scene, &settings, Holds::Debug, held)?;
        photonscope_core::interrupt::pause_at("check-photons");
        let report = compare(
            &scene,
            &settings,
            &photons,
            &file.display().to_string(),
            crate::check::FIRST_SEED,
            a.significance,
            (budget, held),
        )?;
        // A comparison cut short by Ctrl-C is not reported as if it were complete.
        photonscope_core::interrupt::check()?;
        Ok(report)
    })??;
    if let Some(dir) = &a.out {
        let figures = report
            .maps
            .iter()
            .map(|m| power_figure(&report, m))
            .collect::<Result<Vec<_>>>()?;
        let about = photonscope_inspect::set_manifest::CheckSet {
            command: photonscope_inspect::set_manifest::CheckCommand::Check,
            scene: report.scene.clone(),
            images: vec![report.file.clone()],
            pass: report.pass,
        };
        photonscope_inspect::figures::write_set(dir, &figures, about)?;
    }
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report)
                .map_err(|e| Error::input(format!("internal: {e}")))?
        );
    } else {
        print!("{}", to_text(&report));
        if let Some(dir) = &a.out {
            let names: Vec<String> = report.maps.iter().map(file_name).collect();
            println!(
                "wrote {}/{}, manifest.json",
                dir.display(),
                names.join(", ")
            );
        }
    }
    if report.pass {
        Ok(())
    } else {
        Err(Error::CheckFailed(format!(
            "check failed: {} of the photon map failed",
            crate::check::photons::count(report.failures.len(), "test", "tests")
        )))
    }
}
