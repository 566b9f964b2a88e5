//! The settings' flags, made from the one table of settings: each row of
//! [`SETTINGS`] becomes a clap argument with the row's flag, value name, help, range and
//! choices, and a parsed command line becomes the rows it gave a value for. A
//! subcommand gets the flags of the stages it runs ([`command_settings`]).

use super::command_settings;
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

/// clap's argument for one setting, listed under `heading` in `--help`.
fn arg(spec: &'static SettingSpec, heading: &'static str) -> Arg {
    let a = Arg::new(spec.flag)
        .long(spec.flag)
        .value_name(spec.value_name)
        .help(spec.help_text())
        .help_heading(heading)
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

impl clap::FromArgMatches for Overrides {
    fn from_arg_matches(m: &ArgMatches) -> Result<Self, clap::Error> {
        let mut o = Overrides::default();
        o.update_from_arg_matches(m)?;
        Ok(o)
    }

    /// The values `m` gives for the settings its command takes (a setting the command
    /// does not take has no argument in `m`, and is left alone).
    fn update_from_arg_matches(&mut self, m: &ArgMatches) -> Result<(), clap::Error> {
        for (i, spec) in SETTINGS.iter().enumerate() {
            if let Ok(Some(v)) = m.try_get_one::<SettingValue>(spec.flag) {
                self.values.insert(i, *v);
            }
        }
        Ok(())
    }
}

impl clap::Args for Overrides {
    /// `cmd` with a flag for each setting of the stages the subcommand runs
    /// ([`command_settings`]: clap builds each subcommand's arguments on a command
    /// already named after it), each under its group's heading.
    fn augment_args(cmd: Command) -> Command {
        let name = cmd.get_name().to_string();
        SETTINGS.iter().fold(cmd, |c, spec| {
            match command_settings::heading(&name, spec) {
                Some(heading) => c.arg(arg(spec, heading)),
                None => c,
            }
        })
    }

    fn augment_args_for_update(cmd: Command) -> Command {
        Self::augment_args(cmd)
    }
}
