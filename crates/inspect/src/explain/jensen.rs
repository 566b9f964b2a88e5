//! Jensen's gather beside final gathering: at a diffuse hit whose indirect light final
//! gathering answers, the global map's own n-nearest estimate at the same point (what
//! `--final-gather 0` reads there, recorded by the core's estimate as a
//! `JensenGather` event), the two values, their ratio, and the measured share of the
//! estimate's disc that lies on the surface, which says why they differ.

use super::photon_origins;
use crate::gather::GatherView;
use crate::text::{plural, sig, Names};
use crate::values::{c3, sum3, t3, v3, Num, Num3};
use photonscope_core::photon::disc_fraction;
use photonscope_core::record::{Event, GatherRecord};
use photonscope_core::render::Context;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Points of the disc probed for its coverage (Vogel's spiral, a fixed pattern).
pub const COVERAGE_PROBES: u32 = 256;

/// Below this coverage the disc's missing part is the main reason the estimates differ.
const EDGE_COVERAGE: f64 = 0.9;

/// The global map's estimate at a point final gathering answers, beside it.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct JensenGather {
    /// Specular bounces before the hit.
    pub depth: u32,
    /// The object hit.
    pub object: u32,
    /// Its name.
    pub object_name: String,
    /// The point.
    pub point: Num3,
    /// The normal the estimate filtered photons by.
    pub normal: Num3,
    /// The global map's n-nearest search at the hit, exactly as `--final-gather 0`
    /// makes it: its photons, formula and the photons' origins.
    pub gather: GatherView,
    /// The indirect radiance the global map gives here (the search's estimate L).
    pub global_map: Num3,
    /// The indirect radiance final gathering gives here: what the pixel uses.
    pub final_gather: Num3,
    /// global_map / final_gather per channel (null where final gathering gives 0).
    pub ratio: Vec<Option<Num>>,
    /// The measured fraction of the estimate's disc (radius r, in the tangent plane)
    /// that lies on a surface the point sees along its tangent plane: where photons
    /// could land.
    pub coverage: Num,
    /// Points of the disc probed for `coverage`.
    pub coverage_probes: u32,
    /// The global map's estimate divided by `coverage`: what it would read if the
    /// missing part of the disc held photons as the rest does.
    pub per_covered_area: Num3,
    /// Why the two differ, with the numbers.
    pub reason: String,
    /// The comparison in sentences (the search's own lines are in `gather`).
    pub text: Vec<String>,
}

/// A share as a percentage.
fn percent(x: f64) -> String {
    format!("{}%", sig(100.0 * x))
}

/// The Jensen gathers among one sample's events, each paired with the hit before it and
/// the final-gathering indirect light of the `Diffuse` event after it.
pub fn jensen_gathers(ctx: &Context, events: &[Event], names: &Names) -> Vec<JensenGather> {
    let mut out = Vec::new();
    let mut hit = (0u32, 0u32);
    let mut pending: Option<&GatherRecord> = None;
    for e in events {
        match e {
            Event::Hit { depth, object, .. } => {
                hit = (*depth, *object);
                pending = None;
            }
            Event::JensenGather(g) => pending = Some(g),
            Event::Diffuse { indirect, .. } => {
                if let Some(g) = pending.take() {
                    out.push(one(ctx, g, c3(*indirect), hit, names));
                }
            }
            _ => {}
        }
    }
    out
}

/// One Jensen gather, with `final_gather` the pixel's indirect light at the same hit.
fn one(
    ctx: &Context,
    g: &GatherRecord,
    final_gather: Num3,
    (depth, object): (u32, u32),
    names: &Names,
) -> JensenGather {
    let mut gather = GatherView::of(g, names);
    photon_origins::attach(&mut gather, names, ctx.settings.photons.seed);
    let object_name = names.object(object);
    let global_map = gather.estimate;
    let ratio: Vec<Option<Num>> = (0..3)
        .map(|c| {
            let f = final_gather[c].get();
            (f > 0.0).then(|| Num::new(global_map[c].get() / f))
        })
        .collect();
    let coverage = if g.r > 0.0 {
        disc_fraction(&ctx.scene.geometry, g.p, g.n, g.r, COVERAGE_PROBES)
    } else {
        1.0
    };
    let per_covered_area = c3(g.estimate / coverage.max(1.0 / COVERAGE_PROBES as f32));
    let cov = Num::new(coverage);
    let r = gather.r;
    let ratio_text = ratio
        .iter()
        .map(|x| x.map_or("–".to_string(), |x| x.to_string()))
        .collect::<Vec<_>>()
        .join(", ");
    let reason = if gather.found == 0 {
        format!(
            "the global map holds no photon it may use within the maximum radius {r} here, so it reads 0; final gathering reads {} from the precomputed irradiance where its rays end",
            t3(&final_gather)
        )
    } else if cov.get() < EDGE_COVERAGE && sum3(&global_map) >= sum3(&final_gather) {
        // The missing part alone would make it read low; it reads high: noise wins.
        format!(
            "the disc of r = {r} lies {} on {object_name}, which alone makes the estimate read low (it divides its sum by the whole π r², where only {} can hold photons); it reads higher all the same, because {} are too few for a steady estimate: the global map's noise",
            percent(cov.get()),
            percent(cov.get()),
            plural(gather.found as u64, "photon")
        )
    } else if cov.get() < EDGE_COVERAGE {
        format!(
            "the disc of r = {r} lies {} on {object_name}: the estimate divides its sum by the whole π r², but only {} of that area can hold photons (the rest lies across an edge of the surface), so it reads low (boundary bias); divided by {} it would read {}, against final gathering's {}. Final gathering reads the precomputed irradiance where its rays end, each estimate there divided by its own disc's coverage, so the edge does not darken it",
            percent(cov.get()),
            percent(cov.get()),
            percent(cov.get()),
            t3(&per_covered_area),
            t3(&final_gather)
        )
    } else {
        format!(
            "the disc of r = {r} lies {} on {object_name}, so boundary bias is small here; the two differ by the global map's noise and blur: {} over a disc of r = {r}, where final gathering averages the precomputed irradiance over many rays one bounce away",
            percent(cov.get()),
            plural(gather.found as u64, "photon")
        )
    };
    let text = vec![
        format!(
            "Jensen's gather at the same point, hit {depth} on {object_name}: the global map read directly, what --final-gather 0 reads (this pixel uses final gathering instead):"
        ),
        format!(
            "  indirect from the global map {} · from final gathering (what the pixel uses) {} · ratio global / final ({ratio_text})",
            t3(&global_map),
            t3(&final_gather)
        ),
        format!(
            "  the estimate's disc (r = {r}, in the tangent plane) lies {} on the surface: measured at {COVERAGE_PROBES} points spread evenly over it, each seen from the centre and with the surface just below it",
            percent(cov.get())
        ),
        format!("  why they differ: {reason}"),
    ];
    JensenGather {
        depth,
        object,
        object_name,
        point: v3(g.p),
        gather,
        global_map,
        final_gather,
        ratio,
        coverage: cov,
        coverage_probes: COVERAGE_PROBES,
        per_covered_area,
        reason,
        text,
        normal: v3(g.n),
    }
}

#[cfg(test)]
mod tests {
    use super::COVERAGE_PROBES;
    use glam::Vec3;
    use photonscope_core::photon::disc_fraction;

    /// The share of a disc of radius r whose centre lies d from a straight edge, on the
    /// centre's side: 1 − (θ − sin θ)/2π with θ = 2 arccos(d/r).
    fn analytic(d: f32, r: f32) -> f32 {
        let theta = 2.0 * (d / r).clamp(-1.0, 1.0).acos();
        1.0 - (theta - theta.sin()) / (2.0 * std::f32::consts::PI)
    }

    /// The measured coverage on the Cornell box's floor: whole in the open middle, half
    /// on the edge where the floor meets the back wall, and the analytic share between.
    #[test]
    fn the_discs_coverage_is_the_share_on_the_floor() {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/cornell.json");
        let (scene, _) = photonscope_core::load::load_scene(&path).unwrap();
        let g = &scene.geometry;
        let (n, r) = (Vec3::Y, 30.0);
        // Between the two blocks and the red wall, over 100 mm from each.
        let middle = disc_fraction(g, Vec3::new(420.0, 0.0, 120.0), n, r, COVERAGE_PROBES);
        assert!(middle > 0.99, "the middle of the floor: {middle}");
        // The back wall is the plane z = 559.2; the floor ends there.
        for d in [0.01f32, 0.5 * r, 0.8 * r] {
            let x = Vec3::new(278.0, 0.0, 559.2 - d);
            let f = disc_fraction(g, x, n, r, COVERAGE_PROBES);
            let want = analytic(d, r);
            assert!(
                (f - want).abs() < 0.03,
                "d = {d}: measured {f}, analytic {want}"
            );
        }
    }
}
