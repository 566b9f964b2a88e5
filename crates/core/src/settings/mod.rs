//! Validated render settings: what the scene file's "camera" image size, "photons" and
//! "render" sections say, after the command line has overridden them. These are the
//! values only; each setting's flag, scene key, type, range, default and help are in the
//! one table of settings (`crate::settings_table`), which sits above the method registry
//! because the `method` setting's choices are the registry's names.

/// A render method, by the name it is registered under: the method registry
/// (`crate::method::registry`) maps the name to the method's implementation. The
/// settings only carry the name; nothing below the registry asks which method runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MethodName(&'static str);

impl MethodName {
    /// The name `name`, as a registry row gives it (the settings table and the registry
    /// make every other one from the registry's rows, so an unregistered name is a
    /// programming error, which `registry::get` reports).
    pub const fn registered(name: &'static str) -> Self {
        MethodName(name)
    }

    /// The name used in scene files and on the command line.
    pub fn name(self) -> &'static str {
        self.0
    }
}

impl std::fmt::Display for MethodName {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.0)
    }
}

/// How the n-nearest density estimate is normalised.
#[derive(
    Clone,
    Copy,
    Debug,
    PartialEq,
    Eq,
    Hash,
    serde::Serialize,
    serde::Deserialize,
    schemars::JsonSchema,
)]
#[serde(rename_all = "lowercase")]
pub enum Estimator {
    /// Jensen's Σ f_r Φ / (π r²) with r the distance to the n-th photon.
    Jensen,
    /// The same times (n − 1)/n when the n-th photon set r, which removes the
    /// estimate's n/(n − 1) bias (García et al. 2012).
    Unbiased,
}

impl Estimator {
    /// Every estimator.
    pub const ALL: [Estimator; 2] = [Estimator::Jensen, Estimator::Unbiased];

    /// The name used in scene files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Estimator::Jensen => "jensen",
            Estimator::Unbiased => "unbiased",
        }
    }

    /// What the estimator is, in one line.
    pub fn help(self) -> &'static str {
        match self {
            Estimator::Jensen => "Σ f_r Φ / (π r²)",
            Estimator::Unbiased => "The same times (n − 1)/n when n photons were found",
        }
    }

    /// Parses a scene-file or command-line name.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "jensen" => Some(Estimator::Jensen),
            "unbiased" => Some(Estimator::Unbiased),
            _ => None,
        }
    }
}

/// The weight given to each gathered photon by its distance.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Filter {
    /// Every photon weighs 1 (the plain estimate).
    Box,
    /// Jensen's cone filter, w = 1 − d/(k r) with k = 1.1, normalised by 1 − 2/(3k).
    Cone,
    /// Jensen's Gaussian filter (Pavicic), α = 0.918, β = 1.953.
    Gaussian,
}

impl Filter {
    /// Every filter.
    pub const ALL: [Filter; 3] = [Filter::Box, Filter::Cone, Filter::Gaussian];

    /// The name used in scene files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Filter::Box => "none",
            Filter::Cone => "cone",
            Filter::Gaussian => "gaussian",
        }
    }

    /// What the filter is, in one line.
    pub fn help(self) -> &'static str {
        match self {
            Filter::Box => "No filter",
            Filter::Cone => "Jensen's cone filter (k = 1.1)",
            Filter::Gaussian => "Jensen's Gaussian filter",
        }
    }

    /// Parses a scene-file or command-line name.
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "none" => Some(Filter::Box),
            "cone" => Some(Filter::Cone),
            "gaussian" => Some(Filter::Gaussian),
            _ => None,
        }
    }
}

/// Photon-pass and radiance-estimate settings (the scene's "photons" section).
#[derive(Clone, Debug, PartialEq)]
pub struct PhotonSettings {
    /// Photons emitted for the global map.
    pub global: u64,
    /// Photons emitted for the caustic map.
    pub caustic: u64,
    /// n, the number of nearest photons gathered from the global map.
    pub gather: usize,
    /// n for the caustic map.
    pub caustic_gather: usize,
    /// Largest gather radius in the global map.
    pub max_radius: f32,
    /// Largest gather radius in the caustic map.
    pub caustic_max_radius: f32,
    /// Final-gather rays per diffuse hit (0 = read the global map directly).
    pub final_gather: u32,
    /// Seed of every random stream.
    pub seed: u64,
    /// Normalisation of the density estimate.
    pub estimator: Estimator,
    /// Photon weighting by distance.
    pub filter: Filter,
    /// The irradiance cache of final gathering.
    pub cache: CacheSettings,
}

/// Irradiance-cache settings (the scene's "photons" keys `irradiance_cache`,
/// `cache_error`, `cache_min_spacing`, `cache_max_spacing`; see crates/core/src/render/cache/).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CacheSettings {
    /// Final gathering through the cache (when `final_gather` > 0); off: a gather at
    /// every diffuse hit.
    pub enabled: bool,
    /// Ward's error bound a: a record is used at x while its error ε(x) < a.
    pub error: f32,
    /// Smallest radius of validity a · R_i of a record, in scene units.
    pub min_spacing: f32,
    /// Largest radius of validity a · R_i of a record, in scene units.
    pub max_spacing: f32,
}

/// Eye-pass settings (the scene's "render" section, and the image size).
#[derive(Clone, Debug, PartialEq)]
pub struct RenderSettings {
    /// Algorithm, by its registered name.
    pub method: MethodName,
    /// Linear scale applied before 8-bit sRGB encoding (PNG, PPM only).
    pub exposure: f32,
    /// Longest eye path: specular bounces for jensen and seed, path length for pathtrace.
    pub max_depth: u32,
    /// Shadow rays per area light at each diffuse hit (stratified over the light).
    pub shadow_rays: u32,
    /// Shadow rays per area light where a pilot finds a penumbra (adaptive shadow rays,
    /// crates/core/src/render/direct.rs); not above `shadow_rays`: no pilot, always `shadow_rays`.
    pub penumbra_rays: u32,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Camera samples per pixel.
    pub spp: u32,
    /// Samples of a pixel whose probe rays meet more than one surface (adaptive
    /// supersampling of geometric edges, jensen only; crates/core/src/render/edges.rs); not above
    /// `spp`: off.
    pub edge_samples: u32,
}

/// Where stochastic progressive photon mapping takes direct light from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SppmDirect {
    /// Shadow rays at each iteration's visible point; photons carry indirect light only.
    ShadowRays,
    /// The photons, first hits included (the papers' form: slower to converge, but
    /// every term is a density estimate).
    Photons,
}

impl SppmDirect {
    /// Every source of direct light.
    pub const ALL: [SppmDirect; 2] = [SppmDirect::ShadowRays, SppmDirect::Photons];

    /// The name used in scene files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            SppmDirect::ShadowRays => "shadow",
            SppmDirect::Photons => "photons",
        }
    }

    /// What it is, in one line.
    pub fn help(self) -> &'static str {
        match self {
            SppmDirect::ShadowRays => {
                "Shadow rays at each visible point; photons carry indirect light only"
            }
            SppmDirect::Photons => "The photons, first hits included",
        }
    }

    /// Parses a scene-file or command-line name.
    pub fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|d| d.name() == s)
    }
}

/// Stochastic progressive photon mapping's settings (the scene's "sppm" section).
#[derive(Clone, Debug, PartialEq)]
pub struct SppmSettings {
    /// Iterations: each traces one eye path per pixel and then a photon pass.
    pub iterations: u32,
    /// Photons emitted per iteration, M.
    pub photons_per_iteration: u64,
    /// α in (0, 1): the fraction of each iteration's photons kept (Hachisuka et al.).
    pub alpha: f32,
    /// Where direct light comes from.
    pub direct: SppmDirect,
    /// Initial radius R_0 (`--sppm-radius`); `None`: chosen from the first photon
    /// pass's density (`sppm::initial_radius`).
    pub initial_radius: Option<f32>,
}

/// [`Planted::survival_scale`]'s k of q = k/1000.
pub const SURVIVAL_SCALE_UNIT: f32 = 1000.0;

/// Everything a render needs besides the scene itself.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// Photon pass and estimates.
    pub photons: PhotonSettings,
    /// Eye pass.
    pub render: RenderSettings,
    /// SPPM's iterations (used by the sppm method only).
    pub sppm: SppmSettings,
}

/// Classic photon-mapping mistakes, planted on purpose: `--method seed-as-written` plants
/// the seed's three, and `photonscope check`'s tests and measurements plant each one to
/// show that check catches it. A loaded scene has none.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Planted {
    /// Divide the radiance estimate by 2π r² instead of π r² (the seed's pseudo-code).
    pub two_pi_r2: bool,
    /// Use f_r = k_d (N·L) per photon instead of the Lambertian ρ/π (the seed's).
    pub kd_cos: bool,
    /// Emit point-light photons in directions normalised from a uniform point of the
    /// cube [-1,1]³ instead of uniformly over the sphere (the seed's).
    pub cube_directions: bool,
    /// After Russian roulette keep the power Φ ρ instead of Φ ρ / P (not dividing by
    /// the survival probability).
    pub no_survival_division: bool,
    /// Count direct light twice: the global map's direct photons in the estimate as
    /// well as the shadow rays (jensen method; at a final-gather ray's end, the
    /// precomputed irradiance of every photon and a shadow ray; SPPM's first hits and
    /// its shadow rays).
    pub direct_twice: bool,
    /// `Some(k)`: not dividing by a survival probability of q = k/1000 at every diffuse
    /// Russian-roulette survival: each diffuse survivor's power is photonscope's Φ ρ/P
    /// times q, the expected power of the photon of a student whose roulette keeps a
    /// photon with probability q and who keeps Φ ρ (a photon after d diffuse bounces
    /// then carries q^d of its power); a specular survivor keeps Φ ρ_s, as with
    /// [`Planted::no_survival_division`]. photonscope's decisions are unchanged, so only
    /// the powers differ. `check` fits q ([`Planted::no_survival_division`] is the same
    /// mistake with photonscope's own P at each bounce).
    pub survival_scale: Option<u16>,
}

impl Planted {
    /// The seed's pseudo-code as written: cube directions, k_d (N·L) and 2π r².
    pub const fn seed_as_written() -> Planted {
        Planted {
            two_pi_r2: true,
            kd_cos: true,
            cube_directions: true,
            no_survival_division: false,
            direct_twice: false,
            survival_scale: None,
        }
    }

    /// Both sets together.
    pub fn or(self, o: Planted) -> Planted {
        Planted {
            two_pi_r2: self.two_pi_r2 || o.two_pi_r2,
            kd_cos: self.kd_cos || o.kd_cos,
            cube_directions: self.cube_directions || o.cube_directions,
            no_survival_division: self.no_survival_division || o.no_survival_division,
            direct_twice: self.direct_twice || o.direct_twice,
            survival_scale: self.survival_scale.or(o.survival_scale),
        }
    }
}
