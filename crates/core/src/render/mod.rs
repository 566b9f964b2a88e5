//! The eye pass: camera rays, every render method's pixel (or frame), and the frame
//! they fill.
//!
//! Each pixel sample has its own random stream (seed, pixel, sample) and pixels are
//! computed independently, so a frame is byte-identical with any number of threads.
//! [`render_pixel`] is the one function that says what a pixel is, for the eye path the
//! method's [`Shading`] names; `render` calls it for every pixel and `explain` for one,
//! with a recorder attached. Which method runs is not asked here: the method registry
//! (`crate::method`) makes the context's shading.

pub mod cache;
mod direct;
pub mod edges;
mod error;
mod film;
mod gather;
pub(crate) mod jensen;
pub mod memory;
pub(crate) mod pathtrace;
mod persist;
pub mod pixel_gather;
mod sample;
mod shading;
mod shading_point;
pub mod sppm;

pub use cache::IrradianceCache;
pub use direct::{direct_light, ShadowRays, PILOT_SHADOW_RAYS};
pub use error::{light_mask, masked_relative_rms, LIGHT_MARGIN};
pub use film::{linear_to_srgb8, view_scale, Frame, PixelAnomalies, MIN_VIEW_SIDE};
pub use gather::{gather_ray, GatherHit};
pub use sample::{render_pixel, render_sample};
pub use shading::{Eye, Shading};
pub use shading_point::ShadingPoint;

use crate::geometry::{Normals, SurfaceHit};
use crate::material::Rgb;
use crate::photon::{caustic_params, global_params, GatherParams, NearestHeap, PhotonMaps};
use crate::progress::Progress;
use crate::record::{Event, Recorder};
use crate::scene::Scene;
use crate::settings::Settings;
use rayon::prelude::*;

/// Everything the eye pass reads: scene, settings, photon maps and what the method's
/// pixels compute. `crate::method` makes it for the settings' method (`Context::new`).
pub struct Context<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// Settings after overrides.
    pub settings: &'a Settings,
    /// What the method's eye pass computes.
    pub shading: Shading,
    /// The photon maps (empty ones for the path tracer).
    pub maps: &'a PhotonMaps,
    /// Gather settings of the caustic estimate.
    pub caustic: GatherParams,
    /// Gather settings of the global estimate (indirect only for jensen, all for seed).
    pub global: GatherParams,
    /// The irradiance cache, when final gathering uses one: placed for this context,
    /// or borrowed from a run that placed it (serve answers every question from one).
    pub cache: Option<std::borrow::Cow<'a, IrradianceCache>>,
    /// Time spent placing the cache's records.
    pub cache_time: std::time::Duration,
    /// The frame's edge decisions, made once by the frame render (`edges::EdgeMap`);
    /// unset, each pixel probes for itself (explain of one pixel), with the same result.
    pub edges: std::sync::OnceLock<Option<edges::EdgeMap>>,
}

impl<'a> Context<'a> {
    /// The context for rendering `scene` with `settings` from `maps` as `shading` says,
    /// with `cache` already placed (serve keeps a run's cache and answers every question
    /// from it), or none: what reads none (`query`, the stage dumps' second pass) then
    /// final-gathers uncached at each point where the shading asks for it.
    pub fn with_shading(
        scene: &'a Scene,
        settings: &'a Settings,
        maps: &'a PhotonMaps,
        shading: Shading,
        cache: Option<&'a IrradianceCache>,
    ) -> Self {
        Context {
            scene,
            settings,
            shading,
            maps,
            caustic: caustic_params(settings),
            global: global_params(settings, shading.global_photons),
            cache: cache.map(std::borrow::Cow::Borrowed),
            cache_time: std::time::Duration::ZERO,
            edges: std::sync::OnceLock::new(),
        }
    }

    /// The context with its irradiance cache placed, when it reads one and has none
    /// yet, reporting the placement to `progress`.
    pub fn placing_cache(mut self, progress: &dyn Progress) -> Self {
        if self.cache.is_none() && self.uses_cache() {
            let t = std::time::Instant::now();
            self.cache = Some(std::borrow::Cow::Owned(cache::build_cache(&self, progress)));
            self.cache_time = t.elapsed();
        }
        self
    }

    /// Whether the eye pass interpolates final gathering from an irradiance cache.
    pub fn uses_cache(&self) -> bool {
        let p = &self.settings.photons;
        self.shading.final_gathers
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
    pub(crate) lookup_only: bool,
}

/// The eye pass's driver: every pixel of the frame through `pixel` in parallel, row by
/// row, each written into the frame in place, with a fresh recorder from `make` for
/// each pixel, handed with its column to `keep` together with its row's item of
/// `rows` (one item per row, top row first: a row's slice of a per-pixel vector, or one
/// accumulator per row). `keep` runs as soon as the pixel is done, so only what it
/// keeps is held for the whole frame, and the frame is the only per-pixel buffer the
/// driver allocates. Rows left after a cancel or Ctrl-C are skipped (black, their items
/// untouched): the caller checks [`crate::interrupt::check`] and discards the frame.
/// What a pixel is, is [`render_pixel`].
pub fn render_rows_into<R: Recorder, A: Send>(
    ctx: &Context,
    rows: impl IndexedParallelIterator<Item = A>,
    make: impl Fn() -> R + Sync,
    keep: impl Fn(&mut A, u32, R) + Sync,
    pixel: impl Fn(&Context, u32, u32, &mut Scratch, &mut PixelAnomalies, &mut R) -> Rgb + Sync,
    progress: &dyn Progress,
) -> Frame {
    let (w, h) = (ctx.settings.render.width, ctx.settings.render.height);
    debug_assert_eq!(rows.len(), h as usize, "one item per row");
    progress.begin("rendering", h as u64);
    let mut frame = Frame::new(w, h);
    // Rows go to threads at least 4 at a time: neighbouring rows gather from the same
    // photons, so a thread that keeps them finds those photons in its cache (measured:
    // the eye pass on 2 threads went from about 1.75 to 1.8-1.9 times faster than on 1).
    let anomalies: Vec<PixelAnomalies> = frame
        .pixels
        .par_chunks_mut(w.max(1) as usize)
        .zip(rows)
        .enumerate()
        .with_min_len(4)
        .map_init(Scratch::default, |scratch, (y, (out, mut item))| {
            let mut anomalies = PixelAnomalies::default();
            if progress.cancelled() || crate::interrupt::requested() {
                // The result will be thrown away: skip the row's work.
                return anomalies;
            }
            for (x, l) in (0..w).zip(out.iter_mut()) {
                let mut rec = make();
                *l = pixel(ctx, x, y as u32, scratch, &mut anomalies, &mut rec);
                keep(&mut item, x, rec);
            }
            progress.advance(1);
            anomalies
        })
        .collect();
    progress.end();
    for a in &anomalies {
        frame.anomalies.merge(a);
    }
    frame
}

/// [`render_rows_into`] keeping what `keep` makes of each pixel's recorder, in pixel
/// order (row-major from the top-left), written in place into one vector of
/// `width × height` items (a cancelled run's rows keep `T::default()`).
pub fn render_rows<R: Recorder, T: Default + Send>(
    ctx: &Context,
    make: impl Fn() -> R + Sync,
    keep: impl Fn(R) -> T + Sync,
    pixel: impl Fn(&Context, u32, u32, &mut Scratch, &mut PixelAnomalies, &mut R) -> Rgb + Sync,
    progress: &dyn Progress,
) -> (Frame, Vec<T>) {
    let (w, h) = (ctx.settings.render.width, ctx.settings.render.height);
    let mut all: Vec<T> = std::iter::repeat_with(T::default)
        .take(w as usize * h as usize)
        .collect();
    let rows = all.par_chunks_mut(w.max(1) as usize);
    let frame = render_rows_into(
        ctx,
        rows,
        make,
        |row, x, rec| row[x as usize] = keep(rec),
        pixel,
        progress,
    );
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
