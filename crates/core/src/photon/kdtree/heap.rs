//! The candidates of a search: a bounded max-heap of neighbours keyed by squared
//! distance, with the scratch memory the search reuses.

use super::search::Deferred;

/// A found photon: its heap index and squared distance to the query point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Neighbor {
    /// Squared distance to the query point.
    pub d2: f32,
    /// Index of the photon in the map's heap array.
    pub index: u32,
}

/// A max-heap of at most `cap` neighbours, keyed by squared distance, and the scratch
/// memory of the search that fills it (reused from one search to the next).
#[derive(Clone, Debug, Default)]
pub struct NearestHeap {
    items: Vec<Neighbor>,
    cap: usize,
    /// The search's deferred far children, kept here to be reused by the next search.
    pub(super) deferred: Vec<Deferred>,
}

impl NearestHeap {
    /// An empty heap.
    pub fn new() -> Self {
        Self::default()
    }

    pub(super) fn reset(&mut self, cap: usize) {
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
    pub(super) fn max_d2(&self) -> f32 {
        self.items[0].d2
    }

    /// Adds `nb`; when full, it replaces the farthest (the caller checked it is nearer),
    /// which is returned.
    ///
    /// As in Jensen's `locate_photons`, the heap is only a heap once it is full: until
    /// then photons are appended unordered (nothing needs the farthest one before the
    /// radius can shrink), and the n-th arrival builds the heap in one O(n) pass.
    #[inline]
    pub(super) fn push(&mut self, nb: Neighbor) -> Option<Neighbor> {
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
