//! Axis-aligned bounding boxes.

use super::Ray;
use glam::Vec3;

/// An axis-aligned box; the empty box has `min > max`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Lower corner.
    pub min: Vec3,
    /// Upper corner.
    pub max: Vec3,
}

impl Default for Aabb {
    fn default() -> Self {
        Aabb::EMPTY
    }
}

impl Aabb {
    /// The box that contains nothing.
    pub const EMPTY: Aabb = Aabb {
        min: Vec3::splat(f32::INFINITY),
        max: Vec3::splat(f32::NEG_INFINITY),
    };

    /// The smallest box holding both corners.
    pub fn new(a: Vec3, b: Vec3) -> Self {
        Aabb {
            min: a.min(b),
            max: a.max(b),
        }
    }

    /// Whether the box holds no point.
    pub fn is_empty(&self) -> bool {
        self.min.x > self.max.x || self.min.y > self.max.y || self.min.z > self.max.z
    }

    /// The box grown to hold `p`.
    #[inline]
    pub fn with_point(self, p: Vec3) -> Self {
        Aabb {
            min: self.min.min(p),
            max: self.max.max(p),
        }
    }

    /// The union of two boxes.
    #[inline]
    pub fn union(self, o: Aabb) -> Self {
        Aabb {
            min: self.min.min(o.min),
            max: self.max.max(o.max),
        }
    }

    /// Edge lengths (zero for the empty box).
    pub fn extent(&self) -> Vec3 {
        if self.is_empty() {
            Vec3::ZERO
        } else {
            self.max - self.min
        }
    }

    /// Centre point.
    pub fn center(&self) -> Vec3 {
        (self.min + self.max) * 0.5
    }

    /// Surface area (zero for the empty box).
    pub fn area(&self) -> f32 {
        let e = self.extent();
        2.0 * (e.x * e.y + e.y * e.z + e.z * e.x)
    }

    /// Length of the diagonal.
    pub fn diagonal(&self) -> f32 {
        self.extent().length()
    }

    /// Index of the longest axis (0 = x, 1 = y, 2 = z).
    pub fn longest_axis(&self) -> usize {
        let e = self.extent();
        if e.x >= e.y && e.x >= e.z {
            0
        } else if e.y >= e.z {
            1
        } else {
            2
        }
    }

    /// Slab test: the parameter range where the ray is inside the box, if any part of it
    /// lies in (0, `t_max`). `inv_d` is the per-component reciprocal of the direction.
    #[inline]
    pub fn hit(&self, ray: &Ray, inv_d: Vec3, t_max: f32) -> Option<f32> {
        let t0 = (self.min - ray.o) * inv_d;
        let t1 = (self.max - ray.o) * inv_d;
        let near = t0.min(t1).max_element().max(0.0);
        let far = t0.max(t1).min_element().min(t_max);
        // `near <= far` is false when either is NaN (a ray in a slab's plane), which
        // only skips boxes of zero thickness seen exactly edge-on.
        (near <= far).then_some(near)
    }
}

impl crate::persist::Persist for Aabb {
    fn put(&self, w: &mut crate::persist::Writer) {
        [self.min, self.max].put(w);
    }
    fn take(r: &mut crate::persist::Reader) -> Option<Self> {
        let [min, max] = <[Vec3; 2]>::take(r)?;
        Some(Aabb { min, max })
    }
}
