//! The error of an image against a reference, with the lights masked.
//!
//! A pixel that sees a light's surface is tens of times brighter than the rest of the
//! image, and along the light's outline its value depends on how much of the pixel the
//! light covers: jittered eye rays and a reference whose rays go elsewhere in the pixel
//! disagree there by nearly the light's whole radiance. An unmasked RMS is then a
//! measure of the light's outline, not of the method (measured on the Cornell box at
//! 256 × 256: SPPM's unmasked error after one iteration came out 0.2175 with R0 = 10 and
//! 0.2176 with R0 = 40). The errors here leave out every pixel whose centre ray sees a
//! light's surface and the pixels within [`LIGHT_MARGIN`] of one.

use super::Frame;
use crate::material::Material;
use crate::scene::Scene;

/// Pixels around a pixel that sees a light that are masked too.
pub const LIGHT_MARGIN: u32 = 2;

/// Which pixels of a `width` × `height` image of `scene` are left out of its error:
/// `true` where the pixel-centre ray meets a light's surface, or a pixel within
/// `margin` pixels (in x and in y) does. Row-major from the top-left, like a frame.
pub fn light_mask(scene: &Scene, width: u32, height: u32, margin: u32) -> Vec<bool> {
    let sees_light: Vec<bool> = (0..width * height)
        .map(|i| {
            let (x, y) = (i % width, i / width);
            let ray = scene
                .camera
                .ray(x as f32 + 0.5, y as f32 + 0.5, width, height);
            scene
                .geometry
                .intersect(&ray, f32::INFINITY)
                .is_some_and(|h| matches!(scene.material(h.tag), Material::Emitter { .. }))
        })
        .collect();
    let m = margin as i64;
    (0..width * height)
        .map(|i| {
            let (x, y) = ((i % width) as i64, (i / width) as i64);
            (-m..=m).any(|dy| {
                (-m..=m).any(|dx| {
                    let (u, v) = (x + dx, y + dy);
                    u >= 0
                        && v >= 0
                        && u < width as i64
                        && v < height as i64
                        && sees_light[(v * width as i64 + u) as usize]
                })
            })
        })
        .collect()
}

/// RMS of `a` − `b` over RMS of `b`, over every pixel and channel that `mask` does not
/// leave out (`mask` empty: every pixel). 0 when the reference is black there.
pub fn masked_relative_rms(a: &Frame, b: &Frame, mask: &[bool]) -> Option<f64> {
    let (mut d, mut s) = (0.0f64, 0.0f64);
    for (i, (x, y)) in a.pixels.iter().zip(&b.pixels).enumerate() {
        if mask.get(i).copied().unwrap_or(false) {
            continue;
        }
        d += (*x - *y).as_dvec3().length_squared();
        s += y.as_dvec3().length_squared();
    }
    // Against a reference that is black where it is measured the relative error is
    // undefined: never 0.
    (s > 0.0 && s.is_finite()).then(|| (d / s).sqrt())
}
