//! The irradiance cache of final gathering (Ward, Rubinstein and Clear 1988, "A Ray
//! Tracing Solution for Diffuse Interreflection"; Jensen, section 9.3.3): the indirect
//! irradiance is computed by a final gather only at some points, the *records*, and
//! interpolated between them everywhere else, with the rotational and translational
//! gradients of Ward and Heckbert (1992).
//!
//! A record i at x_i with normal n_i, irradiance E_i and harmonic mean distance R_i may
//! be used at a point x with normal n while Ward's error estimate
//!
//! ```text
//! ε_i(x, n) = |x − x_i| / R_i + √(1 − n · n_i)
//! ```
//!
//! is below the error bound a; its value there is E_i + (n_i × n) · ∇_r E_i +
//! (x − x_i) · ∇_t E_i, and the records in reach are averaged with weights
//! w_i = 1/ε_i − 1/a. The distance at which ε reaches a on a flat surface, a R_i, is the
//! record's *radius of validity*; the spacing limits clamp it.
//!
//! Departure from Ward: his weight is 1/ε_i itself, which jumps from 1/a to 0 where a
//! record's reach ends and leaves a visible seam there; 1/ε − 1/a falls to 0 at the
//! edge, as does the weight of Tabellion and Lamorlette (2004), so the interpolation
//! is continuous.
//!
//! Records are placed before the eye pass, where the cache asks for them, in passes
//! whose order does not depend on threads (see `build`). The caustic map and the
//! direct light are still computed at every pixel: only the indirect diffuse
//! irradiance is cached.

mod build;
mod grid;
mod hemisphere;
mod persist;
mod record;

pub use build::build_cache;
pub use hemisphere::Strata;
pub use record::{replay_record, MAX_ROUNDS, PILOT, ROUND_TARGET};

use crate::material::Rgb;
use crate::record::{CacheWeight, Event, Recorder};
use glam::Vec3;
use grid::Grid;

/// A record is not used at points more than this fraction of R_i *behind* its tangent
/// plane (Ward's test for records "in front of" x, which may be hidden from it).
pub const IN_FRONT_TOLERANCE: f32 = 0.01;

/// One irradiance record.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CacheRecord {
    /// Position x_i.
    pub p: Vec3,
    /// Normal n_i, on the side the gather looked into: the shading normal, which
    /// Ward's weights compare with the shading normal at the lookup.
    pub n: Vec3,
    /// The geometric normal on the same side (where the record's gather rays start).
    pub ng: Vec3,
    /// Irradiance E_i.
    pub e: Rgb,
    /// R_i: the harmonic mean distance after the spacing limits (radius of validity a R_i).
    pub r: f32,
    /// The harmonic mean distance before the limits.
    pub harmonic_distance: f32,
    /// Rotational gradient per channel.
    pub grad_r: [Vec3; 3],
    /// Translational gradient per channel.
    pub grad_t: [Vec3; 3],
    /// Pixel (row-major index) whose eye path found the point.
    pub pixel: u32,
    /// Which diffuse point of that pixel's eye path (several through glass).
    pub point: u32,
    /// Placement pass (0 is the coarsest).
    pub pass: u32,
    /// Rays per cell of its gather (the rounds its pilot chose).
    pub rounds: u32,
}

impl CacheRecord {
    /// Ward's error ε at `x` with normal `n`, or `None` where the record may not be used
    /// (ε ≥ `a`, or `x` lies behind the record's tangent plane).
    #[inline]
    pub fn error_at(&self, x: Vec3, n: Vec3, a: f32) -> Option<f32> {
        let d = x - self.p;
        let dist_term = d.length() / self.r;
        if dist_term >= a {
            return None;
        }
        let eps = dist_term + (1.0 - n.dot(self.n)).max(0.0).sqrt();
        if eps >= a {
            return None;
        }
        if d.dot(n + self.n) * 0.5 < -IN_FRONT_TOLERANCE * self.r {
            return None;
        }
        Some(eps)
    }

    /// The record's irradiance carried to `x` with normal `n` by its gradients.
    #[inline]
    pub fn extrapolate(&self, x: Vec3, n: Vec3) -> Rgb {
        let (rot, trans) = self.gradient_terms(x, n);
        self.e + (rot + trans)
    }

    /// The two gradient terms at `x` with normal `n`: the rotational
    /// (n_i × n) · ∇_r E_i and the translational (x − x_i) · ∇_t E_i, per channel.
    #[inline]
    pub fn gradient_terms(&self, x: Vec3, n: Vec3) -> (Rgb, Rgb) {
        let rot = self.n.cross(n);
        let d = x - self.p;
        let r = |c: usize| rot.dot(self.grad_r[c]);
        let t = |c: usize| d.dot(self.grad_t[c]);
        (Rgb::new(r(0), r(1), r(2)), Rgb::new(t(0), t(1), t(2)))
    }
}

/// Counts kept while placing records.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CacheStats {
    /// Pixels whose eye paths were searched for diffuse points.
    pub pixels: u64,
    /// Diffuse points found (candidates).
    pub points: u64,
    /// Records made in each pass.
    pub per_pass: Vec<u32>,
    /// Stride (in pixels) of each pass.
    pub strides: Vec<u32>,
}

/// The records and the grid that finds them.
#[derive(Clone, Debug)]
pub struct IrradianceCache {
    /// Records in the order they were made.
    pub records: Vec<CacheRecord>,
    /// Error bound a.
    pub error: f32,
    /// Strata of each record's gather.
    pub strata: Strata,
    /// Placement counts.
    pub stats: CacheStats,
    grid: Grid,
}

impl IrradianceCache {
    /// An empty cache whose grid covers `min`..`max` with cells of side `cell`.
    pub fn new(error: f32, strata: Strata, min: Vec3, max: Vec3, cell: f32) -> Self {
        IrradianceCache {
            records: Vec::new(),
            error,
            strata,
            stats: CacheStats::default(),
            grid: Grid::new(min, max, cell),
        }
    }

    /// Adds a record.
    pub fn push(&mut self, r: CacheRecord) {
        let id = self.records.len() as u32;
        self.grid.insert(id, r.p, self.error * r.r);
        self.records.push(r);
    }

    /// Whether some record may be used at `x` with normal `n`.
    pub fn covers(&self, x: Vec3, n: Vec3) -> bool {
        self.grid.at(x).iter().any(|&i| {
            self.records[i as usize]
                .error_at(x, n, self.error)
                .is_some()
        })
    }

    /// The interpolated irradiance at `x` with normal `n`, or `None` if no record is in
    /// reach. A recorder hears which records were used and their weights.
    pub fn interpolate<R: Recorder>(&self, x: Vec3, n: Vec3, rec: &mut R) -> Option<Rgb> {
        let a = self.error;
        let mut sum = Rgb::ZERO;
        let mut wsum = 0.0f32;
        let mut used = Vec::new();
        for &i in self.grid.at(x) {
            let r = &self.records[i as usize];
            let Some(eps) = r.error_at(x, n, a) else {
                continue;
            };
            // ε → 0 at the record itself; 1e-4 caps the weight without changing which
            // record dominates.
            let w = 1.0 / eps.max(1e-4) - 1.0 / a;
            let (rot, trans) = r.gradient_terms(x, n);
            let e = r.e + (rot + trans);
            sum += w * e;
            wsum += w;
            if R::ENABLED {
                used.push(CacheWeight {
                    record: i,
                    p: r.p,
                    r: r.r,
                    error: eps,
                    weight: w,
                    irradiance: e,
                    e: r.e,
                    rotational: rot,
                    translational: trans,
                });
            }
        }
        // Gradients may carry a value below zero far from a record: clamp per channel.
        let out = (wsum > 0.0).then(|| (sum / wsum).max(Rgb::ZERO));
        if R::ENABLED {
            rec.record(Event::CacheLookup {
                p: x,
                n,
                used,
                irradiance: out.unwrap_or(Rgb::ZERO),
            });
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::{EventLog, NoRecord};

    fn record(p: Vec3, e: f32, r: f32) -> CacheRecord {
        CacheRecord {
            p,
            n: Vec3::Y,
            ng: Vec3::Y,
            e: Rgb::splat(e),
            r,
            harmonic_distance: r,
            grad_r: [Vec3::ZERO; 3],
            grad_t: [Vec3::ZERO; 3],
            pixel: 0,
            point: 0,
            pass: 0,
            rounds: 1,
        }
    }

    #[test]
    fn ward_weights_reach_a_times_r_and_fall_to_zero_at_the_edge() {
        let mut c = IrradianceCache::new(
            0.2,
            Strata::for_rays(16),
            Vec3::splat(-10.0),
            Vec3::splat(10.0),
            2.0,
        );
        c.push(record(Vec3::ZERO, 1.0, 10.0));
        c.push(record(Vec3::new(1.0, 0.0, 0.0), 3.0, 10.0));
        // At x = 0.5 both records are 0.5 away: equal weights, the mean.
        let x = Vec3::new(0.5, 0.0, 0.0);
        let e = c.interpolate(x, Vec3::Y, &mut NoRecord).unwrap();
        assert!((e.x - 2.0).abs() < 1e-5);
        // Reach a R = 2: at 2.5 from the first only the second (1.5 away) is used.
        let mut log = EventLog::default();
        let e = c
            .interpolate(Vec3::new(2.5, 0.0, 0.0), Vec3::Y, &mut log)
            .unwrap();
        assert!((e.x - 3.0).abs() < 1e-5);
        let Event::CacheLookup { used, .. } = &log.events[0] else {
            panic!()
        };
        assert_eq!(used.len(), 1);
        assert_eq!(used[0].record, 1);
        assert!((used[0].weight - (1.0 / 0.15 - 1.0 / 0.2)).abs() < 1e-3);
        // Beyond both, and across a crease (normals 90° apart: ε ≥ 1 > a), nothing.
        assert!(c
            .interpolate(Vec3::new(5.0, 0.0, 0.0), Vec3::Y, &mut NoRecord)
            .is_none());
        assert!(!c.covers(Vec3::ZERO, Vec3::X));
        // Behind the record's tangent plane: not used.
        assert!(!c.covers(Vec3::new(0.0, -0.5, 0.0), Vec3::Y));
    }

    #[test]
    fn gradients_carry_the_value() {
        let mut r = record(Vec3::ZERO, 1.0, 10.0);
        r.grad_t = [Vec3::X * 0.5; 3];
        r.grad_r = [Vec3::Z; 3];
        // Moving 1 along x adds 0.5; tilting n from y towards x by δ: n_i × n = y × (δ, 1, 0) = −δ z.
        let e = r.extrapolate(Vec3::X, Vec3::Y);
        assert!((e.x - 1.5).abs() < 1e-6);
        let n = Vec3::new(0.1, 1.0, 0.0).normalize();
        let e = r.extrapolate(Vec3::ZERO, n);
        assert!((e.x - (1.0 - n.x)).abs() < 1e-6);
    }
}
