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

use super::stored::{Photon, LEAF};
use crate::geometry::Aabb;
use crate::record::Bound;
use glam::Vec3;
use rayon::prelude::*;

/// Subsets larger than this are balanced on two threads.
const PARALLEL_BALANCE: usize = 1 << 15;

/// Subtrees with at most this many levels are searched by reading all their nodes
/// (when no recorder is attached).
///
/// In the heap order the nodes of a subtree that lie on one level are neighbours in
/// memory: the 2^k descendants k levels below node i are the nodes
/// (i + 1)·2^k − 1 … (i + 1)·2^k + 2^k − 2. Near the leaves, where the pruning tests
/// seldom skip anything, reading such a subtree run by run costs fewer cache misses
/// and mispredicted branches than walking it node by node.
const SCAN_LEVELS: u32 = 4;

/// A found photon: its heap index and squared distance to the query point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Neighbor {
    /// Squared distance to the query point.
    pub d2: f32,
    /// Index of the photon in the map's heap array.
    pub index: u32,
}

/// Why a photon within reach was not taken.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Reject {
    /// It arrived from behind the query surface (ω_i · n ≤ 0).
    Behind,
    /// Its surface normal disagrees with the query's.
    Normal,
    /// The estimate does not use its class (direct or caustic photons in the jensen
    /// method's indirect estimate).
    Excluded,
}

impl Reject {
    /// Short name for dumps.
    pub fn name(self) -> &'static str {
        match self {
            Reject::Behind => "behind",
            Reject::Normal => "normal",
            Reject::Excluded => "excluded",
        }
    }
}

/// The outcome of a search.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Found {
    /// Squared radius of the gather disc.
    pub r2: f32,
    /// The limit that set it.
    pub bound: Bound,
    /// Photons found.
    pub count: usize,
}

/// What happened to one photon the search looked at.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Consider {
    /// Not closer than the current radius.
    Outside,
    /// Within the radius but refused by the caller's test.
    Rejected(Reject),
    /// Added to the heap.
    Inserted,
    /// Added to the full heap, evicting the farthest photon held.
    Evicting(Neighbor),
}

/// Observes a kd-tree search step by step (for `photonscope query`, and for explain's
/// count of evicted photons). The default methods do nothing and [`NoSearchRecord`]
/// compiles to nothing.
pub trait SearchRecorder {
    /// Whether anything is recorded.
    const ENABLED: bool = false;
    /// Whether the search walks the book's order (Jensen's `locate_photons`: near
    /// child, far child if its plane distance² is below d², then the node's own photon)
    /// instead of the renderer's nearest-first search. Both find the same photons.
    const BOOK_ORDER: bool = false;
    /// An interior node was entered: its split, the query's signed distance to the
    /// plane, and whether the left child is searched first.
    fn visit(
        &mut self,
        _node: u32,
        _depth: u32,
        _axis: u8,
        _split: f32,
        _delta: f32,
        _left_first: bool,
    ) {
    }
    /// The far child `node` was kept for later with the lower bound `d2` of its squared
    /// distance (the plane distance in the book's order, the distance to the child's
    /// cell in the renderer's).
    fn defer(&mut self, _node: u32, _d2: f32) {}
    /// A subtree was skipped: its squared distance bound was not below the squared
    /// radius. In the renderer's order the parent's photon is skipped with it.
    fn prune(&mut self, _node: u32, _delta2: f32, _r2: f32) {}
    /// The book's order only: back from the near child, the far child `node` is
    /// searched after all, its plane distance² `delta2` being below the squared radius
    /// `r2` as the near child's search left it.
    fn resume(&mut self, _node: u32, _delta2: f32, _r2: f32) {}
    /// The renderer's order reads the subtree of `node` level by level (its last
    /// `SCAN_LEVELS` levels) instead of walking it; the photons follow as `consider`s.
    fn scan(&mut self, _node: u32) {}
    /// A photon was tested; `r2` is the squared radius after the test.
    fn consider(&mut self, _node: u32, _d2: f32, _outcome: Consider, _r2: f32) {}
}

/// The recorder that records nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoSearchRecord;
impl SearchRecorder for NoSearchRecord {}

/// A max-heap of at most `cap` neighbours, keyed by squared distance, and the scratch
/// memory of the search that fills it (reused from one search to the next).
#[derive(Clone, Debug, Default)]
pub struct NearestHeap {
    items: Vec<Neighbor>,
    cap: usize,
    /// The search's deferred far children, kept here to be reused by the next search.
    deferred: Vec<Deferred>,
}

impl NearestHeap {
    /// An empty heap.
    pub fn new() -> Self {
        Self::default()
    }

    fn reset(&mut self, cap: usize) {
        self.items.clear();
        self.cap = cap;
        if self.items.capacity() < cap {
            self.items.reserve(cap);
        }
    }

    /// The neighbours held, in heap order (not sorted).
    pub fn as_slice(&self) -> &[Neighbor] {
        &self.items
    }

    /// The neighbours held, nearest first (ties by heap index).
    pub fn sorted(&self) -> Vec<Neighbor> {
        let mut v = self.items.clone();
        v.sort_by(|a, b| a.d2.total_cmp(&b.d2).then(a.index.cmp(&b.index)));
        v
    }

    /// Number held.
    pub fn len(&self) -> usize {
        self.items.len()
    }

    /// Whether none is held.
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    #[inline]
    fn max_d2(&self) -> f32 {
        self.items[0].d2
    }

    /// Adds `nb`; when full, it replaces the farthest (the caller checked it is nearer),
    /// which is returned.
    ///
    /// As in Jensen's `locate_photons`, the heap is only a heap once it is full: until
    /// then photons are appended unordered (nothing needs the farthest one before the
    /// radius can shrink), and the n-th arrival builds the heap in one O(n) pass.
    #[inline]
    fn push(&mut self, nb: Neighbor) -> Option<Neighbor> {
        if self.items.len() + 1 < self.cap {
            self.items.push(nb);
            None
        } else if self.items.len() < self.cap {
            self.items.push(nb);
            self.heapify();
            None
        } else {
            let evicted = self.items[0];
            sift_down(&mut self.items, 0, nb);
            Some(evicted)
        }
    }

    /// Makes the held neighbours a max-heap (Floyd's bottom-up construction).
    fn heapify(&mut self) {
        let len = self.items.len();
        for i in (0..len / 2).rev() {
            let nb = self.items[i];
            sift_down(&mut self.items, i, nb);
        }
    }
}

/// Puts `nb` into the hole at `top` of a max-heap whose subtrees below `top` are heaps.
///
/// Bottom-up (Wegener): the hole first sinks all the way to a leaf along the larger
/// children, which move up, and `nb` then climbs from there to its place. Where `nb`
/// belongs is usually near the bottom (most of a heap is there), so the climb is
/// short, and the way down needs no test against `nb`: the choice between two
/// children is the only comparison, which the compiler turns into a conditional move
/// instead of a branch that mispredicts half of the time.
#[inline]
fn sift_down(items: &mut [Neighbor], top: usize, nb: Neighbor) {
    let len = items.len();
    let mut i = top;
    loop {
        let l = 2 * i + 1;
        if l >= len {
            break;
        }
        let r = l + 1;
        let c = l + usize::from(r < len && items[r].d2 > items[l].d2);
        items[i] = items[c];
        i = c;
    }
    while i > top {
        let parent = (i - 1) / 2;
        if items[parent].d2 >= nb.d2 {
            break;
        }
        items[i] = items[parent];
        i = parent;
    }
    items[i] = nb;
}

/// One node of the tree as the stage dumps draw it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NodeInfo {
    /// Heap index.
    pub index: u32,
    /// Depth (the root is 0).
    pub depth: u32,
    /// Split axis, `None` for a node without children.
    pub axis: Option<u8>,
    /// The photon's coordinate along the split axis (the splitting plane).
    pub split: f32,
    /// The node's cell: the region of space its subtree covers.
    pub cell: Aabb,
}

/// A far child deferred by the search.
#[derive(Clone, Copy, Debug, Default)]
struct Deferred {
    node: u32,
    /// Lower bound of the squared distance from the query to the child's cell.
    d2: f32,
    /// Offsets from the query to the cell along x, y and z (0 inside its slab).
    off: [f32; 3],
}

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

#[inline]
fn coord(p: &[f32; 3], axis: u8) -> f32 {
    match axis {
        0 => p[0],
        1 => p[1],
        _ => p[2],
    }
}

/// Size of the left subtree of a complete (left-balanced) binary tree of `m` nodes.
pub fn left_subtree_size(m: usize) -> usize {
    if m <= 1 {
        return 0;
    }
    let levels = usize::BITS - m.leading_zeros(); // floor(log2 m) + 1
    let full = (1usize << (levels - 1)) - 1; // nodes above the last level
    let last = m - full; // nodes on the last level
    let half = 1usize << (levels - 2); // last-level slots under the left child
    (full - 1) / 2 + last.min(half)
}

/// Arranges `items` so that each subtree is contiguous with its root at
/// `left_subtree_size(len)`, choosing the split axis from the cell `cell`.
/// Subtrees at least this large look at the stop condition before they are balanced.
const STOP_CHECK: usize = 1 << 12;

fn balance<T: Send>(
    items: &mut [T],
    cell: Aabb,
    pos: &(impl Fn(&T) -> [f32; 3] + Sync),
    set_axis: &(impl Fn(&mut T, u8) + Sync),
    stop: &(dyn Fn() -> bool + Sync),
) {
    let m = items.len();
    if m == 0 || (m >= STOP_CHECK && stop()) {
        return;
    }
    if m == 1 {
        set_axis(&mut items[0], LEAF);
        return;
    }
    let axis = cell.longest_axis() as u8;
    if m <= 3 {
        // A node with one or two leaves (half of all the calls): order them along the
        // axis by hand; the node is item 1 either way.
        let a = axis as usize;
        if pos(&items[1])[a] < pos(&items[0])[a] {
            items.swap(0, 1);
        }
        if m == 3 {
            if pos(&items[2])[a] < pos(&items[1])[a] {
                items.swap(1, 2);
            }
            if pos(&items[1])[a] < pos(&items[0])[a] {
                items.swap(0, 1);
            }
            set_axis(&mut items[2], LEAF);
        }
        set_axis(&mut items[0], LEAF);
        set_axis(&mut items[1], axis);
        return;
    }
    let l = left_subtree_size(m);
    // One comparator per axis, so that the comparison does not branch on the axis.
    match axis {
        0 => items.select_nth_unstable_by(l, |a, b| pos(a)[0].total_cmp(&pos(b)[0])),
        1 => items.select_nth_unstable_by(l, |a, b| pos(a)[1].total_cmp(&pos(b)[1])),
        _ => items.select_nth_unstable_by(l, |a, b| pos(a)[2].total_cmp(&pos(b)[2])),
    };
    set_axis(&mut items[l], axis);
    let split = coord(&pos(&items[l]), axis);
    let (mut lo_cell, mut hi_cell) = (cell, cell);
    lo_cell.max[axis as usize] = split;
    hi_cell.min[axis as usize] = split;
    let (left, rest) = items.split_at_mut(l);
    let right = &mut rest[1..];
    if m > PARALLEL_BALANCE {
        rayon::join(
            || balance(left, lo_cell, pos, set_axis, stop),
            || balance(right, hi_cell, pos, set_axis, stop),
        );
    } else {
        balance(left, lo_cell, pos, set_axis, stop);
        balance(right, hi_cell, pos, set_axis, stop);
    }
}

/// Copies the subtree-contiguous arrangement into heap order.
fn to_heap<T: Copy>(items: &[T], heap: &mut [T], node: usize) {
    let m = items.len();
    if m == 0 {
        return;
    }
    let l = left_subtree_size(m);
    heap[node] = items[l];
    to_heap(&items[..l], heap, 2 * node + 1);
    to_heap(&items[l + 1..], heap, 2 * node + 2);
}

/// The subtree-contiguous arrangement in heap order: [`to_heap`], with the two
/// subtrees of the root copied on two threads when there are threads to spare.
///
/// Each subtree is first put into heap order of its own; level k of the left subtree
/// and then level k of the right one make level k + 1 of the whole heap (the nodes of a
/// level are consecutive in the heap, left subtree first).
fn heap_order<T: Copy + Send + Sync>(items: &[T]) -> Vec<T> {
    let whole = |items: &[T]| {
        let mut heap = items.to_vec();
        to_heap(items, &mut heap, 0);
        heap
    };
    let n = items.len();
    if n <= 2 * PARALLEL_BALANCE || rayon::current_num_threads() < 2 {
        return whole(items);
    }
    let l = left_subtree_size(n);
    let (left, right) = rayon::join(|| whole(&items[..l]), || whole(&items[l + 1..]));
    let mut heap = Vec::with_capacity(n);
    heap.push(items[l]);
    let (mut start, mut width) = (0usize, 1usize);
    // The right subtree has no more levels than the left one.
    while start < left.len() {
        heap.extend_from_slice(&left[start..(start + width).min(left.len())]);
        if start < right.len() {
            heap.extend_from_slice(&right[start..(start + width).min(right.len())]);
        }
        start += width;
        width *= 2;
    }
    heap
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::record::PhotonFlags;
    use crate::rng::{Sampler, Stream};

    #[test]
    fn left_subtree_sizes_make_complete_trees() {
        assert_eq!(left_subtree_size(1), 0);
        assert_eq!(left_subtree_size(2), 1);
        assert_eq!(left_subtree_size(3), 1);
        assert_eq!(left_subtree_size(4), 2);
        assert_eq!(left_subtree_size(5), 3);
        assert_eq!(left_subtree_size(6), 3);
        assert_eq!(left_subtree_size(7), 3);
        assert_eq!(left_subtree_size(8), 4);
        assert_eq!(left_subtree_size(12), 7);
    }

    #[test]
    fn heap_order_on_two_threads_is_the_serial_one() {
        let pool = crate::pool::pool(Some(2)).unwrap();
        for n in [
            0usize, 1, 2, 3, 65_536, 65_537, 100_000, 131_071, 131_072, 200_003,
        ] {
            let items: Vec<u32> = (0..n as u32).collect();
            let mut serial = items.clone();
            to_heap(&items, &mut serial, 0);
            assert_eq!(pool.install(|| heap_order(&items)), serial, "n = {n}");
        }
    }

    #[test]
    fn heap_order_respects_splits() {
        let mut s = Sampler::new(5, Stream::Pixel, 0, 0);
        let photons: Vec<Photon> = (0..1000)
            .map(|_| {
                let p = Vec3::new(s.next_f32(), s.next_f32() * 3.0, s.next_f32());
                Photon::new(p, Vec3::ONE, Vec3::Z, Vec3::Z, PhotonFlags::default())
            })
            .collect();
        let map = PhotonMap::build(photons);
        for node in map.nodes() {
            let p = map.get(node.index).position();
            assert!(p.cmpge(node.cell.min).all() && p.cmple(node.cell.max).all());
            if let Some(a) = node.axis {
                let i = node.index as usize;
                assert!(map.get((2 * i + 1) as u32).pos[a as usize] <= node.split);
                if 2 * i + 2 < map.len() {
                    assert!(map.get((2 * i + 2) as u32).pos[a as usize] >= node.split);
                }
            }
        }
        assert_eq!(map.depth(), 10);
    }
}
