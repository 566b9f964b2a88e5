//! Reproducible random numbers.
//!
//! Every unit of work (one photon, one pixel sample, one irradiance precomputation) gets
//! its own generator, seeded from the scene seed and the unit's index alone. That is
//! what makes images and dumps byte-identical with any number of threads: no stream is
//! shared, so the order in which threads pick up work cannot change a single number.
//!
//! The generator is PCG32 (`rand_pcg::Pcg32`, O'Neill's PCG-XSH-RR 64/32), whose output
//! stream is fully specified by its state and stream constants. The seed and index are
//! mixed with SplitMix64 (Steele et al. 2014) into those constants, and floats are made
//! from the top 24 bits of each 32-bit output, so the numbers do not depend on how any
//! crate chooses to convert integers to floats.

use rand::RngCore;
use rand_pcg::Pcg32;

/// Which part of the pipeline a random stream belongs to, so that streams of different
/// stages never coincide even for equal indices.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stream {
    /// Photons emitted for the global map, indexed by emission number.
    GlobalPhoton = 1,
    /// Photons emitted for the caustic map, indexed by emission number.
    CausticPhoton = 2,
    /// Camera samples, indexed by pixel and sample number.
    Pixel = 3,
    /// SPPM's eye paths, indexed by pixel and iteration.
    SppmEye = 4,
    /// SPPM's photon passes: the seed of iteration i's pass, indexed by i.
    SppmPhotons = 5,
    /// Gather rays of irradiance-cache records, indexed by candidate pixel and the
    /// diffuse point of its eye path.
    Cache = 6,
}

/// A seed for a whole sub-pipeline (SPPM's photon pass of iteration `index`), mixed
/// from the scene `seed` like a stream's state, so that it shares no stream with any
/// other pass.
pub fn sub_seed(seed: u64, stream: Stream, index: u64) -> u64 {
    let h = splitmix64(seed ^ splitmix64(stream as u64));
    splitmix64(h ^ splitmix64(index ^ 0x2545_F491_4F6C_DD1D))
}

/// SplitMix64's finaliser: a bijective mix of 64 bits.
fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A source of uniform random numbers for one unit of work.
#[derive(Clone, Debug)]
pub struct Sampler {
    rng: Pcg32,
}

impl Sampler {
    /// The generator for work item (`a`, `b`) of `stream` under the scene `seed`
    /// (for photons `a` is the emission index and `b` is 0; for pixels `a` is the pixel
    /// index and `b` the sample number).
    pub fn new(seed: u64, stream: Stream, a: u64, b: u64) -> Self {
        let h = splitmix64(seed ^ splitmix64(stream as u64));
        let h = splitmix64(h ^ splitmix64(a));
        let state = splitmix64(h ^ splitmix64(b.wrapping_add(0x5851_F42D_4C95_7F2D)));
        let inc = splitmix64(state ^ 0xDA3E_39CB_94B9_5BDB);
        Sampler {
            rng: Pcg32::new(state, inc),
        }
    }

    /// A uniform number in [0, 1), with 24 bits of resolution.
    #[inline]
    pub fn next_f32(&mut self) -> f32 {
        (self.rng.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0)
    }

    /// Two uniform numbers in [0, 1).
    #[inline]
    pub fn next_2d(&mut self) -> (f32, f32) {
        let u = self.next_f32();
        (u, self.next_f32())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let a: Vec<f32> = (0..4)
            .map({
                let mut s = Sampler::new(7, Stream::Pixel, 3, 0);
                move |_| s.next_f32()
            })
            .collect();
        let mut s = Sampler::new(7, Stream::Pixel, 3, 0);
        let b: Vec<f32> = (0..4).map(|_| s.next_f32()).collect();
        assert_eq!(a, b);
        let mut t = Sampler::new(7, Stream::Pixel, 3, 1);
        assert_ne!(a[0], t.next_f32());
        let mut g = Sampler::new(7, Stream::GlobalPhoton, 3, 0);
        assert_ne!(a[0], g.next_f32());
    }

    #[test]
    fn uniform_mean_is_one_half() {
        let mut s = Sampler::new(1, Stream::GlobalPhoton, 0, 0);
        let n = 100_000;
        let mean: f64 = (0..n).map(|_| s.next_f32() as f64).sum::<f64>() / n as f64;
        // Standard error of the mean of U(0,1) is 1/sqrt(12 n) ~ 0.0009.
        assert!((mean - 0.5).abs() < 0.005, "mean {mean}");
    }
}
