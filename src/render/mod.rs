//! The eye pass: camera rays, the three render methods, and the frame they fill.
//!
//! Each pixel sample has its own random stream (seed, pixel, sample) and pixels are
//! computed independently, so a frame is byte-identical with any number of threads.
//! [`render_pixel`] is the one function that says what a pixel is; `render` calls it
//! for every pixel and `explain` for one, with a recorder attached.

pub mod cache;
mod direct;
pub mod edges;
mod error;
mod film;
mod jensen;
mod pathtrace;
pub mod sppm;

pub use cache::IrradianceCache;
pub use direct::{direct_light, strata, ShadowRays, PILOT_SHADOW_RAYS};
pub use error::{light_mask, masked_relative_rms, LIGHT_MARGIN};
pub use film::{linear_to_srgb8, Frame, PixelAnomalies};
pub use jensen::{gather_ray, GatherHit};

use crate::geometry::{Normals, SurfaceHit};
use crate::material::Rgb;
use crate::photon::{caustic_params, global_params, GatherParams, NearestHeap, PhotonMaps, Use};
use crate::progress::{Progress, Silent};
use crate::record::{Event, NoRecord, Recorder};
use crate::rng::{Sampler, Stream};
use crate::scene::Scene;
use crate::settings::{Method, Settings};
use rayon::prelude::*;

/// Everything the eye pass reads: scene, settings and photon maps.
pub struct Context<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// Settings after overrides.
    pub settings: &'a Settings,
    /// The photon maps (empty ones for the path tracer).
    pub maps: &'a PhotonMaps,
    /// Gather settings of the caustic estimate.
    pub caustic: GatherParams,
    /// Gather settings of the global estimate (indirect only for jensen, all for seed).
    pub global: GatherParams,
    /// The irradiance cache, when final gathering uses one.
    pub cache: Option<IrradianceCache>,
    /// Time spent placing the cache's records.
    pub cache_time: std::time::Duration,
}

impl<'a> Context<'a> {
    /// The context for rendering `scene` with `settings` from `maps`, with its
    /// irradiance cache placed when the settings ask for one.
    pub fn new(scene: &'a Scene, settings: &'a Settings, maps: &'a PhotonMaps) -> Self {
        Self::with_progress(scene, settings, maps, &Silent)
    }

    /// [`Context::new`], reporting the cache's placement to `progress`.
    pub fn with_progress(
        scene: &'a Scene,
        settings: &'a Settings,
        maps: &'a PhotonMaps,
        progress: &dyn Progress,
    ) -> Self {
        let use_photons = match settings.render.method {
            Method::Jensen => Use::IndirectOnly,
            _ => Use::All,
        };
        let mut ctx = Context {
            scene,
            settings,
            maps,
            caustic: caustic_params(settings),
            global: global_params(settings, use_photons),
            cache: None,
            cache_time: std::time::Duration::ZERO,
        };
        if ctx.uses_cache() {
            let t = std::time::Instant::now();
            ctx.cache = Some(cache::build_cache(&ctx, progress));
            ctx.cache_time = t.elapsed();
        }
        ctx
    }

    /// Whether the eye pass interpolates final gathering from an irradiance cache.
    pub fn uses_cache(&self) -> bool {
        let p = &self.settings.photons;
        self.settings.render.method == Method::Jensen
            && p.final_gather > 0
            && p.cache.enabled
            && !self.maps.irradiance.is_empty()
    }
}

/// Per-thread scratch memory of the eye pass.
#[derive(Default)]
pub struct Scratch {
    /// Candidate heap of the nearest-photon searches.
    pub heap: NearestHeap,
    /// Set while an edge pixel's sub-samples are shaded ([`edges`]).
    lookup_only: bool,
}

/// The radiance of sample `sample` of pixel (`x`, `y`).
pub fn render_sample<R: Recorder>(
    ctx: &Context,
    x: u32,
    y: u32,
    sample: u32,
    scratch: &mut Scratch,
    rec: &mut R,
) -> Rgb {
    render_sample_in(ctx, x, y, sample, None, scratch, rec)
}

/// Sample `sample` of pixel (`x`, `y`); with `edge` = Some((n, surfaces)) it is one of
/// the n sub-samples of an edge pixel whose probes met `surfaces` surfaces, placed in
/// its stratum ([`edges::stratum`]).
fn render_sample_in<R: Recorder>(
    ctx: &Context,
    x: u32,
    y: u32,
    sample: u32,
    edge: Option<(u32, u32)>,
    scratch: &mut Scratch,
    rec: &mut R,
) -> Rgb {
    let r = &ctx.settings.render;
    if r.method == Method::Sppm {
        // One SPPM eye path (iteration `sample`): the light it finds without photons.
        // The photons' part needs every pixel's statistics: see `sppm::render_sppm`.
        return sppm::trace_visible(ctx.scene, ctx.settings, x, y, sample, rec).0;
    }
    let pixel = y as u64 * r.width as u64 + x as u64;
    let mut s = Sampler::new(
        ctx.settings.photons.seed,
        Stream::Pixel,
        pixel,
        sample as u64,
    );
    // One sample goes through the pixel centre; more are jittered over the pixel, and
    // an edge pixel's sub-samples each within its stratum.
    let (jx, jy) = match edge {
        Some((n, _)) => {
            let (u, v) = s.next_2d();
            edges::stratum(sample, n, u, v)
        }
        None if r.spp == 1 => (0.5, 0.5),
        None => s.next_2d(),
    };
    let ray = ctx
        .scene
        .camera
        .ray(x as f32 + jx, y as f32 + jy, r.width, r.height);
    if R::ENABLED {
        rec.record(Event::CameraRay { x, y, sample, ray });
        if let Some((samples, surfaces)) = edge {
            rec.record(Event::EdgeSample {
                sample,
                samples,
                surfaces,
            });
        }
    }
    let l = match r.method {
        Method::Jensen | Method::Seed => jensen::eye_radiance(ctx, &ray, 0, &mut s, scratch, rec),
        Method::Pathtrace => pathtrace::radiance(ctx, &ray, &mut s, rec),
        // Returned above; no SPPM sample is traced here.
        Method::Sppm => Rgb::ZERO,
    };
    if R::ENABLED {
        rec.record(Event::Sample {
            sample,
            radiance: l,
        });
    }
    l
}

/// The radiance of pixel (`x`, `y`): the mean of its samples, as written to a float
/// image. Samples that are not finite or negative are counted in `anomalies` and
/// count as black. A jensen pixel whose probe rays find a geometric edge takes
/// `edge_samples` stratified sub-samples instead of `spp` samples ([`edges`]).
pub fn render_pixel<R: Recorder>(
    ctx: &Context,
    x: u32,
    y: u32,
    scratch: &mut Scratch,
    anomalies: &mut PixelAnomalies,
    rec: &mut R,
) -> Rgb {
    let edge = edges::edge_surfaces(ctx, x, y).map(|s| (ctx.settings.render.edge_samples, s));
    let spp = edge.map_or(ctx.settings.render.spp, |e| e.0);
    scratch.lookup_only = edge.is_some();
    let mut sum = Rgb::ZERO;
    for k in 0..spp {
        let l = render_sample_in(ctx, x, y, k, edge, scratch, rec);
        if l.is_finite() && l.min_element() >= 0.0 {
            sum += l;
        } else {
            anomalies.note(x, y, k);
        }
    }
    scratch.lookup_only = false;
    sum / spp as f32
}

/// Renders the whole frame in parallel, row by row (for sppm: all its iterations).
pub fn render_frame(ctx: &Context, progress: &dyn Progress) -> Frame {
    if ctx.settings.render.method == Method::Sppm {
        let opts = sppm::SppmOptions::default();
        return sppm::render_sppm(ctx.scene, ctx.settings, &opts, progress).frame;
    }
    render_frame_with(ctx, || NoRecord, progress).0
}

/// Renders the whole frame with a fresh recorder from `make` for every pixel, and
/// returns the recorders in pixel order (row-major from the top-left).
pub fn render_frame_with<R: Recorder + Send>(
    ctx: &Context,
    make: impl Fn() -> R + Sync,
    progress: &dyn Progress,
) -> (Frame, Vec<R>) {
    render_frame_map(ctx, make, |r| r, progress)
}

/// Renders the whole frame with a fresh recorder from `make` for every pixel, and
/// returns what `keep` makes of each pixel's recorder, in pixel order. `keep` runs
/// as soon as the pixel is done, so only what it keeps is held for the whole frame.
/// Rows left after a cancel or Ctrl-C are skipped (black, with fresh recorders): the
/// caller checks [`crate::interrupt::check`] and discards the frame.
pub fn render_frame_map<R: Recorder + Send, T: Send>(
    ctx: &Context,
    make: impl Fn() -> R + Sync,
    keep: impl Fn(R) -> T + Sync,
    progress: &dyn Progress,
) -> (Frame, Vec<T>) {
    let (w, h) = (ctx.settings.render.width, ctx.settings.render.height);
    progress.begin("rendering", h as u64);
    // Rows go to threads at least 4 at a time: neighbouring rows gather from the same
    // photons, so a thread that keeps them finds those photons in its cache (measured:
    // the eye pass on 2 threads went from about 1.75 to 1.8-1.9 times faster than on 1).
    let rows: Vec<(Vec<Rgb>, Vec<T>, PixelAnomalies)> = (0..h)
        .into_par_iter()
        .with_min_len(4)
        .map_init(Scratch::default, |scratch, y| {
            let mut anomalies = PixelAnomalies::default();
            let mut recs = Vec::with_capacity(w as usize);
            if progress.cancelled() || crate::interrupt::requested() {
                // The result will be thrown away: skip the row's work.
                recs.extend((0..w).map(|_| keep(make())));
                return (vec![Rgb::ZERO; w as usize], recs, anomalies);
            }
            let row = (0..w)
                .map(|x| {
                    let mut rec = make();
                    let l = render_pixel(ctx, x, y, scratch, &mut anomalies, &mut rec);
                    recs.push(keep(rec));
                    l
                })
                .collect();
            progress.advance(1);
            (row, recs, anomalies)
        })
        .collect();
    progress.end();
    let mut frame = Frame::new(w, h);
    frame.pixels.clear();
    let mut all = Vec::with_capacity(w as usize * h as usize);
    for (row, recs, a) in rows {
        frame.pixels.extend(row);
        all.extend(recs);
        frame.anomalies.merge(&a);
    }
    (frame, all)
}

/// Reports an eye-path hit at `depth` specular bounces, with its normals `n` (facing
/// the ray's origin); free with [`NoRecord`].
#[inline(always)]
pub(crate) fn record_hit<R: Recorder>(rec: &mut R, depth: u32, hit: &SurfaceHit, n: Normals) {
    if R::ENABLED {
        rec.record(Event::Hit {
            depth,
            object: hit.tag.object,
            material: hit.tag.material,
            p: hit.p,
            n: n.ng,
            ns: n.shading(),
            t: hit.t,
        });
    }
}
