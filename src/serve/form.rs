//! The settings panel's fields, the rows of the one table of settings that have a form
//! label, and their values, validated exactly as the command line validates them:
//! each field becomes the flag it stands for, and the flags go through photonscope's
//! own clap parser. A field the parser refuses gets the parser's message, so the page
//! shows what `photonscope render` would print.

use crate::cli::{Cli, Command, SceneArgs};
use clap::Parser;
use photonscope_core::settings::Settings;
use photonscope_core::settings_table::{SettingSpec, SettingValue, SETTINGS};

/// The panel's fields: the settings of the one table that have a form label, in the
/// table's order, each named by its flag with `_` for `-`.
pub fn fields() -> impl Iterator<Item = &'static SettingSpec> {
    SETTINGS.iter().filter(|s| s.form_label.is_some())
}

/// A run's value of the panel's field `spec`, as the form shows it: counts as numbers,
/// reals as they are typed after the flag, names as strings.
pub fn field_value(spec: &SettingSpec, s: &Settings) -> serde_json::Value {
    match (spec.get)(s) {
        Some(SettingValue::Count(n)) => n.into(),
        Some(SettingValue::Flag(b)) => b.into(),
        Some(v) => v.to_string().into(),
        None => serde_json::Value::Null,
    }
}

/// Parses `photonscope render SCENE --out x.png FLAGS…` with clap and returns its
/// scene flags, or clap's message (without the `error: ` prefix).
fn parse(scene: &str, flags: &[(&str, &str)]) -> Result<SceneArgs, String> {
    let mut argv: Vec<String> = ["photonscope", "render", "--out", "unused.png"]
        .map(String::from)
        .to_vec();
    // `--flag=value`, so that a value such as `-1` is read as the flag's value.
    argv.extend(flags.iter().map(|(flag, value)| format!("{flag}={value}")));
    // The scene last, after `--`: a path that starts with `-` is a path, not a flag.
    argv.extend(["--".to_string(), scene.to_string()]);
    match Cli::try_parse_from(argv) {
        Ok(Cli {
            command: Command::Render(r),
        }) => Ok(r.scene),
        Ok(_) => Err("not a render command".into()),
        Err(e) => {
            // clap's message is its lines up to the first blank one (after that come
            // the usage and the pointer to --help), here on one line.
            let text = e.render().to_string();
            let lines: Vec<&str> = text
                .lines()
                .take_while(|l| !l.trim().is_empty())
                .map(str::trim)
                .collect();
            let m = lines.join(" ");
            Err(m.strip_prefix("error: ").unwrap_or(&m).to_string())
        }
    }
}

/// The flags of `base` with the panel's non-empty `fields` put over them, or each
/// refused field with the command line's message.
pub fn apply(
    base: &SceneArgs,
    fields: &[(String, String)],
) -> Result<SceneArgs, Vec<(String, String)>> {
    let scene = base.scene.to_string_lossy().to_string();
    let mut given = Vec::new();
    let mut errors = Vec::new();
    for (name, value) in fields {
        let value = value.trim();
        let Some(spec) = self::fields().find(|s| s.id() == *name) else {
            errors.push((
                name.clone(),
                format!("`{name}` is not a setting of the panel"),
            ));
            continue;
        };
        if value.is_empty() {
            continue;
        }
        // Each field alone, so that every wrong field gets its own message.
        let flag = format!("--{}", spec.flag);
        match parse(&scene, &[(&flag, value)]) {
            Ok(_) => given.push((flag, value)),
            Err(m) => errors.push((name.clone(), m)),
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    let given: Vec<(&str, &str)> = given.iter().map(|(f, v)| (f.as_str(), *v)).collect();
    let parsed = parse(&scene, &given).map_err(|m| vec![("form".to_string(), m)])?;
    Ok(SceneArgs {
        overrides: base.overrides.merged(&parsed.overrides),
        ..base.clone()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base() -> SceneArgs {
        let mut a = SceneArgs {
            scene: "scenes/cornell.json".into(),
            ..SceneArgs::default()
        };
        a.overrides.set("seed", SettingValue::Count(7));
        a.overrides.set("gather", SettingValue::Count(50));
        a
    }

    fn f(pairs: &[(&str, &str)]) -> Vec<(String, String)> {
        pairs
            .iter()
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .collect()
    }

    #[test]
    fn fields_override_and_empty_fields_keep_the_command_line() {
        let a = apply(
            &base(),
            &f(&[("gather", "80"), ("width", ""), ("method", "seed")]),
        )
        .unwrap();
        let o = &a.overrides;
        assert_eq!(o.get("gather"), Some(SettingValue::Count(80)));
        assert_eq!(o.get("width"), None);
        assert_eq!(o.get("seed"), Some(SettingValue::Count(7)));
        assert_eq!(o.get("method"), Some(SettingValue::Name("seed")));
    }

    #[test]
    fn each_bad_field_gets_the_cli_message() {
        let e = apply(
            &base(),
            &f(&[("gather", "0"), ("radius", "-1"), ("spp", "2")]),
        )
        .unwrap_err();
        assert_eq!(e.len(), 2, "{e:?}");
        assert_eq!(e[0].0, "gather");
        assert!(e[0].1.contains("--gather"), "{}", e[0].1);
        assert!(e[0].1.contains("1..=100000"), "{}", e[0].1);
        assert_eq!(e[1].0, "radius");
        assert!(e[1].1.contains("must be a positive number"), "{}", e[1].1);
        let e = apply(&base(), &f(&[("method", "magic")])).unwrap_err();
        assert!(e[0].1.contains("possible values"), "{}", e[0].1);
    }
}
