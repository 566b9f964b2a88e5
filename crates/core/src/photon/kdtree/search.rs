//! The n-nearest search of the photon map ([`PhotonMap::locate`]): the renderer's
//! search (nearest deferred cell first, the last levels read in runs) and the book's
//! recursion for a recorder that asks for it.

use super::heap::{NearestHeap, Neighbor};
use super::recorder::{Consider, Found, Reject, SearchRecorder};
use super::{depth_of, PhotonMap};
use crate::photon::stored::Photon;
use crate::record::Bound;
use glam::Vec3;

/// Subtrees with at most this many levels are searched by reading all their nodes
/// (when no recorder is attached).
///
/// In the heap order the nodes of a subtree that lie on one level are neighbours in
/// memory: the 2^k descendants k levels below node i are the nodes
/// (i + 1)·2^k − 1 … (i + 1)·2^k + 2^k − 2. Near the leaves, where the pruning tests
/// seldom skip anything, reading such a subtree run by run costs fewer cache misses
/// and mispredicted branches than walking it node by node.
const SCAN_LEVELS: u32 = 4;

/// A far child deferred by the search.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Deferred {
    node: u32,
    /// Lower bound of the squared distance from the query to the child's cell.
    d2: f32,
    /// Offsets from the query to the cell along x, y and z (0 inside its slab).
    off: [f32; 3],
}

impl PhotonMap {
    /// Finds the at most `n` nearest photons within squared radius `max_r2` of `p` that
    /// `accept` does not reject, into `heap`.
    ///
    /// The search (Jensen's `locate_photons`, written as a loop with an explicit stack
    /// of deferred far children) goes down to the near child first, so that the radius
    /// shrinks early, and defers the far child with a lower bound of its squared
    /// distance; a deferred child whose bound is not below the current squared radius
    /// is skipped when popped.
    ///
    /// Departures from Jensen, when no recorder is attached (the photons found are the
    /// same; `tests/kdtree.rs` checks both against brute force):
    /// - the bound is the squared distance from `p` to the far child's whole cell, kept
    ///   one axis at a time (Arya and Mount's incremental distance: crossing a plane on
    ///   axis a replaces the cell's offset along a by the distance to that plane), not
    ///   only to the splitting plane, so more subtrees are skipped;
    /// - a node's own photon, which lies on its far child's cell, is taken when the
    ///   node's far child is popped (after the near subtree, when the radius has
    ///   shrunk; Jensen takes it after both subtrees), or skipped with the far child;
    /// - the deferred cells are kept sorted by that bound and the nearest is searched
    ///   next (Jensen pops the last one deferred): when the maximum radius is much
    ///   larger than the n-th distance, as the renderer's is, the first n photons found
    ///   are near ones, and far fewer are taken only to be evicted again; once the
    ///   nearest deferred cell is out of reach the search is over;
    /// - subtrees of at most `SCAN_LEVELS` (4) levels are read run by run instead of
    ///   walked.
    ///
    /// A recorder whose `BOOK_ORDER` is set (`photonscope query --order book`) gets the
    /// book's recursion instead (near child, far child if δ² < d², the node's own photon
    /// last), so that what it shows is the algorithm of the book step by step; any
    /// other recorder watches the renderer's own search.
    #[inline]
    pub fn locate<A, S>(
        &self,
        p: Vec3,
        n: usize,
        max_r2: f32,
        accept: A,
        heap: &mut NearestHeap,
        rec: &mut S,
    ) -> Found
    where
        A: FnMut(&Photon) -> Option<Reject>,
        S: SearchRecorder,
    {
        heap.reset(n);
        if !self.photons.is_empty() && n > 0 {
            // The deferred far children live in the heap's scratch memory between searches.
            let mut stack = std::mem::take(&mut heap.deferred);
            stack.clear();
            let mut search = Search {
                photons: self.photons.as_slice(),
                q: p.to_array(),
                n,
                r2: max_r2,
                accept,
                heap: &mut *heap,
                rec,
            };
            if S::BOOK_ORDER {
                search.book_order(0);
            } else {
                search.nearest_first(&mut stack);
            }
            heap.deferred = stack;
        }
        let full = n > 0 && heap.len() >= n;
        Found {
            r2: if full { heap.max_d2() } else { max_r2 },
            bound: if full { Bound::Count } else { Bound::Radius },
            count: heap.len(),
        }
    }
}

/// The state of one search: the query, the current squared radius r², the heap of
/// the photons held, the caller's test and the recorder.
struct Search<'a, A, S> {
    photons: &'a [Photon],
    q: [f32; 3],
    n: usize,
    r2: f32,
    accept: A,
    heap: &'a mut NearestHeap,
    rec: &'a mut S,
}

impl<A, S> Search<'_, A, S>
where
    A: FnMut(&Photon) -> Option<Reject>,
    S: SearchRecorder,
{
    /// The renderer's search (see [`PhotonMap::locate`]): down to the near child, the
    /// far cells deferred nearest first, the last levels read in runs.
    #[inline(always)]
    fn nearest_first(&mut self, stack: &mut Vec<Deferred>) {
        let len = self.photons.len();
        let levels = usize::BITS - len.leading_zeros();
        let scan_from = if levels > SCAN_LEVELS {
            (1usize << (levels - SCAN_LEVELS)) - 1
        } else {
            0
        };
        let mut i = 0usize;
        // The offsets from q to the current node's cell along each axis.
        let mut off = [0.0f32; 3];
        'search: loop {
            if i >= scan_from {
                self.scan(i);
            } else if let Some(near) = self.descend(i, off, stack) {
                i = near;
                continue;
            }
            while let Some(d) = stack.pop() {
                if d.d2 >= self.r2 {
                    // The nearest deferred cell is out of reach, so are the others.
                    if S::ENABLED {
                        self.rec.prune(d.node, d.d2, self.r2);
                        for rest in stack.iter().rev() {
                            self.rec.prune(rest.node, rest.d2, self.r2);
                        }
                    }
                    break;
                }
                // The node whose far child this is (see `descend`).
                self.consider((d.node as usize - 1) / 2);
                if d.node as usize >= len {
                    continue;
                }
                if d.d2 >= self.r2 {
                    if S::ENABLED {
                        self.rec.prune(d.node, d.d2, self.r2);
                    }
                    continue;
                }
                i = d.node as usize;
                off = d.off;
                continue 'search;
            }
            break;
        }
    }

    /// Reads the subtree of node `i` (at most `SCAN_LEVELS` levels): its nodes lie in
    /// one short run per level, read in order (see `SCAN_LEVELS`).
    #[inline(always)]
    fn scan(&mut self, i: usize) {
        if S::ENABLED {
            self.rec.scan(i as u32);
        }
        let len = self.photons.len();
        let (mut lo, mut width) = (i, 1usize);
        while lo < len {
            for j in lo..(lo + width).min(len) {
                self.consider(j);
            }
            lo = 2 * lo + 1;
            width *= 2;
        }
    }

    /// At interior node `i`, whose cell is `off` away from q along each axis: defers
    /// the far child (with the node's photon) when its cell is within reach, and
    /// returns the near child to go on with, if there is one.
    #[inline(always)]
    fn descend(&mut self, i: usize, off: [f32; 3], stack: &mut Vec<Deferred>) -> Option<usize> {
        let len = self.photons.len();
        let ph = &self.photons[i];
        let child = 2 * i + 1;
        if child >= len {
            self.consider(i);
            return None;
        }
        // Interior nodes have axis 0, 1 or 2; `min` avoids a branch.
        let a = (ph.axis() as usize).min(2);
        let split = ph.pos[a];
        let delta = self.q[a] - split;
        let (near, far) = if delta > 0.0 {
            (child + 1, child)
        } else {
            (child, child + 1)
        };
        if S::ENABLED {
            self.rec
                .visit(i as u32, depth_of(i), ph.axis(), split, delta, delta <= 0.0);
        }
        // The far cell lies across the plane: along `a` its offset is the distance to
        // the plane, along the other axes that of this cell. Its squared distance is
        // summed like a photon's (x, then y, then z), so that no photon of the cell can
        // come out nearer by rounding.
        let mut far_off = off;
        far_off[a] = delta;
        let far_d2 = far_off[0] * far_off[0] + far_off[1] * far_off[1] + far_off[2] * far_off[2];
        // The node's photon lies on the far cell's boundary, so it is no nearer than the
        // cell: the node is deferred with its far child and taken when the near subtree
        // is done (when the radius has shrunk), or dropped with it.
        if far_d2 < self.r2 {
            // The deferred cells are kept sorted, nearest on top, so that the search
            // goes on with the nearest one. A new cell, one level deeper than the ones
            // below it, is usually the nearest and goes on top at once.
            let d = Deferred {
                node: far as u32,
                d2: far_d2,
                off: far_off,
            };
            let mut j = stack.len();
            stack.push(d);
            while j > 0 && stack[j - 1].d2 < far_d2 {
                stack[j] = stack[j - 1];
                j -= 1;
            }
            stack[j] = d;
            if S::ENABLED {
                self.rec.defer(far as u32, far_d2);
            }
        } else if S::ENABLED {
            self.rec.prune(far as u32, far_d2, self.r2);
        }
        (near < len).then_some(near)
    }

    /// Jensen's `locate_photons` as the book writes it (Jensen 2001, section 6.3), a
    /// recursion over heap indices: at an interior node, δ is the query's signed
    /// distance to the splitting plane; the near child (left when δ < 0) is searched
    /// first, then the far child only if δ² < d², with d² as the near child's search
    /// left it; the node's own photon is tested last. The book's indices start at 1
    /// (children 2p, 2p + 1); the heap here starts at 0 (children 2i + 1, 2i + 2), so
    /// an interior node is one with 2i + 1 < N, and a last interior node without a
    /// right child has no far side when the query is left of its plane.
    fn book_order(&mut self, i: usize) {
        let len = self.photons.len();
        let child = 2 * i + 1;
        if child < len {
            let ph = &self.photons[i];
            let a = (ph.axis() as usize).min(2);
            let split = ph.pos[a];
            let delta = self.q[a] - split;
            let left_first = delta < 0.0;
            let (near, far) = if left_first {
                (child, child + 1)
            } else {
                (child + 1, child)
            };
            self.rec
                .visit(i as u32, depth_of(i), ph.axis(), split, delta, left_first);
            let delta2 = delta * delta;
            if far < len {
                // Not a step of the book's: the far child waits on the recursion's
                // stack while the near subtree is searched; recorded to show it.
                self.rec.defer(far as u32, delta2);
            }
            if near < len {
                self.book_order(near);
            }
            if far < len {
                // d² as the near child's search left it.
                if delta2 < self.r2 {
                    self.rec.resume(far as u32, delta2, self.r2);
                    self.book_order(far);
                } else {
                    self.rec.prune(far as u32, delta2, self.r2);
                }
            }
        }
        self.consider(i);
    }

    /// Tests the photon at heap index `i`: within r², admitted by the caller, into the
    /// heap (r² shrinks to the farthest held once n are held).
    #[inline(always)]
    fn consider(&mut self, i: usize) {
        let ph = &self.photons[i];
        let dx = ph.pos[0] - self.q[0];
        let dy = ph.pos[1] - self.q[1];
        let dz = ph.pos[2] - self.q[2];
        let d2 = dx * dx + dy * dy + dz * dz;
        if d2 >= self.r2 {
            if S::ENABLED {
                self.rec.consider(i as u32, d2, Consider::Outside, self.r2);
            }
            return;
        }
        if let Some(why) = (self.accept)(ph) {
            if S::ENABLED {
                self.rec
                    .consider(i as u32, d2, Consider::Rejected(why), self.r2);
            }
            return;
        }
        let evicted = self.heap.push(Neighbor {
            d2,
            index: i as u32,
        });
        if self.heap.len() >= self.n {
            self.r2 = self.heap.max_d2();
        }
        if S::ENABLED {
            let outcome = match evicted {
                Some(e) => Consider::Evicting(e),
                None => Consider::Inserted,
            };
            self.rec.consider(i as u32, d2, outcome, self.r2);
        }
    }
}
