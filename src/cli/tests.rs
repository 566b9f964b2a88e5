//! The one table of settings, seen from the command line: every setting round-trips
//! flags → settings → the manifests' echo → flags, and the flags, the scene keys and the
//! form are the table's.

use super::{Cli, Command, SceneArgs};
use clap::Parser;
use photonscope_core::settings::Settings;
use photonscope_core::settings_table::{defaults, echo, Kind, SettingSpec, SettingValue, SETTINGS};

/// The scene flags `photonscope render` parses from `flags`.
fn parse(flags: &[String]) -> SceneArgs {
    let mut argv: Vec<String> = ["photonscope", "render", "--out", "x.png", "scene.json"]
        .map(String::from)
        .to_vec();
    argv.extend(flags.iter().cloned());
    match Cli::try_parse_from(&argv) {
        Ok(Cli {
            command: Command::Render(r),
        }) => r.scene,
        Ok(_) => panic!("not a render command"),
        Err(e) => panic!("{argv:?}: {e}"),
    }
}

/// The flags that give `echoed`, the manifests' echo of some settings.
fn flags_from_echo(echoed: &serde_json::Value) -> Vec<String> {
    let mut out = Vec::new();
    for spec in SETTINGS {
        let Some(v) = echoed.get(spec.section).and_then(|s| s.get(spec.key)) else {
            continue;
        };
        let text = match (spec.kind, v) {
            (Kind::Positive { .. } | Kind::OpenUnit, serde_json::Value::Number(n)) => {
                (n.as_f64().expect("a number") as f32).to_string()
            }
            (_, serde_json::Value::String(s)) => s.clone(),
            (_, other) => other.to_string(),
        };
        out.push(format!("--{}={text}", spec.flag));
    }
    out
}

/// A value of `spec` other than its default, the `k`-th of a few: the range's ends and a
/// value between, or each name.
fn value(spec: &SettingSpec, k: usize) -> SettingValue {
    match spec.kind {
        Kind::Count { min, max, .. } => {
            SettingValue::Count([max, min, min + (max - min) / 3 + 1][k % 3].min(max))
        }
        // Spacings grow with k's position so that the smallest never exceeds the largest.
        Kind::Positive { max: Some(m) } => SettingValue::Real([m, 0.013, 0.7][k % 3]),
        Kind::Positive { max: None } => SettingValue::Real(
            [0.1 + spec.flag.len() as f32 / 7.0, 3.4e38, 1.3e-37][k % 3]
                * if spec.flag == "cache-min-spacing" {
                    0.5
                } else {
                    1.0
                },
        ),
        Kind::OpenUnit => SettingValue::Real([0.1, 0.999_999, 2.0 / 3.0][k % 3]),
        Kind::Flag => SettingValue::Flag(k.is_multiple_of(2)),
        Kind::Choice { names, .. } => {
            let n = names();
            SettingValue::Name(n[k % n.len()].0)
        }
    }
}

#[test]
fn every_setting_round_trips_through_the_manifest_echo() {
    for k in 0..5 {
        let flags: Vec<String> = SETTINGS
            .iter()
            .map(|spec| format!("--{}={}", spec.flag, value(spec, k)))
            .collect();
        // Two different bases: every setting must come from the flags.
        let first = parse(&flags).settings_over(&defaults(1.0)).unwrap();
        let echoed = echo(&first);
        for spec in SETTINGS {
            assert!(
                echoed[spec.section].get(spec.key).is_some(),
                "the echo lacks {}",
                spec.scene_key()
            );
        }
        let again = parse(&flags_from_echo(&echoed))
            .settings_over(&defaults(250.0))
            .unwrap();
        assert_eq!(first, again, "flags {flags:?}");
        for spec in SETTINGS {
            assert_eq!((spec.get)(&first), Some(value(spec, k)), "--{}", spec.flag);
        }
    }
}

#[test]
fn no_flags_give_the_scene_files_settings() {
    let base: Settings = defaults(3.0);
    let args = parse(&[]);
    assert_eq!(args.overrides.iter().count(), 0);
    assert_eq!(args.settings_over(&base).unwrap(), base);
    assert_eq!(args.to_flags(), "");
}

#[test]
fn each_flag_is_one_row_of_the_table() {
    let cmd = <Cli as clap::CommandFactory>::command();
    let render = cmd.find_subcommand("render").unwrap();
    for spec in SETTINGS {
        let arg = render
            .get_arguments()
            .find(|a| a.get_long() == Some(spec.flag))
            .unwrap_or_else(|| panic!("--{} is not a flag", spec.flag));
        assert_eq!(arg.get_help().unwrap().to_string(), spec.help_text());
        if let Some(names) = spec.choices() {
            let offered: Vec<String> = arg
                .get_possible_values()
                .iter()
                .map(|p| p.get_name().to_string())
                .collect();
            let names: Vec<&str> = names.iter().map(|(n, _)| *n).collect();
            assert_eq!(offered, names, "--{}", spec.flag);
        }
    }
    let mut keys: Vec<String> = SETTINGS.iter().map(|s| s.scene_key()).collect();
    let mut flags: Vec<&str> = SETTINGS.iter().map(|s| s.flag).collect();
    let n = keys.len();
    keys.sort();
    keys.dedup();
    flags.sort();
    flags.dedup();
    assert_eq!(
        (keys.len(), flags.len()),
        (n, n),
        "a flag or scene key repeats"
    );
}

#[test]
fn a_scene_file_gives_every_setting_by_its_key() {
    let k = 1;
    let flags: Vec<String> = SETTINGS
        .iter()
        .map(|spec| format!("--{}={}", spec.flag, value(spec, k)))
        .collect();
    let want = parse(&flags).settings_over(&defaults(1.0)).unwrap();
    let mut scene = serde_json::json!({
        "camera": {"eye": [0, 1, 5], "look_at": [0, 1, 0]},
        "lights": [{"type": "point", "position": [0, 2, 0], "power": [10, 10, 10]}],
        "materials": {"white": {"type": "diffuse", "albedo": [0.5, 0.5, 0.5]}},
        "objects": [{"type": "sphere", "center": [0, 1, 0], "radius": 1, "material": "white"}]
    });
    for (section, keys) in echo(&want).as_object().unwrap() {
        for (key, v) in keys.as_object().unwrap() {
            scene[section][key] = v.clone();
        }
    }
    let (_, got) =
        photonscope_core::load::parse_scene(std::path::Path::new("t.json"), &scene.to_string())
            .unwrap();
    assert_eq!(got, want);
}

#[test]
fn the_scene_format_lists_every_flag_with_its_scene_key() {
    let doc = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/scene-format.md"),
    )
    .unwrap();
    for spec in SETTINGS {
        let row = format!(
            "| `--{} {}` | `{}` |",
            spec.flag,
            spec.value_name,
            spec.scene_key()
        );
        let row_short = format!("| `--{} ", spec.flag);
        let found = doc.lines().any(|l| {
            l.starts_with(&row_short) && l.contains(&format!("| `{}` |", spec.scene_key()))
        });
        assert!(found, "docs/scene-format.md lacks a row like {row}");
        assert!(
            doc.contains(&format!("| `{}` |", spec.key)),
            "docs/scene-format.md does not document the key {}",
            spec.scene_key()
        );
    }
}

/// The table of each subcommand's settings names every subcommand, and each of them
/// takes the flags of the stages its groups name and no other.
#[test]
fn every_subcommand_has_its_settings_groups() {
    use super::command_settings::{heading, COMMANDS};
    let cmd = <Cli as clap::CommandFactory>::command();
    let names: Vec<&str> = cmd.get_subcommands().map(|c| c.get_name()).collect();
    let listed: Vec<&str> = COMMANDS.iter().map(|(n, _)| *n).collect();
    assert_eq!(names, listed);
    for sub in cmd.get_subcommands() {
        for spec in SETTINGS {
            let arg = sub
                .get_arguments()
                .find(|a| a.get_long() == Some(spec.flag));
            let want = heading(sub.get_name(), spec);
            assert_eq!(
                arg.and_then(|a| a.get_help_heading()),
                want,
                "{} --{}",
                sub.get_name(),
                spec.flag
            );
        }
    }
}
