//! photonscope check's cache of its own renders (issue 29, part 5): a second check of
//! the same settings renders nothing and gives the same report; any change of a setting
//! or of the scene's content renders again; two runs at once both succeed and agree; a
//! damaged entry is rendered again, never trusted.

use crate::common::{cli, repo, temp_dir};

/// seed.json at 32×24 with few photons and 4 seeds: a check of a few seconds.
const SMALL: [&str; 14] = [
    "--method",
    "seed",
    "--width",
    "32",
    "--height",
    "24",
    "--photons",
    "20000",
    "--gather",
    "50",
    "--final-gather",
    "0",
    "--seeds",
    "8",
];

/// A scene, a correct image and a half-bright one in a fresh folder.
fn setup(tag: &str) -> std::path::PathBuf {
    let dir = temp_dir(tag);
    std::fs::copy(repo().join("scenes/seed.json"), dir.join("s.json")).unwrap();
    let mut args = vec!["render", "s.json", "-q", "--seed", "9", "-o", "good.pfm"];
    args.extend(&SMALL[..12]);
    let o = cli().args(&args).current_dir(&dir).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let f = photonscope::read_image(&dir.join("good.pfm"), 1.0)
        .unwrap()
        .frame;
    let mut half = f.clone();
    for p in &mut half.pixels {
        *p *= 0.5;
    }
    photonscope::write_image(&dir.join("half.pfm"), &half, 1.0).unwrap();
    dir
}

/// `check` in `dir` with `extra` flags: exit code, stdout, stderr.
fn check(dir: &std::path::Path, image: &str, extra: &[&str]) -> (i32, String, String) {
    let mut args = vec!["check", "s.json", image, "--json"];
    // --seeds 8 unless `extra` gives its own.
    let n = if extra.contains(&"--seeds") { 12 } else { 14 };
    args.extend(&SMALL[..n]);
    args.extend(extra);
    let o = cli().args(&args).current_dir(dir).output().unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).to_string(),
        String::from_utf8_lossy(&o.stderr).to_string(),
    )
}

fn entries(cache: &std::path::Path) -> Vec<std::path::PathBuf> {
    let mut v: Vec<_> = std::fs::read_dir(cache)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "frame"))
        .collect();
    v.sort();
    v
}

/// The second check of the same settings (another tolerance, another image) reads
/// every frame from the cache, the diagnosis's too, and gives the report the fresh
/// renders gave, byte for byte; --no-cache renders afresh, to the same report.
#[test]
fn a_second_check_renders_nothing_and_gives_the_same_report() {
    let dir = setup("check-cache-again");
    let (code, first, err) = check(&dir, "half.pfm", &["--cache", "c"]);
    assert_eq!(code, 3, "{err}");
    assert!(
        err.contains("8 reference seeds rendered and kept in the cache c"),
        "{err}"
    );
    assert!(err.contains("diagnosis renders rendered and kept"), "{err}");
    let kept = entries(&dir.join("c")).len();
    assert!(kept > 8, "{kept}");
    let (code, second, err) = check(&dir, "half.pfm", &["--cache", "c"]);
    assert_eq!(code, 3, "{err}");
    assert!(
        err.contains("8 reference seeds read from the cache c"),
        "{err}"
    );
    assert!(
        err.contains("diagnosis renders read from the cache c"),
        "{err}"
    );
    assert!(!err.contains("rendered"), "{err}");
    assert_eq!(first, second, "a cached check's report differs");
    assert_eq!(entries(&dir.join("c")).len(), kept);
    let (code, fresh, err) = check(&dir, "half.pfm", &["--no-cache"]);
    assert_eq!(code, 3, "{err}");
    assert!(!err.contains("cache"), "{err}");
    assert_eq!(first, fresh, "the fresh report differs from the cached one");
    // Another student and another tolerance: still nothing rendered.
    let (code, _, err) = check(&dir, "good.pfm", &["--cache", "c", "--tolerance", "0.1"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("8 reference seeds read from the cache c"),
        "{err}"
    );
    // Beside the --out folder by default, not inside it (it is replaced whole).
    let (code, _, err) = check(&dir, "good.pfm", &["--out", "figs"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("rendered and kept in the cache ./.photonscope-cache"),
        "{err}"
    );
    let (_, _, err) = check(&dir, "good.pfm", &["--out", "figs"]);
    assert!(
        err.contains("8 reference seeds read from the cache"),
        "{err}"
    );
    assert!(dir.join("figs/check.png").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

/// A setting that changes the render, or the scene file's content, renders again.
#[test]
fn a_changed_setting_or_scene_renders_again() {
    let dir = setup("check-cache-change");
    let (_, _, err) = check(&dir, "good.pfm", &["--cache", "c"]);
    assert!(err.contains("8 reference seeds rendered"), "{err}");
    let (_, _, err) = check(&dir, "good.pfm", &["--cache", "c", "--radius", "30"]);
    assert!(err.contains("8 reference seeds rendered"), "{err}");
    let (_, _, err) = check(&dir, "good.pfm", &["--cache", "c", "--seeds", "9"]);
    assert!(
        err.contains("8 reference seeds read from the cache c, 1 rendered"),
        "{err}"
    );
    let text = std::fs::read_to_string(dir.join("s.json")).unwrap();
    let changed = text.replacen("0.", "0.0", 1);
    assert_ne!(text, changed);
    std::fs::write(dir.join("s.json"), changed).unwrap();
    let (_, _, err) = check(&dir, "good.pfm", &["--cache", "c"]);
    assert!(err.contains("8 reference seeds rendered"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Two checks at once with an empty cache both succeed with the same report, and the
/// cache they leave is whole: a third check reads everything.
#[test]
fn two_checks_at_once_both_succeed_and_agree() {
    let dir = setup("check-cache-concurrent");
    let spawn = || {
        let mut args = vec!["check", "s.json", "half.pfm", "--json", "--cache", "c"];
        args.extend(SMALL);
        cli()
            .args(&args)
            .current_dir(&dir)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (a, b) = (spawn(), spawn());
    let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    assert_eq!(
        a.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&a.stderr)
    );
    assert_eq!(
        b.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&b.stderr)
    );
    assert_eq!(a.stdout, b.stdout);
    let (_, third, err) = check(&dir, "half.pfm", &["--cache", "c"]);
    assert!(!err.contains("rendered"), "{err}");
    assert_eq!(third.as_bytes(), &a.stdout[..]);
    // No temporary file is left behind.
    let names: Vec<_> = std::fs::read_dir(dir.join("c")).unwrap().collect();
    assert_eq!(names.len(), entries(&dir.join("c")).len());
    let _ = std::fs::remove_dir_all(&dir);
}

/// An entry with a flipped byte and a truncated one are rendered again and replaced;
/// the report is the same.
#[test]
fn a_damaged_entry_is_rendered_again() {
    let dir = setup("check-cache-damaged");
    let (_, first, _) = check(&dir, "good.pfm", &["--cache", "c"]);
    let e = entries(&dir.join("c"));
    assert_eq!(e.len(), 8);
    let mut bytes = std::fs::read(&e[0]).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 1;
    std::fs::write(&e[0], &bytes).unwrap();
    let bytes = std::fs::read(&e[1]).unwrap();
    std::fs::write(&e[1], &bytes[..bytes.len() - 7]).unwrap();
    let (_, second, err) = check(&dir, "good.pfm", &["--cache", "c"]);
    assert!(
        err.contains("6 reference seeds read from the cache c, 2 rendered and kept there; 2 damaged entries were rendered again"),
        "{err}"
    );
    assert_eq!(first, second);
    let (_, _, err) = check(&dir, "good.pfm", &["--cache", "c"]);
    assert!(
        err.contains("8 reference seeds read from the cache c"),
        "{err}"
    );
    // A cache path that is a file: one message, exit 2.
    std::fs::write(dir.join("f"), b"x").unwrap();
    let (code, out, err) = check(&dir, "good.pfm", &["--cache", "f"]);
    assert_eq!(code, 2, "{out}{err}");
    assert!(
        err.contains("f: the cache must be a folder") && err.lines().count() == 1,
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
