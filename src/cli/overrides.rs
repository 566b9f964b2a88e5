//! The settings' flags, made from the one table of settings: each row of
//! [`SETTINGS`] becomes a clap argument with the row's flag, value name, help, range and
//! choices, and a parsed command line becomes the rows it gave a value for.

use clap::builder::{
    PossibleValue, PossibleValuesParser, RangedI64ValueParser, RangedU64ValueParser,
    TypedValueParser, ValueParser,
};
use clap::{Arg, ArgMatches, Command};
use photonscope_core::settings::Settings;
use photonscope_core::settings_table::{Kind, SettingSpec, SettingValue, SETTINGS};
use std::collections::BTreeMap;

/// The settings given on the command line, by their row of [`SETTINGS`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Overrides {
    values: BTreeMap<usize, SettingValue>,
}

impl Overrides {
    /// The value given for the setting whose flag is `flag` (without `--`).
    pub fn get(&self, flag: &str) -> Option<SettingValue> {
        let i = SETTINGS.iter().position(|s| s.flag == flag)?;
        self.values.get(&i).copied()
    }

    /// Gives the setting whose flag is `flag` the value `v` (the tests' way to write
    /// flags without parsing them).
    ///
    /// # Panics
    /// When no setting has that flag (a mistake in the caller's code).
    #[cfg(test)]
    pub fn set(&mut self, flag: &str, v: SettingValue) {
        let i = SETTINGS
            .iter()
            .position(|s| s.flag == flag)
            .unwrap_or_else(|| panic!("no setting has the flag --{flag}"));
        self.values.insert(i, v);
    }

    /// Each given setting with its value, in the table's order.
    pub fn iter(&self) -> impl Iterator<Item = (&'static SettingSpec, SettingValue)> + '_ {
        self.values.iter().map(|(i, v)| (&SETTINGS[*i], *v))
    }

    /// These overrides and the setting whose flag is `flag` (without `--`) set to `text`
    /// as the command line would read it, with the table's own check of its range: a
    /// snapshot's recorded flags. The error says what is wrong with the flag or value.
    pub fn with_text(mut self, flag: &str, text: &str) -> std::result::Result<Self, String> {
        let i = SETTINGS
            .iter()
            .position(|s| s.flag == flag)
            .ok_or_else(|| format!("photonscope has no setting with the flag --{flag}"))?;
        let v = SETTINGS[i].parse(text)?;
        self.values.insert(i, v);
        Ok(self)
    }

    /// `over`'s values where it has one, these elsewhere.
    pub fn merged(&self, over: &Overrides) -> Overrides {
        let mut values = self.values.clone();
        values.extend(over.values.iter().map(|(i, v)| (*i, *v)));
        Overrides { values }
    }

    /// Puts every given value into `s`.
    pub fn apply(&self, s: &mut Settings) {
        for (spec, v) in self.iter() {
            (spec.set)(s, v);
        }
    }

    /// The flags as they would be typed, in the table's order.
    pub fn to_flags(&self) -> String {
        self.iter()
            .map(|(spec, v)| format!("--{} {v}", spec.flag))
            .collect::<Vec<_>>()
            .join(" ")
    }
}

/// The help's heading over the settings' flags, so that a subcommand's own options
/// stand apart from the run's settings every subcommand shares.
pub const HEADING: &str = "Settings of the run (each overrides the scene key it names)";

/// clap's argument for one setting.
fn arg(spec: &'static SettingSpec) -> Arg {
    let a = Arg::new(spec.flag)
        .long(spec.flag)
        .value_name(spec.value_name)
        .help(spec.help_text())
        .help_heading(HEADING)
        .value_parser(parser(spec));
    match spec.kind {
        Kind::Flag => a.action(clap::ArgAction::Set),
        _ => a,
    }
}

/// The parser of one setting's value: clap's ranged integer parsers for counts (their
/// messages name the range), the table's own check for the others.
fn parser(spec: &'static SettingSpec) -> ValueParser {
    match spec.kind {
        Kind::Count {
            min,
            max,
            wide: true,
        } => ValueParser::new(
            RangedU64ValueParser::<u64>::new()
                .range(min..=max)
                .map(SettingValue::Count),
        ),
        Kind::Count {
            min,
            max,
            wide: false,
        } => ValueParser::new(
            RangedI64ValueParser::<u32>::new()
                .range(min as i64..=max as i64)
                .map(|v| SettingValue::Count(v.into())),
        ),
        Kind::Flag => {
            ValueParser::new(clap::builder::BoolValueParser::new().map(SettingValue::Flag))
        }
        Kind::Choice { names, .. } => ValueParser::new(
            PossibleValuesParser::new(
                names()
                    .into_iter()
                    .map(|(n, help)| PossibleValue::new(n).help(help)),
            )
            .try_map(move |s| spec.parse(&s)),
        ),
        Kind::Positive { .. } | Kind::OpenUnit => ValueParser::new(move |s: &str| spec.parse(s)),
    }
}

impl Overrides {
    /// The values `m` gives for the settings that `keep` picks.
    fn update_kept(&mut self, m: &ArgMatches, keep: fn(&SettingSpec) -> bool) {
        for (i, spec) in SETTINGS.iter().enumerate() {
            if !keep(spec) {
                continue;
            }
            if let Some(v) = m.get_one::<SettingValue>(spec.flag) {
                self.values.insert(i, *v);
            }
        }
    }
}

/// `cmd` with a flag for each setting that `keep` picks.
fn augment_kept(cmd: Command, keep: fn(&SettingSpec) -> bool) -> Command {
    SETTINGS
        .iter()
        .filter(|s| keep(s))
        .fold(cmd, |c, spec| c.arg(arg(spec)))
}

fn every(_: &SettingSpec) -> bool {
    true
}

impl clap::FromArgMatches for Overrides {
    fn from_arg_matches(m: &ArgMatches) -> Result<Self, clap::Error> {
        let mut o = Overrides::default();
        o.update_from_arg_matches(m)?;
        Ok(o)
    }

    fn update_from_arg_matches(&mut self, m: &ArgMatches) -> Result<(), clap::Error> {
        self.update_kept(m, every);
        Ok(())
    }
}

impl clap::Args for Overrides {
    fn augment_args(cmd: Command) -> Command {
        augment_kept(cmd, every)
    }

    fn augment_args_for_update(cmd: Command) -> Command {
        Self::augment_args(cmd)
    }
}

/// The settings that `photonscope export` writes into the exported scene, so that the
/// other renderer's image has the size (and depth) that `check` is given.
pub const EXPORT_SETTINGS: &[&str] = &["width", "height", "max-depth"];

fn exported(spec: &SettingSpec) -> bool {
    EXPORT_SETTINGS.contains(&spec.flag)
}

/// The flags of [`EXPORT_SETTINGS`], made from the table as every command's settings
/// flags are (same names, ranges and help).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ExportOverrides(pub Overrides);

impl clap::FromArgMatches for ExportOverrides {
    fn from_arg_matches(m: &ArgMatches) -> Result<Self, clap::Error> {
        let mut o = ExportOverrides::default();
        o.update_from_arg_matches(m)?;
        Ok(o)
    }

    fn update_from_arg_matches(&mut self, m: &ArgMatches) -> Result<(), clap::Error> {
        self.0.update_kept(m, exported);
        Ok(())
    }
}

impl clap::Args for ExportOverrides {
    fn augment_args(cmd: Command) -> Command {
        augment_kept(cmd, exported)
    }

    fn augment_args_for_update(cmd: Command) -> Command {
        Self::augment_args(cmd)
    }
}
