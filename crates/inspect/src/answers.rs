//! The debugger's answers: one function per question (`explain`, `trace`, `query`)
//! that checks the question against the run and builds its model, called by both the
//! `photonscope` subcommands and the browser debugger (`photonscope serve`), so that
//! the server's API returns the very bytes the command prints with `--json`.
//!
//! Each function first checks its question against the run (pixel inside the image,
//! photon inside the pass) with the same message the command line gives.

use super::explain::{answer as explain_model, explain_pixel_keeping, ExplainAnswer};
use super::query::{
    answer as query_model, run_query_in_order, sppm_answer, Query, QueryAnswer, SearchOrder,
};
use super::text::Names;
use super::trace::{
    life_answer, range_answer, resolve_photon, trace_one, trace_range, PhotonRef, RangeAnswer,
    TraceAnswer,
};
use super::values::to_text;
use glam::Vec3;
use photonscope_core::error::{Error, Result};
use photonscope_core::method;
use photonscope_core::photon::{MapKind, PhotonMaps, Use};
use photonscope_core::render::pixel_gather::PixelGatherRecorder;
use photonscope_core::render::{Context, PixelAnomalies, Scratch};
use photonscope_core::scene::Scene;
use photonscope_core::settings::Settings;

/// Checks that pixel (`x`, `y`) lies inside the image.
pub fn check_pixel(settings: &Settings, (x, y): (u32, u32)) -> Result<()> {
    let (w, h) = (settings.render.width, settings.render.height);
    if x >= w || y >= h {
        return Err(Error::input(format!(
            "--pixel {x},{y} is outside the {w}x{h} image (0,0 is the top-left pixel)"
        )));
    }
    Ok(())
}

/// Checks a pixel and a sample index of it.
pub fn check_explain(settings: &Settings, pixel: (u32, u32), sample: u32) -> Result<()> {
    check_pixel(settings, pixel)?;
    let (samples, what) = method::get(settings.render.method).samples(settings);
    if sample >= samples {
        return Err(Error::input(format!(
            "--sample {sample} is not below the {samples} {what}"
        )));
    }
    Ok(())
}

/// `photonscope explain`: the model of pixel `pixel`, sample `sample`.
pub fn explain_answer(ctx: &Context, pixel: (u32, u32), sample: u32) -> Result<ExplainAnswer> {
    check_explain(ctx.settings, pixel, sample)?;
    // Only the sample shown keeps its events: memory does not grow with --spp.
    let e = explain_pixel_keeping(ctx, pixel.0, pixel.1, Some(sample as usize));
    photonscope_core::interrupt::check()?;
    check_sample_of(&e, sample)?;
    let names = Names::for_run(ctx.scene, ctx.maps, ctx.settings);
    Ok(explain_model(ctx, &e, sample as usize, &names))
}

/// Checks that the explained pixel has sample `sample`: an edge pixel takes
/// `edge_samples` sub-samples, any other `spp` samples (or SPPM's iterations).
pub fn check_sample_of(e: &crate::explain::Explained, sample: u32) -> Result<()> {
    let n = e.samples.len();
    if (sample as usize) < n || matches!(e.story, photonscope_core::method::PixelStory::Sppm(_)) {
        return Ok(());
    }
    Err(Error::input(format!(
        "--sample {sample} is not below the {n} samples of pixel {},{}",
        e.x, e.y
    )))
}

/// `photonscope explain --json`: pixel `pixel`, sample `sample`, as JSON text.
pub fn explain_json(ctx: &Context, pixel: (u32, u32), sample: u32) -> Result<String> {
    Ok(to_text(&explain_answer(ctx, pixel, sample)?))
}

/// What `trace` follows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TraceWhat {
    /// One photon, by emission index.
    Photon(u32),
    /// One photon, by its index among the map's stored photons.
    Stored(u32),
    /// One photon, by its heap index (kd-tree node).
    Node(u32),
    /// Photons `a..b` (a included, b not), summarised.
    Range(u32, u32),
}

impl TraceWhat {
    /// The photon named, as [`resolve_photon`] takes it (`None` for a range).
    pub fn photon_ref(self) -> Option<PhotonRef> {
        match self {
            TraceWhat::Photon(i) => Some(PhotonRef::Emission(i)),
            TraceWhat::Stored(i) => Some(PhotonRef::Stored(i)),
            TraceWhat::Node(i) => Some(PhotonRef::Node(i)),
            TraceWhat::Range(..) => None,
        }
    }
}

/// Checks that the photons asked for were emitted in map `k`'s pass.
pub fn check_trace(maps: &PhotonMaps, k: MapKind, what: TraceWhat) -> Result<()> {
    let st = maps.stage(k);
    let emitted = st.pass.emitted;
    match what {
        TraceWhat::Range(lo, hi) if hi as u64 > emitted => Err(Error::input(format!(
            "--range {lo}..{hi} goes past the {emitted} photons emitted for the {} map",
            k.name()
        ))),
        TraceWhat::Range(..) => Ok(()),
        w => match w.photon_ref() {
            Some(r) => resolve_photon(st, r).map(|_| ()).map_err(Error::input),
            None => Ok(()),
        },
    }
}

/// `trace`'s answer: one photon's life, or a range's accounting.
pub enum TraceReply {
    /// One photon.
    Life(TraceAnswer),
    /// A range.
    Range(RangeAnswer),
}

/// `photonscope trace` of map `k`'s pass: the model of its answer. It reads only the
/// scene, the settings and the maps' passes (no eye pass, no cache).
pub fn trace_answer(
    scene: &Scene,
    settings: &Settings,
    maps: &PhotonMaps,
    k: MapKind,
    what: TraceWhat,
) -> Result<TraceReply> {
    check_trace(maps, k, what)?;
    let st = maps.stage(k);
    let seed = settings.photons.seed;
    Ok(match what {
        TraceWhat::Range(lo, hi) => TraceReply::Range(range_answer(
            &trace_range(scene, &st.pass, lo, hi, seed),
            scene,
            k,
        )),
        w => {
            let r = w.photon_ref().unwrap_or(PhotonRef::Emission(0));
            let (id, how) = resolve_photon(st, r).map_err(Error::input)?;
            let life = trace_one(scene, &st.pass, id, seed);
            let names = Names::for_run(scene, maps, settings);
            TraceReply::Life(life_answer(&life, scene, &names, how))
        }
    })
}

/// `photonscope trace --stored 3,17,40..60`: the life of each photon of map `k` named by
/// its stored index in `stored`, from one run, in the order asked; each as
/// [`trace_answer`] gives it for that photon alone.
pub fn trace_batch(
    scene: &Scene,
    settings: &Settings,
    maps: &PhotonMaps,
    k: MapKind,
    stored: &[u32],
) -> Result<crate::trace::TraceBatch> {
    let st = maps.stage(k);
    let names = Names::for_run(scene, maps, settings);
    let lives = stored
        .iter()
        .map(|&i| {
            let (id, how) = resolve_photon(st, PhotonRef::Stored(i)).map_err(Error::input)?;
            let life = trace_one(scene, &st.pass, id, settings.photons.seed);
            Ok(life_answer(&life, scene, &names, how))
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(crate::trace::TraceBatch {
        schema_version: crate::SCHEMA_VERSION,
        scene: scene.path.display().to_string(),
        caustic_map_photons: maps.caustic.map.len(),
        map: k,
        stored: stored.to_vec(),
        lives,
    })
}

/// `photonscope trace --json` of map `k`'s pass, as JSON text.
pub fn trace_json(ctx: &Context, k: MapKind, what: TraceWhat) -> Result<String> {
    Ok(
        match trace_answer(ctx.scene, ctx.settings, ctx.maps, k, what)? {
            TraceReply::Life(a) => to_text(&a),
            TraceReply::Range(a) => to_text(&a),
        },
    )
}

/// Where `query` searches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum QueryAt {
    /// At this pixel, exactly as the method's own search there.
    Pixel(u32, u32),
    /// At a point, optionally with the surface normal photons are tested against.
    Point(Vec3, Option<Vec3>),
}

/// Runs `query`'s recorded kd-tree search in map `k`, in `order` (`None` under a
/// per-frame method at a pixel, whose search is not a kd-tree's: see [`query_answer`]).
pub fn search_in_order(
    ctx: &Context,
    k: MapKind,
    at: QueryAt,
    order: SearchOrder,
) -> Result<Query> {
    let params = match k {
        MapKind::Global => ctx.global,
        MapKind::Caustic => ctx.caustic,
    };
    let (p, normal, uses) = match at {
        QueryAt::Pixel(x, y) => {
            check_pixel(ctx.settings, (x, y))?;
            let method = method::get(ctx.settings.render.method);
            let reads = match k {
                MapKind::Global => method.reads_global_map(),
                MapKind::Caustic => method.reads_caustic_map(),
            };
            if !reads {
                return Err(Error::input(format!(
                    "pixel {x},{y}: --method {} reads no {} photon map, so it makes no search at its pixels; search the map at a point with --at X,Y,Z, or query a method that reads it",
                    method.name(),
                    k.name()
                )));
            }
            let mut rec = PixelGatherRecorder::default();
            photonscope_core::render::render_pixel(
                ctx,
                x,
                y,
                &mut Scratch::default(),
                &mut PixelAnomalies::default(),
                &mut rec,
            );
            let g = rec.best.ok_or_else(|| {
                Error::input(format!(
                    "pixel {x},{y} reaches no diffuse surface: there is no gather to show"
                ))
            })?;
            (g.p, Some(g.n), params.use_photons)
        }
        QueryAt::Point(p, normal) => (p, normal, Use::All),
    };
    Ok(run_query_in_order(
        ctx.maps.stage(k),
        k,
        p,
        normal,
        params.n,
        params.max_radius,
        uses,
        order,
    ))
}

/// `photonscope query`: the model of the search, and the recorded kd-tree search it was
/// made from (for the step pictures; `None` for SPPM's own search at a pixel).
pub fn query_answer(
    ctx: &Context,
    k: MapKind,
    at: QueryAt,
    order: SearchOrder,
) -> Result<(QueryAnswer, Option<Query>)> {
    let method = ctx.settings.render.method;
    if let (QueryAt::Pixel(x, y), true) = (at, method::get(method).renders_whole_frames()) {
        check_pixel(ctx.settings, (x, y))?;
        let fs = method::frame_search(ctx, x, y).ok_or_else(|| {
            Error::input(format!(
                "pixel {x},{y}: no SPPM iteration left a visible point there, so SPPM makes no search at it"
            ))
        })?;
        let mut a = sppm_answer(ctx, &fs);
        a.pixel = Some([x, y]);
        return Ok((a, None));
    }
    let q = search_in_order(ctx, k, at, order)?;
    let names = Names::for_run(ctx.scene, ctx.maps, ctx.settings);
    let mut a = query_model(&q, ctx.maps.stage(k), &names, method.name());
    if let QueryAt::Pixel(x, y) = at {
        a.pixel = Some([x, y]);
    }
    if let Some(sentence) = final_gather_note(ctx, k, at) {
        a.header.insert(1.min(a.header.len()), sentence);
    }
    if let Some(o) = &ctx.maps.origin {
        let m = crate::origin::OtherMap::of(o, ctx.scene, ctx.settings);
        a.header.insert(0, m.replaces.clone());
        a.photon_map = Some(m);
    }
    Ok((a, Some(q)))
}

/// The sentence that says which search a pixel's query shows when the method
/// final-gathers: its indirect light does not read the global map at the pixel, so the
/// search shown is the one the map's direct estimate makes there (`--final-gather 0`).
fn final_gather_note(ctx: &Context, k: MapKind, at: QueryAt) -> Option<String> {
    let p = &ctx.settings.photons;
    // Another program's map has no precomputed irradiance: the pixel reads it directly.
    let gathers = ctx.shading.final_gathers && p.final_gather > 0 && ctx.maps.origin.is_none();
    if !(gathers && k == MapKind::Global && matches!(at, QueryAt::Pixel(..))) {
        return None;
    }
    let how = if p.cache.enabled {
        "interpolated from the irradiance cache's records"
    } else {
        "gathered with rays over the hemisphere"
    };
    Some(format!(
        "at these settings the pixel's indirect light comes from final gathering (--final-gather {}), {how}, which makes no global-map search at the pixel (explain shows it); shown is the search the global map's direct estimate makes here, as with --final-gather 0",
        p.final_gather
    ))
}

/// `photonscope query --json --order ORDER` in map `k`, as JSON text.
pub fn query_json(ctx: &Context, k: MapKind, at: QueryAt, order: SearchOrder) -> Result<String> {
    Ok(to_text(&query_answer(ctx, k, at, order)?.0))
}
