//! The photon map: Jensen's left-balanced kd-tree, stored as an implicit heap.
//!
//! Node i's children are nodes 2i+1 and 2i+2 (0-based; Jensen's code is 1-based), so the
//! tree needs no pointers: the 20-byte photons *are* the tree. Balancing (Jensen,
//! section 6.3 and appendix B) picks the axis where the node's cell is longest, puts the
//! median photon along it at the node, and recurses on the two halves. The "left
//! balanced" median is chosen so that the tree is complete: every level is full except
//! the last, which fills from the left, and the heap array has no holes.
//!
//! The n-nearest search with a maximum radius (Jensen's `locate_photons`) keeps the
//! candidates in a bounded max-heap: once n photons are held, the search radius shrinks
//! to the farthest of them, and a subtree is skipped when the squared distance to its
//! splitting plane is not below the current squared radius. Where the fast search
//! departs from that (the distance to the whole cell, the nearest deferred cell first,
//! the last levels read in runs) is said at [`PhotonMap::locate`]; docs/performance.md
//! has the measurements.

mod balance;
mod heap;
mod recorder;
mod search;

pub use balance::left_subtree_size;
pub use heap::{NearestHeap, Neighbor};
pub use recorder::{Consider, Found, NoSearchRecord, NodeInfo, Reject, SearchRecorder};

use super::stored::{Photon, LEAF};
use crate::geometry::Aabb;
use balance::{balance, coord, heap_order};
use rayon::prelude::*;

/// Depth of heap node `i` (the root is 0).
#[inline]
pub fn depth_of(i: usize) -> u32 {
    usize::BITS - (i + 1).leading_zeros() - 1
}

/// A balanced photon map.
#[derive(Clone, Debug, Default)]
pub struct PhotonMap {
    photons: Vec<Photon>,
    bounds: Aabb,
}

fn bounds_of(photons: &[Photon]) -> Aabb {
    // Minima and maxima are exact, so the order of the parallel reduction is harmless.
    photons
        .par_chunks(1 << 14)
        .map(|c| {
            c.iter()
                .fold(Aabb::EMPTY, |b, p| b.with_point(p.position()))
        })
        .reduce(|| Aabb::EMPTY, |a, b| a.union(b))
}

impl PhotonMap {
    /// Balances `photons` into a map (O(n log n): one median selection per level).
    pub fn build(photons: Vec<Photon>) -> PhotonMap {
        Self::build_until(photons, &|| false)
    }

    /// [`PhotonMap::build`], giving up as soon as `stop` says so (Ctrl-C, a cancelled
    /// run): the map is then empty, and the caller throws it away.
    pub fn build_until(mut photons: Vec<Photon>, stop: &(dyn Fn() -> bool + Sync)) -> PhotonMap {
        let bounds = bounds_of(&photons);
        balance(
            &mut photons,
            bounds,
            &|p: &Photon| p.pos,
            &|p: &mut Photon, a| p.set_axis(a),
            stop,
        );
        if stop() {
            return PhotonMap::default();
        }
        PhotonMap {
            photons: heap_order(&photons),
            bounds,
        }
    }

    /// Balances like [`PhotonMap::build`] and also returns, for each heap node, the
    /// index its photon had in `photons` (the dumps name photons by emission order).
    ///
    /// The tree is built by [`PhotonMap::build`] itself, so the debugger's tree is the
    /// renderer's, node for node: median selection moves photons with equal coordinates
    /// (photons on one wall share one) in an order that could differ for another element
    /// type. The order is recovered afterwards from the records; photons whose records
    /// are identical, which no estimate can tell apart, get their indices in heap order.
    pub fn build_with_order(photons: Vec<Photon>) -> (PhotonMap, Vec<u32>) {
        Self::build_with_order_until(photons, &|| false)
    }

    /// [`PhotonMap::build_with_order`], giving up (an empty map and order) as soon as
    /// `stop` says so.
    pub fn build_with_order_until(
        photons: Vec<Photon>,
        stop: &(dyn Fn() -> bool + Sync),
    ) -> (PhotonMap, Vec<u32>) {
        let mut index: std::collections::HashMap<[u32; 5], Vec<u32>> =
            std::collections::HashMap::with_capacity(photons.len());
        for (i, p) in photons.iter().enumerate() {
            if i.is_multiple_of(1 << 16) && stop() {
                return (PhotonMap::default(), Vec::new());
            }
            index.entry(p.identity()).or_default().push(i as u32);
        }
        for v in index.values_mut() {
            v.reverse();
        }
        let map = Self::build_until(photons, stop);
        if stop() {
            return (PhotonMap::default(), Vec::new());
        }
        let order = map
            .photons
            .iter()
            .map(|p| {
                index
                    .get_mut(&p.identity())
                    .and_then(|v| v.pop())
                    .unwrap_or(u32::MAX)
            })
            .collect();
        (map, order)
    }

    /// Number of photons.
    pub fn len(&self) -> usize {
        self.photons.len()
    }

    /// Whether the map holds no photon.
    pub fn is_empty(&self) -> bool {
        self.photons.is_empty()
    }

    /// The photons in heap order.
    pub fn photons(&self) -> &[Photon] {
        &self.photons
    }

    /// The photon at heap index `i`.
    #[inline]
    pub fn get(&self, i: u32) -> &Photon {
        &self.photons[i as usize]
    }

    /// Bounding box of the photons (the root's cell).
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// Number of levels (0 for an empty map).
    pub fn depth(&self) -> u32 {
        usize::BITS - self.photons.len().leading_zeros()
    }

    /// Bytes used by the photon records.
    pub fn memory_bytes(&self) -> usize {
        self.photons.len() * std::mem::size_of::<Photon>()
    }

    /// Every node in heap order, with its depth, split and cell.
    pub fn nodes(&self) -> Vec<NodeInfo> {
        self.nodes_above(u32::MAX)
    }

    /// The nodes of the levels above `depth` (depth 0 is the root), in heap order: the
    /// first 2^depth − 1 nodes, since the heap is breadth-first. The pictures, which
    /// draw a few levels, use it instead of [`PhotonMap::nodes`] to stay small.
    pub fn nodes_above(&self, depth: u32) -> Vec<NodeInfo> {
        let count = if depth >= 63 {
            self.photons.len()
        } else {
            self.photons.len().min((1usize << depth) - 1)
        };
        let mut out = Vec::with_capacity(count);
        let mut cells = vec![Aabb::EMPTY; self.photons.len().min(2 * count + 1)];
        for i in 0..count {
            let cell = if i == 0 { self.bounds } else { cells[i] };
            let ph = &self.photons[i];
            let axis = ph.axis();
            let has_children = 2 * i + 1 < self.photons.len();
            let split = coord(&ph.pos, if axis == LEAF { 0 } else { axis });
            if has_children {
                let (mut lo, mut hi) = (cell, cell);
                lo.max[axis as usize] = split;
                hi.min[axis as usize] = split;
                cells[2 * i + 1] = lo;
                if 2 * i + 2 < self.photons.len() {
                    cells[2 * i + 2] = hi;
                }
            }
            out.push(NodeInfo {
                index: i as u32,
                depth: depth_of(i),
                axis: has_children.then_some(axis),
                split,
                cell,
            });
        }
        out
    }
}

/// The balanced heap as it is (the run cache keeps maps so: nothing is balanced again).
impl crate::persist::Persist for PhotonMap {
    fn put(&self, w: &mut crate::persist::Writer) {
        self.photons.put(w);
        self.bounds.put(w);
    }
    fn take(r: &mut crate::persist::Reader) -> Option<Self> {
        Some(PhotonMap {
            photons: Vec::take(r)?,
            bounds: Aabb::take(r)?,
        })
    }
}
