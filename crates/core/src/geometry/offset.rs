//! Robust ray origins that do not re-hit the surface they leave.
//!
//! Instead of a global epsilon in scene units, which is too small for a scene in
//! millimetres and too large for one in metres, the origin is pushed off the surface
//! along the normal by a fixed number of float ULPs of its own coordinates
//! (Wächter & Binder, "A Fast and Robust Method for Avoiding Self-Intersection",
//! Ray Tracing Gems, 2019). Near the world origin, where ULPs are tiny, a small
//! fixed offset is used instead.

use glam::Vec3;

const ORIGIN: f32 = 1.0 / 32.0;
const FLOAT_SCALE: f32 = 1.0 / 65536.0;
const INT_SCALE: f32 = 256.0;

/// `p` moved off its surface along `n`, the unit normal on the side the new ray leaves.
#[inline]
pub fn offset_origin(p: Vec3, n: Vec3) -> Vec3 {
    let one = |p: f32, n: f32| -> f32 {
        if p.abs() < ORIGIN {
            p + FLOAT_SCALE * n
        } else {
            let of = (INT_SCALE * n) as i32;
            let bits = p.to_bits() as i32;
            let moved = if p < 0.0 { bits - of } else { bits + of };
            f32::from_bits(moved as u32)
        }
    };
    Vec3::new(one(p.x, n.x), one(p.y, n.y), one(p.z, n.z))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offset_moves_to_the_normal_side() {
        for p in [Vec3::new(552.8, 0.0, 300.0), Vec3::new(-3.0, 1e-3, 2e4)] {
            for n in [Vec3::Y, Vec3::NEG_Y, Vec3::new(0.6, 0.8, 0.0)] {
                let q = offset_origin(p, n);
                assert!((q - p).dot(n) > 0.0, "{p} {n} -> {q}");
                assert!((q - p).length() < 1e-2 * p.length().max(1.0));
            }
        }
    }
}
