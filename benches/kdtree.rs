//! `cargo bench --bench kdtree`: balancing and searching photonscope's kd-tree, with
//! kiddo's `ImmutableKdTree` on the same photons and queries as the yardstick.
//!
//! The photons are the first 200,000 that the global pass of scenes/cornell.json
//! stores; the queries are the diffuse hits of 1024 camera rays. The full-size
//! comparison (1,000,000 photons, n = 50, 100, 200) is `cargo run --release --example
//! perf`; this bench is kept small so that it runs in well under a minute.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use glam::Vec3;
use kiddo::{ImmutableKdTree, SquaredEuclidean};
use photonscope::{compact, trace_pass, NearestHeap, NoSearchRecord, Photon};
use photonscope::{load_scene, MapKind, PhotonMap, Scene};
use std::hint::black_box;
use std::num::NonZero;
use std::path::Path;
use std::time::Duration;

const PHOTONS: usize = 200_000;
/// Photons gathered per query, and a radius that holds about that many of them.
const N: usize = 100;

fn cornell() -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/cornell.json");
    load_scene(&path).expect("scenes/cornell.json").0
}

fn photons(scene: &Scene) -> Vec<Photon> {
    let pass = trace_pass(scene, MapKind::Global, 130_000, 1, &|_| {});
    let mut out: Vec<Photon> = pass.photons.iter().map(compact).collect();
    assert!(out.len() >= PHOTONS, "the pass stored too few photons");
    out.truncate(PHOTONS);
    out
}

fn queries(scene: &Scene) -> Vec<Vec3> {
    let mut out = Vec::new();
    for y in 0..32 {
        for x in 0..32 {
            let ray = scene
                .camera
                .ray(x as f32 * 16.0 + 8.0, y as f32 * 16.0 + 8.0, 512, 512);
            if let Some(hit) = scene.geometry.intersect(&ray, f32::INFINITY) {
                if scene.material(hit.tag).is_diffuse() {
                    out.push(hit.p);
                }
            }
        }
    }
    out
}

fn build(c: &mut Criterion) {
    let scene = cornell();
    let records = photons(&scene);
    let positions: Vec<[f32; 3]> = records.iter().map(|p| p.pos).collect();
    let mut g = c.benchmark_group("kdtree_build");
    g.throughput(Throughput::Elements(PHOTONS as u64));
    // Equal thread counts: kiddo builds serially, so photonscope balances on a pool of
    // one thread for the comparison (and on two for its own scaling, named so). Both
    // trees are returned from the timed routine, and criterion drops what
    // `iter_batched` returns after the timing, so freeing them is not timed.
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("pool");
    g.bench_function("photonscope_1_thread", |b| {
        b.iter_batched(
            || records.clone(),
            |r| one.install(|| black_box(PhotonMap::build(r))),
            BatchSize::LargeInput,
        )
    });
    g.bench_function("kiddo_serial", |b| {
        b.iter_batched(
            || (),
            |()| {
                black_box(
                    ImmutableKdTree::<f32, 3>::builder()
                        .with_serial_construction()
                        .build_from_slice(&positions)
                        .expect("kiddo build"),
                )
            },
            BatchSize::LargeInput,
        )
    });
    g.bench_function("photonscope_2_threads", |b| {
        b.iter_batched(
            || records.clone(),
            |r| two.install(|| black_box(PhotonMap::build(r))),
            BatchSize::LargeInput,
        )
    });
    g.finish();
}

fn query(c: &mut Criterion) {
    let scene = cornell();
    let records = photons(&scene);
    let positions: Vec<[f32; 3]> = records.iter().map(|p| p.pos).collect();
    let qs = queries(&scene);
    let map = PhotonMap::build(records);
    let tree = ImmutableKdTree::<f32, 3>::builder()
        .with_serial_construction()
        .build_from_slice(&positions)
        .expect("kiddo build");
    let mut heap = NearestHeap::new();
    // The median over the queries of the squared distance to the N-th nearest photon.
    let mut r2s: Vec<f32> = qs
        .iter()
        .map(|&q| {
            let f = map.locate(
                q,
                N,
                f32::INFINITY,
                |_| None,
                &mut heap,
                &mut NoSearchRecord,
            );
            f.r2
        })
        .collect();
    r2s.sort_by(f32::total_cmp);
    let r2 = r2s[r2s.len() / 2];
    let mut g = c.benchmark_group("kdtree_query_n100");
    g.throughput(Throughput::Elements(qs.len() as u64));
    g.bench_function("photonscope", |b| {
        b.iter(|| {
            let mut total = 0;
            for &q in &qs {
                total += map
                    .locate(q, N, r2, |_| None, &mut heap, &mut NoSearchRecord)
                    .count;
            }
            black_box(total)
        })
    });
    let qty = NonZero::new(N).expect("N > 0");
    g.bench_function("kiddo", |b| {
        b.iter(|| {
            let mut total = 0;
            for q in &qs {
                total += tree
                    .query(&q.to_array())
                    .nearest_n::<SquaredEuclidean<f32>>(qty)
                    .within(r2)
                    .exclusive_boundaries()
                    .unsorted()
                    .execute()
                    .len();
            }
            black_box(total)
        })
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    targets = build, query
}
criterion_main!(benches);
