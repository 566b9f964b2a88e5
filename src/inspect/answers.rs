//! The debugger's answers exactly as the command line prints them in JSON: one function
//! per question (`explain`, `trace`, `query`), called by both the `photonscope`
//! subcommands and the browser debugger (`photonscope serve`), so that the two cannot
//! drift apart — the server's API returns the very bytes the command prints.
//!
//! Each function first checks its question against the run (pixel inside the image,
//! photon inside the pass) with the same message the command line gives.

use super::dump::settings_json;
use super::explain::{explain_pixel_keeping, to_json as explain_to_json};
use super::json;
use super::pixel_gather::PixelGatherRecorder;
use super::query::{run_query_in_order, to_json as query_to_json, Query, SearchOrder};
use super::text::Names;
use super::trace::{life_json, range_json, resolve_photon, trace_one, trace_range, PhotonRef};
use crate::error::{Error, Result};
use crate::photon::{MapKind, MapStage, PhotonMaps, Use};
use crate::render::{render_pixel, Context, PixelAnomalies, Scratch};
use crate::settings::Settings;
use glam::Vec3;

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
    if sample >= settings.render.spp {
        return Err(Error::input(format!(
            "--sample {} is not below the {} samples per pixel",
            sample, settings.render.spp
        )));
    }
    Ok(())
}

/// `photonscope explain --json`: pixel `pixel`, sample `sample`, as JSON text.
pub fn explain_json(ctx: &Context, pixel: (u32, u32), sample: u32) -> Result<String> {
    check_explain(ctx.settings, pixel, sample)?;
    // Only the sample shown keeps its events: memory does not grow with --spp.
    let e = explain_pixel_keeping(ctx, pixel.0, pixel.1, Some(sample as usize));
    let names = Names::for_run(ctx.scene, ctx.maps, ctx.settings);
    Ok(json::to_text(&explain_to_json(
        &e,
        sample as usize,
        &names,
        settings_json(ctx.settings),
    )))
}

/// One map's stage.
pub fn stage(maps: &PhotonMaps, k: MapKind) -> &MapStage {
    match k {
        MapKind::Global => &maps.global,
        MapKind::Caustic => &maps.caustic,
    }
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
    let st = stage(maps, k);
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

/// `photonscope trace --json` of map `k`'s pass, as JSON text.
pub fn trace_json(ctx: &Context, k: MapKind, what: TraceWhat) -> Result<String> {
    check_trace(ctx.maps, k, what)?;
    let st = stage(ctx.maps, k);
    let seed = ctx.settings.photons.seed;
    Ok(match what {
        TraceWhat::Range(lo, hi) => {
            json::to_text(&range_json(&trace_range(ctx.scene, &st.pass, lo, hi, seed)))
        }
        w => {
            let r = w.photon_ref().unwrap_or(PhotonRef::Emission(0));
            let (id, _) = resolve_photon(st, r).map_err(Error::input)?;
            let life = trace_one(ctx.scene, &st.pass, id, seed);
            let names = Names::for_run(ctx.scene, ctx.maps, ctx.settings);
            json::to_text(&life_json(&life, &names))
        }
    })
}

/// Where `query` searches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum QueryAt {
    /// At this pixel's diffuse hit, exactly as the renderer's gather there.
    Pixel(u32, u32),
    /// At a point, optionally with the surface normal photons are tested against.
    Point(Vec3, Option<Vec3>),
}

/// Runs `query`'s recorded search in map `k`, in the renderer's order.
pub fn search(ctx: &Context, k: MapKind, at: QueryAt) -> Result<Query> {
    search_in_order(ctx, k, at, SearchOrder::Renderer)
}

/// Runs `query`'s recorded search in map `k`, in `order`.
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
            let mut rec = PixelGatherRecorder::default();
            render_pixel(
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
        stage(ctx.maps, k),
        k,
        p,
        normal,
        params.n,
        params.max_radius,
        uses,
        order,
    ))
}

/// `photonscope query --json` in map `k`, as JSON text.
pub fn query_json(ctx: &Context, k: MapKind, at: QueryAt) -> Result<String> {
    query_json_in_order(ctx, k, at, SearchOrder::Renderer)
}

/// `photonscope query --json --order ORDER` in map `k`, as JSON text (its `steps` are
/// the search step by step, what `query --steps` draws).
pub fn query_json_in_order(
    ctx: &Context,
    k: MapKind,
    at: QueryAt,
    order: SearchOrder,
) -> Result<String> {
    let q = search_in_order(ctx, k, at, order)?;
    let names = Names::for_run(ctx.scene, ctx.maps, ctx.settings);
    Ok(json::to_text(&query_to_json(&q, &names)))
}
