//! The irradiance-cache records made at a pixel's diffuse points, with their gathers,
//! as the model holds them.

use super::model::RecordMade;
use super::percent;
use super::steps::gather_ray;
use crate::inspect::text::sig;
use crate::inspect::values::{c3, t3, v3, Num};
use crate::record::Event;
use crate::render::cache::{MAX_ROUNDS, PILOT, ROUND_TARGET};

/// The record whose making `events` recorded (its gather rays, then the record), with
/// its sentences; `a` is the cache's error bound.
pub fn record_made(events: &[Event], a: f32) -> Option<RecordMade> {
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
    let rays: Vec<_> = events.iter().filter_map(gather_ray).collect();
    let reached = rays.iter().filter(|r| r.reached_diffuse).count();
    let (point, normal, e, ri) = (v3(*p), v3(*n), c3(*irradiance), Num::new(*r));
    let hd = harmonic_distance
        .is_finite()
        .then(|| Num::new(*harmonic_distance));
    let text = vec![
        format!(
            "irradiance-cache record {record} was made at this pixel's diffuse point {} (normal {}) in placement pass {pass}:",
            t3(&point),
            t3(&normal)
        ),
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
            "  {} gather rays ({} θ rings × {} φ sectors, {} cosine-distributed ray{} per cell), {reached} reached a diffuse surface",
            rays.len(),
            strata.0,
            strata.1,
            rounds,
            if *rounds == 1 { "" } else { "s" }
        ),
    ];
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
        text,
        result,
    })
}
