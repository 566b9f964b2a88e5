//! gather.json's model: for every pixel, where its eye ray met a diffuse surface and
//! what each map's gather found there (radius, photon count, bound, estimate).

use crate::json::Listing;
use crate::values::{c3, v3, Num, Num3};
use photonscope_core::material::Rgb;
use photonscope_core::photon::{Bound, MapKind};
use photonscope_core::render::pixel_gather::{GatherSummary, PixelGather};
use schemars::JsonSchema;
use serde::Serialize;

/// gather.json.
#[derive(Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GatherFile<'a> {
    /// The dumps' schema version (docs/dumps.md).
    pub schema_version: u32,
    /// Pixels per row.
    pub width: u32,
    /// Rows.
    pub height: u32,
    /// The render method whose gathers these are.
    pub method: String,
    /// The sample of each pixel that is recorded (0: the first).
    pub sample: u32,
    /// How the per-pixel lists are ordered.
    pub pixel_order: String,
    /// Counts over the image.
    pub summary: PixelCounts,
    /// Whether each pixel's eye path ended on a diffuse surface.
    pub hit: Listing<'a, bool>,
    /// Where it did (0, 0, 0 where it did not).
    pub position: Listing<'a, Num3>,
    /// Whether the global map is read directly at the eye's hit (no final gathering).
    pub global_read_directly: bool,
    /// The global map's gathers.
    pub global: MapGathers<'a>,
    /// The caustic map's gathers.
    pub caustic: MapGathers<'a>,
}

/// Counts over the image.
#[derive(Serialize, JsonSchema, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PixelCounts {
    /// Pixels in the image.
    pub pixels: u64,
    /// Pixels whose eye path ended on a diffuse surface.
    pub diffuse_hits: usize,
}

/// One map's gathers: a summary, then one column per quantity, one entry per pixel.
#[derive(Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MapGathers<'a> {
    /// Over the pixels that searched this map.
    pub summary: GatherStats,
    /// Each pixel's gather radius r (0: no search).
    pub r: Listing<'a, Num>,
    /// Photons found.
    pub found: Listing<'a, usize>,
    /// The limit that ended the search.
    pub bound: Listing<'a, BoundName>,
    /// The radiance estimate.
    pub estimate: Listing<'a, Num3>,
}

/// The limit that ended a pixel's search.
#[derive(Serialize, JsonSchema, Clone, Copy, Debug, PartialEq, Eq)]
pub enum BoundName {
    /// n photons were found: r is the distance to the farthest.
    #[serde(rename = "n")]
    Count,
    /// Fewer than n lie within the maximum radius: r is the maximum radius.
    #[serde(rename = "radius")]
    Radius,
    /// The pixel did not search this map.
    #[serde(rename = "none")]
    None,
}

/// The least, greatest and mean of a quantity.
#[derive(Serialize, JsonSchema, Clone, Copy, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Stats {
    /// The least value.
    pub min: Num,
    /// The greatest value.
    pub max: Num,
    /// The mean.
    pub mean: Num,
}

/// A map's gathers over the image.
#[derive(Serialize, JsonSchema, Clone, Debug, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GatherStats {
    /// Pixels that searched this map.
    pub searched: usize,
    /// Their gather radii.
    pub r: Stats,
    /// Their photon counts.
    pub found: Stats,
    /// Searches ended by finding n photons.
    pub bound_n: usize,
    /// Searches ended by the maximum radius.
    pub bound_radius: usize,
    /// The mean radiance estimate.
    pub estimate_mean: Num3,
}

impl Stats {
    /// The statistics of `v` (all 0 when it is empty).
    pub fn of(v: impl Iterator<Item = f64> + Clone) -> Self {
        let n = v.clone().count();
        if n == 0 {
            let z = Num::new(0.0);
            return Stats {
                min: z,
                max: z,
                mean: z,
            };
        }
        let (lo, hi) = v
            .clone()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x), b.max(x))
            });
        Stats {
            min: Num::new(lo),
            max: Num::new(hi),
            mean: Num::new(v.sum::<f64>() / n as f64),
        }
    }
}

/// Each pixel's gather of `map` (`None` where the pixel did not search it).
pub fn gathers_of(
    pixels: &[Option<PixelGather>],
    map: MapKind,
) -> impl Iterator<Item = Option<GatherSummary>> + Clone + '_ {
    pixels.iter().map(move |p| {
        p.as_ref().and_then(|g| match map {
            MapKind::Global => g.global,
            MapKind::Caustic => g.caustic,
        })
    })
}

impl GatherStats {
    /// The statistics of `map`'s gathers over `pixels`.
    pub fn of(pixels: &[Option<PixelGather>], map: MapKind) -> Self {
        let searched = || gathers_of(pixels, map).flatten();
        let n = searched().count();
        let by_n = searched().filter(|s| s.bound == Bound::Count).count();
        GatherStats {
            searched: n,
            r: Stats::of(searched().map(|s| s.r as f64)),
            found: Stats::of(searched().map(|s| s.found as f64)),
            bound_n: by_n,
            bound_radius: n - by_n,
            estimate_mean: c3(if n == 0 {
                Rgb::ZERO
            } else {
                searched().map(|s| s.estimate).sum::<Rgb>() / n as f32
            }),
        }
    }
}

impl<'a> MapGathers<'a> {
    /// `map`'s columns over `pixels`, each made while it is written.
    pub fn of(pixels: &'a [Option<PixelGather>], map: MapKind) -> Self {
        let g = move || gathers_of(pixels, map);
        MapGathers {
            summary: GatherStats::of(pixels, map),
            r: Listing::new(g().map(|s| Num::new(s.map_or(0.0, |s| s.r)))),
            found: Listing::new(g().map(|s| s.map_or(0, |s| s.found))),
            bound: Listing::new(g().map(|s| match s.map(|s| s.bound) {
                Some(Bound::Count) => BoundName::Count,
                Some(Bound::Radius) => BoundName::Radius,
                None => BoundName::None,
            })),
            estimate: Listing::new(g().map(|s| c3(s.map_or(Rgb::ZERO, |s| s.estimate)))),
        }
    }
}

impl<'a> GatherFile<'a> {
    /// gather.json of `pixels` (row-major, `width` × `height`) under `method`.
    pub fn of(
        pixels: &'a [Option<PixelGather>],
        (width, height): (u32, u32),
        method: &str,
        global_read_directly: bool,
    ) -> Self {
        GatherFile {
            schema_version: crate::SCHEMA_VERSION,
            width,
            height,
            method: method.to_string(),
            sample: 0,
            pixel_order: "row-major from the top-left pixel; index = y * width + x".to_string(),
            summary: PixelCounts {
                pixels: width as u64 * height as u64,
                diffuse_hits: pixels.iter().filter(|p| p.is_some()).count(),
            },
            hit: Listing::new(pixels.iter().map(|p| p.is_some())),
            position: Listing::new(
                pixels
                    .iter()
                    .map(|p| v3(p.as_ref().map_or(glam::Vec3::ZERO, |g| g.p))),
            ),
            global_read_directly,
            global: MapGathers::of(pixels, MapKind::Global),
            caustic: MapGathers::of(pixels, MapKind::Caustic),
        }
    }
}
