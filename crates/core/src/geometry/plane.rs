//! Infinite planes.

use super::Ray;
use glam::Vec3;

/// The plane through `point` with unit normal `n`.
#[derive(Clone, Copy, Debug)]
pub struct Plane {
    /// A point on the plane.
    pub point: Vec3,
    /// Unit normal.
    pub n: Vec3,
}

impl Plane {
    /// The intersection with `t` in (0, `t_max`): distance, normal, and the point
    /// projected back onto the plane.
    #[inline]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<(f32, Vec3, Vec3)> {
        let denom = ray.d.dot(self.n);
        if denom == 0.0 {
            return None;
        }
        let t = (self.point - ray.o).dot(self.n) / denom;
        if !(t > 0.0 && t < t_max) {
            return None;
        }
        let p = ray.at(t);
        // Remove the rounding error along the normal so offsets start from the plane.
        let p = p - self.n * (p - self.point).dot(self.n);
        Some((t, self.n, p))
    }
}
