//! Fault injection (issue 10, part 9): a full disk, a read-only folder, an output
//! folder replaced by a file, a rename that fails halfway, SIGINT and SIGTERM during
//! each write phase, and two processes writing the same output. Each test asserts the
//! exit code, that nothing partial or temporary is left, and that the previous output
//! is intact.
//!
//! Faults are injected through PHOTONSCOPE_FAULT (src/output.rs, docs/reliability.md);
//! where the machine allows it (root on Linux), a real full tmpfs and a read-only
//! mount are used too.

use crate::common::temp_dir;
use crate::errors::is_temporary;
use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// A small scene whose dump still has a gather.json of several megabytes (so writes
/// pass the points where a signal is checked) and renders in well under a second.
const SCENE: &str = r#"{
  "camera": {"eye": [0, 1, -4], "look_at": [0, 0.5, 0], "width": 200, "height": 150},
  "lights": [{"type": "point", "position": [0, 3, 0], "power": [10, 10, 10]}],
  "materials": {"white": {"type": "diffuse", "albedo": [0.7, 0.7, 0.7]}},
  "objects": [
    {"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "white"},
    {"type": "sphere", "center": [0, 0.5, 0], "radius": 0.5, "material": "white"}
  ],
  "photons": {"global": 3000, "caustic": 0, "gather": 20}
}"#;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_photonscope"))
}

fn setup(tag: &str) -> (PathBuf, PathBuf) {
    let dir = temp_dir(tag);
    let scene = dir.join("scene.json");
    std::fs::write(&scene, SCENE).unwrap();
    (dir, scene)
}

/// Every file under `dir` (recursively) with its bytes.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.insert(
                    p.strip_prefix(dir).unwrap().to_path_buf(),
                    std::fs::read(&p).unwrap(),
                );
            }
        }
    }
    out
}

fn assert_no_temporaries(dir: &Path) {
    let names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| is_temporary(n))
        .collect();
    assert!(
        names.is_empty(),
        "temporary files left in {}: {names:?}",
        dir.display()
    );
}

fn run(args: &[&str], fault: &str) -> (i32, String) {
    let o = bin()
        .args(args)
        .env("PHOTONSCOPE_FAULT", fault)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert!(!err.contains("panicked"), "panic: {err}");
    (o.status.code().unwrap_or(-1), err)
}

/// A dump made once, to be overwritten (or not) by the run under test.
fn previous_dump(scene: &Path, out: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let (code, err) = run(
        &[
            "dump",
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "-q",
            "--seed",
            "7",
        ],
        "",
    );
    assert_eq!(code, 0, "{err}");
    snapshot(out)
}

#[test]
fn full_disk_keeps_the_previous_output() {
    let (dir, scene) = setup("fault-full");
    let s = scene.to_str().unwrap();
    let out = dir.join("out");
    let before = previous_dump(&scene, &out);
    for after in ["0", "100", "2000000"] {
        let (code, err) = run(
            &["dump", s, "--out", out.to_str().unwrap(), "-q"],
            &format!("write-fail-after={after}"),
        );
        assert_eq!(code, 1, "{err}");
        assert!(err.contains("no space left"), "{err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert_eq!(
            snapshot(&out),
            before,
            "the previous dump changed (failing after {after} bytes)"
        );
        assert_no_temporaries(&dir);
    }
    // A single image the same way.
    let img = dir.join("a.ppm");
    std::fs::write(&img, b"previous").unwrap();
    let (code, err) = run(
        &["render", s, "-o", img.to_str().unwrap(), "-q"],
        "write-fail-after=5000",
    );
    assert_eq!(code, 1, "{err}");
    assert_eq!(std::fs::read(&img).unwrap(), b"previous");
    assert_no_temporaries(&dir);
    // query --out: its pictures appear together or not at all.
    let q = dir.join("q");
    let (code, err) = run(
        &[
            "query",
            s,
            "--at",
            "0,0,0",
            "--out",
            q.to_str().unwrap(),
            "-q",
        ],
        "write-fail-after=10000",
    );
    assert_eq!(code, 1, "{err}");
    assert!(!q.exists(), "a partial picture set was left");
    assert_no_temporaries(&dir);
}

/// Runs `cmd` as root with a freshly mounted tmpfs at `at`, or returns false when the
/// machine does not allow mounting (not root, no Linux, a container without the right).
fn mount_tmpfs(at: &Path, opts: &str) -> bool {
    std::fs::create_dir_all(at).unwrap();
    Command::new("mount")
        .args(["-t", "tmpfs", "-o", opts, "tmpfs"])
        .arg(at)
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

fn unmount(at: &Path) {
    let _ = Command::new("umount").arg(at).status();
}

#[test]
fn a_real_full_disk_and_a_read_only_folder() {
    let (dir, scene) = setup("fault-tmpfs");
    let s = scene.to_str().unwrap();
    let small = dir.join("small");
    if !mount_tmpfs(&small, "size=256k") {
        eprintln!("skipped: cannot mount a tmpfs here (the injected full disk is tested above)");
        return;
    }
    let out = small.join("out");
    let (code, err) = run(&["dump", s, "--out", out.to_str().unwrap(), "-q"], "");
    let left = snapshot(&small);
    let dirs = std::fs::read_dir(&small).unwrap().count();
    unmount(&small);
    assert_eq!(dirs, 0, "a folder was left on the full disk");
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("out"), "{err}");
    assert!(
        left.is_empty(),
        "left on the full disk: {:?}",
        left.keys().collect::<Vec<_>>()
    );

    let ro = dir.join("ro");
    assert!(mount_tmpfs(&ro, "ro,size=64k"));
    let (code, err) = run(
        &["dump", s, "--out", ro.join("out").to_str().unwrap(), "-q"],
        "",
    );
    let (code2, err2) = run(
        &["render", s, "-o", ro.join("a.png").to_str().unwrap(), "-q"],
        "",
    );
    let left = snapshot(&ro);
    unmount(&ro);
    assert_eq!(code, 1, "{err}");
    assert!(err.to_lowercase().contains("read-only"), "{err}");
    assert_eq!(code2, 1, "{err2}");
    assert!(left.is_empty());
}

#[test]
fn an_output_folder_that_is_a_file_is_refused_before_the_run() {
    let (dir, scene) = setup("fault-file");
    let out = dir.join("out");
    std::fs::write(&out, b"not a folder").unwrap();
    let (code, err) = run(
        &[
            "dump",
            scene.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "-q",
        ],
        "",
    );
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("not a folder"), "{err}");
    assert_eq!(std::fs::read(&out).unwrap(), b"not a folder");
    assert_no_temporaries(&dir);
    // A folder of someone else's files is never replaced.
    let mine = dir.join("mine");
    std::fs::create_dir(&mine).unwrap();
    std::fs::write(mine.join("thesis.tex"), b"precious").unwrap();
    let (code, err) = run(
        &[
            "dump",
            scene.to_str().unwrap(),
            "--out",
            mine.to_str().unwrap(),
            "-q",
        ],
        "",
    );
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("did not write"), "{err}");
    assert_eq!(std::fs::read(mine.join("thesis.tex")).unwrap(), b"precious");
}

/// Starts `args` with PHOTONSCOPE_FAULT=`fault`, waits until it says "paused at", runs
/// `during`, and returns the exit code and stderr.
pub(crate) fn paused(args: &[&str], fault: &str, during: impl FnOnce(u32)) -> (i32, String) {
    let mut child = bin()
        .args(args)
        .env("PHOTONSCOPE_FAULT", fault)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut err = BufReader::new(child.stderr.take().unwrap());
    let mut text = String::new();
    let mut line = String::new();
    while err.read_line(&mut line).unwrap() > 0 {
        text.push_str(&line);
        if line.contains("paused at") {
            during(child.id());
            break;
        }
        line.clear();
    }
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut err, &mut rest).unwrap();
    text.push_str(&rest);
    let code = child.wait().unwrap().code().unwrap_or(-1);
    assert!(
        text.contains("paused at"),
        "the run never reached the pause: {text}"
    );
    assert!(!text.contains("panicked"), "{text}");
    (code, text)
}

pub(crate) fn signal(pid: u32, sig: &str) {
    let ok = Command::new("kill")
        .args([sig, &pid.to_string()])
        .status()
        .unwrap();
    assert!(ok.success());
}

#[test]
fn a_rename_that_fails_halfway_restores_the_previous_output() {
    let (dir, scene) = setup("fault-rename");
    let s = scene.to_str().unwrap();
    let out = dir.join("out");
    let before = previous_dump(&scene, &out);
    // Rename 1 sets the previous folder aside, rename 2 moves the new one into place.
    for k in ["1", "2"] {
        let (code, err) = run(
            &["dump", s, "--out", out.to_str().unwrap(), "-q"],
            &format!("rename-fail={k}"),
        );
        assert_eq!(code, 1, "{err}");
        assert!(err.contains("rename failed"), "{err}");
        assert_eq!(snapshot(&out), before, "rename {k}");
        assert_no_temporaries(&dir);
    }
    let img = dir.join("a.png");
    std::fs::write(&img, b"previous").unwrap();
    let (code, err) = run(
        &["render", s, "-o", img.to_str().unwrap(), "-q"],
        "rename-fail=1",
    );
    assert_eq!(code, 1, "{err}");
    assert_eq!(std::fs::read(&img).unwrap(), b"previous");
    assert_no_temporaries(&dir);
}

#[test]
fn sigint_or_sigterm_in_each_write_phase_leaves_everything_as_it_was() {
    let (dir, scene) = setup("fault-signal");
    let s = scene.to_str().unwrap();
    let out = dir.join("out");
    let before = previous_dump(&scene, &out);
    for (phase, sig) in [
        ("write", "-INT"),
        ("commit", "-INT"),
        ("swap", "-INT"),
        ("write", "-TERM"),
    ] {
        let (code, err) = paused(
            &["dump", s, "--out", out.to_str().unwrap(), "-q"],
            &format!("pause={phase}"),
            |pid| signal(pid, sig),
        );
        assert_eq!(code, 130, "{phase} {sig}: {err}");
        assert!(err.contains("interrupted"), "{err}");
        assert_eq!(snapshot(&out), before, "{phase} {sig}");
        assert_no_temporaries(&dir);
    }
    // A single image: interrupted while its bytes are written and before its rename.
    let img = dir.join("a.ppm");
    std::fs::write(&img, b"previous").unwrap();
    for phase in ["write", "rename"] {
        let (code, err) = paused(
            &[
                "render",
                s,
                "-o",
                img.to_str().unwrap(),
                "-q",
                "--width",
                "800",
                "--height",
                "600",
                "--photons",
                "1000",
            ],
            &format!("pause={phase}"),
            |pid| signal(pid, "-INT"),
        );
        assert_eq!(code, 130, "{phase}: {err}");
        assert_eq!(std::fs::read(&img).unwrap(), b"previous");
        assert_no_temporaries(&dir);
    }
}

#[test]
fn sigint_while_computing_writes_nothing() {
    let (dir, scene) = setup("fault-compute");
    let img = dir.join("a.png");
    let child = bin()
        .args([
            "render",
            scene.to_str().unwrap(),
            "-o",
            img.to_str().unwrap(),
            "-q",
            "--photons",
            "2000000",
            "--width",
            "400",
        ])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(400));
    signal(child.id(), "-INT");
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(!img.exists());
    assert_no_temporaries(&dir);
}

#[test]
fn two_processes_writing_the_same_output_leave_one_complete_folder() {
    let (dir, scene) = setup("fault-race");
    let s = scene.to_str().unwrap();
    let out = dir.join("out");
    let o = out.to_str().unwrap();
    previous_dump(&scene, &out);
    let kids: Vec<_> = ["1", "2"]
        .iter()
        .map(|seed| {
            bin()
                .args(["dump", s, "--out", o, "-q", "--seed", seed])
                .stderr(Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    for k in kids {
        let r = k.wait_with_output().unwrap();
        assert_eq!(
            r.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&r.stderr)
        );
    }
    // The folder is one run's complete dump: the manifest lists every file at its size.
    let files = snapshot(&out);
    let manifest: serde_json::Value =
        serde_json::from_slice(&files[Path::new("manifest.json")]).unwrap();
    let seed = manifest["seed"].as_u64().unwrap();
    assert!(seed == 1 || seed == 2, "seed {seed}");
    let listed = manifest["files"].as_array().unwrap();
    assert_eq!(
        files.len(),
        listed.len() + 2,
        "the files, the manifest and the marker"
    );
    for f in listed {
        let name = f["name"].as_str().unwrap();
        assert_eq!(
            files[Path::new(name)].len() as u64,
            f["bytes"].as_u64().unwrap(),
            "{name}"
        );
    }
    assert_no_temporaries(&dir);
}
