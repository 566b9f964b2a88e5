//! cache.json and cache.png: the irradiance cache's records, where the placement passes
//! put them and how far each one reaches (its radius of validity a R_i).

use super::model::CacheFile;
use super::{Run, View};
use crate::ortho::SCENE_UNIT;
use crate::text::ordinal;
use crate::OrInput;
use photonscope_core::error::Result;
use photonscope_core::render::IrradianceCache;
use photonscope_core::sampling::Frame;
use photonscope_figure::ticks::label;
use photonscope_figure::{ColourBar, Figure, FigureDescription, Mark, MarkKind, Palette, WHITE};

/// Points on the drawn circle of a record's radius of validity.
const CIRCLE_POINTS: usize = 32;

/// cache.json: the cache's settings, its placement passes and every record.
pub fn json(run: &Run, cache: &IrradianceCache) -> String {
    crate::values::to_text(&CacheFile::of(run.settings, cache))
}

/// Circles of validity drawn, at most: every k-th record's, so that the radii can be
/// read (every circle of a few thousand records is a tangle).
const CIRCLES: usize = 40;

/// cache.png: a mark per record over the dimmed render, coloured by its radius of
/// validity a R_i, and the circle of a R_i in its tangent plane, seen from the camera,
/// for every k-th record (at most [`CIRCLES`]).
pub fn figure(run: &Run, view: &View, cache: &IrradianceCache) -> Result<Figure> {
    let ring = WHITE;
    let mut c = view.canvas()?;
    let scale = view.scale() as f32;
    let (w, h) = (c.width() as i32, c.height() as i32);
    let reach = |r: &photonscope_core::render::cache::CacheRecord| (cache.error * r.r) as f64;
    let (lo, hi) = cache
        .records
        .iter()
        .map(reach)
        .fold((f64::INFINITY, 0.0f64), |(a, b), x| (a.min(x), b.max(x)));
    let bar = ColourBar::new(
        "radius of validity a R_i",
        SCENE_UNIT,
        Palette::Viridis,
        lo.min(hi),
        hi,
    );
    let every = cache.records.len().div_ceil(CIRCLES).max(1);
    let drawn = cache.records.len().div_ceil(every);
    c.raster("cache records", (0, 0, w, h), |c| {
        for r in &cache.records {
            if let Some((x, y, _)) = view.project(r.p) {
                c.dot(
                    x as i32,
                    y as i32,
                    (scale * 1.2).clamp(2.0, 3.0) as i32,
                    bar.colour(reach(r)),
                );
            }
        }
        for r in cache.records.iter().step_by(every) {
            let frame = Frame::from_normal(r.n);
            let a_r = reach(r) as f32;
            let pts: Vec<(f32, f32)> = (0..CIRCLE_POINTS)
                .filter_map(|k| {
                    let phi = k as f32 / CIRCLE_POINTS as f32 * std::f32::consts::TAU;
                    let q = r.p + (frame.s * phi.cos() + frame.t * phi.sin()) * a_r;
                    view.project(q).map(|(x, y, _)| (x, y))
                })
                .collect();
            if pts.len() == CIRCLE_POINTS {
                c.polyline(&pts, true, (0.8 * scale).clamp(1.5, 2.5), ring);
            }
        }
    });
    let s = &run.settings.photons;
    let mean_rounds = cache.records.iter().map(|r| r.rounds as f64).sum::<f64>()
        / cache.records.len().max(1) as f64;
    let mut d = FigureDescription::new(
        "cache.png",
        "gather",
        format!(
            "Irradiance-cache records of {}: {} records",
            run.scene_name(),
            cache.records.len()
        ),
        format!(
            "error bound a = {} (--cache-error) · {} gather rays per round (--final-gather), {} rounds per record on average · radius of validity a R_i clamped to [{}, {}] (--cache-min-spacing, --cache-max-spacing)",
            label(s.cache.error as f64),
            cache.strata.rays(),
            label(mean_rounds),
            label(s.cache.min_spacing as f64),
            label(s.cache.max_spacing as f64)
        ),
    )
    .entry("a record (a final gather made here), coloured by its a R_i", bar.colour(hi), Mark::Marker(MarkKind::Dot))
    .entry(format!("a R_i in its tangent plane, of every {} record ({drawn} drawn)", ordinal(every as u64)), ring, Mark::Line)
    .note("R_i is the harmonic mean distance of the record's gather rays (limited by its gradient): records crowd where surfaces are close (corners, edges) and spread over open walls. Every pixel interpolates the records whose circles reach it.");
    d.colour_bar = Some(bar);
    Figure::new(d, &c).or_input()
}
