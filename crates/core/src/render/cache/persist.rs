//! The irradiance cache as bytes and back (the run cache keeps it so: no record is
//! placed again). The grid is kept as it was filled, so a lookup reads the records in
//! the order the fresh cache does.

use super::grid::Grid;
use super::{CacheRecord, CacheStats, IrradianceCache, Strata};
use crate::persist::{Persist, Reader, Writer};
use glam::Vec3;

impl Persist for IrradianceCache {
    fn put(&self, w: &mut Writer) {
        let IrradianceCache {
            records,
            error,
            strata,
            stats,
            grid,
        } = self;
        records.put(w);
        error.put(w);
        strata.put(w);
        stats.put(w);
        grid.put(w);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        Some(IrradianceCache {
            records: Vec::take(r)?,
            error: f32::take(r)?,
            strata: Strata::take(r)?,
            stats: CacheStats::take(r)?,
            grid: Grid::take(r)?,
        })
    }
}

impl Persist for CacheRecord {
    fn put(&self, w: &mut Writer) {
        let CacheRecord {
            p,
            n,
            ng,
            e,
            r,
            harmonic_distance,
            grad_r,
            grad_t,
            pixel,
            point,
            pass,
            rounds,
        } = self;
        [*p, *n, *ng, *e].put(w);
        r.put(w);
        harmonic_distance.put(w);
        grad_r.put(w);
        grad_t.put(w);
        [*pixel, *point, *pass, *rounds].put(w);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        let [p, n, ng, e] = <[Vec3; 4]>::take(r)?;
        let radius = f32::take(r)?;
        let harmonic_distance = f32::take(r)?;
        let grad_r = <[Vec3; 3]>::take(r)?;
        let grad_t = <[Vec3; 3]>::take(r)?;
        let [pixel, point, pass, rounds] = <[u32; 4]>::take(r)?;
        Some(CacheRecord {
            p,
            n,
            ng,
            e,
            r: radius,
            harmonic_distance,
            grad_r,
            grad_t,
            pixel,
            point,
            pass,
            rounds,
        })
    }
}

impl Persist for Strata {
    fn put(&self, w: &mut Writer) {
        [self.m, self.n].put(w);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        let [m, n] = <[u32; 2]>::take(r)?;
        Some(Strata { m, n })
    }
}

impl Persist for CacheStats {
    fn put(&self, w: &mut Writer) {
        let CacheStats {
            pixels,
            points,
            per_pass,
            strides,
        } = self;
        pixels.put(w);
        points.put(w);
        per_pass.put(w);
        strides.put(w);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        Some(CacheStats {
            pixels: u64::take(r)?,
            points: u64::take(r)?,
            per_pass: Vec::take(r)?,
            strides: Vec::take(r)?,
        })
    }
}
