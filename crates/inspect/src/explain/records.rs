//! The irradiance-cache records made at a pixel's diffuse points, with their gathers,
//! as the model holds them.

use super::model::RecordMade;
use super::percent;
use super::steps::gather_ray;
use crate::text::sig;
use crate::values::{c3, t3, v3, Num};
use photonscope_core::record::Event;
use photonscope_core::render::cache::{MAX_ROUNDS, PILOT, ROUND_TARGET};

/// Why a record's gather is shown.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shown {
    /// It was made at this pixel's diffuse point.
    MadeHere,
    /// It has the largest weight in one of this pixel's cache lookups.
    Used,
}

/// The record whose making `events` recorded (its gather rays, then the record), with
/// its sentences; `a` is the cache's error bound, `pixel` the pixel whose eye path
/// found its point, `rays_asked` the gather rays the settings ask for (`final_gather`).
pub fn record_made(
    events: &[Event],
    a: f32,
    pixel: [u32; 2],
    rays_asked: u32,
    shown: Shown,
    names: &crate::text::Names,
) -> Option<RecordMade> {
    let Some(Event::CacheRecordMade {
        record,
        pass,
        p,
        n,
        strata,
        rounds,
        pilot_rel_sd,
        irradiance,
        harmonic_distance,
        r,
    }) = events.last()
    else {
        return None;
    };
    // The rounds of one cell are cast one after another, so the events come in the
    // order 0, MN, 2MN, …, 1, MN + 1, …: listed by index instead.
    let mut rays: Vec<_> = events.iter().filter_map(|e| gather_ray(e, names)).collect();
    rays.sort_by_key(|r| r.index);
    let outcomes = super::outcomes::outcomes(events);
    let origins = super::ray_origins::origins(events, names);
    let mn = strata.0 * strata.1;
    let (point, normal, e, ri) = (v3(*p), v3(*n), c3(*irradiance), Num::new(*r));
    let hd = harmonic_distance
        .is_finite()
        .then(|| Num::new(*harmonic_distance));
    let heading = match shown {
        Shown::MadeHere => format!(
            "irradiance-cache record {record} was made at this pixel's diffuse point {} (normal {}) in placement pass {pass}:",
            t3(&point),
            t3(&normal)
        ),
        Shown::Used => format!(
            "irradiance-cache record {record}, the largest weight of the lookup above, was made at pixel ({}, {})'s diffuse point {} (normal {}) in placement pass {pass}; made again here:",
            pixel[0],
            pixel[1],
            t3(&point),
            t3(&normal)
        ),
    };
    let mut text = vec![
        heading,
        format!(
            "  a pilot of {} rays (which only decides, and is not part of E): one ray's radiance varies by {} of its mean, so the gather takes {rounds} round{} (the fewest for {} / √(rounds · {}) ≤ {:.0}%, at most {})",
            PILOT.rays(),
            percent(*pilot_rel_sd),
            if *rounds == 1 { "" } else { "s" },
            percent(*pilot_rel_sd),
            strata.0 * strata.1,
            100.0 * ROUND_TARGET,
            MAX_ROUNDS
        ),
        format!(
            "  {} gather rays: {rays_asked} asked for (final_gather) give M = round(√({rays_asked}/π)) = {} θ rings × N = ⌊{rays_asked}/M⌋ = {} φ sectors = {mn} cells (M N ≤ {rays_asked}), {} cosine-distributed ray{} per cell",
            rays.len(),
            strata.0,
            strata.1,
            rounds,
            if *rounds == 1 { "" } else { "s" }
        ),
    ];
    text.extend(outcomes.outcomes.iter().map(|o| format!("    {}", o.text)));
    text.push(format!("    {}", outcomes.text));
    let result = format!(
        "  irradiance E = (π / {}) Σ L = {}; harmonic mean distance {}; R_i = {ri} after the spacing limits, so the record reaches a R_i = {} on a flat surface (a = {})",
        rays.len(),
        t3(&e),
        hd.map_or("∞ (every ray escaped)".to_string(), |h| h.to_string()),
        sig((*r * a) as f64),
        sig(a as f64)
    );
    Some(RecordMade {
        record: *record,
        pixel,
        pass: *pass,
        point,
        normal,
        strata: [strata.0, strata.1],
        rounds: *rounds,
        pilot_relative_sd: Num::new(*pilot_rel_sd),
        irradiance: e,
        harmonic_distance: hd,
        r: ri,
        rays,
        outcomes,
        origins,
        text,
        result,
    })
}
