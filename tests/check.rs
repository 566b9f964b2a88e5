//! `photonscope check`: correct renderers pass, each classic mistake fails with its name.
//!
//! The images are photonscope's own, rendered with other seeds (and, for the mistakes,
//! with the mistake planted); small scenes keep each check to a few seconds.

use crate::common::{repo, shipped, temp_dir, with_threads};
use photonscope::Frame;
use photonscope::{method_name, Estimator};
use photonscope::{quantised, Encoding, InputImage};
use photonscope::{render_seed, CheckOptions, Reference};
use photonscope::{CheckReport, VarianceFrom};
use photonscope::{Scene, Settings};

/// seed.json at 64×48 with 100 000 photons and n = 100, the seed's method.
pub(crate) fn seed_scene() -> (Scene, Settings) {
    let (scene, mut s) = shipped("seed.json");
    s.render.method = method_name("seed");
    s.render.width = 64;
    s.render.height = 48;
    s.photons.global = 100_000;
    s.photons.gather = 100;
    s.photons.final_gather = 0;
    (scene, s)
}

/// The Cornell box at 48×48, jensen without final gathering.
fn cornell_scene() -> (Scene, Settings) {
    let (scene, mut s) = shipped("cornell.json");
    s.render.width = 48;
    s.render.height = 48;
    s.render.shadow_rays = 4;
    s.render.penumbra_rays = 0;
    s.photons.global = 100_000;
    s.photons.gather = 100;
    s.photons.final_gather = 0;
    (scene, s)
}

fn linear(frame: Frame) -> InputImage {
    InputImage {
        frame,
        encoding: Encoding::Linear,
    }
}

fn check(reference: &Reference, images: Vec<Frame>) -> CheckReport {
    let names: Vec<String> = (0..images.len()).map(|i| format!("image{i}")).collect();
    let images: Vec<InputImage> = images.into_iter().map(linear).collect();
    reference.check(&names, &images, "").unwrap()
}

fn reference<'a>(scene: &'a Scene, settings: &'a Settings) -> Reference<'a> {
    Reference::new(
        scene,
        settings,
        CheckOptions::default(),
        Encoding::Linear,
        &photonscope::Silent,
    )
    .unwrap()
}

#[test]
fn another_seed_and_another_thread_count_pass() {
    let (scene, s) = seed_scene();
    let r = reference(&scene, &s);
    let one = with_threads(1, || render_seed(&scene, &s, 7));
    let two = with_threads(2, || render_seed(&scene, &s, 7));
    assert_eq!(one.pixels, two.pixels, "the thread count changed the frame");
    let rep = check(&r, vec![one]);
    assert!(rep.pass, "{}", photonscope::check_text(&rep));
    assert_eq!(rep.test.variance_from, VarianceFrom::Photonscope);
    for c in rep.mean_ratio {
        assert!((c - 1.0).abs() < 0.02, "{:?}", rep.mean_ratio);
    }
    // Three images: their variance pooled with photonscope's.
    let imgs = (20..23).map(|k| render_seed(&scene, &s, k)).collect();
    let rep = check(&r, imgs);
    assert!(rep.pass, "{}", photonscope::check_text(&rep));
    assert_eq!(rep.test.variance_from, VarianceFrom::Pooled);
}

#[test]
fn the_unbiased_estimator_passes_against_its_own_settings() {
    let (scene, mut s) = seed_scene();
    s.photons.estimator = Estimator::Unbiased;
    let r = reference(&scene, &s);
    let rep = check(&r, vec![render_seed(&scene, &s, 3)]);
    assert!(rep.pass, "{}", photonscope::check_text(&rep));
}

/// A converged path-traced image (256 samples per pixel) against photonscope's path
/// tracer at 16: the same expected value, with less noise than the test assumes.
#[test]
fn a_converged_path_traced_cornell_box_passes_against_pathtrace() {
    let (scene, mut s) = shipped("cornell.json");
    s.render.method = method_name("pathtrace");
    s.render.width = 32;
    s.render.height = 32;
    s.render.spp = 256;
    let converged = render_seed(&scene, &s, 5);
    s.render.spp = 16;
    let r = Reference::new(
        &scene,
        &s,
        CheckOptions {
            block: 8,
            ..CheckOptions::default()
        },
        Encoding::Linear,
        &photonscope::Silent,
    )
    .unwrap();
    let rep = check(&r, vec![converged]);
    assert!(rep.pass, "{}", photonscope::check_text(&rep));
}

/// Plants `plant` into photonscope's own render (seed 11) and checks it against the
/// clean settings: it must fail, too bright or too dark as `bright` says, with the
/// diagnosis `key`.
fn caught(
    scene: &Scene,
    s: &Settings,
    planted: (Scene, Settings),
    key: &str,
    bright: bool,
) -> CheckReport {
    let r = reference(scene, s);
    let img = render_seed(&planted.0, &planted.1, 11);
    let rep = check(&r, vec![img]);
    let text = photonscope::check_text(&rep);
    assert!(!rep.pass, "{key}: passed\n{text}");
    let d = rep.diagnosis.as_ref().expect("a diagnosis");
    assert_eq!(d.key.as_deref(), Some(key), "{text}");
    let (b, dk) =
        rep.failing.iter().fold(
            (0, 0),
            |(b, dk), f| {
                if f.z > 0.0 {
                    (b + 1, dk)
                } else {
                    (b, dk + 1)
                }
            },
        );
    assert!(
        if bright { b > dk } else { dk > b },
        "{key}: {b} too bright, {dk} too dark\n{text}"
    );
    assert!(
        !rep.surfaces.is_empty() && !rep.failing[0].surfaces.is_empty(),
        "{text}"
    );
    rep
}

fn planted(
    scene: &Scene,
    s: &Settings,
    f: impl Fn(&mut photonscope::Planted),
) -> (Scene, Settings) {
    let mut sc = scene.clone();
    f(&mut sc.planted);
    (sc, s.clone())
}

#[test]
fn two_pi_r_squared_is_caught_as_half_as_bright() {
    let (scene, s) = seed_scene();
    let rep = caught(
        &scene,
        &s,
        planted(&scene, &s, |p| p.two_pi_r2 = true),
        "two-pi-r2",
        false,
    );
    // The estimate is halved; the ambient term (about 1% of the light) is not.
    for c in rep.mean_ratio {
        assert!((0.48..0.56).contains(&c), "{:?}", rep.mean_ratio);
    }
}

#[test]
fn kd_times_cosine_is_caught_by_name() {
    let (scene, s) = seed_scene();
    // Σ k_d (N·L) Φ against Σ (ρ/π) Φ: π cos θ times brighter, more than 1 for θ < 71°.
    caught(
        &scene,
        &s,
        planted(&scene, &s, |p| p.kd_cos = true),
        "kd-cos",
        true,
    );
}

#[test]
fn cube_directions_are_caught_by_name() {
    let (scene, s) = seed_scene();
    let rep = caught(
        &scene,
        &s,
        planted(&scene, &s, |p| p.cube_directions = true),
        "cube-directions",
        false,
    );
    // The density ratio lies between π/6 (towards a face) and 2.72 (a corner).
    for b in &rep.failing {
        assert!((0.4..3.0).contains(&b.ratio), "{b:?}");
    }
}

#[test]
fn forgetting_the_survival_probability_is_caught_as_too_dark() {
    let (scene, s) = seed_scene();
    let rep = caught(
        &scene,
        &s,
        planted(&scene, &s, |p| p.no_survival_division = true),
        "no-survival-division",
        false,
    );
    assert!(
        rep.failing.iter().all(|b| b.ratio < 1.0),
        "{:?}",
        rep.failing
    );
}

#[test]
fn direct_light_counted_twice_is_caught_as_too_bright() {
    let (scene, s) = cornell_scene();
    let rep = caught(
        &scene,
        &s,
        planted(&scene, &s, |p| p.direct_twice = true),
        "direct-twice",
        true,
    );
    // Adding the direct light once more can at most double a block (all of its light
    // direct), and never darkens one.
    for b in &rep.failing {
        assert!(b.z > 0.0 && b.ratio > 1.0 && b.ratio < 2.1, "{b:?}");
    }
}

#[test]
fn n_where_the_unbiased_estimate_uses_n_minus_one_is_caught() {
    let (scene, mut s) = seed_scene();
    // n = 8: Jensen's Σ/πr² is n/(n − 1) = 8/7 of the unbiased estimate, 14% more.
    s.photons.gather = 8;
    s.photons.estimator = Estimator::Unbiased;
    let mut wrong = s.clone();
    wrong.photons.estimator = Estimator::Jensen;
    let rep = caught(&scene, &s, (scene.clone(), wrong), "n-minus-one", true);
    let r = rep.mean_ratio[0];
    assert!((r - 8.0 / 7.0).abs() < 0.03, "{:?}", rep.mean_ratio);
}

#[test]
fn the_seed_as_written_fails_against_the_seed_method() {
    let (scene, s) = seed_scene();
    let mut w = s.clone();
    w.render.method = method_name("seed-as-written");
    caught(&scene, &s, (scene.clone(), w), "seed-as-written", true);
}

/// 8-bit images: photonscope's frames are quantised the same way, so a correct PNG
/// passes and a halved one fails.
#[test]
fn eight_bit_images_are_compared_after_the_same_quantisation() {
    let (scene, s) = seed_scene();
    let r = Reference::new(
        &scene,
        &s,
        CheckOptions::default(),
        Encoding::Srgb8,
        &photonscope::Silent,
    )
    .unwrap();
    let e = s.render.exposure;
    let ok = InputImage {
        frame: quantised(&render_seed(&scene, &s, 4), e),
        encoding: Encoding::Srgb8,
    };
    let rep = r.check(&["ok.png".into()], &[ok], "").unwrap();
    assert!(rep.pass, "{}", photonscope::check_text(&rep));
    assert!(
        rep.remarks.iter().any(|m| m.contains("8-bit")),
        "{:?}",
        rep.remarks
    );
    let (sc, st) = planted(&scene, &s, |p| p.two_pi_r2 = true);
    let bad = InputImage {
        frame: quantised(&render_seed(&sc, &st, 4), e),
        encoding: Encoding::Srgb8,
    };
    let rep = r.check(&["bad.png".into()], &[bad], "").unwrap();
    assert!(!rep.pass);
}

/// Runs photonscope with `args`: exit code, stdout, stderr.
pub(crate) fn bin(args: &[&str]) -> (i32, String, String) {
    let o = crate::common::cli().args(args).output().unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).to_string(),
        String::from_utf8_lossy(&o.stderr).to_string(),
    )
}

const SMALL: [&str; 12] = [
    "--method",
    "seed",
    "--width",
    "64",
    "--height",
    "48",
    "--photons",
    "100000",
    "--gather",
    "100",
    "--final-gather",
    "0",
];

/// The command line: exit 0 on pass, 3 on fail with the JSON report, its figures, and
/// 2 with one message for bad input.
#[test]
fn the_command_exits_0_3_and_2_and_writes_its_figures() {
    let dir = temp_dir("check-cli");
    let scene = repo().join("scenes/seed.json");
    let scene = scene.to_str().unwrap();
    let good = dir.join("good.pfm");
    let mut args = vec![
        "render",
        scene,
        "-q",
        "--seed",
        "9",
        "-o",
        good.to_str().unwrap(),
    ];
    args.extend(SMALL);
    assert_eq!(bin(&args).0, 0);
    let mut args = vec!["check", scene, good.to_str().unwrap(), "-q"];
    args.extend(SMALL);
    let (code, out, err) = bin(&args);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("PASS"), "{out}");
    // A half-bright image: exit 3, with the JSON report and the figures.
    let f = photonscope::read_image(&good, 1.0).unwrap().frame;
    let mut half = f.clone();
    for p in &mut half.pixels {
        *p *= 0.5;
    }
    let bad = dir.join("half.pfm");
    photonscope::write_image(&bad, &half, 1.0).unwrap();
    let figs = dir.join("figs");
    let mut args = vec![
        "check",
        scene,
        bad.to_str().unwrap(),
        "-q",
        "--json",
        "--out",
        figs.to_str().unwrap(),
    ];
    args.extend(SMALL);
    let (code, out, err) = bin(&args);
    assert_eq!(code, 3, "{out}{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["pass"], false);
    assert_eq!(v["schema"], "photonscope-check/1");
    assert!(v["failing"]
        .as_array()
        .unwrap()
        .iter()
        .all(|b| b["sign"] == "too dark"));
    for f in ["check.png", "zscore.png", "manifest.json"] {
        assert!(figs.join(f).is_file(), "{f}");
    }
    let manifest = std::fs::read_to_string(figs.join("manifest.json")).unwrap();
    crate::schema::assert_valid_text("check-manifest.schema.json", &manifest);
    // Bad input: a wrong size, a file that is not an image.
    let mut args = vec![
        "check",
        scene,
        good.to_str().unwrap(),
        "-q",
        "--width",
        "32",
    ];
    args.extend(&SMALL[..2]);
    let (code, _, err) = bin(&args);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("good.pfm: the image is 64x48 pixels but"),
        "{err}"
    );
    let junk = dir.join("junk.pfm");
    std::fs::write(&junk, b"PF\n64 48\n-1.0\nshort").unwrap();
    let mut args = vec!["check", scene, junk.to_str().unwrap(), "-q"];
    args.extend(SMALL);
    let (code, _, err) = bin(&args);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("junk.pfm: the header says 64x48 pixels"),
        "{err}"
    );
}

/// photonscope's path tracer at `spp` on the Cornell box at 32×32, blocks of 8.
fn cornell_pathtrace(spp: u32) -> (Scene, Settings) {
    let (scene, mut s) = shipped("cornell.json");
    s.render.method = method_name("pathtrace");
    s.render.width = 32;
    s.render.height = 32;
    s.render.spp = spp;
    (scene, s)
}

/// One correct image that is far noisier than photonscope's at the check's settings
/// (1 sample per pixel against 16: sixteen times the variance) passes: check measures
/// its noise from neighbouring pixels and scales photonscope's variance by it, and
/// says so. With photonscope's variance it failed (the single-image test assumed the
/// same noise). An image as noisy as photonscope's keeps photonscope's variance.
#[test]
fn a_noisier_single_image_is_tested_with_its_own_noise() {
    let (scene, s) = cornell_pathtrace(16);
    let r = Reference::new(
        &scene,
        &s,
        CheckOptions {
            block: 8,
            ..CheckOptions::default()
        },
        Encoding::Linear,
        &photonscope::Silent,
    )
    .unwrap();
    let (_, one) = cornell_pathtrace(1);
    let noisy = render_seed(&scene, &one, 5);
    let rep = check(&r, vec![noisy]);
    let text = photonscope::check_text(&rep);
    assert!(rep.pass, "{text}");
    assert_eq!(rep.test.variance_from, VarianceFrom::ImageNoise, "{text}");
    let n = rep.noise.as_ref().unwrap();
    let ratio = n.ratio.unwrap();
    // Sixteen times the variance per pixel, within the estimate's noise.
    assert!((8.0..32.0).contains(&ratio), "{ratio}\n{text}");
    assert!(n.used && text.contains("pixel-to-pixel noise is"), "{text}");
    // The detectable difference reflects the noise used: far coarser than photonscope's
    // own image at 16 samples would give.
    let same = check(&r, vec![render_seed(&scene, &s, 6)]);
    let sn = same.noise.as_ref().unwrap();
    assert!(!sn.used, "{:?}", sn);
    assert_eq!(same.test.variance_from, VarianceFrom::Photonscope);
    assert!((0.75..1.25).contains(&sn.ratio.unwrap()), "{sn:?}");
    let (d1, d16) = (
        rep.detectable.difference.unwrap(),
        same.detectable.difference.unwrap(),
    );
    assert!(d1 > 2.0 * d16, "{d1} vs {d16}");
}
