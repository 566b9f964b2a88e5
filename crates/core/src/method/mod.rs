//! The render methods: each is an implementation of [`Method`], and the registry
//! ([`registry::METHODS`]) maps a method's name to it (as pbrt-v4's
//! `Integrator::Create` maps a scene's integrator). render, dump, explain, query,
//! trace, check and serve all go through here: they ask the method what it needs and
//! how it renders, never which method it is.
//!
//! The shading code itself stays with the eye pass (`render::jensen`,
//! `render::pathtrace`, `render::sppm`): a method says which of it runs (its
//! [`Shading`]), which photon maps it reads ([`MapNeeds`]), and, for a method that
//! makes its image in passes over the whole frame, how it renders the frame and tells
//! one pixel's story. Adding a method is its own file and one row of the registry.

mod context;
mod jensen;
mod pathtrace;
pub mod registry;
mod seed;
mod sppm;

pub use registry::{get, named, METHODS};
pub use sppm::KEEP_LAST as SPPM_KEEP_LAST;

use crate::budget::Budget;
use crate::error::Result;
use crate::material::Rgb;
use crate::photon::{build_maps_for, BuildOptions, MapNeeds, PhotonMaps, Use};
use crate::progress::Progress;
use crate::record::{NoRecord, Recorder};
use crate::render::sppm::{PixelStep, Snapshot, VisiblePoint};
use crate::render::{self, Context, Eye, Frame, Shading};
use crate::scene::Scene;
use crate::settings::{MethodName, Planted, Settings};
use std::time::Duration;

/// A render method: what it reads and computes, and how it makes a frame.
///
/// A method that renders per ray gives its [`Shading`] and the maps it reads; the
/// provided methods then render every pixel through the eye pass. A method that
/// renders in passes over the whole frame (SPPM) overrides [`Method::render`],
/// [`Method::pixel_story`] and [`Method::frame_search`].
pub trait Method: Sync {
    /// The name scene files and the command line use.
    fn name(&self) -> MethodName;

    /// What it is, in one line (`--help`, the page, the docs).
    fn summary(&self) -> &'static str;

    /// What its eye pass computes in `scene`.
    fn shading(&self, scene: &Scene) -> Shading;

    /// Whether it reads the global photon map built before the eye pass.
    fn reads_global_map(&self) -> bool;

    /// Whether it reads the caustic photon map built before the eye pass.
    fn reads_caustic_map(&self) -> bool;

    /// The mistakes it plants itself (the seed's pseudo-code as written plants three).
    fn planted(&self) -> Planted {
        Planted::default()
    }

    /// What a pixel's samples are called and how many a pixel of `settings` may have
    /// ("samples per pixel"; an edge pixel takes `edge_samples` sub-samples).
    fn samples(&self, settings: &Settings) -> (u32, &'static str) {
        let r = &settings.render;
        (r.spp.max(r.edge_samples), "samples per pixel")
    }

    /// Renders the whole frame. A cancelled or interrupted render may return early
    /// with a partial frame, which the caller discards (it checks the interrupt).
    fn render(
        &self,
        ctx: &Context,
        _opts: &RenderOptions,
        progress: &dyn Progress,
    ) -> Result<Rendered> {
        trace_edges(ctx);
        let (frame, _) =
            render::render_rows(ctx, || NoRecord, |r| r, render::render_pixel, progress);
        Ok(Rendered::frame(frame))
    }

    /// Whether its frame is made by passes over the whole frame, so that a pixel's
    /// value is not the mean of its own eye paths ([`Method::render`] and
    /// [`Method::pixel_story`] say how).
    fn renders_whole_frames(&self) -> bool {
        false
    }

    /// What the method adds to one pixel's explanation beyond the eye path of a
    /// sample.
    fn pixel_story(&self, _ctx: &Context, _x: u32, _y: u32) -> PixelStory {
        PixelStory::EyePath
    }

    /// Where the method itself searches for photons at pixel (`x`, `y`), when it does
    /// not search the maps built before the eye pass (SPPM: its last iteration's
    /// photons, within that iteration's radius). `None` for the methods whose pixels
    /// search the global and caustic maps.
    fn frame_search(&self, _ctx: &Context, _x: u32, _y: u32) -> Option<FrameSearch> {
        None
    }
}

/// What a caller asks of a method's render besides the image.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RenderOptions {
    /// The memory budget a method that allocates as it goes (SPPM's photon passes)
    /// stops at, with the budget's message. `None`: no limit.
    pub budget: Option<Budget>,
    /// Keep the per-pixel state the method holds after its last pass
    /// ([`Rendered::state`]).
    pub keep_state: bool,
}

/// A method's render of the whole frame.
#[derive(Clone, Debug)]
pub struct Rendered {
    /// The image.
    pub frame: Frame,
    /// The per-pixel state the method keeps after its last pass, when asked
    /// ([`RenderOptions::keep_state`]) and when it has any: SPPM's radius R, photon
    /// count N, flux τ and image.
    pub state: Option<Snapshot>,
    /// The method's own passes and the time each took, for `render --timings`.
    pub passes: Vec<(&'static str, Duration)>,
    /// What the method says of its render in `render`'s summary, a line each.
    pub summary: Vec<String>,
}

impl Rendered {
    /// A render that is only its image.
    pub fn frame(frame: Frame) -> Self {
        Rendered {
            frame,
            state: None,
            passes: Vec::new(),
            summary: Vec::new(),
        }
    }
}

/// The frame's edge probes, traced once (each corner for its four pixels) before the
/// pixels read them.
fn trace_edges(ctx: &Context) {
    ctx.edges.get_or_init(|| render::edges::EdgeMap::of(ctx));
}

/// The maps `method` reads, as the photon passes take them.
pub fn map_needs(method: &dyn Method, scene: &Scene) -> MapNeeds {
    let shading = method.shading(scene);
    MapNeeds {
        method: method.name(),
        global: method.reads_global_map(),
        caustic: method.reads_caustic_map(),
        final_gathers: shading.final_gathers,
        planted: shading.planted,
    }
}

/// The shading of a per-ray photon-mapping method in `scene`: `eye`, reading
/// `global_photons` from the global map, with the scene's and `planted` mistakes.
/// A planted "direct light counted twice" (`photonscope check`'s mistakes) makes an
/// indirect-only estimate read the direct photons too.
fn photon_shading(
    scene: &Scene,
    eye: Eye,
    final_gathers: bool,
    global_photons: Use,
    edge_supersamples: bool,
    planted: Planted,
) -> Shading {
    let global_photons = match global_photons {
        Use::IndirectOnly if scene.planted.direct_twice => Use::AllButCaustic,
        u => u,
    };
    Shading {
        eye,
        final_gathers,
        global_photons,
        edge_supersamples,
        planted: scene.planted.or(planted),
    }
}

/// Runs the photon passes the settings' method needs and balances their maps.
pub fn build_maps(
    scene: &Scene,
    settings: &Settings,
    opts: BuildOptions,
    progress: &dyn Progress,
) -> PhotonMaps {
    let needs = map_needs(get(settings.render.method), scene);
    build_maps_for(scene, settings, needs, opts, progress)
}

/// Renders the whole frame as the context's method does (for SPPM: all its
/// iterations).
pub fn render_frame(ctx: &Context, progress: &dyn Progress) -> Frame {
    render_frame_keeping(ctx, progress).0
}

/// [`render_frame`], keeping the per-pixel state the method keeps after its last pass
/// (SPPM's radius R, photon count N, flux τ and image), exactly as the render left it.
/// A render that fails (it is cancelled) gives a black frame, which the caller
/// discards.
pub fn render_frame_keeping(ctx: &Context, progress: &dyn Progress) -> (Frame, Option<Snapshot>) {
    let opts = RenderOptions {
        budget: None,
        keep_state: true,
    };
    match get(ctx.settings.render.method).render(ctx, &opts, progress) {
        Ok(r) => (r.frame, r.state),
        Err(_) => {
            let (w, h) = (ctx.settings.render.width, ctx.settings.render.height);
            (Frame::new(w, h), None)
        }
    }
}

/// Renders the whole frame with a fresh recorder from `make` for every pixel, and
/// returns the recorders in pixel order (row-major from the top-left). Under a method
/// that renders whole frames the recorders see each pixel's first eye path and the
/// frame is the method's own.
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
/// Under a method that renders whole frames the recorders see each pixel's first eye
/// path, and the frame is the method's own render.
pub fn render_frame_map<R: Recorder + Send, T: Default + Send>(
    ctx: &Context,
    make: impl Fn() -> R + Sync,
    keep: impl Fn(R) -> T + Sync,
    progress: &dyn Progress,
) -> (Frame, Vec<T>) {
    let (frame, recs, _) = render_frame_map_keeping(ctx, make, keep, progress);
    (frame, recs)
}

/// [`render_frame_map`], keeping the method's per-pixel state after its last pass as
/// [`render_frame_keeping`] does.
pub fn render_frame_map_keeping<R: Recorder + Send, T: Default + Send>(
    ctx: &Context,
    make: impl Fn() -> R + Sync,
    keep: impl Fn(R) -> T + Sync,
    progress: &dyn Progress,
) -> (Frame, Vec<T>, Option<Snapshot>) {
    edge_map(ctx);
    let (frame, recs) = render::render_rows(ctx, make, keep, render::render_pixel, progress);
    let (frame, kept) = frame_of_method(ctx, frame, progress);
    (frame, recs, kept)
}

/// Renders the whole frame with a fresh recorder from `make` for every pixel, each
/// handed to `keep` with its column and its row's item of `rows` (one item per row, top
/// row first: a row's slice of a per-pixel vector to update in place, or an accumulator
/// per row) as soon as the pixel is done, so that what is kept of the recorders need not
/// grow with the pixels (`render` sums its gather counts so; `dump`'s second pass
/// updates its records in place). Under a method that renders whole frames the
/// recorders see each pixel's first eye path, and the frame is the method's own render.
pub fn render_frame_rows<R: Recorder + Send, A: Send>(
    ctx: &Context,
    rows: impl rayon::iter::IndexedParallelIterator<Item = A>,
    make: impl Fn() -> R + Sync,
    keep: impl Fn(&mut A, u32, R) + Sync,
    progress: &dyn Progress,
) -> Frame {
    edge_map(ctx);
    let frame = render::render_rows_into(ctx, rows, make, keep, render::render_pixel, progress);
    frame_of_method(ctx, frame, progress).0
}

/// Traces the frame's edge probes once (each corner for its four pixels), under a
/// method whose pixels are their own eye paths, before its eye pass.
fn edge_map(ctx: &Context) {
    if !get(ctx.settings.render.method).renders_whole_frames() {
        trace_edges(ctx);
    }
}

/// The frame of the method, from the eye pass's `frame`: that frame when the pixels are
/// their own eye paths; under a method that renders whole frames (SPPM) the method's
/// own render (`frame` is dropped first), with its per-pixel state after the last pass.
fn frame_of_method(
    ctx: &Context,
    frame: Frame,
    progress: &dyn Progress,
) -> (Frame, Option<Snapshot>) {
    if get(ctx.settings.render.method).renders_whole_frames() {
        drop(frame);
        render_frame_keeping(ctx, progress)
    } else {
        (frame, None)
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

/// The story of pixel (`x`, `y`) under the context's method.
pub fn pixel_story(ctx: &Context, x: u32, y: u32) -> PixelStory {
    get(ctx.settings.render.method).pixel_story(ctx, x, y)
}

/// Where a pixel's search happens under a method that searches its own photons: the
/// pixel's last iteration's visible point, the radius it gathered within, and that
/// iteration.
pub struct FrameSearch {
    /// The visible point.
    pub vp: VisiblePoint,
    /// The radius R_i of that iteration.
    pub r: f32,
    /// The iteration (0-based).
    pub iteration: u32,
}

/// The method's own search at pixel (`x`, `y`), when it makes one.
pub fn frame_search(ctx: &Context, x: u32, y: u32) -> Option<FrameSearch> {
    get(ctx.settings.render.method).frame_search(ctx, x, y)
}
