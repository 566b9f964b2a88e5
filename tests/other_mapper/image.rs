//! A plain path tracer and the image files it writes (PFM, and 8-bit PPM in linear, sRGB or any gamma).

use super::photons::{cosine_about, reflect};
use super::scene::*;
use super::vector::*;
use std::path::Path;

/// Choices for one path-traced image.
#[derive(Clone, Copy, Debug)]
pub struct ImageOptions {
    pub width: u32,
    pub height: u32,
    /// Samples per pixel, jittered uniformly over the pixel.
    pub spp: u32,
    pub seed: u64,
    /// At most this many surfaces between the camera and the light (photonscope's
    /// `pathtrace --max-depth`); `u32::MAX` for no limit (Russian roulette ends paths).
    pub max_depth: u32,
}

/// A plain path tracer (no next-event estimation: light counts only when a path hits
/// the emitter's front), so its noise differs from photonscope's. Linear radiance,
/// row-major, top row first.
pub fn path_trace(scene: &Scene, o: &ImageOptions) -> Vec<V3> {
    let mut img = Vec::with_capacity((o.width * o.height) as usize);
    for y in 0..o.height {
        for x in 0..o.width {
            // One generator per pixel: an image does not depend on its size's order.
            let mut rng = Rng::new(
                o.seed ^ ((y as u64) << 32 | x as u64).wrapping_mul(0x2545_f491_4f6c_dd1d),
            );
            let mut sum = [0.0f64; 3];
            for _ in 0..o.spp {
                let d = scene.camera_ray(
                    x as f32 + rng.uniform(),
                    y as f32 + rng.uniform(),
                    o.width,
                    o.height,
                );
                let l = radiance(scene, scene.eye, d, o.max_depth, &mut rng);
                for c in 0..3 {
                    sum[c] += l[c] as f64;
                }
            }
            let s = o.spp as f64;
            img.push([
                (sum[0] / s) as f32,
                (sum[1] / s) as f32,
                (sum[2] / s) as f32,
            ]);
        }
    }
    img
}

pub(crate) fn radiance(
    scene: &Scene,
    mut ray_o: V3,
    mut ray_d: V3,
    max_depth: u32,
    rng: &mut Rng,
) -> V3 {
    let mut beta = [1.0f32; 3];
    let mut l = [0.0f32; 3];
    // Surfaces passed so far.
    let mut surfaces = 0u32;
    while let Some(hit) = scene.intersect(ray_o, ray_d) {
        let wo = mul(ray_d, -1.0);
        let rho = match hit.surface {
            Surface::Light { radiance, front } => {
                if dot(wo, front) > 0.0 {
                    l = add(l, hadamard(beta, radiance));
                }
                break;
            }
            Surface::Diffuse { albedo } => albedo,
            Surface::Mirror { reflectance } => reflectance,
        };
        surfaces += 1;
        if surfaces >= max_depth.saturating_add(1) {
            break;
        }
        let n = if dot(hit.n, wo) < 0.0 {
            mul(hit.n, -1.0)
        } else {
            hit.n
        };
        // f_r cos θ / pdf = ρ for a cosine-sampled Lambertian bounce and for a mirror.
        beta = hadamard(beta, rho);
        ray_d = match hit.surface {
            Surface::Mirror { .. } => reflect(ray_d, n),
            _ => cosine_about(n, rng),
        };
        ray_o = add(hit.p, mul(n, scene.eps));
        if surfaces >= 3 {
            let q = max3(beta).min(0.95);
            if rng.uniform() >= q {
                break;
            }
            beta = mul(beta, 1.0 / q);
        }
    }
    l
}

/// How 8-bit values encode linear radiance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Encode {
    Linear,
    /// The sRGB transfer curve (IEC 61966-2-1).
    Srgb,
    /// A pure power law v = L^(1/γ).
    Gamma(f32),
}

pub(crate) fn encode8(l: f32, e: Encode) -> u8 {
    let l = l.clamp(0.0, 1.0);
    let v = match e {
        Encode::Linear => l,
        Encode::Srgb => {
            if l <= 0.003_130_8 {
                12.92 * l
            } else {
                1.055 * l.powf(1.0 / 2.4) - 0.055
            }
        }
        Encode::Gamma(g) => l.powf(1.0 / g),
    };
    (v * 255.0 + 0.5).floor().clamp(0.0, 255.0) as u8
}

/// Writes a little-endian PFM (rows bottom to top, as the format has them).
pub fn write_pfm(path: &Path, width: u32, height: u32, img: &[V3]) {
    let mut bytes = format!("PF\n{width} {height}\n-1.0\n").into_bytes();
    for y in (0..height).rev() {
        for x in 0..width {
            for c in img[(y * width + x) as usize] {
                bytes.extend_from_slice(&c.to_le_bytes());
            }
        }
    }
    std::fs::write(path, bytes).expect("write PFM");
}

/// Writes an 8-bit PPM, binary (P6) or ASCII (P3).
pub fn write_ppm(path: &Path, width: u32, height: u32, img: &[V3], e: Encode, ascii: bool) {
    let values = img
        .iter()
        .flat_map(|p| p.iter().map(move |&c| encode8(c, e)));
    let bytes = if ascii {
        let mut s = format!("P3\n# the tests' other renderer\n{width} {height}\n255\n");
        for (i, v) in values.enumerate() {
            s.push_str(&v.to_string());
            s.push(if i % 12 == 11 { '\n' } else { ' ' });
        }
        s.into_bytes()
    } else {
        let mut b = format!("P6\n{width} {height}\n255\n").into_bytes();
        b.extend(values);
        b
    };
    std::fs::write(path, bytes).expect("write PPM");
}

/// The image mirrored left to right.
pub fn mirrored_x(img: &[V3], width: u32, height: u32) -> Vec<V3> {
    (0..height)
        .flat_map(|y| (0..width).rev().map(move |x| img[(y * width + x) as usize]))
        .collect()
}
