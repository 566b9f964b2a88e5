//! The pinhole camera that turns pixel coordinates into eye rays.

use crate::geometry::Ray;
use glam::Vec3;

/// A pinhole camera with a vertical field of view. Pixel (0, 0) is the top-left
/// corner of the image, x grows to the right and y downwards, as in a PNG.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    /// Eye position.
    pub eye: Vec3,
    /// Unit viewing direction.
    pub forward: Vec3,
    /// Unit vector to the right of the image.
    pub right: Vec3,
    /// Unit vector to the top of the image.
    pub up: Vec3,
    /// Vertical field of view in degrees.
    pub fov_deg: f32,
}

impl Camera {
    /// The camera at `eye` looking at `look_at` with `up` roughly upwards; `None` when
    /// the view direction is zero or parallel to `up`.
    pub fn new(eye: Vec3, look_at: Vec3, up: Vec3, fov_deg: f32) -> Option<Self> {
        let forward = (look_at - eye).try_normalize()?;
        // Right-handed: looking along +z with +y up, +x is on the left of the image.
        let right = forward.cross(up).try_normalize()?;
        let up = right.cross(forward);
        Some(Camera {
            eye,
            forward,
            right,
            up,
            fov_deg,
        })
    }

    /// The eye ray through continuous image position (`x`, `y`) of a `width`×`height`
    /// image (pixel centres are at half-integers).
    pub fn ray(&self, x: f32, y: f32, width: u32, height: u32) -> Ray {
        let tan = (self.fov_deg.to_radians() * 0.5).tan();
        let aspect = width as f32 / height as f32;
        let sx = (2.0 * x / width as f32 - 1.0) * tan * aspect;
        let sy = (1.0 - 2.0 * y / height as f32) * tan;
        Ray::new(
            self.eye,
            (self.forward + self.right * sx + self.up * sy).normalize(),
        )
    }

    /// Where world point `p` lands on a `width`×`height` image, in continuous pixel
    /// coordinates, with its distance along the view direction; `None` behind the eye.
    pub fn project(&self, p: Vec3, width: u32, height: u32) -> Option<(f32, f32, f32)> {
        let v = p - self.eye;
        let z = v.dot(self.forward);
        if z <= 0.0 {
            return None;
        }
        let tan = (self.fov_deg.to_radians() * 0.5).tan();
        let aspect = width as f32 / height as f32;
        let sx = v.dot(self.right) / (z * tan * aspect);
        let sy = v.dot(self.up) / (z * tan);
        Some((
            (sx + 1.0) * 0.5 * width as f32,
            (1.0 - sy) * 0.5 * height as f32,
            z,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn project_inverts_ray() {
        let c = Camera::new(
            Vec3::new(278.0, 273.0, -800.0),
            Vec3::new(278.0, 273.0, 0.0),
            Vec3::Y,
            39.3,
        )
        .unwrap();
        let r = c.ray(100.5, 300.5, 512, 512);
        let (x, y, _) = c.project(r.at(1000.0), 512, 512).unwrap();
        assert!((x - 100.5).abs() < 1e-2 && (y - 300.5).abs() < 1e-2);
        // +x (the red wall of the Cornell box) is on the left of the image.
        let (x, _, _) = c.project(Vec3::new(550.0, 273.0, 300.0), 512, 512).unwrap();
        assert!(x < 100.0);
    }
}
