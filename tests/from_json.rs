//! `explain|query|trace --from-json FILE` (issue 27, part 3): every view a function of its
//! model alone. For each explain, query and trace snapshot of tests/debugger/, the
//! command is run at the snapshot's settings, its `--json` answer saved, and the saved
//! answer read back: its text must be the run's text byte for byte, its `--json` the
//! saved bytes, and nothing may be traced or kept in the run cache to make it. Then the
//! refusals: a file that is not JSON, another question's answer, another schema
//! version, a stray field, another scene or pixel.

use crate::common::{cli, repo, temp_dir};
use std::path::{Path, PathBuf};

/// The flags of the debugger snapshots' small runs (tests/debugger/mod.rs `setup`).
const SMALL: [&str; 8] = [
    "--width",
    "64",
    "--height",
    "48",
    "--photons",
    "400",
    "--caustic-photons",
    "400",
];

/// One snapshot's question as a command line: the command, the scene and its flags.
struct Case {
    snapshot: String,
    command: &'static str,
    scene: String,
    flags: Vec<String>,
}

fn case(snapshot: &str, command: &'static str, scene: &str, flags: &[&str]) -> Case {
    Case {
        snapshot: snapshot.to_string(),
        command,
        scene: format!("scenes/{scene}.json"),
        flags: flags.iter().map(|s| s.to_string()).collect(),
    }
}

/// `flags` after the small run's, with the 2000 global photons of the text snapshots
/// (tests/debugger/texts.rs).
fn text_flags(extra: &[&'static str]) -> Vec<&'static str> {
    let mut v = SMALL.to_vec();
    v[5] = "2000";
    v.extend(extra);
    v
}

/// Every explain, query and trace snapshot of tests/debugger/ but the figures', as the
/// command line asks it.
fn cases() -> Vec<Case> {
    let mut v = Vec::new();
    for (scene, px) in [
        ("cornell", "10,30"),
        ("cornell", "32,40"),
        ("caustic", "40,30"),
        ("seed", "20,30"),
    ] {
        let mut flags = SMALL.to_vec();
        flags.extend(["--pixel", px]);
        if scene == "seed" {
            flags.extend(["--method", "seed"]);
        }
        let name = format!("explain-{scene}-{}", px.replace(',', "-"));
        v.push(case(&name, "explain", scene, &flags));
    }
    let sppm = [
        "--method",
        "sppm",
        "--iterations",
        "4",
        "--photons-per-iteration",
        "2000",
    ];
    for (name, extra) in [
        ("cornell-defaults", &[][..]),
        ("cornell-final-gather-0", &["--final-gather", "0"][..]),
        ("cornell-sppm", &sppm[..]),
    ] {
        let mut flags = text_flags(extra);
        flags.extend(["--pixel", "20,40", "--rows", "8"]);
        v.push(case(
            &format!("explain-text-{name}"),
            "explain",
            "cornell",
            &flags,
        ));
        let mut flags = text_flags(extra);
        flags.extend(["--pixel", "20,40"]);
        v.push(case(
            &format!("query-text-{name}"),
            "query",
            "cornell",
            &flags,
        ));
    }
    let mut flags = text_flags(&["--final-gather", "0", "--order", "book"]);
    flags.extend(["--pixel", "20,40"]);
    v.push(case("query-text-cornell-book", "query", "cornell", &flags));
    let mut flags = SMALL.to_vec();
    flags.extend([
        "--at",
        "271,0,300",
        "--normal",
        "0,1,0",
        "--gather",
        "8",
        "--radius",
        "60",
    ]);
    v.push(case("query-cornell-pixel", "query", "cornell", &flags));
    let mut flags = SMALL.to_vec();
    flags.extend([
        "--map",
        "caustic",
        "--at",
        "380,0,250",
        "--caustic-gather",
        "6",
        "--caustic-radius",
        "30",
    ]);
    v.push(case("query-caustic-point", "query", "caustic", &flags));
    for (scene, map, id) in [
        ("cornell", "global", "3"),
        ("caustic", "caustic", "7"),
        ("caustic", "global", "11"),
    ] {
        let mut flags = SMALL.to_vec();
        flags.extend(["--map", map, "--photon", id]);
        v.push(case(
            &format!("trace-{scene}-{map}-{id}"),
            "trace",
            scene,
            &flags,
        ));
    }
    // Without --map, the text says which pass it traced (from the model's counts).
    let mut flags = SMALL.to_vec();
    flags.extend(["--photon", "11"]);
    v.push(case(
        "trace-caustic-global-11 without --map",
        "trace",
        "caustic",
        &flags,
    ));
    let mut flags = SMALL.to_vec();
    flags.extend(["--range", "0..50"]);
    v.push(case("trace --range 0..50", "trace", "caustic", &flags));
    let mut flags = SMALL.to_vec();
    flags.extend(["--stored", "3,5..7"]);
    v.push(case("trace --stored 3,5..7", "trace", "caustic", &flags));
    v
}

/// Runs photonscope in the repository with `args`: (exit code, stdout, stderr).
fn run(args: &[&str]) -> (i32, Vec<u8>, String) {
    let out = cli().current_dir(repo()).args(args).output().unwrap();
    let code = out.status.code().unwrap_or(-1);
    (
        code,
        out.stdout,
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Runs a case's command with `more` flags, which must succeed: its stdout.
fn ask(c: &Case, cache: &Path, more: &[&str]) -> Vec<u8> {
    let cache = cache.to_string_lossy();
    let mut args = vec![c.command, &c.scene, "-q", "--cache", &cache];
    args.extend(c.flags.iter().map(String::as_str));
    args.extend(more);
    let (code, stdout, stderr) = run(&args);
    assert_eq!(code, 0, "{} {args:?}: {stderr}", c.snapshot);
    stdout
}

/// Whether a folder holds nothing (or does not exist).
fn empty(dir: &Path) -> bool {
    std::fs::read_dir(dir).map_or(true, |mut d| d.next().is_none())
}

#[test]
fn a_saved_answer_prints_the_runs_text_for_every_snapshot() {
    let dir = temp_dir("from-json");
    let cases = cases();
    // Every debugger text snapshot (but the two figures') has its case.
    let asked: Vec<&str> = cases.iter().map(|c| c.snapshot.as_str()).collect();
    for name in std::fs::read_dir(repo().join("snapshots"))
        .unwrap()
        .flatten()
    {
        let name = name.file_name().to_string_lossy().replace(".snap", "");
        let debugger = ["explain-", "query-", "trace-"]
            .iter()
            .any(|p| name.starts_with(p));
        assert!(
            !debugger || asked.contains(&name.as_str()),
            "no --from-json case for snapshot {name}"
        );
    }
    for (k, c) in cases.iter().enumerate() {
        let run_cache = dir.join(format!("run-cache-{k}"));
        let text = ask(c, &run_cache, &[]);
        let json = ask(c, &run_cache, &["--json"]);
        let saved = dir.join(format!("{k}-{}.json", c.snapshot));
        std::fs::write(&saved, &json).unwrap();
        let saved = saved.to_string_lossy();
        // A run cache that stays empty: nothing was traced or kept to answer.
        let untouched = dir.join(format!("untouched-{k}"));
        let again = ask(c, &untouched, &["--from-json", &saved]);
        assert!(
            again == text,
            "{}: the saved answer's text differs from the run's\n--- run\n{}\n--- from json\n{}",
            c.snapshot,
            String::from_utf8_lossy(&text),
            String::from_utf8_lossy(&again)
        );
        let json_again = ask(c, &untouched, &["--from-json", &saved, "--json"]);
        assert!(
            json_again == json,
            "{}: the saved answer's JSON changed when read back",
            c.snapshot
        );
        assert!(
            empty(&untouched),
            "{}: --from-json wrote to the run cache",
            c.snapshot
        );
    }
}

/// The saved `--json` answer of pixel 32,40 of the small Cornell box, in `dir`.
fn saved_explain(dir: &Path) -> (PathBuf, serde_json::Value) {
    let c = &cases()[1];
    assert_eq!(c.snapshot, "explain-cornell-32-40");
    let json = ask(c, &dir.join("run-cache"), &["--json"]);
    let file = dir.join("explain.json");
    std::fs::write(&file, &json).unwrap();
    (file, serde_json::from_slice(&json).unwrap())
}

/// `photonscope COMMAND SCENE --from-json FILE more…`, which must be refused with exit
/// code 2 and one error line naming the file and containing `says`.
fn refused(command: &str, scene: &str, file: &Path, more: &[&str], says: &str) {
    let file = file.to_string_lossy();
    let mut args = vec![command, scene, "--from-json", &file];
    args.extend(more);
    let (code, stdout, stderr) = run(&args);
    assert_eq!(code, 2, "{args:?}: {stderr}");
    assert!(
        stdout.is_empty(),
        "{args:?} printed {}",
        String::from_utf8_lossy(&stdout)
    );
    assert!(!stderr.contains("panicked"), "{args:?}: {stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{args:?}: one message: {stderr}");
    assert!(
        lines[0].starts_with("photonscope: error: ") && lines[0].contains(&*file),
        "{stderr}"
    );
    assert!(
        lines[0].contains(says),
        "{args:?}: {stderr} does not say {says:?}"
    );
}

#[test]
fn a_saved_answer_that_does_not_fit_is_refused() {
    let dir = temp_dir("from-json-refused");
    let (file, answer) = saved_explain(&dir);
    let cornell = "scenes/cornell.json";
    // The same answer, read back without --pixel, is printed.
    let (code, _, stderr) = run(&["explain", cornell, "--from-json", &file.to_string_lossy()]);
    assert_eq!(code, 0, "{stderr}");

    let write = |name: &str, text: &str| {
        let f = dir.join(name);
        std::fs::write(&f, text).unwrap();
        f
    };
    let edited = |name: &str, edit: &dyn Fn(&mut serde_json::Value)| {
        let mut v = answer.clone();
        edit(&mut v);
        write(name, &serde_json::to_string(&v).unwrap())
    };
    refused(
        "explain",
        cornell,
        &write("cut.json", "{\"schema_version\": 2, \"pix"),
        &[],
        "not valid JSON",
    );
    refused(
        "explain",
        cornell,
        &write("empty.json", ""),
        &[],
        "not valid JSON",
    );
    refused(
        "query",
        cornell,
        &file,
        &[],
        "an answer of `photonscope explain --json`, not of `photonscope query`",
    );
    refused("trace", cornell, &file, &[], "not of `photonscope trace`");
    refused(
        "explain",
        "scenes/caustic.json",
        &file,
        &[],
        "field `scene`",
    );
    refused(
        "explain",
        cornell,
        &file,
        &["--pixel", "10,30"],
        "field `pixel`",
    );
    let old = edited("old.json", &|v| v["schema_version"] = 1.into());
    refused("explain", cornell, &old, &[], "field `schema_version` is 1");
    let none = edited("none.json", &|v| {
        v.as_object_mut().unwrap().remove("schema_version");
    });
    refused(
        "explain",
        cornell,
        &none,
        &[],
        "field `schema_version` is missing",
    );
    let stray = edited("stray.json", &|v| v["summary_extra"] = "x".into());
    refused(
        "explain",
        cornell,
        &stray,
        &[],
        "unknown field `summary_extra`",
    );
    // A stray field beside a step's own fields (flattened in the model) is refused too.
    let stray_step = edited("stray-step.json", &|v| v["events"][0]["colour"] = 1.into());
    refused(
        "explain",
        cornell,
        &stray_step,
        &[],
        "unknown field `colour`",
    );
    let missing = edited("missing.json", &|v| {
        v.as_object_mut().unwrap().remove("header");
    });
    refused("explain", cornell, &missing, &[], "missing field `header`");
    let wrong = edited("wrong.json", &|v| v["pixel"] = "32,40".into());
    refused("explain", cornell, &wrong, &[], "invalid type");
    // The text is the file's: an edited sentence is printed as edited (the comparison
    // above can fail).
    let f = edited("edited.json", &|v| {
        v["summary"][0] = "pixel radiance = edited".into()
    });
    let (code, out, stderr) = run(&["explain", cornell, "--from-json", &f.to_string_lossy()]);
    assert_eq!(code, 0, "{stderr}");
    assert!(String::from_utf8_lossy(&out).contains("\npixel radiance = edited\n"));
}
