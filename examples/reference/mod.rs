//! A path-traced reference's running sums, cached on disk and extended when more
//! samples are asked for; shared by examples/equal_time.rs and examples/sppm_time.rs
//! (each includes this file with `#[path]`).
//!
//! The file holds the samples so far (u64) and then per pixel Σ L and Σ L² for the three
//! channels (six f64), all little-endian.

use std::io::{Read, Write};
use std::path::Path;

/// Per pixel the mean of the reference's samples and the variance of that mean.
pub struct Reference {
    /// Samples per pixel.
    pub frames: u64,
    /// The mean per pixel and channel.
    pub mean: Vec<[f64; 3]>,
    /// The variance of that mean.
    pub var_of_mean: Vec<[f64; 3]>,
}

/// The running sums: samples so far, and per pixel Σ L and Σ L² per channel.
pub struct Sums {
    /// Samples per pixel so far.
    pub frames: u64,
    /// Six numbers per pixel: Σ L (R, G, B), then Σ L² (R, G, B).
    pub v: Vec<f64>,
}

impl Sums {
    /// The sums cached in `path` for `n` pixels, or none yet (also when the file is
    /// missing or of another size).
    pub fn read_or_empty(path: &Path, n: usize) -> Sums {
        Self::read(path, n).unwrap_or(Sums {
            frames: 0,
            v: vec![0.0; 6 * n],
        })
    }

    fn read(path: &Path, n: usize) -> Option<Sums> {
        let mut bytes = Vec::new();
        std::fs::File::open(path)
            .ok()?
            .read_to_end(&mut bytes)
            .ok()?;
        if bytes.len() != 8 + n * 6 * 8 {
            return None;
        }
        Some(Sums {
            frames: u64::from_le_bytes(bytes[..8].try_into().ok()?),
            v: bytes[8..]
                .chunks_exact(8)
                .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
                .collect(),
        })
    }

    /// Adds sample radiance `l` (R, G, B) to pixel `i`.
    pub fn add(&mut self, i: usize, l: [f64; 3]) {
        for (c, x) in l.into_iter().enumerate() {
            self.v[6 * i + c] += x;
            self.v[6 * i + c + 3] += x * x;
        }
    }

    /// Written to a temporary file and renamed, so an interrupted run keeps the last save.
    pub fn write(&self, path: &Path) {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        let tmp = path.with_extension("tmp");
        let mut bytes = self.frames.to_le_bytes().to_vec();
        for x in &self.v {
            bytes.extend_from_slice(&x.to_le_bytes());
        }
        std::fs::File::create(&tmp)
            .unwrap()
            .write_all(&bytes)
            .unwrap();
        std::fs::rename(&tmp, path).unwrap();
    }

    /// The reference these sums make (a longer cache than asked for is used whole:
    /// more samples only lower its noise).
    pub fn reference(&self) -> Reference {
        let n = self.v.len() / 6;
        let m = self.frames as f64;
        let mean: Vec<[f64; 3]> = (0..n)
            .map(|i| [0, 1, 2].map(|c| self.v[6 * i + c] / m))
            .collect();
        let var_of_mean = (0..n)
            .map(|i| {
                [0, 1, 2]
                    .map(|c| (self.v[6 * i + c + 3] / m - mean[i][c].powi(2)).max(0.0) / (m - 1.0))
            })
            .collect();
        Reference {
            frames: self.frames,
            mean,
            var_of_mean,
        }
    }
}
