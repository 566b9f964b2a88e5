//! `photonscope check`: another renderer's images (or photon map) against photonscope.

use super::Bars;
use crate::check::cache::{FrameCache, DEFAULT_NAME};
use crate::check::figure::{check_figure, zscore_figure};
use crate::check::image::read_image_as;
use crate::check::report::{sanity_text, to_text, CheckReport, SanityReport};
use crate::check::sanity;
use crate::check::{CheckOptions, Observed, Reference};
use crate::cli::CheckArgs;
use photonscope_core::error::{Error, Result};
use photonscope_core::input::shown_path;

/// Runs `photonscope check`: the budget's estimate first, then the images one at a
/// time, photonscope's seeds, the report (and the diagnosis's renders); a Ctrl-C or
/// SIGTERM at any of them exits 130 with no report.
pub fn check(a: &CheckArgs) -> Result<()> {
    if let Some(file) = &a.photon_map {
        return super::check_photons::check_photons(a, file);
    }
    let (scene, settings) = a.scene.load()?;
    if let Some(dir) = &a.out {
        photonscope_core::output::check_folder_target(dir)?;
    }
    let (w, h) = (settings.render.width, settings.render.height);
    let budget = a.scene.budget();
    let mut opts = CheckOptions {
        seeds: a.seeds,
        block: a.block,
        significance: a.significance,
        tolerance: a.tolerance,
        diagnose: !a.no_diagnosis,
        budget,
        ..CheckOptions::default()
    };
    let (columns, rows) = crate::check::blocks::grid_size(w, h, a.block);
    let blocks = columns as usize * rows as usize;
    crate::check::too_few_seeds(a.images.len(), blocks, &opts)?;
    // The estimate, before anything is read: each file's size as the system gives it
    // (a missing or unreadable file counts 0, and its reader says what is wrong).
    let files: Vec<(String, u64)> = a
        .images
        .iter()
        .map(|p| (shown_path(p), std::fs::metadata(p).map_or(0, |m| m.len())))
        .collect();
    let memory = crate::check::memory(&settings, &opts, &files, a.out.is_some());
    budget.check_check(&scene, &settings, memory.held, memory.peak, &memory.peak_is)?;
    opts.held = memory.held;
    // The first image is kept: the sanity checks read it (and check.png draws it).
    let mut observed = Observed::new(w, h, a.block, a.images.len(), true);
    let mut encoding = None;
    for p in &a.images {
        photonscope_core::interrupt::pause_at("check-read");
        photonscope_core::interrupt::check()?;
        let img = read_image_as(p, settings.render.exposure, a.encoding)?;
        photonscope_core::interrupt::check()?;
        if (img.frame.width, img.frame.height) != (w, h) {
            return Err(Error::input(format!(
                "{}: the image is {}x{} pixels but {} renders {w}x{h}; pass --width {} --height {} (or fix the image)",
                shown_path(p),
                img.frame.width,
                img.frame.height,
                shown_path(&a.scene.scene),
                img.frame.width,
                img.frame.height
            )));
        }
        if *encoding.get_or_insert(img.encoding) != img.encoding {
            return Err(Error::input(format!(
                "{}: mixes 8-bit and float images (or 8-bit images of two encodings); give images of one kind",
                shown_path(p)
            )));
        }
        observed.add(p.display().to_string(), &img.frame);
    }
    let encoding = encoding.ok_or_else(|| Error::input("check needs an image"))?;
    let bars = Bars::new(a.scene.quiet || a.json);
    let flags = a.scene.to_flags();
    let exposure = settings.render.exposure;
    let first = observed
        .first
        .clone()
        .ok_or_else(|| Error::input("check needs an image"))?;
    // Sanity first: the light's own pixels need no render.
    let light = sanity::light_check(&scene, &first, encoding, exposure);
    photonscope_core::interrupt::check()?;
    if let Some(stop) = &light.stop {
        let checked = Checked {
            scene: &scene,
            settings: &settings,
            observed: &observed,
            encoding,
            flags: &flags,
        };
        return sanity_stop(a, &checked, stop, 0);
    }
    let cache = match cache_dir(a) {
        Some(dir) => Some(FrameCache::open(&dir)?),
        None => None,
    };
    let quiet = a.scene.quiet;
    let outcome = a.scene.with_threads(
        || -> Result<std::result::Result<(CheckReport, Vec<_>), sanity::Sanity>> {
            // Mirror, scale and encoding against the reference's first seed (from the
            // cache when it holds it), which the reference then takes instead of
            // rendering it again.
            let seed = crate::check::reference::cached_render(
                &scene,
                &settings,
                opts.first_seed,
                &opts,
                cache.as_ref(),
            )?;
            let compared = sanity::compare(&first, &seed, encoding, exposure, a.block, &light);
            if compared.stop.is_some() {
                return Ok(Err(compared));
            }
            let reference = Reference::with_cache(
                &scene,
                &settings,
                opts,
                encoding,
                cache.as_ref(),
                &bars,
                Some(seed),
            )?;
            if let (Some(c), false) = (&cache, quiet) {
                eprintln!("{}", cache_note(c, "reference seeds"));
            }
            let before = cache.as_ref().map(counts);
            let mut report = reference.check_observed(&observed, &flags)?;
            if let (Some(c), Some(b), false) = (&cache, before, quiet) {
                if counts(c) != b {
                    let (r, n) = (counts(c).0 - b.0, counts(c).1 - b.1);
                    eprintln!("{}", note(r, n, "diagnosis renders", c));
                }
            }
            report.remarks.extend(light.remarks.iter().cloned());
            report.remarks.extend(compared.remarks);
            photonscope_core::interrupt::check()?;
            let files = match a.out.is_some() {
                true => vec![
                    check_figure(&report, &first, &reference.mean_frame, exposure)?,
                    zscore_figure(&report, &reference)?,
                ],
                false => Vec::new(),
            };
            Ok(Ok((report, files)))
        },
    )??;
    let (report, files) = match outcome {
        Ok(done) => done,
        Err(found) => {
            let stop = found.stop.unwrap_or_default();
            let checked = Checked {
                scene: &scene,
                settings: &settings,
                observed: &observed,
                encoding,
                flags: &flags,
            };
            return sanity_stop(a, &checked, &stop, 1);
        }
    };
    photonscope_core::interrupt::check()?;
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
            "check failed: {} from photonscope by more than the tolerance",
            match report.failing.len() {
                1 => "1 block differs".to_string(),
                n => format!("{n} blocks differ"),
            }
        )))
    }
}

/// What a check compares: the scene and settings photonscope renders, the images given
/// and how they are encoded, and the settings' flags as typed.
struct Checked<'a> {
    scene: &'a photonscope_core::scene::Scene,
    settings: &'a photonscope_core::settings::Settings,
    observed: &'a Observed,
    encoding: crate::check::encoding::Encoding,
    flags: &'a str,
}

/// Ends the check of `checked` with a sanity check's sentence (`stop`: its kind and
/// sentence), after `renders` of photonscope's renders: the report as text or JSON,
/// exit code 3.
fn sanity_stop(
    a: &CheckArgs,
    checked: &Checked,
    (check, sentence): &(crate::check::labels::SanityCheck, String),
    renders: u32,
) -> Result<()> {
    let Checked {
        scene,
        settings,
        observed,
        encoding,
        flags,
    } = *checked;
    let report = SanityReport {
        schema: crate::check::report::SANITY_SCHEMA.to_string(),
        scene: scene.path.display().to_string(),
        images: observed.names.clone(),
        encoding,
        estimator: crate::check::estimator_settings(scene, settings, flags),
        pass: false,
        check: *check,
        sentence: sentence.clone(),
        renders,
    };
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report)
                .map_err(|e| Error::input(format!("internal: {e}")))?
        );
    } else {
        print!("{}", sanity_text(&report));
    }
    Err(Error::CheckFailed(format!(
        "check failed before the test: the {check} check (the report says what and how to fix it)"
    )))
}

/// The cache folder: `--cache`, else `.photonscope-cache` beside the `--out` folder (its
/// parent's, so that checks of several students written to sibling folders share it,
/// and not inside it, since an output folder is replaced whole); none without either,
/// or with `--no-cache`.
fn cache_dir(a: &CheckArgs) -> Option<std::path::PathBuf> {
    if a.no_cache {
        return None;
    }
    if let Some(d) = &a.cache {
        return Some(d.clone());
    }
    let out = a.out.as_ref()?;
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    Some(parent.join(DEFAULT_NAME))
}

fn counts(c: &FrameCache) -> (u32, u32) {
    use std::sync::atomic::Ordering::Relaxed;
    (c.read.load(Relaxed), c.rendered.load(Relaxed))
}

/// The line that says where the reference seeds came from.
fn cache_note(c: &FrameCache, what: &str) -> String {
    let (read, rendered) = counts(c);
    note(read, rendered, what, c)
}

/// "16 reference seeds read from the cache DIR", or how many were rendered (and kept).
fn note(read: u32, rendered: u32, what: &str, c: &FrameCache) -> String {
    let dir = c.dir().display();
    let damaged = c.damaged.load(std::sync::atomic::Ordering::Relaxed);
    let damaged = match damaged {
        0 => String::new(),
        1 => "; 1 damaged entry was rendered again".to_string(),
        n => format!("; {n} damaged entries were rendered again"),
    };
    // "1 reference seed", "2 reference seeds".
    let what = |n: u32| match n {
        1 => what.strip_suffix('s').unwrap_or(what).to_string(),
        _ => what.to_string(),
    };
    match (read, rendered) {
        (r, 0) => format!("{r} {} read from the cache {dir}", what(r)),
        (0, n) => format!(
            "{n} {} rendered and kept in the cache {dir}{damaged}",
            what(n)
        ),
        (r, n) => format!(
            "{r} {} read from the cache {dir}, {n} rendered and kept there{damaged}",
            what(r)
        ),
    }
}
