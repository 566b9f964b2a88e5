//! `photonscope check --photon-map` on maps made by another program (tests/other_mapper/):
//! its own scene reading, intersection and random numbers, and the sampling choices real
//! photon mappers differ in. Correct maps sampled otherwise pass; biased ones fail with
//! the right diagnosis.

use crate::check::bin;
use crate::common::{repo, temp_dir};

use crate::other_mapper::{self as om, Emission, PhotonOptions, Roulette};

/// Photons the other program emits for the Cornell boxes, and photonscope's `--photons`.
const OTHER_EMITTED: u64 = 20_000;

/// The other program's map of `scene` (under scenes/) with `o`, written as CSV into a
/// fresh folder named by `tag`.
fn other_map(scene: &str, tag: &str, o: PhotonOptions) -> std::path::PathBuf {
    let s = om::load(&repo().join("scenes").join(scene));
    let photons = om::trace_photons(&s, &o);
    let dir = temp_dir(tag);
    let csv = dir.join("other.csv");
    std::fs::write(&csv, om::photons_csv(&photons, o.emitted)).unwrap();
    csv
}

fn options(seed: u64) -> PhotonOptions {
    PhotonOptions {
        emitted: OTHER_EMITTED,
        seed,
        ..PhotonOptions::default()
    }
}

/// `check --photon-map` of `csv` for `scene` with the photon count the file was traced
/// with, as JSON, and the exit code.
fn check_other(scene: &str, csv: &std::path::Path, extra: &[&str]) -> (i32, serde_json::Value) {
    let path = repo().join("scenes").join(scene);
    let n = OTHER_EMITTED.to_string();
    let mut args = vec![
        "check",
        path.to_str().unwrap(),
        "-q",
        "--photon-map",
        csv.to_str().unwrap(),
        "--method",
        "jensen",
        "--photons",
        &n,
        "--json",
    ];
    args.extend(extra);
    let (code, out, err) = bin(&args);
    let v = serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {out}{err}"));
    (code, v)
}

/// Correct maps sampled unlike photonscope's pass: Russian roulette by luminance or by
/// the mean albedo, uniform-hemisphere emission from the area light (each photon weighted
/// 2 cos θ), a point light with a non-uniform pdf (weighted by its inverse). Their photon
/// counts differ from photonscope's, which compared as counts failed them before.
#[test]
fn correct_maps_sampled_otherwise_pass() {
    let cases = [
        ("cornell.json", Roulette::Luminance, Emission::Cosine),
        ("cornell.json", Roulette::Mean, Emission::Cosine),
        ("cornell.json", Roulette::MaxChannel, Emission::Uniform),
        (
            "cornell-point.json",
            Roulette::MaxChannel,
            Emission::Uniform,
        ),
        ("cornell-point.json", Roulette::Luminance, Emission::Uniform),
    ];
    let mut counts_differ = 0;
    for (k, (scene, roulette, emission)) in cases.into_iter().enumerate() {
        let o = PhotonOptions {
            roulette,
            emission,
            ..options(11 + k as u64)
        };
        let csv = other_map(scene, &format!("other-ok-{k}"), o);
        let (code, v) = check_other(scene, &csv, &[]);
        assert_eq!(code, 0, "{scene} {roulette:?} {emission:?}: {v:#}");
        crate::schema::assert_valid("check-photons.schema.json", &v);
        let m = &v["maps"][0];
        assert_eq!(m["depths"].as_array().unwrap().len(), 9, "{m}");
        // How far the counts are apart, in Poisson standard deviations.
        let c = |s: &serde_json::Value, w: &str| s["photons"][w].as_f64().unwrap();
        counts_differ += m["surfaces"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|s| {
                let (a, b) = (c(s, "file"), c(s, "photonscope"));
                (a - b).abs() > 5.0 * (a + b).sqrt()
            })
            .count();
    }
    assert!(
        counts_differ > 0,
        "no case's counts differ: the test shows nothing"
    );
}

/// The failed tests and diagnosis of a photon-map report as one string.
fn said(v: &serde_json::Value) -> String {
    format!("{}\n{}", v["failures"], v["diagnosis"])
}

/// Biased maps fail with their cause named: a hard depth limit at 5 (a 4% deficit,
/// like pbrt-v2's photon map at depth 5), survivors not divided by their survival
/// probability, every photon's power times 0.9.
#[test]
fn biased_maps_fail_with_the_right_diagnosis() {
    let cut = PhotonOptions {
        max_depth: 5,
        ..options(21)
    };
    let csv = other_map("cornell.json", "other-cut", cut);
    let (code, v) = check_other("cornell.json", &csv, &[]);
    assert_eq!(code, 3, "{v:#}");
    crate::schema::assert_valid("check-photons.schema.json", &v);
    let ratio = v["maps"][0]["total"]["ratio"].as_f64().unwrap();
    assert!((0.93..0.99).contains(&ratio), "depth-5 total ratio {ratio}");
    let d = v["diagnosis"].to_string();
    assert!(
        d.contains("too little power at depth ≥ 5") && d.contains("a depth limit?"),
        "{}",
        said(&v)
    );

    let rr = PhotonOptions {
        divide_by_survival: false,
        ..options(22)
    };
    let csv = other_map("cornell.json", "other-rr", rr);
    let (code, v) = check_other("cornell.json", &csv, &[]);
    assert_eq!(code, 3, "{v:#}");
    let d = v["diagnosis"].to_string();
    assert!(
        d.contains("survivors too dark by ρ/P: no survival division?"),
        "{}",
        said(&v)
    );
    // The direct photons are right.
    assert!(!v["maps"][0]["depths"][0]["power"]["fails"]
        .as_bool()
        .unwrap());

    let dim = PhotonOptions {
        power_scale: 0.9,
        roulette: Roulette::Luminance,
        ..options(23)
    };
    let csv = other_map("cornell.json", "other-dim", dim);
    let (code, v) = check_other("cornell.json", &csv, &[]);
    assert_eq!(code, 3, "{v:#}");
    let d = v["diagnosis"].to_string();
    assert!(
        d.contains("Too little power at every depth by the same factor"),
        "{}",
        said(&v)
    );
    assert!(v["maps"][0]["depths"][0]["power"]["fails"]
        .as_bool()
        .unwrap());
}

/// Without a depth column the deficits are told apart by surface: one factor on every
/// surface (a scale) against another factor on each (missing survival division).
#[test]
fn without_depths_a_scale_and_a_missing_survival_division_differ_by_surface() {
    let strip = |csv: &std::path::Path| {
        let text: String = std::fs::read_to_string(csv)
            .unwrap()
            .lines()
            .map(|l| match l.rsplit_once(',') {
                Some((head, _)) if !l.starts_with('#') => format!("{head}\n"),
                _ => format!("{l}\n"),
            })
            .collect();
        std::fs::write(csv, text).unwrap();
    };
    let csv = other_map(
        "cornell.json",
        "other-dim-nodepth",
        PhotonOptions {
            power_scale: 0.9,
            ..options(31)
        },
    );
    strip(&csv);
    let (code, v) = check_other("cornell.json", &csv, &[]);
    assert_eq!(code, 3, "{v:#}");
    assert!(v["maps"][0]["depths"].as_array().unwrap().is_empty());
    assert!(
        v["diagnosis"]
            .to_string()
            .contains("power on every surface by one factor"),
        "{}",
        said(&v)
    );
    let csv = other_map(
        "cornell.json",
        "other-rr-nodepth",
        PhotonOptions {
            divide_by_survival: false,
            ..options(32)
        },
    );
    strip(&csv);
    let (code, v) = check_other("cornell.json", &csv, &[]);
    assert_eq!(code, 3, "{v:#}");
    assert!(
        v["diagnosis"]
            .to_string()
            .contains("by another factor on each surface"),
        "{}",
        said(&v)
    );
}

/// Photons on the light (another program's Kd-0 emitter) are said to be where photonscope
/// stores none, never compared as a ratio or a z; the rest of the map passes.
#[test]
fn photons_on_the_light_are_reported_not_compared() {
    let csv = other_map("cornell.json", "other-light", options(41));
    // The same report with one thread and with two.
    let one = check_other("cornell.json", &csv, &["--threads", "1"]).1;
    assert_eq!(
        one,
        check_other("cornell.json", &csv, &["--threads", "2"]).1
    );
    let mut text = std::fs::read_to_string(&csv).unwrap();
    for k in 0..50 {
        let x = 280.0 + k as f32;
        text.push_str(&format!("{x},548.7,280,0.01,0.01,0.01,0,-1,0,0,-1,0,1\n"));
    }
    std::fs::write(&csv, text).unwrap();
    let (code, v) = check_other("cornell.json", &csv, &[]);
    assert_eq!(code, 0, "{v:#}");
    let m = &v["maps"][0];
    let nc = m["not_compared"].as_array().unwrap();
    assert_eq!(nc.len(), 1, "{m}");
    assert_eq!(nc[0]["file_photons"], 50);
    let notes = v["notes"].to_string();
    assert!(
        notes.contains("photonscope stores none on light 0"),
        "{notes}"
    );
    assert!(!v.to_string().contains("1000000000"), "{v}");
}

/// The file's `# emitted: N` must be photonscope's --photons.
#[test]
fn the_emitted_count_must_match_photons() {
    let csv = other_map("cornell.json", "other-emitted", options(51));
    let path = repo().join("scenes/cornell.json");
    let (code, _, err) = bin(&[
        "check",
        path.to_str().unwrap(),
        "-q",
        "--photon-map",
        csv.to_str().unwrap(),
        "--photons",
        "10000",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("the global map was traced with 20000 photons but photonscope would emit 10000; pass --photons 20000"), "{err}");
}

/// --out draws each map's power by surface and depth: photons.png and its manifest,
/// whose description names every mark and the diagnosis.
#[test]
fn the_power_figure_is_written_with_its_manifest() {
    let csv = other_map(
        "cornell.json",
        "other-fig",
        PhotonOptions {
            max_depth: 5,
            ..options(61)
        },
    );
    let out = csv.parent().unwrap().join("figs");
    let (code, _) = check_other("cornell.json", &csv, &["--out", out.to_str().unwrap()]);
    assert_eq!(code, 3);
    let png = std::fs::read(out.join("photons.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let manifest = std::fs::read_to_string(out.join("manifest.json")).unwrap();
    for words in [
        "photonscope ± 2σ of the difference",
        "the file, significantly too little power",
        "Diagnosis: too little power at depth ≥ 5",
    ] {
        assert!(manifest.contains(words), "{words}: {manifest}");
    }
}

/// The file's variance comes from its own photons (a file lists photons, not paths):
/// for a map sampled as photonscope samples, it is photonscope's per-path variance within
/// a few percent on the total, where the photons one path stores together count for most
/// of it; for uniform emission (weights 2 cos θ) it is larger, as that estimator's is.
#[test]
fn the_files_variance_from_its_own_photons_matches_the_paths() {
    let sigmas = |o: PhotonOptions, tag: &str| {
        let csv = other_map("cornell.json", tag, o);
        let (code, v) = check_other("cornell.json", &csv, &[]);
        assert_eq!(code, 0, "{v:#}");
        let t = &v["maps"][0]["total"];
        let d0 = &v["maps"][0]["depths"][0]["power"];
        let ratio = |q: &serde_json::Value| {
            q["sigma_file"].as_f64().unwrap() / q["sigma_photonscope"].as_f64().unwrap()
        };
        (ratio(t), ratio(d0))
    };
    let (same, d0_same) = sigmas(options(71), "other-var-same");
    assert!((same - 1.0).abs() < 0.05, "σ_file / σ_photonscope {same}");
    // At one depth a path stores one photon at most: the file's estimate is then
    // photonscope's formula itself, Σ φ² − S²/N (the open box's front lets photons out).
    assert!(
        (d0_same - 1.0).abs() < 0.05,
        "depth 0: σ_file / σ_photonscope {d0_same}"
    );
    let uniform = PhotonOptions {
        emission: Emission::Uniform,
        ..options(72)
    };
    let (wider, d0_uniform) = sigmas(uniform, "other-var-uniform");
    assert!(
        wider > 1.1,
        "σ_file / σ_photonscope {wider} for uniform emission"
    );
    assert!(
        d0_uniform > 1.1,
        "depth 0: σ_file / σ_photonscope {d0_uniform}"
    );
}

/// The marker before docs/check.md's worked example of another program's map.
const EXAMPLE: &str = "<!-- check_maps: the other program's map, depth limit 5 -->";

/// docs/check.md's worked example is what check prints today for the other program's
/// map of the Cornell box with paths cut after 5 bounces (tests/other_mapper/, seed 5,
/// luminance roulette, uniform emission from the light).
#[test]
fn the_docs_worked_example_is_what_check_prints() {
    let o = PhotonOptions {
        roulette: Roulette::Luminance,
        emission: Emission::Uniform,
        max_depth: 5,
        ..options(5)
    };
    let csv = other_map("cornell.json", "other-docs", o);
    let dir = csv.parent().unwrap();
    let figs = dir.join("figs");
    let (_, out, err) = bin(&[
        "check",
        "scenes/cornell.json",
        "--photon-map",
        csv.to_str().unwrap(),
        "--method",
        "jensen",
        "--photons",
        "20000",
        "-q",
        "--out",
        figs.to_str().unwrap(),
    ]);
    // The picture in docs/check.md is this run's figure.
    let drawn = std::fs::read(figs.join("photons.png")).unwrap();
    assert!(
        std::fs::read(repo().join("docs/check/photons.png")).ok() == Some(drawn),
        "docs/check/photons.png is not what check draws: copy {}",
        figs.join("photons.png").display()
    );
    let out: String = out
        .lines()
        .filter(|l| !l.starts_with("wrote "))
        .map(|l| format!("{l}\n"))
        .collect();
    let out = out.replace(&format!("{}/", dir.display()), "");
    let doc = std::fs::read_to_string(repo().join("docs/check.md")).unwrap();
    let at = doc
        .find(EXAMPLE)
        .unwrap_or_else(|| panic!("docs/check.md has no `{EXAMPLE}`; the output:\n{out}"));
    let block: Vec<&str> = doc[at..]
        .lines()
        .skip(2)
        .take_while(|l| !l.starts_with("```"))
        .collect();
    let prompt = "$ photonscope check scenes/cornell.json --photon-map other.csv --method jensen --photons 20000 -q";
    assert_eq!(block.first(), Some(&prompt));
    let printed: Vec<&str> = out.lines().collect();
    assert_eq!(
        block[1..],
        printed[..],
        "docs/check.md's example differs from the output:\n{out}{err}"
    );
}
