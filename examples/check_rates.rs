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

/// One trial: does the image (rendered from `image`) fail against `reference`, and
/// with which diagnosis?
fn trial(
    reference: (&Scene, &Settings),
    image: (&Scene, &Settings),
    t: u64,
    opts: CheckOptions,
) -> (bool, Option<String>) {
    let opts = CheckOptions {
        first_seed: FIRST_SEED + 1000 * t,
        ..opts
    };
    let r = Reference::new(reference.0, reference.1, opts, Encoding::Linear, &Silent);
    let img = InputImage {
        frame: render_seed(image.0, image.1, t),
        encoding: Encoding::Linear,
    };
    let rep = r.check(&["image".into()], &[img], "");
    (!rep.pass, rep.diagnosis.and_then(|d| d.key))
}

fn main() {
    let args: Vec<u64> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let trials = args.first().copied().unwrap_or(100);
    let power_trials = args.get(1).copied().unwrap_or(20);
    let (sc, s) = seed_scene();
    println!("## False failures: correct images (another seed), {trials} independent trials\n");
    println!("| significance α | tolerance T | failures | rate | 1.5 α |");
    println!("|---|---|---|---|---|");
    for (alpha, tol) in [(0.05, 0.0), (0.01, 0.0), (0.05, 0.05), (0.01, 0.05)] {
        let opts = CheckOptions {
            significance: alpha,
            tolerance: tol,
            diagnose: false,
            ..CheckOptions::default()
        };
        let fails = (1..=trials)
            .filter(|&t| trial((&sc, &s), (&sc, &s), t, opts).0)
            .count();
        println!(
            "| {alpha} | {tol} | {fails} / {trials} | {:.3} | {:.3} |",
            fails as f64 / trials as f64,
            1.5 * alpha
        );
    }
    println!("\n## Power: planted mistakes, {power_trials} independent trials each (α = 0.01, T = 0.05, K = 16)\n");
    println!("| mistake | scene | failed | named correctly |");
    println!("|---|---|---|---|");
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
    let cases: Vec<(&str, &str, (Scene, Settings), (Scene, Settings))> = vec![
        (
            "2π r² instead of π r²",
            "two-pi-r2",
            (sc.clone(), s.clone()),
            (plant(&sc, |p| p.two_pi_r2 = true), s.clone()),
        ),
        (
            "f_r = k_d (N·L)",
            "kd-cos",
            (sc.clone(), s.clone()),
            (plant(&sc, |p| p.kd_cos = true), s.clone()),
        ),
        (
            "cube directions",
            "cube-directions",
            (sc.clone(), s.clone()),
            (plant(&sc, |p| p.cube_directions = true), s.clone()),
        ),
        (
            "no division by the survival probability",
            "no-survival-division",
            (sc.clone(), s.clone()),
            (plant(&sc, |p| p.no_survival_division = true), s.clone()),
        ),
        (
            "direct light counted twice",
            "direct-twice",
            (cb.clone(), cs.clone()),
            (plant(&cb, |p| p.direct_twice = true), cs.clone()),
        ),
        (
            "n where the unbiased estimate uses n − 1 (n = 8)",
            "n-minus-one",
            (sc.clone(), small_n.clone()),
            (sc.clone(), small_n_wrong.clone()),
        ),
        (
            "the seed as written (all three)",
            "seed-as-written",
            (sc.clone(), s.clone()),
            (sc.clone(), as_written.clone()),
        ),
    ];
    for (name, key, r, i) in &cases {
        let (mut failed, mut named) = (0, 0);
        for t in 1..=power_trials {
            let (f, k) = trial((&r.0, &r.1), (&i.0, &i.1), t, CheckOptions::default());
            failed += f as u32;
            named += (f && k.as_deref() == Some(*key)) as u32;
        }
        let scene_name = if *key == "direct-twice" {
            "cornell 48×48 jensen"
        } else {
            "seed 64×48 seed"
        };
        println!(
            "| {name} | {scene_name} | {failed} / {power_trials} | {named} / {power_trials} |"
        );
    }
}
