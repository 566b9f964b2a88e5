//! `cargo bench --bench render`: the other stages of the pipeline, kept small.
//!
//! - photon tracing: 20,000 global photons of scenes/cornell.json;
//! - BVH intersection: 64 × 48 camera rays against the torus-knot mesh of
//!   scenes/mesh.json;
//! - the eye pass: scenes/cornell.json at 64 × 64 pixels from prebuilt maps.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use photonscope::render_frame;
use photonscope::trace_pass;
use photonscope::Context;
use photonscope::Ray;
use photonscope::{build_maps, load_scene, BuildOptions, MapKind, Scene, Settings, Silent};
use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

fn scene(name: &str) -> (Scene, Settings) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name);
    load_scene(&path).expect("shipped scene")
}

fn tracing(c: &mut Criterion) {
    let (scene, settings) = scene("cornell.json");
    let mut g = c.benchmark_group("photon_tracing");
    g.throughput(Throughput::Elements(20_000));
    g.bench_function("cornell_global_20k", |b| {
        b.iter(|| {
            let pass = trace_pass(
                &scene,
                MapKind::Global,
                20_000,
                settings.photons.seed,
                &|_| {},
            );
            black_box(pass.photons.len())
        })
    });
    g.finish();
}

fn bvh(c: &mut Criterion) {
    let (scene, _) = scene("mesh.json");
    let (w, h) = (64u32, 48u32);
    let rays: Vec<Ray> = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| scene.camera.ray(x as f32 + 0.5, y as f32 + 0.5, w, h))
        .collect();
    let mut g = c.benchmark_group("bvh_intersect");
    g.throughput(Throughput::Elements(rays.len() as u64));
    g.bench_function("mesh_camera_rays", |b| {
        b.iter(|| {
            let hits = rays
                .iter()
                .filter(|r| scene.geometry.intersect(r, f32::INFINITY).is_some())
                .count();
            black_box(hits)
        })
    });
    g.finish();
}

fn eye_pass(c: &mut Criterion) {
    let (scene, mut settings) = scene("cornell.json");
    settings.render.width = 64;
    settings.render.height = 64;
    let maps = build_maps(&scene, &settings, BuildOptions::default(), &Silent);
    let ctx = Context::new(&scene, &settings, &maps);
    let mut g = c.benchmark_group("eye_pass");
    g.throughput(Throughput::Elements(64 * 64));
    g.bench_function("cornell_64x64", |b| {
        b.iter(|| black_box(render_frame(&ctx, &Silent).pixels.len()))
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    targets = tracing, bvh, eye_pass
}
criterion_main!(benches);
