//! Each subcommand's `--help` lists the settings' flags it takes (src/cli/
//! command_settings.rs), clap refuses the others, and a command reads no setting whose
//! flag it does not take: changing such a setting in the scene file leaves its answer
//! byte for byte as it was.

use super::common::{cli, repo, temp_dir};
use photonscope::{Kind, SettingSpec, SettingValue, SETTINGS};
use std::path::Path;

/// Every subcommand.
const COMMANDS: [&str; 9] = [
    "render", "dump", "explain", "trace", "query", "serve", "check", "export", "snapshot",
];

/// `photonscope COMMAND --help`.
fn help(command: &str) -> String {
    let out = cli().args([command, "--help"]).output().unwrap();
    assert!(out.status.success(), "{command} --help failed");
    String::from_utf8(out.stdout).unwrap()
}

/// The heading's end of every group of settings' flags.
const SETTINGS_HEADING: &str = "settings (each overrides the scene file):";

/// The settings' flags `help` lists under the settings' headings (after the command's
/// own options, such as export's own `--spp`), in the table's order.
fn taken(help: &str) -> Vec<&'static str> {
    let settings = &help[help.find(SETTINGS_HEADING).unwrap_or(help.len())..];
    SETTINGS
        .iter()
        .map(|s| s.flag)
        .filter(|f| {
            settings
                .lines()
                .any(|l| l.trim_start().starts_with(&format!("--{f} <")))
        })
        .collect()
}

/// The flags of every setting except `except`.
fn all_but(except: &[&str]) -> Vec<&'static str> {
    SETTINGS
        .iter()
        .map(|s| s.flag)
        .filter(|f| !except.contains(f))
        .collect()
}

/// What query never reads: direct light, the irradiance cache's records, the exposure.
const QUERY_NEVER: [&str; 6] = [
    "shadow-rays",
    "penumbra-rays",
    "cache-error",
    "cache-min-spacing",
    "cache-max-spacing",
    "exposure",
];

/// What trace reads without --out: the photon passes' settings.
const TRACE_PHOTONS: [&str; 4] = ["photons", "caustic-photons", "method", "seed"];

/// What query reads at a point (--at): the passes' and the searches' settings.
const QUERY_SEARCH: [&str; 10] = [
    "photons",
    "caustic-photons",
    "gather",
    "caustic-gather",
    "radius",
    "caustic-radius",
    "method",
    "estimator",
    "filter",
    "seed",
];

/// The settings' flags each command should take.
fn expected(command: &str) -> Vec<&'static str> {
    match command {
        "query" => all_but(&QUERY_NEVER),
        "export" => vec!["width", "height", "max-depth"],
        _ => all_but(&[]),
    }
}

#[test]
fn each_command_lists_the_settings_it_takes_under_their_own_heading() {
    for command in COMMANDS {
        let h = help(command);
        assert_eq!(taken(&h), expected(command), "{command} --help");
        // The settings come after the command's own options, under a heading of their
        // own that says what they do.
        let options = h.find("\nOptions:").expect("an Options heading");
        let settings = h
            .find(SETTINGS_HEADING)
            .unwrap_or_else(|| panic!("{command}: no settings heading:\n{h}"));
        assert!(options < settings, "{command}:\n{h}");
        // One meaning of "default": the value a run gets without the flag, said once.
        for l in h.lines() {
            assert!(l.matches("[default:").count() <= 1, "{command}: {l}");
        }
        for spec in SETTINGS.iter().filter(|s| taken(&h).contains(&s.flag)) {
            assert!(
                h.contains(&format!(
                    "[default: the scene file's, else {}]",
                    spec.default_text
                )),
                "{command} --{}",
                spec.flag
            );
        }
    }
    let trace = help("trace");
    let render_heading = trace.find("Render settings, read with --out").unwrap();
    for f in TRACE_PHOTONS {
        assert!(
            trace.find(&format!("--{f} <")).unwrap() < render_heading,
            "--{f}"
        );
    }
    let query = help("query");
    let pixel_heading = query.find("Pixel settings, read with --pixel").unwrap();
    for f in QUERY_SEARCH {
        assert!(
            query.find(&format!("--{f} <")).unwrap() < pixel_heading,
            "--{f}"
        );
    }
}

/// A value of `spec` that is not `v` (`None`: a radius left to the renderer).
fn other(spec: &SettingSpec, v: Option<SettingValue>) -> SettingValue {
    match (spec.kind, v) {
        (Kind::Count { min, max, .. }, Some(SettingValue::Count(n))) => {
            SettingValue::Count(if n.saturating_mul(2) <= max {
                (n * 2).max(min + 1)
            } else {
                min
            })
        }
        (_, Some(SettingValue::Real(x))) => SettingValue::Real(x * 0.5),
        (_, Some(SettingValue::Flag(b))) => SettingValue::Flag(!b),
        (Kind::Choice { names, .. }, Some(SettingValue::Name(n))) => {
            let (name, _) = names().into_iter().find(|(m, _)| *m != n).unwrap();
            SettingValue::Name(name)
        }
        (_, None) => SettingValue::Real(7.5),
        (kind, v) => panic!("--{}: {kind:?} with {v:?}", spec.flag),
    }
}

/// Writes `scene` (the shipped scene's JSON) with `spec` changed to another value into
/// `dir/scene.json`.
fn write_changed(scene: &Path, spec: Option<&SettingSpec>, dir: &Path) {
    let text = std::fs::read_to_string(scene).unwrap();
    let mut json: serde_json::Value = serde_json::from_str(&text).unwrap();
    if let Some(spec) = spec {
        let (_, settings) = photonscope::load_scene(scene).unwrap();
        let v = other(spec, (spec.get)(&settings));
        if json.get(spec.section).is_none() {
            json[spec.section] = serde_json::json!({});
        }
        json[spec.section][spec.key] = v.json();
    }
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join("scene.json"), json.to_string()).unwrap();
}

/// Runs `photonscope ARGS` in `dir` (the scene is `scene.json` there) and returns its
/// standard output and the file `written` it wrote (if any).
fn answer(dir: &Path, args: &[&str], written: Option<&str>) -> (Vec<u8>, Vec<u8>) {
    let out = cli().current_dir(dir).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{args:?} in {}: {}",
        dir.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    let file = written.map_or_else(Vec::new, |f| std::fs::read(dir.join(f)).unwrap());
    (out.stdout, file)
}

/// A command line whose answer must not depend on some settings.
struct Case {
    /// What it is, in messages.
    what: &'static str,
    /// The arguments (the scene is `scene.json` in the folder it runs in).
    args: Vec<&'static str>,
    /// The file it writes, compared too.
    written: Option<&'static str>,
    /// The settings it must not read.
    unread: Vec<&'static str>,
}

/// Each command line that takes fewer settings than the whole table.
fn cases() -> Vec<Case> {
    let small = [
        "--photons",
        "3000",
        "--caustic-photons",
        "500",
        "--no-cache",
        "-q",
    ];
    let mut trace = vec!["trace", "scene.json", "--photon", "3", "--json"];
    trace.extend(small);
    let mut at = vec!["query", "scene.json", "--at", "278,0,280", "--json"];
    at.extend(small);
    let mut pixel = vec![
        "query",
        "scene.json",
        "--pixel",
        "16,20",
        "--width",
        "32",
        "--height",
        "32",
        "--final-gather",
        "16",
        "--json",
    ];
    pixel.extend(small);
    let mut sppm = pixel.clone();
    sppm.extend([
        "--method",
        "sppm",
        "--iterations",
        "3",
        "--photons-per-iteration",
        "2000",
    ]);
    let export = vec![
        "export",
        "scene.json",
        "--to",
        "pbrt-v4",
        "--out",
        "out.pbrt",
    ];
    let case = |what, args, written, unread| Case {
        what,
        args,
        written,
        unread,
    };
    vec![
        case("trace without --out", trace, None, all_but(&TRACE_PHOTONS)),
        case("query --at", at, None, all_but(&QUERY_SEARCH)),
        case("query --pixel", pixel, None, QUERY_NEVER.to_vec()),
        case("query --pixel under sppm", sppm, None, QUERY_NEVER.to_vec()),
        case(
            "export",
            export,
            Some("out.pbrt"),
            all_but(&expected("export")),
        ),
    ]
}

#[test]
fn a_command_reads_no_setting_it_does_not_take() {
    let scene = repo().join("scenes/cornell.json");
    let dir = temp_dir("help-reads");
    for Case {
        what,
        args,
        written,
        unread,
    } in cases()
    {
        let base_dir = dir.join(what.replace(' ', "-")).join("as-shipped");
        write_changed(&scene, None, &base_dir);
        let base = answer(&base_dir, &args, written);
        for flag in unread {
            let spec = SETTINGS.iter().find(|s| s.flag == flag).unwrap();
            let d = dir.join(what.replace(' ', "-")).join(flag);
            write_changed(&scene, Some(spec), &d);
            assert!(
                answer(&d, &args, written) == base,
                "{what}: the answer changed with the scene's {} (--{flag}), a setting it does not take",
                spec.scene_key()
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The check above can fail: a setting the command does read changes its answer.
#[test]
fn the_reading_check_sees_a_setting_that_is_read() {
    let scene = repo().join("scenes/cornell.json");
    let dir = temp_dir("help-reads-seen");
    let Case { args, written, .. } = cases().swap_remove(1);
    let base_dir = dir.join("as-shipped");
    write_changed(&scene, None, &base_dir);
    let base = answer(&base_dir, &args, written);
    let gather = SETTINGS.iter().find(|s| s.flag == "gather").unwrap();
    write_changed(&scene, Some(gather), &dir.join("gather"));
    assert!(answer(&dir.join("gather"), &args, written) != base);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_flag_a_command_does_not_take_is_refused_by_name() {
    let scene = repo().join("scenes/cornell.json");
    let scene = scene.to_str().unwrap();
    for command in COMMANDS {
        let takes = expected(command);
        let h = help(command);
        // Not export's own --spp, the samples the exported scene asks for.
        let own = |f: &str| h.contains(&format!("--{f} <"));
        for spec in SETTINGS
            .iter()
            .filter(|s| !takes.contains(&s.flag) && !own(s.flag))
        {
            let flag = format!("--{}", spec.flag);
            let out = cli().args([command, scene, &flag, "1"]).output().unwrap();
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{command} {flag}: {err}");
            assert!(
                err.contains(&format!("unexpected argument '{flag}' found")),
                "{command} {flag}: {err}"
            );
        }
    }
}
