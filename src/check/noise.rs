//! A single image's own noise, measured against photonscope's within the same blocks.
//!
//! One image cannot give a variance of its block means, so the single-image test borrows
//! photonscope's (src/check/welch.rs). That holds when the other renderer is as noisy as
//! photonscope at the same settings; a correct path tracer without next-event
//! estimation is not, and failed at z −45. What one image does show is how much its
//! neighbouring pixels differ. Within block b, with p the mean of a pixel's channels,
//!
//!   D(f) = mean over the block's horizontal and vertical neighbour pairs of (p_i − p_j)²,
//!
//! and E[D] = N + G: the noise's part N (2σ² less the covariance of neighbours) and the
//! signal's own gradient G, the same for every correct renderer. Comparing D alone would
//! mix the two (at an edge the gradient dominates), so the gradient is removed with
//! photonscope's frames: over its K frames D̄_y = N_y + G, and its mean frame, whose
//! noise is K times smaller, D(ȳ) = N_y/K + G. Hence
//!
//!   N_y = (D̄_y − D(ȳ)) K/(K − 1),   G = D(ȳ) − N_y/K,   N_x = D(x) − G,
//!
//! and r = N_x / N_y is the image's noise over photonscope's in that block. The report
//! gives the median r over the blocks with light. When it is clearly above 1
//! ([`NOISIER`]), each block's variance for the single image is photonscope's times
//! max(r_b, median): never less than the median, so that a block whose r_b came out low
//! by chance is not tested as quieter than the image is.
//!
//! What it assumes: the image's noise is correlated between pixels no more than
//! photonscope's (a path tracer's pixels are independent; a photon map's share photons).
//! A photon mapper whose noise is blotchier than photonscope's at the same settings has
//! neighbour differences that understate its block variance; that case needs several
//! images, which measure it directly.

use super::blocks::Block;
use photonscope_core::render::Frame;

/// The image counts as noisier than photonscope when its median noise ratio exceeds
/// this. photonscope's own seed-method image (seed.json 64×48, 100 000 photons, n = 100,
/// seeds 7–10) measured 0.87–0.91 over its 12 blocks (the median of a ratio of noisy
/// estimates sits a little below 1), and its path tracer's on the Cornell box lies
/// within 0.75–1.25 (tests/check.rs), so 1.25 is clear of chance; a true ratio just
/// below it changes a z-score by at most √((1.25 + 1/K)/(1 + 1/K)) ≈ 1.11.
pub const NOISIER: f64 = 1.25;

/// Fewer blocks measured than this and a noisier image is not tested alone: the ratio
/// rests on too few blocks to scale every block's variance by.
pub const MIN_NOISE_BLOCKS: u32 = 3;

/// The mean over `b`'s horizontal and vertical neighbour pairs of the squared difference
/// of the pixels' channel means: D above.
pub fn roughness(frame: &Frame, b: &Block) -> f64 {
    let p = |x: u32, y: u32| frame.get(x, y).element_sum() as f64 / 3.0;
    let (mut sum, mut n) = (0.0, 0u64);
    for y in b.y..b.y + b.h {
        for x in b.x..b.x + b.w {
            if x + 1 < b.x + b.w {
                let d = p(x + 1, y) - p(x, y);
                sum += d * d;
                n += 1;
            }
            if y + 1 < b.y + b.h {
                let d = p(x, y + 1) - p(x, y);
                sum += d * d;
                n += 1;
            }
        }
    }
    if n == 0 {
        0.0
    } else {
        sum / n as f64
    }
}

/// The image's noise against photonscope's, per block and over the blocks with light.
#[derive(Clone, Debug, PartialEq)]
pub struct NoiseRatio {
    /// Each block's r = N_x / N_y, `None` where it cannot be measured (no light, or no
    /// noise on photonscope's side).
    pub blocks: Vec<Option<f64>>,
    /// The median r over the blocks measured; `None` when none is.
    pub median: Option<f64>,
    /// How many blocks were measured.
    pub measured: u32,
}

impl NoiseRatio {
    /// Whether the image is clearly noisier than photonscope ([`NOISIER`]).
    pub fn noisier(&self) -> bool {
        self.median.is_some_and(|m| m > NOISIER)
    }

    /// The factor on photonscope's variance of block `i` for the single image: 1 unless
    /// the image is clearly noisier, then max(r_i, the median).
    pub fn scale(&self, i: usize) -> f64 {
        match (self.noisier(), self.median) {
            (true, Some(m)) => self.blocks[i].map_or(m, |r| r.max(m)),
            _ => 1.0,
        }
    }
}

/// The noise ratio of an image whose blocks have roughness `image` against photonscope's
/// `seeds` (each block's mean roughness over its `k` frames) and `mean` (the roughness of
/// its mean frame), over the blocks where `lit` holds.
pub fn ratio(image: &[f64], seeds: &[f64], mean: &[f64], k: u32, lit: &[bool]) -> NoiseRatio {
    let k = k.max(2) as f64;
    let blocks: Vec<Option<f64>> = (0..image.len())
        .map(|i| {
            let n_y = (seeds[i] - mean[i]) * k / (k - 1.0);
            if !lit[i] || !(n_y > 0.0) {
                return None;
            }
            let gradient = mean[i] - n_y / k;
            Some((image[i] - gradient).max(0.0) / n_y)
        })
        .collect();
    let mut r: Vec<f64> = blocks.iter().flatten().copied().collect();
    r.sort_by(f64::total_cmp);
    let median = match r.len() {
        0 => None,
        n if n % 2 == 1 => Some(r[n / 2]),
        n => Some(0.5 * (r[n / 2 - 1] + r[n / 2])),
    };
    NoiseRatio {
        measured: r.len() as u32,
        blocks,
        median,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use photonscope_core::material::Rgb;

    /// A frame of a horizontal ramp (the signal's gradient) plus independent noise of
    /// standard deviation `sigma` per pixel from a fixed stream.
    fn ramp(w: u32, h: u32, sigma: f64, seed: u64) -> Frame {
        let mut s =
            photonscope_core::rng::Sampler::new(seed, photonscope_core::rng::Stream::Pixel, 0, 0);
        let mut f = Frame::new(w, h);
        for y in 0..h {
            for x in 0..w {
                let (u, v) = (1.0 - s.next_f32() as f64, s.next_f32() as f64);
                let z = (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos();
                let p = 1.0 + 0.05 * x as f64 + sigma * z;
                f.pixels[(y * w + x) as usize] = Rgb::splat(p as f32);
            }
        }
        f
    }

    /// Independent pixel noise: D = 2σ² + G for a ramp of slope 0.05 (G = 0.05²/2 over
    /// the horizontal and vertical pairs); the ratio of an image three times as noisy as
    /// sixteen frames is 9 within its sampling noise, and 1 for a frame of the same
    /// noise, although the gradient is as large as the noise.
    #[test]
    fn the_ratio_measures_the_noise_and_not_the_gradient() {
        let b = Block {
            x: 0,
            y: 0,
            w: 32,
            h: 32,
        };
        let frames: Vec<Frame> = (0..16).map(|k| ramp(32, 32, 0.03, k)).collect();
        let d = roughness(&frames[0], &b);
        let want = 2.0 * 0.03 * 0.03 + 0.05 * 0.05 / 2.0;
        assert!((d / want - 1.0).abs() < 0.15, "{d} vs {want}");
        let seeds = frames.iter().map(|f| roughness(f, &b)).sum::<f64>() / 16.0;
        let mut mean = Frame::new(32, 32);
        for f in &frames {
            for (m, p) in mean.pixels.iter_mut().zip(&f.pixels) {
                *m += *p / 16.0;
            }
        }
        let mean = roughness(&mean, &b);
        let same = ratio(
            &[roughness(&ramp(32, 32, 0.03, 99), &b)],
            &[seeds],
            &[mean],
            16,
            &[true],
        );
        let m = same.median.unwrap();
        assert!((m - 1.0).abs() < 0.2 && !same.noisier(), "{m}");
        assert_eq!(same.scale(0), 1.0);
        let noisy = ratio(
            &[roughness(&ramp(32, 32, 0.09, 99), &b)],
            &[seeds],
            &[mean],
            16,
            &[true],
        );
        let m = noisy.median.unwrap();
        assert!((m / 9.0 - 1.0).abs() < 0.2 && noisy.noisier(), "{m}");
        assert_eq!(noisy.scale(0), m);
        // A dark block is not measured.
        let none = ratio(&[1.0], &[seeds], &[mean], 16, &[false]);
        assert_eq!((none.median, none.measured), (None, 0));
    }
}
