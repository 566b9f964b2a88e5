//! check on images made in other ways: other encodings (gamma 2.2, linear 8-bit, ASCII
//! PPM), a mirrored camera, a wrong exposure, a black image, each caught by the sanity
//! checks in one sentence before the reference is rendered (issue 29 parts 3 and 4).

use crate::check::bin;
use crate::common::{repo, temp_dir};

/// The Cornell box at 32×32 with the path tracer at 16 samples: its light is in view.
const CORNELL: [&str; 8] = [
    "--method",
    "pathtrace",
    "--width",
    "32",
    "--height",
    "32",
    "--spp",
    "16",
];

fn cornell() -> String {
    repo()
        .join("scenes/cornell.json")
        .to_str()
        .unwrap()
        .to_string()
}

/// photonscope's render of the Cornell box at `seed`, as linear radiance.
fn render(dir: &std::path::Path, seed: u64) -> photonscope::Frame {
    let out = dir.join(format!("r{seed}.pfm"));
    let seed = seed.to_string();
    let scene = cornell();
    let mut args = vec![
        "render",
        &scene,
        "-q",
        "--seed",
        &seed,
        "-o",
        out.to_str().unwrap(),
    ];
    args.extend(CORNELL);
    assert_eq!(bin(&args).0, 0);
    photonscope::read_image(&out, 1.0).unwrap().frame
}

/// Writes `frame` as an 8-bit PPM through `encode` (exposure 1): ASCII P3 when `ascii`.
fn ppm(path: &std::path::Path, f: &photonscope::Frame, encode: impl Fn(f32) -> u8, ascii: bool) {
    let codes: Vec<u8> = f
        .pixels
        .iter()
        .flat_map(|p| p.to_array().map(&encode))
        .collect();
    let mut out = if ascii {
        format!("P3\n# written by the test\n{} {}\n255\n", f.width, f.height).into_bytes()
    } else {
        format!("P6\n{} {}\n255\n", f.width, f.height).into_bytes()
    };
    if ascii {
        for row in codes.chunks(12) {
            let line: Vec<String> = row.iter().map(|c| c.to_string()).collect();
            out.extend_from_slice(line.join(" ").as_bytes());
            out.push(b'\n');
        }
    } else {
        out.extend_from_slice(&codes);
    }
    std::fs::write(path, out).unwrap();
}

/// A pure gamma 2.2 curve, written independently of photonscope's encoder.
fn gamma22(v: f32) -> u8 {
    (v.clamp(0.0, 1.0).powf(1.0 / 2.2) * 255.0).round() as u8
}

fn check(image: &std::path::Path, extra: &[&str]) -> (i32, String, String) {
    let scene = cornell();
    let mut args = vec![
        "check",
        &scene,
        image.to_str().unwrap(),
        "-q",
        "--no-diagnosis",
    ];
    args.extend(CORNELL);
    args.extend(extra);
    bin(&args)
}

/// The exposure that keeps the Cornell box's light (L_e = 17, 12, 4) below white in an
/// 8-bit file, so that its pixels carry their value.
const EXPOSURE: [&str; 2] = ["--exposure", "0.05"];

/// A correct render written with a gamma-2.2 curve as an ASCII PPM: read as sRGB (the
/// default) the sanity check names the encoding in one sentence before any render; with
/// `--encoding gamma2.2` (or `2.2`) it passes. Before, P3 was refused and gamma 2.2 was
/// read as sRGB (dark blocks too bright).
#[test]
fn a_gamma_ascii_ppm_is_read_with_its_encoding() {
    let dir = temp_dir("check-gamma");
    let f = render(&dir, 3);
    let p = dir.join("gamma.ppm");
    ppm(&p, &f, |v| gamma22(v * 0.05), true);
    let (code, out, err) = check(&p, &EXPOSURE);
    assert_eq!(code, 3, "{out}{err}");
    assert!(out.contains("try --encoding gamma2.2"), "{out}");
    assert_eq!(out.lines().count(), 2, "{out}");
    let mut args = EXPOSURE.to_vec();
    args.extend(["--encoding", "gamma2.2"]);
    let (code, out, err) = check(&p, &args);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("8-bit gamma 2.2 images"), "{out}");
    let mut args = EXPOSURE.to_vec();
    args.extend(["--encoding", "2.2"]);
    assert_eq!(check(&p, &args).0, 0);
    // Linear 8-bit codes, binary P6, with --encoding linear.
    let l = dir.join("linear.ppm");
    ppm(
        &l,
        &f,
        |v| ((v * 0.05).clamp(0.0, 1.0) * 255.0).round() as u8,
        false,
    );
    let mut args = EXPOSURE.to_vec();
    args.extend(["--encoding", "linear"]);
    let (code, out, err) = check(&l, &args);
    assert_eq!(code, 0, "{out}{err}");
    // --encoding is for 8-bit files.
    let pfm = dir.join("r3.pfm");
    let (code, _, err) = check(&pfm, &["--encoding", "gamma2.2"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--encoding gamma2.2 is for 8-bit images"),
        "{err}"
    );
}

/// ASCII PPM is read strictly: a sample out of range names its line, column, pixel and
/// channel; too few samples say how many.
#[test]
fn ascii_ppm_errors_name_the_place() {
    let dir = temp_dir("check-p3");
    let bad = dir.join("bad.ppm");
    std::fs::write(&bad, "P3\n2 1\n255\n0 0 0\n0 256 0\n").unwrap();
    let img = photonscope::read_image(&bad, 1.0).unwrap_err().to_string();
    assert!(
        img.contains("bad.ppm: line 5, column 3: the green sample of pixel 1,0 is `256`, not a whole number from 0 to 255"),
        "{img}"
    );
    std::fs::write(&bad, "P3\n2 1\n255\n0 0 0\n0 0\n").unwrap();
    let img = photonscope::read_image(&bad, 1.0).unwrap_err().to_string();
    assert!(
        img.contains("the header says 2x1 pixels, 6 samples, but the PPM image holds 5"),
        "{img}"
    );
    std::fs::write(&bad, "P3\n1 1\n255\n1 2 3 4\n").unwrap();
    let img = photonscope::read_image(&bad, 1.0).unwrap_err().to_string();
    assert!(
        img.contains("line 4, column 7: `4` after the last of the 3 samples"),
        "{img}"
    );
    std::fs::write(&bad, "P3\n1 1\n255\n1 2 3\n").unwrap();
    let ok = photonscope::read_image(&bad, 1.0).unwrap().frame;
    assert_eq!(ok.pixels.len(), 1);
}

/// The sanity checks, each in one sentence and before the reference's 16 renders:
/// a black image, an image at half the exposure (its light reads 0.5 L_e), and a
/// camera mirrored left-right.
#[test]
fn black_scaled_and_mirrored_images_are_named_in_one_sentence() {
    let dir = temp_dir("check-sanity");
    let f = render(&dir, 4);
    let (w, h) = (f.width, f.height);
    let black = dir.join("black.pfm");
    photonscope::write_image(&black, &photonscope::Frame::new(w, h), 1.0).unwrap();
    let (code, out, err) = check(&black, &[]);
    assert_eq!(code, 3, "{out}{err}");
    assert!(
        out.contains("FAIL before the test: the image is black"),
        "{out}"
    );
    assert!(
        out.contains("L_e = (17, 12, 4)") && out.lines().count() == 2,
        "{out}"
    );
    let (_, json, _) = check(&black, &["--json"]);
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(
        (v["check"].as_str(), v["renders"].as_u64()),
        (Some("black"), Some(0))
    );
    crate::schema::assert_valid_text("check-sanity.schema.json", &json);
    let mut half = f.clone();
    for p in &mut half.pixels {
        *p *= 0.5;
    }
    let hp = dir.join("half.pfm");
    photonscope::write_image(&hp, &half, 1.0).unwrap();
    let (code, out, _) = check(&hp, &[]);
    assert_eq!(code, 3, "{out}");
    assert!(
        out.contains("the light's own pixels read 0.500×L_e"),
        "{out}"
    );
    assert!(out.contains("darker by a factor 2.00"), "{out}");
    let mut m = f.clone();
    for y in 0..h {
        for x in 0..w {
            m.pixels[(y * w + x) as usize] = f.get(w - 1 - x, y);
        }
    }
    let mp = dir.join("mirrored.pfm");
    photonscope::write_image(&mp, &m, 1.0).unwrap();
    let (code, out, _) = check(&mp, &[]);
    assert_eq!(code, 3, "{out}");
    assert!(
        out.contains("matches photonscope's when mirrored left-right"),
        "{out}"
    );
    assert!(out.contains("flip your camera's x"), "{out}");
    // The header names only what the path tracer reads.
    assert!(
        !out.contains("--photons") && !out.contains("final-gather"),
        "{out}"
    );
    assert!(out.contains("at 32x32, 16 spp (--max-depth"), "{out}");
}

use crate::other_mapper::{self as om, Encode, ImageOptions};

/// The tests' other renderer's image of the Cornell box at 32×32, linear, scaled by
/// `k` (an exposure), `spp` samples, no depth limit.
fn other(spp: u32, seed: u64, k: f32) -> Vec<[f32; 3]> {
    let scene = om::load(&repo().join("scenes/cornell.json"));
    om::path_trace(
        &scene,
        &ImageOptions {
            width: 32,
            height: 32,
            spp,
            seed,
            max_depth: u32::MAX,
        },
    )
    .into_iter()
    .map(|p| p.map(|c| c * k))
    .collect()
}

/// Another program's plain path tracer (no next-event estimation: far noisier than
/// photonscope's at the same samples), one image at 64 samples against `--spp 64`:
/// check measures that it is noisier, uses its noise, and passes. With photonscope's
/// variance assumed, the same image failed.
#[test]
fn another_programs_noisier_path_traced_image_passes_alone() {
    let dir = temp_dir("check-other-noise");
    let p = dir.join("other.pfm");
    om::write_pfm(&p, 32, 32, &other(64, 11, 1.0));
    let scene = cornell();
    let mut args = vec![
        "check",
        &scene,
        p.to_str().unwrap(),
        "-q",
        "--json",
        "--block",
        "8",
    ];
    args.extend(&CORNELL[..6]);
    args.extend(["--spp", "64"]);
    let (code, out, err) = bin(&args);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap_or_else(|_| panic!("{out}{err}"));
    assert_eq!(code, 0, "{out}{err}");
    assert_eq!(v["test"]["variance_from"], "image-noise", "{out}");
    assert!(v["noise"]["ratio"].as_f64().unwrap() > 1.25, "{out}");
    crate::schema::assert_valid_text("check.schema.json", &out);
}

/// Another program's image written by that program as a gamma-2.2 ASCII PPM: the
/// sanity check names the encoding; with --encoding gamma2.2 the light reads L_e and
/// no encoding sentence stops it. Mirrored left-right by that program, it is named
/// mirrored.
#[test]
fn another_programs_gamma_and_mirrored_images_are_named() {
    let dir = temp_dir("check-other-encoding");
    let img = other(1024, 5, 0.05);
    let p = dir.join("other.ppm");
    om::write_ppm(&p, 32, 32, &img, Encode::Gamma(2.2), true);
    let (code, out, err) = check(&p, &EXPOSURE);
    assert_eq!(code, 3, "{out}{err}");
    assert!(out.contains("try --encoding gamma2.2"), "{out}");
    let mut args = EXPOSURE.to_vec();
    args.extend(["--encoding", "gamma2.2"]);
    let (_, out, err) = check(&p, &args);
    assert!(!out.contains("FAIL before the test"), "{out}{err}");
    let m = dir.join("mirrored.pfm");
    om::write_pfm(&m, 32, 32, &om::mirrored_x(&other(256, 6, 1.0), 32, 32));
    let (code, out, _) = check(&m, &[]);
    assert_eq!(code, 3, "{out}");
    assert!(out.contains("when mirrored left-right"), "{out}");
}

fn frame_of(img: &[[f32; 3]], w: u32, h: u32) -> photonscope::Frame {
    let mut f = photonscope::Frame::new(w, h);
    for (p, c) in f.pixels.iter_mut().zip(img) {
        *p = photonscope::Rgb::from_array(*c);
    }
    f
}

/// The measurement behind docs/check.md's tolerance advice: eight images of another
/// program's path tracer, depth-limited (a few percent of the light missing), against
/// photonscope's path tracer, at T = 5% and 2%. Prints the numbers; run with
/// `cargo test --release --test main tolerance_measurement -- --ignored --nocapture`.
#[test]
#[ignore]
fn tolerance_measurement() {
    use photonscope::{method_name, CheckOptions, Encoding, InputImage, Reference};
    let (w, h) = (64u32, 64u32);
    let (scene, mut s) = crate::common::shipped("cornell.json");
    s.render.method = method_name("pathtrace");
    s.render.width = w;
    s.render.height = h;
    s.render.spp = 64;
    let oscene = om::load(&repo().join("scenes/cornell.json"));
    let image = |depth: u32, seed: u64, spp: u32| {
        frame_of(
            &om::path_trace(
                &oscene,
                &ImageOptions {
                    width: w,
                    height: h,
                    spp,
                    seed,
                    max_depth: depth,
                },
            ),
            w,
            h,
        )
    };
    let mean =
        |f: &photonscope::Frame| f.pixels.iter().map(|p| p.element_sum() as f64).sum::<f64>();
    let full: f64 = (0..4).map(|k| mean(&image(u32::MAX, 900 + k, 256))).sum();
    for t in [0.05, 0.02] {
        let r = Reference::new(
            &scene,
            &s,
            CheckOptions {
                tolerance: t,
                diagnose: false,
                ..CheckOptions::default()
            },
            Encoding::Linear,
            &photonscope::Silent,
        )
        .unwrap();
        for depth in [3u32, 4, 5, 6, u32::MAX] {
            let imgs: Vec<InputImage> = (0..8)
                .map(|k| InputImage {
                    frame: image(depth, 100 + k, 64),
                    encoding: Encoding::Linear,
                })
                .collect();
            let part: f64 = (0..4).map(|k| mean(&image(depth, 900 + k, 256))).sum();
            let names: Vec<String> = (0..8).map(|k| format!("d{depth}-{k}")).collect();
            let rep = r.check(&names, &imgs, "").unwrap();
            println!(
                "T {t} depth {depth}: deficit {:.2}% (other program, 4x256 spp), mean ratio {:?}, pass {}, {} of {} blocks fail, detectable {:?}",
                100.0 * (1.0 - part / full),
                rep.mean_ratio,
                rep.pass,
                rep.failing.len(),
                rep.test.columns * rep.test.rows,
                rep.detectable.difference
            );
        }
    }
}
