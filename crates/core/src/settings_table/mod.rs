//! The one table of settings: each setting's flag, scene key, type, default, range and
//! help text, written once. It sits above the method registry, whose names are the
//! `method` setting's choices. The command line's flags (src/cli/), the scene loader
//! (crates/core/src/load/settings.rs), the manifests' echo of the settings, the browser
//! debugger's form and `/api/info`'s choices are all made from [`SETTINGS`].

mod echo;
mod reads;
mod rows;
mod stages;

pub use echo::SettingsEcho;
pub use reads::reads;
pub use rows::SETTINGS;
pub use stages::Stage;

use crate::settings::{
    CacheSettings, Estimator, Filter, PhotonSettings, RenderSettings, Settings, SppmDirect,
    SppmSettings,
};

/// One setting's value, as the table reads, writes and compares it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SettingValue {
    /// A whole number.
    Count(u64),
    /// A 32-bit real number.
    Real(f32),
    /// true or false.
    Flag(bool),
    /// One of a few names, from the setting's enum.
    Name(&'static str),
}

impl std::fmt::Display for SettingValue {
    /// The value as it is typed after its flag (reals in their shortest form that reads
    /// back as the same 32-bit number).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SettingValue::Count(n) => write!(f, "{n}"),
            SettingValue::Real(x) => write!(f, "{x}"),
            SettingValue::Flag(b) => write!(f, "{b}"),
            SettingValue::Name(n) => f.write_str(n),
        }
    }
}

impl SettingValue {
    pub(super) fn count(self) -> u64 {
        match self {
            SettingValue::Count(n) => n,
            other => unreachable!("a count setting given {other:?}"),
        }
    }

    pub(super) fn real(self) -> f32 {
        match self {
            SettingValue::Real(x) => x,
            other => unreachable!("a real setting given {other:?}"),
        }
    }

    pub(super) fn flag(self) -> bool {
        match self {
            SettingValue::Flag(b) => b,
            other => unreachable!("a true/false setting given {other:?}"),
        }
    }

    pub(super) fn name(self) -> &'static str {
        match self {
            SettingValue::Name(n) => n,
            other => unreachable!("a named setting given {other:?}"),
        }
    }

    /// The value for JSON (the manifests' echo of the settings): reals in their
    /// shortest form that reads back as the same 32-bit number, whole reals as integers.
    pub fn json(self) -> serde_json::Value {
        match self {
            SettingValue::Count(n) => n.into(),
            SettingValue::Real(x) => {
                let wide: f64 = x.to_string().parse().unwrap_or(f64::from(x));
                if wide == wide.trunc() && wide.abs() < 1e15 {
                    (wide as i64).into()
                } else {
                    serde_json::Number::from_f64(wide)
                        .map(serde_json::Value::Number)
                        .unwrap_or(serde_json::Value::Null)
                }
            }
            SettingValue::Flag(b) => b.into(),
            SettingValue::Name(n) => n.into(),
        }
    }
}

/// What values a setting takes: its type and range, checked in one place for the
/// command line and the scene file alike.
#[derive(Clone, Copy, Debug)]
pub enum Kind {
    /// A whole number from `min` to `max`. `wide`: a 64-bit count (the command line
    /// reads it unsigned); otherwise a 32-bit one.
    Count {
        /// The smallest allowed.
        min: u64,
        /// The largest allowed.
        max: u64,
        /// Whether the setting is a 64-bit count.
        wide: bool,
    },
    /// A positive 32-bit number, at most `max` when there is one.
    Positive {
        /// The largest allowed.
        max: Option<f32>,
    },
    /// A number strictly between 0 and 1.
    OpenUnit,
    /// true or false.
    Flag,
    /// One of the names of an enum.
    Choice {
        /// What the enum is, in messages ("method").
        what: &'static str,
        /// Each name with its help text, in the order `--help` and the page list them.
        names: fn() -> Vec<(&'static str, &'static str)>,
    },
}

/// A setting's default.
#[derive(Clone, Copy, Debug)]
pub enum Default {
    /// This value.
    Value(SettingValue),
    /// This fraction of the scene's bounding-box diagonal.
    OfDiagonal(f32),
    /// None: the renderer chooses (`--sppm-radius`'s initial radius).
    Chosen,
}

/// One setting: where it is written and what it takes.
#[derive(Clone, Copy, Debug)]
pub struct SettingSpec {
    /// The command-line flag, without `--`.
    pub flag: &'static str,
    /// The stage of the pipeline it feeds: which commands take its flag.
    pub stage: Stage,
    /// The scene file's section ("camera", "photons", "render" or "sppm").
    pub section: &'static str,
    /// The key in that section.
    pub key: &'static str,
    /// The flag's value name in `--help` ("N", "R").
    pub value_name: &'static str,
    /// Its type and range.
    pub kind: Kind,
    /// Its default.
    pub default: Default,
    /// The default as `--help` and docs/scene-format.md give it.
    pub default_text: &'static str,
    /// What it is.
    pub help: &'static str,
    /// The label of its field in the browser debugger's settings form; `None`: not in
    /// the form.
    pub form_label: Option<&'static str>,
    /// Its value in `s` (`None` for an initial radius left to the renderer).
    pub get: fn(&Settings) -> Option<SettingValue>,
    /// Sets it in `s`.
    pub set: fn(&mut Settings, SettingValue),
}

impl SettingSpec {
    /// clap's id of the flag and the form's field name: the flag with `_` for `-`.
    pub fn id(&self) -> String {
        self.flag.replace('-', "_")
    }

    /// Its full scene key, `section.key`.
    pub fn scene_key(&self) -> String {
        format!("{}.{}", self.section, self.key)
    }

    /// The flag's help: what it is, its scene key, and the value a run gets without the
    /// flag: the scene file's, or the table's default when the file does not set it
    /// (docs/scene-format.md says "default" in the same sense).
    pub fn help_text(&self) -> String {
        format!(
            "{} (scene key {}) [default: the scene file's, else {}]",
            self.help,
            self.scene_key(),
            self.default_text
        )
    }

    /// The default in a scene whose bounding-box diagonal is `diag`.
    pub fn default_value(&self, diag: f32) -> Option<SettingValue> {
        match self.default {
            Default::Value(v) => Some(v),
            Default::OfDiagonal(f) => Some(SettingValue::Real(f * diag)),
            Default::Chosen => None,
        }
    }

    /// The choices of a named setting, `None` for the others.
    pub fn choices(&self) -> Option<Vec<(&'static str, &'static str)>> {
        match self.kind {
            Kind::Choice { names, .. } => Some(names()),
            _ => None,
        }
    }

    /// Reads `text` as this setting's value, or says why not (the command line's
    /// check of reals and names; counts are checked by clap's own ranged parsers, with
    /// the same range).
    pub fn parse(&self, text: &str) -> Result<SettingValue, String> {
        match self.kind {
            Kind::Count { min, max, .. } => {
                let n: u64 = text
                    .trim()
                    .parse()
                    .map_err(|_| format!("`{text}` is not a whole number"))?;
                if n < min || n > max {
                    return Err(format!("{n} is not in {min}..={max}"));
                }
                Ok(SettingValue::Count(n))
            }
            Kind::Positive { max } => {
                let x = positive_f32(text)?;
                match max {
                    Some(m) if x > m => Err(format!("must be at most {m}, got {text}")),
                    _ => Ok(SettingValue::Real(x)),
                }
            }
            Kind::OpenUnit => {
                let v: f32 = text
                    .parse()
                    .map_err(|_| format!("`{text}` is not a number"))?;
                if v > 0.0 && v < 1.0 {
                    Ok(SettingValue::Real(v))
                } else {
                    Err(format!("must lie strictly between 0 and 1, got {text}"))
                }
            }
            Kind::Flag => match text {
                "true" => Ok(SettingValue::Flag(true)),
                "false" => Ok(SettingValue::Flag(false)),
                _ => Err(format!("expected true or false, got {text}")),
            },
            Kind::Choice { what, names } => names()
                .into_iter()
                .find(|(n, _)| *n == text)
                .map(|(n, _)| SettingValue::Name(n))
                .ok_or_else(|| format!("unknown {what} `{text}`; expected {}", names_list(names))),
        }
    }
}

/// "a, b or c": the names of a choice, for messages.
pub fn names_list(names: fn() -> Vec<(&'static str, &'static str)>) -> String {
    let n: Vec<&str> = names().into_iter().map(|(n, _)| n).collect();
    match n.split_last() {
        Some((last, rest)) if !rest.is_empty() => format!("{} or {last}", rest.join(", ")),
        Some((last, _)) => last.to_string(),
        None => String::new(),
    }
}

/// A positive, normal 32-bit number read from `s`, or why not.
pub fn positive_f32(s: &str) -> Result<f32, String> {
    let wide: f64 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    let v = wide as f32;
    if !wide.is_finite() || !(wide > 0.0) {
        Err(format!("must be a positive number, got {s}"))
    } else if !v.is_finite() {
        Err(format!(
            "{s} is too large for a 32-bit number (at most 3.4e38)"
        ))
    } else if !v.is_normal() {
        Err(format!(
            "{s} is too small for a 32-bit number (below 1.2e-38)"
        ))
    } else {
        Ok(v)
    }
}

/// The scene file's sections of settings, in the order the manifests echo them.
pub const SECTIONS: [&str; 4] = ["camera", "photons", "render", "sppm"];

/// The setting whose flag is `flag` (without `--`).
pub fn setting(flag: &str) -> Option<&'static SettingSpec> {
    SETTINGS.iter().find(|s| s.flag == flag)
}

/// Every setting in `section`, in the table's order.
pub fn section(section: &str) -> impl Iterator<Item = &'static SettingSpec> + '_ {
    SETTINGS.iter().filter(move |s| s.section == section)
}

/// The settings every default gives, in a scene whose diagonal is `diag`.
pub fn defaults(diag: f32) -> Settings {
    let mut s = Settings {
        photons: PhotonSettings {
            global: 0,
            caustic: 0,
            gather: 0,
            caustic_gather: 0,
            max_radius: 0.0,
            caustic_max_radius: 0.0,
            final_gather: 0,
            seed: 0,
            estimator: Estimator::Jensen,
            filter: Filter::Box,
            cache: CacheSettings {
                enabled: false,
                error: 0.0,
                min_spacing: 0.0,
                max_spacing: 0.0,
            },
        },
        render: RenderSettings {
            method: crate::method::registry::DEFAULT,
            exposure: 0.0,
            max_depth: 0,
            shadow_rays: 0,
            penumbra_rays: 0,
            width: 0,
            height: 0,
            spp: 0,
            edge_samples: 0,
        },
        sppm: SppmSettings {
            iterations: 0,
            photons_per_iteration: 0,
            alpha: 0.0,
            direct: SppmDirect::ShadowRays,
            initial_radius: None,
        },
    };
    for spec in SETTINGS {
        if let Some(v) = spec.default_value(diag) {
            (spec.set)(&mut s, v);
        }
    }
    s
}

/// Every setting of `s` as JSON, by the scene file's sections and keys (what manifests
/// and `--json` answers echo; an initial radius left to the renderer is left out).
pub fn echo(s: &Settings) -> serde_json::Value {
    let mut out = serde_json::Map::new();
    for name in SECTIONS {
        let keys: serde_json::Map<String, serde_json::Value> = section(name)
            .filter_map(|spec| Some((spec.key.to_string(), (spec.get)(s)?.json())))
            .collect();
        out.insert(name.to_string(), keys.into());
    }
    out.into()
}

impl std::default::Default for SppmSettings {
    /// The table's defaults.
    fn default() -> Self {
        defaults(1.0).sppm
    }
}
