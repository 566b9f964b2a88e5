//! `photonscope check --photon-map` and `explain --photon-map`: another renderer's photon
//! maps against photonscope's, map by map and surface by surface (src/check/photons.rs).

use crate::check::{bin, seed_scene};
use crate::common::{repo, shipped, temp_dir};
use photonscope::{Scene, Settings};

/// seed.json's settings for the photon-map tests, as flags and as settings.
const MAP_FLAGS: [&str; 12] = [
    "--method",
    "seed",
    "--width",
    "64",
    "--height",
    "48",
    "--photons",
    "50000",
    "--gather",
    "50",
    "--final-gather",
    "0",
];

fn map_scene() -> (Scene, Settings) {
    let (scene, mut s) = seed_scene();
    s.photons.global = 50_000;
    s.photons.gather = 50;
    (scene, s)
}

/// photonscope's maps of `scene` at `s` with seed `seed`, traced photons kept.
fn maps_at(scene: &Scene, s: &Settings, seed: u64) -> photonscope::PhotonMaps {
    let mut st = s.clone();
    st.photons.seed = seed;
    photonscope::build_maps(
        scene,
        &st,
        photonscope::BuildOptions::DEBUG,
        &photonscope::Silent,
    )
}

/// photonscope's own global map at `seed` (with `scene`'s planted mistakes) as CSV, with
/// or without the normal column.
fn map_csv(scene: &Scene, s: &Settings, seed: u64, normals: bool) -> String {
    let maps = maps_at(scene, s, seed);
    let mut out = String::from(if normals {
        "x,y,z,r,g,b,wx,wy,wz,nx,ny,nz,depth\n"
    } else {
        "x,y,z,r,g,b,wx,wy,wz\n"
    });
    for p in &maps.global.pass.photons {
        let v = |a: glam::Vec3| format!("{},{},{}", a.x, a.y, a.z);
        if normals {
            out.push_str(&format!(
                "{},{},{},{},{}\n",
                v(p.p),
                v(p.power),
                v(p.wi),
                v(p.n),
                p.depth
            ));
        } else {
            out.push_str(&format!("{},{},{}\n", v(p.p), v(p.power), v(p.wi)));
        }
    }
    out
}

fn check_map(file: &std::path::Path, extra: &[&str]) -> (i32, String, String) {
    let scene = repo().join("scenes/seed.json");
    let mut args = vec![
        "check",
        scene.to_str().unwrap(),
        "-q",
        "--photon-map",
        file.to_str().unwrap(),
    ];
    args.extend(MAP_FLAGS);
    args.extend(extra);
    bin(&args)
}

#[test]
fn another_seeds_photon_map_passes_in_every_format() {
    let dir = temp_dir("check-map-ok");
    let (scene, s) = map_scene();
    let csv = dir.join("map.csv");
    std::fs::write(&csv, map_csv(&scene, &s, 5, true)).unwrap();
    let (code, out, err) = check_map(&csv, &[]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("PASS"), "{out}");
    // Without normals: the surface's normal is found under each photon.
    std::fs::write(&csv, map_csv(&scene, &s, 6, false)).unwrap();
    let (code, out, err) = check_map(&csv, &["--json"]);
    assert_eq!(code, 0, "{out}{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["schema"], "photonscope-check-photons/3");
    assert_eq!(
        v["maps"].as_array().unwrap().len(),
        1,
        "seed.json has no caustic map"
    );
    assert!(
        v["maps"][0]["surfaces"].as_array().unwrap().len() >= 5,
        "{out}"
    );
    // JSON Lines.
    let jl = dir.join("map.jsonl");
    let lines: String = map_csv(&scene, &s, 7, false)
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            format!(
                "{{\"p\": [{},{},{}], \"power\": [{},{},{}], \"wi\": [{},{},{}]}}\n",
                f[0], f[1], f[2], f[3], f[4], f[5], f[6], f[7], f[8]
            )
        })
        .collect();
    std::fs::write(&jl, lines).unwrap();
    let (code, out, err) = check_map(&jl, &[]);
    assert_eq!(code, 0, "{out}{err}");
    // photonscope's own photons.json, from `dump`.
    let scene_path = repo().join("scenes/seed.json");
    let dump = dir.join("dump");
    let mut args = vec![
        "dump",
        scene_path.to_str().unwrap(),
        "-q",
        "--stage",
        "photons",
        "--seed",
        "8",
        "--out",
        dump.to_str().unwrap(),
    ];
    args.extend(MAP_FLAGS);
    assert_eq!(bin(&args).0, 0);
    let (code, out, err) = check_map(&dump.join("photons.json"), &[]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("(photons.json)"), "{out}");
}

#[test]
fn a_cube_direction_map_fails_on_density_and_directions() {
    let dir = temp_dir("check-map-cube");
    let (mut scene, s) = map_scene();
    scene.planted.cube_directions = true;
    let csv = dir.join("cube.csv");
    std::fs::write(&csv, map_csv(&scene, &s, 5, true)).unwrap();
    let (code, out, err) = check_map(&csv, &[]);
    assert_eq!(code, 3, "{out}{err}");
    assert!(
        out.contains("power over its cells differs in shape"),
        "{out}"
    );
    assert!(
        out.contains("diagnosis: the power lands elsewhere or from other directions"),
        "{out}"
    );
    assert!(out.contains("cube [-1,1]³"), "{out}");
}

/// The failed tests of a photon-map report, one sentence each.
fn failures(v: &serde_json::Value) -> Vec<&str> {
    v["failures"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap())
        .collect()
}

#[test]
fn a_map_without_the_survival_division_fails_on_power_by_depth() {
    let dir = temp_dir("check-map-rr");
    let (mut scene, s) = map_scene();
    scene.planted.no_survival_division = true;
    let csv = dir.join("rr.csv");
    std::fs::write(&csv, map_csv(&scene, &s, 5, true)).unwrap();
    let (code, out, err) = check_map(&csv, &["--json"]);
    assert_eq!(code, 3, "{out}{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let fails = failures(&v);
    assert!(
        fails.iter().any(|f| f.contains("depth 2: stored power")),
        "{fails:?}"
    );
    // The direct photons carry the right power: depth 0 passes.
    assert!(
        !fails.iter().any(|f| f.starts_with("depth 0:")),
        "{fails:?}"
    );
    assert!(v["maps"][0]["total"]["z"].as_f64().unwrap() < 0.0);
    let d = v["diagnosis"].to_string();
    assert!(
        d.contains("survivors too dark by ρ/P: no survival division?"),
        "{d}"
    );
}

/// Both maps of the caustic scene as CSV with the `map` column, at `seed`; the caustic
/// photons' power times `caustic_scale`.
fn both_maps_csv(scene: &Scene, s: &Settings, seed: u64, caustic_scale: f32) -> String {
    let maps = maps_at(scene, s, seed);
    let mut out = String::from("x,y,z,r,g,b,wx,wy,wz,map\n");
    let v = |a: glam::Vec3| format!("{},{},{}", a.x, a.y, a.z);
    for (name, stage, k) in [
        ("global", &maps.global, 1.0),
        ("caustic", &maps.caustic, caustic_scale),
    ] {
        for p in &stage.pass.photons {
            let line = format!("{},{},{},{name}\n", v(p.p), v(p.power * k), v(p.wi));
            out.push_str(&line);
        }
    }
    out
}

/// The caustic map is compared too, on its own: another seed's maps pass, and caustic
/// photons carrying half their power fail on the caustic map alone.
#[test]
fn the_caustic_map_is_compared_map_by_map() {
    let dir = temp_dir("check-map-caustic");
    let (scene, mut s) = shipped("caustic.json");
    s.photons.global = 20_000;
    s.photons.caustic = 20_000;
    let flags = ["--photons", "20000", "--caustic-photons", "20000", "--json"];
    let run = |csv: &std::path::Path| {
        let path = repo().join("scenes/caustic.json");
        let mut args = vec!["check", path.to_str().unwrap(), "-q", "--photon-map"];
        args.push(csv.to_str().unwrap());
        args.extend(flags);
        bin(&args)
    };
    let csv = dir.join("both.csv");
    std::fs::write(&csv, both_maps_csv(&scene, &s, 5, 1.0)).unwrap();
    let (code, out, err) = run(&csv);
    assert_eq!(code, 0, "{out}{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let maps = v["maps"].as_array().unwrap();
    assert_eq!(maps.len(), 2, "{out}");
    assert_eq!(maps[1]["map"], "caustic");
    assert!(maps[1]["file_photons"].as_u64().unwrap() > 1000, "{out}");
    std::fs::write(&csv, both_maps_csv(&scene, &s, 5, 0.5)).unwrap();
    let (code, out, err) = run(&csv);
    assert_eq!(code, 3, "{out}{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let fails = failures(&v);
    assert!(!fails.is_empty());
    assert!(
        fails.iter().all(|f| f.starts_with("caustic map: ")),
        "{fails:?}"
    );
    let ratio = v["maps"][1]["total"]["ratio"].as_f64().unwrap();
    assert!((ratio - 0.5).abs() < 0.05, "caustic power ratio {ratio}");
}

#[test]
fn bad_photon_files_name_the_line_and_field() {
    let dir = temp_dir("check-map-bad");
    let csv = dir.join("bad.csv");
    std::fs::write(&csv, "x,y,z,r,g,b,wx,wy\n1,2,3,4,5,6,7,8\n").unwrap();
    let (code, _, err) = check_map(&csv, &[]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("bad.csv:1:1: the header has no column `wz`"),
        "{err}"
    );
    std::fs::write(
        &csv,
        "x,y,z,r,g,b,wx,wy,wz\n0,0,0,1,1,1,0,1,0\n0,0,0,1,nan,1,0,1,0\n",
    )
    .unwrap();
    let (code, _, err) = check_map(&csv, &[]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("bad.csv:3:9: g: `nan` is not a finite number"),
        "{err}"
    );
}

/// explain --photon-map builds photonscope's kd-tree over the file's photons: the
/// file of photonscope's own map gives the pixel photonscope's own numbers.
#[test]
fn explain_reads_a_photon_file_with_photonscopes_kd_tree() {
    let dir = temp_dir("explain-map");
    let (scene, s) = map_scene();
    let csv = dir.join("own.csv");
    std::fs::write(&csv, map_csv(&scene, &s, 1, true)).unwrap();
    let scene_path = repo().join("scenes/seed.json");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "explain",
            scene_path.to_str().unwrap(),
            "-q",
            "--pixel",
            "30,30",
            "--seed",
            "1",
        ];
        args.extend(MAP_FLAGS);
        args.extend(extra);
        let (code, out, err) = bin(&args);
        assert_eq!(code, 0, "{err}");
        out.lines()
            .find(|l| l.starts_with("pixel radiance"))
            .unwrap()
            .to_string()
    };
    let own = run(&[]);
    assert_eq!(run(&["--photon-map", csv.to_str().unwrap()]), own);
    // A map of half the power gives half the indirect light.
    let halved: String = map_csv(&scene, &s, 1, true)
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i == 0 {
                return format!("{l}\n");
            }
            let mut f: Vec<String> = l.split(',').map(str::to_string).collect();
            for c in f.iter_mut().skip(3).take(3) {
                *c = (c.parse::<f32>().unwrap() * 0.5).to_string();
            }
            f.join(",") + "\n"
        })
        .collect();
    std::fs::write(&csv, halved).unwrap();
    assert_ne!(run(&["--photon-map", csv.to_str().unwrap()]), own);
}
