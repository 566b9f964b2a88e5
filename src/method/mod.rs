//! The render methods, in one registry: each method's name, the maps it needs,
//! whether it renders per ray or per frame, and what it contributes to `explain` and
//! `query`. render, dump, explain, query, trace and serve all go through here, so no
//! method is special-cased anywhere else.
//!
//! The shading code itself stays with the eye pass (`render::jensen`, `render::pathtrace`,
//! `render::sppm`); this module says which of it a method runs.

use crate::material::Rgb;
use crate::photon::Use;
use crate::progress::Progress;
use crate::record::{Event, NoRecord, Recorder};
use crate::render::sppm::{self, watch_pixel, PixelStep, VisiblePoint};
use crate::render::{self, Context, Frame, PixelAnomalies, Scratch};
use crate::rng::{Sampler, Stream};
use crate::settings::Method;

/// How a method makes its image.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Renders {
    /// Each pixel sample is one eye path whose radiance depends on that path alone
    /// (and the maps made before the eye pass).
    PerRay,
    /// The image is made by passes over the whole frame: a pixel's value depends on
    /// every iteration (SPPM).
    PerFrame,
}

/// What a method computes where an eye path first meets a diffuse surface.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DiffuseHit {
    /// Jensen's split: direct light by shadow rays, the caustic map, and the indirect
    /// light from the global map (read directly or through final gathering).
    Split,
    /// The seed's: the global map read straight at the hit (all photons, direct ones
    /// included), plus the material's ambient term.
    GlobalMapAndAmbient,
    /// Not a photon-map shading: the method's own eye pass (path tracing, SPPM).
    Own,
}

/// What one method is and needs.
#[derive(Clone, Copy, Debug)]
pub struct MethodInfo {
    /// The method.
    pub method: Method,
    /// What it is, in one line (`--help`, the page, the docs).
    pub summary: &'static str,
    /// Whether it reads the global photon map built before the eye pass.
    pub global_map: bool,
    /// Whether it reads the caustic photon map built before the eye pass.
    pub caustic_map: bool,
    /// Whether it final-gathers when `--final-gather` is above 0 (the precomputed
    /// irradiance and the irradiance cache).
    pub final_gathers: bool,
    /// Which photons its global-map estimate uses.
    pub global_photons: Use,
    /// Per ray or per frame.
    pub renders: Renders,
    /// What it computes at an eye path's first diffuse hit.
    pub diffuse_hit: DiffuseHit,
    /// Whether its eye pass supersamples the pixels where geometric edges cross
    /// (`--edge-samples`): the methods whose sub-samples cost a cache lookup, not a gather.
    pub edge_supersamples: bool,
}

/// Every method, in the order `--help` and the page list them.
pub const METHODS: [MethodInfo; 5] = [
    MethodInfo {
        method: Method::Jensen,
        summary: "Jensen's two-pass method: shadow rays, specular recursion, the caustic map, and final gathering (or the global map read directly)",
        global_map: true,
        caustic_map: true,
        final_gathers: true,
        global_photons: Use::IndirectOnly,
        renders: Renders::PerRay,
        diffuse_hit: DiffuseHit::Split,
        edge_supersamples: true,
    },
    MethodInfo {
        method: Method::Seed,
        summary: "the CS 580 seed's method: the global map read straight at the first diffuse hit, plus the material's ambient term",
        global_map: true,
        caustic_map: false,
        final_gathers: false,
        global_photons: Use::All,
        renders: Renders::PerRay,
        diffuse_hit: DiffuseHit::GlobalMapAndAmbient,
        edge_supersamples: false,
    },
    MethodInfo {
        method: Method::SeedAsWritten,
        summary: "the seed's pseudo-code exactly as written (2π r², f_r = k_d (N·L), directions from the cube): what `photonscope check` diagnoses by name",
        global_map: true,
        caustic_map: false,
        final_gathers: false,
        global_photons: Use::All,
        renders: Renders::PerRay,
        diffuse_hit: DiffuseHit::GlobalMapAndAmbient,
        edge_supersamples: false,
    },
    MethodInfo {
        method: Method::Pathtrace,
        summary: "an unbiased path tracer with next-event estimation: the reference",
        global_map: false,
        caustic_map: false,
        final_gathers: false,
        global_photons: Use::All,
        renders: Renders::PerRay,
        diffuse_hit: DiffuseHit::Own,
        edge_supersamples: false,
    },
    MethodInfo {
        method: Method::Sppm,
        summary: "stochastic progressive photon mapping (Hachisuka and Jensen 2009): per-pixel radii that shrink over iterations of eye paths and photons",
        global_map: false,
        caustic_map: false,
        final_gathers: false,
        global_photons: Use::All,
        renders: Renders::PerFrame,
        diffuse_hit: DiffuseHit::Own,
        edge_supersamples: false,
    },
];

/// The registry's entry of `m`.
pub fn info(m: Method) -> &'static MethodInfo {
    METHODS
        .iter()
        .find(|i| i.method == m)
        .unwrap_or(&METHODS[0])
}

/// Which photons the global-map estimate of `m` uses in `scene`: the registry's
/// answer, except that a planted "direct light counted twice" (`photonscope check`'s
/// mistakes) makes an indirect-only estimate read the direct photons too.
pub fn global_photons(m: Method, scene: &crate::scene::Scene) -> Use {
    match info(m).global_photons {
        Use::IndirectOnly if scene.planted.direct_twice => Use::AllButCaustic,
        u => u,
    }
}

/// The radiance of sample `sample` of pixel (`x`, `y`) under a per-ray method; under
/// a per-frame method (SPPM), the eye path of iteration `sample` and the light it finds
/// without photons (the rest needs every pixel: see [`pixel_story`]).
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
/// its stratum (`render::edges::stratum`).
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
            render::edges::stratum(sample, n, u, v)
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
        Method::Pathtrace => render::pathtrace::radiance(ctx, &ray, &mut s, rec),
        _ => render::jensen::eye_radiance(ctx, &ray, 0, &mut s, scratch, rec),
    };
    if R::ENABLED {
        rec.record(Event::Sample {
            sample,
            radiance: l,
        });
    }
    l
}

/// The radiance of pixel (`x`, `y`) under a per-ray method: the mean of its samples,
/// as written to a float image. Samples that are not finite or negative are counted in
/// `anomalies` and count as black. A jensen pixel whose probe rays find a geometric
/// edge takes `edge_samples` stratified sub-samples instead of `spp` samples
/// (`render::edges`), each reading the irradiance cache rather than gathering.
pub fn render_pixel<R: Recorder>(
    ctx: &Context,
    x: u32,
    y: u32,
    scratch: &mut Scratch,
    anomalies: &mut PixelAnomalies,
    rec: &mut R,
) -> Rgb {
    let edge =
        render::edges::edge_surfaces(ctx, x, y).map(|s| (ctx.settings.render.edge_samples, s));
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

/// Renders the whole frame as the method does (for SPPM: all its iterations).
pub fn render_frame(ctx: &Context, progress: &dyn Progress) -> Frame {
    render_frame_keeping(ctx, progress).0
}

/// What [`render_frame_keeping`] asks SPPM to keep: only the last iteration's maps
/// (`k % u32::MAX` is never 0 for the iterations a run can have), so that
/// [`crate::budget::sppm_bytes`] with it counts one snapshot.
pub const SPPM_KEEP_LAST: u32 = u32::MAX;

/// [`render_frame`], keeping for SPPM the per-pixel state after the last iteration
/// (radius R, photon count N, flux τ and the image), exactly as the render left it.
/// `None` for a method that has no per-pixel state, and for a cancelled SPPM run.
pub fn render_frame_keeping(
    ctx: &Context,
    progress: &dyn Progress,
) -> (Frame, Option<sppm::Snapshot>) {
    match info(ctx.settings.render.method).renders {
        Renders::PerFrame => {
            let opts = sppm::SppmOptions {
                snapshot_every: Some(SPPM_KEEP_LAST),
                ..sppm::SppmOptions::default()
            };
            // A cancelled run's frame is thrown away by the caller.
            let (w, h) = (ctx.settings.render.width, ctx.settings.render.height);
            match sppm::render_sppm(ctx.scene, ctx.settings, &opts, progress) {
                Ok(mut r) => {
                    let last = r.snapshots.pop();
                    (r.frame, last)
                }
                Err(_) => (Frame::new(w, h), None),
            }
        }
        Renders::PerRay => (render_frame_with(ctx, || NoRecord, progress).0, None),
    }
}

/// Renders the whole frame with a fresh recorder from `make` for every pixel, and
/// returns the recorders in pixel order (row-major from the top-left). Under a
/// per-frame method the recorders see each pixel's first eye path and the frame is
/// the method's own.
pub fn render_frame_with<R: Recorder + Default + Send>(
    ctx: &Context,
    make: impl Fn() -> R + Sync,
    progress: &dyn Progress,
) -> (Frame, Vec<R>) {
    render_frame_map(ctx, make, |r| r, progress)
}

/// Renders the whole frame with a fresh recorder from `make` for every pixel, and
/// returns what `keep` makes of each pixel's recorder, in pixel order. `keep` runs
/// as soon as the pixel is done, so only what it keeps is held for the whole frame.
/// Under a per-frame method the recorders see each pixel's first eye path, and the
/// frame is the method's own render.
pub fn render_frame_map<R: Recorder + Send, T: Default + Send>(
    ctx: &Context,
    make: impl Fn() -> R + Sync,
    keep: impl Fn(R) -> T + Sync,
    progress: &dyn Progress,
) -> (Frame, Vec<T>) {
    let (frame, recs, _) = render_frame_map_keeping(ctx, make, keep, progress);
    (frame, recs)
}

/// [`render_frame_map`], keeping SPPM's per-pixel state after the last iteration as
/// [`render_frame_keeping`] does.
pub fn render_frame_map_keeping<R: Recorder + Send, T: Default + Send>(
    ctx: &Context,
    make: impl Fn() -> R + Sync,
    keep: impl Fn(R) -> T + Sync,
    progress: &dyn Progress,
) -> (Frame, Vec<T>, Option<sppm::Snapshot>) {
    edge_map(ctx);
    let (frame, recs) = render::render_rows(ctx, make, keep, render_pixel, progress);
    let (frame, kept) = frame_of_method(ctx, frame, progress);
    (frame, recs, kept)
}

/// Renders the whole frame with a fresh recorder from `make` for every pixel, each
/// handed to `keep` with its column and its row's item of `rows` (one item per row, top
/// row first: a row's slice of a per-pixel vector to update in place, or an accumulator
/// per row) as soon as the pixel is done, so that what is kept of the recorders need not
/// grow with the pixels (`render` sums its gather counts so; `dump`'s second pass
/// updates its records in place). Under a per-frame method the recorders see each
/// pixel's first eye path, and the frame is the method's own render.
pub fn render_frame_rows<R: Recorder + Send, A: Send>(
    ctx: &Context,
    rows: impl rayon::iter::IndexedParallelIterator<Item = A>,
    make: impl Fn() -> R + Sync,
    keep: impl Fn(&mut A, u32, R) + Sync,
    progress: &dyn Progress,
) -> Frame {
    edge_map(ctx);
    let frame = render::render_rows_into(ctx, rows, make, keep, render_pixel, progress);
    frame_of_method(ctx, frame, progress).0
}

/// Traces the frame's edge probes once (each corner for its four pixels), under a
/// per-ray method, before its eye pass.
fn edge_map(ctx: &Context) {
    if info(ctx.settings.render.method).renders == Renders::PerRay {
        ctx.edges.get_or_init(|| render::edges::EdgeMap::of(ctx));
    }
}

/// The frame of the method, from the eye pass's `frame`: that frame under a per-ray
/// method; under a per-frame one (SPPM) the method's own render (`frame` is dropped
/// first), with its per-pixel state after the last iteration.
fn frame_of_method(
    ctx: &Context,
    frame: Frame,
    progress: &dyn Progress,
) -> (Frame, Option<sppm::Snapshot>) {
    match info(ctx.settings.render.method).renders {
        Renders::PerRay => (frame, None),
        Renders::PerFrame => {
            drop(frame);
            render_frame_keeping(ctx, progress)
        }
    }
}

/// What a method adds to one pixel's explanation beyond the eye path of one sample.
#[derive(Clone, Debug)]
pub enum PixelStory {
    /// Nothing: the pixel is the mean of its samples' eye paths.
    EyePath,
    /// SPPM: the pixel's statistics after every iteration; its radiance is the last.
    Sppm(Vec<PixelStep>),
}

impl PixelStory {
    /// The pixel's radiance, when the story decides it (rather than the eye paths).
    pub fn radiance(&self) -> Option<Rgb> {
        match self {
            PixelStory::EyePath => None,
            PixelStory::Sppm(steps) => Some(steps.last().map_or(Rgb::ZERO, |s| s.radiance)),
        }
    }
}

/// The method's story of pixel (`x`, `y`): for SPPM its statistics over every
/// iteration, computed for that pixel alone with the render's own functions, so its
/// last radiance is the render's value bit for bit.
pub fn pixel_story(ctx: &Context, x: u32, y: u32) -> PixelStory {
    match info(ctx.settings.render.method).renders {
        Renders::PerRay => PixelStory::EyePath,
        // Interrupted, the story is cut short: the commands check the interrupt before
        // they print, so it is never shown as complete.
        Renders::PerFrame => {
            PixelStory::Sppm(watch_pixel(ctx.scene, ctx.settings, x, y, None).unwrap_or_default())
        }
    }
}

/// Where a pixel's search happens under a per-frame method: the pixel's last
/// iteration's visible point, the radius it gathered within, and that iteration.
pub struct FrameSearch {
    /// The visible point.
    pub vp: VisiblePoint,
    /// The radius R_i of that iteration.
    pub r: f32,
    /// The iteration (0-based).
    pub iteration: u32,
}

/// The SPPM search of pixel (`x`, `y`): its last iteration with a visible point, with
/// the radius it gathered within (`None` when no iteration left one).
pub fn frame_search(ctx: &Context, x: u32, y: u32) -> Option<FrameSearch> {
    let PixelStory::Sppm(steps) = pixel_story(ctx, x, y) else {
        return None;
    };
    let last = steps.iter().rev().find(|s| s.visible)?;
    let iteration = last.iteration - 1;
    let (_, vp) = sppm::trace_visible(ctx.scene, ctx.settings, x, y, iteration, &mut NoRecord);
    vp.map(|vp| FrameSearch {
        vp,
        r: last.r_gather,
        iteration,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_method_has_one_entry() {
        for m in [
            Method::Jensen,
            Method::Seed,
            Method::Pathtrace,
            Method::Sppm,
        ] {
            assert_eq!(METHODS.iter().filter(|i| i.method == m).count(), 1);
            assert_eq!(info(m).method, m);
        }
    }
}
