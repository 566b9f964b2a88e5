//! `photonscope render`: scene to image, with a summary of what it took.

use super::{energy_report, maps_report, radius_warnings, Bars};
use crate::cli::RenderArgs;
use crate::error::Result;
use crate::method::render_frame_with;
use crate::output::{check_output, encode_image, write_atomic};
use crate::photon::{build_maps, BuildOptions};
use crate::progress::Progress;
use crate::record::GatherCounts;
use crate::render::sppm::{render_sppm, SppmOptions};
use crate::render::Context;
use crate::settings::Method;
use crate::timings::Timings;
use std::time::Instant;

/// Runs `photonscope render`.
pub fn render(a: &RenderArgs) -> Result<()> {
    let format = check_output(&a.out)?;
    let t0 = Instant::now();
    let (scene, settings) = a.scene.load()?;
    let load_time = t0.elapsed();
    let budget = a.scene.budget();
    let frame_bytes = crate::budget::frame_bytes(&settings);
    budget.check(
        &format!(
            "a {}x{} frame",
            settings.render.width, settings.render.height
        ),
        frame_bytes,
        "lower --width and --height",
    )?;
    budget.check_run(&scene, &settings, crate::budget::Holds::Render)?;
    let bars = Bars::new(a.scene.quiet);
    let (maps, frame, sppm, counts, render_time, cache) =
        a.scene.with_threads(|| -> Result<_> {
            let opts = BuildOptions {
                max_stored: Some(budget.photon_limit(frame_bytes)),
                ..BuildOptions::default()
            };
            let maps = build_maps(&scene, &settings, opts, &bars as &dyn Progress);
            crate::interrupt::check()?;
            budget.check_maps(&maps)?;
            let ctx = Context::with_progress(&scene, &settings, &maps, &bars);
            crate::interrupt::check()?;
            let t = Instant::now();
            let (frame, sppm, counts) = if settings.render.method == Method::Sppm {
                let opts = SppmOptions {
                    budget: Some(budget),
                    ..SppmOptions::default()
                };
                let run = render_sppm(&scene, &settings, &opts, &bars)?;
                (run.frame.clone(), Some(run), GatherCounts::default())
            } else {
                // The counting recorder adds one increment per gather and changes no pixel.
                let (frame, recs) = render_frame_with(&ctx, GatherCounts::default, &bars);
                let counts = recs
                    .into_iter()
                    .fold(GatherCounts::default(), GatherCounts::plus);
                (frame, None, counts)
            };
            crate::interrupt::check()?;
            let cache = ctx.cache.as_ref().map(|c| {
                (
                    c.records.len(),
                    c.stats.points,
                    c.strata.rays(),
                    c.records.iter().map(|r| r.rounds as f64).sum::<f64>()
                        / c.records.len().max(1) as f64,
                    ctx.cache_time,
                )
            });
            Ok((maps, frame, sppm, counts, t.elapsed(), cache))
        })??;
    let cache_time = cache.map_or(std::time::Duration::ZERO, |c| c.4);
    let t = Instant::now();
    write_atomic(
        &a.out,
        &encode_image(&frame, format, settings.render.exposure)?,
    )?;
    let write_time = t.elapsed();
    // --timings prints its table even with --quiet: it was asked for explicitly.
    if a.timings {
        let mut t = Timings::new();
        t.push("scene load + BVH", load_time)
            .photon_stages(&maps)
            .push("irradiance-cache records", cache_time)
            .push("eye pass", render_time);
        if let Some(run) = &sppm {
            t.push("  sppm eye paths", run.times[0])
                .push("  sppm photon passes", run.times[1])
                .push("  sppm gathers + updates", run.times[2]);
        }
        t.push("writing the image", write_time);
        print!("{}", t.to_text(t0.elapsed()));
    }
    if a.scene.quiet {
        return Ok(());
    }
    let r = &settings.render;
    println!(
        "{}: method {}, {}x{} pixels, {} spp, {} threads",
        scene.path.display(),
        r.method.name(),
        r.width,
        r.height,
        r.spp,
        a.scene
            .threads
            .map_or(rayon::current_num_threads(), |t| t as usize)
    );
    if let Some(run) = &sppm {
        if let Some(last) = run.stats.last() {
            println!(
                "sppm: {} iterations of {} photons (alpha {}), {} photons emitted; mean radius {:.4} (from {:.4}), mean N {:.1}",
                last.iteration,
                settings.sppm.photons_per_iteration,
                settings.sppm.alpha,
                last.emitted,
                last.mean_radius,
                settings.photons.max_radius,
                last.mean_n
            );
        }
    }
    print!("{}", maps_report(&maps));
    print!("{}", energy_report(&scene, &maps));
    if let Some((records, points, rays, rounds, t)) = cache {
        println!(
            "irradiance cache: {records} records ({rays} gather rays per round, {rounds:.2} rounds on average) for {points} diffuse points seen from the pixel centres, placed in {:.3} s",
            t.as_secs_f64()
        );
    }
    for w in radius_warnings(&counts, &settings, &maps) {
        println!("{w}");
    }
    let build = maps.global.balance_time + maps.caustic.balance_time;
    println!(
        "kd-tree build {:.3} s, render {:.3} s",
        build.as_secs_f64(),
        render_time.as_secs_f64()
    );
    let anomalies = [&maps.global, &maps.caustic]
        .iter()
        .map(|m| (m.pass.kind, m.pass.anomalies.clone()))
        .filter(|(_, a)| a.count > 0)
        .collect::<Vec<_>>();
    for (kind, an) in anomalies {
        println!(
            "warning: {} had invalid power and were skipped; replay the first: {}",
            crate::inspect::text::plural(an.count, &format!("{} photon", kind.name())),
            format!(
                "photonscope trace {} --photon {} --map {} {}",
                a.scene.scene.display(),
                an.first.unwrap_or(0),
                kind.name(),
                a.scene.to_flags()
            )
            .trim_end()
        );
    }
    if let Some((x, y, k)) = frame.anomalies.first {
        println!(
            "warning: {} NaN, infinite or negative and count as black; replay the first: {}",
            crate::inspect::text::count_of(frame.anomalies.count, "sample was", "samples were"),
            format!(
                "photonscope explain {} --pixel {x},{y} --sample {k} {}",
                a.scene.scene.display(),
                a.scene.to_flags()
            )
            .trim_end()
        );
    }
    println!("wrote {}", a.out.display());
    Ok(())
}
