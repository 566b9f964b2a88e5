//! The model of one pixel's explanation: every number and sentence that explain's
//! text, `explain --json`, `/api/explain` and the page show. The JSON is this model
//! serialised; the text prints its sentences and tables.

use super::super::gather::GatherView;
use super::super::values::{Num, Num3};
pub use crate::glossy::GlossyView;
use crate::sppm::SppmPixelView;
use photonscope_core::material::SpecularKind;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// What blocked some of one light's shadow rays.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Blocker {
    /// The blocking object.
    pub object: u32,
    /// Its name.
    pub name: String,
    /// Shadow rays it blocked.
    pub rays: u32,
}

/// One irradiance-cache record used by a lookup, with its weight.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RecordUse {
    /// The record's index (cache.json).
    pub record: u32,
    /// Where it was made.
    pub record_point: Num3,
    /// Its harmonic-mean distance R_i.
    pub record_r: Num,
    /// Ward's error ε at this point.
    pub error: Num,
    /// Its weight w = 1/ε − 1/a.
    pub weight: Num,
    /// Its share of the weights, in percent.
    pub share: Num,
    /// The distance |x − x_i| from the record to this point.
    pub distance: Num,
    /// Its radius of validity a R_i (its reach on a flat surface).
    pub radius_of_validity: Num,
    /// Its own irradiance E_i.
    pub record_irradiance: Num3,
    /// The rotational gradient's term (n_i × n) · ∇_r E_i.
    pub rotational: Num3,
    /// The translational gradient's term (x − x_i) · ∇_t E_i.
    pub translational: Num3,
    /// Its irradiance carried to this point by its gradients: E_i + the two terms.
    pub irradiance: Num3,
    /// The record's line of text.
    pub text: String,
}

/// One gather ray of final gathering.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GatherRayView {
    /// The ray's index in the gather.
    pub index: u32,
    /// Its direction.
    pub direction: Num3,
    /// Whether it ended on a diffuse surface.
    pub reached_diffuse: bool,
    /// Where it ended (zero when it reached none).
    pub end: Num3,
    /// The heap index of the photon whose precomputed irradiance it read (−1: none).
    pub photon_heap_index: i64,
    /// Whether it was taken further than its first hit (too close to the tangent plane):
    /// `outcome` is `further`.
    pub secondary_bounce: bool,
    /// How it ended (docs/dumps.md).
    pub outcome: photonscope_core::record::GatherOutcome,
    /// The object it ended on (−1: none, it escaped or was not traced).
    pub surface: i64,
    /// The mirrors and glass it passed through before it ended, in order (object
    /// names; absent when it went straight).
    #[serde(skip_serializing_if = "Vec::is_empty", default)]
    pub through: Vec<String>,
    /// Where it went, in words: "object 0 (quad, material white)", "through object 5
    /// (sphere, material glass) ×2, then object 0 (quad, material white)", "escaped".
    pub reached: String,
    /// The radiance it brings back.
    pub radiance: Num3,
}

/// The rays of one gather that ended one way.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct OutcomeCount {
    /// How they ended (as a ray's `outcome`).
    pub outcome: photonscope_core::record::GatherOutcome,
    /// How many rays.
    pub rays: u32,
    /// The sum Σ L of the radiance they bring back.
    pub sum: Num3,
    /// The count in words.
    pub text: String,
}

/// One gather's rays by how they ended: the counts add up to the rays.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GatherOutcomes {
    /// Rays cast.
    pub rays: u32,
    /// Each outcome that some ray had, in a fixed order, with its count and its Σ L.
    pub outcomes: Vec<OutcomeCount>,
    /// Σ L over every ray.
    pub sum: Num3,
    /// The sentence that adds the counts up to the rays and gives Σ L.
    pub text: String,
}

/// The data of one step of the eye path; `event` names its kind.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum EventView {
    /// The camera ray of a sample.
    CameraRay {
        /// Pixel column and row.
        pixel: [u32; 2],
        /// Sample index.
        sample: u32,
        /// Ray origin.
        origin: Num3,
        /// Ray direction.
        direction: Num3,
    },
    /// A surface hit.
    Hit {
        /// Specular bounces before it.
        depth: u32,
        /// Object index.
        object: u32,
        /// Object's name.
        object_name: String,
        /// Material's name.
        material: String,
        /// Point hit.
        point: Num3,
        /// Geometric normal, facing the ray.
        normal: Num3,
        /// Shading normal, where the surface has one of its own.
        #[serde(skip_serializing_if = "Option::is_none")]
        shading_normal: Option<Num3>,
        /// Distance along the ray.
        distance: Num,
    },
    /// The ray left the scene.
    Miss {
        /// Specular bounces before it.
        depth: u32,
    },
    /// The hit is a light's surface.
    Emitted {
        /// The light.
        light: usize,
        /// Its emitted radiance.
        radiance: Num3,
    },
    /// A specular branch.
    Specular {
        /// The hit's depth.
        depth: u32,
        /// `reflect` or `refract` (or `glossy`).
        kind: SpecularKind,
        /// Fresnel reflectance F.
        fresnel: Num,
        /// The branch's weight.
        weight: Num3,
        /// The new ray's origin.
        origin: Num3,
        /// The new ray's direction.
        direction: Num3,
        /// The glossy lobe's sample, for a glossy branch.
        #[serde(skip_serializing_if = "Option::is_none")]
        glossy: Option<GlossyView>,
    },
    /// The maximum depth was reached.
    DepthLimit {
        /// The depth.
        depth: u32,
    },
    /// One shadow ray.
    ShadowRay {
        /// The light.
        light: usize,
        /// The point on the light aimed at.
        point: Num3,
        /// cos θ at the surface.
        cos: Num,
        /// Whether it reached the light.
        visible: bool,
        /// The blocking object (−1: none).
        blocker: i64,
        /// Its name (empty: none).
        blocker_name: String,
        /// Its contribution.
        contribution: Num3,
    },
    /// Direct light from one light.
    DirectLight {
        /// The light.
        light: usize,
        /// Shadow rays cast.
        rays: u32,
        /// Of which reached the light.
        visible: u32,
        /// The pilot's rays (0: no pilot).
        pilot_rays: u32,
        /// Of which reached the light.
        pilot_visible: u32,
        /// What blocked the others.
        blocked: Vec<Blocker>,
        /// The light's contribution.
        radiance: Num3,
    },
    /// A photon-map estimate.
    Gather(GatherView),
    /// One final-gather ray.
    FinalGatherRay(GatherRayView),
    /// Final gathering at a diffuse point.
    FinalGather {
        /// Rays cast.
        rays: u32,
        /// Rays that ended on a diffuse surface with a precomputed irradiance.
        diffuse: u32,
        /// Rays taken further because they ended too close.
        secondary: u32,
        /// The rays by how they ended, and their sum Σ L.
        outcomes: GatherOutcomes,
        /// The rays by the surface they reached, with their shares of Σ L.
        origins: Box<super::ray_origins::RayOrigins>,
        /// ρ × the mean of the rays' radiance, ρ Σ L / rays.
        radiance: Num3,
    },
    /// An irradiance-cache lookup.
    CacheLookup {
        /// The point.
        point: Num3,
        /// Its normal.
        normal: Num3,
        /// The records used, largest weight first.
        records: Vec<RecordUse>,
        /// Σ w.
        weight_sum: Num,
        /// The interpolated irradiance Σ w E / Σ w.
        irradiance: Num3,
    },
    /// The sum at a diffuse hit.
    Diffuse {
        /// Direct light.
        direct: Num3,
        /// The caustic estimate.
        caustic: Num3,
        /// Indirect light.
        indirect: Num3,
        /// The ambient term (seed method).
        ambient: Num3,
        /// The sum.
        total: Num3,
    },
    /// A path-tracer bounce.
    PathBounce {
        /// The bounce.
        depth: u32,
        /// Path throughput β.
        beta: Num3,
    },
    /// One of an edge pixel's sub-samples (adaptive supersampling where the pixel's
    /// centre and corner probe rays meet different surfaces).
    EdgeSample {
        /// The sub-sample.
        sample: u32,
        /// Sub-samples of the pixel.
        samples: u32,
        /// Distinct surfaces the probes met.
        surfaces: u32,
    },
    /// A sample's radiance.
    Sample {
        /// Sample index.
        sample: u32,
        /// Its radiance.
        radiance: Num3,
    },
}

/// One step: its data, its indentation in the text, and its sentences.
#[derive(Clone, Debug, Serialize, JsonSchema)]
pub struct Step {
    /// The step's data.
    #[serde(flatten)]
    pub data: EventView,
    /// Spaces before each line of the step in the text (nesting of specular branches).
    pub indent: usize,
    /// The step in sentences (tables are in the data: a gather's photons, a lookup's
    /// records).
    pub text: Vec<String>,
}

/// An irradiance-cache record made at this pixel, with its gather.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RecordMade {
    /// The record's index.
    pub record: u32,
    /// The pixel (column, row) whose eye path found its point.
    pub pixel: [u32; 2],
    /// The placement pass that made it.
    pub pass: u32,
    /// Where.
    pub point: Num3,
    /// The normal there.
    pub normal: Num3,
    /// θ rings and φ sectors of the gather.
    pub strata: [u32; 2],
    /// Rays per cell.
    pub rounds: u32,
    /// The pilot's relative standard deviation of one ray's radiance.
    pub pilot_relative_sd: Num,
    /// The record's irradiance E.
    pub irradiance: Num3,
    /// Harmonic mean distance of its rays (null when every ray escaped).
    pub harmonic_distance: Option<Num>,
    /// R_i after the spacing limits.
    pub r: Num,
    /// Its rays, in index order (round · MN + cell).
    pub rays: Vec<GatherRayView>,
    /// Its rays by how they ended, and their sum Σ L.
    pub outcomes: GatherOutcomes,
    /// Its rays by the surface they reached, with their shares of Σ L.
    pub origins: super::ray_origins::RayOrigins,
    /// Its sentences: the heading and the pilot, before the rays.
    pub text: Vec<String>,
    /// Its sentence after the rays: E, R_i and the reach.
    pub result: String,
}

/// How one pixel was computed (`photonscope explain`).
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ExplainAnswer {
    /// The JSON's schema version (docs/schema/).
    pub schema_version: u32,
    /// The scene file, as given on the command line.
    pub scene: String,
    /// The render method.
    pub method: String,
    /// Pixel column and row.
    pub pixel: [u32; 2],
    /// The sample whose steps are shown.
    pub sample: usize,
    /// Samples of the pixel.
    pub samples: usize,
    /// Each sample's radiance.
    pub sample_radiance: Vec<Num3>,
    /// The pixel's radiance, unrounded: exactly the value `render` writes to a float
    /// image.
    #[serde(deserialize_with = "widened_f32")]
    pub radiance: [f64; 3],
    /// The 8-bit sRGB value written to a PNG.
    pub srgb8: [u8; 3],
    /// Exposure applied before encoding.
    pub exposure: Num,
    /// The settings of the run.
    pub settings: photonscope_core::settings_table::SettingsEcho,
    /// The text's first lines: the command with the render's size and samples (how many
    /// sub-samples an edge pixel takes), and what another program's map replaces.
    pub header: Vec<String>,
    /// The line above each table of photons in the text: how to trace them again, or
    /// why photonscope cannot.
    pub photon_table_note: String,
    /// The steps of the sample, in order.
    pub events: Vec<Step>,
    /// At each diffuse hit of the sample whose indirect light final gathering answers,
    /// the global map's own estimate there (what `--final-gather 0` reads), beside
    /// final gathering's, with the reason they differ. The pixel does not use it.
    pub jensen_gathers: Vec<super::jensen::JensenGather>,
    /// The cache records made at this pixel's diffuse points.
    pub cache_records_made: Vec<RecordMade>,
    /// For each cache lookup of the sample, the record with the largest weight, made
    /// again with its gather (unless it is one of `cache_records_made`).
    pub cache_records_used: Vec<RecordMade>,
    /// SPPM: this pixel over the iterations (absent under other methods).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sppm: Option<SppmPixelView>,
    /// Another program's photon map read in place of photonscope's (`--photon-map`):
    /// its provenance and what it replaces; absent for photonscope's own maps.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub photon_map: Option<crate::origin::OtherMap>,
    /// The closing sentences: the pixel's radiance, its 8-bit value and any notes.
    pub summary: Vec<String>,
}

impl<'de> Deserialize<'de> for Step {
    /// Its own fields and its flattened data, each refusing a field it does not know
    /// (`crate::flat`).
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        /// The fields beside the flattened data.
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Own {
            indent: usize,
            text: Vec<String>,
        }
        let (Own { indent, text }, data): (Own, EventView) =
            crate::flat::read_flat(d, &["indent", "text"])?;
        Ok(Step { data, indent, text })
    }
}

/// Reads `radiance` back. Each channel is an f32 widened to f64 and printed in full; a
/// JSON parser may read such a long decimal one f64 ulp off, so each is rounded to the
/// nearest f32 (the value that was widened: one ulp of f64 cannot cross to another f32)
/// and widened again, giving back the very bits.
fn widened_f32<'de, D: serde::Deserializer<'de>>(d: D) -> Result<[f64; 3], D::Error> {
    Ok(<[f64; 3]>::deserialize(d)?.map(|c| c as f32 as f64))
}
