//! Measures `photonscope check`'s false-failure rate and its power against each planted
//! mistake, for docs/check.md.
//!
//! ```text
//! cargo run --release --example check_rates -- [TRIALS] [POWER_TRIALS]
//! ```
//!
//! Every trial is independent: the image is photonscope's own render with seed t (the
//! mistake planted, for the power), and photonscope's K reference seeds start at
//! 1 000 000 + 1000 t, so no two trials share a render. Scenes: seed.json at 64×48 with
//! 100 000 photons and n = 100 (the seed method), and the Cornell box at 48×48 (jensen,
//! no final gathering) for direct light counted twice.

use photonscope::check::image::{Encoding, InputImage};
use photonscope::check::{render_seed, CheckOptions, Reference, FIRST_SEED};
use photonscope::settings::{Estimator, Method};
use photonscope::{load_scene, Scene, Settings, Silent};
use std::path::Path;

fn scene(name: &str) -> (Scene, Settings) {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name);
    load_scene(&p).expect("scene")
}

fn seed_scene() -> (Scene, Settings) {
    let (sc, mut s) = scene("seed.json");
    s.render.method = Method::Seed;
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
    Reference::new(sc, s, opts, Encoding::Linear, &Silent)
}

/// Checks photonscope's render of `image` at seed `t` against `r`: failed, and the
/// diagnosis's key.
fn check(r: &Reference, image: (&Scene, &Settings), t: u64) -> (bool, Option<String>) {
    let img = InputImage {
        frame: render_seed(image.0, image.1, t),
        encoding: Encoding::Linear,
    };
    let rep = r.check(&["image".into()], &[img], "");
    (!rep.pass, rep.diagnosis.and_then(|d| d.key))
}

const CONFIGS: [(f64, f64); 4] = [(0.05, 0.0), (0.01, 0.0), (0.05, 0.05), (0.01, 0.05)];

fn main() {
    let args: Vec<u64> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let trials = args.first().copied().unwrap_or(100);
    let power_trials = args.get(1).copied().unwrap_or(20);
    let (sc, s) = seed_scene();
    // False failures: one image and one reference per trial, every (α, T) read from it.
    let mut fails = [0u32; CONFIGS.len()];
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
            fails[k] += !r
                .check(&["image".into()], std::slice::from_ref(&img), "")
                .pass as u32;
        }
    }
    println!("## False failures: correct images (another seed), {trials} independent trials\n");
    println!("| significance α | tolerance T | failures | rate | 1.5 α |");
    println!("|---|---|---|---|---|");
    for (k, &(alpha, tol)) in CONFIGS.iter().enumerate() {
        println!(
            "| {alpha} | {tol} | {} / {trials} | {:.3} | {:.3} |",
            fails[k],
            fails[k] as f64 / trials as f64,
            1.5 * alpha
        );
    }
    let (cb, cs) = cornell_scene();
    let mut small_n = s.clone();
    small_n.photons.gather = 8;
    small_n.photons.estimator = Estimator::Unbiased;
    let mut small_n_wrong = small_n.clone();
    small_n_wrong.photons.estimator = Estimator::Jensen;
    let mut as_written = s.clone();
    as_written.render.method = Method::SeedAsWritten;
    let plant = |sc: &Scene, f: fn(&mut photonscope::settings::Planted)| {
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
    println!("| mistake | scene | failed | named correctly |");
    println!("|---|---|---|---|");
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
        println!("| {name} | {scene} | {f} / {power_trials} | {n} / {power_trials} |");
    }
}
