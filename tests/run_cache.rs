//! The run cache (issue 31, part 3): a run computed once is read back bit for bit by
//! every command, a damaged entry is computed again, two runs at once both succeed,
//! and `trace --stored` answers many photons from one run.
//!
//! No test times anything: whether an answer came from the cache is seen in the
//! folder (an entry read is not written again: its file keeps its inode) and in
//! render's summary, which says which parts it read.

use crate::common::{cli, repo, temp_dir};
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};

/// The Cornell box at a size that runs in a moment, with final gathering through the
/// irradiance cache (the defaults' method).
const SMALL: [&str; 6] = ["--width", "48", "--height", "48", "--photons", "20000"];

fn scene() -> String {
    repo().join("scenes/cornell.json").display().to_string()
}

/// Runs photonscope with `args` then the small settings; (exit code, stdout, stderr).
fn run(args: &[&str]) -> (i32, Vec<u8>, String) {
    let o = cli().args(args).args(SMALL).output().unwrap();
    (
        o.status.code().unwrap_or(-1),
        o.stdout,
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// Runs photonscope and insists on success; its stdout.
fn ok(args: &[&str]) -> Vec<u8> {
    let (code, out, err) = run(args);
    assert_eq!(code, 0, "{args:?} failed: {err}");
    out
}

/// The cache's entries: (file name, inode), sorted.
fn entries(dir: &Path) -> Vec<(String, u64)> {
    let mut v: Vec<(String, u64)> = std::fs::read_dir(dir)
        .map(|rd| {
            rd.flatten()
                .filter(|e| !e.file_name().to_string_lossy().starts_with('.'))
                .map(|e| {
                    (
                        e.file_name().to_string_lossy().into_owned(),
                        e.metadata().unwrap().ino(),
                    )
                })
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

fn with_ext(dir: &Path, ext: &str) -> Vec<PathBuf> {
    entries(dir)
        .into_iter()
        .map(|(n, _)| dir.join(n))
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .collect()
}

/// A second explain of the same settings reads the maps and the irradiance cache (their
/// entries are not written again) and prints the very bytes of the first and of a run
/// with --no-cache; another setting is another entry.
#[test]
fn a_second_explain_reads_the_run_cache_and_answers_the_same_bytes() {
    let dir = temp_dir("run-cache-explain");
    let c = dir.join("c");
    let c = c.to_str().unwrap();
    let s = scene();
    let explain = ["explain", &s, "--pixel", "20,30", "--json", "--cache", c];
    let first = ok(&explain);
    let made = entries(Path::new(c));
    let kinds: Vec<&str> = made
        .iter()
        .map(|(n, _)| n.rsplit('.').next().unwrap())
        .collect();
    assert_eq!(kinds.len(), 2, "{made:?}");
    assert!(
        kinds.contains(&"maps") && kinds.contains(&"cache"),
        "{made:?}"
    );
    let second = ok(&explain);
    assert_eq!(first, second, "explain from the run cache differs");
    assert_eq!(
        entries(Path::new(c)),
        made,
        "a cached run was written again"
    );
    let fresh = ok(&["explain", &s, "--pixel", "20,30", "--json", "--no-cache"]);
    assert_eq!(
        first, fresh,
        "explain --no-cache differs from the cached one"
    );
    // The text too.
    let text = ok(&["explain", &s, "--pixel", "20,30", "--cache", c]);
    let text_fresh = ok(&["explain", &s, "--pixel", "20,30", "--no-cache"]);
    assert_eq!(text, text_fresh);
    // Another seed is another run.
    ok(&[
        "explain", &s, "--pixel", "20,30", "--json", "--cache", c, "--seed", "9",
    ]);
    assert_eq!(entries(Path::new(c)).len(), 4);
}

/// render writes the same .pfm and PNG from the cache as afresh; after an explain it
/// reads the explain's maps and irradiance cache (dropping the traced photons), and a
/// second render reads its frame too, and says so.
#[test]
fn render_from_the_run_cache_writes_the_same_image_and_says_so() {
    let dir = temp_dir("run-cache-render");
    let c = dir.join("c");
    let c = c.to_str().unwrap();
    let s = scene();
    let out = |name: &str| dir.join(name).display().to_string();
    ok(&["render", &s, "-o", &out("fresh.pfm"), "--no-cache"]);
    ok(&["explain", &s, "--pixel", "1,1", "--cache", c]);
    let first = String::from_utf8(ok(&["render", &s, "-o", &out("a.pfm"), "--cache", c])).unwrap();
    assert!(
        first.contains("run cache: photon maps, irradiance cache read from"),
        "{first}"
    );
    assert!(
        first.contains("photon maps read from the run cache"),
        "{first}"
    );
    let second = String::from_utf8(ok(&["render", &s, "-o", &out("b.pfm"), "--cache", c])).unwrap();
    assert!(
        second.contains("run cache: photon maps, irradiance cache, frame read from"),
        "{second}"
    );
    // The fresh times are not claimed: the stages' rows name the cache instead.
    assert!(!second.contains("global photon tracing"), "{second}");
    let bytes = |n: &str| std::fs::read(dir.join(n)).unwrap();
    assert_eq!(bytes("fresh.pfm"), bytes("a.pfm"));
    assert_eq!(bytes("fresh.pfm"), bytes("b.pfm"));
    ok(&["render", &s, "-o", &out("fresh.png"), "--no-cache"]);
    ok(&["render", &s, "-o", &out("cached.png"), "--cache", c]);
    assert_eq!(bytes("fresh.png"), bytes("cached.png"));
    // Without final gathering the method reads the maps directly: no irradiance cache.
    let (d0, d1) = (out("d0.pfm"), out("d1.pfm"));
    ok(&["render", &s, "-o", &d0, "--no-cache", "--final-gather", "0"]);
    let b = ["render", &s, "-o", &d1, "--cache", c, "--final-gather", "0"];
    ok(&b);
    ok(&b);
    assert_eq!(bytes("d0.pfm"), bytes("d1.pfm"));
}

/// dump's files, query's and trace's JSON are the same bytes from the cache as afresh.
#[test]
fn dump_query_and_trace_from_the_run_cache_are_the_same_bytes() {
    let dir = temp_dir("run-cache-dump");
    let c = dir.join("c");
    let c = c.to_str().unwrap();
    let s = scene();
    let d = |n: &str| dir.join(n).display().to_string();
    ok(&["dump", &s, "--out", &d("fresh"), "--no-cache", "--quiet"]);
    ok(&["dump", &s, "--out", &d("first"), "--cache", c, "--quiet"]);
    let made = entries(Path::new(c));
    ok(&["dump", &s, "--out", &d("second"), "--cache", c, "--quiet"]);
    assert_eq!(
        entries(Path::new(c)),
        made,
        "a cached run was written again"
    );
    let mut names: Vec<String> = std::fs::read_dir(dir.join("fresh"))
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert!(names.len() > 5, "{names:?}");
    for n in &names {
        let f = std::fs::read(dir.join("fresh").join(n)).unwrap();
        for other in ["first", "second"] {
            assert!(
                f == std::fs::read(dir.join(other).join(n)).unwrap(),
                "{other}/{n} differs from the fresh dump's"
            );
        }
    }
    for args in [
        vec!["query", s.as_str(), "--pixel", "20,30", "--json"],
        vec!["query", s.as_str(), "--at", "0,0,0", "--json"],
        vec!["trace", s.as_str(), "--photon", "7", "--json"],
        vec!["trace", s.as_str(), "--stored", "5", "--json"],
        vec!["trace", s.as_str(), "--range", "0..50", "--json"],
    ] {
        let fresh = ok(&[args.clone(), vec!["--no-cache"]].concat());
        let first = ok(&[args.clone(), vec!["--cache", c]].concat());
        let second = ok(&[args.clone(), vec!["--cache", c]].concat());
        assert_eq!(fresh, first, "{args:?}");
        assert_eq!(fresh, second, "{args:?}");
    }
}

/// `trace --stored 3,17,40..45` answers each photon as `trace --stored I` does, in the
/// order asked, from one run, as JSON and as text.
#[test]
fn trace_stored_answers_many_photons_in_one_call() {
    let dir = temp_dir("run-cache-batch");
    let c = dir.join("c");
    let c = c.to_str().unwrap();
    let s = scene();
    let out = ok(&[
        "trace",
        &s,
        "--stored",
        "3,17,40..45",
        "--json",
        "--cache",
        c,
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out).unwrap();
    let asked = [3u32, 17, 40, 41, 42, 43, 44];
    assert_eq!(v["stored"], serde_json::json!(asked));
    let lives = v["lives"].as_array().unwrap();
    assert_eq!(lives.len(), asked.len());
    for (k, i) in asked.iter().enumerate() {
        let one = ok(&[
            "trace",
            &s,
            "--stored",
            &i.to_string(),
            "--json",
            "--cache",
            c,
        ]);
        let one: serde_json::Value = serde_json::from_slice(&one).unwrap();
        assert_eq!(lives[k], one, "photon {i} of the batch");
    }
    let text = String::from_utf8(ok(&["trace", &s, "--stored", "3,17", "--cache", c])).unwrap();
    let single = String::from_utf8(ok(&["trace", &s, "--stored", "17", "--cache", c])).unwrap();
    assert!(text.starts_with("stored photon 3:\n"), "{text}");
    assert!(
        text.contains(&format!("\nstored photon 17:\n{single}")),
        "{text}"
    );
    // Refused: an index past the map, a bad list, a batch with --out.
    let (code, _, err) = run(&["trace", &s, "--stored", "3,99999999", "--cache", c]);
    assert_eq!(code, 2, "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    let (code, _, err) = run(&["trace", &s, "--stored", "3,x", "--cache", c]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("`x` is not a photon index"), "{err}");
    let d = dir.join("pics").display().to_string();
    let (code, _, err) = run(&["trace", &s, "--stored", "3,4", "--out", &d, "--cache", c]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("trace --out draws one photon's path"), "{err}");
}

/// A truncated or corrupted entry is computed again, without a crash and to the same
/// bytes, and replaced by a whole one; a cache that is a file is one message, exit 2.
#[test]
fn a_damaged_entry_is_computed_again() {
    let dir = temp_dir("run-cache-damaged");
    let c = dir.join("c");
    let cs = c.to_str().unwrap();
    let s = scene();
    let explain = ["explain", &s, "--pixel", "20,30", "--json", "--cache", cs];
    let first = ok(&explain);
    let maps = with_ext(&c, "maps").pop().unwrap();
    let cache = with_ext(&c, "cache").pop().unwrap();
    let len = std::fs::metadata(&maps).unwrap().len();
    std::fs::OpenOptions::new()
        .write(true)
        .open(&maps)
        .unwrap()
        .set_len(len / 2)
        .unwrap();
    let mut b = std::fs::read(&cache).unwrap();
    let mid = b.len() / 2;
    b[mid] ^= 0x40;
    std::fs::write(&cache, b).unwrap();
    assert_eq!(ok(&explain), first, "a recomputed run differs");
    assert_eq!(
        std::fs::metadata(&maps).unwrap().len(),
        len,
        "not replaced whole"
    );
    let whole = entries(&c);
    assert_eq!(ok(&explain), first);
    assert_eq!(
        entries(&c),
        whole,
        "the replaced entries were not read back"
    );
    // An entry of another format (the magic's version) is not trusted either.
    let mut b = std::fs::read(&maps).unwrap();
    b[8] ^= 1;
    std::fs::write(&maps, b).unwrap();
    assert_eq!(ok(&explain), first);
    let f = dir.join("f");
    std::fs::write(&f, "x").unwrap();
    let (code, _, err) = run(&[
        "explain",
        &s,
        "--pixel",
        "1,1",
        "--cache",
        f.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("the cache must be a folder") && err.lines().count() == 1,
        "{err}"
    );
}

/// Two runs of the same settings at once with an empty cache both succeed with the
/// same answer, and the entries they leave are whole: a third run reads them.
#[test]
fn two_runs_at_once_both_succeed() {
    let dir = temp_dir("run-cache-concurrent");
    let c = dir.join("c");
    let cs = c.to_str().unwrap().to_string();
    let s = scene();
    let spawn = || {
        cli()
            .args(["explain", &s, "--pixel", "20,30", "--json", "--cache", &cs])
            .args(SMALL)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap()
    };
    let (a, b) = (spawn(), spawn());
    let (a, b) = (a.wait_with_output().unwrap(), b.wait_with_output().unwrap());
    assert!(a.status.success() && b.status.success(), "{a:?} {b:?}");
    assert_eq!(a.stdout, b.stdout);
    let made = entries(&c);
    assert_eq!(made.len(), 2, "{made:?}");
    let third = ok(&["explain", &s, "--pixel", "20,30", "--json", "--cache", &cs]);
    assert_eq!(third, a.stdout);
    assert_eq!(
        entries(&c),
        made,
        "the entries two runs left were not whole"
    );
}
