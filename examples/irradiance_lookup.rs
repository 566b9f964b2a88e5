//! Times final gathering's nearest precomputed-irradiance lookup on the Cornell box:
//! through the kd-tree of the irradiance points and through the uniform grid
//! (crates/core/src/photon/point_grid.rs) at several cell sizes, on the ends of gather rays.
//!
//! ```sh
//! cargo run --release --example irradiance_lookup
//! ```
//!
//! The queries: one cosine-distributed ray from every 16th photon of the global map
//! (about 21,000 rays), each hit's position and shading normal, as a gather ray's end
//! is looked up. Every grid must give the kd-tree's answer for every query (the example
//! stops otherwise); the figures are the fastest of five passes, on one thread.

use glam::Vec3;
use photonscope::{build_maps, load_scene, BuildOptions, Silent};
use photonscope::{cosine_hemisphere, Basis, Ray, Sampler, Stream};
use photonscope::{NearestHeap, PointGrid, NORMAL_COS_MIN};
use std::time::Instant;

fn main() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let (scene, settings) = load_scene(&root.join("scenes/cornell.json")).expect("scene");
    let maps = build_maps(&scene, &settings, BuildOptions::default(), &Silent);
    let irr = &maps.irradiance;
    let max_radius = settings.photons.max_radius;
    let mut s = Sampler::new(7, Stream::Pixel, 0, 0);
    let queries: Vec<(Vec3, Vec3)> = maps
        .global
        .map
        .photons()
        .iter()
        .step_by(16)
        .filter_map(|ph| {
            let n = ph.normal();
            let d = Basis::from_normal(n).to_world(cosine_hemisphere(s.next_f32(), s.next_f32()));
            let ray = Ray::new(ph.position() + n * 1e-3, d);
            let hit = scene.geometry.intersect(&ray, f32::INFINITY)?;
            Some((hit.p, hit.normals(-d).ns))
        })
        .collect();
    println!(
        "{} irradiance points, first radius {:.3}, {} queries, max radius {max_radius}",
        irr.len(),
        irr.first_radius,
        queries.len()
    );
    let mut heap = NearestHeap::new();
    let want: Vec<Option<(u32, Vec3)>> = queries
        .iter()
        .map(|&(p, n)| irr.lookup_in_tree(p, n, max_radius, &mut heap))
        .collect();
    let time = |f: &mut dyn FnMut() -> usize| {
        (0..5)
            .map(|_| {
                let t = Instant::now();
                std::hint::black_box(f());
                t.elapsed().as_secs_f64()
            })
            .fold(f64::INFINITY, f64::min)
    };
    let per_query = |t: f64| 1e9 * t / queries.len() as f64;
    let tree = time(&mut || {
        queries
            .iter()
            .filter(|&&(p, n)| irr.lookup_in_tree(p, n, max_radius, &mut heap).is_some())
            .count()
    });
    println!("kd-tree: {:.0} ns per lookup", per_query(tree));
    let points = irr.grid_points();
    for factor in [1.0f32, 2.0, 3.0, 4.0, 6.0] {
        let grid = PointGrid::build(&points, factor * irr.first_radius);
        let r2 = max_radius * max_radius;
        for (q, w) in queries.iter().zip(&want) {
            assert_eq!(
                grid.nearest(q.0, q.1, r2, NORMAL_COS_MIN),
                *w,
                "query {q:?}"
            );
        }
        let t = time(&mut || {
            queries
                .iter()
                .filter(|&&(p, n)| grid.nearest(p, n, r2, NORMAL_COS_MIN).is_some())
                .count()
        });
        println!(
            "grid, cell {factor} × first radius: {:.0} ns per lookup ({:.2}× the kd-tree), {:.1} MB",
            per_query(t),
            tree / t,
            grid.memory_bytes() as f64 / 1e6
        );
    }
}
