//! A hashed uniform grid over one iteration's photons, for SPPM's fixed-radius
//! searches (pbrt-v3's SPPM hashes its visible points the same way; photonscope hashes
//! the photons instead, see below).
//!
//! Why a grid over the photons, searched from every visible point, rather than a grid
//! over the visible points that every photon is splatted into: each pixel then sums
//! its own photons, so the pixels run in parallel without sharing a single sum, and
//! each sum runs in a fixed order (cells in a fixed order, photons in emission order
//! within a cell) that no thread schedule can change. The result is byte-identical for
//! any thread count without atomics or fixed-point sums. Memory is one iteration's
//! photons: two `u32` per photon besides the photons themselves. A kd-tree would do
//! the same searches; the grid is built in O(M) by a counting sort, and with a cell as
//! large as the radius a search reads at most 3 × 3 × 3 cells, a box of (3R)³ (cells
//! of 2R would read 2 × 2 × 2 cells but a box of (4R)³). The cells are as large as
//! the pixels' median radius; a larger radius reads more cells.

use crate::photon::TracedPhoton;
use glam::Vec3;

/// Photons bucketed by the hash of their grid cell.
pub struct PhotonGrid {
    /// Cell edge length.
    cell: f32,
    /// For bucket b, its photons are `order[start[b]..start[b + 1]]`.
    start: Vec<u32>,
    /// Photon indices, bucket by bucket, in emission order within a bucket.
    order: Vec<u32>,
    /// The photons' positions in the same order, so that a search reads them in a
    /// row (measured: the search took 29% of an SPPM render when it read each
    /// photon's position through its index).
    pos: Vec<Vec3>,
}

/// The cell of `p` in a grid of cells of edge `cell`.
pub(crate) fn cell_of(p: Vec3, cell: f32) -> [i32; 3] {
    let c = (p / cell).floor();
    [c.x as i32, c.y as i32, c.z as i32]
}

/// The bucket of cell `c` among `buckets`.
pub(crate) fn hash(c: [i32; 3], buckets: usize) -> usize {
    // The three large primes of Teschner et al. (2003), as pbrt-v3's SPPM uses.
    let h = (c[0] as u32).wrapping_mul(73_856_093)
        ^ (c[1] as u32).wrapping_mul(19_349_663)
        ^ (c[2] as u32).wrapping_mul(83_492_791);
    h as usize % buckets
}

impl PhotonGrid {
    /// Buckets `photons` with cells of edge `cell` (positive).
    pub fn build(photons: &[TracedPhoton], cell: f32) -> Self {
        let buckets = photons.len().max(1);
        let keys: Vec<usize> = photons
            .iter()
            .map(|p| hash(cell_of(p.p, cell), buckets))
            .collect();
        let mut start = vec![0u32; buckets + 1];
        for &k in &keys {
            start[k + 1] += 1;
        }
        for b in 0..buckets {
            start[b + 1] += start[b];
        }
        let mut fill = start.clone();
        let mut order = vec![0u32; photons.len()];
        for (i, &k) in keys.iter().enumerate() {
            order[fill[k] as usize] = i as u32;
            fill[k] += 1;
        }
        let pos = order.iter().map(|&i| photons[i as usize].p).collect();
        PhotonGrid {
            cell,
            start,
            order,
            pos,
        }
    }

    /// Calls `f` with the index of every photon that lies closer than `r` to `x` (each
    /// once, in a fixed order).
    pub fn for_each_near(&self, x: Vec3, r: f32, mut f: impl FnMut(u32)) {
        let r2 = r * r;
        let buckets = self.start.len() - 1;
        let lo = cell_of(x - Vec3::splat(r), self.cell);
        let hi = cell_of(x + Vec3::splat(r), self.cell);
        // Distinct buckets only: two cells may hash to one bucket.
        let cells = ((hi[0] - lo[0] + 1) * (hi[1] - lo[1] + 1) * (hi[2] - lo[2] + 1)) as usize;
        let mut seen: Vec<usize> = Vec::with_capacity(cells);
        for cz in lo[2]..=hi[2] {
            for cy in lo[1]..=hi[1] {
                for cx in lo[0]..=hi[0] {
                    let b = hash([cx, cy, cz], buckets);
                    seen.push(b);
                }
            }
        }
        seen.sort_unstable();
        seen.dedup();
        for b in seen {
            let range = self.start[b] as usize..self.start[b + 1] as usize;
            for (&i, p) in self.order[range.clone()].iter().zip(&self.pos[range]) {
                if p.distance_squared(x) < r2 {
                    f(i);
                }
            }
        }
    }
}
