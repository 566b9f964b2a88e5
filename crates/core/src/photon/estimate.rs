//! The radiance estimate (Jensen, equation 7.6): the reflected radiance at x is the sum
//! over the n nearest photons of f_r(x, ω_p, ω_o) Φ_p, divided by the area π r² of the
//! disc that holds them.
//!
//! Departure from the seed: the seed divides by 2π r². The photons within r are the
//! flux arriving on a disc of area π r², so the flux density is Σ Φ_p / (π r²); the
//! extra factor 2 halves every estimate (see docs/algorithm.md).

use super::kdtree::{
    Consider, Found, NearestHeap, NoSearchRecord, PhotonMap, Reject, SearchRecorder,
};
use super::stored::Photon;
use crate::material::{Material, Rgb};
use crate::record::{Bound, MapKind};
use crate::record::{Event, GatherRecord, GatheredPhoton, Recorder};
use crate::settings::{Estimator, Filter};
use glam::Vec3;
use std::f32::consts::PI;

/// One estimate's question: map `map` (which is the `kind` map) read at `x`, whose unit
/// normal `n` is on the viewer's side, with the gather settings `params`.
#[derive(Clone, Copy, Debug)]
pub struct Lookup<'a> {
    /// The map searched.
    pub map: &'a PhotonMap,
    /// Which map it is (for the records).
    pub kind: MapKind,
    /// The point x the estimate is made at.
    pub x: Vec3,
    /// The unit normal at x on the viewer's side: photons behind it or from surfaces
    /// facing elsewhere are refused, and the BRDF is evaluated about it.
    pub n: Vec3,
    /// n, the largest radius, the estimator and the filter.
    pub params: &'a GatherParams,
}

/// Photons whose stored surface normal makes a cosine below this with the query
/// normal come from another surface (a wall around a corner, the far side of a thin
/// panel) and are not used.
pub const NORMAL_COS_MIN: f32 = 0.9;

/// Jensen's cone-filter constant k (section 7.1.1).
pub const CONE_K: f32 = 1.1;
/// Jensen's Gaussian-filter constants α and β (section 7.1.1, after Pavicic).
pub const GAUSS_ALPHA: f32 = 0.918;
/// See [`GAUSS_ALPHA`].
pub const GAUSS_BETA: f32 = 1.953;

/// Which photons of a map an estimate may use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Use {
    /// Every photon.
    All,
    /// All but the direct and caustic photons (the jensen method's indirect term,
    /// whose direct and caustic parts are computed separately).
    IndirectOnly,
    /// All but the direct photons (the precomputed irradiance that final-gather rays
    /// read, where direct light is computed by a shadow ray).
    AllButDirect,
    /// All but the caustic photons: the jensen method's indirect term with the planted
    /// mistake of counting direct light twice (its photons and its shadow rays).
    AllButCaustic,
}

/// How to run one estimate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GatherParams {
    /// n, photons wanted.
    pub n: usize,
    /// Maximum radius.
    pub max_radius: f32,
    /// Normalisation.
    pub estimator: Estimator,
    /// Weighting by distance.
    pub filter: Filter,
    /// Which photons count.
    pub use_photons: Use,
}

impl GatherParams {
    /// Filter weight of a photon at distance `d` in a disc of radius `r`.
    #[inline]
    pub fn weight(&self, d: f32, r: f32) -> f32 {
        match self.filter {
            Filter::Box => 1.0,
            Filter::Cone => (1.0 - d / (CONE_K * r)).max(0.0),
            Filter::Gaussian => {
                let x = (1.0 - (-GAUSS_BETA * d * d / (2.0 * r * r)).exp())
                    / (1.0 - (-GAUSS_BETA).exp());
                GAUSS_ALPHA * (1.0 - x)
            }
        }
    }

    /// The factor that makes the filtered sum an estimate, 1 / (mean weight over the
    /// disc): 1 / (1 − 2/(3k)) for the cone filter (Jensen's normalisation).
    ///
    /// Departure from Jensen for the Gaussian filter: with his α = 0.918 and β = 1.953
    /// the weights average only 0.531 over the disc of radius r, so Σ f_r Φ w / (π r²)
    /// would halve a uniform photon density. photonscope divides by that average,
    /// α [1 − (1 − (2/β)(1 − e^(−β/2))) / (1 − e^(−β))], computed in closed form.
    #[inline]
    pub fn filter_norm(&self) -> f32 {
        match self.filter {
            Filter::Box => 1.0,
            Filter::Cone => 1.0 / (1.0 - 2.0 / (3.0 * CONE_K)),
            Filter::Gaussian => {
                let b = GAUSS_BETA;
                let mean = GAUSS_ALPHA
                    * (1.0 - (1.0 - (2.0 / b) * (1.0 - (-b / 2.0).exp())) / (1.0 - (-b).exp()));
                1.0 / mean
            }
        }
    }

    /// The estimator factor for a search that ended as `found`.
    #[inline]
    pub fn estimator_factor(&self, found: &Found) -> f32 {
        match (self.estimator, found.bound) {
            (Estimator::Unbiased, Bound::Count) if found.count > 1 => {
                (found.count as f32 - 1.0) / found.count as f32
            }
            _ => 1.0,
        }
    }
}

/// The test every estimate applies to a photon before using it.
#[inline(always)]
pub fn admit(ph: &Photon, n: Vec3, use_photons: Use) -> Option<Reject> {
    match use_photons {
        Use::All => {}
        Use::IndirectOnly => {
            let f = ph.flags();
            if f.direct || f.caustic {
                return Some(Reject::Excluded);
            }
        }
        Use::AllButDirect => {
            if ph.flags().direct {
                return Some(Reject::Excluded);
            }
        }
        Use::AllButCaustic => {
            if ph.flags().caustic {
                return Some(Reject::Excluded);
            }
        }
    }
    if ph.wi().dot(n) <= 0.0 {
        return Some(Reject::Behind);
    }
    if ph.normal().dot(n) < NORMAL_COS_MIN {
        return Some(Reject::Normal);
    }
    None
}

/// Reflected radiance at `q.x` (unit normal `q.n` on the viewer's side, viewer
/// direction `wo`) from the map `q.map`, for a diffuse `material`.
#[inline]
pub fn radiance_estimate<R: Recorder>(
    q: &Lookup,
    wo: Vec3,
    material: &Material,
    heap: &mut NearestHeap,
    rec: &mut R,
) -> Rgb {
    let n = q.n;
    gather(q, false, 1.0, heap, rec, |wi| material.brdf(wi, wo, n))
}

/// [`radiance_estimate`] with the BRDF given per photon by `brdf(ω_i)` instead of the
/// material's (the planted f_r = k_d (N·L) mistake of `--method seed-as-written`), and
/// the sum divided by `disc` π r² instead of π r² (`disc` = 2: the planted 2π r²). The
/// recorded estimate carries `disc`, so explain shows the area really divided by.
pub fn radiance_estimate_with<R: Recorder>(
    q: &Lookup,
    disc: f32,
    heap: &mut NearestHeap,
    rec: &mut R,
    brdf: impl Fn(Vec3) -> Rgb,
) -> Rgb {
    gather(q, false, disc, heap, rec, brdf)
}

/// Irradiance at `x` with unit normal `n`: the same estimate with f_r = 1 (used to
/// precompute the irradiance that final gathering looks up).
pub fn irradiance_estimate(
    map: &PhotonMap,
    x: Vec3,
    n: Vec3,
    params: &GatherParams,
    heap: &mut NearestHeap,
) -> Rgb {
    irradiance_estimate_excluding(map, x, n, params, false, heap)
}

/// [`irradiance_estimate`] with any photon lying exactly at `x` left out when `exclude`
/// is set: the estimate at a photon's own position, where that photon is not a
/// neighbour (Christensen's precomputation, crates/core/src/photon/irradiance.rs).
pub fn irradiance_estimate_excluding(
    map: &PhotonMap,
    x: Vec3,
    n: Vec3,
    params: &GatherParams,
    exclude: bool,
    heap: &mut NearestHeap,
) -> Rgb {
    let q = Lookup {
        map,
        kind: MapKind::Global,
        x,
        n,
        params,
    };
    gather(&q, exclude, 1.0, heap, &mut crate::record::NoRecord, |_| {
        Rgb::ONE
    })
}

/// [`irradiance_estimate_excluding`] as a photon mapper with the planted mistakes of
/// `planted` computes it: the sum divided by 2π r² for the planted 2π r², and for the
/// planted f_r = k_d (N·L) each photon weighted by π (N·ω_p), so that the radiance
/// ρ/π E read from it is the student's Σ k_d (N·ω_p) Φ_p / (π r²) (a student whose
/// radiance estimate has the mistake and who precomputes radiance with it). Without a
/// mistake it is [`irradiance_estimate_excluding`] bit for bit.
pub fn planted_irradiance_estimate(
    map: &PhotonMap,
    x: Vec3,
    n: Vec3,
    params: &GatherParams,
    exclude: bool,
    planted: crate::settings::Planted,
    heap: &mut NearestHeap,
) -> Rgb {
    if !(planted.two_pi_r2 || planted.kd_cos) {
        return irradiance_estimate_excluding(map, x, n, params, exclude, heap);
    }
    let disc = if planted.two_pi_r2 { 2.0 } else { 1.0 };
    let q = Lookup {
        map,
        kind: MapKind::Global,
        x,
        n,
        params,
    };
    gather(
        &q,
        exclude,
        disc,
        heap,
        &mut crate::record::NoRecord,
        |wi| {
            if planted.kd_cos {
                Rgb::splat(PI * wi.dot(n).max(0.0))
            } else {
                Rgb::ONE
            }
        },
    )
}

/// The estimate of `q`, the sum divided by `disc` π r², each photon weighted by
/// `brdf(ω_i)`; a photon exactly at x is left out when `exclude` is set.
#[inline]
fn gather<R: Recorder>(
    q: &Lookup,
    exclude: bool,
    disc: f32,
    heap: &mut NearestHeap,
    rec: &mut R,
    brdf: impl Fn(Vec3) -> Rgb,
) -> Rgb {
    let Lookup {
        map, kind, params, ..
    } = *q;
    let mut rejected: Vec<(f32, Reject)> = Vec::new();
    // Rejections are counted for explain's table only (DETAIL), not for the dump's
    // per-pixel record, which must stay cheap.
    let mut evictions = Evictions(0);
    let found = search::<R>(q, exclude, heap, &mut rejected, &mut evictions);
    if R::COUNTS {
        rec.gather_bound(kind, found.bound);
    }
    let r2 = found.r2;
    let r = r2.sqrt();
    let factor = params.estimator_factor(&found) * params.filter_norm();
    // A disc of radius 0 (n photons exactly at x, possible only for n = 1 at a photon's
    // own position) holds no area to divide by: the estimate is then 0, never infinite.
    let scale = if found.count > 0 && r2 > 0.0 {
        factor / (disc * PI * r2)
    } else {
        0.0
    };
    let mut sum = Rgb::ZERO;
    let mut photons = Vec::new();
    for nb in heap.as_slice() {
        let ph = map.get(nb.index);
        let wi = ph.wi();
        let f = brdf(wi);
        let d = nb.d2.sqrt();
        let w = params.weight(d, r);
        let term = f * ph.power() * w;
        sum += term;
        if R::DETAIL {
            photons.push(GatheredPhoton {
                index: nb.index,
                dist: d,
                wi,
                power: ph.power(),
                brdf: f,
                weight: w,
                contribution: term * scale,
            });
        }
    }
    let estimate = sum * scale;
    if R::ENABLED {
        let at = GatherSite { q: *q, disc };
        let record =
            gather_record::<R>(&at, &found, sum, estimate, photons, &rejected, evictions.0);
        rec.record(Event::Gather(Box::new(record)));
    }
    estimate
}

/// Where one estimate was made (the map, the point and its normal, the parameters),
/// and the factor of π r² it divided by.
struct GatherSite<'a> {
    q: Lookup<'a>,
    disc: f32,
}

/// The recorded story of one estimate: its counts (refused photons inside r by reason,
/// admissible photons beyond r when the recorder asks for detail), its photons by
/// contribution, largest first, and the result.
fn gather_record<R: Recorder>(
    at: &GatherSite,
    found: &Found,
    sum: Rgb,
    estimate: Rgb,
    mut photons: Vec<GatheredPhoton>,
    rejected: &[(f32, Reject)],
    evicted: u32,
) -> GatherRecord {
    let Lookup {
        map,
        kind,
        x,
        n,
        params,
    } = at.q;
    let r2 = found.r2;
    let count = |w: Reject| {
        rejected
            .iter()
            .filter(|(d2, why)| *why == w && *d2 < r2)
            .count() as u32
    };
    let beyond_r = if R::DETAIL {
        count_beyond_r(map, x, params, n, found.count)
    } else {
        0
    };
    photons.sort_by(|a, b| {
        b.contribution
            .element_sum()
            .total_cmp(&a.contribution.element_sum())
            .then(a.index.cmp(&b.index))
    });
    GatherRecord {
        map: kind,
        p: x,
        n,
        map_photons: map.len(),
        n_wanted: params.n,
        max_radius: params.max_radius,
        r: r2.sqrt(),
        disc: at.disc,
        found: found.count,
        bound: found.bound,
        estimator_factor: params.estimator_factor(found),
        filter_norm: params.filter_norm(),
        rejected_behind: count(Reject::Behind),
        rejected_normal: count(Reject::Normal),
        rejected_excluded: count(Reject::Excluded),
        evicted,
        beyond_r,
        sum,
        estimate,
        photons,
    }
}

/// The n-nearest search of one estimate. When the recorder asks for detail it also
/// keeps each refused photon's squared distance and reason, and counts the evictions.
#[inline(always)]
fn search<R: Recorder>(
    q: &Lookup,
    exclude: bool,
    heap: &mut NearestHeap,
    rejected: &mut Vec<(f32, Reject)>,
    evictions: &mut Evictions,
) -> Found {
    let Lookup {
        map, x, n, params, ..
    } = *q;
    let max_r2 = params.max_radius * params.max_radius;
    // The excluded photon is the one at exactly the query point (a photon's own
    // precomputed irradiance does not count the photon itself).
    let why = |ph: &Photon| {
        if exclude && ph.position() == x {
            Some(Reject::Excluded)
        } else {
            admit(ph, n, params.use_photons)
        }
    };
    if R::DETAIL {
        map.locate(
            x,
            params.n,
            max_r2,
            |ph| {
                let w = why(ph);
                if let Some(w) = w {
                    rejected.push((ph.position().distance_squared(x), w));
                }
                w
            },
            heap,
            evictions,
        )
    } else {
        map.locate(x, params.n, max_r2, why, heap, &mut NoSearchRecord)
    }
}

/// Counts the photons that the renderer's search took into its heap and then pushed
/// out for nearer ones (the search is the renderer's own: this recorder does not ask
/// for the book's order).
struct Evictions(u32);

impl SearchRecorder for Evictions {
    const ENABLED: bool = true;
    fn consider(&mut self, _node: u32, _d2: f32, outcome: Consider, _r2: f32) {
        if matches!(outcome, Consider::Evicting(_)) {
            self.0 += 1;
        }
    }
}

/// The admitted photons within the maximum radius beyond the final n: those that lie
/// between r and the maximum radius (whether or not the search ever held them).
fn count_beyond_r(map: &PhotonMap, x: Vec3, params: &GatherParams, n: Vec3, kept: usize) -> u32 {
    let max_r2 = params.max_radius * params.max_radius;
    let mut heap = NearestHeap::new();
    let all = map.locate(
        x,
        map.len().max(1),
        max_r2,
        |ph| admit(ph, n, params.use_photons),
        &mut heap,
        &mut NoSearchRecord,
    );
    all.count.saturating_sub(kept) as u32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filters_integrate_to_one_over_the_disc() {
        // ∫ w(d) 2π d dd over the disc / (π r²) times the normalisation must be 1.
        for filter in [Filter::Box, Filter::Cone, Filter::Gaussian] {
            let p = GatherParams {
                n: 10,
                max_radius: 1.0,
                estimator: Estimator::Jensen,
                filter,
                use_photons: Use::All,
            };
            let steps = 100_000;
            let mut acc = 0.0f64;
            for i in 0..steps {
                let d = (i as f32 + 0.5) / steps as f32;
                acc += (p.weight(d, 1.0) * 2.0 * PI * d) as f64 / steps as f64;
            }
            let norm = acc / PI as f64 * p.filter_norm() as f64;
            assert!((norm - 1.0).abs() < 1e-3, "{filter:?}: {norm}");
        }
    }
}
