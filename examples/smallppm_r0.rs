//! SPPM's initial radius R0 on the smallppm scene (scenes/smallppm.json): the density
//! rule's R0 against R0 = 10 and 40, measured against a long SPPM run at a small R0.
//!
//! ```sh
//! cargo run --release --example smallppm_r0                      # 128 × 96, 64 iterations
//! cargo run --release --example smallppm_r0 -- --size 256 --reference-iterations 1024
//! cargo run --release --example smallppm_r0 -- --radii 40 --iterations 4   # one R0
//! ```
//!
//! The path tracer cannot make this scene's reference: the point light reaches the
//! floor under the glass sphere only through the glass (a caustic), and a point light is
//! found only by shadow rays, which do not pass through glass. The reference is SPPM
//! itself, at R0 = `--reference-radius` (default 1.5, a quarter of the rule's 5.7) for
//! `--reference-iterations` (default 512) iterations of 100,000 photons, α = 2/3; its
//! convergence is stated as the relative RMS difference between its image after half of
//! its iterations and after all of them (an estimate of its own remaining error, of its
//! noise and its bias together, since both shrink with the radius). It is cached in
//! target/reference/.
//!
//! Errors (no pixel is masked: the point light is not seen): relative RMSE over pixels
//! and channels divided by the reference's mean, the mean of each channel against the
//! reference's, and the worst of the 16 blocks of a 4 × 4 grid (R + G + B).

use photonscope::{initial_radius, render_sppm, Frame, Rgb, SppmOptions};
use photonscope::{load_scene, method_name, Scene, Settings, Silent};
use std::path::PathBuf;
use std::sync::Mutex;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// SPPM's images after each iteration in `keep`, at R0 `r0` (the rule's when `None`).
fn run(
    scene: &Scene,
    base: &Settings,
    r0: Option<f32>,
    iterations: u32,
    keep: &[u32],
) -> Vec<(u32, Frame)> {
    let mut s = base.clone();
    s.render.method = method_name("sppm");
    s.sppm.initial_radius = r0;
    s.sppm.iterations = iterations;
    let kept = Mutex::new(Vec::new());
    let hook = |k: u32, f: &Frame| {
        if keep.contains(&k) {
            kept.lock().unwrap().push((k, f.clone()));
        }
    };
    render_sppm(
        scene,
        &s,
        &SppmOptions {
            snapshot_every: None,
            watch: None,
            reference: None,
            on_iteration: Some(&hook),
            stop_early: None,
            budget: None,
        },
        &Silent,
    )
    .expect("sppm");
    kept.into_inner().unwrap()
}

/// Relative RMSE, mean per channel (ratio − 1) and worst of the 16 grid blocks.
fn errors(a: &Frame, r: &Frame) -> (f64, [f64; 3], f64) {
    let n = r.pixels.len() as f64;
    let (mut d2, mut sum_r, mut sum_a) = (0.0f64, [0.0f64; 3], [0.0f64; 3]);
    for (x, y) in a.pixels.iter().zip(&r.pixels) {
        let (x, y) = (x.as_dvec3(), y.as_dvec3());
        d2 += (x - y).length_squared();
        for c in 0..3 {
            sum_a[c] += x[c];
            sum_r[c] += y[c];
        }
    }
    let mean_r = (sum_r[0] + sum_r[1] + sum_r[2]) / (3.0 * n);
    let rmse = (d2 / (3.0 * n)).sqrt() / mean_r;
    let mean = std::array::from_fn(|c| sum_a[c] / sum_r[c] - 1.0);
    let (w, h) = (r.width as usize, r.height as usize);
    let mut worst = 0.0f64;
    for by in 0..4 {
        for bx in 0..4 {
            let (mut sa, mut sr) = (0.0, 0.0);
            for y in by * h / 4..(by + 1) * h / 4 {
                for x in bx * w / 4..(bx + 1) * w / 4 {
                    sa += a.pixels[y * w + x].as_dvec3().element_sum();
                    sr += r.pixels[y * w + x].as_dvec3().element_sum();
                }
            }
            if sr > 0.0 {
                worst = worst.max((sa / sr - 1.0).abs());
            }
        }
    }
    (rmse, mean, worst)
}

fn read_frame(path: &PathBuf, w: u32, h: u32) -> Option<Frame> {
    let b = std::fs::read(path).ok()?;
    if b.len() != (w * h * 12) as usize {
        return None;
    }
    let f: Vec<f32> = b
        .chunks(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect();
    let mut frame = Frame::new(w, h);
    for (p, c) in frame.pixels.iter_mut().zip(f.chunks(3)) {
        *p = Rgb::new(c[0], c[1], c[2]);
    }
    Some(frame)
}

fn write_frame(path: &PathBuf, f: &Frame) {
    let b: Vec<u8> = f
        .pixels
        .iter()
        .flat_map(|p| [p.x, p.y, p.z])
        .flat_map(|x| x.to_le_bytes())
        .collect();
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, b).unwrap();
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let num = |name: &str| {
        args.iter().position(|a| a == name).map(|i| {
            args[i + 1]
                .parse::<f64>()
                .unwrap_or_else(|_| panic!("{name} takes a number"))
        })
    };
    let (scene, mut base) = load_scene(&root().join("scenes/smallppm.json")).expect("scene");
    let w = num("--size").map_or(128, |v| v as u32);
    let h = w * base.render.height / base.render.width;
    base.render.width = w;
    base.render.height = h;
    base.render.spp = 1;
    base.sppm.photons_per_iteration = 100_000;
    let ref_r0 = num("--reference-radius").map_or(1.5, |v| v as f32);
    let ref_iter = num("--reference-iterations").map_or(512, |v| v as u32);
    let iterations = num("--iterations").map_or(64, |v| v as u32);
    let dir = root().join("target/reference");
    let stem = format!("smallppm-{w}x{h}-sppm-r{ref_r0}-{ref_iter}");
    let (full_path, half_path) = (
        dir.join(format!("{stem}.bin")),
        dir.join(format!("{stem}-half.bin")),
    );
    let (reference, half) = match (read_frame(&full_path, w, h), read_frame(&half_path, w, h)) {
        (Some(f), Some(hf)) => (f, hf),
        _ => {
            println!("rendering the reference: SPPM, R0 = {ref_r0}, {ref_iter} iterations of 100,000 photons");
            let t = std::time::Instant::now();
            let mut kept = run(
                &scene,
                &base,
                Some(ref_r0),
                ref_iter,
                &[ref_iter / 2, ref_iter],
            );
            kept.sort_by_key(|k| k.0);
            let (hf, f) = (kept[0].1.clone(), kept[1].1.clone());
            write_frame(&full_path, &f);
            write_frame(&half_path, &hf);
            println!("  {:.0} s", t.elapsed().as_secs_f64());
            (f, hf)
        }
    };
    let (conv, conv_mean, conv_worst) = errors(&half, &reference);
    println!(
        "smallppm at {w}×{h}; reference: SPPM at R0 = {ref_r0}, {ref_iter} iterations; after {} iterations against it: relative RMS {conv:.4}, mean {:+.2}% {:+.2}% {:+.2}%, worst block {:.2}%",
        ref_iter / 2,
        100.0 * conv_mean[0],
        100.0 * conv_mean[1],
        100.0 * conv_mean[2],
        100.0 * conv_worst
    );
    let rule = {
        let mut s = base.clone();
        s.render.method = method_name("sppm");
        s.sppm.initial_radius = None;
        initial_radius(&scene, &s)
    };
    let keep: Vec<u32> = [4, 16, 64, 256]
        .into_iter()
        .filter(|&k| k <= iterations)
        .collect();
    // `--radii 10,40` runs only those (`rule` for the density rule's).
    let radii: Vec<String> = args
        .iter()
        .position(|a| a == "--radii")
        .map_or("rule,10,40".into(), |i| args[i + 1].clone())
        .split(',')
        .map(str::to_string)
        .collect();
    for name in &radii {
        let r0 =
            (name != "rule").then(|| name.parse::<f32>().expect("--radii takes numbers or rule"));
        let t = std::time::Instant::now();
        let mut kept = run(&scene, &base, r0, iterations, &keep);
        kept.sort_by_key(|k| k.0);
        let r0 = r0.unwrap_or(rule);
        for (k, f) in &kept {
            let (rmse, mean, worst) = errors(f, &reference);
            println!(
                "R0 {name} ({r0:.2}), iteration {k}: relative RMSE {rmse:.4}, mean {:+.2}% {:+.2}% {:+.2}%, worst block {:.2}%",
                100.0 * mean[0],
                100.0 * mean[1],
                100.0 * mean[2],
                100.0 * worst
            );
        }
        println!("  ({:.1} s)", t.elapsed().as_secs_f64());
    }
}
