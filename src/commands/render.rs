//! `photonscope render`: scene to image, with a summary of what it took.

use super::{energy_report, maps_report, radius_warnings, Bars};
use crate::cli::RenderArgs;
use crate::run_cache::{RenderedFrame, Runs};
use photonscope_core::budget::Budget;
use photonscope_core::error::Result;
use photonscope_core::method::{render_frame_rows, RenderOptions, Rendered as MethodRender};
use photonscope_core::output::{check_output, write_image_as};
use photonscope_core::photon::{BuildOptions, PhotonMaps};
use photonscope_core::progress::Progress;
use photonscope_core::record::GatherCounts;
use photonscope_core::render::{Context, Frame};
use photonscope_core::scene::Scene;
use photonscope_core::settings::Settings;
use photonscope_core::timings::Timings;
use std::time::{Duration, Instant};

/// What the irradiance cache of a run was.
struct CacheSummary {
    records: usize,
    points: u64,
    rays: u32,
    mean_rounds: f64,
    /// The time placing the records took when they were placed.
    built: Duration,
}

/// Which parts of the run were read from the run cache, and the time reading took.
#[derive(Default)]
struct FromCache {
    maps: Option<Duration>,
    cache: Option<Duration>,
    frame: Option<Duration>,
}

/// What the pipeline made.
struct Rendered {
    maps: PhotonMaps,
    frame: Frame,
    /// What the method said of its own passes (times, summary lines).
    own: MethodRender,
    counts: GatherCounts,
    /// The eye pass's time when it ran (now, or when the cached frame was rendered).
    render_time: Duration,
    cache: Option<CacheSummary>,
    from_cache: FromCache,
    /// The run cache's folder, when there is one.
    store: Option<std::path::PathBuf>,
}

/// Runs `photonscope render`.
pub fn render(a: &RenderArgs) -> Result<()> {
    let format = check_output(&a.out)?;
    let t0 = Instant::now();
    let (scene, settings) = a.scene.load()?;
    let load_time = t0.elapsed();
    let budget = a.scene.budget();
    let frame_bytes = photonscope_core::render::memory::frame_bytes(&settings);
    budget.check(
        &format!(
            "a {}x{} frame",
            settings.render.width, settings.render.height
        ),
        frame_bytes,
        "lower --width and --height",
    )?;
    budget.check_run(&scene, &settings, photonscope_core::estimate::Holds::Render)?;
    let bars = Bars::new(a.scene.quiet);
    let store = crate::run_cache::open(&a.run_cache.to_where(), a.scene.quiet)?;
    let r = a.scene.with_threads(|| {
        let runs = crate::run_cache::runs(store.as_ref(), &scene, &settings);
        pipeline(&runs, &scene, &settings, budget, frame_bytes, &bars)
    })??;
    let t = Instant::now();
    write_image_as(&a.out, &r.frame, format, settings.render.exposure)?;
    let write_time = t.elapsed();
    let stages = timings(&r, load_time, write_time);
    let total = t0.elapsed();
    // --timings prints its table even with --quiet: it was asked for explicitly.
    if a.timings {
        print!("{}", stages.to_text(total));
    }
    if !a.scene.quiet {
        summary(a, &scene, &settings, &r, &stages, total);
    }
    Ok(())
}

/// The photon passes, the cache and the eye pass (or SPPM's iterations).
fn pipeline(
    runs: &Runs,
    scene: &Scene,
    settings: &Settings,
    budget: Budget,
    frame_bytes: u64,
    bars: &Bars,
) -> Result<Rendered> {
    let opts = BuildOptions {
        max_stored: Some(budget.photon_limit(frame_bytes)),
        ..BuildOptions::default()
    };
    let mut from_cache = FromCache::default();
    let got = runs.maps(opts, bars as &dyn Progress);
    from_cache.maps = got.from_cache.then_some(got.time);
    let maps = got.value;
    photonscope_core::interrupt::check()?;
    budget.check_maps(&maps)?;
    let placed = runs.irradiance_cache(&maps, opts, bars);
    photonscope_core::interrupt::check()?;
    if let Some(p) = placed.as_ref().filter(|p| p.from_cache) {
        from_cache.cache = Some(p.time);
    }
    let mut ctx = Context::with_cache(
        scene,
        settings,
        &maps,
        placed.as_ref().map(|p| &p.value.cache),
    );
    ctx.cache_time = placed.as_ref().map_or(Duration::ZERO, |p| p.value.built);
    let t = Instant::now();
    let method = photonscope_core::method::get(settings.render.method);
    let mut render_time = None;
    let (frame, own, counts) = if method.renders_whole_frames() {
        // A pixel's value is not its own eye paths' mean: no recorder sees the render.
        let opts = RenderOptions {
            budget: Some(budget),
            keep_state: false,
        };
        let mut own = method.render(&ctx, &opts, bars)?;
        let frame = std::mem::replace(&mut own.frame, Frame::new(0, 0));
        (frame, own, GatherCounts::default())
    } else {
        // The counting recorder adds one increment per gather and changes no pixel;
        // each row sums its pixels' counts, so nothing but the frame grows with them.
        let got = runs.frame(opts, || {
            use rayon::prelude::*;
            let t = Instant::now();
            let mut rows = vec![GatherCounts::default(); settings.render.height as usize];
            let frame = render_frame_rows(
                &ctx,
                rows.par_iter_mut(),
                GatherCounts::default,
                |row: &mut &mut GatherCounts, _, r| **row = row.plus(r),
                bars,
            );
            // A frame cut short by Ctrl-C is not kept.
            photonscope_core::interrupt::check()?;
            let counts = rows
                .into_iter()
                .fold(GatherCounts::default(), GatherCounts::plus);
            Ok(RenderedFrame {
                frame,
                counts,
                eye_time: t.elapsed(),
            })
        })?;
        from_cache.frame = got.from_cache.then_some(got.time);
        let f = got.value;
        render_time = Some(f.eye_time);
        (f.frame, MethodRender::frame(Frame::new(0, 0)), f.counts)
    };
    let render_time = render_time.unwrap_or_else(|| t.elapsed());
    photonscope_core::interrupt::check()?;
    let cache = ctx.cache.as_ref().map(|c| CacheSummary {
        records: c.records.len(),
        points: c.stats.points,
        rays: c.strata.rays(),
        mean_rounds: c.records.iter().map(|r| r.rounds as f64).sum::<f64>()
            / c.records.len().max(1) as f64,
        built: ctx.cache_time,
    });
    drop(ctx);
    Ok(Rendered {
        maps,
        frame,
        own,
        counts,
        render_time,
        cache,
        from_cache,
        store: runs.store().map(|s| s.dir().to_path_buf()),
    })
}

/// `--timings`' table.
/// A part read from the run cache takes the time reading it took, under its own name:
/// the times it took to build are not claimed as this run's.
fn timings(r: &Rendered, load_time: Duration, write_time: Duration) -> Timings {
    let mut t = Timings::new();
    t.push("scene load + BVH", load_time);
    match r.from_cache.maps {
        Some(read) => t.push("photon maps read from the run cache", read),
        None => t.photon_stages(&r.maps),
    };
    match r.from_cache.cache {
        Some(read) => t.push("irradiance cache read from the run cache", read),
        None => t.push(
            "irradiance-cache records",
            r.cache.as_ref().map_or(Duration::ZERO, |c| c.built),
        ),
    };
    match r.from_cache.frame {
        Some(read) => t.push("frame read from the run cache", read),
        None => t.push("eye pass", r.render_time),
    };
    for (name, time) in &r.own.passes {
        t.push(name, *time);
    }
    t.push("writing the image", write_time);
    t
}

/// The summary printed after the image is written.
fn summary(
    a: &RenderArgs,
    scene: &Scene,
    settings: &Settings,
    r: &Rendered,
    stages: &Timings,
    total: Duration,
) {
    let s = &settings.render;
    println!(
        "{}: method {}, {}x{} pixels, {} spp, {} threads",
        scene.path.display(),
        s.method.name(),
        s.width,
        s.height,
        s.spp,
        a.scene
            .threads
            .map_or(rayon::current_num_threads(), |t| t as usize)
    );
    for line in &r.own.summary {
        println!("{line}");
    }
    let maps = &r.maps;
    print!("{}", maps_report(maps));
    print!("{}", energy_report(scene, maps));
    if let Some(c) = &r.cache {
        let when = match r.from_cache.cache {
            Some(_) => " when the run was built",
            None => "",
        };
        println!(
            "irradiance cache: {} records ({} gather rays per round, {:.2} rounds on average) for {} diffuse points seen from the pixel centres, placed in {:.3} s{when}",
            c.records,
            c.rays,
            c.mean_rounds,
            c.points,
            c.built.as_secs_f64()
        );
    }
    if let Some(line) = run_cache_line(r) {
        println!("{line}");
    }
    for w in radius_warnings(&r.counts, settings, maps) {
        println!("{w}");
    }
    // The stages of --timings' table on one line, adding up to the run's time.
    println!("{}", stages.to_line(total));
    anomaly_warnings(a, r);
    println!("wrote {}", a.out.display());
}

/// What the run cache gave: which parts were read from it and what they took to build
/// then, or that the run was kept there.
fn run_cache_line(r: &Rendered) -> Option<String> {
    let dir = r.store.as_ref()?.display();
    let f = &r.from_cache;
    let mut read = Vec::new();
    let mut built = Duration::ZERO;
    if f.maps.is_some() {
        read.push("photon maps");
        built += Timings::photon_time(&r.maps);
    }
    if f.cache.is_some() {
        read.push("irradiance cache");
        built += r.cache.as_ref().map_or(Duration::ZERO, |c| c.built);
    }
    if f.frame.is_some() {
        read.push("frame");
        built += r.render_time;
    }
    Some(if read.is_empty() {
        format!("run cache: built now and kept in {dir}")
    } else {
        format!(
            "run cache: {} read from {dir} (built in {:.3} s when the run was first made)",
            read.join(", "),
            built.as_secs_f64()
        )
    })
}

/// The warnings for invalid photon powers and samples, each with the command that
/// replays the first.
fn anomaly_warnings(a: &RenderArgs, r: &Rendered) {
    for m in [&r.maps.global, &r.maps.caustic] {
        let (kind, an) = (m.pass.kind, &m.pass.anomalies);
        if an.count == 0 {
            continue;
        }
        println!(
            "warning: {} had invalid power and were skipped; replay the first: {}",
            photonscope_inspect::text::plural(an.count, &format!("{} photon", kind.name())),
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
    if let Some((x, y, k)) = r.frame.anomalies.first {
        println!(
            "warning: {} NaN, infinite or negative and count as black; replay the first: {}",
            photonscope_inspect::text::count_of(
                r.frame.anomalies.count,
                "sample was",
                "samples were"
            ),
            format!(
                "photonscope explain {} --pixel {x},{y} --sample {k} {}",
                a.scene.scene.display(),
                a.scene.to_flags()
            )
            .trim_end()
        );
    }
}
