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
pub mod memory;
pub mod pixel;
pub mod recorded;
mod run;
pub mod visible;

pub use grid::PhotonGrid;
pub use pixel::{IterationGather, SppmPixel};
pub use recorded::pixel_steps;
pub use run::{render_sppm, render_sppm_recording};
pub use visible::{trace_visible, VisiblePoint};

use crate::error::{Error, Result};
use crate::material::Rgb;
use crate::photon::{
    disc_coverage, disc_is_whole, trace_pass, MapKind, NearestHeap, NoSearchRecord, Photon,
    PhotonMap, Reject, TracedPhoton, NORMAL_COS_MIN,
};
use crate::progress::Progress;
use crate::record::NoRecord;
use crate::render::{light_mask, masked_relative_rms, Frame, LIGHT_MARGIN};
use crate::rng::{sub_seed, Stream};
use crate::scene::Scene;
use crate::settings::{Settings, SppmDirect};
use glam::{DVec3, Vec3};
use rayon::prelude::*;
use std::time::{Duration, Instant};

/// A function called after every iteration with the iterations done and the image.
pub type IterationHook<'a> = &'a (dyn Fn(u32, &Frame) + Sync);

/// What a caller wants kept besides the image.
#[derive(Clone, Copy, Default)]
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
    /// Called after every iteration with the iterations done and the image so far
    /// (examples/sppm_time.rs measures its error against CPU time this way).
    pub on_iteration: Option<IterationHook<'a>>,
    /// Asked after every whole iteration: `true` ends the render there, with the
    /// iterations done (a caller's time budget; a cancel or Ctrl-C is an error instead).
    pub stop_early: Option<&'a (dyn Fn() -> bool + Sync)>,
}

impl std::fmt::Debug for SppmOptions<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SppmOptions")
            .field("snapshot_every", &self.snapshot_every)
            .field("watch", &self.watch)
            .field("reference", &self.reference.is_some())
            .field("on_iteration", &self.on_iteration.is_some())
            .field("budget", &self.budget.is_some())
            .field("stop_early", &self.stop_early.is_some())
            .finish()
    }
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
    /// RMS difference from the reference, relative to the reference's RMS, with the
    /// pixels that see a light masked (`masked_relative_rms`, [`light_mask`]).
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

impl PixelStep {
    /// Iteration `i` (from 0) applied to `px`: its light `l` that needs no photons added,
    /// then the progressive update with `alpha` by what it gathered, `g`, within the
    /// radius `px` had; the step that records it. The render's update, for one pixel.
    pub(crate) fn after(
        px: &mut SppmPixel,
        i: u32,
        l: Rgb,
        visible: bool,
        g: IterationGather,
        alpha: f64,
    ) -> PixelStep {
        let r_gather = px.r;
        px.direct += l.as_dvec3();
        px.update(&g, alpha);
        PixelStep {
            iteration: i + 1,
            visible,
            r_gather,
            gathered: g,
            after: *px,
            radiance: px.radiance(i + 1),
        }
    }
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
    /// The initial radius R_0 the pixels started from ([`initial_radius`]).
    pub initial_radius: f32,
}

/// Iteration `i`'s photons, first hits dropped when direct light comes from shadow rays:
/// read from the passes recorded for `scene` at `settings` when there are
/// ([`recorded::recorded`]; query's search under SPPM reads one iteration so), else
/// traced.
pub fn iteration_photons(scene: &Scene, settings: &Settings, i: u32) -> Vec<TracedPhoton> {
    if let Some(file) = recorded::recorded(scene, settings) {
        match file.iteration(i) {
            Ok(photons) => return photons,
            Err(_) => recorded::registry::forget(scene, settings),
        }
    }
    traced_photons(scene, settings, i)
}

/// Iteration `i`'s photons as traced.
fn traced_photons(scene: &Scene, settings: &Settings, i: u32) -> Vec<TracedPhoton> {
    let seed = sub_seed(settings.photons.seed, Stream::SppmPhotons, i as u64);
    let mut pass = trace_pass(
        scene,
        MapKind::Global,
        settings.sppm.photons_per_iteration,
        seed,
        &|_| {},
    );
    if drops_first_hits(scene, settings) {
        pass.photons.retain(|p| !p.flags.direct);
    }
    pass.photons
}

/// Whether the pixels leave the photons' first hits out: when direct light comes from
/// shadow rays, unless the planted "direct light counted twice" (photonscope check's
/// mistakes) counts them as well as the shadow rays.
fn drops_first_hits(scene: &Scene, settings: &Settings) -> bool {
    settings.sppm.direct == SppmDirect::ShadowRays && !scene.planted.direct_twice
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
    if drops_first_hits(scene, settings) {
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

/// Neighbours whose distance sets the default initial radius ([`initial_radius`]).
pub const INITIAL_NEIGHBOURS: usize = 256;

/// Photons of the first pass at which [`initial_radius`] measures the distance.
const INITIAL_SAMPLES: usize = 2048;

/// The initial radius R_0: `settings.sppm.initial_radius` when given, else the median,
/// over up to 2,048 photons of iteration 0's pass (every k-th in emission order, those
/// the pixels gather: first hits dropped when direct light comes from shadow rays), of
/// the distance to the `INITIAL_NEIGHBOURS`-th nearest other photon of that pass on a
/// surface facing the same way. The first iteration's discs then hold about that many
/// photons where a typical photon lands; darker places start with fewer and shrink more
/// slowly (N grows by α M). It follows the photon count (R_0 ∝ 1/√M) and the scene's
/// size and lighting, where a fixed R_0 fits one scene at one M. It is at most the
/// global map's `max_radius`, which also stands in when the pass stores too few photons
/// to measure: the search is a ball, and a ball larger than the scene's gather bound can
/// reach through a thin surface to photons on the far side that face the same way (a
/// floor over a lit sphere).
///
/// Departure from Hachisuka and Jensen, who leave R_0 to the user (the 2008 paper
/// starts from an n-nearest radius per hit point, as here but per pixel); smallppm
/// takes twice the pixel footprint, pbrt-v3 a fixed radius of 1 scene unit.
pub fn initial_radius(scene: &Scene, settings: &Settings) -> f32 {
    if let Some(r) = settings.sppm.initial_radius {
        return r;
    }
    let fallback = settings.photons.max_radius;
    let photons = traced_photons(scene, settings, 0);
    if photons.len() <= INITIAL_NEIGHBOURS {
        return fallback;
    }
    let map = PhotonMap::build(
        photons
            .iter()
            .map(|ph| Photon::new(ph.p, ph.power, ph.wi, ph.n, ph.flags))
            .collect(),
    );
    let stride = photons.len().div_ceil(INITIAL_SAMPLES);
    let mut heap = NearestHeap::new();
    let mut d: Vec<f32> = photons
        .iter()
        .step_by(stride)
        .filter_map(|ph| {
            let accept =
                |q: &Photon| (q.normal().dot(ph.n) < NORMAL_COS_MIN).then_some(Reject::Normal);
            // n + 1: the photon finds itself at distance 0.
            let found = map.locate(
                ph.p,
                INITIAL_NEIGHBOURS + 1,
                f32::INFINITY,
                accept,
                &mut heap,
                &mut NoSearchRecord,
            );
            (found.count > INITIAL_NEIGHBOURS).then(|| {
                heap.as_slice()
                    .iter()
                    .map(|nb| nb.d2)
                    .fold(0.0, f32::max)
                    .sqrt()
            })
        })
        .collect();
    if d.is_empty() {
        return fallback;
    }
    d.sort_by(f32::total_cmp);
    let r = d[d.len() / 2];
    if r.is_finite() && r > 0.0 {
        r.min(fallback)
    } else {
        fallback
    }
}

/// A disc known to lie wholly on its surface, remembered per pixel so that later,
/// smaller discs inside it skip the coverage probes ([`gather`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WholeDisc {
    /// Centre.
    pub p: Vec3,
    /// Unit normal.
    pub n: Vec3,
    /// Radius; 0: none known.
    pub r: f32,
}

/// How much larger than R_i the disc is whose rim [`gather`] probes first: a whole
/// disc of radius (1 + this) R_i still holds the disc of radius R_i about any point
/// within this × R_i of its centre (the pixel's next jittered visible points).
pub const WHOLE_MARGIN: f32 = 0.5;

impl WholeDisc {
    /// Whether the disc of radius `r` about `p` (unit normal `n`) lies inside this one,
    /// on the same plane.
    fn holds(&self, p: Vec3, n: Vec3, r: f32) -> bool {
        self.r > 0.0
            && n.dot(self.n) >= 0.9999
            && (p - self.p).dot(self.n).abs() <= 1e-3 * self.r
            && p.distance(self.p) + r <= self.r
    }
}

/// The coverage f of the disc of radius `r` about visible point `vp`, with the pixel's
/// remembered whole disc `whole`: 1 without probing when a whole disc holds it;
/// otherwise the rim of a disc (1 + [`WHOLE_MARGIN`]) times larger is probed first, and
/// when it is whole it is remembered (the shrinking discs of the pixel's later
/// iterations then lie inside it); else [`disc_coverage`] at `r`. A disc inside one
/// whose rim is covered is taken as whole, the rule `disc_coverage` itself applies to
/// its own rim; on the Cornell box the images came out the same to the last printed
/// digit of every error with and without the memory, in fewer rays.
pub fn coverage(scene: &Scene, vp: &VisiblePoint, r: f32, whole: &mut WholeDisc) -> f32 {
    if whole.holds(vp.p, vp.n, r) {
        return 1.0;
    }
    let big = r * (1.0 + WHOLE_MARGIN);
    if disc_is_whole(&scene.geometry, vp.p, vp.n, big) {
        *whole = WholeDisc {
            p: vp.p,
            n: vp.n,
            r: big,
        };
        return 1.0;
    }
    disc_coverage(&scene.geometry, vp.p, vp.n, r)
}

/// M_i and Φ_i = β Σ f_r(ω_p, ω_o) Φ_p / f over the photons within `r` of `vp` that
/// arrive from its side and lie on a surface facing the same way (the radiance
/// estimate's tests, [`NORMAL_COS_MIN`]), with the BRDF evaluated for each photon's
/// direction, and f the part of the disc of radius `r` on the visible point's surface
/// that photons can reach ([`disc_coverage`], through [`coverage`] with the pixel's
/// remembered whole disc `whole`).
///
/// Departure from Hachisuka and Jensen: the papers divide every pixel's flux by the
/// whole π R². Near an inside edge (a wall meeting the floor, a block standing on it)
/// the disc reaches over the edge, where no photon of this surface can be: photons on
/// the other face are refused by the normal test, rightly, but the whole area still
/// divides, and the estimate reads low by the missing fraction (half at the edge, three
/// quarters in a corner). Measured on the Cornell box at R0 = 40 against pbrt-v2's path
/// tracer (issue 22): the image's mean was 2.2% dark after 16 iterations and the top
/// corners 11–13% dark after 64. Dividing by
/// f π R² instead is the correction the precomputed irradiance already makes
/// (crates/core/src/photon/irradiance.rs, its second departure). Φ_i is divided by f before it
/// enters τ, so τ_k / (π R_k²) = Σ_i Φ_i / (f_i π R_i²) holds for any f_i: the radiance
/// is the mean of each iteration's corrected estimate, and f may change from one
/// iteration to the next (the visible point and R_i do). The radius schedule (N and
/// M) is the papers'. As R shrinks, f tends to 1 everywhere except on the edge itself,
/// so the correction, like the bias it removes, vanishes in the limit.
///
/// The sum runs in emission order, whatever the grid's cells, so `explain` (which
/// scans the photons of one pixel) gets the render's bits exactly.
pub fn gather(
    scene: &Scene,
    vp: &VisiblePoint,
    r: f32,
    grid: Option<&PhotonGrid>,
    photons: &[TracedPhoton],
    whole: &mut WholeDisc,
) -> IterationGather {
    gather_observed(scene, vp, r, grid, photons, whole, &mut |_, _, _| {})
}

/// [`gather`], telling `seen` of every photon it tests: its index, its squared
/// distance, and `Ok(())` when it is used or the reason it is not (`query` under SPPM).
pub fn gather_observed(
    scene: &Scene,
    vp: &VisiblePoint,
    r: f32,
    grid: Option<&PhotonGrid>,
    photons: &[TracedPhoton],
    whole: &mut WholeDisc,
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
    if found.is_empty() {
        // Nothing to divide: the update skips this iteration (pixel.rs).
        return IterationGather::default();
    }
    found.sort_unstable();
    let mut phi = DVec3::ZERO;
    let planted = scene.planted;
    for &i in &found {
        let ph = &photons[i as usize];
        // Planted f_r = k_d (N·L) (photonscope check's mistakes): the student's BRDF
        // per photon.
        let f = if planted.kd_cos {
            material.diffuse_albedo() * ph.wi.dot(vp.n).max(0.0)
        } else {
            material.brdf(ph.wi, vp.wo, vp.n)
        };
        phi += (f * ph.power).as_dvec3();
    }
    let coverage = coverage(scene, vp, r, whole);
    // Planted 2π r²: τ / (2π R²) is τ/2 over π R², the same for every iteration.
    let disc = if planted.two_pi_r2 { 2.0 } else { 1.0 };
    IterationGather {
        m: found.len() as u32,
        phi: phi * vp.beta.as_dvec3() / (disc * coverage as f64),
        coverage,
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
    let mut px = SppmPixel::new(initial_radius(scene, settings));
    let mut whole = WholeDisc::default();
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
            Some(vp) => gather(scene, vp, r, None, &photons, &mut whole),
            None => IterationGather::default(),
        };
        steps.push(PixelStep::after(&mut px, i, l, vp.is_some(), g, alpha));
    }
    Ok(steps)
}

fn image(pixels: &[SppmPixel], k: u32, w: u32, h: u32) -> Frame {
    Frame {
        width: w,
        height: h,
        pixels: pixels.iter().map(|p| p.radiance(k)).collect(),
        anomalies: Default::default(),
    }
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
