//! The Cornell box at its defaults against the path tracer, at equal time, in one run.
//!
//! ```text
//! cargo run --release --example equal_time                # 256×256, scenes/cornell.json
//! cargo run --release --example equal_time -- --error 0.1 # the cache's a, overridden
//! ```
//!
//! Overrides: `--error A`, `--min-spacing R`, `--max-spacing R`, `--photons N`,
//! `--gather N`, `--final-gather N`, `--shadow-rays N`, `--seed S`, `--no-cache`;
//! `--quick` stops the path tracer at equal time (the ratio then comes from 1/√t only);
//! `--reference-spp N` asks for a reference of N frames; `--error-map FILE` writes a figure
//! of the blocks more than 2% off, by the size and sign of their error, over the dimmed
//! reference (docs/equal-time-error.png); `--raw FILE` writes the photon mapper's
//! image as little-endian f32 R, G, B per pixel, row by row (to compare runs of several
//! seeds).
//!
//! 1. A reference: the path tracer, `REFERENCE_SPP` independent one-sample frames
//!    (seeds 1000, 1001, …) averaged per pixel, with each pixel's variance. Every frame
//!    shoots its camera ray through the pixel centre, as the photon mapper does at one
//!    sample per pixel, so both estimate the same pixel value and edges do not count as
//!    error. Its running sums are cached in target/reference/ (about 13 minutes on 2
//!    cores, once) and extended when more frames are asked for.
//! 2. photonscope's defaults (jensen, final gathering through the irradiance cache),
//!    timed from the photon passes to the finished frame.
//! 3. The path tracer in the same wall time: one-sample frames (seeds 2³², …) added
//!    until that time is spent; then more frames until its RMSE falls to the photon
//!    mapper's (or 20 times the time has passed), which gives the time ratio at equal
//!    RMSE, measured.
//!
//! Pixels whose centre ray sees the light directly are masked. Errors: the mean per
//! channel; every 4×4 block's mean of (R + G + B); relative RMSE over pixels and channels
//! divided by the reference's mean, with the reference's own noise (its variance of the
//! mean) subtracted from the mean squared error. Writes target/equal-time.json.

#[allow(dead_code)] // each example uses part of it
#[path = "reference/mod.rs"]
mod reference_sums;
use reference_sums::{Reference, Sums};

use photonscope::render_frame;
use photonscope::Context;
use photonscope::{
    build_maps, load_scene, method_name, BuildOptions, MethodName, Scene, Settings, Silent,
};
use photonscope::{Material, Rgb};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::time::Instant;

const SIZE: u32 = 256;
/// Frames in the reference unless `--reference-spp` asks for another count.
const REFERENCE_SPP: u64 = 32768;
/// The equal-time path tracer's first stream seed: far above the reference's.
const PATHTRACE_SEED: u64 = 1 << 32;
const BLOCK: u32 = 4;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn settings_for(base: &Settings, method: MethodName, seed: u64) -> Settings {
    let mut s = base.clone();
    s.render.method = method;
    s.render.width = SIZE;
    s.render.height = SIZE;
    s.render.spp = 1;
    // The reference goes through the pixel centres: so does every sample here, edges
    // included (examples/sppm_time.rs measures the supersampled defaults against a
    // reference averaged over each pixel).
    s.render.edge_samples = 0;
    s.photons.seed = seed;
    s
}

/// One path-traced frame through the pixel centres with stream seed `seed`.
fn pathtrace_frame(scene: &Scene, base: &Settings, seed: u64) -> Vec<Rgb> {
    let s = settings_for(base, method_name("pathtrace"), seed);
    let maps = build_maps(scene, &s, BuildOptions::default(), &Silent);
    render_frame(&Context::new(scene, &s, &maps), &Silent).pixels
}

/// The reference at `spp` frames: the cached sums, extended by the frames they lack
/// (frame k has stream seed 1000 + k, so a longer reference contains a shorter one).
fn reference(scene: &Scene, base: &Settings, path: &Path, spp: u64) -> Reference {
    let n = (SIZE * SIZE) as usize;
    let mut sums = Sums::read_or_empty(path, n);
    if sums.frames < spp {
        eprintln!(
            "rendering the reference: frames {} to {spp} (cached in {})",
            sums.frames,
            path.display()
        );
    }
    let t = Instant::now();
    while sums.frames < spp {
        let f = pathtrace_frame(scene, base, 1000 + sums.frames);
        for (i, p) in f.iter().enumerate() {
            sums.add(i, [p[0] as f64, p[1] as f64, p[2] as f64]);
        }
        sums.frames += 1;
        if sums.frames.is_multiple_of(512) || sums.frames == spp {
            sums.write(path);
            eprintln!(
                "  {} frames, {:.0} s",
                sums.frames,
                t.elapsed().as_secs_f64()
            );
        }
    }
    sums.reference()
}

/// Pixels whose centre ray sees a light's surface directly.
fn light_mask(scene: &Scene) -> Vec<bool> {
    (0..SIZE * SIZE)
        .map(|i| {
            let ray =
                scene
                    .camera
                    .ray((i % SIZE) as f32 + 0.5, (i / SIZE) as f32 + 0.5, SIZE, SIZE);
            scene
                .geometry
                .intersect(&ray, f32::INFINITY)
                .is_some_and(|h| matches!(scene.material(h.tag), Material::Emitter { .. }))
        })
        .collect()
}

struct Errors {
    /// Relative error of the mean, per channel.
    mean: [f64; 3],
    /// Largest relative error of a 4×4 block's mean of R + G + B.
    worst_block: f64,
    /// Where it is (block column, row).
    worst_at: (u32, u32),
    /// That block's mean of R + G + B per pixel: image, reference.
    worst_values: (f64, f64),
    /// Largest error of a 4×4 block's mean of R + G + B relative to the whole image's
    /// mean of R + G + B (a dark block counts by what it adds to the picture).
    worst_block_of_mean: f64,
    /// Share of the blocks whose error is within 2%, 5% and 10% of their own value.
    blocks_within: [f64; 3],
    /// The reference's own noise on a block's mean (standard error relative to the
    /// block's value): median and largest over the blocks.
    reference_block_noise: (f64, f64),
    /// Relative RMSE with the reference's noise subtracted.
    rel_rmse: f64,
}

/// One 4×4 block's sums of R + G + B over its unmasked pixels.
struct Block {
    /// The image's sum.
    a: f64,
    /// The reference's sum.
    b: f64,
    /// Unmasked pixels.
    count: usize,
    /// The variance of the reference's sum.
    var: f64,
}

fn block(img: &[[f64; 3]], r: &Reference, mask: &[bool], bx: u32, by: u32) -> Block {
    let (mut a, mut b, mut count, mut var) = (0.0, 0.0, 0, 0.0);
    for y in by * BLOCK..(by + 1) * BLOCK {
        for x in bx * BLOCK..(bx + 1) * BLOCK {
            let i = (y * SIZE + x) as usize;
            if !mask[i] {
                a += img[i].iter().sum::<f64>();
                b += r.mean[i].iter().sum::<f64>();
                // R, G and B of a pixel come from the same paths: their errors add, so
                // the variance of their sum is at most (Σ σ_c)².
                var += r.var_of_mean[i]
                    .iter()
                    .map(|v| v.sqrt())
                    .sum::<f64>()
                    .powi(2);
                count += 1;
            }
        }
    }
    Block { a, b, count, var }
}

/// Blocks cut by the light's mask are left out (fewer than half their pixels).
fn counted(count: usize, b: f64) -> bool {
    count >= (BLOCK * BLOCK / 2) as usize && b > 0.0
}

fn errors(img: &[[f64; 3]], r: &Reference, mask: &[bool]) -> Errors {
    let keep: Vec<usize> = (0..img.len()).filter(|&i| !mask[i]).collect();
    let mut mean = [0.0; 3];
    let (mut sa, mut sb) = ([0.0f64; 3], [0.0f64; 3]);
    let (mut se, mut noise) = (0.0f64, 0.0f64);
    for &i in &keep {
        for c in 0..3 {
            sa[c] += img[i][c];
            sb[c] += r.mean[i][c];
            se += (img[i][c] - r.mean[i][c]).powi(2);
            noise += r.var_of_mean[i][c];
        }
    }
    for c in 0..3 {
        mean[c] = (sa[c] - sb[c]) / sb[c];
    }
    let ref_mean = sb.iter().sum::<f64>() / (3 * keep.len()) as f64;
    let mse = ((se - noise) / (3 * keep.len()) as f64).max(0.0);
    let (mut worst_block, mut worst_at, mut worst_values) = (0.0f64, (0, 0), (0.0, 0.0));
    let mut worst_block_of_mean = 0.0f64;
    let (mut within, mut blocks) = ([0u32; 3], 0u32);
    let mut ref_noise: Vec<f64> = Vec::new();
    for by in 0..SIZE / BLOCK {
        for bx in 0..SIZE / BLOCK {
            let Block { a, b, count, var } = block(img, r, mask, bx, by);
            if counted(count, b) {
                let e = (a - b).abs() / b;
                blocks += 1;
                ref_noise.push(var.sqrt() / b);
                for (k, limit) in [0.02, 0.05, 0.10].into_iter().enumerate() {
                    within[k] += u32::from(e <= limit);
                }
                let e_mean = (a - b).abs() / count as f64 / (3.0 * ref_mean);
                worst_block_of_mean = worst_block_of_mean.max(e_mean);
                if e > worst_block {
                    (worst_block, worst_at) = (e, (bx, by));
                    worst_values = (a / count as f64, b / count as f64);
                }
            }
        }
    }
    Errors {
        mean,
        worst_block,
        worst_at,
        worst_values,
        worst_block_of_mean,
        blocks_within: within.map(|w| w as f64 / blocks.max(1) as f64),
        reference_block_noise: {
            ref_noise.sort_by(f64::total_cmp);
            (
                ref_noise.get(ref_noise.len() / 2).copied().unwrap_or(0.0),
                ref_noise.last().copied().unwrap_or(0.0),
            )
        },
        rel_rmse: mse.sqrt() / ref_mean,
    }
}

/// The error map: the reference, dimmed, with every 4×4 block that is more than 2% off
/// filled by the size and sign of its error, as a figure with its legend and notes.
fn write_error_map(
    img: &[[f64; 3]],
    r: &Reference,
    mask: &[bool],
    e: &Errors,
    what: &str,
    path: &Path,
) {
    use photonscope::linear_to_srgb8;
    use photonscope::{okabe_ito, Canvas, Figure, FigureDescription, Mark};
    // Two plot pixels per image pixel, so that a block is 8 × 8 on the page.
    let zoom = 2;
    let side = SIZE * zoom;
    let mut plot = Canvas::new(side, side, photonscope::BLACK).unwrap();
    let rgb: Vec<u8> = (0..side * side)
        .flat_map(|k| {
            let i = ((k / side / zoom) * SIZE + (k % side) / zoom) as usize;
            r.mean[i].map(|v| linear_to_srgb8(v as f32))
        })
        .collect();
    plot.put_rgb8(&rgb, 0.45);
    let classes = [
        (
            0.05,
            f64::INFINITY,
            okabe_ito::VERMILLION,
            "more than 5% too bright",
        ),
        (0.02, 0.05, okabe_ito::ORANGE, "2–5% too bright"),
        (-0.05, -0.02, okabe_ito::SKY_BLUE, "2–5% too dark"),
        (
            f64::NEG_INFINITY,
            -0.05,
            okabe_ito::BLUE,
            "more than 5% too dark",
        ),
    ];
    let mut counts = [0u32; 4];
    for by in 0..SIZE / BLOCK {
        for bx in 0..SIZE / BLOCK {
            let Block { a, b, count, .. } = block(img, r, mask, bx, by);
            if !counted(count, b) {
                continue;
            }
            let err = (a - b) / b;
            if let Some(k) = classes.iter().position(|c| err > c.0 && err <= c.1) {
                counts[k] += 1;
                let (x, y, w) = (
                    (bx * BLOCK * zoom) as i32,
                    (by * BLOCK * zoom) as i32,
                    (BLOCK * zoom) as i32,
                );
                plot.rect(x, y, w, w, classes[k].2);
            }
        }
    }
    let pct = |x: f64| x * 100.0;
    let mut d = FigureDescription::new(
        "equal-time-error.png",
        "compare",
        "Each 4×4 block's error against a path-traced reference",
        format!(
            "cornell.json at {SIZE}×{SIZE} · {what} · reference: {} path-traced samples per pixel centre",
            r.frames
        ),
    );
    for (k, c) in classes.iter().enumerate() {
        d = d.entry(format!("{} ({} blocks)", c.3, counts[k]), c.2, Mark::Area);
    }
    let d = d
        .note(format!(
            "Unmarked blocks are within 2% (the reference, dimmed, underneath): {:.1}% of the blocks; {:.1}% are within 5%; the worst is {:.1}% off.",
            pct(e.blocks_within[0]),
            pct(e.blocks_within[1]),
            pct(e.worst_block)
        ))
        .note(format!(
            "A block's error is its mean of R + G + B against the reference's; the reference's own standard error on a block is at most {:.2}%. Pixels that see the light are left out.",
            pct(e.reference_block_noise.1)
        ));
    let fig = Figure::new(d, &plot).unwrap();
    std::fs::write(path, fig.png().unwrap()).unwrap();
}

fn to_f64(v: &[Rgb]) -> Vec<[f64; 3]> {
    v.iter()
        .map(|p| [p.x as f64, p.y as f64, p.z as f64])
        .collect()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let flag = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
            .map(|v| {
                v.parse::<f64>()
                    .unwrap_or_else(|_| panic!("{name} takes a number"))
            })
    };
    let quick = args.iter().any(|a| a == "--quick");
    let scene_path = root().join("scenes/cornell.json");
    let (scene, mut base) = load_scene(&scene_path).unwrap_or_else(|e| panic!("{e}"));
    // Overrides, to see how the settings trade time for error.
    let p = &mut base.photons;
    if let Some(v) = flag("--error") {
        p.cache.error = v as f32;
    }
    if let Some(v) = flag("--min-spacing") {
        p.cache.min_spacing = v as f32;
    }
    if let Some(v) = flag("--max-spacing") {
        p.cache.max_spacing = v as f32;
    }
    if let Some(v) = flag("--photons") {
        p.global = v as u64;
    }
    if let Some(v) = flag("--gather") {
        p.gather = v as usize;
    }
    if let Some(v) = flag("--final-gather") {
        p.final_gather = v as u32;
    }
    if args.iter().any(|a| a == "--no-cache") {
        p.cache.enabled = false;
    }
    if let Some(v) = flag("--seed") {
        p.seed = v as u64;
    }
    if let Some(v) = flag("--shadow-rays") {
        base.render.shadow_rays = v as u32;
    }
    let ref_path = root().join(format!(
        "target/reference/cornell-{SIZE}-pathtrace-centre-sums.bin"
    ));
    let spp = flag("--reference-spp").map_or(REFERENCE_SPP, |v| v as u64);
    let r = reference(&scene, &base, &ref_path, spp);
    let mask = light_mask(&scene);

    // 2. The defaults, timed from photons to frame.
    let pm = settings_for(&base, method_name("jensen"), base.photons.seed);
    let t = Instant::now();
    let maps = build_maps(&scene, &pm, BuildOptions::default(), &Silent);
    let t_maps = t.elapsed().as_secs_f64();
    let ctx = Context::new(&scene, &pm, &maps);
    let t_cache = t.elapsed().as_secs_f64() - t_maps;
    let records = ctx.cache.as_ref().map_or(0, |c| c.records.len());
    let frame = render_frame(&ctx, &Silent);
    let t_pm = t.elapsed().as_secs_f64();
    let e_pm = errors(&to_f64(&frame.pixels), &r, &mask);
    if let Some(i) = args.iter().position(|a| a == "--raw") {
        let b: Vec<u8> = frame
            .pixels
            .iter()
            .flat_map(|p| [p.x, p.y, p.z])
            .flat_map(|x| x.to_le_bytes())
            .collect();
        std::fs::write(&args[i + 1], b).unwrap();
    }
    if let Some(i) = args.iter().position(|a| a == "--error-map") {
        let what = format!(
            "photonscope's defaults but one sample through each pixel centre (--edge-samples 0, as the reference), final gather {} rays, a = {}, {:.2} s",
            base.photons.final_gather, base.photons.cache.error, t_pm
        );
        write_error_map(
            &to_f64(&frame.pixels),
            &r,
            &mask,
            &e_pm,
            &what,
            Path::new(&args[i + 1]),
        );
    }

    // 3. The path tracer: frames until the photon mapper's time, then until its RMSE.
    let n = (SIZE * SIZE) as usize;
    let mut acc = vec![[0.0f64; 3]; n];
    let mut frames = 0u32;
    let t = Instant::now();
    let mut equal_time: Option<(u32, f64, Errors)> = None;
    let mut equal_rmse: Option<(u32, f64, f64)> = None;
    loop {
        let f = pathtrace_frame(&scene, &base, PATHTRACE_SEED + frames as u64);
        for (a, p) in acc.iter_mut().zip(&f) {
            for c in 0..3 {
                a[c] += p[c] as f64;
            }
        }
        frames += 1;
        let elapsed = t.elapsed().as_secs_f64();
        let img: Vec<[f64; 3]> = acc.iter().map(|a| a.map(|x| x / frames as f64)).collect();
        let e = errors(&img, &r, &mask);
        if equal_time.is_none() && elapsed >= t_pm {
            equal_time = Some((frames, elapsed, e));
            continue;
        }
        if equal_time.is_some() && quick {
            break;
        }
        if equal_time.is_some() && e.rel_rmse <= e_pm.rel_rmse {
            equal_rmse = Some((frames, elapsed, e.rel_rmse));
            break;
        }
        if elapsed > 20.0 * t_pm {
            break;
        }
    }
    let (pt_frames, pt_time, e_pt) = equal_time.expect("the path tracer ran");
    let pct = |x: f64| x * 100.0;
    println!("scenes/cornell.json at {SIZE}×{SIZE}, reference: path tracer, {} samples per pixel centre, light masked", r.frames);
    println!(
        "photonscope defaults (jensen, final gather {} rays, irradiance cache a = {}, {records} records): {t_pm:.2} s (photon maps {t_maps:.2} s, cache {t_cache:.2} s, eye pass {:.2} s)",
        base.photons.final_gather,
        base.photons.cache.error,
        t_pm - t_maps - t_cache
    );
    println!(
        "  mean error per channel {:+.2}% {:+.2}% {:+.2}%, worst 4×4 block {:.2}% at block {:?} (R+G+B {:.4} vs {:.4}; {:.2}% of the image mean at worst), relative RMSE {:.4}",
        pct(e_pm.mean[0]),
        pct(e_pm.mean[1]),
        pct(e_pm.mean[2]),
        pct(e_pm.worst_block),
        e_pm.worst_at,
        e_pm.worst_values.0,
        e_pm.worst_values.1,
        pct(e_pm.worst_block_of_mean),
        e_pm.rel_rmse
    );
    println!(
        "  blocks within 2%: {:.1}%, within 5%: {:.1}%, within 10%: {:.1}% (the reference's own standard error on a block: median {:.2}%, largest {:.2}%)",
        pct(e_pm.blocks_within[0]),
        pct(e_pm.blocks_within[1]),
        pct(e_pm.blocks_within[2]),
        pct(e_pm.reference_block_noise.0),
        pct(e_pm.reference_block_noise.1)
    );
    println!(
        "path tracer in the same time: {pt_frames} samples per pixel in {pt_time:.2} s, mean error {:+.2}% {:+.2}% {:+.2}%, worst block {:.2}%, relative RMSE {:.4}",
        pct(e_pt.mean[0]),
        pct(e_pt.mean[1]),
        pct(e_pt.mean[2]),
        pct(e_pt.worst_block),
        e_pt.rel_rmse
    );
    // RMSE ∝ 1/√t for the path tracer: the time it would need for the photon mapper's RMSE.
    let predicted = pt_time * (e_pt.rel_rmse / e_pm.rel_rmse).powi(2);
    let measured = equal_rmse;
    match measured {
        Some((f, t, e)) => println!(
            "path tracer to equal RMSE: {f} samples per pixel, {t:.2} s (RMSE {e:.4}): {:.1} times the photon mapper's time (from 1/√t: {:.1})",
            t / t_pm,
            predicted / t_pm
        ),
        None => println!(
            "path tracer did not reach the photon mapper's RMSE within 20 times its time; from 1/√t it needs {:.1} times",
            predicted / t_pm
        ),
    }
    let out = json!({
        "scene": "scenes/cornell.json",
        "size": SIZE,
        "reference_spp": r.frames,
        "threads": rayon::current_num_threads(),
        "photon_mapper": {
            "final_gather": base.photons.final_gather,
            "cache_error": base.photons.cache.error,
            "records": records,
            "seconds": t_pm,
            "seconds_maps": t_maps,
            "seconds_cache": t_cache,
            "mean_error": e_pm.mean,
            "worst_block": e_pm.worst_block,
            "worst_block_of_image_mean": e_pm.worst_block_of_mean,
            "blocks_within_2_5_10_percent": e_pm.blocks_within,
            "reference_block_noise_median_max": [e_pm.reference_block_noise.0, e_pm.reference_block_noise.1],
            "rel_rmse": e_pm.rel_rmse,
        },
        "pathtrace_equal_time": {
            "spp": pt_frames,
            "seconds": pt_time,
            "mean_error": e_pt.mean,
            "worst_block": e_pt.worst_block,
            "rel_rmse": e_pt.rel_rmse,
        },
        "pathtrace_equal_rmse": measured.map(|(f, t, e)| json!({"spp": f, "seconds": t, "rel_rmse": e})),
        "time_ratio_equal_rmse_measured": measured.map(|(_, t, _)| t / t_pm),
        "time_ratio_equal_rmse_predicted": predicted / t_pm,
    });
    let path = root().join("target/equal-time.json");
    std::fs::write(&path, serde_json::to_string_pretty(&out).unwrap()).unwrap();
    println!("wrote {}", path.display());
}
