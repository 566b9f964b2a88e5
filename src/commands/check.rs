//! `photonscope check`: another renderer's images (or photon map) against photonscope.

use super::Bars;
use crate::check::figure::{check_figure, zscore_figure};
use crate::check::image::{read_image, Encoding};
use crate::check::report::{to_text, CheckReport};
use crate::check::{CheckOptions, Reference};
use crate::cli::CheckArgs;
use photonscope_core::error::{Error, Result};

/// Runs `photonscope check`.
pub fn check(a: &CheckArgs) -> Result<()> {
    if let Some(file) = &a.photon_map {
        return super::check_photons::check_photons(a, file);
    }
    let (scene, settings) = a.scene.load()?;
    if let Some(dir) = &a.out {
        photonscope_core::output::check_folder_target(dir)?;
    }
    let (w, h) = (settings.render.width, settings.render.height);
    let mut images = Vec::new();
    for p in &a.images {
        let img = read_image(p, settings.render.exposure)?;
        if (img.frame.width, img.frame.height) != (w, h) {
            return Err(Error::input(format!(
                "{}: the image is {}x{} pixels but {} renders {w}x{h}; pass --width {} --height {} (or fix the image)",
                p.display(),
                img.frame.width,
                img.frame.height,
                a.scene.scene.display(),
                img.frame.width,
                img.frame.height
            )));
        }
        images.push(img);
    }
    let encoding = images[0].encoding;
    if let Some((p, _)) = a
        .images
        .iter()
        .zip(&images)
        .find(|(_, i)| i.encoding != encoding)
    {
        return Err(Error::input(format!(
            "{}: mixes 8-bit and float images; give images of one kind",
            p.display()
        )));
    }
    let opts = CheckOptions {
        seeds: a.seeds,
        block: a.block,
        significance: a.significance,
        tolerance: a.tolerance,
        diagnose: !a.no_diagnosis,
        ..CheckOptions::default()
    };
    let names: Vec<String> = a.images.iter().map(|p| p.display().to_string()).collect();
    let bars = Bars::new(a.scene.quiet || a.json);
    let flags = a.scene.to_flags();
    let (report, files) = a.scene.with_threads(|| -> Result<(CheckReport, Vec<_>)> {
        let reference = Reference::new(&scene, &settings, opts, encoding, &bars);
        photonscope_core::interrupt::check()?;
        let report = reference.check(&names, &images, &flags);
        let files = match &a.out {
            Some(_) => {
                let exposure = match encoding {
                    Encoding::Linear | Encoding::Srgb8 => settings.render.exposure,
                };
                vec![
                    check_figure(&report, &images[0].frame, exposure)?,
                    zscore_figure(&report, &reference)?,
                ]
            }
            None => Vec::new(),
        };
        Ok((report, files))
    })??;
    if let Some(dir) = &a.out {
        let about = photonscope_inspect::set_manifest::CheckSet {
            command: photonscope_inspect::set_manifest::CheckCommand::Check,
            scene: report.scene.clone(),
            images: report.images.clone(),
            pass: report.pass,
        };
        photonscope_inspect::figures::write_set(dir, &files, about)?;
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
            println!(
                "wrote {}/check.png, zscore.png, manifest.json",
                dir.display()
            );
        }
    }
    if report.pass {
        Ok(())
    } else {
        Err(Error::CheckFailed(format!(
            "check failed: {} blocks differ from photonscope by more than the tolerance",
            report.failing.len()
        )))
    }
}
