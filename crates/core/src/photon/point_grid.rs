//! A uniform grid over the precomputed-irradiance points, for the one lookup final
//! gathering makes at the end of every gather ray: the nearest point within a radius
//! whose normal agrees with the query's.
//!
//! The kd-tree answers that question too, but it is built for the n nearest photons:
//! with n = 1 most of its work is the walk down and the deferred cells it keeps on the
//! way. Here the points are sorted by the cell of a uniform grid (a counting sort, so
//! the order inside a cell is the points' own order) and kept as one array of 28-byte
//! entries (position, normal, tag), so that a cell is one short run of memory: a cell
//! holds one or two points on average, and separate arrays of x, y, z and the normal
//! would cost a cache line each. A query reads the cells in shells of growing Chebyshev
//! distance around its own cell, nearest shell first, skips a cell whose box is not
//! nearer than the best point so far, and stops when a whole shell is out of reach.
//! Nothing is approximate: the point found is the nearest one, the one the kd-tree's
//! search finds (the distance is summed the same way, x, then y, then z); only between
//! points at exactly the same distance could the two pick differently.

use crate::persist::{Persist, Reader, Writer};
use glam::Vec3;

/// Largest number of cells per point (plus [`CELLS_MIN`]): a scene much larger than its
/// points' spacing gets larger cells instead of a grid that would not fit in memory.
pub const CELLS_PER_POINT_MAX: u64 = 8;

/// Cells a grid may always have, however few its points.
pub const CELLS_MIN: u64 = 4096;

/// A point of the grid: position, unit normal and the caller's index for it.
#[derive(Clone, Copy, Debug)]
pub struct GridPoint {
    /// Position.
    pub position: Vec3,
    /// Unit normal.
    pub normal: Vec3,
    /// The caller's index of the point (returned by [`PointGrid::nearest`]).
    pub tag: u32,
}

/// The points, sorted by grid cell, as arrays of floats.
#[derive(Clone, Debug, Default)]
pub struct PointGrid {
    /// The corner of cell (0, 0, 0).
    origin: Vec3,
    /// Edge length of a cell.
    cell: f32,
    /// 1 / `cell`.
    inv_cell: f32,
    /// Cells along x, y and z.
    dims: [i32; 3],
    /// Cell c's points are `starts[c] .. starts[c + 1]`.
    starts: Vec<u32>,
    /// The points in cell order.
    entries: Vec<Entry>,
}

/// One point as the grid keeps it.
#[derive(Clone, Copy, Debug)]
struct Entry {
    /// Position.
    p: [f32; 3],
    /// Unit normal.
    n: Vec3,
    /// The caller's index.
    tag: u32,
}

impl PointGrid {
    /// Sorts `points` into a grid of cubic cells of edge `cell` (larger if the grid
    /// would otherwise have more than `CELLS_PER_POINT_MAX` cells per point).
    pub fn build(points: &[GridPoint], cell: f32) -> Self {
        if points.is_empty() {
            return PointGrid::default();
        }
        let (lo, hi) = points.iter().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(lo, hi), p| (lo.min(p.position), hi.max(p.position)),
        );
        // In f64: a scene's extent can overflow f32 (points near ±3.4e38), and the cell
        // count of a tiny cell overflows any integer.
        let extent = (hi.as_dvec3() - lo.as_dvec3()).max(glam::DVec3::splat(1e-30));
        let limit = (CELLS_PER_POINT_MAX * points.len() as u64 + CELLS_MIN) as f64;
        let mut cell = if cell.is_finite() && cell > 0.0 {
            cell as f64
        } else {
            extent.max_element()
        };
        let dims = loop {
            let d = (extent / cell).floor() + glam::DVec3::ONE;
            if d.is_finite() && d.x * d.y * d.z <= limit {
                break [d.x as i32, d.y as i32, d.z as i32];
            }
            cell *= 1.25;
        };
        // At most f32::MAX, so that the search's cell boxes stay finite (a grid of a few
        // cells then spans the scene).
        let cell = cell.min(f32::MAX as f64) as f32;
        let mut grid = PointGrid {
            origin: lo,
            cell,
            inv_cell: 1.0 / cell,
            dims,
            ..PointGrid::default()
        };
        let cells = dims.iter().map(|&d| d as usize).product::<usize>();
        let of: Vec<u32> = points.iter().map(|p| grid.cell_of(p.position)).collect();
        // Counting sort by cell: counts, then each cell's first slot.
        let mut starts = vec![0u32; cells + 1];
        for &c in &of {
            starts[c as usize + 1] += 1;
        }
        for c in 0..cells {
            starts[c + 1] += starts[c];
        }
        let mut next = starts.clone();
        let mut order = vec![0usize; points.len()];
        for (i, &c) in of.iter().enumerate() {
            order[next[c as usize] as usize] = i;
            next[c as usize] += 1;
        }
        grid.entries = order
            .iter()
            .map(|&i| Entry {
                p: points[i].position.to_array(),
                n: points[i].normal,
                tag: points[i].tag,
            })
            .collect();
        grid.starts = starts;
        grid
    }

    /// The mean number of points in a point's own cell (Σ over cells of count² / N): about
    /// what one lookup reads. Small when the points spread evenly over the grid's box;
    /// large when a few far points stretch the box and the capped cell count leaves the
    /// rest crowded into a few cells.
    pub fn crowding(&self) -> f64 {
        if self.entries.is_empty() {
            return 0.0;
        }
        let sq: f64 = self
            .starts
            .windows(2)
            .map(|w| {
                let c = (w[1] - w[0]) as f64;
                c * c
            })
            .sum();
        sq / self.entries.len() as f64
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether the grid holds no point.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Bytes the grid holds.
    pub fn memory_bytes(&self) -> usize {
        4 * self.starts.len() + std::mem::size_of::<Entry>() * self.entries.len()
    }

    /// The cell index of a position inside the grid's box.
    fn cell_of(&self, p: Vec3) -> u32 {
        let c = self.coords(p);
        let [x, y, z] = c.map(|v| v as u32);
        let [dx, dy, _] = self.dims.map(|v| v as u32);
        (z * dy + y) * dx + x
    }

    /// The cell coordinates of `p`, clamped to the grid. (Clamped to 0 first, a
    /// coordinate's truncation is its floor: no call to `floorf`.)
    #[inline(always)]
    fn coords(&self, p: Vec3) -> [i32; 3] {
        let f = (p - self.origin) * self.inv_cell;
        let c = [f.x, f.y, f.z];
        std::array::from_fn(|a| c[a].clamp(0.0, (self.dims[a] - 1) as f32) as i32)
    }

    /// The point nearest to `q` with squared distance below `max_r2` whose normal has a
    /// cosine of at least `cos_min` with unit normal `n`: its tag and position.
    #[inline]
    pub fn nearest(&self, q: Vec3, n: Vec3, max_r2: f32, cos_min: f32) -> Option<(u32, Vec3)> {
        if self.is_empty() || max_r2.is_nan() || max_r2 <= 0.0 {
            return None;
        }
        let r = max_r2.sqrt();
        // The cells the ball of radius r can reach; none if it misses the grid.
        let (reach_lo, reach_hi) = (
            self.coords(q - Vec3::splat(r)),
            self.coords(q + Vec3::splat(r)),
        );
        let g_lo = self.origin;
        let g_hi = self.origin + Vec3::from_array(self.dims.map(|d| d as f32)) * self.cell;
        if (q + Vec3::splat(r)).cmplt(g_lo).any() || (q - Vec3::splat(r)).cmpgt(g_hi).any() {
            return None;
        }
        let centre = self.coords(q);
        // A cell's box is widened by this much: a point's cell is computed with rounding,
        // so the point may lie a hair outside the box of its cell.
        let eps = 1e-3 * self.cell;
        let probe = Probe { q, n, cos_min, eps };
        let mut best = Best {
            d2: max_r2,
            index: None,
        };
        for s in 0i32.. {
            // Every cell of shell s is at least (s − 1) cells away from q along one axis.
            let gap = ((s - 1) as f32 * self.cell - eps).max(0.0);
            if gap * gap >= best.d2 {
                break;
            }
            let lo: [i32; 3] = std::array::from_fn(|a| (centre[a] - s).max(reach_lo[a]));
            let hi: [i32; 3] = std::array::from_fn(|a| (centre[a] + s).min(reach_hi[a]));
            // Past the reach on every side: so are all later shells.
            if s > 0 && (0..3).all(|a| centre[a] - s < reach_lo[a] && centre[a] + s > reach_hi[a]) {
                break;
            }
            self.search_shell(&probe, centre, s, (lo, hi), &mut best);
        }
        best.index.map(|j| {
            let e = &self.entries[j];
            (e.tag, Vec3::from_array(e.p))
        })
    }

    /// Reads the cells of shell `s` around `centre` (the cells whose largest coordinate
    /// offset from it is s) that lie within `lo ..= hi`.
    #[inline(always)]
    fn search_shell(
        &self,
        probe: &Probe,
        centre: [i32; 3],
        s: i32,
        (lo, hi): ([i32; 3], [i32; 3]),
        best: &mut Best,
    ) {
        for cz in lo[2]..=hi[2] {
            let on_z = (cz - centre[2]).abs() == s;
            for cy in lo[1]..=hi[1] {
                let on_y = on_z || (cy - centre[1]).abs() == s;
                if on_y {
                    for cx in lo[0]..=hi[0] {
                        self.search_cell(probe, [cx, cy, cz], best);
                    }
                } else {
                    // Inside the shell along y and z: only its two x faces.
                    for cx in [centre[0] - s, centre[0] + s] {
                        if cx >= lo[0] && cx <= hi[0] {
                            self.search_cell(probe, [cx, cy, cz], best);
                        }
                    }
                }
            }
        }
    }

    /// Reads cell `c` unless its (widened) box is no nearer than the best point so far.
    #[inline(always)]
    fn search_cell(&self, probe: &Probe, c: [i32; 3], best: &mut Best) {
        let Probe { q, n, cos_min, eps } = *probe;
        let qa = q.to_array();
        let mut box_d2 = 0.0f32;
        for a in 0..3 {
            let lo = self.origin[a] + c[a] as f32 * self.cell - eps;
            let hi = lo + self.cell + 2.0 * eps;
            let d = (lo - qa[a]).max(qa[a] - hi).max(0.0);
            box_d2 += d * d;
        }
        if box_d2 >= best.d2 {
            return;
        }
        let [dx, dy, _] = self.dims;
        let index = ((c[2] * dy + c[1]) * dx + c[0]) as usize;
        let (from, to) = (self.starts[index] as usize, self.starts[index + 1] as usize);
        for (j, e) in self.entries[from..to].iter().enumerate() {
            let ddx = e.p[0] - q.x;
            let ddy = e.p[1] - q.y;
            let ddz = e.p[2] - q.z;
            let d2 = ddx * ddx + ddy * ddy + ddz * ddz;
            if d2 < best.d2 && e.n.dot(n) >= cos_min {
                let j = from + j;
                best.d2 = d2;
                best.index = Some(j);
            }
        }
    }
}

/// What a nearest-point search looks for: the point nearest to `q` whose normal makes
/// a cosine of at least `cos_min` with `n`, reading cells whose boxes are widened by
/// `eps`.
#[derive(Clone, Copy)]
struct Probe {
    q: Vec3,
    n: Vec3,
    cos_min: f32,
    eps: f32,
}

/// The nearest point found so far and its squared distance (the search radius until
/// one is found).
struct Best {
    d2: f32,
    index: Option<usize>,
}

/// The grid as it is (the run cache keeps the precomputed irradiance so).
impl Persist for PointGrid {
    fn put(&self, w: &mut Writer) {
        self.origin.put(w);
        self.cell.put(w);
        self.inv_cell.put(w);
        self.dims.put(w);
        self.starts.put(w);
        self.entries.put(w);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        Some(PointGrid {
            origin: Vec3::take(r)?,
            cell: f32::take(r)?,
            inv_cell: f32::take(r)?,
            dims: <[i32; 3]>::take(r)?,
            starts: Vec::take(r)?,
            entries: Vec::take(r)?,
        })
    }
}

impl Persist for Entry {
    fn put(&self, w: &mut Writer) {
        self.p.put(w);
        self.n.put(w);
        self.tag.put(w);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        Some(Entry {
            p: <[f32; 3]>::take(r)?,
            n: Vec3::take(r)?,
            tag: u32::take(r)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn far_outliers_crowd_the_grid_and_crowding_says_so() {
        let point = |p: Vec3, i: usize| GridPoint {
            position: p,
            normal: Vec3::Y,
            tag: i as u32,
        };
        // 4,096 points evenly over a unit square: a few per cell.
        let even: Vec<GridPoint> = (0..4096)
            .map(|i| {
                point(
                    Vec3::new((i % 64) as f32 / 64.0, 0.0, (i / 64) as f32 / 64.0),
                    i,
                )
            })
            .collect();
        assert!(PointGrid::build(&even, 1.0 / 32.0).crowding() <= 8.0);
        // The same points and two more a million units away (photons that travelled far
        // over an unbounded plane): the capped grid puts the square into one cell.
        let mut far = even.clone();
        far.push(point(Vec3::new(1e6, 0.0, 1e6), 4096));
        far.push(point(Vec3::new(-1e6, 0.0, -1e6), 4097));
        let g = PointGrid::build(&far, 1.0 / 32.0);
        assert!(g.crowding() > 1000.0, "{}", g.crowding());
    }

    #[test]
    fn extreme_extents_and_cells_build_a_bounded_grid_that_still_finds_the_nearest() {
        let pts = |ps: &[[f32; 3]]| -> Vec<GridPoint> {
            ps.iter()
                .enumerate()
                .map(|(i, p)| GridPoint {
                    position: Vec3::from_array(*p),
                    normal: Vec3::Y,
                    tag: i as u32,
                })
                .collect()
        };
        // Points 6e38 apart (their extent overflows f32), a cell of 1e-30, and a NaN cell.
        let far = pts(&[[-3e38, 0.0, 0.0], [3e38, 0.0, 0.0], [0.0, 1.0, 0.0]]);
        for cell in [1e-30, 1.0, f32::NAN, f32::INFINITY] {
            let g = PointGrid::build(&far, cell);
            assert!(g.starts.len() as u64 <= CELLS_PER_POINT_MAX * 3 + CELLS_MIN + 1);
            let found = g.nearest(Vec3::new(0.0, 0.9, 0.0), Vec3::Y, 1.0, 0.5);
            assert_eq!(found.map(|f| f.0), Some(2), "cell {cell}");
        }
        // A tiny cell over an ordinary extent: the cell grows until the grid is bounded.
        let near = pts(&[[0.0; 3], [1.0, 1.0, 1.0]]);
        let g = PointGrid::build(&near, 1e-30);
        assert!(g.starts.len() as u64 <= CELLS_PER_POINT_MAX * 2 + CELLS_MIN + 1);
        assert_eq!(
            g.nearest(Vec3::splat(0.9), Vec3::Y, 1.0, 0.5).map(|f| f.0),
            Some(1)
        );
    }
    use crate::rng::{Sampler, Stream};

    #[test]
    fn nearest_matches_brute_force() {
        let mut s = Sampler::new(3, Stream::Pixel, 0, 0);
        let normals = [Vec3::X, Vec3::Y, Vec3::Z, -Vec3::Z];
        let points: Vec<GridPoint> = (0..2000)
            .map(|k| GridPoint {
                position: Vec3::new(s.next_f32() * 50.0, s.next_f32() * 20.0, s.next_f32() * 5.0),
                normal: normals[k % 4],
                tag: k as u32,
            })
            .collect();
        for cell in [0.3f32, 1.0, 4.0, 100.0] {
            let grid = PointGrid::build(&points, cell);
            assert_eq!(grid.len(), points.len());
            for _ in 0..500 {
                let q = Vec3::new(
                    s.next_f32() * 60.0 - 5.0,
                    s.next_f32() * 30.0 - 5.0,
                    s.next_f32() * 15.0 - 5.0,
                );
                let n = normals[(s.next_f32() * 4.0) as usize % 4];
                let r = s.next_f32() * 6.0;
                let want = points
                    .iter()
                    .filter(|p| p.normal.dot(n) >= 0.9)
                    .map(|p| {
                        let d = p.position - q;
                        (d.x * d.x + d.y * d.y + d.z * d.z, p.tag)
                    })
                    .filter(|&(d2, _)| d2 < r * r)
                    .min_by(|a, b| a.0.total_cmp(&b.0));
                let got = grid.nearest(q, n, r * r, 0.9);
                assert_eq!(
                    got.map(|g| g.0),
                    want.map(|w| w.1),
                    "cell {cell}, q {q}, r {r}"
                );
                if let Some((tag, p)) = got {
                    assert_eq!(p, points[tag as usize].position);
                }
            }
        }
    }

    #[test]
    fn empty_grid_finds_nothing() {
        let grid = PointGrid::build(&[], 1.0);
        assert!(grid.nearest(Vec3::ZERO, Vec3::Z, 1.0, 0.0).is_none());
    }
}
