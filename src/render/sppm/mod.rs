//! Stochastic progressive photon mapping (Hachisuka and Jensen 2009, after
//! progressive photon mapping, Hachisuka, Ogaki and Jensen 2008).
//!
//! Jensen's method is consistent only as the photon map grows without bound in
//! memory. SPPM reaches the same limit in bounded memory: every iteration traces a
//! fresh eye path per pixel ([`visible`]), then a fresh pass of M photons with the
//! same tracer and emitter as the photon maps ([`trace_pass`]), and each pixel folds
//! the photons found within its radius into its statistics R, N and τ ([`pixel`]),
//! whose radius shrinks so that bias and noise both vanish. Then the iteration's
//! photons are dropped. Memory is the pixels' statistics plus one iteration's eye
//! paths and photons, however many iterations run.
//!
//! Direct light comes by default from shadow rays at each iteration's visible point,
//! as pbrt's SPPM does: it is the largest and sharpest term, shadow rays give it
//! with exact shadow edges and no radius blur, and the photons then carry only light
//! that has bounced at least once (their first hits are dropped). `SppmDirect::Photons`
//! takes it from the photons instead, as the papers do, which is what the tests against
//! analytic densities use.
//!
//! Determinism: iteration i's eye paths use streams (seed, pixel, i), its photon pass
//! a seed mixed from (seed, i), and each pixel sums its own photons in a fixed order
//! ([`grid`]), so images are byte-identical with any thread count.

pub mod grid;
pub mod pixel;
pub mod visible;

pub use grid::PhotonGrid;
pub use pixel::{IterationGather, SppmPixel};
pub use visible::{trace_visible, VisiblePoint};

use crate::error::{Error, Result};
use crate::material::Rgb;
use crate::photon::{trace_pass, MapKind, TracedPhoton, NORMAL_COS_MIN};
use crate::progress::Progress;
use crate::record::NoRecord;
use crate::render::Frame;
use crate::rng::{sub_seed, Stream};
use crate::scene::Scene;
use crate::settings::{Settings, SppmDirect};
use glam::DVec3;
use rayon::prelude::*;
use std::time::{Duration, Instant};

/// What a caller wants kept besides the image.
#[derive(Clone, Copy, Debug, Default)]
pub struct SppmOptions<'a> {
    /// Keep the radius, N and τ maps after every K-th iteration (and the last).
    pub snapshot_every: Option<u32>,
    /// Keep this pixel's statistics after every iteration.
    pub watch: Option<(u32, u32)>,
    /// Measure every iteration's image against this one (same size).
    pub reference: Option<&'a Frame>,
    /// The memory budget: an iteration whose photons would not fit in what is left of
    /// it after the pixels' statistics stops the run with the budget's message. `None`:
    /// no limit (library use and tests).
    pub budget: Option<crate::budget::Budget>,
}

/// One iteration's figures, for the convergence plot.
#[derive(Clone, Debug, PartialEq)]
pub struct IterationStats {
    /// Iterations done (1-based).
    pub iteration: u32,
    /// Seconds since the first iteration began.
    pub seconds: f64,
    /// Photons emitted so far.
    pub emitted: u64,
    /// Photons of this pass that the pixels could gather (stored and used).
    pub photons: usize,
    /// Pixels whose eye path reached a visible point this iteration.
    pub visible: usize,
    /// Mean radius over pixels that have gathered any photon.
    pub mean_radius: f64,
    /// Mean N over all pixels.
    pub mean_n: f64,
    /// RMS change of the image since the previous iteration, relative to its RMS.
    pub change: f64,
    /// RMS difference from the reference, relative to the reference's RMS.
    pub error: Option<f64>,
}

/// The radius, N and τ of every pixel after one iteration.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    /// Iterations done.
    pub iteration: u32,
    /// R per pixel, row-major.
    pub radius: Vec<f32>,
    /// N per pixel.
    pub n: Vec<f32>,
    /// τ per pixel.
    pub tau: Vec<Rgb>,
    /// The image at this point.
    pub frame: Frame,
}

/// One pixel's statistics after one iteration (explain --pixel).
#[derive(Clone, Debug, PartialEq)]
pub struct PixelStep {
    /// Iterations done.
    pub iteration: u32,
    /// Whether this iteration's eye path left a visible point.
    pub visible: bool,
    /// Radius this iteration gathered within, R_i.
    pub r_gather: f32,
    /// M_i and Φ_i.
    pub gathered: IterationGather,
    /// The statistics after the update.
    pub after: SppmPixel,
    /// The pixel's radiance after the update.
    pub radiance: Rgb,
}

/// Everything one SPPM render produced.
#[derive(Clone, Debug)]
pub struct SppmRun {
    /// The final image.
    pub frame: Frame,
    /// Each iteration's figures.
    pub stats: Vec<IterationStats>,
    /// The kept snapshots.
    pub snapshots: Vec<Snapshot>,
    /// The watched pixel's steps.
    pub history: Vec<PixelStep>,
    /// Time in the eye passes, photon passes and gathers.
    pub times: [Duration; 3],
}

/// Iteration `i`'s photons, first hits dropped when direct light comes from shadow rays.
pub fn iteration_photons(scene: &Scene, settings: &Settings, i: u32) -> Vec<TracedPhoton> {
    let seed = sub_seed(settings.photons.seed, Stream::SppmPhotons, i as u64);
    let mut pass = trace_pass(
        scene,
        MapKind::Global,
        settings.sppm.photons_per_iteration,
        seed,
        &|_| {},
    );
    if settings.sppm.direct == SppmDirect::ShadowRays {
        pass.photons.retain(|p| !p.flags.direct);
    }
    pass.photons
}

/// [`iteration_photons`] storing at most `max_stored` photons, stopping with
/// [`Error::Interrupted`] when `progress` is cancelled (Ctrl-C, a newer run) and with the
/// budget's message when the pass would store more.
pub fn iteration_photons_within(
    scene: &Scene,
    settings: &Settings,
    i: u32,
    budget: Option<(crate::budget::Budget, u64)>,
    progress: &dyn Progress,
) -> Result<Vec<TracedPhoton>> {
    let seed = sub_seed(settings.photons.seed, Stream::SppmPhotons, i as u64);
    let limit = budget.map_or(u64::MAX, |(_, l)| l);
    let mut pass = crate::photon::trace_pass_in(
        scene,
        MapKind::Global,
        settings.sppm.photons_per_iteration,
        seed,
        limit,
        &Quiet(progress),
    );
    if progress.cancelled() {
        return Err(Error::Interrupted);
    }
    if let Some((b, _)) = budget {
        b.check_pass(&pass, "--photons-per-iteration")?;
    }
    if settings.sppm.direct == SppmDirect::ShadowRays {
        pass.photons.retain(|p| !p.flags.direct);
    }
    Ok(pass.photons)
}

/// A progress that passes on only the cancellation: an iteration's photon pass is not
/// a stage of its own on the progress bar.
struct Quiet<'a>(&'a dyn Progress);

impl Progress for Quiet<'_> {
    fn begin(&self, _stage: &'static str, _total: u64) {}
    fn advance(&self, _n: u64) {}
    fn end(&self) {}
    fn cancelled(&self) -> bool {
        self.0.cancelled()
    }
}

/// M_i and Φ_i = β Σ f_r(ω_p, ω_o) Φ_p over the photons within `r` of `vp` that arrive
/// from its side and lie on a surface facing the same way (the radiance estimate's
/// tests, [`NORMAL_COS_MIN`]), with the BRDF evaluated for each photon's direction.
/// The sum runs in emission order, whatever the grid's cells, so `explain` (which
/// scans the photons of one pixel) gets the render's bits exactly.
pub fn gather(
    scene: &Scene,
    vp: &VisiblePoint,
    r: f32,
    grid: Option<&PhotonGrid>,
    photons: &[TracedPhoton],
) -> IterationGather {
    gather_observed(scene, vp, r, grid, photons, &mut |_, _, _| {})
}

/// [`gather`], telling `seen` of every photon it tests: its index, its squared
/// distance, and `Ok(())` when it is used or the reason it is not (`query` under SPPM).
pub fn gather_observed(
    scene: &Scene,
    vp: &VisiblePoint,
    r: f32,
    grid: Option<&PhotonGrid>,
    photons: &[TracedPhoton],
    seen: &mut impl FnMut(u32, f32, std::result::Result<(), Refusal>),
) -> IterationGather {
    let r2 = r * r;
    let material = &scene.materials[vp.material as usize];
    let mut found: Vec<u32> = Vec::new();
    let mut test = |i: u32| {
        let ph = &photons[i as usize];
        let d2 = ph.p.distance_squared(vp.p);
        let verdict = if d2 >= r2 {
            Err(Refusal::Outside)
        } else if ph.wi.dot(vp.n) <= 0.0 {
            Err(Refusal::Behind)
        } else if ph.n.dot(vp.n) < NORMAL_COS_MIN {
            Err(Refusal::Normal)
        } else {
            found.push(i);
            Ok(())
        };
        seen(i, d2, verdict);
    };
    match grid {
        Some(g) => g.for_each_near(vp.p, r, &mut test),
        None => (0..photons.len() as u32).for_each(&mut test),
    }
    found.sort_unstable();
    let mut phi = DVec3::ZERO;
    for &i in &found {
        let ph = &photons[i as usize];
        phi += (material.brdf(ph.wi, vp.wo, vp.n) * ph.power).as_dvec3();
    }
    IterationGather {
        m: found.len() as u32,
        phi: phi * vp.beta.as_dvec3(),
    }
}

/// Why SPPM's gather does not use a photon it tests.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Refusal {
    /// Not within the pixel's radius.
    Outside,
    /// It arrives from behind the surface.
    Behind,
    /// Its surface faces another way.
    Normal,
}

/// One pixel's statistics over every iteration, computed for that pixel alone (its
/// eye paths, every photon pass, a scan of the photons): the same numbers as the
/// full render's, since a pixel's statistics depend on nothing else.
///
/// It stops with [`Error::Interrupted`] at Ctrl-C (checked at every iteration and
/// within each photon pass), and with the budget's message when an iteration's photons
/// would not fit in `budget`.
pub fn watch_pixel(
    scene: &Scene,
    settings: &Settings,
    x: u32,
    y: u32,
    budget: Option<crate::budget::Budget>,
) -> Result<Vec<PixelStep>> {
    let alpha = settings.sppm.alpha as f64;
    let mut px = SppmPixel::new(settings.photons.max_radius);
    let mut steps = Vec::new();
    let silent = crate::progress::Silent;
    let step_bytes = std::mem::size_of::<PixelStep>() as u64;
    for i in 0..settings.sppm.iterations {
        if silent.cancelled() {
            return Err(Error::Interrupted);
        }
        let held = (steps.len() as u64 + 1) * step_bytes;
        let b = budget.map(|b| (b, b.photon_limit_traced(held)));
        let (l, vp) = trace_visible(scene, settings, x, y, i, &mut NoRecord);
        let photons = iteration_photons_within(scene, settings, i, b, &silent)?;
        let r = px.r;
        let g = match &vp {
            Some(vp) => gather(scene, vp, r, None, &photons),
            None => IterationGather::default(),
        };
        px.direct += l.as_dvec3();
        px.update(&g, alpha);
        steps.push(PixelStep {
            iteration: i + 1,
            visible: vp.is_some(),
            r_gather: r,
            gathered: g,
            after: px,
            radiance: px.radiance(i + 1),
        });
    }
    Ok(steps)
}

fn image(pixels: &[SppmPixel], k: u32, w: u32, h: u32) -> Frame {
    let mut f = Frame::new(w, h);
    f.pixels = pixels.iter().map(|p| p.radiance(k)).collect();
    f
}

/// RMS of a − b over RMS of b, over every pixel and channel (0 when b is black
/// everywhere; see [`relative_error`] for a measure against a reference).
pub fn relative_rms(a: &Frame, b: &Frame) -> f64 {
    relative_error(a, b).unwrap_or(0.0)
}

/// RMS of a − b over RMS of b, over every pixel and channel; `None` when b is black
/// everywhere (or its RMS is not a finite positive number): the relative error against
/// such a reference is undefined, not 0.
pub fn relative_error(a: &Frame, b: &Frame) -> Option<f64> {
    let (mut d, mut s) = (0.0f64, 0.0f64);
    for (x, y) in a.pixels.iter().zip(&b.pixels) {
        d += (*x - *y).as_dvec3().length_squared();
        s += y.as_dvec3().length_squared();
    }
    (s > 0.0 && s.is_finite()).then(|| (d / s).sqrt())
}

/// Whether `f` is black everywhere (every channel of every pixel 0): measured against
/// such a reference, the relative error is undefined.
pub fn is_black(f: &Frame) -> bool {
    relative_error(f, f).is_none()
}

/// Renders `scene` by SPPM with `settings.sppm`, its initial radius being the global
/// map's maximum radius (`photons.max_radius`, `--radius`).
///
/// It stops with [`Error::Interrupted`] when `progress` is cancelled (Ctrl-C, a newer
/// run in the debugger; checked in every pass of every iteration), and with the
/// budget's message (exit code 2) when the pixels or an iteration's photons would not fit
/// in `opts.budget`.
pub fn render_sppm(
    scene: &Scene,
    settings: &Settings,
    opts: &SppmOptions,
    progress: &dyn Progress,
) -> Result<SppmRun> {
    let (w, h) = (settings.render.width, settings.render.height);
    let held = crate::budget::sppm_bytes(settings, opts.snapshot_every);
    if let Some(b) = opts.budget {
        b.check(
            &format!("sppm over {w}x{h} pixels"),
            held,
            "lower --width and --height",
        )?;
    }
    let budget = opts.budget.map(|b| (b, b.photon_limit_traced(held)));
    let sp = &settings.sppm;
    let alpha = sp.alpha as f64;
    let mut pixels = vec![SppmPixel::new(settings.photons.max_radius); (w * h) as usize];
    let mut run = SppmRun {
        frame: Frame::new(w, h),
        stats: Vec::new(),
        snapshots: Vec::new(),
        history: Vec::new(),
        times: [Duration::ZERO; 3],
    };
    let mut prev = Frame::new(w, h);
    let t0 = Instant::now();
    progress.begin("sppm iterations", sp.iterations as u64);
    for i in 0..sp.iterations {
        if progress.cancelled() {
            return Err(Error::Interrupted);
        }
        // 1. Eye pass: this iteration's visible points.
        let t = Instant::now();
        let eye: Vec<(Rgb, Option<VisiblePoint>)> = (0..w * h)
            .into_par_iter()
            .with_min_len(64)
            .map(|p| {
                if progress.cancelled() {
                    return (Rgb::ZERO, None);
                }
                trace_visible(scene, settings, p % w, p / w, i, &mut NoRecord)
            })
            .collect();
        run.times[0] += t.elapsed();
        if progress.cancelled() {
            return Err(Error::Interrupted);
        }
        // 2. Photon pass.
        let t = Instant::now();
        let photons = iteration_photons_within(scene, settings, i, budget, progress)?;
        run.times[1] += t.elapsed();
        // 3. Each pixel gathers within its own radius and updates R, N, τ.
        let t = Instant::now();
        let r_max = pixels
            .iter()
            .zip(&eye)
            .filter(|(_, e)| e.1.is_some())
            .map(|(p, _)| p.r)
            .fold(0.0f32, f32::max);
        let grid = PhotonGrid::build(&photons, r_max.max(f32::MIN_POSITIVE));
        let gathers: Vec<IterationGather> = eye
            .par_iter()
            .zip(pixels.par_iter())
            .with_min_len(64)
            .map(|((_, vp), px)| match vp {
                Some(vp) => gather(scene, vp, px.r, Some(&grid), &photons),
                None => IterationGather::default(),
            })
            .collect();
        let watched = opts
            .watch
            .filter(|&(x, y)| x < w && y < h)
            .map(|(x, y)| (y * w + x) as usize);
        let r_before = watched.map(|k| pixels[k].r);
        pixels
            .par_iter_mut()
            .zip(eye.par_iter().zip(gathers.par_iter()))
            .for_each(|(px, ((l, _), g))| {
                px.direct += l.as_dvec3();
                px.update(g, alpha);
            });
        run.times[2] += t.elapsed();
        let k = i + 1;
        let frame = image(&pixels, k, w, h);
        if let (Some(j), Some(r)) = (watched, r_before) {
            run.history.push(PixelStep {
                iteration: k,
                visible: eye[j].1.is_some(),
                r_gather: r,
                gathered: gathers[j],
                after: pixels[j],
                radiance: frame.pixels[j],
            });
        }
        let gathered: Vec<&SppmPixel> = pixels.iter().filter(|p| p.n > 0.0).collect();
        run.stats.push(IterationStats {
            iteration: k,
            seconds: t0.elapsed().as_secs_f64(),
            emitted: k as u64 * sp.photons_per_iteration,
            photons: photons.len(),
            visible: eye.iter().filter(|e| e.1.is_some()).count(),
            mean_radius: gathered.iter().map(|p| p.r as f64).sum::<f64>()
                / gathered.len().max(1) as f64,
            mean_n: pixels.iter().map(|p| p.n).sum::<f64>() / pixels.len().max(1) as f64,
            change: relative_rms(&prev, &frame),
            error: opts.reference.and_then(|r| relative_error(&frame, r)),
        });
        let snap = opts
            .snapshot_every
            .is_some_and(|e| k % e.max(1) == 0 || k == sp.iterations);
        if snap {
            run.snapshots.push(Snapshot {
                iteration: k,
                radius: pixels.iter().map(|p| p.r).collect(),
                n: pixels.iter().map(|p| p.n as f32).collect(),
                tau: pixels.iter().map(|p| p.tau.as_vec3()).collect(),
                frame: frame.clone(),
            });
        }
        prev = frame;
        progress.advance(1);
    }
    progress.end();
    run.frame = prev;
    Ok(run)
}
