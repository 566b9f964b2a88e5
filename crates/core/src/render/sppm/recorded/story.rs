//! A pixel's story from the recorded passes: [`super::super::watch_pixel`]'s numbers,
//! bit for bit, reading only the photons near each iteration's visible point.
//!
//! Why the numbers are the same: a pixel's gather in iteration i depends on its
//! visible point (traced again here, from the same stream), its radius R_i (from the
//! previous iterations' statistics, updated in the same order), its remembered whole
//! disc, and the set of that iteration's photons with d² < R_i² — which the file's
//! buckets give exactly (every photon closer than R_i lies in a cell of the box
//! [p − R_i, p + R_i]). `gather` sums its photons in the order of their indices in the
//! iteration's list, and the photons read are handed to it in that order, so Φ_i is
//! the same sum in the same order.

use super::read::PassFile;
use crate::error::{Error, Result};
use crate::material::Rgb;
use crate::photon::TracedPhoton;
use crate::record::NoRecord;
use crate::render::sppm::{
    gather, trace_visible, watch_pixel, IterationGather, PixelStep, SppmPixel, VisiblePoint,
    WholeDisc,
};
use crate::scene::Scene;
use crate::settings::Settings;
use rayon::prelude::*;

/// Pixel (`x`, `y`)'s statistics over every iteration, from the passes in `file`.
///
/// It stops with [`Error::Interrupted`] at Ctrl-C (checked at every iteration), with
/// the budget's message when the photons read for one iteration would not fit in
/// `budget` (they are a few hundred; a pixel whose disc covers the scene reads them
/// all), and with the file's message when a bucket read is damaged.
pub fn recorded_story(
    scene: &Scene,
    settings: &Settings,
    x: u32,
    y: u32,
    file: &PassFile,
    budget: Option<crate::budget::Budget>,
) -> Result<Vec<PixelStep>> {
    let alpha = settings.sppm.alpha as f64;
    let iterations = settings.sppm.iterations;
    if file.iterations != iterations {
        return Err(Error::input(format!(
            "{}: an SPPM pass record of {} iterations, not {iterations}",
            crate::input::shown_path(file.path()),
            file.iterations
        )));
    }
    // The eye paths do not depend on the statistics: traced at once, in order.
    let eye: Vec<(Rgb, Option<VisiblePoint>)> = (0..iterations)
        .into_par_iter()
        .map(|i| {
            if crate::interrupt::requested() {
                return (Rgb::ZERO, None);
            }
            trace_visible(scene, settings, x, y, i, &mut NoRecord)
        })
        .collect();
    let mut px = SppmPixel::new(file.r0);
    let mut whole = WholeDisc::default();
    let mut steps = Vec::with_capacity(iterations as usize);
    let step_bytes = std::mem::size_of::<PixelStep>() as u64;
    let mut near: Vec<TracedPhoton> = Vec::new();
    for (i, (l, vp)) in (0..iterations).zip(eye) {
        crate::interrupt::check()?;
        let r = px.r;
        let g = match &vp {
            Some(vp) => {
                let found = file.near(i, vp.p, r)?;
                if let Some(b) = budget {
                    let held = (steps.len() as u64 + 1) * step_bytes;
                    let bytes = found.len() as u64 * std::mem::size_of::<TracedPhoton>() as u64;
                    b.check(
                        &format!("pixel {x},{y}'s photons in sppm iteration {}", i + 1),
                        held + bytes,
                        "lower --photons-per-iteration",
                    )?;
                }
                near.clear();
                near.extend(found.into_iter().map(|f| f.1));
                gather(scene, vp, r, None, &near, &mut whole)
            }
            None => IterationGather::default(),
        };
        steps.push(PixelStep::after(&mut px, i, l, vp.is_some(), g, alpha));
    }
    Ok(steps)
}

/// Pixel (`x`, `y`)'s statistics over every iteration: from the passes recorded for
/// `scene` at `settings` when there are ([`super::recorded`]), else (and when the record
/// turns out damaged) computed afresh by [`watch_pixel`]. Ctrl-C stops either.
pub fn pixel_steps(
    scene: &Scene,
    settings: &Settings,
    x: u32,
    y: u32,
    budget: Option<crate::budget::Budget>,
) -> Result<Vec<PixelStep>> {
    if let Some(file) = super::recorded(scene, settings) {
        match recorded_story(scene, settings, x, y, &file, budget) {
            Ok(steps) => return Ok(steps),
            Err(Error::Interrupted) => return Err(Error::Interrupted),
            // A damaged record is not used again; the story is computed afresh.
            Err(_) => super::registry::forget(scene, settings),
        }
    }
    watch_pixel(scene, settings, x, y, budget)
}
