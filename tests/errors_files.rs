//! Bad input, around the scene: only regular files are read (no FIFO, device or
//! folder), an OBJ's material library is never opened, the memory budget refuses
//! before allocating, and an invalid scene or a symlink at the output name leaves no
//! half-written output.

use crate::common::temp_dir;
use crate::errors::{bad, run, run_cmd, run_scene, GOOD};
use std::path::PathBuf;
use std::process::Command;

#[test]
fn only_regular_files_are_read() {
    let dir = temp_dir("regular");
    for (name, path) in [("dev", PathBuf::from("/dev/zero")), ("folder", dir.clone())] {
        let o = run(&path, &dir.join("a.png"), &[]);
        assert_eq!(o.code, 2, "{name}: {}", o.stderr);
        assert!(
            o.stderr.contains("not a regular file"),
            "{name}: {}",
            o.stderr
        );
    }
    let big = dir.join("big.json");
    std::fs::write(&big, vec![b' '; (16 << 20) + 1]).unwrap();
    let o = run(&big, &dir.join("a.png"), &[]);
    assert_eq!(o.code, 2, "{}", o.stderr);
    assert!(o.stderr.contains("more than the limit"), "{}", o.stderr);
    // An OBJ path of /dev/zero.
    let o = run_scene(
        "objzero",
        &bad(
            r#"{"type": "sphere", "center": [0, 0.5, 0], "radius": 0.5, "material": "white"}"#,
            r#"{"type": "mesh", "obj": "/dev/zero", "material": "white"}"#,
        ),
        "out.png",
        &[],
    );
    assert_eq!(o.code, 2, "{}", o.stderr);
    assert!(
        o.stderr.contains("objects[1].obj") && o.stderr.contains("not a regular file"),
        "{}",
        o.stderr
    );
}

#[cfg(unix)]
#[test]
fn an_obj_material_library_is_never_opened() {
    let dir = temp_dir("mtllib");
    let fifo = dir.join("mats.mtl");
    let made = Command::new("mkfifo").arg(&fifo).status();
    if !made.is_ok_and(|s| s.success()) {
        eprintln!("skipped: no mkfifo");
        return;
    }
    std::fs::write(
        dir.join("tri.obj"),
        "mtllib mats.mtl\nmtllib /dev/zero\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl x\nf 1 2 3\n",
    )
    .unwrap();
    let scene = dir.join("scene.json");
    std::fs::write(
        &scene,
        bad(
            r#"{"type": "sphere", "center": [0, 0.5, 0], "radius": 0.5, "material": "white"}"#,
            r#"{"type": "mesh", "obj": "tri.obj", "material": "white"}"#,
        ),
    )
    .unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_photonscope"))
        .args(["render", scene.to_str().unwrap(), "-o"])
        .arg(dir.join("a.png"))
        .arg("-q")
        .spawn()
        .unwrap();
    // Opening the FIFO would block forever: give the run a generous deadline.
    let t = std::time::Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if t.elapsed().as_secs() > 60 {
            let _ = child.kill();
            panic!("the run hung: it opened the OBJ's mtllib");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    assert!(status.success());
    assert!(dir.join("a.png").exists());
}

#[test]
fn the_memory_budget_refuses_before_allocating() {
    let dir = temp_dir("budget");
    let scene = dir.join("scene.json");
    std::fs::write(&scene, GOOD).unwrap();
    let o = run(
        &scene,
        &dir.join("a.png"),
        &[
            "--width",
            "16384",
            "--height",
            "16384",
            "--max-memory",
            "1G",
        ],
    );
    assert_eq!(o.code, 2, "{}", o.stderr);
    for n in [
        "16384x16384",
        // 21 bytes a pixel: the frame, the eye pass and the PNG encoder (issue 28).
        "5.2 GiB",
        "1.0 GiB",
        "--max-memory",
        "--width",
    ] {
        assert!(o.stderr.contains(n), "`{n}` not in {}", o.stderr);
    }
    // A closed white sphere around the light stores each photon many times: the photon
    // pass stops at the budget's limit and says which flag to change.
    let closed = bad(
        r#""center": [0, 0.5, 0], "radius": 0.5, "material": "white""#,
        r#""center": [0, 1, -3], "radius": 10, "material": "white""#,
    )
    .replace("[0.7, 0.7, 0.7]", "[0.95, 0.95, 0.95]");
    let o = run_scene("closed", &closed, "out.png", &["--max-memory", "2M"]);
    assert_eq!(o.code, 2, "{}", o.stderr);
    for n in ["global photon pass", "--photons", "--max-memory"] {
        assert!(o.stderr.contains(n), "`{n}` not in {}", o.stderr);
    }
    assert!(!o.out_exists);
    // The same run with room enough renders.
    let o = run_scene("closed-ok", &closed, "out.png", &["--max-memory", "200M"]);
    assert_eq!(o.code, 0, "{}", o.stderr);
}

#[test]
fn an_invalid_scene_creates_no_output_folder() {
    let dir = temp_dir("nofolder");
    let scene = dir.join("scene.json");
    std::fs::write(&scene, bad(r#""radius": 0.5"#, r#""radius": -1"#)).unwrap();
    for cmd in [
        &["dump", "--out"][..],
        &["query", "--at", "0,0,0", "--out"][..],
    ] {
        let out = dir.join("out");
        let (code, err) = run_cmd(
            &[
                &[cmd[0], scene.to_str().unwrap()],
                &cmd[1..],
                &[out.to_str().unwrap()],
            ]
            .concat(),
        );
        assert_eq!(code, 2, "{err}");
        assert!(
            !out.exists(),
            "{cmd:?} created its folder for an invalid scene"
        );
    }
}

#[cfg(unix)]
#[test]
fn a_symlink_at_the_output_name_is_replaced_not_followed() {
    let dir = temp_dir("symlink");
    let scene = dir.join("scene.json");
    std::fs::write(&scene, GOOD).unwrap();
    let victim = dir.join("victim.txt");
    std::fs::write(&victim, b"do not touch").unwrap();
    let out = dir.join("out.png");
    std::os::unix::fs::symlink(&victim, &out).unwrap();
    let o = run(&scene, &out, &[]);
    assert_eq!(o.code, 0, "{}", o.stderr);
    assert_eq!(std::fs::read(&victim).unwrap(), b"do not touch");
    assert!(!std::fs::symlink_metadata(&out)
        .unwrap()
        .file_type()
        .is_symlink());
}
