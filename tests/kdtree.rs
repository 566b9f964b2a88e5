//! The kd-tree's n-nearest search against brute force (issue 2, part 11c).

use glam::Vec3;
use photonscope::{
    Consider, NearestHeap, NoSearchRecord, Photon, PhotonFlags, PhotonMap, SearchRecorder,
};
use photonscope::{Sampler, Stream};

fn photon(p: Vec3) -> Photon {
    Photon::new(p, Vec3::ONE, Vec3::Y, Vec3::Y, PhotonFlags::default())
}

/// Sorted squared distances of the `n` nearest within `max_r2`, by brute force.
fn brute(points: &[Vec3], q: Vec3, n: usize, max_r2: f32) -> Vec<f32> {
    // Distances as the tree computes them: from the stored f32 coordinates.
    let mut d: Vec<f32> = points
        .iter()
        .map(|p| {
            let e = *p - q;
            e.x * e.x + e.y * e.y + e.z * e.z
        })
        .filter(|&d2| d2 < max_r2)
        .collect();
    d.sort_by(f32::total_cmp);
    d.truncate(n);
    d
}

/// A recorder that counts what it is told; with `BOOK` the search walks the book's
/// order (Jensen's plane test), without it the renderer's, watched.
#[derive(Default)]
struct Counting<const BOOK: bool> {
    visits: usize,
    considered: usize,
}

impl<const BOOK: bool> SearchRecorder for Counting<BOOK> {
    const ENABLED: bool = true;
    const BOOK_ORDER: bool = BOOK;
    fn visit(&mut self, _: u32, _: u32, _: u8, _: f32, _: f32, _: bool) {
        self.visits += 1;
    }
    fn consider(&mut self, _: u32, _: f32, _: Consider, _: f32) {
        self.considered += 1;
    }
}

fn check(name: &str, points: Vec<Vec3>, queries: &[Vec3]) {
    let map = PhotonMap::build(points.iter().copied().map(photon).collect());
    let mut heap = NearestHeap::new();
    let mut recorded = NearestHeap::new();
    let mut checked = 0;
    for &q in queries {
        for n in [1, 2, 7, 50, 100, 333] {
            for max_r in [0.01f32, 0.1, 0.5, 10.0] {
                let r2 = max_r * max_r;
                let found = map.locate(q, n, r2, |_| None, &mut heap, &mut NoSearchRecord);
                let got: Vec<f32> = heap.sorted().iter().map(|nb| nb.d2).collect();
                let want = brute(&points, q, n, r2);
                assert_eq!(got, want, "{name}: query {q} n {n} r {max_r}");
                assert_eq!(found.count, want.len());
                // The recorded searches, in both orders, find the same photons.
                let mut book = Counting::<true>::default();
                let again = map.locate(q, n, r2, |_| None, &mut recorded, &mut book);
                let got_again: Vec<f32> = recorded.sorted().iter().map(|nb| nb.d2).collect();
                assert_eq!(
                    got_again, want,
                    "{name}: book order, query {q} n {n} r {max_r}"
                );
                assert_eq!(again, found);
                assert!(book.considered >= book.visits && (map.is_empty() || book.considered > 0));
                let mut watched = Counting::<false>::default();
                let again = map.locate(q, n, r2, |_| None, &mut recorded, &mut watched);
                assert_eq!(
                    recorded.sorted(),
                    heap.sorted(),
                    "{name}: watched, query {q}"
                );
                assert_eq!(again, found);
                // Every reported photon is really at its reported distance.
                for nb in heap.as_slice() {
                    let p = map.get(nb.index).position();
                    assert_eq!((p - q).length_squared().to_bits(), {
                        let e = p - q;
                        (e.x * e.x + e.y * e.y + e.z * e.z).to_bits()
                    });
                }
                checked += 1;
            }
        }
    }
    assert!(checked > 0);
}

fn sampler(k: u64) -> Sampler {
    Sampler::new(99, Stream::Pixel, k, 0)
}

#[test]
fn random_points() {
    let mut s = sampler(1);
    let pts: Vec<Vec3> = (0..5000)
        .map(|_| Vec3::new(s.next_f32(), s.next_f32(), s.next_f32()))
        .collect();
    let qs: Vec<Vec3> = (0..40)
        .map(|_| Vec3::new(s.next_f32(), s.next_f32(), s.next_f32()) * 1.2 - 0.1)
        .collect();
    check("random", pts, &qs);
}

#[test]
fn clustered_points() {
    let mut s = sampler(2);
    let centres: Vec<Vec3> = (0..8)
        .map(|_| Vec3::new(s.next_f32(), s.next_f32(), s.next_f32()))
        .collect();
    let pts: Vec<Vec3> = (0..6000)
        .map(|i| {
            let c = centres[i % 8];
            c + (Vec3::new(s.next_f32(), s.next_f32(), s.next_f32()) - 0.5) * 0.02
        })
        .collect();
    let mut qs = centres.clone();
    qs.extend((0..20).map(|_| Vec3::new(s.next_f32(), s.next_f32(), s.next_f32())));
    check("clustered", pts, &qs);
}

#[test]
fn coplanar_points_on_walls() {
    // Photons on the five walls of a box, as in a Cornell box: every cell is flat in
    // one axis somewhere.
    let mut s = sampler(3);
    let pts: Vec<Vec3> = (0..6000)
        .map(|i| {
            let (u, v) = (s.next_f32(), s.next_f32());
            match i % 5 {
                0 => Vec3::new(u, 0.0, v),
                1 => Vec3::new(u, 1.0, v),
                2 => Vec3::new(0.0, u, v),
                3 => Vec3::new(1.0, u, v),
                _ => Vec3::new(u, v, 1.0),
            }
        })
        .collect();
    let qs: Vec<Vec3> = (0..40)
        .map(|i| {
            let (u, v) = (s.next_f32(), s.next_f32());
            if i % 2 == 0 {
                Vec3::new(u, 0.0, v)
            } else {
                Vec3::new(0.0, u, v)
            }
        })
        .collect();
    check("coplanar", pts, &qs);
}

#[test]
fn duplicate_points() {
    let mut s = sampler(4);
    let base: Vec<Vec3> = (0..300)
        .map(|_| Vec3::new(s.next_f32(), s.next_f32(), s.next_f32()))
        .collect();
    let mut pts = Vec::new();
    for (i, p) in base.iter().enumerate() {
        for _ in 0..(1 + i % 7) {
            pts.push(*p);
        }
    }
    // Also one point repeated many times.
    pts.extend(std::iter::repeat_n(Vec3::splat(0.5), 500));
    let mut qs: Vec<Vec3> = base.iter().take(20).copied().collect();
    qs.push(Vec3::splat(0.5));
    check("duplicates", pts, &qs);
}

#[test]
fn tiny_maps() {
    for len in 0..20 {
        let pts: Vec<Vec3> = (0..len)
            .map(|i| Vec3::new(i as f32 * 0.1, 0.0, 0.0))
            .collect();
        check("tiny", pts, &[Vec3::ZERO, Vec3::new(0.55, 0.0, 0.0)]);
    }
}

#[test]
fn maps_of_every_shape_near_the_scanned_levels() {
    // Sizes around full levels, where the last level is nearly empty or nearly full and
    // the searched subtrees meet the ones that are read run by run.
    let mut s = sampler(5);
    for len in [
        15usize, 16, 17, 30, 31, 32, 33, 62, 63, 64, 65, 100, 127, 128, 129, 255, 256, 257, 511,
        512, 513, 1023, 1024, 1025, 2047, 2049,
    ] {
        let pts: Vec<Vec3> = (0..len)
            .map(|_| Vec3::new(s.next_f32(), s.next_f32(), s.next_f32()))
            .collect();
        let qs: Vec<Vec3> = (0..6)
            .map(|_| Vec3::new(s.next_f32(), s.next_f32(), s.next_f32()) * 1.2 - 0.1)
            .collect();
        check("shapes", pts, &qs);
    }
}

#[test]
fn build_with_order_is_build_plus_a_permutation() {
    let mut s = sampler(5);
    let mut pts: Vec<Vec3> = (0..3000)
        .map(|_| Vec3::new(s.next_f32(), 0.0, s.next_f32()))
        .collect();
    pts.extend(std::iter::repeat_n(Vec3::splat(0.25), 50));
    let photons: Vec<Photon> = pts.iter().copied().map(photon).collect();
    let plain = PhotonMap::build(photons.clone());
    let (map, order) = PhotonMap::build_with_order(photons.clone());
    assert_eq!(plain.photons(), map.photons());
    let mut seen = vec![false; photons.len()];
    for (heap, &i) in order.iter().enumerate() {
        assert!(!seen[i as usize], "index {i} used twice");
        seen[i as usize] = true;
        assert_eq!(
            photons[i as usize].identity(),
            map.get(heap as u32).identity()
        );
    }
}
