//! `photonscope check` under attack (issue 28, parts 2 and 7): it estimates its memory
//! before it reads or renders anything and stays inside the budget whatever the number
//! of images, a Ctrl-C or SIGTERM in any of its phases exits 130 with no report, and a
//! test too weak to mean anything says so (every report states the difference it
//! detects) or is refused (too few `--seeds`).

use crate::common::{cli, temp_dir};
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

/// A point light over a plane and a sphere: renders in a fraction of a second.
const SMALL: &str = r#"{
  "camera": {"eye": [0, 1, -4], "look_at": [0, 0.5, 0], "width": 64, "height": 48},
  "lights": [{"type": "point", "position": [0, 3, 0], "power": [10, 10, 10]}],
  "materials": {"white": {"type": "diffuse", "albedo": [0.7, 0.7, 0.7]}},
  "objects": [
    {"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "white"},
    {"type": "sphere", "center": [0, 0.5, 0], "radius": 0.5, "material": "white"}
  ],
  "photons": {"global": 20000, "caustic": 0, "gather": 50, "final_gather": 0}
}"#;

/// A closed box of white walls (albedo 0.98) around a point light: every photon
/// emitted is stored tens of times.
const WHITE_CLOSED: &str = r#"{
  "camera": {"eye": [0, 0, -0.9], "look_at": [0, 0, 0], "width": 32, "height": 24},
  "lights": [{"type": "point", "position": [0, 0.5, 0], "power": [10, 10, 10]}],
  "materials": {"white": {"type": "diffuse", "albedo": [0.98, 0.98, 0.98]}},
  "objects": [
    {"type": "plane", "point": [0, -1, 0], "normal": [0, 1, 0], "material": "white"},
    {"type": "plane", "point": [0, 1, 0], "normal": [0, -1, 0], "material": "white"},
    {"type": "plane", "point": [-1, 0, 0], "normal": [1, 0, 0], "material": "white"},
    {"type": "plane", "point": [1, 0, 0], "normal": [-1, 0, 0], "material": "white"},
    {"type": "plane", "point": [0, 0, -1], "normal": [0, 0, 1], "material": "white"},
    {"type": "plane", "point": [0, 0, 1], "normal": [0, 0, -1], "material": "white"}
  ],
  "photons": {"global": 1000, "caustic": 0, "gather": 20, "final_gather": 0,
              "max_radius": 0.2, "caustic_max_radius": 0.1}
}"#;

/// One photon, for `check --photon-map`.
const ONE_PHOTON: &str = "x,y,z,r,g,b,wx,wy,wz\n0,-1,0,0.01,0.01,0.01,0,1,0\n";

/// The scenes, a photonscope render of each (`small.pfm`, `white.pfm`), the small
/// one at half its brightness (`half.pfm`) and a photon file, in a fresh folder.
fn setup(tag: &str) -> PathBuf {
    let dir = temp_dir(tag);
    std::fs::write(dir.join("small.json"), SMALL).unwrap();
    std::fs::write(dir.join("white.json"), WHITE_CLOSED).unwrap();
    std::fs::write(dir.join("one.csv"), ONE_PHOTON).unwrap();
    for (scene, image) in [("small.json", "small.pfm"), ("white.json", "white.pfm")] {
        let o = run(&["render", scene, "-q", "--seed", "9", "-o", image], &dir);
        assert!(o.status.success(), "{}", text(&o.stderr));
    }
    let mut half = photonscope::read_image(&dir.join("small.pfm"), 1.0)
        .unwrap()
        .frame;
    for p in &mut half.pixels {
        *p *= 0.5;
    }
    photonscope::write_image(&dir.join("half.pfm"), &half, 1.0).unwrap();
    dir
}

fn run(args: &[&str], cwd: &Path) -> Output {
    cli().args(args).current_dir(cwd).output().unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// Runs every row (arguments, exit code, a fragment of stderr): an error row must print
/// one line on stderr and nothing on stdout, never an allocation abort.
fn table(dir: &Path, rows: &[(Vec<&str>, i32, &str)]) {
    for (args, code, fragment) in rows {
        let o = run(args, dir);
        let (out, err) = (text(&o.stdout), text(&o.stderr));
        assert_eq!(o.status.code(), Some(*code), "{args:?}:\n{out}{err}");
        assert!(err.contains(fragment), "{args:?}: {err}");
        assert!(!err.contains("memory allocation"), "{args:?}: {err}");
        if *code == 2 {
            assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
            assert!(out.is_empty(), "{args:?}: {out}");
        }
    }
}

// Part 2: check inside the budget.

/// The closed white box with 400,000 photons: `render` refuses it at once under
/// `--max-memory 32M`, and so does check now (it used to render on and abort with
/// "memory allocation of 15728640 bytes failed", or pass after minutes); a frame, the
/// blocks' statistics or a photon map beyond the budget likewise, before any image or
/// photon file is read.
#[test]
fn check_refuses_what_does_not_fit_the_budget_before_starting() {
    let dir = setup("hostile-check-budget");
    let many = ["--photons", "400000", "--max-memory", "32M"];
    let with = |base: &[&'static str], more: &[&'static str]| {
        let mut v = base.to_vec();
        v.extend_from_slice(more);
        v
    };
    table(
        &dir,
        &[
            (
                with(&["render", "white.json", "-o", "x.pfm"], &many),
                2,
                "storing the photon maps",
            ),
            (
                with(&["check", "white.json", "white.pfm"], &many),
                2,
                "storing the photon maps",
            ),
            (
                with(
                    &["check", "white.json", "white.pfm", "--no-diagnosis"],
                    &many,
                ),
                2,
                "more than the --max-memory limit of 32.0 MiB",
            ),
            // The image is not read: its size would be the next complaint.
            (
                vec![
                    "check",
                    "small.json",
                    "small.pfm",
                    "--width",
                    "16384",
                    "--height",
                    "16384",
                    "--max-memory",
                    "1G",
                ],
                2,
                "check at 16384x16384 pixels",
            ),
            (
                vec![
                    "check",
                    "small.json",
                    "small.pfm",
                    "--width",
                    "4096",
                    "--height",
                    "4096",
                    "--block",
                    "1",
                    "--seeds",
                    "32",
                    "--max-memory",
                    "4G",
                ],
                2,
                "raise --block",
            ),
            (
                with(&["check", "white.json", "--photon-map", "one.csv"], &many),
                2,
                "storing the photon maps",
            ),
            // What fits still runs.
            (
                vec![
                    "check",
                    "small.json",
                    "small.pfm",
                    "-q",
                    "--max-memory",
                    "256M",
                ],
                0,
                "",
            ),
        ],
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// check reads its images one at a time: 200 copies of a 1024×768 image (9 MiB of
/// pixels each, 1.8 GiB together) under an address-space limit of 1.5 GB. It used to
/// hold them all and abort.
#[test]
fn check_memory_does_not_grow_with_the_number_of_images() {
    let dir = setup("hostile-check-images");
    let size = [
        "--width",
        "1024",
        "--height",
        "768",
        "--method",
        "pathtrace",
        "--spp",
        "1",
    ];
    let mut args = vec!["render", "small.json", "-q", "-o", "big.pfm"];
    args.extend(size);
    assert!(run(&args, &dir).status.success());
    let exe = env!("CARGO_BIN_EXE_photonscope");
    let images = vec!["big.pfm"; 200].join(" ");
    let o = Command::new("sh")
        .args([
            "-c",
            &format!(
                "ulimit -v 1500000 && exec '{exe}' check small.json {images} {} --block 64 --no-diagnosis --threads 2 -q",
                size.join(" ")
            ),
        ])
        .current_dir(&dir)
        .output()
        .unwrap();
    let (out, err) = (text(&o.stdout), text(&o.stderr));
    // Two hundred copies of one image have no variance of their own: the verdict may go
    // either way, but the report is complete.
    assert!(
        matches!(o.status.code(), Some(0 | 3)),
        "{:?}: {err}",
        o.status
    );
    assert!(out.contains("check big.pfm, big.pfm"), "{out}");
    assert!(out.contains("PASS") || out.contains("FAIL"), "{out}");
    assert!(!err.contains("memory allocation"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Starts `args` in `dir` with PHOTONSCOPE_FAULT=pause=`phase`, sends `sig` once it is
/// paused there, and returns the exit code, stdout and stderr.
fn interrupted(dir: &Path, args: &[&str], phase: &str, sig: &str) -> (Option<i32>, String, String) {
    let mut child = cli()
        .args(args)
        .current_dir(dir)
        .env("PHOTONSCOPE_FAULT", format!("pause={phase}"))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdout = child.stdout.take().unwrap();
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        stdout.read_to_string(&mut s).unwrap();
        s
    });
    let mut err = BufReader::new(child.stderr.take().unwrap());
    let (mut all, mut line) = (String::new(), String::new());
    while err.read_line(&mut line).unwrap() > 0 {
        all.push_str(&line);
        if line.contains("paused at") {
            let ok = Command::new("kill")
                .args([sig, &child.id().to_string()])
                .status()
                .unwrap();
            assert!(ok.success());
            break;
        }
        line.clear();
    }
    let mut rest = String::new();
    err.read_to_string(&mut rest).unwrap();
    all.push_str(&rest);
    let code = child.wait().unwrap().code();
    (code, reader.join().unwrap(), all)
}

/// SIGINT (or SIGTERM) while check reads its images, renders photonscope's seeds,
/// renders the diagnosis's mistakes, or compares a photon map: exit 130 and no report.
/// (SIGINT during the diagnosis used to print the report as if complete, with the
/// interrupted mistakes at misfit 20 and predicted ratio 0, and exit 3.)
#[test]
fn sigint_in_every_phase_of_check_exits_130_with_no_report() {
    let dir = setup("hostile-check-sigint");
    for (args, phase, sig) in [
        (
            vec!["check", "small.json", "small.pfm", "half.pfm"],
            "check-read",
            "-INT",
        ),
        (
            vec!["check", "small.json", "small.pfm"],
            "check-seed",
            "-INT",
        ),
        (
            vec!["check", "small.json", "small.pfm"],
            "check-seed",
            "-TERM",
        ),
        (
            vec!["check", "small.json", "half.pfm"],
            "check-diagnosis",
            "-INT",
        ),
        (
            vec!["check", "small.json", "half.pfm", "--json"],
            "check-diagnosis",
            "-TERM",
        ),
        (
            vec!["check", "small.json", "--photon-map", "one.csv"],
            "check-photons",
            "-INT",
        ),
    ] {
        let (code, out, err) = interrupted(&dir, &args, phase, sig);
        assert!(
            err.contains(&format!("paused at {phase}")),
            "{args:?}: never paused: {err}"
        );
        assert_eq!(code, Some(130), "{args:?} at {phase}:\n{out}{err}");
        assert!(
            out.is_empty(),
            "{args:?} at {phase} printed a report:\n{out}"
        );
        assert!(err.contains("interrupted"), "{args:?}: {err}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

// Part 7: weak tests say they are weak.

/// `--seeds 2` passed an image at half the brightness (exit 0, not a word): it is
/// refused now, with the reason and the seeds that would do; with enough seeds the
/// half-bright image fails, and every report states the difference it detects.
#[test]
fn too_few_seeds_are_refused_and_every_report_states_what_it_detects() {
    let dir = setup("hostile-check-weak");
    let check = |more: &[&'static str]| {
        let mut v = vec!["check", "small.json", "--no-diagnosis"];
        v.extend_from_slice(more);
        v
    };
    table(
        &dir,
        &[
            (
                check(&["half.pfm", "--seeds", "2"]),
                2,
                "--seeds 2 is too few for 1 image",
            ),
            (
                check(&["half.pfm", "--seeds", "2"]),
                2,
                "give --seeds 7 or more",
            ),
            (
                check(&["small.pfm", "--seeds", "4"]),
                2,
                "3 degrees of freedom",
            ),
            (
                check(&["half.pfm", "--seeds", "2", "--significance", "0.2"]),
                2,
                "--seeds 2 is too few",
            ),
            (check(&["half.pfm"]), 3, "check failed"),
            (check(&["small.pfm"]), 0, ""),
        ],
    );
    for (image, pass) in [("small.pfm", true), ("half.pfm", false)] {
        let o = run(&check(&[image]), &dir);
        let out = text(&o.stdout);
        assert!(out.contains("detects: a block "), "{out}");
        assert!(out.contains("fails 80% of the time"), "{out}");
        let o = run(&check(&[image, "--json"]), &dir);
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        crate::schema::assert_valid_text("check.schema.json", &text(&o.stdout));
        assert_eq!(v["pass"], pass);
        let d = &v["detectable"];
        assert_eq!(d["power"], 0.8);
        let (diff, smallest) = (
            d["difference"].as_f64().unwrap(),
            d["smallest"].as_f64().unwrap(),
        );
        // Beyond the tolerance, by the noise; the half-bright image is far beyond it.
        assert!(diff > 0.05 && smallest > 0.05 && smallest <= diff, "{d}");
        assert!(smallest < 0.5, "{d}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
