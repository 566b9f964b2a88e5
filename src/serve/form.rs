//! The settings panel's values, validated exactly as the command line validates them:
//! each field becomes the flag it stands for, and the flags go through photonscope's
//! own clap parser. A field the parser refuses gets the parser's message, so the page
//! shows what `photonscope render` would print.

use crate::cli::{Cli, Command, SceneArgs};
use clap::Parser;

/// The panel's fields and the flags they stand for, in the panel's order.
pub const FIELDS: [(&str, &str); 11] = [
    ("photons", "--photons"),
    ("caustic_photons", "--caustic-photons"),
    ("gather", "--gather"),
    ("radius", "--radius"),
    ("method", "--method"),
    ("final_gather", "--final-gather"),
    ("estimator", "--estimator"),
    ("filter", "--filter"),
    ("width", "--width"),
    ("height", "--height"),
    ("spp", "--spp"),
];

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
        let Some((_, flag)) = FIELDS.iter().find(|(n, _)| n == name) else {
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
        match parse(&scene, &[(flag, value)]) {
            Ok(_) => given.push((*flag, value)),
            Err(m) => errors.push((name.clone(), m)),
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    let parsed = parse(&scene, &given).map_err(|m| vec![("form".to_string(), m)])?;
    Ok(merge(base, &parsed))
}

/// `over`'s panel flags where given, `base`'s everywhere else.
fn merge(base: &SceneArgs, over: &SceneArgs) -> SceneArgs {
    let mut out = base.clone();
    macro_rules! take {
        ($($f:ident),*) => { $( if over.$f.is_some() { out.$f = over.$f; } )* };
    }
    take!(
        photons,
        caustic_photons,
        gather,
        radius,
        method,
        final_gather,
        estimator,
        filter,
        width,
        height,
        spp
    );
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn base() -> SceneArgs {
        SceneArgs {
            scene: "scenes/cornell.json".into(),
            seed: Some(7),
            gather: Some(50),
            ..SceneArgs::default()
        }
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
        assert_eq!(a.gather, Some(80));
        assert_eq!(a.width, None);
        assert_eq!(a.seed, Some(7));
        assert_eq!(a.method, Some(crate::cli::MethodArg::Seed));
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
