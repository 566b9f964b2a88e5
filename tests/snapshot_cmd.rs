//! `photonscope snapshot SCENE --dir DIR [--check]` (issue 31, part 7): a snapshot of
//! the user's own scene, checked field by field within the estimator's noise. A copy of
//! the Cornell box with few photons is recorded small, checked unchanged (exit 0, with
//! any thread count, and with another seed: the tolerances hold), and checked after
//! each of three edits of the scene file (exit 3, naming the fields, with diff
//! pictures); a broken snapshot is bad input (exit 2).

use crate::check::bin;
use crate::common::{repo, temp_dir};
use std::path::{Path, PathBuf};

/// The Cornell box with 4,000 photons, as a scene file of its own in `dir`, edited by
/// replacing `from` with `to` (which must occur).
fn scene(dir: &Path, name: &str, edit: Option<(&str, &str)>) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("scenes/cornell.json")).unwrap();
    let mut text = text.replace("\"global\": 200000", "\"global\": 4000");
    if let Some((from, to)) = edit {
        assert!(text.contains(from), "{from}");
        text = text.replace(from, to);
    }
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

const SMALL: [&str; 6] = ["--width", "48", "--height", "48", "--final-gather", "0"];

fn record(scene: &Path, snap: &Path) {
    let mut args = vec![
        "snapshot",
        scene.to_str().unwrap(),
        "--dir",
        snap.to_str().unwrap(),
        "-q",
    ];
    args.extend(SMALL);
    let (code, out, err) = bin(&args);
    assert_eq!(code, 0, "{out}{err}");
}

fn check(scene: &Path, snap: &Path, extra: &[&str]) -> (i32, String, String) {
    let mut args = vec![
        "snapshot",
        scene.to_str().unwrap(),
        "--dir",
        snap.to_str().unwrap(),
        "--check",
        "-q",
    ];
    args.extend(extra);
    bin(&args)
}

/// The report's lines that are beyond their tolerance.
fn beyond(report: &str) -> Vec<&str> {
    report.lines().filter(|l| l.starts_with("BEYOND")).collect()
}

#[test]
fn an_unchanged_scene_passes_with_any_thread_count_and_another_seed() {
    let tmp = temp_dir("snapshot-same");
    let s = scene(&tmp, "box.json", None);
    let snap = tmp.join("snap");
    record(&s, &snap);
    let manifest_text = std::fs::read_to_string(snap.join("manifest.json")).unwrap();
    crate::schema::assert_valid_text("snapshot-manifest.schema.json", &manifest_text);
    let manifest: serde_json::Value = serde_json::from_str(&manifest_text).unwrap();
    assert_eq!(manifest["scene"]["file"], "box.json");
    assert_eq!(manifest["flags"]["width"], "48");
    assert_eq!(manifest["settings"]["photons"]["global"], 4000);
    let kinds: Vec<(&str, &str)> = manifest["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| (f["name"].as_str().unwrap(), f["kind"].as_str().unwrap()))
        .collect();
    assert!(kinds.contains(&("gather.json", "stage")), "{kinds:?}");
    assert!(kinds.contains(&("render.png", "picture")), "{kinds:?}");
    assert!(
        kinds.contains(&("dump-manifest.json", "pictures-manifest")),
        "{kinds:?}"
    );
    for (name, _) in &kinds {
        assert!(snap.join(name).is_file(), "{name}");
    }
    for threads in ["1", "2"] {
        let (code, out, err) = check(&s, &snap, &["--threads", threads]);
        assert_eq!(code, 0, "{out}{err}");
        assert!(out.contains("same        scene box.json"), "{out}");
        assert!(
            out.ends_with("0 fields or pictures differ, 0 beyond their tolerance: PASS\n"),
            "{out}"
        );
        let written: Vec<_> = std::fs::read_dir(snap.join("diff"))
            .unwrap()
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| !n.starts_with('.'))
            .collect();
        assert_eq!(written, ["report.txt"]);
    }
    let (code, json, err) = check(&s, &snap, &["--json"]);
    assert_eq!(code, 0, "{err}");
    crate::schema::assert_valid_text("snapshot-report.schema.json", &json);
    // Another seed draws other photons: every number moves, within the noise.
    for seed in ["2", "3"] {
        let (code, out, err) = check(&s, &snap, &["--seed", seed]);
        assert_eq!(code, 0, "seed {seed}: {out}{err}");
        assert!(
            out.contains("not judged  manifest.json settings.photons.seed"),
            "{out}"
        );
        assert!(
            out.contains("within      gather.json global.estimate[i][i]"),
            "{out}"
        );
        assert!(out.contains("within      picture render.png"), "{out}");
    }
    let _ = std::fs::remove_dir_all(&tmp);
}

/// Records the box, edits a copy with `edit`, checks: exit 3 and the report.
fn edited(tag: &str, edit: (&str, &str)) -> (String, PathBuf, PathBuf) {
    let tmp = temp_dir(&format!("snapshot-{tag}"));
    let s = scene(&tmp, "box.json", None);
    let snap = tmp.join("snap");
    record(&s, &snap);
    scene(&tmp, "box.json", Some(edit));
    let (code, out, err) = check(&s, &snap, &[]);
    assert_eq!(code, 3, "{out}{err}");
    assert!(err.contains("differs from the snapshot"), "{err}");
    assert!(out.contains("scene box.json: its bytes changed"), "{out}");
    assert!(out.ends_with(": FAIL\n"), "{out}");
    let (code, json, _) = check(&s, &snap, &["--json"]);
    assert_eq!(code, 3);
    crate::schema::assert_valid_text("snapshot-report.schema.json", &json);
    (out, snap, tmp)
}

/// Every picture the report says changed has its diff picture: recorded, new and their
/// difference side by side.
fn diff_pictures_written(out: &str, snap: &Path) -> usize {
    let mut n = 0;
    for line in out.lines().filter(|l| l.contains(" picture ")) {
        let name = line
            .split(" picture ")
            .nth(1)
            .unwrap()
            .split([':', ' '])
            .next()
            .unwrap();
        let diff = image::open(snap.join("diff").join(name)).unwrap().to_rgb8();
        let recorded = image::open(snap.join(name)).unwrap().to_rgb8();
        assert!(diff.width() > 3 * recorded.width(), "{name}");
        n += 1;
    }
    n
}

#[test]
fn more_photons_in_the_scene_file_are_named() {
    let (out, snap, tmp) = edited("photons", ("\"global\": 4000", "\"global\": 16000"));
    let b = beyond(&out);
    assert!(
        b.iter()
            .any(|l| l.contains("manifest.json settings.photons.global: recorded 4000, new 16000")),
        "{out}"
    );
    assert!(
        b.iter()
            .any(|l| l.contains("photons.json global.emitted: recorded 4000, new 16000")),
        "{out}"
    );
    assert!(
        b.iter().any(|l| l.contains("photons.json global.stored:")),
        "{out}"
    );
    assert!(diff_pictures_written(&out, &snap) >= 5, "{out}");
    let _ = std::fs::remove_dir_all(&tmp);
}

#[test]
fn a_wall_colour_is_caught_in_the_results() {
    // The red wall turned blue: no setting changes, the photons' power and the
    // pixels do.
    let (out, snap, tmp) = edited("wall", ("[0.63, 0.065, 0.05]", "[0.05, 0.065, 0.63]"));
    let b = beyond(&out);
    assert!(!b.iter().any(|l| l.contains("settings.")), "{out}");
    assert!(
        b.iter()
            .any(|l| l.contains("photons.json global.stored_power[i]")),
        "{out}"
    );
    assert!(out.contains("gather.json global.estimate[i][i]"), "{out}");
    assert!(diff_pictures_written(&out, &snap) >= 5, "{out}");
    let _ = std::fs::remove_dir_all(&tmp);
}

#[test]
fn a_moved_light_is_caught_in_the_results() {
    let (out, snap, tmp) = edited("light", ("[343, 548.7, 227]", "[243, 548.7, 127]"));
    let b = beyond(&out);
    assert!(!b.iter().any(|l| l.contains("settings.")), "{out}");
    // The light's own pixels moved, and its photons start elsewhere.
    assert!(b.iter().any(|l| l.contains("gather.json hit[i]")), "{out}");
    assert!(
        b.iter()
            .any(|l| l.contains("photons.json global.stored_power[i]")),
        "{out}"
    );
    assert!(out.contains("picture render.png"), "{out}");
    assert!(diff_pictures_written(&out, &snap) >= 5, "{out}");
    let _ = std::fs::remove_dir_all(&tmp);
}

#[test]
fn a_broken_snapshot_is_bad_input_naming_the_file_and_field() {
    let tmp = temp_dir("snapshot-broken");
    let s = scene(&tmp, "box.json", None);
    let snap = tmp.join("snap");
    record(&s, &snap);
    let m = snap.join("manifest.json");
    let text = std::fs::read_to_string(&m).unwrap();
    let first = |kind: &str| {
        text.lines()
            .position(|l| l.contains(&format!("\"kind\": \"{kind}\"")))
            .unwrap()
    };
    // A hand-corrupted kind.
    let line = first("picture");
    std::fs::write(
        &m,
        text.replacen("\"kind\": \"picture\"", "\"kind\": \"pictur\"", 1),
    )
    .unwrap();
    let (code, out, err) = check(&s, &snap, &[]);
    assert_eq!(code, 2, "{out}{err}");
    assert!(
        err.contains(&format!("manifest.json:{}:", line + 1)),
        "{err}"
    );
    assert!(
        err.contains("files[")
            && err
                .contains("].kind: must be one of stage, picture, pictures-manifest, got `pictur`"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
    // A file name that leaves the folder.
    std::fs::write(
        &m,
        text.replacen("\"name\": \"photons.json\"", "\"name\": \"../box.json\"", 1),
    )
    .unwrap();
    let (code, _, err) = check(&s, &snap, &[]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("].name: must be a plain file name of the folder"),
        "{err}"
    );
    // A flag out of its range.
    std::fs::write(
        &m,
        text.replacen("\"width\": \"48\"", "\"width\": \"0\"", 1),
    )
    .unwrap();
    let (code, _, err) = check(&s, &snap, &[]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("manifest.json: flags.width: 0 is not in"),
        "{err}"
    );
    // Not JSON.
    std::fs::write(&m, &text[..text.len() / 2]).unwrap();
    let (code, _, err) = check(&s, &snap, &[]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("manifest.json:") && err.contains("not a snapshot manifest: not JSON"),
        "{err}"
    );
    // A stage file gone.
    std::fs::write(&m, &text).unwrap();
    std::fs::remove_file(snap.join("kdtree.json")).unwrap();
    let (code, _, err) = check(&s, &snap, &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("kdtree.json: missing"), "{err}");
    // A report folder that would replace the snapshot.
    let (code, _, err) = check(&s, &snap, &["--out", snap.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("would replace the snapshot"), "{err}");
    assert!(snap.join("manifest.json").is_file());
    // No snapshot there at all; a folder that is not one.
    let (code, _, err) = check(&s, &tmp.join("nothing"), &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("no such snapshot folder"), "{err}");
    let (code, _, err) = check(&s, &tmp, &[]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("not a snapshot: the folder has no manifest.json"),
        "{err}"
    );
    // An unreadable scene.
    let (code, _, err) = check(&tmp.join("gone.json"), &snap, &[]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("gone.json"), "{err}");
    let _ = std::fs::remove_dir_all(&tmp);
}
