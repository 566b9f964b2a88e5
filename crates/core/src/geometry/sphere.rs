//! Spheres, hit from outside and from inside.

use super::{Aabb, Ray};
use glam::Vec3;

/// A sphere with centre `c` and radius `r`.
#[derive(Clone, Copy, Debug)]
pub struct Sphere {
    /// Centre.
    pub c: Vec3,
    /// Radius.
    pub r: f32,
}

impl Sphere {
    /// Bounding box.
    pub fn bounds(&self) -> Aabb {
        Aabb::new(self.c - Vec3::splat(self.r), self.c + Vec3::splat(self.r))
    }

    /// The nearest intersection with `t` in (0, `t_max`): distance, outward normal and
    /// point (projected back onto the sphere).
    ///
    /// The discriminant is computed as r² − |f − (f·d) d|², which loses far less
    /// precision than b² − c for distant spheres (Haines et al., "Precision Improvements
    /// for Ray/Sphere Intersection", Ray Tracing Gems, 2019). `d` must be unit length.
    #[inline]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<(f32, Vec3, Vec3)> {
        let f = ray.o - self.c;
        let b = -f.dot(ray.d);
        let l = f + ray.d * b;
        let disc = self.r * self.r - l.dot(l);
        if disc < 0.0 {
            return None;
        }
        let c = f.dot(f) - self.r * self.r;
        let q = b + b.signum() * disc.sqrt();
        let (t0, t1) = if q == 0.0 {
            (0.0, 0.0)
        } else {
            let (a, z) = (c / q, q);
            (a.min(z), a.max(z))
        };
        let t = if t0 > 0.0 {
            t0
        } else if t1 > 0.0 {
            t1
        } else {
            return None;
        };
        if t >= t_max {
            return None;
        }
        let n = (ray.at(t) - self.c) / self.r;
        let n = n.normalize();
        Some((t, n, self.c + n * self.r))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hits_from_outside_and_inside() {
        let s = Sphere {
            c: Vec3::new(0.0, 0.0, 10.0),
            r: 2.0,
        };
        let (t, n, _) = s.intersect(&Ray::new(Vec3::ZERO, Vec3::Z), 100.0).unwrap();
        assert!((t - 8.0).abs() < 1e-5 && (n - Vec3::NEG_Z).length() < 1e-5);
        let (t, n, _) = s
            .intersect(&Ray::new(Vec3::new(0.0, 0.0, 10.0), Vec3::X), 100.0)
            .unwrap();
        assert!((t - 2.0).abs() < 1e-5 && (n - Vec3::X).length() < 1e-5);
        assert!(s
            .intersect(&Ray::new(Vec3::ZERO, Vec3::NEG_Z), 100.0)
            .is_none());
        assert!(s.intersect(&Ray::new(Vec3::ZERO, Vec3::Z), 5.0).is_none());
    }
}
