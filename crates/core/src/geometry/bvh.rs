//! A bounding volume hierarchy over the finite primitives, built with the surface area
//! heuristic (binned, as in Wald 2007) and flattened in depth-first order.
//!
//! An interior node's left child follows it in the array; its right child's index is
//! stored. A ray visits the child nearer to its origin along the split axis first, so
//! the nearest hit usually shrinks `t_max` before the far child is opened.

use super::{Aabb, Ray, Shape};
use glam::Vec3;

const BINS: usize = 16;
const MAX_LEAF: usize = 4;
/// Cost of visiting a node relative to one primitive test, for the SAH.
const TRAVERSAL_COST: f32 = 1.0;

#[derive(Clone, Copy, Debug)]
struct Node {
    bounds: Aabb,
    /// Leaf: first primitive. Interior: index of the right child.
    offset: u32,
    /// Number of primitives; 0 for an interior node.
    count: u16,
    /// Split axis of an interior node.
    axis: u8,
}

/// The hierarchy; it refers to primitives by their index in the reordered array that
/// [`Bvh::build`] returns.
#[derive(Clone, Debug, Default)]
pub struct Bvh {
    nodes: Vec<Node>,
}

struct Item {
    bounds: Aabb,
    centroid: Vec3,
    index: u32,
}

/// Entries of the traversal stack: one per level, at most.
const STACK: usize = 64;

/// Depth from which the build splits at the median only (see `build_node`).
const MEDIAN_FROM_DEPTH: usize = STACK - 34;

impl Bvh {
    /// Builds the hierarchy; also returns the order in which the caller must store the
    /// shapes (leaves refer to contiguous runs of it).
    pub fn build(shapes: &[Shape]) -> (Bvh, Vec<u32>) {
        let mut items: Vec<Item> = shapes
            .iter()
            .enumerate()
            .map(|(i, s)| {
                let bounds = s.bounds();
                Item {
                    bounds,
                    centroid: bounds.center(),
                    index: i as u32,
                }
            })
            .collect();
        let mut bvh = Bvh {
            nodes: Vec::with_capacity(2 * shapes.len().max(1)),
        };
        if !items.is_empty() {
            bvh.build_node(&mut items, 0, 0);
        }
        let order = items.iter().map(|it| it.index).collect();
        (bvh, order)
    }

    /// Builds the node for `items` at `depth`. From [`MEDIAN_FROM_DEPTH`] on, every
    /// split is at the median, which halves the items: the tree is then at most
    /// MEDIAN_FROM_DEPTH + 32 levels deep for any u32 count of shapes, which bounds the
    /// traversal stack ([`STACK`]) whatever the input.
    fn build_node(&mut self, items: &mut [Item], first: usize, depth: usize) -> usize {
        let bounds = items.iter().fold(Aabb::EMPTY, |b, it| b.union(it.bounds));
        let me = self.nodes.len();
        self.nodes.push(Node {
            bounds,
            offset: first as u32,
            count: items.len() as u16,
            axis: 0,
        });
        if items.len() <= MAX_LEAF.min(2) {
            return me;
        }
        let cb = items
            .iter()
            .fold(Aabb::EMPTY, |b, it| b.with_point(it.centroid));
        let axis = cb.longest_axis();
        let (lo, hi) = (cb.min[axis], cb.max[axis]);
        if hi <= lo {
            // All centroids coincide: no split can separate them.
            if items.len() <= u16::MAX as usize {
                return me;
            }
        }
        let split = if hi > lo && depth < MEDIAN_FROM_DEPTH {
            self.sah_split(items, axis, lo, hi, bounds)
        } else {
            None
        };
        let mid = match split {
            Some(bin) => {
                let scale = BINS as f32 / (hi - lo);
                partition(items, |it| bin_of(it.centroid[axis], lo, scale) <= bin)
            }
            None if items.len() <= MAX_LEAF && depth < MEDIAN_FROM_DEPTH => return me,
            None => {
                // SAH prefers a leaf but the leaf would be too large: split at the median.
                let m = items.len() / 2;
                items.select_nth_unstable_by(m, |a, b| {
                    a.centroid[axis].total_cmp(&b.centroid[axis])
                });
                m
            }
        };
        let mid = if mid == 0 || mid == items.len() {
            items.len() / 2
        } else {
            mid
        };
        let (left, right) = items.split_at_mut(mid);
        self.build_node(left, first, depth + 1);
        let r = self.build_node(right, first + mid, depth + 1);
        self.nodes[me].offset = r as u32;
        self.nodes[me].count = 0;
        self.nodes[me].axis = axis as u8;
        me
    }

    /// The bin after which to split, or `None` when a leaf is cheaper.
    fn sah_split(
        &self,
        items: &[Item],
        axis: usize,
        lo: f32,
        hi: f32,
        bounds: Aabb,
    ) -> Option<usize> {
        let scale = BINS as f32 / (hi - lo);
        let mut bins = [(Aabb::EMPTY, 0usize); BINS];
        for it in items {
            let b = bin_of(it.centroid[axis], lo, scale);
            bins[b].0 = bins[b].0.union(it.bounds);
            bins[b].1 += 1;
        }
        // Sweep from the right to get the area and count of every right part.
        let mut right = [(0.0f32, 0usize); BINS];
        let (mut acc, mut n) = (Aabb::EMPTY, 0);
        for i in (1..BINS).rev() {
            acc = acc.union(bins[i].0);
            n += bins[i].1;
            right[i] = (acc.area(), n);
        }
        let (mut acc, mut n) = (Aabb::EMPTY, 0);
        let mut best = (f32::INFINITY, 0);
        for i in 0..BINS - 1 {
            acc = acc.union(bins[i].0);
            n += bins[i].1;
            let (ra, rn) = right[i + 1];
            if n == 0 || rn == 0 {
                continue;
            }
            let cost = acc.area() * n as f32 + ra * rn as f32;
            if cost < best.0 {
                best = (cost, i);
            }
        }
        let area = bounds.area().max(f32::MIN_POSITIVE);
        let split_cost = TRAVERSAL_COST + best.0 / area;
        let leaf_cost = items.len() as f32;
        (best.0.is_finite() && (split_cost < leaf_cost || items.len() > MAX_LEAF)).then_some(best.1)
    }

    /// Bounds of everything in the hierarchy.
    pub fn bounds(&self) -> Aabb {
        self.nodes.first().map_or(Aabb::EMPTY, |n| n.bounds)
    }

    /// Number of nodes.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// The nearest hit: primitive index, distance, normal, point.
    #[inline]
    pub fn intersect(
        &self,
        shapes: &[Shape],
        ray: &Ray,
        t_max: f32,
    ) -> Option<(usize, f32, Vec3, Vec3)> {
        if self.nodes.is_empty() {
            return None;
        }
        let inv_d = ray.d.recip();
        let neg = [ray.d.x < 0.0, ray.d.y < 0.0, ray.d.z < 0.0];
        let mut best = None;
        let mut t_max = t_max;
        let mut stack = [0u32; STACK];
        let mut sp = 0;
        let mut node = 0usize;
        loop {
            let n = &self.nodes[node];
            if n.bounds.hit(ray, inv_d, t_max).is_some() {
                if n.count > 0 {
                    let first = n.offset as usize;
                    for (k, s) in shapes[first..first + n.count as usize].iter().enumerate() {
                        if let Some((t, ng, p)) = s.intersect(ray, t_max) {
                            t_max = t;
                            best = Some((first + k, t, ng, p));
                        }
                    }
                } else {
                    let (near, far) = if neg[n.axis as usize] {
                        (n.offset as usize, node + 1)
                    } else {
                        (node + 1, n.offset as usize)
                    };
                    stack[sp] = far as u32;
                    sp += 1;
                    node = near;
                    continue;
                }
            }
            if sp == 0 {
                break;
            }
            sp -= 1;
            node = stack[sp] as usize;
        }
        best
    }

    /// Whether any primitive is hit closer than `t_max`.
    #[inline]
    pub fn occluded(&self, shapes: &[Shape], ray: &Ray, t_max: f32) -> bool {
        if self.nodes.is_empty() {
            return false;
        }
        let inv_d = ray.d.recip();
        let mut stack = [0u32; STACK];
        let mut sp = 0;
        let mut node = 0usize;
        loop {
            let n = &self.nodes[node];
            if n.bounds.hit(ray, inv_d, t_max).is_some() {
                if n.count > 0 {
                    let first = n.offset as usize;
                    if shapes[first..first + n.count as usize]
                        .iter()
                        .any(|s| s.intersect(ray, t_max).is_some())
                    {
                        return true;
                    }
                } else {
                    stack[sp] = n.offset;
                    sp += 1;
                    node += 1;
                    continue;
                }
            }
            if sp == 0 {
                return false;
            }
            sp -= 1;
            node = stack[sp] as usize;
        }
    }
}

#[inline]
fn bin_of(x: f32, lo: f32, scale: f32) -> usize {
    (((x - lo) * scale) as usize).min(BINS - 1)
}

/// Moves the items for which `left` holds to the front; returns how many there are.
fn partition(items: &mut [Item], left: impl Fn(&Item) -> bool) -> usize {
    let mut i = 0;
    for j in 0..items.len() {
        if left(&items[j]) {
            items.swap(i, j);
            i += 1;
        }
    }
    i
}

#[cfg(test)]
mod tests {
    use super::super::{Sphere, Triangle};
    use super::*;
    use crate::rng::{Sampler, Stream};

    /// Levels of the tree below `node`.
    fn depth(bvh: &Bvh, node: usize) -> usize {
        let n = &bvh.nodes[node];
        if n.count > 0 {
            1
        } else {
            1 + depth(bvh, node + 1).max(depth(bvh, n.offset as usize))
        }
    }

    #[test]
    fn adversarial_scenes_fit_the_traversal_stack() {
        // Exponentially spaced spheres: the SAH peels one off per level, so without the
        // median fallback the tree would be about 300 levels deep.
        let shapes: Vec<Shape> = (0..300)
            .map(|i| {
                let x = 1.2f32.powi(i);
                Shape::Sphere(Sphere {
                    c: Vec3::new(x, 0.0, 0.0),
                    r: x * 1e-3,
                })
            })
            .collect();
        let (bvh, order) = Bvh::build(&shapes);
        assert!(depth(&bvh, 0) <= STACK, "depth {}", depth(&bvh, 0));
        let sorted: Vec<Shape> = order.iter().map(|&i| shapes[i as usize]).collect();
        // Rays from outside each sphere (far enough that f32 still resolves the hit).
        for i in [0, 7, 60, 120, 200] {
            let x = 1.2f32.powi(i);
            let ray = Ray::new(Vec3::new(x, 0.0, -(x * 1e-2 + 1.0)), Vec3::Z);
            let hit = bvh.intersect(&sorted, &ray, f32::INFINITY);
            assert!(hit.is_some(), "sphere {i} missed");
        }
    }

    #[test]
    fn bvh_agrees_with_brute_force() {
        let mut s = Sampler::new(3, Stream::Pixel, 0, 0);
        let mut r = || s.next_f32();
        let mut shapes = Vec::new();
        for _ in 0..500 {
            let a = Vec3::new(r(), r(), r()) * 10.0;
            let b = a + Vec3::new(r(), r(), r()) - 0.5;
            let c = a + Vec3::new(r(), r(), r()) - 0.5;
            if let Some(t) = Triangle::new(a, b, c) {
                shapes.push(Shape::Triangle(t));
            }
        }
        for _ in 0..50 {
            shapes.push(Shape::Sphere(Sphere {
                c: Vec3::new(r(), r(), r()) * 10.0,
                r: 0.3 * r(),
            }));
        }
        let (bvh, order) = Bvh::build(&shapes);
        let sorted: Vec<Shape> = order.iter().map(|&i| shapes[i as usize]).collect();
        for _ in 0..2000 {
            let o = Vec3::new(r(), r(), r()) * 14.0 - 2.0;
            let d = (Vec3::new(r(), r(), r()) - 0.5).normalize();
            let ray = Ray::new(o, d);
            let brute = shapes
                .iter()
                .filter_map(|s| s.intersect(&ray, f32::INFINITY).map(|h| h.0))
                .fold(f32::INFINITY, f32::min);
            let got = bvh
                .intersect(&sorted, &ray, f32::INFINITY)
                .map_or(f32::INFINITY, |h| h.1);
            assert_eq!(brute, got);
            assert_eq!(
                brute.is_finite(),
                bvh.occluded(&sorted, &ray, f32::INFINITY)
            );
        }
    }
}
