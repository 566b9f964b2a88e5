//! Making one cache record: a stratified final gather at the record's point (the same
//! gather rays as uncached final gathering: followed through mirrors and glass, reading
//! the precomputed irradiance where they end), read as irradiance, harmonic mean
//! distance and gradients, with the radius of validity clamped to the spacing limits.
//! A pilot of [`PILOT`] rays first decides how many rays each cell takes (its rounds),
//! so that records where one ray's radiance varies most (a point that sees the Cornell
//! box's open front) are not left noisier than the rest.

use super::hemisphere::{estimate, gather_cells, HemisphereEstimate, Strata};
use super::{CacheRecord, IrradianceCache};
use crate::geometry::{offset_origin, Ray};
use crate::record::{Event, Recorder};
use crate::render::{gather_ray, Context, GatherHit, Scratch};
use crate::rng::{Sampler, Stream};
use crate::sampling::Frame;
use crate::settings::CacheSettings;
use glam::Vec3;

/// The pilot gather that decides a record's rounds: 4 rings × 16 sectors.
pub const PILOT: Strata = Strata { m: 4, n: 16 };

/// Set in the pilot's stream index, which the record's own gather never uses: the
/// pilot's rays are not those of the gather, and a record of one round draws exactly
/// what it would without a pilot.
const PILOT_STREAM: u64 = 1 << 32;

/// Most rounds of a record's gather.
pub const MAX_ROUNDS: u32 = 8;

/// The relative standard error that one round of a record's gather may have, as
/// predicted from the pilot for unstratified rays (stratification does better, by a
/// factor the pilot cannot tell).
pub const ROUND_TARGET: f32 = 0.05;

/// The relative standard deviation of one ray's radiance (summed over channels):
/// sample standard deviation over mean, 0 when the mean is 0.
fn relative_sd(l: &[f32]) -> f32 {
    let k = l.len() as f32;
    let mean = l.iter().sum::<f32>() / k;
    if mean <= 0.0 || l.len() < 2 {
        return 0.0;
    }
    let var = l.iter().map(|x| (x - mean) * (x - mean)).sum::<f32>() / (k - 1.0);
    var.sqrt() / mean
}

/// Rounds of the gather for a pilot's relative standard deviation per ray `rel_sd`:
/// enough that rel_sd / √(rounds · MN) reaches [`ROUND_TARGET`], within 1 …
/// [`MAX_ROUNDS`].
pub fn rounds_for(rel_sd: f32, strata: Strata) -> u32 {
    let want = rel_sd * rel_sd / (strata.rays() as f32 * ROUND_TARGET * ROUND_TARGET);
    (want.ceil() as u32).clamp(1, MAX_ROUNDS)
}

/// Where a record is made: point, normal, and the work item that found it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Site {
    /// Point x_i.
    pub p: Vec3,
    /// Normal n_i on the viewer's side: the shading normal (Ward's weights and the
    /// gather's hemisphere use it).
    pub n: Vec3,
    /// The geometric normal on the same side (the gather rays start off it, and those
    /// that point below it bring nothing).
    pub ng: Vec3,
    /// Pixel (row-major) whose eye path found the point.
    pub pixel: u32,
    /// Which diffuse point of that eye path.
    pub point: u32,
    /// Placement pass.
    pub pass: u32,
}

/// Makes the record at `site` with a gather of `strata` rays. Its random stream is
/// (seed, cache, pixel, point), so a record is the same whichever thread makes it, and
/// [`replay_record`] can make it again for explain. A recorder hears every gather ray
/// and then the record (numbered `index`).
pub fn make_record<R: Recorder>(
    ctx: &Context,
    site: Site,
    strata: Strata,
    index: u32,
    scratch: &mut Scratch,
    rec: &mut R,
) -> CacheRecord {
    let mut s = Sampler::new(
        ctx.settings.photons.seed,
        Stream::Cache,
        site.pixel as u64,
        site.point as u64,
    );
    let frame = Frame::from_normal(site.n);
    let origin = offset_origin(site.p, site.ng);
    let smooth = site.n != site.ng;
    let ray = |dir: Vec3, s: &mut Sampler, scratch: &mut Scratch| {
        site_ray(ctx, &site, origin, smooth, dir, s, scratch)
    };
    // The pilot: a small gather of its own stream, which only decides the rounds.
    let mut pilot_s = Sampler::new(
        ctx.settings.photons.seed,
        Stream::Cache,
        site.pixel as u64,
        site.point as u64 | PILOT_STREAM,
    );
    let pilot: Vec<f32> = gather_cells(&frame, PILOT, 1, &mut pilot_s, |_, dir, s| {
        let g = ray(dir, s, scratch);
        (g.radiance, g.first_t)
    })
    .iter()
    .map(|c| c.l.element_sum())
    .collect();
    let pilot_rel_sd = relative_sd(&pilot);
    let rounds = rounds_for(pilot_rel_sd, strata);
    let cells = gather_cells(&frame, strata, rounds, &mut s, |j, dir, s| {
        let g = ray(dir, s, scratch);
        if R::ENABLED {
            rec.record(Event::FinalGatherRay {
                index: j,
                dir,
                end: g.end,
                photon: g.photon,
                surface: g.surface,
                through: g.through,
                outcome: g.outcome,
                radiance: g.radiance,
            });
        }
        (g.radiance, g.first_t)
    });
    let est = estimate(&frame, strata, &cells);
    let (r, grad_t) = validity_radius(&est, &ctx.settings.photons.cache);
    if R::ENABLED {
        rec.record(Event::CacheRecordMade {
            record: index,
            pass: site.pass,
            p: site.p,
            n: site.n,
            strata: (strata.m, strata.n),
            rounds,
            pilot_rel_sd,
            irradiance: est.e,
            harmonic_distance: est.harmonic_distance,
            r,
        });
    }
    CacheRecord {
        p: site.p,
        n: site.n,
        ng: site.ng,
        e: est.e,
        r,
        harmonic_distance: est.harmonic_distance,
        grad_r: est.grad_r,
        grad_t,
        pixel: site.pixel,
        point: site.point,
        pass: site.pass,
        rounds,
    }
}

/// The gather ray of the record at `site` along `dir`, from `origin` (the site lifted
/// off its geometric surface); `smooth` when the shading normal differs from the
/// geometric one.
fn site_ray(
    ctx: &Context,
    site: &Site,
    origin: Vec3,
    smooth: bool,
    dir: Vec3,
    s: &mut Sampler,
    scratch: &mut Scratch,
) -> GatherHit {
    if smooth && dir.dot(site.ng) <= 0.0 {
        // Drawn about the shading normal but below the geometric surface: a leak,
        // so it brings nothing (and, seeing no surface, counts as far away).
        GatherHit::below()
    } else {
        gather_ray(ctx, &Ray::new(origin, dir), Some(site.n), s, scratch)
    }
}

/// A record's radius of validity R_i from its hemisphere estimate, and its translational
/// gradient scaled to match when R_i was raised to the smallest spacing.
fn validity_radius(est: &HemisphereEstimate, c: &CacheSettings) -> (f32, [Vec3; 3]) {
    // The gradient limit (Křivánek et al., "Practical Global Illumination with
    // Irradiance Caching", 2009): R_i ≤ E_i / |∇_t E_i|, here for E summed over the
    // channels, so that a record does not reach where its gradient would carry its value
    // far from itself. The harmonic mean alone misses a change that comes from far-off
    // light: rays that leave the scene count as infinitely far.
    let e_sum = est.e.element_sum();
    let g_sum = (est.grad_t[0] + est.grad_t[1] + est.grad_t[2]).length();
    let limit = if g_sum > 0.0 {
        e_sum / g_sum
    } else {
        f32::INFINITY
    };
    let r0 = est.harmonic_distance.min(limit);
    // The radius of validity a R_i is kept within the spacing limits.
    let r = (c.error * r0).clamp(c.min_spacing, c.max_spacing) / c.error;
    // A record whose R_i was raised to the smallest spacing reaches farther than its
    // gradient is good for: scale the translational gradient by R_i (before) / R_i
    // (after), so that |∇_t E_i| R_i ≤ E_i still holds (Křivánek et al. 2009 pair the
    // clamp with this scaling). In a corner, where R_i is a fraction of a unit, the
    // unscaled gradient carried a record's value to four times itself within its reach.
    let grad_t = if r > r0 {
        est.grad_t.map(|g| g * (r0 / r))
    } else {
        est.grad_t
    };
    (r, grad_t)
}

/// Makes record `index` of `cache` again with a recorder attached (explain's view of a
/// record made for its pixel); the result equals the stored record.
pub fn replay_record<R: Recorder>(
    ctx: &Context,
    cache: &IrradianceCache,
    index: u32,
    rec: &mut R,
) -> Option<CacheRecord> {
    let r = cache.records.get(index as usize)?;
    let site = Site {
        p: r.p,
        n: r.n,
        ng: r.ng,
        pixel: r.pixel,
        point: r.point,
        pass: r.pass,
    };
    Some(make_record(
        ctx,
        site,
        cache.strata,
        index,
        &mut Scratch::default(),
        rec,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounds_follow_the_pilot() {
        let strata = Strata::for_rays(512);
        assert_eq!(rounds_for(0.0, strata), 1);
        // rel_sd / √(k MN) = target exactly at rel_sd = target √(k MN).
        let at = |k: f32| ROUND_TARGET * (k * strata.rays() as f32).sqrt();
        assert_eq!(rounds_for(at(1.0) * 0.99, strata), 1);
        assert_eq!(rounds_for(at(3.0) * 0.99, strata), 3);
        assert_eq!(rounds_for(at(3.0) * 1.01, strata), 4);
        assert_eq!(rounds_for(100.0, strata), MAX_ROUNDS);
        assert_eq!(relative_sd(&[0.0, 0.0]), 0.0);
        assert!((relative_sd(&[1.0, 3.0]) - 2f32.sqrt() / 2.0).abs() < 1e-6);
    }
}
