//! The frame: linear radiance per pixel, and its 8-bit sRGB encoding.

use crate::material::Rgb;

/// Camera samples whose radiance was NaN, infinite or negative.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct PixelAnomalies {
    /// How many.
    pub count: u64,
    /// The first one in pixel order: (x, y, sample).
    pub first: Option<(u32, u32, u32)>,
}

impl PixelAnomalies {
    /// Counts sample `k` of pixel (`x`, `y`).
    pub fn note(&mut self, x: u32, y: u32, k: u32) {
        self.count += 1;
        if self.first.is_none() {
            self.first = Some((x, y, k));
        }
    }

    /// Adds the anomalies of a later part of the frame.
    pub fn merge(&mut self, o: &PixelAnomalies) {
        self.count += o.count;
        if self.first.is_none() {
            self.first = o.first;
        }
    }
}

/// A rendered image: linear RGB radiance, row-major from the top-left pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width × height` radiance values.
    pub pixels: Vec<Rgb>,
    /// Samples that had to be discarded.
    pub anomalies: PixelAnomalies,
}

impl Frame {
    /// A black frame.
    pub fn new(width: u32, height: u32) -> Self {
        Frame {
            width,
            height,
            pixels: vec![Rgb::ZERO; width as usize * height as usize],
            anomalies: PixelAnomalies::default(),
        }
    }

    /// The radiance of pixel (`x`, `y`).
    pub fn get(&self, x: u32, y: u32) -> Rgb {
        self.pixels[y as usize * self.width as usize + x as usize]
    }

    /// Mean radiance over all pixels and channels.
    pub fn mean(&self) -> f64 {
        self.pixels
            .iter()
            .map(|p| p.element_sum() as f64)
            .sum::<f64>()
            / (3.0 * self.pixels.len().max(1) as f64)
    }

    /// 8-bit sRGB bytes (RGB, row-major) after multiplying by `exposure`.
    pub fn to_srgb8(&self, exposure: f32) -> Vec<u8> {
        self.pixels
            .iter()
            .flat_map(|p| (*p * exposure).to_array().map(linear_to_srgb8))
            .collect()
    }
}

/// The sRGB transfer function (IEC 61966-2-1) of a linear value clamped to [0, 1], as
/// an 8-bit code.
pub fn linear_to_srgb8(v: f32) -> u8 {
    let v = if v.is_nan() { 0.0 } else { v.clamp(0.0, 1.0) };
    let s = if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    };
    (s * 255.0 + 0.5) as u8
}

/// Pictures drawn over an image are at least this many pixels on their longer side, so
/// that their labels stay legible.
pub const MIN_VIEW_SIDE: u32 = 512;

/// The whole factor by which a picture over an image of `w` by `h` pixels enlarges it
/// (each image pixel a square of that many picture pixels a side): the smallest that
/// brings the longer side to [`MIN_VIEW_SIDE`], 1 for images already that large.
pub fn view_scale(w: u32, h: u32) -> u32 {
    MIN_VIEW_SIDE.div_ceil(w.max(h).max(1)).max(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_end_points_and_mid_grey() {
        assert_eq!(linear_to_srgb8(0.0), 0);
        assert_eq!(linear_to_srgb8(1.0), 255);
        assert_eq!(linear_to_srgb8(7.0), 255);
        // 18% grey is sRGB 118.
        assert_eq!(linear_to_srgb8(0.18), 118);
    }
}
