//! A uniform grid over the cache's records, so that a lookup reads only the records
//! whose radius of validity can reach the query point.
//!
//! Ward et al. keep their records in an octree; a grid whose cell is the largest radius
//! of validity is simpler and as fast here, because the spacing limits bound every
//! record's reach. A record is listed in every cell its sphere of validity overlaps;
//! each cell lists its records in the order they were made, so a lookup sums them in
//! an order that does not depend on threads.

use crate::persist::{Persist, Reader, Writer};
use glam::Vec3;

/// Most cells along one axis (the cell grows beyond it).
const MAX_CELLS_PER_AXIS: f32 = 96.0;

/// Records listed by the grid cells their sphere of validity overlaps.
#[derive(Clone, Debug, Default)]
pub struct Grid {
    min: Vec3,
    cell: f32,
    dims: [usize; 3],
    cells: Vec<Vec<u32>>,
}

impl Grid {
    /// An empty grid over the box `min`..`max` with cells of side at least `cell`.
    /// Points outside the box fall into its border cells, so every point can be looked up.
    pub fn new(min: Vec3, max: Vec3, cell: f32) -> Grid {
        let extent = (max - min).max(Vec3::splat(0.0));
        let cell = cell
            .max(extent.max_element() / MAX_CELLS_PER_AXIS)
            .max(f32::MIN_POSITIVE);
        let dims = [0, 1, 2].map(|a| ((extent[a] / cell).floor() as usize + 1).max(1));
        Grid {
            min,
            cell,
            dims,
            cells: vec![Vec::new(); dims[0] * dims[1] * dims[2]],
        }
    }

    #[inline]
    fn coord(&self, x: Vec3, axis: usize) -> usize {
        let c = ((x[axis] - self.min[axis]) / self.cell).floor();
        (c.max(0.0) as usize).min(self.dims[axis] - 1)
    }

    /// Lists record `id` in every cell that the sphere of `radius` about `center` overlaps.
    pub fn insert(&mut self, id: u32, center: Vec3, radius: f32) {
        let lo = center - Vec3::splat(radius);
        let hi = center + Vec3::splat(radius);
        let (x0, x1) = (self.coord(lo, 0), self.coord(hi, 0));
        let (y0, y1) = (self.coord(lo, 1), self.coord(hi, 1));
        let (z0, z1) = (self.coord(lo, 2), self.coord(hi, 2));
        for z in z0..=z1 {
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let i = (z * self.dims[1] + y) * self.dims[0] + x;
                    self.cells[i].push(id);
                }
            }
        }
    }

    /// The records listed in the cell of `x`, in the order they were inserted.
    #[inline]
    pub fn at(&self, x: Vec3) -> &[u32] {
        if self.cells.is_empty() {
            return &[];
        }
        let i =
            (self.coord(x, 2) * self.dims[1] + self.coord(x, 1)) * self.dims[0] + self.coord(x, 0);
        &self.cells[i]
    }
}

/// The grid as it is (the run cache keeps the irradiance cache so).
impl Persist for Grid {
    fn put(&self, w: &mut Writer) {
        self.min.put(w);
        self.cell.put(w);
        self.dims.put(w);
        self.cells.put(w);
    }
    fn take(r: &mut Reader) -> Option<Self> {
        Some(Grid {
            min: Vec3::take(r)?,
            cell: f32::take(r)?,
            dims: <[usize; 3]>::take(r)?,
            cells: Vec::take(r)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_record_is_found_from_every_point_it_reaches_even_outside_the_box() {
        let mut g = Grid::new(Vec3::ZERO, Vec3::splat(10.0), 1.0);
        g.insert(7, Vec3::new(9.5, 5.0, 5.0), 2.0);
        for p in [
            Vec3::new(9.5, 5.0, 5.0),
            Vec3::new(11.4, 5.0, 5.0),
            Vec3::new(7.6, 6.0, 4.0),
        ] {
            assert!(g.at(p).contains(&7), "{p}");
        }
        assert!(!g.at(Vec3::new(2.0, 5.0, 5.0)).contains(&7));
    }
}
