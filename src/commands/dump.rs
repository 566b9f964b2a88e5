//! `photonscope dump`: runs the pipeline once and writes every stage to a folder.

use super::Bars;
use crate::cli::{DumpArgs, DumpMapArg, StageArg};
use photonscope_core::error::Result;
use photonscope_core::output::OutputDir;
use photonscope_core::scene::Scene;
use photonscope_core::settings::Settings;
use photonscope_inspect::dump::{write_dump, DumpOptions, MapChoice, Run, Stages};
use photonscope_inspect::sppm::{self, read_reference};

/// Runs `photonscope dump`.
pub fn dump(a: &DumpArgs) -> Result<()> {
    let stages = if a.stage.is_empty() || a.stage.contains(&StageArg::All) {
        Stages::ALL
    } else {
        Stages {
            photons: a.stage.contains(&StageArg::Photons),
            kdtree: a.stage.contains(&StageArg::Kdtree),
            gather: a.stage.contains(&StageArg::Gather),
        }
    };
    let opts = DumpOptions {
        stages,
        dump_limit: a.dump_limit as usize,
        depth: a.depth,
        show_hidden: a.show_hidden,
        maps: match a.map {
            DumpMapArg::Global => MapChoice::Global,
            DumpMapArg::Caustic => MapChoice::Caustic,
            DumpMapArg::Both => MapChoice::Both,
        },
        steps: a.steps,
    };
    // The scene is validated before anything exists at --out; the folder appears only
    // when it is complete (output::OutputDir).
    let (scene, settings) = a.scene.load()?;
    photonscope_core::output::check_folder_target(&a.out)?;
    let budget = a.scene.budget();
    let bars = Bars::new(a.scene.quiet);
    if a.photon_map.is_some() {
        crate::photon_map::refuse_without_a_map(settings.render.method, "has nothing to dump")?;
    }
    if photonscope_core::method::get(settings.render.method).renders_whole_frames() {
        return dump_sppm(a, &scene, &settings, budget, &bars);
    }
    let store = crate::run_cache::open(&a.run_cache.to_where(), a.scene.quiet)?;
    let (files, caustic_note, caustic_stored) = a.scene.with_threads(|| -> Result<_> {
        let frame_bytes = photonscope_core::estimate::dump_bytes(&settings);
        budget.check(
            &format!(
                "a dump of {}x{} pixels",
                settings.render.width, settings.render.height
            ),
            frame_bytes,
            "lower --width and --height",
        )?;
        let run = match &a.photon_map {
            // Another renderer's photons in photonscope's kd-trees, rendered as its own
            // maps are; with --compare, photonscope's own run beside them.
            Some(f) => {
                let own = if a.compare {
                    budget.check_run(&scene, &settings, photonscope_core::estimate::Holds::Dump)?;
                    let own = crate::run_cache::dump_run(
                        store.as_ref(),
                        &scene,
                        &settings,
                        budget.photon_limit_kept(frame_bytes),
                        &bars,
                    );
                    photonscope_core::interrupt::check()?;
                    budget.check_maps(&own.maps)?;
                    Some(Box::new(own))
                } else {
                    None
                };
                let held = own.as_ref().map_or(0, |o| {
                    photonscope_core::budget::BYTES_PER_KEPT_PHOTON
                        .saturating_mul((o.maps.global.stored + o.maps.caustic.stored) as u64)
                });
                let maps = crate::photon_map::maps_within(
                    f,
                    &scene,
                    budget,
                    frame_bytes
                        .saturating_mul(1 + a.compare as u64)
                        .saturating_add(held),
                )?;
                let mut run = Run::with_maps(&scene, &settings, maps, &bars);
                photonscope_core::interrupt::check()?;
                run.own = own;
                run
            }
            None => {
                budget.check_run(&scene, &settings, photonscope_core::estimate::Holds::Dump)?;
                let run = crate::run_cache::dump_run(
                    store.as_ref(),
                    &scene,
                    &settings,
                    budget.photon_limit_kept(frame_bytes),
                    &bars,
                );
                photonscope_core::interrupt::check()?;
                budget.check_maps(&run.maps)?;
                run
            }
        };
        let mut out = OutputDir::create(&a.out)?;
        let files = write_dump(&run, &opts, &mut out)?;
        out.commit()?;
        Ok((
            files,
            run.maps.caustic.note.clone(),
            run.maps.caustic.stored,
        ))
    })??;
    if caustic_stored == 0 && !a.scene.quiet {
        eprintln!(
            "photonscope: note: the caustic map is empty ({}); the dump lists it with no photons",
            caustic_note.unwrap_or_else(|| "no photon was stored".into())
        );
    }
    if !a.scene.quiet {
        for (name, bytes) in &files {
            println!("{bytes:>12} bytes  {}", a.out.join(name).display());
        }
    }
    Ok(())
}

/// `dump` for the sppm method: the progressive statistics instead of the photon maps.
fn dump_sppm(
    a: &DumpArgs,
    scene: &Scene,
    settings: &Settings,
    budget: photonscope_core::budget::Budget,
    bars: &Bars,
) -> Result<()> {
    let (w, h) = (settings.render.width, settings.render.height);
    let every = a
        .dump_every
        .unwrap_or((settings.sppm.iterations / 4).max(1));
    budget.check_run(scene, settings, photonscope_core::estimate::Holds::Dump)?;
    budget.check(
        &format!("an sppm dump of {w}x{h} pixels"),
        photonscope_core::estimate::sppm_dump_bytes(settings, every, a.reference.is_some()),
        "lower --width and --height, or keep fewer iterations (--dump-every)",
    )?;
    let reference = match &a.reference {
        Some(p) => Some((p.as_path(), read_reference(p, w, h)?)),
        None => None,
    };
    if let Some((p, f)) = &reference {
        if photonscope_core::render::sppm::is_black(f) && !a.scene.quiet {
            eprintln!(
                "photonscope: note: the reference {} is black everywhere: the relative error against it is undefined, and sppm.json and the convergence plot leave it out",
                photonscope_core::input::shown_path(p)
            );
        }
    }
    let files = a.scene.with_threads(|| {
        sppm::dump_files(
            scene,
            settings,
            every,
            reference.as_ref().map(|(p, f)| (*p, f)),
            budget,
            bars,
        )
    })??;
    photonscope_core::interrupt::check()?;
    let mut out = OutputDir::create(&a.out)?;
    for (name, bytes) in &files {
        out.write(name, bytes)?;
    }
    out.commit()?;
    if !a.scene.quiet {
        for (name, bytes) in &files {
            println!("{:>12} bytes  {}", bytes.len(), a.out.join(name).display());
        }
    }
    Ok(())
}
