//! Triangles, hit from both sides (Möller–Trumbore).

use super::{Aabb, Ray};
use glam::Vec3;

/// A triangle stored as a vertex and two edges, as Möller–Trumbore wants it.
#[derive(Clone, Copy, Debug)]
pub struct Triangle {
    /// First vertex.
    pub p0: Vec3,
    /// Edge from the first to the second vertex.
    pub e1: Vec3,
    /// Edge from the first to the third vertex.
    pub e2: Vec3,
}

impl Triangle {
    /// The triangle with vertices `a`, `b`, `c`, or `None` when it has no area.
    pub fn new(a: Vec3, b: Vec3, c: Vec3) -> Option<Self> {
        let t = Triangle {
            p0: a,
            e1: b - a,
            e2: c - a,
        };
        let n = t.e1.cross(t.e2);
        (n.length_squared() > 0.0 && n.is_finite()).then_some(t)
    }

    /// The unit normal by winding order (a→b→c counter-clockwise seen from its side).
    pub fn normal(&self) -> Vec3 {
        self.e1.cross(self.e2).normalize()
    }

    /// Barycentric coordinates (b0, b1, b2) of `p`, a point on the triangle's plane:
    /// p = b0 p0 + b1 (p0 + e1) + b2 (p0 + e2), from the normal equations of the edges
    /// (Ericson, Real-Time Collision Detection, section 3.4). Computed once per hit, for
    /// smooth triangles only, from the point the intersection rebuilt.
    pub fn barycentric(&self, p: Vec3) -> [f32; 3] {
        let d = p - self.p0;
        let (d00, d01, d11) = (
            self.e1.dot(self.e1),
            self.e1.dot(self.e2),
            self.e2.dot(self.e2),
        );
        let (d20, d21) = (d.dot(self.e1), d.dot(self.e2));
        let denom = d00 * d11 - d01 * d01;
        let b1 = (d11 * d20 - d01 * d21) / denom;
        let b2 = (d00 * d21 - d01 * d20) / denom;
        [1.0 - b1 - b2, b1, b2]
    }

    /// Bounding box.
    pub fn bounds(&self) -> Aabb {
        Aabb::new(self.p0, self.p0 + self.e1).with_point(self.p0 + self.e2)
    }

    /// The intersection with `t` in (0, `t_max`): distance, winding normal, and the
    /// point rebuilt from barycentric coordinates (more precise than o + t d).
    #[inline]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<(f32, Vec3, Vec3)> {
        let pv = ray.d.cross(self.e2);
        let det = self.e1.dot(pv);
        if det == 0.0 {
            return None;
        }
        let inv = 1.0 / det;
        let tv = ray.o - self.p0;
        let u = tv.dot(pv) * inv;
        if !(0.0..=1.0).contains(&u) {
            return None;
        }
        let qv = tv.cross(self.e1);
        let v = ray.d.dot(qv) * inv;
        if v < 0.0 || u + v > 1.0 {
            return None;
        }
        let t = self.e2.dot(qv) * inv;
        if !(t > 0.0 && t < t_max) {
            return None;
        }
        let p = self.p0 + self.e1 * u + self.e2 * v;
        Some((t, self.normal(), p))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hits_both_sides_and_misses_outside() {
        let tri = Triangle::new(Vec3::ZERO, Vec3::X, Vec3::Y).unwrap();
        let down = Ray::new(Vec3::new(0.2, 0.2, 1.0), Vec3::NEG_Z);
        let up = Ray::new(Vec3::new(0.2, 0.2, -1.0), Vec3::Z);
        assert!((tri.intersect(&down, 10.0).unwrap().0 - 1.0).abs() < 1e-6);
        assert!((tri.intersect(&up, 10.0).unwrap().0 - 1.0).abs() < 1e-6);
        let out = Ray::new(Vec3::new(0.8, 0.8, 1.0), Vec3::NEG_Z);
        assert!(tri.intersect(&out, 10.0).is_none());
        assert!(Triangle::new(Vec3::ZERO, Vec3::X, Vec3::X * 2.0).is_none());
    }

    #[test]
    fn barycentric_coordinates_rebuild_the_point() {
        let (a, b, c) = (
            Vec3::new(1.0, 2.0, 3.0),
            Vec3::new(4.0, 2.5, 3.0),
            Vec3::new(1.5, 6.0, 2.0),
        );
        let tri = Triangle::new(a, b, c).unwrap();
        for w in [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.2, 0.3, 0.5]] {
            let p = a * w[0] + b * w[1] + c * w[2];
            let got = tri.barycentric(p);
            for k in 0..3 {
                assert!((got[k] - w[k]).abs() < 1e-5, "{w:?} -> {got:?}");
            }
        }
    }
}
