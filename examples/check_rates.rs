//! Measures `photonscope check`'s false-failure rate and its power against each planted
//! mistake, for docs/check.md.
//!
//! ```text
//! cargo run --release --example check_rates -- [TRIALS (200)] [POWER_TRIALS (50)]
//! ```
//!
//! Every trial is independent: the image is photonscope's own render with seed t (the
//! mistake planted, for the power), and photonscope's K reference seeds start at
//! 1 000 000 + 1000 t, so no two trials share a render. Scenes: seed.json at 64×48 with
//! 100 000 photons and n = 100 (the seed method), and the Cornell box at 48×48 (jensen,
//! no final gathering) for direct light counted twice.

use photonscope::t_upper_tail;
use photonscope::{load_scene, Scene, Settings, Silent};
use photonscope::{method_name, Estimator};
use photonscope::{render_seed, CheckOptions, Reference, FIRST_SEED};
use photonscope::{Encoding, InputImage};
use std::path::Path;

fn scene(name: &str) -> (Scene, Settings) {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name);
    load_scene(&p).expect("scene")
}

fn seed_scene() -> (Scene, Settings) {
    let (sc, mut s) = scene("seed.json");
    s.render.method = method_name("seed");
    s.render.width = 64;
    s.render.height = 48;
    s.photons.global = 100_000;
    s.photons.gather = 100;
    s.photons.final_gather = 0;
    (sc, s)
}

fn cornell_scene() -> (Scene, Settings) {
    let (sc, mut s) = scene("cornell.json");
    s.render.width = 48;
    s.render.height = 48;
    s.render.shadow_rays = 4;
    s.render.penumbra_rays = 0;
    s.photons.global = 100_000;
    s.photons.gather = 100;
    s.photons.final_gather = 0;
    (sc, s)
}

/// photonscope's reference for trial `t`: K seeds of its own, from 1 000 000 + 1000 t.
fn reference<'a>(sc: &'a Scene, s: &'a Settings, t: u64) -> Reference<'a> {
    let opts = CheckOptions {
        first_seed: FIRST_SEED + 1000 * t,
        ..CheckOptions::default()
    };
    Reference::new(sc, s, opts, Encoding::Linear, &Silent).expect("photonscope's seeds")
}

/// Checks photonscope's render of `image` at seed `t` against `r`: failed, and the
/// diagnosis's key.
fn check(r: &Reference, image: (&Scene, &Settings), t: u64) -> (bool, Option<String>) {
    let img = InputImage {
        frame: render_seed(image.0, image.1, t),
        encoding: Encoding::Linear,
    };
    let rep = r.check(&["image".into()], &[img], "").expect("the check");
    (!rep.pass, rep.diagnosis.and_then(|d| d.key))
}

const CONFIGS: [(f64, f64); 4] = [(0.05, 0.0), (0.01, 0.0), (0.05, 0.05), (0.01, 0.05)];

/// The Wilson score interval (95%) of a binomial rate k / n.
fn wilson(k: u32, n: u64) -> (f64, f64) {
    let (n, p, z) = (n as f64, k as f64 / n as f64, 1.959_964);
    let centre = (p + z * z / (2.0 * n)) / (1.0 + z * z / n);
    let half = z / (1.0 + z * z / n) * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt();
    ((centre - half).max(0.0), (centre + half).min(1.0))
}

fn main() {
    let args: Vec<u64> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let trials = args.first().copied().unwrap_or(200);
    let power_trials = args.get(1).copied().unwrap_or(50);
    let (sc, s) = seed_scene();
    // False failures: one image and one reference per trial, every (α, T) read from it.
    let mut fails = [0u32; CONFIGS.len()];
    // Per block, before Holm: how often one block's two-sided p (T = 0) is below 0.05
    // and 0.01, and the largest |z| of each trial.
    let (mut block_tests, mut below5, mut below1) = (0u64, 0u64, 0u64);
    let mut worst: Vec<f64> = Vec::new();
    for t in 1..=trials {
        let mut r = reference(&sc, &s, t);
        let img = InputImage {
            frame: render_seed(&sc, &s, t),
            encoding: Encoding::Linear,
        };
        for (k, &(alpha, tol)) in CONFIGS.iter().enumerate() {
            r.options.significance = alpha;
            r.options.tolerance = tol;
            r.options.diagnose = false;
            let rep = r
                .check(&["image".into()], std::slice::from_ref(&img), "")
                .expect("the check");
            fails[k] += !rep.pass as u32;
            if k == 0 {
                // One image: t with K − 1 degrees of freedom.
                let df = r.options.seeds as f64 - 1.0;
                for z in &rep.z {
                    let p = 2.0 * t_upper_tail(z.abs(), df);
                    block_tests += 1;
                    below5 += (p < 0.05) as u64;
                    below1 += (p < 0.01) as u64;
                }
                worst.push(rep.z.iter().fold(0.0f64, |m, z| m.max(z.abs())));
            }
        }
    }
    println!("## False failures: correct images (another seed), {trials} independent trials\n");
    println!("| significance α | tolerance T | failures | rate | 95% interval (Wilson) | 1.5 α |");
    println!("|---|---|---|---|---|---|");
    for (k, &(alpha, tol)) in CONFIGS.iter().enumerate() {
        let (lo, hi) = wilson(fails[k], trials);
        println!(
            "| {alpha} | {tol} | {} / {trials} | {:.3} | {lo:.3} – {hi:.3} | {:.3} |",
            fails[k],
            fails[k] as f64 / trials as f64,
            1.5 * alpha
        );
    }
    let share = |k: u64| k as f64 / block_tests.max(1) as f64;
    println!(
        "\nPer block before Holm's correction (T = 0, {block_tests} block tests): p < 0.05 in {:.4}, p < 0.01 in {:.4}",
        share(below5),
        share(below1)
    );
    worst.sort_by(f64::total_cmp);
    if !worst.is_empty() {
        let q = |f: f64| worst[((worst.len() - 1) as f64 * f) as usize];
        println!(
            "largest |z| of a trial: median {:.2}, 95th percentile {:.2}, maximum {:.2}",
            q(0.5),
            q(0.95),
            q(1.0)
        );
    }
    let (cb, cs) = cornell_scene();
    let mut small_n = s.clone();
    small_n.photons.gather = 8;
    small_n.photons.estimator = Estimator::Unbiased;
    let mut small_n_wrong = small_n.clone();
    small_n_wrong.photons.estimator = Estimator::Jensen;
    let mut as_written = s.clone();
    as_written.render.method = method_name("seed-as-written");
    let plant = |sc: &Scene, f: fn(&mut photonscope::Planted)| {
        let mut x = sc.clone();
        f(&mut x.planted);
        x
    };
    // The mistakes, grouped by the reference they are checked against.
    let seed_cases: Vec<(&str, &str, Scene, Settings)> = vec![
        (
            "2π r² instead of π r²",
            "two-pi-r2",
            plant(&sc, |p| p.two_pi_r2 = true),
            s.clone(),
        ),
        (
            "f_r = k_d (N·L)",
            "kd-cos",
            plant(&sc, |p| p.kd_cos = true),
            s.clone(),
        ),
        (
            "cube directions",
            "cube-directions",
            plant(&sc, |p| p.cube_directions = true),
            s.clone(),
        ),
        (
            "no division by the survival probability",
            "no-survival-division",
            plant(&sc, |p| p.no_survival_division = true),
            s.clone(),
        ),
        (
            "the seed as written (all three)",
            "seed-as-written",
            sc.clone(),
            as_written.clone(),
        ),
    ];
    let mut counts = vec![(0u32, 0u32); seed_cases.len() + 2];
    for t in 1..=power_trials {
        let r = reference(&sc, &s, t);
        for (k, (_, key, isc, ist)) in seed_cases.iter().enumerate() {
            let (f, got) = check(&r, (isc, ist), t);
            counts[k].0 += f as u32;
            counts[k].1 += (f && got.as_deref() == Some(*key)) as u32;
        }
        let r = reference(&sc, &small_n, t);
        let (f, got) = check(&r, (&sc, &small_n_wrong), t);
        let k = seed_cases.len();
        counts[k].0 += f as u32;
        counts[k].1 += (f && got.as_deref() == Some("n-minus-one")) as u32;
        let r = reference(&cb, &cs, t);
        let twice = plant(&cb, |p| p.direct_twice = true);
        let (f, got) = check(&r, (&twice, &cs), t);
        counts[k + 1].0 += f as u32;
        counts[k + 1].1 += (f && got.as_deref() == Some("direct-twice")) as u32;
    }
    println!("\n## Power: planted mistakes, {power_trials} independent trials each (α = 0.01, T = 0.05, K = 16)\n");
    println!("| mistake | scene | failed (power) | 95% interval | named correctly |");
    println!("|---|---|---|---|---|");
    let names: Vec<(&str, &str)> = seed_cases
        .iter()
        .map(|c| (c.0, "seed 64×48, seed method"))
        .chain([
            (
                "n where the unbiased estimate uses n − 1 (n = 8)",
                "seed 64×48, seed method, n = 8",
            ),
            ("direct light counted twice", "cornell 48×48, jensen"),
        ])
        .collect();
    for ((name, scene), (f, n)) in names.iter().zip(&counts) {
        let (lo, hi) = wilson(*f, power_trials);
        println!(
            "| {name} | {scene} | {f} / {power_trials} | {lo:.2} – {hi:.2} | {n} / {power_trials} |"
        );
    }
}
