//! Balancing: Jensen's left-balanced median split, on two threads for large subsets,
//! and the copy of the subtree-contiguous arrangement into heap order.

use crate::geometry::Aabb;
use crate::photon::stored::LEAF;

/// Subsets larger than this are balanced on two threads.
const PARALLEL_BALANCE: usize = 1 << 15;

/// Coordinate `axis` of a position.
#[inline]
pub(super) fn coord(p: &[f32; 3], axis: u8) -> f32 {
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

/// Subtrees at least this large look at the stop condition before they are balanced.
const STOP_CHECK: usize = 1 << 12;

/// Arranges `items` so that each subtree is contiguous with its root at
/// `left_subtree_size(len)`, choosing the split axis from the cell `cell`.
pub(super) fn balance<T: Send>(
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
pub(super) fn heap_order<T: Copy + Send + Sync>(items: &[T]) -> Vec<T> {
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

#[cfg(test)]
mod tests {
    use super::super::PhotonMap;
    use super::*;
    use crate::photon::stored::Photon;
    use crate::record::PhotonFlags;
    use crate::rng::{Sampler, Stream};
    use glam::Vec3;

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
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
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
