//! cache.json and cache.png: the irradiance cache's records, where the placement passes
//! put them and how far each one reaches (its radius of validity a R_i).

use super::model::CacheFile;
use super::{Run, View};
use crate::error::Result;
use crate::inspect::figure::ticks::label;
use crate::inspect::figure::{okabe_ito, Figure, FigureDescription, Mark};
use crate::render::IrradianceCache;
use crate::sampling::Frame;

/// Points on the drawn circle of a record's radius of validity.
const CIRCLE_POINTS: usize = 32;

/// cache.json: the cache's settings, its placement passes and every record.
pub fn json(run: &Run, cache: &IrradianceCache) -> String {
    crate::inspect::values::to_text(&CacheFile::of(run.settings, cache))
}

/// cache.png: a dot per record over the dimmed render, and the circle of its radius of
/// validity in its tangent plane, seen from the camera.
pub fn figure(run: &Run, view: &View, cache: &IrradianceCache) -> Result<Figure> {
    let dot = okabe_ito::YELLOW;
    let ring = okabe_ito::SKY_BLUE;
    let mut c = view.canvas()?;
    let scale = view.scale() as f32;
    let (w, h) = (c.width() as i32, c.height() as i32);
    c.raster("cache records", (0, 0, w, h), |c| {
        for r in &cache.records {
            let frame = Frame::from_normal(r.n);
            let reach = cache.error * r.r;
            let pts: Vec<(f32, f32)> = (0..CIRCLE_POINTS)
                .filter_map(|k| {
                    let phi = k as f32 / CIRCLE_POINTS as f32 * std::f32::consts::TAU;
                    let q = r.p + (frame.s * phi.cos() + frame.t * phi.sin()) * reach;
                    view.project(q).map(|(x, y, _)| (x, y))
                })
                .collect();
            if pts.len() == CIRCLE_POINTS {
                c.polyline(&pts, true, (0.6 * scale).clamp(1.0, 2.0), ring);
            }
        }
        for r in &cache.records {
            if let Some((x, y, _)) = view.project(r.p) {
                c.dot(
                    x as i32,
                    y as i32,
                    (scale * 0.8).clamp(1.0, 3.0) as i32,
                    dot,
                );
            }
        }
    });
    let s = &run.settings.photons;
    let mean_rounds = cache.records.iter().map(|r| r.rounds as f64).sum::<f64>()
        / cache.records.len().max(1) as f64;
    let d = FigureDescription::new(
        "cache.png",
        "gather",
        format!(
            "Irradiance-cache records of {}: {} records",
            run.scene_name(),
            cache.records.len()
        ),
        format!(
            "error bound a = {} (--cache-error) · {} gather rays per round (--final-gather), {} rounds per record on average · radius of validity a R_i within {} … {} (--cache-min-spacing, --cache-max-spacing)",
            label(s.cache.error as f64),
            cache.strata.rays(),
            label(mean_rounds),
            label(s.cache.min_spacing as f64),
            label(s.cache.max_spacing as f64)
        ),
    )
    .entry("a record: a final gather made here", dot, Mark::Marker(crate::inspect::figure::MarkKind::Dot))
    .entry("its radius of validity a R_i, in its tangent plane", ring, Mark::Line)
    .note("R_i is the harmonic mean distance of the record's gather rays (limited by its gradient): records crowd where surfaces are close (corners, edges) and spread over open walls. Every pixel interpolates the records whose circles reach it.");
    Figure::new(d, &c)
}
