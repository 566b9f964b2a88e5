//! The photon pass (Jensen, chapter 5): photons leave the lights, bounce by Russian
//! roulette and are stored where they hit diffuse surfaces.
//!
//! Photon i's random numbers come from its own stream (seed, i), photons are traced in
//! parallel in fixed-size chunks, and the chunks are joined in emission order: the
//! stored photons and every sum in the energy ledger are identical with any number of
//! threads.

use super::emitter::{CausticEmitter, GlobalEmitter};
use super::MapKind;
use crate::geometry::{offset_origin, Ray, SurfaceHit};
use crate::light::Emission;
use crate::material::{Material, Rgb};
use crate::photon::PhotonFlags;
use crate::record::{Decision, Event, NoRecord, Recorder};
use crate::rng::{Sampler, Stream};
use crate::sampling::{cosine_hemisphere, Frame};
use crate::scene::Scene;
use glam::{DVec3, Vec3};
use rayon::prelude::*;

/// Photons traced per parallel work item.
pub const CHUNK: usize = 4096;

/// Bounces after which a photon is dropped (only paths trapped between perfect
/// specular surfaces get this far; Russian roulette ends all others long before).
pub const MAX_BOUNCES: u32 = 64;

/// A photon as the tracer stored it, in full precision, with what the dumps show.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TracedPhoton {
    /// Emission index within its pass.
    pub id: u32,
    /// Position.
    pub p: Vec3,
    /// Power Φ.
    pub power: Rgb,
    /// Unit incoming direction ω_i (towards where the photon came from).
    pub wi: Vec3,
    /// Unit surface normal on the arrival side.
    pub n: Vec3,
    /// Bounces between the light and this hit (0 = direct).
    pub depth: u8,
    /// Index of the light that emitted it.
    pub light: u16,
    /// Direct / caustic flags.
    pub flags: PhotonFlags,
}

/// Where the power of one light's photons went (the global pass only).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LightLedger {
    /// Photons emitted by this light.
    pub photons: u64,
    /// Power emitted: the sum of the photons' initial powers.
    pub emitted: DVec3,
    /// Power absorbed at each bounce: Φ ⊙ (1 − ρ) at each hit, the expected physical
    /// absorption; Russian roulette then keeps the rest in expectation.
    pub absorbed: Vec<DVec3>,
    /// Power carried out of the scene by photons that hit nothing.
    pub escaped: DVec3,
    /// Power of photons stopped by the bounce limit.
    pub truncated: DVec3,
    /// Photons absorbed by Russian roulette at each bounce.
    pub roulette_deaths: Vec<u64>,
    /// Photons that escaped.
    pub escaped_count: u64,
    /// Sum over photons of the squared per-photon energy balance (emitted − absorbed −
    /// escaped − truncated, summed over channels), for the noise estimate.
    pub balance_sq: f64,
}

impl LightLedger {
    fn merge(&mut self, o: &LightLedger) {
        self.photons += o.photons;
        self.emitted += o.emitted;
        add_vec(&mut self.absorbed, &o.absorbed);
        self.escaped += o.escaped;
        self.truncated += o.truncated;
        if self.roulette_deaths.len() < o.roulette_deaths.len() {
            self.roulette_deaths.resize(o.roulette_deaths.len(), 0);
        }
        for (a, b) in self.roulette_deaths.iter_mut().zip(&o.roulette_deaths) {
            *a += b;
        }
        self.escaped_count += o.escaped_count;
        self.balance_sq += o.balance_sq;
    }

    /// Total absorbed over all bounces.
    pub fn absorbed_total(&self) -> DVec3 {
        self.absorbed.iter().copied().sum()
    }

    /// emitted − (absorbed + escaped + truncated): zero in expectation.
    pub fn imbalance(&self) -> DVec3 {
        self.emitted - self.absorbed_total() - self.escaped - self.truncated
    }

    /// The standard deviation expected of the summed imbalance (over the three
    /// channels together) from Russian roulette's noise: √(Σ per-photon balance²),
    /// which shrinks relative to the emitted power as 1/√N.
    pub fn expected_noise(&self) -> f64 {
        self.balance_sq.sqrt()
    }
}

fn add_vec(a: &mut Vec<DVec3>, b: &[DVec3]) {
    if a.len() < b.len() {
        a.resize(b.len(), DVec3::ZERO);
    }
    for (x, y) in a.iter_mut().zip(b) {
        *x += *y;
    }
}

/// Photons that carried a value the renderer cannot use.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PhotonAnomalies {
    /// Photons with NaN, infinite or negative power, skipped.
    pub count: u64,
    /// Emission index of the first of them.
    pub first: Option<u32>,
}

/// The result of one photon pass.
#[derive(Clone, Debug, Default)]
pub struct PhotonPass {
    /// Which map these photons are for.
    pub kind: MapKind,
    /// Photons emitted (including those that stored nothing).
    pub emitted: u64,
    /// The stored photons, in emission order.
    pub photons: Vec<TracedPhoton>,
    /// Where the power went, per light (global pass only; empty for caustics).
    pub ledger: Vec<LightLedger>,
    /// Photons skipped for invalid power.
    pub anomalies: PhotonAnomalies,
    /// Why nothing was emitted, when that is the case.
    pub empty_reason: Option<String>,
    /// `Some(limit)` when the pass would have stored more than `limit` photons (the
    /// memory budget's): tracing stopped early and `photons` is empty, because a prefix
    /// of the emission indices would miss whole lights (see emitter.rs). The caller
    /// reports it as an error; it never renders from such a pass.
    pub over_limit: Option<u64>,
}

impl PhotonPass {
    /// Total stored power.
    pub fn stored_power(&self) -> DVec3 {
        self.photons.iter().map(|p| p.power.as_dvec3()).sum()
    }
}

/// Emission for either pass.
pub enum Emitters {
    /// Every direction, lights chosen by power.
    Global(GlobalEmitter),
    /// Aimed at the specular objects.
    Caustic(CausticEmitter),
}

impl Emitters {
    /// The emitters for `kind` and `emitted` photons.
    pub fn new(scene: &Scene, kind: MapKind, emitted: u64) -> Self {
        match kind {
            MapKind::Global => Emitters::Global(GlobalEmitter::new(scene, emitted)),
            MapKind::Caustic => Emitters::Caustic(CausticEmitter::new(scene, emitted)),
        }
    }
}

/// Traces `emitted` photons for map `kind`.
pub fn trace_pass(
    scene: &Scene,
    kind: MapKind,
    emitted: u64,
    seed: u64,
    progress: &(dyn Fn(u64) + Sync),
) -> PhotonPass {
    trace_pass_limited(scene, kind, emitted, seed, u64::MAX, progress)
}

/// Traces `emitted` photons for map `kind`, stopping (with
/// [`PhotonPass::over_limit`] set) as soon as more than `max_stored` photons are
/// stored, or (with nothing stored) when Ctrl-C was pressed. Whether the limit is
/// reached does not depend on the thread count: it is reached exactly when the whole
/// pass would store more.
pub fn trace_pass_limited(
    scene: &Scene,
    kind: MapKind,
    emitted: u64,
    seed: u64,
    max_stored: u64,
    progress: &(dyn Fn(u64) + Sync),
) -> PhotonPass {
    struct Callback<'a>(&'a (dyn Fn(u64) + Sync));
    impl crate::progress::Progress for Callback<'_> {
        fn begin(&self, _stage: &'static str, _total: u64) {}
        fn advance(&self, n: u64) {
            (self.0)(n)
        }
        fn end(&self) {}
    }
    trace_pass_in(scene, kind, emitted, seed, max_stored, &Callback(progress))
}

/// Photons traced between two looks at the stop conditions (the memory limit, Ctrl-C,
/// a cancelled run), within a chunk: a closed scene of white walls stores tens of
/// photons per photon emitted, so the count of stored photons is kept up to date as
/// they accrue, not only at the end of each chunk.
const CHECK_EVERY: u64 = 256;

/// What one chunk of a pass traced: its photons, its ledger per light, its anomalies.
type ChunkResult = (Vec<TracedPhoton>, Vec<LightLedger>, PhotonAnomalies);

/// `trace_pass_limited`, reporting into `progress` and stopping (with nothing
/// stored) as soon as `progress` says the run was cancelled or Ctrl-C was pressed
/// ([`crate::progress::Progress::cancelled`]); the caller checks it before using the pass.
pub fn trace_pass_in(
    scene: &Scene,
    kind: MapKind,
    emitted: u64,
    seed: u64,
    max_stored: u64,
    progress: &dyn crate::progress::Progress,
) -> PhotonPass {
    use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
    let emitters = Emitters::new(scene, kind, emitted);
    // The reasons in the order a user fixes them: a scene without specular objects
    // has no caustics whatever the count; a count of 0 comes before visibility.
    let caustic = kind == MapKind::Caustic;
    let empty_reason = match &emitters {
        _ if caustic && scene.specular_targets.is_empty() => {
            Some("the scene has no mirror or glass object".to_string())
        }
        _ if emitted == 0 => Some("no photons were asked for".to_string()),
        Emitters::Caustic(c) if !c.has_targets() => {
            Some("no light can see a mirror or glass object".to_string())
        }
        _ => None,
    };
    let stored = AtomicU64::new(0);
    let cancelled = AtomicBool::new(false);
    let stop = || {
        if cancelled.load(Ordering::Relaxed) {
            return true;
        }
        if progress.cancelled() || crate::interrupt::requested() {
            cancelled.store(true, Ordering::Relaxed);
            return true;
        }
        stored.load(Ordering::Relaxed) > max_stored
    };
    let emitted = if empty_reason.is_some() { 0 } else { emitted };
    let chunks = emitted.div_ceil(CHUNK as u64);
    let lights = scene.lights.len();
    let results: Vec<ChunkResult> = (0..chunks)
        .into_par_iter()
        .map(|c| {
            let start = c * CHUNK as u64;
            let end = (start + CHUNK as u64).min(emitted);
            let mut out = Vec::new();
            let mut ledger = vec![LightLedger::default(); lights];
            let mut anomalies = PhotonAnomalies::default();
            if stop() {
                return (out, ledger, anomalies);
            }
            let mut counted = 0;
            for i in start..end {
                if (i - start) % CHECK_EVERY == CHECK_EVERY - 1 {
                    stored.fetch_add((out.len() - counted) as u64, Ordering::Relaxed);
                    counted = out.len();
                    if stop() {
                        return (out, ledger, anomalies);
                    }
                }
                trace_photon(
                    &PassSource {
                        scene,
                        emitters: &emitters,
                        kind,
                        seed,
                    },
                    i as u32,
                    &mut out,
                    &mut ledger,
                    &mut anomalies,
                    &mut NoRecord,
                );
            }
            stored.fetch_add((out.len() - counted) as u64, Ordering::Relaxed);
            progress.advance(end - start);
            (out, ledger, anomalies)
        })
        .collect();
    let over_limit = (stored.into_inner() > max_stored).then_some(max_stored);
    let results = if over_limit.is_some() || cancelled.into_inner() {
        Vec::new()
    } else {
        results
    };
    merge_chunks(kind, emitted, lights, results, empty_reason, over_limit)
}

/// The pass made of the chunks' photons, ledgers and anomalies, in chunk order.
fn merge_chunks(
    kind: MapKind,
    emitted: u64,
    lights: usize,
    results: Vec<ChunkResult>,
    empty_reason: Option<String>,
    over_limit: Option<u64>,
) -> PhotonPass {
    let mut pass = PhotonPass {
        kind,
        emitted,
        photons: Vec::new(),
        ledger: vec![LightLedger::default(); if kind == MapKind::Global { lights } else { 0 }],
        anomalies: PhotonAnomalies::default(),
        empty_reason,
        over_limit,
    };
    pass.photons
        .reserve(results.iter().map(|r| r.0.len()).sum());
    for (photons, ledger, anomalies) in results {
        pass.photons.extend(photons);
        if kind == MapKind::Global {
            for (a, b) in pass.ledger.iter_mut().zip(&ledger) {
                a.merge(b);
            }
        }
        pass.anomalies.count += anomalies.count;
        pass.anomalies.first = pass.anomalies.first.or(anomalies.first);
    }
    pass
}

/// Where a pass's photons come from: the scene and its emitters, which map's pass it
/// is (each has its own random stream), and the seed.
#[derive(Clone, Copy)]
pub struct PassSource<'a> {
    /// The scene traced.
    pub scene: &'a Scene,
    /// Its lights' emitters for this pass.
    pub emitters: &'a Emitters,
    /// The map the pass fills.
    pub kind: MapKind,
    /// The run's seed.
    pub seed: u64,
}

/// Traces photon `id` of the pass `src`, appending what it stores to `out`, its light's
/// energy book to `ledger` and what went wrong to `anomalies`.
pub fn trace_photon<R: Recorder>(
    src: &PassSource,
    id: u32,
    out: &mut Vec<TracedPhoton>,
    ledger: &mut [LightLedger],
    anomalies: &mut PhotonAnomalies,
    rec: &mut R,
) {
    let PassSource {
        scene,
        emitters,
        kind,
        seed,
    } = *src;
    let stream = match kind {
        MapKind::Global => Stream::GlobalPhoton,
        MapKind::Caustic => Stream::CausticPhoton,
    };
    let mut s = Sampler::new(seed, stream, id as u64, 0);
    let Some((light, e)) = emit(scene, emitters, id, &mut s, anomalies, rec) else {
        return;
    };
    let mut l = LightLedger::default();
    let global = kind == MapKind::Global;
    if global {
        l.photons = 1;
        l.emitted = e.power.as_dvec3();
    }
    let origin = if e.normal == Vec3::ZERO {
        e.origin
    } else {
        offset_origin(e.origin, e.normal)
    };
    let mut path = PhotonPath {
        id,
        light,
        kind,
        ray: Ray::new(origin, e.dir),
        power: e.power,
        specular_only: true,
        bounce: 0,
        keep_survival: scene.planted.no_survival_division,
        survival_scale: scene
            .planted
            .survival_scale
            .map(|k| k as f32 / crate::settings::SURVIVAL_SCALE_UNIT),
    };
    loop {
        if path.bounce >= MAX_BOUNCES {
            l.truncated += path.power.as_dvec3();
            if R::ENABLED {
                rec.record(Event::PhotonEnded {
                    bounce: path.bounce,
                    reason: "bounce limit",
                });
            }
            break;
        }
        let Some(hit) = scene.geometry.intersect(&path.ray, f32::INFINITY) else {
            l.escaped += path.power.as_dvec3();
            l.escaped_count += 1;
            if R::ENABLED {
                rec.record(Event::PhotonEscaped {
                    bounce: path.bounce,
                });
            }
            break;
        };
        if !path.interact(scene, &hit, &mut l, out, &mut s, rec) {
            break;
        }
        path.bounce += 1;
    }
    if global {
        let bal = l.emitted - l.absorbed_total() - l.escaped - l.truncated;
        l.balance_sq = bal.element_sum().powi(2);
        ledger[light].merge(&l);
    }
}

impl PhotonPath {
    /// What happens to the photon at `hit`: the ledger's absorbed power, storing,
    /// Russian roulette and the next ray. Returns whether the path goes on.
    fn interact<R: Recorder>(
        &mut self,
        scene: &Scene,
        hit: &SurfaceHit,
        l: &mut LightLedger,
        out: &mut Vec<TracedPhoton>,
        s: &mut Sampler,
        rec: &mut R,
    ) -> bool {
        let bounce = self.bounce;
        let wi = -self.ray.d;
        let material = scene.material(hit.tag);
        if R::ENABLED {
            let nn = hit.normals(wi);
            rec.record(Event::PhotonHit {
                bounce,
                object: hit.tag.object,
                material: hit.tag.material,
                p: hit.p,
                n: nn.ng,
                ns: nn.shading(),
            });
        }
        if let Material::Emitter { .. } = material {
            // A light's surface is black: it absorbs what reaches it.
            add_at(&mut l.absorbed, bounce, self.power.as_dvec3());
            if R::ENABLED {
                rec.record(Event::PhotonEnded {
                    bounce,
                    reason: "absorbed by a light's surface",
                });
            }
            return false;
        }
        if material.stores_photons() && self.store(hit, out, rec) == Stored::PathEnds {
            return false;
        }
        let rho = material.diffuse_albedo() + material.specular_albedo();
        add_at(
            &mut l.absorbed,
            bounce,
            (self.power * (Rgb::ONE - rho).max(Rgb::ZERO)).as_dvec3(),
        );
        let (alive, lobe_loss) = self.roulette(hit, material, s, rec);
        // A glossy lobe reflects less than its albedo away from normal incidence; what
        // its sampled weight took away is absorbed too, so that the ledger balances in
        // expectation: Φ (1 − ρ) + Φ ρ (1 − E[weight]) = Φ (1 − directional albedo).
        add_at(&mut l.absorbed, bounce, lobe_loss.as_dvec3());
        if !alive {
            add_at_count(&mut l.roulette_deaths, bounce);
            return false;
        }
        true
    }
}

/// Emits photon `id` from the pass's emitter: the light it leaves, with the emission.
/// A photon whose power is not finite and non-negative is counted as an anomaly and
/// not traced.
fn emit<R: Recorder>(
    scene: &Scene,
    emitters: &Emitters,
    id: u32,
    s: &mut Sampler,
    anomalies: &mut PhotonAnomalies,
    rec: &mut R,
) -> Option<(usize, Emission)> {
    let (light, p_light, e) = match emitters {
        Emitters::Global(g) => g.emit(scene, id, s),
        Emitters::Caustic(c) => c.emit(scene, id, s),
    }?;
    if R::ENABLED {
        rec.record(Event::PhotonEmitted {
            id,
            light,
            light_probability: p_light,
            origin: e.origin,
            dir: e.dir,
            power: e.power,
        });
    }
    if !(e.power.is_finite() && e.power.min_element() >= 0.0) {
        anomalies.count += 1;
        anomalies.first.get_or_insert(id);
        return None;
    }
    Some((light, e))
}

/// The state of one photon on its way through the scene.
struct PhotonPath {
    /// Emission index.
    id: u32,
    /// The light it left.
    light: usize,
    /// The map its pass fills.
    kind: MapKind,
    /// The ray it travels along now.
    ray: Ray,
    /// Its power Φ.
    power: Rgb,
    /// Whether every surface so far was specular (the path is L S* so far).
    specular_only: bool,
    /// Surfaces hit before the current one.
    bounce: u32,
    /// Planted mistake: the survivor's power is not divided by its survival probability.
    keep_survival: bool,
    /// Planted mistake with a free scale q: the survivor's power is Φ ρ/P times q (a
    /// student's survival probability q, not divided by).
    survival_scale: Option<f32>,
}

/// Whether a photon path goes on after a diffuse hit.
#[derive(PartialEq, Eq)]
enum Stored {
    /// Russian roulette decides next.
    Continues,
    /// The caustic pass ends its paths at their first diffuse surface.
    PathEnds,
}

impl PhotonPath {
    /// Stores the photon at a diffuse hit (every diffuse hit for the global map, the end
    /// of a path L S+ D for the caustic map).
    fn store<R: Recorder>(
        &self,
        hit: &SurfaceHit,
        out: &mut Vec<TracedPhoton>,
        rec: &mut R,
    ) -> Stored {
        let global = self.kind == MapKind::Global;
        let bounce = self.bounce;
        let flags = PhotonFlags {
            direct: bounce == 0,
            caustic: bounce > 0 && self.specular_only,
        };
        let store = global || flags.caustic;
        if store {
            let wi = -self.ray.d;
            out.push(TracedPhoton {
                id: self.id,
                p: hit.p,
                power: self.power,
                wi,
                // The shading normal: estimates compare it with the shading normal at
                // their query point (crates/core/src/photon/estimate.rs).
                n: hit.normals(wi).ns,
                depth: bounce.min(255) as u8,
                light: self.light as u16,
                flags,
            });
            if R::ENABLED {
                rec.record(Event::PhotonStored {
                    map: self.kind,
                    flags,
                    power: self.power,
                });
            }
        }
        if global {
            return Stored::Continues;
        }
        // The caustic map holds paths L S+ D: they end at their first diffuse hit.
        if R::ENABLED {
            let reason = if store {
                "caustic path complete"
            } else {
                "first hit is diffuse: not a caustic path"
            };
            rec.record(Event::PhotonEnded { bounce, reason });
        }
        Stored::PathEnds
    }

    /// Russian roulette (Jensen, section 5.2): one number against P_d and P_s decides
    /// between diffuse reflection, specular scattering and absorption. On survival the
    /// power is scaled by ρ / P (times the glossy lobe's weight), the path's ray is the
    /// scattered one, and the result says whether the photon lives on, with the power
    /// a glossy lobe's weight took away from Φ ρ / P (zero for the other lobes), for
    /// the energy ledger.
    fn roulette<R: Recorder>(
        &mut self,
        hit: &SurfaceHit,
        material: &Material,
        s: &mut Sampler,
        rec: &mut R,
    ) -> (bool, Rgb) {
        let wi = -self.ray.d;
        // Directions are drawn about the shading normal ns and must leave on the
        // geometric side ng they are meant for; rays start off the geometric surface.
        //
        // Departure from Veach (1997, section 5.3.2): with shading normals the BSDF that
        // carries flux is not the one that carries radiance, and particles should be
        // weighted by the adjoint factor |ω_i·n_s| |ω_o·n_g| / (|ω_i·n_g| |ω_o·n_s|).
        // photonscope scatters photons with the radiance BSDF, as pbrt's SPPM does: the
        // factor's variance is unbounded for photons arriving at grazing angles to the
        // facet, and its effect vanishes as the mesh gets finer (ns → ng).
        let nn = hit.normals(wi);
        let n = nn.ng;
        let (pd, ps) = material.roulette(self.power);
        // The planted mistake keeps Φ ρ: a survivor's power is then ρ/P times too small.
        let (div_d, div_s) = match (self.keep_survival, self.survival_scale) {
            (true, _) => (1.0, 1.0),
            // Φ ρ / (P / q) = q Φ ρ / P: the expected power of a survivor of a student's
            // diffuse roulette with probability q, not divided by it. A specular survivor
            // keeps Φ ρ_s, as every roulette by albedo has it (P = 1 for clear glass and
            // a perfect mirror, which then lose nothing).
            (false, Some(q)) => (pd / q, 1.0),
            (false, None) => (pd, ps),
        };
        let xi = s.next_f32();
        let before = self.power;
        let mut lobe_loss = Rgb::ZERO;
        let mut glossy = None;
        let (decision, next, fresnel, lobe) = if xi < pd {
            // Diffuse reflection: a cosine-distributed direction, power Φ ρ_d / P_d.
            self.power = self.power * material.diffuse_albedo() / div_d;
            self.specular_only = false;
            let (u1, u2) = s.next_2d();
            let d = Frame::from_normal(nn.ns).to_world(cosine_hemisphere(u1, u2));
            if nn.is_smooth() && !nn.above(d) {
                // Below the geometric surface: the photon would leak; it is absorbed.
                lobe_loss = self.power;
                self.power = Rgb::ZERO;
            }
            (
                Decision::Diffuse,
                Some(Ray::new(offset_origin(hit.p, n), d)),
                None,
                None,
            )
        } else if xi < pd + ps {
            // Specular scattering: power Φ ρ_s / P_s, one lobe chosen by Fresnel; a
            // glossy lobe's sample also carries f_r cos θ / (ρ pdf).
            let front = hit.ng.dot(wi) > 0.0;
            let lobes = material.specular(wi, nn, front).expect("specular material");
            let chosen = lobes.choose(s);
            let survived = self.power * material.specular_albedo() / div_s;
            self.power = survived * chosen.weight;
            lobe_loss = survived - self.power;
            glossy = chosen.glossy;
            // A rough glossy bounce is not specular: what follows is no caustic.
            self.specular_only &= material.is_specular();
            let side = if chosen.dir.dot(n) > 0.0 { n } else { -n };
            (
                Decision::Specular,
                Some(Ray::new(offset_origin(hit.p, side), chosen.dir)),
                chosen.xi.map(|u| (lobes.fresnel, u)),
                Some(chosen.kind),
            )
        } else {
            (Decision::Absorb, None, None, None)
        };
        // A glossy sample below the surface carries nothing: the photon is absorbed.
        let next = next.filter(|_| self.power.max_element() > 0.0);
        if R::ENABLED {
            rec.record(Event::PhotonRoulette {
                xi,
                p_diffuse: pd,
                p_specular: ps,
                decision,
                power_before: before,
                power_after: if next.is_some() {
                    self.power
                } else {
                    Rgb::ZERO
                },
                fresnel,
                lobe,
                glossy,
            });
        }
        match next {
            Some(r) => {
                self.ray = r;
                (true, lobe_loss)
            }
            None => (false, lobe_loss),
        }
    }
}

fn add_at(v: &mut Vec<DVec3>, i: u32, x: DVec3) {
    let i = i as usize;
    if v.len() <= i {
        v.resize(i + 1, DVec3::ZERO);
    }
    v[i] += x;
}

fn add_at_count(v: &mut Vec<u64>, i: u32) {
    let i = i as usize;
    if v.len() <= i {
        v.resize(i + 1, 0);
    }
    v[i] += 1;
}
