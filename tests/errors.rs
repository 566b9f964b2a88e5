//! Bad input: every error class gives one clear message, its exit code, and no output
//! file (issue 2, part 11f).

use crate::common::{repo, temp_dir};
use std::path::Path;
use std::process::Command;

pub(crate) const GOOD: &str = r#"{
  "camera": {"eye": [0, 1, -4], "look_at": [0, 0.5, 0], "width": 16, "height": 12},
  "lights": [{"type": "point", "position": [0, 3, 0], "power": [10, 10, 10]}],
  "materials": {"white": {"type": "diffuse", "albedo": [0.7, 0.7, 0.7]}},
  "objects": [
    {"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "white"},
    {"type": "sphere", "center": [0, 0.5, 0], "radius": 0.5, "material": "white"}
  ],
  "photons": {"global": 2000, "caustic": 0}
}"#;

pub(crate) struct Outcome {
    pub(crate) code: i32,
    pub(crate) stderr: String,
    pub(crate) out_exists: bool,
}

pub(crate) fn run_scene(tag: &str, scene: &str, out_name: &str, extra: &[&str]) -> Outcome {
    let dir = temp_dir(tag);
    let scene_path = dir.join("scene.json");
    std::fs::write(&scene_path, scene).unwrap();
    let out = dir.join(out_name);
    run(&scene_path, &out, extra)
}

pub(crate) fn run(scene: &Path, out: &Path, extra: &[&str]) -> Outcome {
    let o = Command::new(env!("CARGO_BIN_EXE_photonscope"))
        .arg("render")
        .arg(scene)
        .arg("-o")
        .arg(out)
        .arg("--quiet")
        .args(extra)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!stderr.contains("panicked"), "panic: {stderr}");
    let leftovers: Vec<_> = std::fs::read_dir(out.parent().unwrap())
        .map(|d| {
            d.flatten()
                .filter(|e| is_temporary(&e.file_name().to_string_lossy()))
                .collect()
        })
        .unwrap_or_default();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");
    Outcome {
        code: o.status.code().unwrap_or(-1),
        stderr,
        out_exists: out.exists(),
    }
}

/// Replaces the first occurrence of `from` in the good scene.
pub(crate) fn bad(from: &str, to: &str) -> String {
    assert!(GOOD.contains(from), "{from}");
    GOOD.replacen(from, to, 1)
}

pub(crate) fn expect_input_error(tag: &str, scene: &str, needles: &[&str]) {
    let o = run_scene(tag, scene, "out.png", &[]);
    assert_eq!(o.code, 2, "{tag}: exit code {} ({})", o.code, o.stderr);
    assert!(!o.out_exists, "{tag}: output written");
    assert_eq!(
        o.stderr.trim().lines().count(),
        1,
        "{tag}: not one line: {}",
        o.stderr
    );
    for n in needles {
        assert!(o.stderr.contains(n), "{tag}: `{n}` not in: {}", o.stderr);
    }
}

#[test]
fn the_good_scene_renders() {
    let o = run_scene("good", GOOD, "out.png", &[]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    assert!(o.out_exists);
}

#[test]
fn unknown_field() {
    expect_input_error(
        "unknown",
        &bad(r#""radius": 0.5"#, r#""radius": 0.5, "radiu": 1"#),
        &["scene.json:7:", "objects[1].radiu", "unknown field"],
    );
}

#[test]
fn missing_field() {
    expect_input_error(
        "missing",
        &bad(r#""radius": 0.5, "#, ""),
        &[
            "scene.json:7:",
            "objects[1]",
            "missing required field `radius`",
        ],
    );
}

#[test]
fn wrong_type() {
    expect_input_error(
        "type",
        &bad(r#""radius": 0.5"#, r#""radius": "big""#),
        &["scene.json:7:", "objects[1].radius", "expected a number"],
    );
}

#[test]
fn unknown_material() {
    expect_input_error(
        "material",
        &bad(
            r#""radius": 0.5, "material": "white""#,
            r#""radius": 0.5, "material": "chalk""#,
        ),
        &[
            "scene.json:7:",
            "objects[1].material",
            "unknown material \"chalk\"",
        ],
    );
}

#[test]
fn nan_and_out_of_range_numbers() {
    expect_input_error(
        "nan",
        &bad(r#""radius": 0.5"#, r#""radius": NaN"#),
        &["scene.json:7:", "invalid JSON"],
    );
    expect_input_error(
        "huge",
        &bad(r#""radius": 0.5"#, r#""radius": 1e39"#),
        &[
            "scene.json:7:",
            "objects[1].radius",
            "too large for a 32-bit number",
        ],
    );
}

#[test]
fn negative_size_and_power() {
    expect_input_error(
        "negsize",
        &bad(r#""radius": 0.5"#, r#""radius": -0.5"#),
        &["scene.json:7:", "objects[1].radius", "must be positive"],
    );
    expect_input_error(
        "negpower",
        &bad(r#""power": [10, 10, 10]"#, r#""power": [10, -1, 10]"#),
        &[
            "scene.json:3:",
            "lights[0].power[1]",
            "must not be negative",
        ],
    );
}

#[test]
fn zero_length_normal() {
    expect_input_error(
        "normal",
        &bad(r#""normal": [0, 1, 0]"#, r#""normal": [0, 0, 0]"#),
        &["scene.json:6:", "objects[0].normal", "zero length"],
    );
}

#[test]
fn unreadable_obj_file() {
    expect_input_error(
        "obj",
        &bad(
            r#"{"type": "sphere", "center": [0, 0.5, 0], "radius": 0.5, "material": "white"}"#,
            r#"{"type": "mesh", "obj": "nope.obj", "material": "white"}"#,
        ),
        &["scene.json:7:", "objects[1].obj", "nope.obj"],
    );
}

#[test]
fn syntax_error() {
    expect_input_error(
        "syntax",
        &bad(r#""radius": 0.5"#, r#""radius": 0.5,,"#),
        &["scene.json:7:", "invalid JSON"],
    );
}

#[test]
fn missing_scene_file() {
    let dir = temp_dir("noscene");
    let o = run(&dir.join("absent.json"), &dir.join("out.png"), &[]);
    assert_eq!(o.code, 2);
    assert!(o.stderr.contains("absent.json") && !o.out_exists);
}

#[test]
fn bad_flags_are_usage_errors() {
    for flags in [
        &["--gather", "0"][..],
        &["--width", "-3"],
        &["--method", "magic"],
        &["--radius", "nan"],
    ] {
        let o = run_scene("flags", GOOD, "out.png", flags);
        assert_eq!(o.code, 2, "{flags:?}: {}", o.stderr);
        assert!(!o.out_exists);
    }
}

#[test]
fn unknown_extension_and_missing_folder() {
    let o = run_scene("ext", GOOD, "out.jpg", &[]);
    assert_eq!(o.code, 2, "{}", o.stderr);
    assert!(o.stderr.contains("unknown image extension"));
    let dir = temp_dir("nofolder");
    std::fs::write(dir.join("scene.json"), GOOD).unwrap();
    let o = run(
        &dir.join("scene.json"),
        &dir.join("no/such/folder/out.png"),
        &[],
    );
    assert_eq!(o.code, 1, "{}", o.stderr);
    assert!(o.stderr.contains("does not exist"));
}

#[test]
fn shipped_scenes_parse() {
    for s in ["cornell", "cornell-point", "caustic", "seed", "mesh"] {
        photonscope::load_scene(&repo().join(format!("scenes/{s}.json")))
            .unwrap_or_else(|e| panic!("{s}: {e}"));
    }
}

/// Whether `name` is one of photonscope's temporary files or folders (`.NAME.XXXXXX.tmp`,
/// `.NAME.XXXXXX.old`).
pub fn is_temporary(name: &str) -> bool {
    name.starts_with('.') && (name.ends_with(".tmp") || name.ends_with(".old"))
}

pub(crate) fn run_cmd(args: &[&str]) -> (i32, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_photonscope"))
        .args(args)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!stderr.contains("panicked"), "panic: {stderr}");
    (o.status.code().unwrap_or(-1), stderr)
}

#[test]
fn dump_bad_input() {
    let dir = temp_dir("dumpbad");
    let scene = dir.join("scene.json");
    std::fs::write(&scene, GOOD).unwrap();
    let s = scene.to_str().unwrap();
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    let (code, err) = run_cmd(&["dump", s, "--out", o, "--stage", "lighting"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("lighting"));
    for depth in ["0", "99"] {
        let (code, err) = run_cmd(&["dump", s, "--out", o, "--depth", depth]);
        assert_eq!(code, 2, "{err}");
        assert!(err.contains("--depth"), "{err}");
    }
    // A folder that cannot be created: a file is in the way.
    std::fs::write(dir.join("blocker"), b"x").unwrap();
    let (code, err) = run_cmd(&[
        "dump",
        s,
        "--out",
        dir.join("blocker/sub").to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("blocker"), "{err}");
    // The scene has no specular object: the dump works and says the caustic map is empty.
    let (code, err) = run_cmd(&["dump", s, "--out", o]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("caustic map is empty"), "{err}");
    let names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !is_temporary(n)), "{names:?}");
    assert!(
        names.iter().any(|n| n == ".photonscope-output"),
        "{names:?}"
    );
    // The global map's pictures only: an empty map's kd-tree and heatmaps would be blank.
    assert_eq!(names.len(), 15, "14 files and the marker: {names:?}");
    assert!(
        !names.iter().any(|n| n.starts_with("caustic-")),
        "{names:?}"
    );
}

#[test]
fn debugger_bad_input() {
    let dir = temp_dir("dbgbad");
    let scene = dir.join("scene.json");
    std::fs::write(&scene, GOOD).unwrap();
    let s = scene.to_str().unwrap();
    let (code, err) = run_cmd(&["explain", s, "--pixel", "16,3"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("outside the 16x12 image"), "{err}");
    let (code, err) = run_cmd(&["explain", s, "--pixel", "3"]);
    assert_eq!(code, 2, "{err}");
    let (code, err) = run_cmd(&["trace", s, "--photon", "5000"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("emitted 2000 photons"), "{err}");
    let (code, err) = run_cmd(&["trace", s, "--photon", "0", "--map", "caustic"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("no mirror or glass"), "{err}");
    let (code, err) = run_cmd(&["query", s, "--at", "0,0"]);
    assert_eq!(code, 2, "{err}");
    let (code, err) = run_cmd(&["query", s, "--at", "0,0,0", "--normal", "0,0,0"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("zero length"), "{err}");
    let (code, _) = run_cmd(&[
        "query", s, "--at", "0,0.01,0", "--normal", "0,1,0", "--json",
    ]);
    assert_eq!(code, 0);
}

#[test]
fn invalid_radiance_is_counted_and_replayable() {
    // A point light of nearly the largest f32 power a hair above a plane: the direct
    // term right under it overflows to infinity.
    let dir = temp_dir("anomaly");
    let scene = dir.join("hot.json");
    std::fs::write(
        &scene,
        r#"{"camera": {"eye": [0, 1, -1], "look_at": [0, 0, 0], "width": 16, "height": 12},
            "lights": [{"type": "point", "position": [0, 0.0001, 0], "power": [3.3e38, 3.3e38, 3.3e38]}],
            "materials": {"white": {"type": "diffuse", "albedo": [0.7, 0.7, 0.7]}},
            "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "white"}],
            "photons": {"global": 2000, "caustic": 0}}"#,
    )
    .unwrap();
    let out = dir.join("hot.pfm");
    let o = Command::new(env!("CARGO_BIN_EXE_photonscope"))
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success());
    let stdout = String::from_utf8_lossy(&o.stdout);
    let line = stdout
        .lines()
        .find(|l| l.contains("NaN, infinite or negative"))
        .expect("anomaly reported");
    let cmd = line.split("replay the first: ").nth(1).unwrap();
    let args: Vec<&str> = cmd.split_whitespace().skip(1).collect();
    let (code, err) = run_cmd(&args);
    assert_eq!(code, 0, "{cmd}: {err}");
}

// Issue 10: hostile input. Each case: exit code 2, one line naming file:line:col and
// the field as written, no output, no temporary file (checked by `run`).

#[test]
fn duplicate_keys_are_an_error_at_the_second() {
    expect_input_error(
        "dup-width",
        &bad(r#""width": 16"#, r#""width": 16, "width": 20"#),
        &[
            "scene.json:2:",
            "camera.width",
            "repeats a key already given at line 2",
        ],
    );
    expect_input_error(
        "dup-material",
        &bad(
            r#""materials": {"white": {"type": "diffuse", "albedo": [0.7, 0.7, 0.7]}}"#,
            r#""materials": {"white": {"type": "diffuse", "albedo": [7, 0.7, 0.7]}, "white": {"type": "diffuse"}}"#,
        ),
        &["scene.json:4:", "materials.white", "repeats a key"],
    );
}

#[test]
fn values_are_reported_as_written() {
    expect_input_error(
        "tiny-radius",
        &bad(r#""radius": 0.5"#, r#""radius": 1e-50"#),
        &[
            "scene.json:7:57:",
            "objects[1].radius",
            "got 1e-50",
            "too small",
        ],
    );
    // An escaped key is the field it spells, located at its value.
    expect_input_error(
        "escaped-key",
        &bad(r#""radius": 0.5"#, r#""\u0072adius": -1"#),
        &["scene.json:7:62:", "objects[1].radius", "got -1"],
    );
    expect_input_error(
        "huge",
        &bad(r#""radius": 0.5"#, r#""radius": 1e39"#),
        &["objects[1].radius", "1e39 is too large"],
    );
}

#[test]
fn names_with_dots_brackets_and_control_characters() {
    let scene = bad(
        r#""white": {"type": "diffuse", "albedo": [0.7, 0.7, 0.7]}"#,
        r#""a.b[0]": {"type": "diffuse", "albedo": [0.7, 1.5, 0.7]}"#,
    );
    expect_input_error(
        "dotted",
        &scene,
        &[
            "scene.json:4:63:",
            r#"materials["a.b[0]"].albedo[1]"#,
            "got 1.5",
        ],
    );
    let o = run_scene(
        "control",
        &bad(
            r#""material": "white"}"#,
            r#""material": "evil\u001b[2J\nphotonscope: ok"}"#,
        ),
        "out.png",
        &[],
    );
    assert_eq!(o.code, 2, "{}", o.stderr);
    assert_eq!(o.stderr.trim().lines().count(), 1, "{}", o.stderr);
    assert!(
        !o.stderr.trim().chars().any(|c| c.is_control()),
        "{:?}",
        o.stderr
    );
    assert!(
        o.stderr.contains(r#""evil\u001b[2J\nphotonscope: ok""#),
        "{}",
        o.stderr
    );
}

#[test]
fn an_empty_file_is_at_line_1_column_1() {
    expect_input_error("empty", "", &["scene.json:1:1:", "invalid JSON"]);
}

#[test]
fn a_look_at_too_close_to_the_eye_is_named() {
    expect_input_error(
        "lookat",
        &bad(r#""look_at": [0, 0.5, 0]"#, r#""look_at": [1e-45, 1, -4]"#),
        &["scene.json:2:", "camera.look_at", "view direction"],
    );
}

#[test]
fn derived_values_must_be_finite() {
    expect_input_error(
        "area-power",
        &bad(
            r#"{"type": "point", "position": [0, 3, 0], "power": [10, 10, 10]}"#,
            r#"{"type": "area", "corner": [0, 3, 0], "edge_u": [1, 0, 0], "edge_v": [0, 0, 1], "radiance": [3e38, 1, 1]}"#,
        ),
        &["scene.json:3:", "lights[0].radiance", "power"],
    );
    expect_input_error(
        "huge-sphere",
        &bad(
            r#""center": [0, 0.5, 0], "radius": 0.5"#,
            r#""center": [3e38, 0.5, 0], "radius": 3e38"#,
        ),
        &["scene.json:7:", "objects[1]", "overflows"],
    );
    expect_input_error(
        "ior",
        &bad(
            r#""white": {"type": "diffuse", "albedo": [0.7, 0.7, 0.7]}"#,
            r#""white": {"type": "glass", "ior": 1e30}"#,
        ),
        &[
            "scene.json:4:",
            "materials.white.ior",
            "at most 16",
            "got 1e30",
        ],
    );
    // Only a plane, the light at the eye: the scene has no size for a default radius.
    let planes_only = r#"{
  "camera": {"eye": [0, 1, -4], "look_at": [0, 0.5, 0], "width": 16, "height": 12},
  "lights": [{"type": "point", "position": [0, 1, -4], "power": [10, 10, 10]}],
  "materials": {"white": {"type": "diffuse"}},
  "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "white"}],
  "photons": {"global": 100}
}"#;
    expect_input_error(
        "no-size",
        planes_only,
        &["scene.json:6:", "photons.max_radius"],
    );
}

#[test]
fn flags_say_what_is_wrong_with_a_number() {
    let dir = temp_dir("flagnum");
    let scene = dir.join("scene.json");
    std::fs::write(&scene, GOOD).unwrap();
    let o = run(&scene, &dir.join("a.png"), &["--exposure", "1e39"]);
    assert_eq!(o.code, 2);
    assert!(
        o.stderr.contains("too large for a 32-bit number"),
        "{}",
        o.stderr
    );
    assert!(!o.out_exists);
}
