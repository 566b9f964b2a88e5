//! `photonscope explain`, `trace` and `query`: the step-by-step debugger.

use crate::cli::{ExplainArgs, MapArg, QueryArgs, TraceArgs};
use crate::run_cache::Runs;
use glam::Vec3;
use photonscope_core::error::{Error, Result};
use photonscope_core::photon::{BuildOptions, MapKind, PhotonMaps};
use photonscope_core::progress::Silent;
use photonscope_core::render::Context;
use photonscope_core::scene::Scene;
use photonscope_core::settings::Settings;
use photonscope_inspect::answers::{
    check_explain, query_answer, trace_answer, trace_batch, QueryAt, TraceReply, TraceWhat,
};
use photonscope_inspect::explain::text::answer_text as explain_text;
use photonscope_inspect::explain::{answer, explain_pixel_keeping};
use photonscope_inspect::figures::write_files;
use photonscope_inspect::final_gather_figure::{cache_lookup_figure, final_gather_figure};
use photonscope_inspect::gather_figure::{gather_figures, gather_files, scene_name};
use photonscope_inspect::query::figure::query_files;
use photonscope_inspect::query::to_text as query_text;
use photonscope_inspect::saved::{self, Question, Saved};
use photonscope_inspect::text::Names;
use photonscope_inspect::trace::{life_text, range_text, RangeAnswer, TraceAnswer, TraceBatch};
use photonscope_inspect::values::to_text;

/// Named files to write.
type Files = Vec<(String, Vec<u8>)>;

/// Both maps with their traced photons, within the memory budget; `base` says what
/// else to build ([`BuildOptions::DEBUG`] for explain, [`BuildOptions::MAPS_ONLY`] for
/// what reads only the maps).
/// Read from the run cache when it holds them, built (and kept there) otherwise.
fn maps_for_debugging(
    runs: &Runs,
    scene: &Scene,
    settings: &Settings,
    budget: photonscope_core::budget::Budget,
    base: BuildOptions,
) -> Result<(PhotonMaps, BuildOptions)> {
    budget.check_run(scene, settings, photonscope_core::estimate::Holds::Debug)?;
    let opts = BuildOptions {
        max_stored: Some(
            budget.photon_limit_kept(photonscope_core::render::memory::frame_bytes(settings)),
        ),
        ..base
    };
    let maps = runs.maps(opts, &Silent).value;
    photonscope_core::interrupt::check()?;
    budget.check_maps(&maps)?;
    Ok((maps, opts))
}

/// Prints a saved answer's text (or, with --json, its JSON again): no photon is traced
/// and the run cache is not read.
fn print_saved(text: String) -> Result<()> {
    photonscope_core::interrupt::check()?;
    print!("{text}");
    Ok(())
}

/// `X,Y` as the flag is written.
fn pixel_flag((x, y): (u32, u32)) -> String {
    format!("{x},{y}")
}

/// Runs `photonscope explain`.
pub fn explain(a: &ExplainArgs) -> Result<()> {
    if let Some(file) = &a.from_json {
        let saved = saved::read(file, Question::Explain)?;
        saved::check_scene(file, &saved, &a.scene.scene)?;
        let Saved::Explain(m) = saved else {
            unreachable!("saved::read returns the question asked")
        };
        let made = pixel_flag((m.pixel[0], m.pixel[1]));
        saved::check_field(file, "pixel", &made, "--pixel", a.pixel.map(pixel_flag))?;
        return print_saved(if a.json {
            to_text(&*m)
        } else {
            explain_text(&m, a.rows)
        });
    }
    // clap requires --pixel without --from-json.
    let pixel = a.pixel.unwrap_or_default();
    let (scene, settings) = a.scene.load()?;
    check_explain(&settings, pixel, a.sample)?;
    if a.photon_map.is_some() {
        crate::photon_map::refuse_without_a_map(settings.render.method, "has nothing to replace")?;
    }
    if let Some(dir) = &a.out {
        photonscope_core::output::check_folder_target(dir)?;
    }
    // Another renderer's photons are read from their file, never kept.
    let store = match &a.photon_map {
        Some(_) => None,
        None => crate::run_cache::open(&a.run_cache.to_where(), a.scene.quiet)?,
    };
    let (text, files) = a.scene.with_threads(|| -> Result<(String, Files)> {
        let runs = crate::run_cache::runs(store.as_ref(), &scene, &settings);
        let (maps, opts) = match &a.photon_map {
            // Another renderer's photons, in photonscope's kd-trees, in place of its own:
            // held as a debugging run's maps are, with their traced photons kept.
            Some(f) => (
                crate::photon_map::maps_within(
                    f,
                    &scene,
                    a.scene.budget(),
                    photonscope_core::render::memory::frame_bytes(&settings),
                )?,
                BuildOptions::DEBUG,
            ),
            None => maps_for_debugging(
                &runs,
                &scene,
                &settings,
                a.scene.budget(),
                BuildOptions::DEBUG,
            )?,
        };
        // The irradiance cache the frame's render places, read from the run cache when
        // it holds it: the pixel is explained with the very records the render uses.
        let placed = runs.irradiance_cache(&maps, opts, &Silent);
        photonscope_core::interrupt::check()?;
        let ctx = Context::with_cache(
            &scene,
            &settings,
            &maps,
            placed.as_ref().map(|p| &p.value.cache),
        );
        photonscope_core::interrupt::check()?;
        let e = explain_pixel_keeping(&ctx, pixel.0, pixel.1, Some(a.sample as usize));
        photonscope_core::interrupt::check()?;
        photonscope_inspect::answers::check_sample_of(&e, a.sample)?;
        let names = Names::for_run(&scene, &maps, &settings);
        let model = answer(&ctx, &e, a.sample as usize, &names);
        let files = match &a.out {
            Some(_) => explain_files(&scene, &settings, &maps, &ctx, &e, &model, a)?,
            None => Vec::new(),
        };
        // An explanation cut short by Ctrl-C is not printed as if it were complete.
        photonscope_core::interrupt::check()?;
        let text = if a.json {
            to_text(&model)
        } else {
            explain_text(&model, a.rows)
        };
        Ok((text, files))
    })??;
    photonscope_core::interrupt::check()?;
    if let Some(dir) = &a.out {
        write_files(dir, &files)?;
    }
    print!("{text}");
    Ok(())
}

/// explain --out's pictures: the pixel's photon-map gathers, and final gathering's
/// (one gather's rays and the cache lookup). With final gathering the eye pass searches
/// no global map at a diffuse hit: where no map was searched, the gather pictures show
/// the global map's estimate that final gathering replaces, computed by the same
/// function with --final-gather 0.
fn explain_files(
    scene: &Scene,
    settings: &Settings,
    maps: &PhotonMaps,
    ctx: &Context,
    e: &photonscope_inspect::explain::Explained,
    model: &photonscope_inspect::explain::ExplainAnswer,
    a: &ExplainArgs,
) -> Result<Files> {
    let name = scene_name(ctx);
    let sample = a.sample as usize;
    let [x, y] = model.pixel;
    let mut figures = gather_figures(ctx, e, sample, &name)?;
    if figures.is_empty() && settings.photons.final_gather > 0 {
        let mut direct = settings.clone();
        direct.photons.final_gather = 0;
        let ctx = Context::new(scene, &direct, maps);
        let e = explain_pixel_keeping(&ctx, x, y, Some(sample));
        figures = gather_figures(&ctx, &e, sample, &name)?;
        if !figures.is_empty() && !a.scene.quiet {
            eprintln!(
                "photonscope: note: pixel {x},{y} takes its indirect light from final gathering; \
                 the gather pictures show the global map's estimate at its diffuse hits as \
                 --final-gather 0 computes it (final-gather.png shows the gather itself)"
            );
        }
    }
    // explain renders no frame: the pictures render the pixels they show.
    let backdrop = photonscope_inspect::backdrop::Backdrop::Rendered;
    figures.extend(final_gather_figure(ctx, model, &name, backdrop)?);
    figures.extend(cache_lookup_figure(ctx, model, &name, backdrop)?);
    if let Some(s) = &model.sppm {
        figures.extend(photonscope_inspect::sppm::disc_figure::sppm_disc_figure(
            s,
            model.pixel,
            &name,
        )?);
    }
    gather_files(ctx, e, sample, figures)
}

fn kind(m: MapArg) -> MapKind {
    match m {
        MapArg::Global => MapKind::Global,
        MapArg::Caustic => MapKind::Caustic,
    }
}

/// `trace --from-json FILE`: the saved answer's text, checked against the scene, the
/// map and the photon asked for.
fn trace_saved(a: &TraceArgs, file: &std::path::Path) -> Result<()> {
    let saved = saved::read(file, Question::Trace)?;
    saved::check_scene(file, &saved, &a.scene.scene)?;
    let map = a.map.map(|m| kind(m).name().to_string());
    let text = match &saved {
        Saved::Life(l) => {
            saved::check_field(file, "map", l.map.name(), "--map", map)?;
            let photon = a.photon.map(|p| p.to_string());
            saved::check_field(
                file,
                "emission",
                &l.emission.to_string(),
                "--photon",
                photon,
            )?;
            life_json_or_text(a, l)
        }
        Saved::Batch(b) => {
            saved::check_field(file, "map", b.map.name(), "--map", map)?;
            batch_text(a, b)
        }
        Saved::Range(r) => {
            saved::check_field(file, "map", &r.map, "--map", map)?;
            range_json_or_text(a, r)
        }
        _ => unreachable!("saved::read returns the question asked"),
    };
    print_saved(text)
}

/// Runs `photonscope trace`.
pub fn trace(a: &TraceArgs) -> Result<()> {
    if let Some(file) = &a.from_json {
        return trace_saved(a, file);
    }
    let (scene, settings) = a.scene.load()?;
    if let Some(dir) = &a.out {
        photonscope_core::output::check_folder_target(dir)?;
    }
    let k = kind(a.map.unwrap_or(MapArg::Global));
    let batch = a.stored.as_ref().filter(|s| s.batch);
    if batch.is_some() && a.out.is_some() {
        return Err(Error::input(
            "trace --out draws one photon's path: give --stored a single index with --out, or leave --out out for many",
        ));
    }
    let what = match (a.range, &a.stored, a.node) {
        (Some((lo, hi)), _, _) => TraceWhat::Range(lo, hi),
        (None, Some(s), _) => TraceWhat::Stored(s.indices.first().copied().unwrap_or(0)),
        (None, None, Some(i)) => TraceWhat::Node(i),
        _ => TraceWhat::Photon(a.photon.unwrap_or(0)),
    };
    let store = crate::run_cache::open(&a.run_cache.to_where(), a.scene.quiet)?;
    let (text, files) = a.scene.with_threads(|| -> Result<(String, Files)> {
        let runs = crate::run_cache::runs(store.as_ref(), &scene, &settings);
        if a.out.is_some() {
            // The pictures draw the path over the render: the whole run, as dump makes it.
            let budget = a.scene.budget();
            budget.check_run(&scene, &settings, photonscope_core::estimate::Holds::Dump)?;
            let limit = budget.photon_limit_kept(photonscope_core::estimate::dump_bytes(&settings));
            let run = crate::run_cache::dump_run(runs.store(), &scene, &settings, limit, &Silent);
            photonscope_core::interrupt::check()?;
            budget.check_maps(&run.maps)?;
            let reply = trace_answer(&scene, &settings, &run.maps, k, what)?;
            let files = match &reply {
                TraceReply::Life(l) => trace_files(l, &run, k)?,
                TraceReply::Range(_) => Vec::new(),
            };
            return Ok((trace_text(a, &reply), files));
        }
        // A photon's life reads the pass and the maps, no precomputed irradiance.
        let (maps, _) = maps_for_debugging(
            &runs,
            &scene,
            &settings,
            a.scene.budget(),
            BuildOptions::MAPS_ONLY,
        )?;
        if let Some(list) = batch {
            let b = trace_batch(&scene, &settings, &maps, k, &list.indices)?;
            return Ok((batch_text(a, &b), Vec::new()));
        }
        let reply = trace_answer(&scene, &settings, &maps, k, what)?;
        Ok((trace_text(a, &reply), Vec::new()))
    })??;
    photonscope_core::interrupt::check()?;
    if let Some(dir) = &a.out {
        write_files(dir, &files)?;
    }
    print!("{text}");
    Ok(())
}

/// `trace`'s answer as the command prints it.
fn trace_text(a: &TraceArgs, reply: &TraceReply) -> String {
    match reply {
        TraceReply::Range(r) => range_json_or_text(a, r),
        TraceReply::Life(l) => life_json_or_text(a, l),
    }
}

/// A range's accounting as JSON or as text.
fn range_json_or_text(a: &TraceArgs, r: &RangeAnswer) -> String {
    if a.json {
        to_text(r)
    } else {
        range_text(r)
    }
}

/// One photon's life as JSON or as text: under the defaults, a line first says that
/// the caustic map's pass is traced with `--map caustic` when the run has that map.
fn life_json_or_text(a: &TraceArgs, l: &TraceAnswer) -> String {
    if a.json {
        return to_text(l);
    }
    let mut out = String::new();
    if a.map.is_none() && l.caustic_map_photons > 0 {
        out.push_str(
            "(the global map's pass: --map caustic traces the caustic map's photon instead)\n",
        );
    }
    out.push_str(&life_text(l));
    out
}

/// `trace --stored 3,17,40..60` as the command prints it: each life as `--stored I`
/// prints it, one after another (a blank line between), or the batch as JSON.
fn batch_text(a: &TraceArgs, b: &TraceBatch) -> String {
    if a.json {
        return to_text(b);
    }
    let mut out = String::new();
    if a.map.is_none() && b.caustic_map_photons > 0 {
        out.push_str(
            "(the global map's pass: --map caustic traces the caustic map's photons instead)\n",
        );
    }
    for (k, l) in b.lives.iter().enumerate() {
        if k > 0 {
            out.push('\n');
        }
        out.push_str(&format!("stored photon {}:\n", b.stored[k]));
        out.push_str(&life_text(l));
    }
    out
}

/// trace-render.png, trace-top.png and their manifest.json.
fn trace_files(
    l: &photonscope_inspect::trace::TraceAnswer,
    run: &photonscope_inspect::dump::Run,
    map: MapKind,
) -> Result<Files> {
    let view = photonscope_inspect::dump::View::new(run);
    let plan = photonscope_inspect::plan::Plan::of(run.scene);
    let figs =
        photonscope_inspect::trace::figure::trace_figures(l, &view, &plan, &run.scene_name())?;
    use photonscope_inspect::set_manifest::{version, TraceCommand, TraceSet};
    let about = TraceSet {
        photonscope_version: version(),
        command: TraceCommand::Trace,
        scene: run.scene.path.display().to_string(),
        map,
        photon: l.emission,
        settings: photonscope_inspect::dump::settings_json(run.settings),
    };
    photonscope_inspect::figures::encode_set(&figs, about)
}

/// Where `query` searches, from its flags.
fn query_at(a: &QueryArgs) -> Result<QueryAt> {
    Ok(match a.pixel {
        Some((x, y)) => QueryAt::Pixel(x, y),
        None => {
            let p = Vec3::from_array(a.at.unwrap_or_default());
            let n = match a.normal {
                Some(n) => Some(
                    Vec3::from_array(n)
                        .try_normalize()
                        .ok_or_else(|| Error::input("--normal must not have zero length"))?,
                ),
                None => None,
            };
            QueryAt::Point(p, n)
        }
    })
}

/// The step pictures `query --out` draws, from its flags.
fn step_pictures(a: &QueryArgs) -> photonscope_inspect::query::figure::StepPictures {
    use photonscope_inspect::query::figure::StepPictures;
    match (a.steps, a.per_step) {
        (false, _) => StepPictures::None,
        (true, false) => StepPictures::Grouped,
        (true, true) => StepPictures::PerStep,
    }
}

/// Runs `photonscope query`.
pub fn query(a: &QueryArgs) -> Result<()> {
    if let Some(file) = &a.from_json {
        let saved = saved::read(file, Question::Query)?;
        saved::check_scene(file, &saved, &a.scene.scene)?;
        let Saved::Query(m) = saved else {
            unreachable!("saved::read returns the question asked")
        };
        let made = match m.pixel {
            Some([x, y]) => pixel_flag((x, y)),
            None => "absent (a search at a point)".to_string(),
        };
        saved::check_field(file, "pixel", &made, "--pixel", a.pixel.map(pixel_flag))?;
        return print_saved(if a.json { to_text(&*m) } else { query_text(&m) });
    }
    let (scene, settings) = a.scene.load()?;
    if let Some(p) = a.pixel {
        photonscope_inspect::answers::check_pixel(&settings, p)?;
    }
    if let Some(dir) = &a.out {
        photonscope_core::output::check_folder_target(dir)?;
    }
    if a.photon_map.is_some() {
        crate::photon_map::refuse_without_a_map(settings.render.method, "has nothing to replace")?;
    }
    let k = kind(a.map);
    let at = query_at(a)?;
    let order = a.order;
    let store = match &a.photon_map {
        Some(_) => None,
        None => crate::run_cache::open(&a.run_cache.to_where(), a.scene.quiet)?,
    };
    let (text, files) = a.scene.with_threads(|| -> Result<(String, Files)> {
        let runs = crate::run_cache::runs(store.as_ref(), &scene, &settings);
        // The search reads neither the precomputed irradiance nor an irradiance cache:
        // build neither. The pixel's diffuse point is found by its first sample's
        // camera path, which reaches it before any final-gather ray is drawn, so the
        // point is the one the full render searches at.
        let maps = match &a.photon_map {
            // Another renderer's photons, searched in photonscope's kd-tree over them.
            Some(f) => crate::photon_map::maps_within(f, &scene, a.scene.budget(), 0)?,
            None => {
                maps_for_debugging(&runs, &scene, &settings, a.scene.budget(), BuildOptions::MAPS_ONLY)?.0
            }
        };
        let ctx = Context::without_cache(&scene, &settings, &maps);
        let (model, q) = query_answer(&ctx, k, at, order)?;
        let files = match (&a.out, &q) {
            (Some(_), Some(q)) => query_files(q, &model, maps.stage(k), &scene.path, &settings, step_pictures(a))?,
            (Some(_), None) => {
                return Err(Error::input(
                    "query --out draws a kd-tree search; under --method sppm the search at a pixel is SPPM's grid search, which --json and the text show",
                ))
            }
            (None, _) => Vec::new(),
        };
        Ok((if a.json { to_text(&model) } else { query_text(&model) }, files))
    })??;
    photonscope_core::interrupt::check()?;
    if let Some(dir) = &a.out {
        write_files(dir, &files)?;
    }
    print!("{text}");
    Ok(())
}
