//! photonscope's side of a check: K renders of the same estimator at the same settings
//! with independent seeds, their block means and mean frame, and the renders of each
//! classic mistake the diagnosis compares with.

use super::blocks::{block_mean, grid, surfaces_seen, Block};
use super::cache::FrameCache;
use super::image::{Encoding, InputImage};
use super::mistakes::{Mistake, Prediction};
use super::noise;
use super::report::CheckReport;
use super::{analyse, CheckOptions, Observed, MISTAKE_RENDERS, MISTAKE_SEED};
use photonscope_core::budget::Budget;
use photonscope_core::error::{Error, Result};
use photonscope_core::method::build_maps;
use photonscope_core::method::RenderOptions;
use photonscope_core::photon::BuildOptions;
use photonscope_core::progress::{Progress, Silent};
use photonscope_core::render::{Context, Frame};
use photonscope_core::scene::Scene;
use photonscope_core::settings::Settings;
use std::sync::OnceLock;

/// Renders `scene` with `settings` and its seed replaced by `seed`, with no memory
/// limit. A run stopped by Ctrl-C returns a frame to throw away, as
/// `method::render_frame` does; `render_seed_within` says so instead.
pub fn render_seed(scene: &Scene, settings: &Settings, seed: u64) -> Frame {
    render_seed_within(scene, settings, seed, Budget::UNLIMITED, 0)
        .unwrap_or_else(|_| Frame::new(settings.render.width, settings.render.height))
}

/// [`render_seed`] within `budget`, `held` bytes of it kept by the caller: the photon
/// maps stop at the budget's photon limit and the run fails with the budget's message
/// (exit code 2, as `render` does), SPPM's iterations likewise; Ctrl-C or SIGTERM is
/// [`Error::Interrupted`].
pub fn render_seed_within(
    scene: &Scene,
    settings: &Settings,
    seed: u64,
    budget: Budget,
    held: u64,
) -> Result<Frame> {
    let mut s = settings.clone();
    s.photons.seed = seed;
    let reserved = photonscope_core::render::memory::frame_bytes(&s).saturating_add(held);
    let opts = BuildOptions {
        max_stored: Some(budget.photon_limit(reserved)),
        ..BuildOptions::default()
    };
    let maps = build_maps(scene, &s, opts, &Silent);
    photonscope_core::interrupt::check()?;
    budget.check_maps(&maps)?;
    let ctx = Context::new(scene, &s, &maps);
    photonscope_core::interrupt::check()?;
    // A method that allocates as it renders (SPPM's photon passes) stops within what the
    // caller leaves of the budget.
    let opts = RenderOptions {
        budget: Some(Budget {
            bytes: budget.bytes.saturating_sub(held),
            ..budget
        }),
        keep_state: false,
    };
    let frame = photonscope_core::method::get(s.render.method)
        .render(&ctx, &opts, &Silent)?
        .frame;
    photonscope_core::interrupt::check()?;
    Ok(frame)
}

/// photonscope's side of a check, rendered once and reusable for many images.
pub struct Reference<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// Its settings.
    pub settings: &'a Settings,
    /// How the test runs.
    pub options: CheckOptions,
    /// How the images store radiance (photonscope's frames are quantised to match).
    pub encoding: Encoding,
    /// The exposure of 8-bit images.
    pub exposure: f32,
    /// The blocks.
    pub blocks: Vec<Block>,
    /// Columns and rows of blocks.
    pub columns: u32,
    /// Rows of blocks.
    pub rows: u32,
    /// Each block's mean in each of photonscope's K frames: `means[block][k]`.
    pub means: Vec<Vec<f64>>,
    /// The mean of photonscope's frames.
    pub mean_frame: Frame,
    /// Each block's roughness (src/check/noise.rs), averaged over photonscope's frames.
    pub roughness: Vec<f64>,
    /// What each pixel centre sees.
    pub seen: Vec<Option<(u32, u32)>>,
    /// Where the renders are read from and kept, when they are.
    pub cache: Option<&'a FrameCache>,
    mistakes: OnceLock<Vec<Prediction>>,
}

/// The frame of `scene` at `settings` with `seed`, within the options' budget: read
/// from `cache` when it holds it, otherwise rendered (and then kept there).
pub fn cached_render(
    scene: &Scene,
    settings: &Settings,
    seed: u64,
    options: &CheckOptions,
    cache: Option<&FrameCache>,
) -> Result<Frame> {
    let render = || render_seed_within(scene, settings, seed, options.budget, options.held);
    match cache {
        Some(c) => {
            let key = FrameCache::key(crate::run_cache::hash::scene_hash(scene), settings, seed);
            let (w, h) = (settings.render.width, settings.render.height);
            c.get_or_render(key, w, h, render)
        }
        None => render(),
    }
}

impl<'a> Reference<'a> {
    /// Renders photonscope's K seeds of `scene` at `settings`, for images stored as
    /// `encoding` (8-bit ones with `exposure`), one at a time and summed as they come:
    /// within `options.budget` (the budget's message when a render's photons would not
    /// fit), and [`Error::Interrupted`] at Ctrl-C or SIGTERM.
    pub fn new(
        scene: &'a Scene,
        settings: &'a Settings,
        options: CheckOptions,
        encoding: Encoding,
        progress: &dyn Progress,
    ) -> Result<Reference<'a>> {
        Self::with_cache(scene, settings, options, encoding, None, progress, None)
    }

    /// [`Reference::new`] reading each frame (the seeds', and the diagnosis's later)
    /// from `cache` when it holds it, and keeping there each frame rendered; `first`,
    /// when given, is the linear frame of `options.first_seed` at `settings` already
    /// rendered (the sanity checks render it: src/check/sanity.rs), so that it is not
    /// rendered twice.
    pub fn with_cache(
        scene: &'a Scene,
        settings: &'a Settings,
        options: CheckOptions,
        encoding: Encoding,
        cache: Option<&'a FrameCache>,
        progress: &dyn Progress,
        mut first: Option<Frame>,
    ) -> Result<Reference<'a>> {
        let (w, h) = (settings.render.width, settings.render.height);
        let exposure = settings.render.exposure;
        let blocks = grid(w, h, options.block);
        let columns = blocks.iter().filter(|b| b.y == 0).count() as u32;
        let rows = blocks.len() as u32 / columns.max(1);
        progress.begin("photonscope's seeds", options.seeds as u64);
        let mut means = vec![Vec::with_capacity(options.seeds as usize); blocks.len()];
        let mut roughness = vec![0.0; blocks.len()];
        let mut sum = Frame::new(w, h);
        for k in 0..options.seeds {
            photonscope_core::interrupt::pause_at("check-seed");
            let seed = options.first_seed + k as u64;
            let f = match first.take() {
                Some(f) if k == 0 => f,
                _ => cached_render(scene, settings, seed, &options, cache)?,
            };
            let f = encoding.round_trip(&f, exposure);
            for ((m, d), b) in means.iter_mut().zip(&mut roughness).zip(&blocks) {
                m.push(block_mean(&f, b));
                *d += noise::roughness(&f, b) / options.seeds as f64;
            }
            for (s, p) in sum.pixels.iter_mut().zip(&f.pixels) {
                *s += *p / options.seeds as f32;
            }
            progress.advance(1);
        }
        progress.end();
        let seen = surfaces_seen(scene, w, h);
        photonscope_core::interrupt::check()?;
        Ok(Reference {
            scene,
            settings,
            options,
            encoding,
            exposure,
            blocks,
            columns,
            rows,
            means,
            mean_frame: sum,
            roughness,
            seen,
            cache,
            mistakes: OnceLock::new(),
        })
    }

    /// Each offered mistake's block means, one list per render set of
    /// [`Mistake::plants`] (rendered on first use, within the budget and stopped by
    /// Ctrl-C as the reference's renders are).
    pub(crate) fn mistake_means(&self) -> Result<&[Prediction]> {
        if let Some(m) = self.mistakes.get() {
            return Ok(m);
        }
        let mut out = Vec::new();
        for &m in Mistake::ALL
            .iter()
            .filter(|m| m.applies(self.scene, self.settings))
        {
            let mut renders = Vec::new();
            for (scale, sc, st) in m.plants(self.scene, self.settings) {
                let mut acc = vec![0.0; self.blocks.len()];
                for j in 0..MISTAKE_RENDERS {
                    photonscope_core::interrupt::pause_at("check-diagnosis");
                    let seed = MISTAKE_SEED + j as u64;
                    let f = cached_render(&sc, &st, seed, &self.options, self.cache)?;
                    let f = self.encoding.round_trip(&f, self.exposure);
                    for (a, b) in acc.iter_mut().zip(&self.blocks) {
                        *a += block_mean(&f, b) / MISTAKE_RENDERS as f64;
                    }
                }
                renders.push((scale, acc));
            }
            out.push(Prediction {
                mistake: m,
                renders,
            });
        }
        Ok(self.mistakes.get_or_init(|| out))
    }

    /// Checks `images` (named `names`) against this reference: [`Reference::check_observed`]
    /// of them.
    pub fn check(
        &self,
        names: &[String],
        images: &[InputImage],
        flags: &str,
    ) -> Result<CheckReport> {
        let (w, h) = (self.settings.render.width, self.settings.render.height);
        let mut observed = Observed::new(w, h, self.options.block, images.len(), false);
        for (n, i) in names.iter().zip(images) {
            observed.add(n.clone(), &i.frame);
        }
        self.check_observed(&observed, flags)
    }

    /// Checks the images `observed` holds against this reference (the diagnosis's
    /// renders, when blocks fail, within the budget and stopped by Ctrl-C).
    pub fn check_observed(&self, observed: &Observed, flags: &str) -> Result<CheckReport> {
        if observed.names.len() != observed.count
            || observed.means.len() != self.blocks.len()
            || observed.count == 0
        {
            return Err(Error::input(format!(
                "internal: check was given {} of {} images over {} blocks, for {} blocks",
                observed.names.len(),
                observed.count,
                observed.means.len(),
                self.blocks.len()
            )));
        }
        analyse(self, observed, flags)
    }
}
