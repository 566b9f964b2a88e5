//! SPPM's error against CPU time, against a path-traced reference, in one run; and the
//! same error figures for the default method (`--method jensen`).
//!
//! ```text
//! cargo run --release --example sppm_time                          # cornell.json, 256², R0 chosen
//! cargo run --release --example sppm_time -- --radius 10 --budget 100
//! cargo run --release --example sppm_time -- --scene scenes/smallppm.json
//! cargo run --release --example sppm_time -- --method jensen       # the defaults, same figures
//! ```
//!
//! Flags: `--scene FILE` (default scenes/cornell.json), `--size W` (width, default 256;
//! the height keeps the scene's aspect), `--radius R` (SPPM's R0; default: chosen by
//! `sppm::initial_radius`), `--photons M` (per iteration, default 100,000), `--alpha A`,
//! `--budget S` (CPU seconds of SPPM, default 100), `--iterations N` (at most, default
//! 100,000), `--reference-spp N` (default 4096), `--spp N` (for `--method jensen`),
//! `--edge-samples N` (for `--method jensen`; 0: one sample per pixel everywhere),
//! `--shadow-rays N`, `--penumbra-rays N`, `--out FILE` (default target/sppm-time.json).
//!
//! 1. The reference: the path tracer with N samples per pixel jittered over the pixel
//!    (SPPM jitters its eye paths, and so does the default method's supersampling at
//!    edges), sums cached in target/reference/ and extended when more are asked for.
//! 2. SPPM with the scene's settings at 100,000 photons per iteration, one iteration
//!    after another until the CPU budget is spent. After every iteration the process's
//!    CPU time (user + system over all threads, from /proc/self/stat; the reference is
//!    made before and not counted) and the image's errors are written down. SPPM is
//!    progressive: the image after iteration k is exactly what a run stopped there would
//!    give, so one run gives the whole curve.
//!
//! Errors, over the pixels that neither see a light nor lie within 2 pixels of one:
//! the mean per channel; the 16 blocks of a 4 × 4 grid over the image, each block's mean
//! of R + G + B against the reference's (worst block); the share of 4 × 4-pixel blocks
//! within 2 %; and the relative RMSE, √(mean over pixels and channels of (image −
//! reference)²) divided by the reference's mean, raw and with the reference's own
//! noise (its variance of the mean) subtracted from the mean square.

#[allow(dead_code)] // each example uses part of it
#[path = "reference/mod.rs"]
mod reference_sums;
use reference_sums::{Reference, Sums};

use photonscope::NoRecord;
use photonscope::Rgb;
use photonscope::{build_maps, load_scene, method_name, BuildOptions, Scene, Settings, Silent};
use photonscope::{light_mask, Context, Scratch, LIGHT_MARGIN};
use photonscope::{render_frame, render_sample};
use photonscope::{render_sppm, SppmOptions};
use rayon::prelude::*;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// CPU seconds of this process so far (all threads, user + system).
fn cpu_seconds() -> f64 {
    let s = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the command name, which is in parentheses and may hold spaces.
    let rest = s.rsplit_once(')').map_or("", |r| r.1);
    let f: Vec<&str> = rest.split_whitespace().collect();
    // utime and stime are fields 14 and 15 of the line, 12 and 13 after the name.
    let ticks = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    // Linux reports them in USER_HZ, 100 per second on every architecture it runs.
    (ticks(11) + ticks(12)) / 100.0
}

/// Samples k of the reference have stream (seed 1000, pixel, k): a longer reference
/// holds a shorter one. Sums cached in `path`, extended 256 samples at a time.
fn reference(scene: &Scene, base: &Settings, path: &Path, spp: u64) -> Reference {
    let (w, h) = (base.render.width, base.render.height);
    let mut sums = Sums::read_or_empty(path, (w * h) as usize);
    let mut s = base.clone();
    s.render.method = method_name("pathtrace");
    // More than one sample per pixel: render_sample jitters each over the pixel.
    s.render.spp = 65536;
    s.photons.seed = 1000;
    let maps = photonscope::PhotonMaps::default();
    let ctx = Context::new(scene, &s, &maps);
    let t = Instant::now();
    while sums.frames < spp {
        let batch = (spp - sums.frames).min(256) as u32;
        let first = sums.frames as u32;
        let batch_sums: Vec<[f64; 6]> = (0..w * h)
            .into_par_iter()
            .map_init(Scratch::default, |scratch, i| {
                let mut a = [0.0f64; 6];
                for k in first..first + batch {
                    let l = render_sample(&ctx, i % w, i / w, k, scratch, &mut NoRecord);
                    for c in 0..3 {
                        a[c] += l[c] as f64;
                        a[c + 3] += (l[c] as f64).powi(2);
                    }
                }
                a
            })
            .collect();
        for (i, a) in batch_sums.iter().enumerate() {
            for (c, x) in a.iter().enumerate() {
                sums.v[6 * i + c] += x;
            }
        }
        sums.frames += batch as u64;
        sums.write(path);
        eprintln!(
            "reference: {} of {spp} samples per pixel, {:.0} s",
            sums.frames,
            t.elapsed().as_secs_f64()
        );
    }
    sums.reference()
}

/// The errors of one image.
#[derive(Clone, Debug, serde::Serialize)]
struct Errors {
    /// Relative error of the mean, per channel.
    mean: [f64; 3],
    /// Each of the 16 blocks of a 4 × 4 grid: relative error of its mean of R + G + B.
    grid: Vec<f64>,
    /// The largest of those, by size.
    worst_grid_block: f64,
    /// Share of the 4 × 4-pixel blocks (at least half unmasked) within 2 %.
    small_blocks_within_2: f64,
    /// √MSE / mean of the reference.
    rel_rmse_raw: f64,
    /// The same with the reference's noise subtracted from the MSE.
    rel_rmse: f64,
}

fn errors(img: &[Rgb], r: &Reference, mask: &[bool], w: u32, h: u32) -> Errors {
    let (mut sa, mut sb) = ([0.0f64; 3], [0.0f64; 3]);
    let (mut se, mut noise, mut count) = (0.0f64, 0.0f64, 0usize);
    for i in 0..img.len() {
        if mask[i] {
            continue;
        }
        count += 1;
        for c in 0..3 {
            let a = img[i][c] as f64;
            sa[c] += a;
            sb[c] += r.mean[i][c];
            se += (a - r.mean[i][c]).powi(2);
            noise += r.var_of_mean[i][c];
        }
    }
    let ref_mean = sb.iter().sum::<f64>() / (3 * count) as f64;
    let block = |x0: u32, y0: u32, bw: u32, bh: u32| {
        let (mut a, mut b, mut k) = (0.0, 0.0, 0u32);
        for y in y0..(y0 + bh).min(h) {
            for x in x0..(x0 + bw).min(w) {
                let i = (y * w + x) as usize;
                if !mask[i] {
                    a += (img[i][0] + img[i][1] + img[i][2]) as f64;
                    b += r.mean[i].iter().sum::<f64>();
                    k += 1;
                }
            }
        }
        (a, b, k)
    };
    let grid: Vec<f64> = (0..16)
        .map(|k| {
            let (gx, gy) = (k % 4, k / 4);
            let (a, b, _) = block(gx * w / 4, gy * h / 4, w / 4, h / 4);
            if b > 0.0 {
                (a - b) / b
            } else {
                0.0
            }
        })
        .collect();
    let (mut within, mut blocks) = (0u32, 0u32);
    for by in 0..h / 4 {
        for bx in 0..w / 4 {
            let (a, b, k) = block(bx * 4, by * 4, 4, 4);
            if k >= 8 && b > 0.0 {
                blocks += 1;
                within += u32::from((a - b).abs() / b <= 0.02);
            }
        }
    }
    let mse = se / (3 * count) as f64;
    Errors {
        mean: [0, 1, 2].map(|c| (sa[c] - sb[c]) / sb[c]),
        worst_grid_block: grid.iter().fold(0.0f64, |m, e| m.max(e.abs())),
        grid,
        small_blocks_within_2: within as f64 / blocks.max(1) as f64,
        rel_rmse_raw: mse.sqrt() / ref_mean,
        rel_rmse: (mse - noise / (3 * count) as f64).max(0.0).sqrt() / ref_mean,
    }
}

/// One iteration: its number, the CPU seconds so far and the image's errors.
type Row = (u32, f64, Errors);

/// The CPU budget: the run stops after the iteration that spends it.
struct Budget {
    start: f64,
    budget: f64,
}

impl Budget {
    fn spent(&self) -> bool {
        cpu_seconds() - self.start >= self.budget
    }
}

fn pct(x: f64) -> String {
    format!("{:+.2}%", 100.0 * x)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let arg = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .cloned()
    };
    let num = |name: &str| {
        arg(name).map(|v| {
            v.parse::<f64>()
                .unwrap_or_else(|_| panic!("{name} takes a number"))
        })
    };
    let scene_path = root().join(arg("--scene").unwrap_or("scenes/cornell.json".into()));
    let (scene, mut base) = load_scene(&scene_path).unwrap_or_else(|e| panic!("{e}"));
    let w = num("--size").map_or(256, |v| v as u32);
    let h = (w as u64 * base.render.height as u64 / base.render.width as u64) as u32;
    base.render.width = w;
    base.render.height = h;
    base.render.spp = 1;
    let spp = num("--reference-spp").map_or(4096, |v| v as u64);
    let stem = scene_path
        .file_stem()
        .unwrap()
        .to_string_lossy()
        .to_string();
    let ref_path = root().join(format!(
        "target/reference/{stem}-{w}x{h}-pathtrace-pixel-sums.bin"
    ));
    let r = reference(&scene, &base, &ref_path, spp);
    let mask = light_mask(&scene, w, h, LIGHT_MARGIN);
    let out_path = arg("--out").map_or(root().join("target/sppm-time.json"), PathBuf::from);
    println!(
        "{stem} at {w}×{h}; reference: path tracer, {} samples per pixel jittered over the pixel; {} pixels masked (lights and {LIGHT_MARGIN} pixels around)",
        r.frames,
        mask.iter().filter(|m| **m).count()
    );

    if arg("--method").as_deref() == Some("jensen") {
        let mut s = base.clone();
        s.render.method = method_name("jensen");
        if let Some(v) = num("--spp") {
            s.render.spp = v as u32;
        }
        if let Some(v) = num("--edge-samples") {
            s.render.edge_samples = v as u32;
        }
        let c0 = cpu_seconds();
        let t = Instant::now();
        let maps = build_maps(&scene, &s, BuildOptions::default(), &Silent);
        let ctx = Context::new(&scene, &s, &maps);
        let frame = render_frame(&ctx, &Silent);
        let (cpu, wall) = (cpu_seconds() - c0, t.elapsed().as_secs_f64());
        let e = errors(&frame.pixels, &r, &mask, w, h);
        println!(
            "jensen, spp {}, edge samples {}: {cpu:.2} CPU-s ({wall:.2} s wall); mean {} {} {}; worst of the 16 grid blocks {:.2}%; 4×4-pixel blocks within 2%: {:.1}%; relative RMSE {:.4} (raw {:.4})",
            s.render.spp,
            s.render.edge_samples,
            pct(e.mean[0]),
            pct(e.mean[1]),
            pct(e.mean[2]),
            100.0 * e.worst_grid_block,
            100.0 * e.small_blocks_within_2,
            e.rel_rmse,
            e.rel_rmse_raw
        );
        println!(
            "  grid blocks: {}",
            e.grid.iter().map(|x| pct(*x)).collect::<Vec<_>>().join(" ")
        );
        let out = json!({"scene": stem, "width": w, "height": h, "reference_spp": r.frames,
            "method": "jensen", "spp": s.render.spp, "cpu_seconds": cpu, "wall_seconds": wall, "errors": e});
        std::fs::write(&out_path, serde_json::to_string_pretty(&out).unwrap()).unwrap();
        println!("wrote {}", out_path.display());
        return;
    }

    let mut s = base.clone();
    s.render.method = method_name("sppm");
    s.sppm.photons_per_iteration = num("--photons").map_or(100_000, |v| v as u64);
    s.sppm.iterations = num("--iterations").map_or(100_000, |v| v as u32);
    if let Some(a) = num("--alpha") {
        s.sppm.alpha = a as f32;
    }
    s.sppm.initial_radius = num("--radius").map(|v| v as f32);
    if let Some(v) = num("--shadow-rays") {
        s.render.shadow_rays = v as u32;
    }
    if let Some(v) = num("--penumbra-rays") {
        s.render.penumbra_rays = v as u32;
    }
    let budget = Budget {
        start: cpu_seconds(),
        budget: num("--budget").unwrap_or(100.0),
    };
    // Every iteration's errors; the CPU time they take is not counted.
    let measured: Mutex<(f64, Vec<Row>)> = Mutex::new((0.0, Vec::new()));
    let hook = |k: u32, f: &photonscope::Frame| {
        let c = cpu_seconds();
        let mut m = measured.lock().unwrap();
        let t = c - budget.start - m.0;
        let e = errors(&f.pixels, &r, &mask, w, h);
        m.1.push((k, t, e));
        m.0 += cpu_seconds() - c;
    };
    let spent = || budget.spent();
    let run = render_sppm(
        &scene,
        &s,
        &SppmOptions {
            snapshot_every: None,
            watch: None,
            reference: None,
            on_iteration: Some(&hook),
            stop_early: Some(&spent),
            budget: None,
        },
        &photonscope::Silent,
    )
    .unwrap_or_else(|e| {
        eprintln!("sppm_time: {e}");
        std::process::exit(2)
    });
    let (_, rows) = measured.into_inner().unwrap();
    println!(
        "sppm: R0 {:.3} ({}), {} photons per iteration, α {:.3}, {} iterations in {:.1} CPU-s",
        run.initial_radius,
        if s.sppm.initial_radius.is_some() {
            "given"
        } else {
            "chosen from the photon density"
        },
        s.sppm.photons_per_iteration,
        s.sppm.alpha,
        run.stats.len(),
        rows.last().map_or(0.0, |r| r.1)
    );
    println!(
        "  wall time in eye passes {:.1} s, photon passes {:.1} s, gathers {:.1} s",
        run.times[0].as_secs_f64(),
        run.times[1].as_secs_f64(),
        run.times[2].as_secs_f64()
    );
    for (k, t, e) in &rows {
        if k.is_power_of_two() || *k as usize == rows.len() {
            println!(
                "  iteration {k:>5}  {t:>7.2} CPU-s  mean {} {} {}  worst grid block {:.2}%  4×4 within 2% {:.1}%  rel RMSE {:.4} (raw {:.4})",
                pct(e.mean[0]),
                pct(e.mean[1]),
                pct(e.mean[2]),
                100.0 * e.worst_grid_block,
                100.0 * e.small_blocks_within_2,
                e.rel_rmse,
                e.rel_rmse_raw
            );
        }
    }
    // pbrt-v3's relative RMSE on the Cornell box (issue 22), measured against a 4096-spp
    // reference whose own noise is about 0.015: taken out in quadrature here.
    let pbrt = [(3.3, 0.151), (10.7, 0.076), (30.6, 0.050), (94.9, 0.034)];
    for (t, e) in pbrt {
        let clean = (e * e - 0.015f64 * 0.015).sqrt();
        if let Some(row) = rows.iter().rfind(|r| r.1 <= t) {
            let m = row.2.rel_rmse;
            println!(
                "  at {t:>5.1} CPU-s (iteration {}): relative RMSE {m:.4}; pbrt-v3 {e:.3} ({clean:.4} without its reference's noise): {:.2}× lower",
                row.0,
                clean / m
            );
        }
    }
    let rows: Vec<_> = rows
        .iter()
        .map(|(k, t, e)| json!({"iteration": k, "cpu_seconds": t, "errors": e}))
        .collect();
    let out = json!({"scene": stem, "width": w, "height": h, "reference_spp": r.frames, "method": "sppm",
        "initial_radius": run.initial_radius, "photons_per_iteration": s.sppm.photons_per_iteration,
        "alpha": s.sppm.alpha, "threads": rayon::current_num_threads(), "iterations": rows});
    std::fs::write(&out_path, serde_json::to_string_pretty(&out).unwrap()).unwrap();
    println!("wrote {}", out_path.display());
}
