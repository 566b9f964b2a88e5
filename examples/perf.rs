//! photonscope's kd-tree and pipeline measured side by side with kiddo, in one process.
//!
//! ```text
//! cargo run --release --example perf                   # about a minute on 2 cores
//! cargo run --release --example perf -- --quick        # without the 10^7-photon build
//! cargo run --release --example perf -- --only query   # one section: build, query,
//!                                                      # threads, memory or encoding
//! ```
//!
//! Prints a table and writes the same figures to `<project root>/target/perf.json`
//! (a run with `--only` or `--quick` writes `target/perf-partial.json` instead).
//! What is measured (docs/performance.md explains the figures):
//!
//! - the n-nearest search with a maximum radius, single-threaded, photonscope's
//!   `PhotonMap::locate` against kiddo's `ImmutableKdTree`
//!   (`nearest_n(n).within(r²).exclusive_boundaries().unsorted()`, squared Euclidean,
//!   f32: unsorted, like photonscope's heap, which is kiddo's faster mode), on the
//!   first 1,000,000 photons the global pass of
//!   scenes/cornell.json stores, queried at the diffuse hits of the camera's rays;
//! - balancing those photons against kiddo's serial construction, and balancing
//!   10^4 … 10^7 photons of the same distribution;
//! - bytes per stored photon, peak memory of a 1M-photon render, and the change the
//!   compact power/direction encoding makes to the Cornell image;
//! - the whole pipeline (load, photon passes, balancing, eye pass, PNG encoding) on
//!   thread pools of 1 and 2 threads, with byte-identical output.

use glam::Vec3;
use kiddo::{ImmutableKdTree, SquaredEuclidean};
use photonscope::render_frame;
use photonscope::Ray;
use photonscope::{
    build_maps, load_scene, BuildOptions, MapKind, NoRecord, PhotonMap, Scene, Silent,
};
use photonscope::{
    compact, radiance_estimate, trace_pass, Bound, Found, GatherParams, Lookup, NearestHeap,
    NoSearchRecord, Photon, TracedPhoton, Use, NORMAL_COS_MIN,
};
use photonscope::{direct_light, Context, ShadingPoint};
use photonscope::{encode_image, ImageFormat};
use photonscope::{Material, Rgb};
use photonscope::{Sampler, Stream};
use serde_json::{json, Map, Value};
use std::hint::black_box;
use std::num::NonZero;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Photons in the map of the query and balancing comparisons.
const MAP_PHOTONS: usize = 1_000_000;
/// Query points: the camera's pixels on a grid with this step.
const QUERY_STEP: u32 = 4;
/// Timed rounds of each query benchmark (the fastest counts).
const QUERY_ROUNDS: usize = 7;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.iter().any(|a| a == "--peak-rss") {
        peak_rss_child();
        return;
    }
    if let Some(i) = args.iter().position(|a| a == "--peak-rss-command") {
        peak_rss_command_child(&args[i + 1..]);
        return;
    }
    let quick = args.iter().any(|a| a == "--quick");
    let only = args
        .iter()
        .position(|a| a == "--only")
        .and_then(|i| args.get(i + 1).cloned());
    let run = |section: &str| only.as_deref().is_none_or(|o| o == section);
    let t_start = Instant::now();
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let cornell = root.join("scenes").join("cornell.json");
    let mut out = Report::default();

    // ---- The photons: the global pass of the Cornell box, in emission order. ----
    let (scene, settings) = load_scene(&cornell).expect("scenes/cornell.json");
    let largest = if quick || !run("build") {
        4_000_000
    } else {
        10_000_000
    };
    let t = Instant::now();
    let traced = trace_stored(&scene, settings.photons.seed, largest);
    let trace_s = t.elapsed().as_secs_f64();
    println!(
        "traced {} stored global photons of cornell.json in {trace_s:.2} s ({} threads)",
        traced.len(),
        rayon::current_num_threads()
    );
    let records: Vec<Photon> = pool(2).install(|| {
        use rayon::prelude::*;
        traced.par_iter().map(compact).collect()
    });
    drop(traced);
    let positions: Vec<[f32; 3]> = records.iter().map(|p| p.pos).collect();

    // ---- Balancing. ----
    // Alternating runs of the builds, so that all see the same load on the machine;
    // the fastest of each counts. photonscope balances on 1 thread and on the 2
    // threads that `render` uses here; kiddo builds serially.
    let reps = if run("build") { 7 } else { 1 };
    let (one, two) = (pool(1), pool(2));
    let mut best = [f64::INFINITY; 3];
    let mut map = PhotonMap::default();
    let mut tree = None;
    for _ in 0..reps {
        for (k, p) in [&one, &two].into_iter().enumerate() {
            let input = records[..MAP_PHOTONS].to_vec();
            map = p.install(|| {
                let t = Instant::now();
                let m = PhotonMap::build(input);
                best[k] = best[k].min(t.elapsed().as_secs_f64());
                m
            });
        }
        let t = Instant::now();
        let built = ImmutableKdTree::<f32, 3>::builder()
            .with_serial_construction()
            .build_from_slice(&positions[..MAP_PHOTONS])
            .expect("kiddo build");
        best[2] = best[2].min(t.elapsed().as_secs_f64());
        tree = Some(built);
    }
    let tree = tree.expect("built");
    if run("build") {
        build_section(&mut out, &records, best, quick);
    }
    drop(records);

    // ---- Memory. ----
    let bytes = map.memory_bytes() as f64 / map.len() as f64;
    out.set("bytes_per_photon", bytes);
    out.plain("bytes per stored photon", bytes);

    // ---- Queries. ----
    if run("query") {
        query_section(&mut out, &scene, &settings, &map, &tree);
    }
    drop((map, tree, positions));

    // ---- The whole pipeline on 1 and 2 threads. ----
    if run("threads") {
        threads_section(&mut out, &cornell);
    }

    // ---- Peak memory of a 1M-photon render, in a child process of its own. ----
    if run("memory") {
        if let Some(rss) = peak_rss_of_child() {
            out.set("peak_rss_mib_1m", rss);
            out.plain("peak RSS, cornell with 1M photons (MiB)", rss);
        }
    }

    // ---- A dump's peak memory against the same render's (issue: within 3 times). ----
    if run("dump-memory") {
        dump_memory_section(&mut out, &cornell);
    }

    // ---- What the compact encoding does to the image. ----
    if run("encoding") {
        let e = encoding_error(&cornell);
        out.set("encoding_rmse", e.rmse);
        out.set("encoding_rmse_relative", e.rmse / e.mean);
        out.set("encoding_rmse_srgb8", e.rmse8);
        out.set("encoding_max_abs", e.max_abs);
        out.plain("compact encoding: RMSE (linear)", e.rmse);
        out.plain("compact encoding: RMSE / mean pixel", e.rmse / e.mean);
        out.plain("compact encoding: RMSE in 8-bit sRGB levels", e.rmse8);
    }

    out.set("trace_s", trace_s);
    out.set("total_s", t_start.elapsed().as_secs_f64());
    out.print();
    let path = root.join("target");
    std::fs::create_dir_all(&path).expect("create target/");
    let partial = only.is_some() || quick;
    let path = path.join(if partial {
        "perf-partial.json"
    } else {
        "perf.json"
    });
    std::fs::write(
        &path,
        serde_json::to_string_pretty(&Value::Object(out.json)).expect("json") + "\n",
    )
    .expect("write perf.json");
    println!(
        "wrote {} ({:.1} s in all)",
        path.display(),
        t_start.elapsed().as_secs_f64()
    );
}

/// Balancing 1M photons against kiddo, and the n log n table.
fn build_section(out: &mut Report, records: &[Photon], best: [f64; 3], quick: bool) {
    let [ours_1t, ours_2t, kiddo] = best;
    // The comparison is at equal thread counts: kiddo (built without its rayon
    // feature) constructs on one thread, so photonscope's figure against it is its
    // one-thread build. Its two-thread build is photonscope's own scaling, not a ratio
    // against kiddo.
    out.row(
        "build 1M photons, 1 thread each (s)",
        ours_1t,
        Some(kiddo),
        "build_ratio",
        kiddo / ours_1t,
    );
    out.set("build_ratio_1t", kiddo / ours_1t);
    out.plain("build 1M photons, photonscope on 2 threads (s)", ours_2t);
    out.set("build_speedup_2t", ours_1t / ours_2t);
    out.plain(
        "photonscope's build speed-up on 2 threads",
        ours_1t / ours_2t,
    );
    out.set("build_1m_s_1t", ours_1t);
    out.set("build_1m_s_2t", ours_2t);
    out.set("kiddo_build_1m_s", kiddo);

    let mut sizes = vec![10_000usize, 100_000, 1_000_000, 4_000_000];
    if !quick {
        sizes.push(10_000_000);
    }
    let mut scaling = Vec::new();
    println!("\nbalancing cost (fastest of 2 or 3 runs), photons of cornell.json:");
    println!(
        "{:>10} {:>12} {:>12} {:>18}",
        "photons", "1 thread s", "2 threads s", "ns / (n log2 n), 1t"
    );
    for &n in &sizes {
        let reps = if n >= 4_000_000 { 2 } else { 3 };
        let (t1, _) = time_build(&records[..n], 1, reps);
        let (t2, _) = time_build(&records[..n], 2, reps);
        let per = t1 * 1e9 / (n as f64 * (n as f64).log2());
        println!("{n:>10} {t1:>12.4} {t2:>12.4} {per:>18.3}");
        scaling.push(json!({"photons": n, "s_1t": t1, "s_2t": t2, "ns_per_nlogn_1t": per}));
        if n == 4_000_000 {
            out.set("build_4m_s", t2);
            out.set("build_4m_s_1t", t1);
        }
    }
    out.json
        .insert("build_scaling".into(), Value::Array(scaling));
}

/// Queries per second of both trees for n = 50, 100, 200.
fn query_section(
    out: &mut Report,
    scene: &Scene,
    settings: &photonscope::Settings,
    map: &PhotonMap,
    tree: &ImmutableKdTree<f32, 3>,
) {
    let queries = query_points(scene, settings.render.width, settings.render.height);
    println!(
        "\n{} query points: diffuse hits of camera rays on a {QUERY_STEP}-pixel grid",
        queries.len()
    );
    let mut heap = NearestHeap::new();
    // n = 50, 100, 200 with a radius that holds about n photons, and n = 100 with the
    // scene's own maximum radius (40 mm), which holds far more.
    let max_r = settings.photons.max_radius;
    for (n, fixed) in [(50usize, false), (100, false), (200, false), (100, true)] {
        let r2 = if fixed {
            max_r * max_r
        } else {
            radius_holding(map, &queries, n, &mut heap)
        };
        let suffix = if fixed {
            format!("n{n}_r{max_r:.0}mm")
        } else {
            format!("n{n}")
        };
        check_same_answers(map, tree, &queries, n, r2, &mut heap);
        let (mut ours, mut theirs) = (f64::INFINITY, f64::INFINITY);
        for _ in 0..QUERY_ROUNDS {
            let t = Instant::now();
            let mut total = 0usize;
            for q in &queries {
                let found = map.locate(
                    Vec3::from_array(*q),
                    n,
                    r2,
                    |_| None,
                    &mut heap,
                    &mut NoSearchRecord,
                );
                total += found.count;
            }
            black_box(total);
            ours = ours.min(t.elapsed().as_secs_f64());
            let t = Instant::now();
            let mut total = 0usize;
            let qty = NonZero::new(n).expect("n > 0");
            for q in &queries {
                let found = tree
                    .query(q)
                    .nearest_n::<SquaredEuclidean<f32>>(qty)
                    .within(r2)
                    .exclusive_boundaries()
                    .unsorted()
                    .execute();
                total += found.len();
            }
            black_box(total);
            theirs = theirs.min(t.elapsed().as_secs_f64());
        }
        let (qo, qk) = (queries.len() as f64 / ours, queries.len() as f64 / theirs);
        out.row(
            &format!("queries/s, n = {n}, r = {:.2} mm", r2.sqrt()),
            qo,
            Some(qk),
            &format!("query_ratio_{suffix}"),
            qo / qk,
        );
        out.set(&format!("queries_per_s_{suffix}"), qo);
        out.set(&format!("kiddo_queries_per_s_{suffix}"), qk);
        out.set(&format!("query_radius_mm_{suffix}"), r2.sqrt() as f64);
    }
}

/// The whole pipeline of cornell.json on pools of 1 and 2 threads.
fn threads_section(out: &mut Report, cornell: &Path) {
    let mut best = [f64::INFINITY; 2];
    let mut stages = [[0.0; 5]; 2];
    let mut images: [Vec<u8>; 2] = [Vec::new(), Vec::new()];
    let pools = [pool(1), pool(2)];
    for _ in 0..4 {
        for (k, p) in pools.iter().enumerate() {
            let t = Instant::now();
            let (png, s) = p.install(|| pipeline(cornell));
            let elapsed = t.elapsed().as_secs_f64();
            if elapsed < best[k] {
                best[k] = elapsed;
                stages[k] = s;
            }
            images[k] = png;
        }
    }
    println!("\ncornell.json pipeline by stage (the fastest run of each):");
    println!(
        "{:<26} {:>10} {:>10} {:>8}",
        "stage", "1 thread", "2 threads", "speedup"
    );
    let names = [
        "scene load + BVH",
        "global photon tracing",
        "balancing",
        "eye pass",
        "PNG encoding",
    ];
    let mut json_stages = Map::new();
    for (i, name) in names.iter().enumerate() {
        let (a, b) = (stages[0][i], stages[1][i]);
        println!("{name:<26} {a:>10.4} {b:>10.4} {:>8.2}", a / b.max(1e-9));
        json_stages.insert(name.to_string(), json!({"s_1t": a, "s_2t": b}));
    }
    out.json
        .insert("pipeline_stages".into(), Value::Object(json_stages));
    assert!(
        images[0] == images[1],
        "1 and 2 threads gave different images"
    );
    out.set("pipeline_s_1t", best[0]);
    out.set("pipeline_s_2t", best[1]);
    out.set("thread_speedup", best[0] / best[1]);
    out.plain("cornell.json pipeline, 1 thread (s)", best[0]);
    out.plain("cornell.json pipeline, 2 threads (s)", best[1]);
    out.plain("thread speedup (identical PNG bytes)", best[0] / best[1]);
}

/// The table and the JSON figures.
#[derive(Default)]
struct Report {
    rows: Vec<(String, f64, Option<f64>, Option<f64>)>,
    json: Map<String, Value>,
}

impl Report {
    fn set(&mut self, key: &str, v: f64) {
        self.json.insert(key.to_string(), json!(v));
    }
    fn row(&mut self, name: &str, ours: f64, kiddo: Option<f64>, key: &str, ratio: f64) {
        self.rows.push((name.to_string(), ours, kiddo, Some(ratio)));
        self.set(key, ratio);
    }
    fn plain(&mut self, name: &str, v: f64) {
        self.rows.push((name.to_string(), v, None, None));
    }
    fn print(&self) {
        println!(
            "\n{:<44} {:>14} {:>14} {:>8}",
            "figure", "photonscope", "kiddo", "ratio"
        );
        for (name, ours, kiddo, ratio) in &self.rows {
            let f = |v: &Option<f64>| v.map_or(String::from("-"), fmt);
            println!(
                "{name:<44} {:>14} {:>14} {:>8}",
                fmt(*ours),
                f(kiddo),
                ratio.map_or(String::from("-"), |r| format!("{r:.2}"))
            );
        }
    }
}

fn fmt(v: f64) -> String {
    if v.abs() >= 1000.0 {
        format!("{v:.0}")
    } else if v.abs() >= 1.0 {
        format!("{v:.3}")
    } else {
        format!("{v:.5}")
    }
}

fn pool(threads: usize) -> rayon::ThreadPool {
    photonscope::pool(Some(threads as u32)).expect("thread pool")
}

/// The fastest of `reps` runs of `PhotonMap::build` on a pool of `threads`, in
/// seconds (copying the input and dropping the result are not timed), and the map.
fn time_build(records: &[Photon], threads: usize, reps: usize) -> (f64, PhotonMap) {
    let pool = pool(threads);
    let mut best = f64::INFINITY;
    let mut map = PhotonMap::default();
    for _ in 0..reps {
        let input = records.to_vec();
        let built = pool.install(|| {
            let t = Instant::now();
            let m = PhotonMap::build(input);
            best = best.min(t.elapsed().as_secs_f64());
            m
        });
        map = built;
    }
    (best, map)
}

/// At least `want` stored photons of the global pass (truncated to `want`), emitting
/// enough photons for them.
fn trace_stored(scene: &Scene, seed: u64, want: usize) -> Vec<TracedPhoton> {
    let probe = trace_pass(scene, MapKind::Global, 50_000, seed, &|_| {})
        .photons
        .len();
    let mut emitted = (want as f64 / probe as f64 * 50_000.0 * 1.02) as u64;
    loop {
        let mut pass = trace_pass(scene, MapKind::Global, emitted, seed, &|_| {});
        if pass.photons.len() >= want {
            pass.photons.truncate(want);
            return pass.photons;
        }
        emitted += emitted / 20;
    }
}

/// The first diffuse hit of camera rays through pixel centres on a grid.
fn query_points(scene: &Scene, w: u32, h: u32) -> Vec<[f32; 3]> {
    let mut out = Vec::new();
    for y in (0..h).step_by(QUERY_STEP as usize) {
        for x in (0..w).step_by(QUERY_STEP as usize) {
            let ray = scene.camera.ray(x as f32 + 0.5, y as f32 + 0.5, w, h);
            if let Some(hit) = scene.geometry.intersect(&ray, f32::INFINITY) {
                if scene.material(hit.tag).is_diffuse() {
                    out.push(hit.p.to_array());
                }
            }
        }
    }
    out
}

/// The squared radius that holds about `n` photons: the median over the queries of the
/// squared distance to the n-th nearest photon.
fn radius_holding(map: &PhotonMap, queries: &[[f32; 3]], n: usize, heap: &mut NearestHeap) -> f32 {
    let mut r2: Vec<f32> = queries
        .iter()
        .map(|q| {
            map.locate(
                Vec3::from_array(*q),
                n,
                f32::INFINITY,
                |_| None,
                heap,
                &mut NoSearchRecord,
            )
            .r2
        })
        .collect();
    r2.sort_by(f32::total_cmp);
    r2[r2.len() / 2]
}

/// Both trees find the same photons (the same sorted distances) for every query.
fn check_same_answers(
    map: &PhotonMap,
    tree: &ImmutableKdTree<f32, 3>,
    queries: &[[f32; 3]],
    n: usize,
    r2: f32,
    heap: &mut NearestHeap,
) {
    let mut at_count = 0;
    for q in queries {
        let found = map.locate(
            Vec3::from_array(*q),
            n,
            r2,
            |_| None,
            heap,
            &mut NoSearchRecord,
        );
        at_count += (found.bound == Bound::Count) as usize;
        let ours: Vec<f32> = heap.sorted().iter().map(|nb| nb.d2).collect();
        let mut theirs: Vec<f32> = tree
            .query(q)
            .nearest_n::<SquaredEuclidean<f32>>(NonZero::new(n).expect("n > 0"))
            .within(r2)
            .exclusive_boundaries()
            .unsorted()
            .execute()
            .iter()
            .map(|r| r.distance)
            .collect();
        theirs.sort_by(f32::total_cmp);
        assert_eq!(ours.len(), theirs.len(), "n {n}: counts differ at {q:?}");
        for (a, b) in ours.iter().zip(&theirs) {
            assert!(
                (a - b).abs() <= 1e-4 * a.max(1.0),
                "n {n}: distances differ at {q:?}: {a} vs {b}"
            );
        }
    }
    println!(
        "n = {n}: both trees give the same neighbours at all {} queries; {:.0}% end with n found",
        queries.len(),
        100.0 * at_count as f64 / queries.len() as f64
    );
}

/// Load, photon passes, balancing, eye pass and PNG encoding of a scene at its defaults.
fn pipeline(path: &Path) -> (Vec<u8>, [f64; 5]) {
    let t = Instant::now();
    let (scene, settings) = load_scene(path).expect("scene");
    let load = t.elapsed().as_secs_f64();
    let maps = build_maps(&scene, &settings, BuildOptions::default(), &Silent);
    let t = Instant::now();
    let frame = render_frame(&Context::new(&scene, &settings, &maps), &Silent);
    let eye = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let png = encode_image(&frame, ImageFormat::Png, settings.render.exposure).expect("png");
    let encode = t.elapsed().as_secs_f64();
    let stages = [
        load,
        maps.global.trace_time.as_secs_f64(),
        maps.global.balance_time.as_secs_f64(),
        eye,
        encode,
    ];
    (png, stages)
}

/// Runs this program again with `--peak-rss` and reads the peak memory it reports.
fn peak_rss_of_child() -> Option<f64> {
    let exe = std::env::current_exe().ok()?;
    let out = std::process::Command::new(exe)
        .arg("--peak-rss")
        .output()
        .ok()?;
    let text = String::from_utf8_lossy(&out.stdout);
    text.lines()
        .find_map(|l| l.strip_prefix("peak_rss_kib "))
        .and_then(|v| v.trim().parse::<f64>().ok())
        .map(|kib| kib / 1024.0)
}

/// The child: renders cornell.json with 1,000,000 emitted global photons and prints the
/// process's peak resident memory (VmHWM).
fn peak_rss_child() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let (scene, mut settings) = load_scene(&root.join("scenes/cornell.json")).expect("scene");
    settings.photons.global = 1_000_000;
    let maps = build_maps(&scene, &settings, BuildOptions::default(), &Silent);
    let frame = render_frame(&Context::new(&scene, &settings, &maps), &Silent);
    black_box(encode_image(&frame, ImageFormat::Png, 1.0).expect("png"));
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    if let Some(l) = status.lines().find(|l| l.starts_with("VmHWM:")) {
        let kib = l.trim_start_matches("VmHWM:").trim().trim_end_matches("kB");
        println!("peak_rss_kib {}", kib.trim());
    }
}

/// The peak resident memory of `photonscope render` and `photonscope dump` of the same
/// scene at its defaults, each in a child process of its own, and their ratio.
fn dump_memory_section(out: &mut Report, cornell: &Path) {
    let dir = std::env::temp_dir().join(format!("photonscope-perf-{}", std::process::id()));
    let scene = cornell.to_string_lossy().into_owned();
    let png = dir.join("render.png").to_string_lossy().into_owned();
    let dump = dir.join("dump").to_string_lossy().into_owned();
    let _ = std::fs::create_dir_all(&dir);
    let render = peak_rss_of_command(&["render", &scene, "--out", &png, "--quiet"]);
    let dumped = peak_rss_of_command(&["dump", &scene, "--out", &dump, "--quiet"]);
    let _ = std::fs::remove_dir_all(&dir);
    if let (Some(r), Some(d)) = (render, dumped) {
        out.set("peak_rss_mib_render", r);
        out.set("peak_rss_mib_dump", d);
        out.set("dump_rss_ratio", d / r);
        out.plain("peak RSS, cornell render at defaults (MiB)", r);
        out.plain("peak RSS, cornell dump at defaults (MiB)", d);
        out.plain("dump peak RSS / render peak RSS", d / r);
    }
}

/// Runs this program again with `--peak-rss-command ARGS...` and reads the peak memory
/// of the photonscope command it ran.
fn peak_rss_of_command(command: &[&str]) -> Option<f64> {
    let exe = std::env::current_exe().ok()?;
    let out = std::process::Command::new(exe)
        .arg("--peak-rss-command")
        .args(command)
        .output()
        .ok()?;
    if !out.status.success() {
        eprintln!(
            "photonscope {}: {}",
            command.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        );
        return None;
    }
    let text = String::from_utf8_lossy(&out.stdout);
    text.lines()
        .find_map(|l| l.strip_prefix("peak_rss_kib "))
        .and_then(|v| v.trim().parse::<f64>().ok())
        .map(|kib| kib / 1024.0)
}

/// The child: runs one photonscope command line (the same code as the binary) and prints
/// the process's peak resident memory (VmHWM).
fn peak_rss_command_child(command: &[String]) {
    if let Err(e) = photonscope::run_cli(
        std::iter::once("photonscope".to_string()).chain(command.iter().cloned()),
    ) {
        eprintln!("{e}");
        std::process::exit(2);
    }
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    if let Some(l) = status.lines().find(|l| l.starts_with("VmHWM:")) {
        let kib = l.trim_start_matches("VmHWM:").trim().trim_end_matches("kB");
        println!("peak_rss_kib {}", kib.trim());
    }
}

/// How much the compact record changes the image.
struct EncodingError {
    rmse: f64,
    rmse8: f64,
    max_abs: f64,
    mean: f64,
}

/// Renders cornell.json at its defaults, then recomputes every pixel with the global
/// estimate taken from the full-precision traced photons (power, direction, normal)
/// of the same map, and compares the two images.
///
/// The eye pass of the jensen method at a diffuse hit adds direct light, the caustic
/// estimate (no caustic map in cornell.json) and the global estimate. The check below
/// first recomputes each pixel with the renderer's own functions and requires it to
/// equal the rendered pixel bit for bit; then it swaps only the global estimate for
/// one made from the `TracedPhoton`s behind the same heap nodes (heap → emission order
/// from `PhotonMap::build_with_order`): the n nearest photons within the maximum
/// radius that pass the same tests, judged with the full-precision direction and
/// normal, and summed with full-precision power.
fn encoding_error(path: &Path) -> EncodingError {
    use rayon::prelude::*;
    let (scene, mut settings) = load_scene(path).expect("scene");
    // The check is about the global estimate at the eye hit, which final gathering (the
    // scene's default) replaces: it runs the plain two-pass estimate.
    settings.photons.final_gather = 0;
    // Nor does it cover the edge pixels' extra sub-samples (--edge-samples), which the
    // per-pixel recomputation below does not make.
    settings.render.edge_samples = 0;
    let opts = BuildOptions {
        keep_traced: true,
        all_maps: false,
        max_stored: None,
        skip_irradiance: false,
    };
    let maps = build_maps(&scene, &settings, opts, &Silent);
    assert!(
        maps.caustic.map.is_empty() && maps.irradiance.is_empty() && settings.render.spp == 1,
        "the check assumes cornell.json's defaults, without final gathering"
    );
    let ctx = Context::new(&scene, &settings, &maps);
    let frame = render_frame(&ctx, &Silent);
    let (w, h) = (settings.render.width, settings.render.height);
    let full: Vec<Rgb> = (0..h)
        .into_par_iter()
        .flat_map_iter(|y| {
            let ctx = &ctx;
            let frame = &frame;
            let mut heap = NearestHeap::new();
            (0..w)
                .map(move |x| {
                    // Pixels that see no diffuse surface (the light) use no photon.
                    let Some((compact_px, full_px)) = recompute_pixel(ctx, x, y, &mut heap) else {
                        return frame.get(x, y);
                    };
                    assert_eq!(
                        compact_px.to_array().map(f32::to_bits),
                        frame.get(x, y).to_array().map(f32::to_bits),
                        "recomputed pixel ({x}, {y}) differs from the rendered one"
                    );
                    full_px
                })
                .collect::<Vec<_>>()
        })
        .collect();
    let (mut se, mut se8, mut max_abs) = (0.0f64, 0.0f64, 0.0f64);
    let to8 = photonscope::linear_to_srgb8;
    let e = settings.render.exposure;
    for (a, b) in frame.pixels.iter().zip(&full) {
        for c in 0..3 {
            let d = (a[c] - b[c]) as f64;
            se += d * d;
            max_abs = max_abs.max(d.abs());
            let d8 = to8(a[c] * e) as f64 - to8(b[c] * e) as f64;
            se8 += d8 * d8;
        }
    }
    let count = 3.0 * full.len() as f64;
    EncodingError {
        rmse: (se / count).sqrt(),
        rmse8: (se8 / count).sqrt(),
        max_abs,
        mean: frame.mean(),
    }
}

/// Pixel (x, y) of the jensen method recomputed twice: with the renderer's estimate
/// from the compact map, and with the full-precision one (`None` where the camera ray
/// does not end on a diffuse surface).
fn recompute_pixel(ctx: &Context, x: u32, y: u32, heap: &mut NearestHeap) -> Option<(Rgb, Rgb)> {
    let s = &ctx.settings;
    let (w, h) = (s.render.width, s.render.height);
    let ray: Ray = ctx.scene.camera.ray(x as f32 + 0.5, y as f32 + 0.5, w, h);
    let hit = ctx.scene.geometry.intersect(&ray, f32::INFINITY)?;
    let wo = -ray.d;
    let n = hit.facing(wo);
    let material = ctx.scene.material(hit.tag);
    if !matches!(material, Material::Diffuse { .. }) {
        return None;
    }
    let pixel = y as u64 * w as u64 + x as u64;
    let mut sampler = Sampler::new(s.photons.seed, Stream::Pixel, pixel, 0);
    let direct = direct_light(
        ctx.scene,
        &ShadingPoint::new(hit.p, n, wo, material),
        photonscope::ShadowRays::of(&s.render),
        &mut sampler,
        &mut NoRecord,
    );
    let global = &ctx.maps.global;
    let indirect = radiance_estimate(
        &Lookup {
            map: &global.map,
            kind: MapKind::Global,
            x: hit.p,
            n,
            params: &ctx.global,
        },
        wo,
        material,
        heap,
        &mut NoRecord,
    );
    let full = full_precision_estimate(ctx, hit.p, n, wo, material, &ctx.global, heap);
    Some((
        direct + Rgb::ZERO + indirect + Rgb::ZERO,
        direct + Rgb::ZERO + full + Rgb::ZERO,
    ))
}

/// The global estimate from the traced photons behind the map's nodes.
fn full_precision_estimate(
    ctx: &Context,
    x: Vec3,
    n: Vec3,
    wo: Vec3,
    material: &Material,
    params: &GatherParams,
    heap: &mut NearestHeap,
) -> Rgb {
    let global = &ctx.maps.global;
    let map = &global.map;
    let max_r2 = params.max_radius * params.max_radius;
    // Every photon within the maximum radius, nearest first; then the first n that
    // pass the tests with full-precision values.
    map.locate(x, map.len(), max_r2, |_| None, heap, &mut NoSearchRecord);
    let mut taken: Vec<(f32, &TracedPhoton)> = Vec::with_capacity(params.n);
    for nb in heap.sorted() {
        if taken.len() == params.n {
            break;
        }
        let tp = &global.pass.photons[global.order[nb.index as usize] as usize];
        let excluded =
            params.use_photons == Use::IndirectOnly && (tp.flags.direct || tp.flags.caustic);
        if excluded || tp.wi.dot(n) <= 0.0 || tp.n.dot(n) < NORMAL_COS_MIN {
            continue;
        }
        taken.push((nb.d2, tp));
    }
    let full = taken.len() == params.n;
    let found = Found {
        r2: if full {
            taken[taken.len() - 1].0
        } else {
            max_r2
        },
        bound: if full { Bound::Count } else { Bound::Radius },
        count: taken.len(),
    };
    if found.count == 0 {
        return Rgb::ZERO;
    }
    let r = found.r2.sqrt();
    let scale =
        params.estimator_factor(&found) * params.filter_norm() / (std::f32::consts::PI * found.r2);
    let mut sum = Rgb::ZERO;
    for (d2, tp) in taken {
        sum += material.brdf(tp.wi, wo, n) * tp.power * params.weight(d2.sqrt(), r);
    }
    sum * scale
}
