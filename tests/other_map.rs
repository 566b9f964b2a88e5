//! Issue 30: another program's photon map through dump, query and explain (and dump
//! --compare against photonscope's own), on maps made by the independent photon tracer
//! of tests/other_mapper/: another roulette policy, another emission pdf, and the
//! planted mistake of no division by the survival probability.

use crate::common::{cli, repo, temp_dir};
use crate::other_mapper::{self as om, Emission, PhotonOptions, Roulette};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// Photons emitted by every map of these tests (photonscope's own run matches it).
const EMITTED: u64 = 20_000;

/// The run's flags: a small frame of the Cornell box.
const FLAGS: [&str; 8] = [
    "--photons",
    "20000",
    "--width",
    "48",
    "--height",
    "36",
    "--spp",
    "2",
];

/// The other program's map of the Cornell box, written as CSV into `dir`.
fn other_map(dir: &Path, name: &str, o: PhotonOptions) -> PathBuf {
    let scene = om::load(&repo().join("scenes/cornell.json"));
    let photons = om::trace_photons(&scene, &o);
    let path = dir.join(name);
    std::fs::write(&path, om::photons_csv(&photons, o.emitted)).unwrap();
    path
}

fn options(seed: u64, roulette: Roulette, emission: Emission, divide: bool) -> PhotonOptions {
    PhotonOptions {
        emitted: EMITTED,
        seed,
        roulette,
        emission,
        max_depth: u32::MAX,
        divide_by_survival: divide,
        power_scale: 1.0,
    }
}

/// Runs photonscope on the Cornell box with `args` and the run's flags: exit code,
/// stdout, stderr.
fn run(command: &str, args: &[&str]) -> (i32, String, String) {
    let scene = repo().join("scenes/cornell.json");
    let o = cli()
        .arg(command)
        .arg(&scene)
        .arg("-q")
        .args(FLAGS)
        .args(args)
        .output()
        .unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn dump(map: &Path, out: &Path, extra: &[&str]) -> Value {
    let mut args = vec![
        "--photon-map",
        map.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(extra);
    let (code, o, e) = run("dump", &args);
    assert_eq!(code, 0, "{o}{e}");
    serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap()
}

fn files(manifest: &Value) -> Vec<String> {
    manifest["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["name"].as_str().unwrap().to_string())
        .collect()
}

/// Part 1 and 2: every stage of photonscope's own dump, for another program's map (by
/// luminance roulette and uniform emission), with its provenance in the manifest and
/// every figure's subtitle; the same bytes whatever the thread count.
#[test]
fn dump_of_another_programs_map_writes_every_stage_with_its_provenance() {
    let dir = temp_dir("other-map-dump");
    let map = other_map(
        &dir,
        "theirs.csv",
        options(7, Roulette::Luminance, Emission::Uniform, true),
    );
    let stored = std::fs::read_to_string(&map)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .count() as u64
        - 1;
    let a = dump(&map, &dir.join("a"), &["--threads", "1"]);
    let names = files(&a);
    for f in [
        "photons.json",
        "photons.png",
        "photons-depth.png",
        "kdtree.json",
        "kdtree.png",
        "kdtree-xy.png",
        "gather.json",
        "radius.png",
        "count.png",
        "estimate.png",
        "bound.png",
        "render.png",
    ] {
        assert!(names.iter().any(|n| n == f), "{f} missing from {names:?}");
    }
    let m = &a["photon_map"];
    assert_eq!(m["name"], "theirs.csv");
    assert_eq!(m["format"], "csv");
    assert_eq!(m["global"]["photons"].as_u64(), Some(stored));
    assert_eq!(m["global"]["emitted"].as_u64(), Some(EMITTED));
    assert_eq!(m["has_depth"], true);
    let depths: u64 = m["global"]["depths"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| d.as_u64().unwrap())
        .sum();
    assert_eq!(depths, stored);
    assert_eq!(a["maps"]["global"]["stored"].as_u64(), Some(stored));
    // Every picture says whose photons it shows.
    for f in a["files"].as_array().unwrap() {
        if let Some(fig) = f.get("figure").filter(|v| !v.is_null()) {
            let sub = fig["subtitle"].as_str().unwrap_or("");
            assert!(
                sub.contains("photons of theirs.csv (csv)"),
                "{}: {sub}",
                f["name"]
            );
        }
    }
    // photons.json lists the file's photons, in photonscope's schema.
    let photons: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("a/photons.json")).unwrap())
            .unwrap();
    assert_eq!(
        photons["global"]["photons"].as_array().unwrap().len() as u64,
        stored
    );
    // Same file, same bytes, with any number of threads.
    dump(&map, &dir.join("b"), &["--threads", "2"]);
    for n in &names {
        assert_eq!(
            std::fs::read(dir.join("a").join(n)).unwrap(),
            std::fs::read(dir.join("b").join(n)).unwrap(),
            "{n} differs between 1 and 2 threads"
        );
    }
    assert_eq!(
        std::fs::read(dir.join("a/manifest.json")).unwrap(),
        std::fs::read(dir.join("b/manifest.json")).unwrap()
    );
}

/// The z of the surface named `name` in the compare model's global map.
fn surface_z(manifest: &Value, name: &str) -> f64 {
    manifest["compare"]["maps"][0]["surfaces"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["name"].as_str().unwrap().contains(name))
        .unwrap_or_else(|| panic!("no surface {name}"))["z"]
        .as_f64()
        .unwrap()
}

/// Part 3: dump --compare puts photonscope's map beside the other one. A map without
/// the division by the survival probability stores too little power on every surface
/// lit indirectly, and the manifest names those surfaces; a correct map made with
/// another roulette policy and emission pdf agrees within the noise bound.
#[test]
fn compare_names_the_surfaces_a_missing_survival_division_darkens() {
    let dir = temp_dir("other-map-compare");
    let planted = other_map(
        &dir,
        "planted.csv",
        options(11, Roulette::MaxChannel, Emission::Cosine, false),
    );
    let m = dump(
        &planted,
        &dir.join("planted"),
        &["--compare", "--stage", "gather", "--stage", "photons"],
    );
    let names = files(&m);
    for f in [
        "own-photons.png",
        "compare-radius-own.png",
        "compare-radius-other.png",
        "compare-radius-difference.png",
        "compare-count-difference.png",
        "compare-estimate-difference.png",
        "compare-cells.png",
    ] {
        assert!(names.iter().any(|n| n == f), "{f} missing from {names:?}");
    }
    let d = m["compare"]["description"].as_str().unwrap();
    assert!(
        d.starts_with("the surfaces where planted.csv and photonscope's maps disagree most"),
        "{d}"
    );
    // The ceiling and the back wall see only bounced light: far too dark.
    assert!(surface_z(&m, "material white") < -3.0, "{d}");
    // Shared scale: the two heatmaps of a quantity carry the same colour bar.
    let bar = |name: &str| {
        m["files"]
            .as_array()
            .unwrap()
            .iter()
            .find(|f| f["name"] == name)
            .unwrap()["figure"]["colour_bar"]
            .clone()
    };
    assert_eq!(
        bar("compare-estimate-own.png"),
        bar("compare-estimate-other.png")
    );
    // The other map's own heatmap has its own (darker) range.
    assert_ne!(bar("compare-estimate-other.png"), bar("estimate.png"));

    let fair = other_map(
        &dir,
        "fair.csv",
        options(12, Roulette::Mean, Emission::Uniform, true),
    );
    let m = dump(
        &fair,
        &dir.join("fair"),
        &["--compare", "--stage", "gather"],
    );
    let d = m["compare"]["description"].as_str().unwrap();
    for s in m["compare"]["maps"][0]["surfaces"].as_array().unwrap() {
        let z = s["z"].as_f64().unwrap_or(0.0);
        assert!(z.abs() < 4.5, "{}: z = {z} ({d})", s["name"]);
    }
}

/// Part 2: query and explain search another program's map in photonscope's kd-tree,
/// say so in their first lines and JSON, and offer no `photonscope trace` command for
/// photons photonscope never traced; explain says that final gathering was replaced.
#[test]
fn query_and_explain_read_another_map_and_offer_no_trace_command() {
    let dir = temp_dir("other-map-query");
    let map = other_map(
        &dir,
        "theirs.csv",
        options(5, Roulette::Fixed(0.5), Emission::Cosine, true),
    );
    let m = map.to_str().unwrap();
    let (code, out, err) = run("query", &["--pixel", "24,20", "--photon-map", m, "--json"]);
    assert_eq!(code, 0, "{out}{err}");
    let q: Value = serde_json::from_str(&out).unwrap();
    assert_eq!(q["photon_map"]["name"], "theirs.csv");
    assert!(
        q["header"][0].as_str().unwrap().starts_with("photon map "),
        "{out}"
    );
    assert!(!q["photons"].as_array().unwrap().is_empty());
    for p in q["photons"].as_array().unwrap() {
        assert_eq!(p["trace"], "", "{p}");
    }
    let (code, text, err) = run("query", &["--pixel", "24,20", "--photon-map", m]);
    assert_eq!(code, 0, "{text}{err}");
    assert!(!text.contains("photonscope trace"), "{text}");
    assert!(text.contains("the photons are theirs.csv's"), "{text}");

    let (code, text, err) = run("explain", &["--pixel", "24,20", "--photon-map", m]);
    assert_eq!(code, 0, "{text}{err}");
    let second = text.lines().nth(1).unwrap();
    assert!(second.starts_with("photon map "), "{text}");
    assert!(
        second.contains("final gathering replaced by a direct read of theirs.csv's map"),
        "{second}"
    );
    assert!(!text.contains("photonscope trace"), "{text}");
    assert!(!text.contains("--photon "), "{text}");
    // photonscope's own photons keep their trace commands.
    let (code, own, err) = run("explain", &["--pixel", "24,20", "--final-gather", "0"]);
    assert_eq!(code, 0, "{own}{err}");
    assert!(own.contains("photonscope trace"), "{own}");
    let (code, json, err) = run(
        "explain",
        &["--pixel", "24,20", "--photon-map", m, "--json"],
    );
    assert_eq!(code, 0, "{json}{err}");
    let e: Value = serde_json::from_str(&json).unwrap();
    assert!(e["photon_map"]["replaces"]
        .as_str()
        .unwrap()
        .contains("in place of photonscope's global map"));
}

/// Bad input: a broken map is one message naming file, line and field, exit 2, and no
/// --out folder; a method that reads no map is refused; --compare needs --photon-map.
#[test]
fn dump_refuses_a_broken_map_and_leaves_nothing() {
    let dir = temp_dir("other-map-bad");
    let bad = dir.join("bad.csv");
    std::fs::write(
        &bad,
        "x,y,z,r,g,b,wx,wy,wz\n1,2,3,1,1,1,0,1,0\n1,2,3,1,oops,1,0,1,0\n",
    )
    .unwrap();
    let out = dir.join("out");
    let (code, o, e) = run(
        "dump",
        &[
            "--photon-map",
            bad.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(code, 2, "{o}{e}");
    assert!(e.contains("bad.csv:3:") && e.contains("g:"), "{e}");
    assert!(!out.exists());
    let (code, _, e) = run(
        "dump",
        &[
            "--photon-map",
            bad.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--method",
            "pathtrace",
        ],
    );
    assert_eq!(code, 2);
    assert!(
        e.contains("reads no photon map, so --photon-map has nothing to dump"),
        "{e}"
    );
    let (code, _, e) = run("dump", &["--compare", "--out", out.to_str().unwrap()]);
    assert_eq!(code, 2, "{e}");
    assert!(!out.exists());
    let (code, _, e) = run(
        "query",
        &["--pixel", "1,1", "--photon-map", bad.to_str().unwrap()],
    );
    assert_eq!(code, 2, "{e}");
    assert!(e.contains("bad.csv:3:"), "{e}");
}
