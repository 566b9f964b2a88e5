//! The typed events that the renderer and the photon tracer report to a recorder.

use super::{Bound, MapKind, PhotonFlags};
use crate::geometry::Ray;
use crate::material::Rgb;
pub use crate::material::{GlossySample, SpecularKind};
use glam::Vec3;

/// What Russian roulette decided for a photon.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Decision {
    /// Diffusely reflected.
    Diffuse,
    /// Specularly reflected or refracted.
    Specular,
    /// Absorbed: the path ends.
    Absorb,
}

impl Decision {
    /// Lower-case name.
    pub fn name(self) -> &'static str {
        match self {
            Decision::Diffuse => "diffuse",
            Decision::Specular => "specular",
            Decision::Absorb => "absorb",
        }
    }
}

/// One photon used by a radiance estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GatheredPhoton {
    /// Heap index in the map.
    pub index: u32,
    /// Distance to the query point.
    pub dist: f32,
    /// Incoming direction ω_i.
    pub wi: Vec3,
    /// Power Φ_p.
    pub power: Rgb,
    /// BRDF value f_r(ω_i, ω_o).
    pub brdf: Rgb,
    /// Filter weight.
    pub weight: f32,
    /// The photon's term of the estimate: f_r · Φ_p · w / (π r²) times the estimator factor.
    pub contribution: Rgb,
}

/// Everything one radiance estimate did.
#[derive(Clone, Debug, PartialEq)]
pub struct GatherRecord {
    /// Which map was searched.
    pub map: MapKind,
    /// Query point.
    pub p: Vec3,
    /// Query normal.
    pub n: Vec3,
    /// Photons in the map.
    pub map_photons: usize,
    /// Photons asked for.
    pub n_wanted: usize,
    /// Maximum radius.
    pub max_radius: f32,
    /// Radius r of the gather disc.
    pub r: f32,
    /// The sum is divided by `disc` π r²: 1, or 2 for the seed's planted 2π r².
    pub disc: f32,
    /// Photons found.
    pub found: usize,
    /// The limit that ended the search.
    pub bound: Bound,
    /// Factor applied for the estimator: 1, or (n − 1)/n for the unbiased form.
    pub estimator_factor: f32,
    /// Filter normalisation applied (1 for the box filter).
    pub filter_norm: f32,
    /// Photons within the final r rejected as arriving from behind the surface (these
    /// counts are kept only by recorders that ask for detail).
    pub rejected_behind: u32,
    /// Photons within the final r rejected because their surface normal disagrees.
    pub rejected_normal: u32,
    /// Photons within the final r that the estimate does not use (direct or caustic
    /// photons in the jensen method's indirect estimate).
    pub rejected_excluded: u32,
    /// Photons that the search held and then pushed out for nearer ones (so they lie
    /// outside r): what the renderer's nearest-first search did (the book's order, which
    /// `photonscope query --order book` shows, usually evicts more).
    pub evicted: u32,
    /// Admitted photons between r and the maximum radius (the search may never have
    /// held them: it skips cells beyond r).
    pub beyond_r: u32,
    /// Σ f_r Φ_p w (before dividing by `disc` π r²).
    pub sum: Rgb,
    /// The estimate.
    pub estimate: Rgb,
    /// The photons used (only when the recorder asks for detail).
    pub photons: Vec<GatheredPhoton>,
}

/// One irradiance-cache record used at a point, with its Ward weight.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CacheWeight {
    /// Index of the record in the cache.
    pub record: u32,
    /// The record's point x_i.
    pub p: Vec3,
    /// Its R_i (reach a R_i on a flat surface).
    pub r: f32,
    /// Ward's error ε = |x − x_i| / R_i + √(1 − n · n_i); used while ε < a.
    pub error: f32,
    /// Weight w = 1/ε − 1/a.
    pub weight: f32,
    /// The record's irradiance carried to the point by its gradients:
    /// `e + rotational + translational`.
    pub irradiance: Rgb,
    /// The record's own irradiance E_i.
    pub e: Rgb,
    /// The rotational gradient's term (n_i × n) · ∇_r E_i.
    pub rotational: Rgb,
    /// The translational gradient's term (x − x_i) · ∇_t E_i.
    pub translational: Rgb,
}

/// How one final-gather ray ended: every ray has exactly one outcome, so the counts of
/// a gather add up to its rays.
#[derive(
    Clone,
    Copy,
    Debug,
    PartialEq,
    Eq,
    Hash,
    PartialOrd,
    Ord,
    serde::Serialize,
    serde::Deserialize,
    schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum GatherOutcome {
    /// It ended on a diffuse surface and read the precomputed irradiance there.
    Diffuse,
    /// It ended on a diffuse surface too close to the gathering point's tangent plane,
    /// and was taken one diffuse bounce further (Jensen's "more accurate computation"
    /// for short rays).
    Further,
    /// It left the scene: it brings nothing back.
    Escaped,
    /// It hit a light's surface: it brings nothing back (the light seen from the point
    /// is its shadow rays' part).
    Light,
    /// It ended on a rough glossy surface, whose radiance the global map estimates.
    Glossy,
    /// It ended on a diffuse surface with no precomputed irradiance within the maximum
    /// radius: direct light only.
    Unlit,
    /// It was drawn about the shading normal but points below the geometric surface: not
    /// traced, it brings nothing (it would leak).
    Below,
    /// Mirrors and glass ended it (absorbed, or the maximum depth reached).
    Lost,
}

impl GatherOutcome {
    /// Every outcome, in the order explain lists them.
    pub const ALL: [GatherOutcome; 8] = [
        GatherOutcome::Diffuse,
        GatherOutcome::Further,
        GatherOutcome::Escaped,
        GatherOutcome::Light,
        GatherOutcome::Glossy,
        GatherOutcome::Unlit,
        GatherOutcome::Below,
        GatherOutcome::Lost,
    ];

    /// Its snake_case name (the JSON's).
    pub fn name(self) -> &'static str {
        match self {
            GatherOutcome::Diffuse => "diffuse",
            GatherOutcome::Further => "further",
            GatherOutcome::Escaped => "escaped",
            GatherOutcome::Light => "light",
            GatherOutcome::Glossy => "glossy",
            GatherOutcome::Unlit => "unlit",
            GatherOutcome::Below => "below",
            GatherOutcome::Lost => "lost",
        }
    }

    /// What happened to a ray with this outcome, as a phrase after a count.
    pub fn phrase(self) -> &'static str {
        match self {
            GatherOutcome::Diffuse => "ended on a diffuse surface and read its precomputed irradiance",
            GatherOutcome::Further => "ended too close to this point's tangent plane and were taken one diffuse bounce further (up to three where the next ray was short again)",
            GatherOutcome::Escaped => "escaped the scene (bring nothing)",
            GatherOutcome::Light => "hit a light (bring nothing: the light seen from here is its shadow rays' part)",
            GatherOutcome::Glossy => "ended on a rough glossy surface (the global map's estimate there)",
            GatherOutcome::Unlit => "ended on a diffuse surface with no precomputed irradiance within the maximum radius (direct light only)",
            GatherOutcome::Below => "pointed below the geometric surface and were not traced (bring nothing)",
            GatherOutcome::Lost => "were ended by mirrors and glass (absorbed, or the maximum depth)",
        }
    }
}

/// The mirrors and glass a gather ray passed through before it ended, in order: the
/// first [`SpecularPasses::KEPT`] of them, and how many there were.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SpecularPasses {
    objects: [u32; SpecularPasses::KEPT],
    count: u32,
}

impl SpecularPasses {
    /// Passes kept (a ray that passes more is rare: glass has two faces per object).
    pub const KEPT: usize = 8;

    /// Adds a pass through `object`.
    #[inline]
    pub fn push(&mut self, object: u32) {
        if let Some(slot) = self.objects.get_mut(self.count as usize) {
            *slot = object;
        }
        self.count += 1;
    }

    /// The objects passed through, in order (at most [`SpecularPasses::KEPT`]).
    pub fn objects(&self) -> &[u32] {
        &self.objects[..(self.count as usize).min(Self::KEPT)]
    }

    /// How many passes there were.
    pub fn count(&self) -> u32 {
        self.count
    }
}

/// Something the renderer or photon tracer did.
#[derive(Clone, Debug, PartialEq)]
pub enum Event {
    /// An eye ray leaves the camera.
    CameraRay {
        /// Pixel column.
        x: u32,
        /// Pixel row.
        y: u32,
        /// Sample number within the pixel.
        sample: u32,
        /// The ray.
        ray: Ray,
    },
    /// An eye ray hit a surface.
    Hit {
        /// Number of specular bounces before this hit.
        depth: u32,
        /// Object index.
        object: u32,
        /// Material index.
        material: u32,
        /// Point.
        p: Vec3,
        /// Geometric normal (facing the ray's origin).
        n: Vec3,
        /// The shading normal on the same side, when it differs from `n` (a smooth
        /// mesh triangle).
        ns: Option<Vec3>,
        /// Distance along the ray.
        t: f32,
    },
    /// An eye ray left the scene.
    Miss {
        /// Number of specular bounces before.
        depth: u32,
    },
    /// The eye ray hit an area light.
    Emitted {
        /// Light index.
        light: usize,
        /// Radiance seen.
        radiance: Rgb,
    },
    /// The eye path continued through a specular lobe.
    Specular {
        /// Bounces before this one.
        depth: u32,
        /// Lobe.
        kind: SpecularKind,
        /// Fresnel reflectance F at this interface (1 for a mirror).
        fresnel: f32,
        /// Weight of the lobe: reflectance or tint, times F or 1 − F when both lobes are
        /// followed, divided by the lobe's probability when one is picked at random.
        weight: Rgb,
        /// The continued ray.
        ray: Ray,
        /// For a glossy lobe: its exponent, the sample, its pdf and its weight.
        glossy: Option<GlossySample>,
    },
    /// The eye path was cut at the maximum depth.
    DepthLimit {
        /// Depth reached.
        depth: u32,
    },
    /// One shadow ray.
    ShadowRay {
        /// Light index.
        light: usize,
        /// Point on the light.
        point: Vec3,
        /// Cosine at the receiver.
        cos: f32,
        /// Whether the light point is visible.
        visible: bool,
        /// For a blocked ray: the object (index into the scene's objects, as in
        /// [`Event::Hit`]) that the ray meets first on its way to the light.
        blocker: Option<u32>,
        /// f_r · weight · cos / (rays): what this ray adds to the radiance.
        contribution: Rgb,
    },
    /// Direct light from one light at a diffuse hit.
    DirectLight {
        /// Light index.
        light: usize,
        /// Shadow rays cast.
        rays: u32,
        /// Of which reached the light.
        visible: u32,
        /// The pilot that chose `rays` (adaptive shadow rays): its rays and how many of
        /// them reached the light; none when the count was fixed.
        pilot: Option<(u32, u32)>,
        /// Reflected radiance due to this light.
        radiance: Rgb,
    },
    /// A photon-map radiance estimate.
    Gather(Box<GatherRecord>),
    /// The global map's estimate at a diffuse point whose indirect light final
    /// gathering answers: what `--final-gather 0` would read there, made for the
    /// debugger only (recorders that ask for detail) and not part of the radiance.
    JensenGather(Box<GatherRecord>),
    /// One final-gather ray.
    FinalGatherRay {
        /// Ray number.
        index: u32,
        /// Direction.
        dir: Vec3,
        /// The diffuse point it ended on, after following specular surfaces.
        end: Option<Vec3>,
        /// Heap index of the photon whose precomputed irradiance was used.
        photon: Option<u32>,
        /// The object the ray ended on (the diffuse or glossy surface, a light, or the
        /// mirror or glass that ended it); none when it escaped or was not traced.
        surface: Option<u32>,
        /// The mirrors and glass it passed through before it ended, in order.
        through: SpecularPasses,
        /// How the ray ended.
        outcome: GatherOutcome,
        /// Radiance brought back.
        radiance: Rgb,
    },
    /// The final-gather estimate of indirect light.
    FinalGather {
        /// Rays cast.
        rays: u32,
        /// Reflected radiance.
        radiance: Rgb,
    },
    /// The irradiance cache was asked for the irradiance at a diffuse hit.
    CacheLookup {
        /// Query point.
        p: Vec3,
        /// Query normal.
        n: Vec3,
        /// Records within their radius of validity, in cache order (empty: none, and
        /// a final gather is made at the point, uncached).
        used: Vec<CacheWeight>,
        /// Interpolated irradiance Σ w_i E_i(x) / Σ w_i (zero when no record is used).
        irradiance: Rgb,
    },
    /// A cache record was made (the gather rays that made it precede this event).
    CacheRecordMade {
        /// Index of the record in the cache.
        record: u32,
        /// Placement pass that made it (0 is the coarsest).
        pass: u32,
        /// Point.
        p: Vec3,
        /// Normal.
        n: Vec3,
        /// Strata of the gather: θ rings × φ sectors.
        strata: (u32, u32),
        /// Rays per cell (the gather's rounds).
        rounds: u32,
        /// The pilot gather's relative standard deviation of one ray's radiance, which
        /// chose the rounds.
        pilot_rel_sd: f32,
        /// Irradiance E_i.
        irradiance: Rgb,
        /// Harmonic mean distance of the gather rays' first hits.
        harmonic_distance: f32,
        /// R_i after the spacing limits; the radius of validity is a · R_i.
        r: f32,
    },
    /// The parts of the radiance leaving a diffuse hit.
    Diffuse {
        /// Direct light by shadow rays (jensen), zero otherwise.
        direct: Rgb,
        /// Caustic estimate (jensen).
        caustic: Rgb,
        /// Indirect estimate: global map or final gather (jensen), the whole global map (seed).
        indirect: Rgb,
        /// Ambient term (seed).
        ambient: Rgb,
        /// Their sum.
        total: Rgb,
    },
    /// A path-tracer bounce.
    PathBounce {
        /// Bounce number.
        depth: u32,
        /// Path throughput after the bounce.
        beta: Rgb,
    },
    /// Sample `sample` of `samples` spread over the pixel in strata, taken because the
    /// pixel's probe rays met `surfaces` different surfaces or normals (adaptive
    /// supersampling of edges, crates/core/src/render/edges.rs); recorded after its camera ray.
    EdgeSample {
        /// Sample number.
        sample: u32,
        /// Samples of the pixel.
        samples: u32,
        /// Distinct surfaces among the probes.
        surfaces: u32,
    },
    /// The radiance of one camera sample.
    Sample {
        /// Sample number.
        sample: u32,
        /// Radiance.
        radiance: Rgb,
    },
    /// A photon leaves a light.
    PhotonEmitted {
        /// Emission index.
        id: u32,
        /// Light index.
        light: usize,
        /// Probability of picking this light (its share of the emitted photons).
        light_probability: f32,
        /// Origin.
        origin: Vec3,
        /// Direction.
        dir: Vec3,
        /// Power.
        power: Rgb,
    },
    /// A photon hits a surface.
    PhotonHit {
        /// Bounces before this hit.
        bounce: u32,
        /// Object.
        object: u32,
        /// Material.
        material: u32,
        /// Point.
        p: Vec3,
        /// Geometric normal on the arrival side.
        n: Vec3,
        /// The shading normal on the same side, when it differs from `n`.
        ns: Option<Vec3>,
    },
    /// A photon is stored.
    PhotonStored {
        /// The map.
        map: MapKind,
        /// Its flags.
        flags: PhotonFlags,
        /// Its power.
        power: Rgb,
    },
    /// Russian roulette at a hit.
    PhotonRoulette {
        /// The uniform number drawn.
        xi: f32,
        /// Probability of diffuse reflection.
        p_diffuse: f32,
        /// Probability of specular scattering.
        p_specular: f32,
        /// The outcome.
        decision: Decision,
        /// Power before.
        power_before: Rgb,
        /// Power after (zero when absorbed).
        power_after: Rgb,
        /// For glass: Fresnel F and the number drawn against it.
        fresnel: Option<(f32, f32)>,
        /// The specular lobe taken, if any.
        lobe: Option<SpecularKind>,
        /// For a glossy lobe: its exponent, the sample, its pdf and its weight.
        glossy: Option<GlossySample>,
    },
    /// The photon left the scene.
    PhotonEscaped {
        /// Bounces before.
        bounce: u32,
    },
    /// The photon's path ended without roulette: it hit a light's surface, was a caustic
    /// photon whose first hit is diffuse, reached the diffuse surface that ends a caustic
    /// path, or hit the bounce limit.
    PhotonEnded {
        /// Bounces before.
        bounce: u32,
        /// Why.
        reason: &'static str,
    },
}

impl Event {
    /// The event's kind as a short snake_case name.
    pub fn kind(&self) -> &'static str {
        match self {
            Event::CameraRay { .. } => "camera_ray",
            Event::Hit { .. } => "hit",
            Event::Miss { .. } => "miss",
            Event::Emitted { .. } => "emitted",
            Event::Specular { .. } => "specular",
            Event::DepthLimit { .. } => "depth_limit",
            Event::ShadowRay { .. } => "shadow_ray",
            Event::DirectLight { .. } => "direct_light",
            Event::Gather(_) => "gather",
            Event::JensenGather(_) => "jensen_gather",
            Event::FinalGatherRay { .. } => "final_gather_ray",
            Event::FinalGather { .. } => "final_gather",
            Event::CacheLookup { .. } => "cache_lookup",
            Event::CacheRecordMade { .. } => "cache_record_made",
            Event::Diffuse { .. } => "diffuse",
            Event::PathBounce { .. } => "path_bounce",
            Event::EdgeSample { .. } => "edge_sample",
            Event::Sample { .. } => "sample",
            Event::PhotonEmitted { .. } => "photon_emitted",
            Event::PhotonHit { .. } => "photon_hit",
            Event::PhotonStored { .. } => "photon_stored",
            Event::PhotonRoulette { .. } => "photon_roulette",
            Event::PhotonEscaped { .. } => "photon_escaped",
            Event::PhotonEnded { .. } => "photon_ended",
        }
    }
}
