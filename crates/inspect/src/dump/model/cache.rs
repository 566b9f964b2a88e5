//! cache.json's model: the irradiance cache's settings, its placement passes and
//! every record.

use crate::values::{c3, v3, Num, Num3};
use photonscope_core::render::cache::CacheRecord;
use photonscope_core::render::IrradianceCache;
use photonscope_core::settings::Settings;
use schemars::JsonSchema;
use serde::Serialize;

/// cache.json.
#[derive(Serialize, JsonSchema, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CacheFile {
    /// The dumps' schema version (docs/dumps.md).
    pub schema_version: u32,
    /// Ward's error bound a (--cache-error).
    pub error_bound: Num,
    /// The least radius of validity a R_i (--cache-min-spacing).
    pub min_spacing: Num,
    /// The greatest radius of validity (--cache-max-spacing).
    pub max_spacing: Num,
    /// The gather's strata: m rings by n sectors of the hemisphere.
    pub strata: [u32; 2],
    /// Gather rays per round (m × n).
    pub gather_rays: u32,
    /// Pixels whose eye paths were candidate record points.
    pub candidate_pixels: u64,
    /// Candidate points (several per pixel through glass).
    pub candidate_points: u64,
    /// The placement passes, coarsest first.
    pub passes: Vec<PlacementPass>,
    /// Every record, in the order they were made.
    pub records: Vec<RecordDump>,
}

/// One placement pass.
#[derive(Serialize, JsonSchema, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PlacementPass {
    /// The pixel stride of its candidates.
    pub stride: u32,
    /// Records it made.
    pub records: u32,
}

/// One cache record.
#[derive(Serialize, JsonSchema, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RecordDump {
    /// Its index.
    pub record: usize,
    /// Its position x_i.
    pub point: Num3,
    /// Its normal n_i.
    pub normal: Num3,
    /// Its irradiance E_i.
    pub irradiance: Num3,
    /// The harmonic mean distance of its gather rays before the spacing limits; null
    /// when every ray left the scene.
    pub harmonic_distance: Option<Num>,
    /// R_i, after the spacing limits.
    pub r: Num,
    /// How far it reaches: a R_i.
    pub radius_of_validity: Num,
    /// The pixel (x, y) whose eye path found its point.
    pub pixel: [u32; 2],
    /// Which diffuse point of that pixel's eye path.
    pub point_of_pixel: u32,
    /// Its placement pass.
    pub pass: u32,
    /// Rays per stratum of its gather.
    pub rounds: u32,
}

impl RecordDump {
    /// Record `i` of `cache`, for an image `width` pixels wide.
    pub fn of(i: usize, r: &CacheRecord, cache: &IrradianceCache, width: u32) -> Self {
        RecordDump {
            record: i,
            point: v3(r.p),
            normal: v3(r.n),
            irradiance: c3(r.e),
            // Infinite when every gather ray left the scene: null, never a non-number.
            harmonic_distance: r
                .harmonic_distance
                .is_finite()
                .then(|| Num::new(r.harmonic_distance)),
            r: Num::new(r.r),
            radius_of_validity: Num::new(cache.error * r.r),
            pixel: [r.pixel % width, r.pixel / width],
            point_of_pixel: r.point,
            pass: r.pass,
            rounds: r.rounds,
        }
    }
}

impl CacheFile {
    /// cache.json of `cache`, made under `settings`.
    pub fn of(settings: &Settings, cache: &IrradianceCache) -> Self {
        let w = settings.render.width;
        let c = &settings.photons.cache;
        CacheFile {
            schema_version: crate::SCHEMA_VERSION,
            error_bound: Num::new(c.error),
            min_spacing: Num::new(c.min_spacing),
            max_spacing: Num::new(c.max_spacing),
            strata: [cache.strata.m, cache.strata.n],
            gather_rays: cache.strata.rays(),
            candidate_pixels: cache.stats.pixels,
            candidate_points: cache.stats.points,
            passes: cache
                .stats
                .strides
                .iter()
                .zip(&cache.stats.per_pass)
                .map(|(&stride, &records)| PlacementPass { stride, records })
                .collect(),
            records: cache
                .records
                .iter()
                .enumerate()
                .map(|(i, r)| RecordDump::of(i, r, cache, w))
                .collect(),
        }
    }
}
