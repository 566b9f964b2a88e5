//! The settings of a scene file: the camera's image size and the "photons", "render"
//! and "sppm" sections, each key read and checked as its row of the one table of
//! settings ([`SETTINGS`](crate::settings_table::SETTINGS)) says.

use super::*;
use crate::settings_table::{names_list, section, Kind, SettingSpec, SettingValue};

/// Values read from a scene file, each with its row of the table.
pub(super) type Read = Vec<(&'static SettingSpec, SettingValue)>;

impl Ctx<'_> {
    /// The settings section `name` of the scene file, `v` (absent: every default),
    /// checked for unknown keys and read.
    pub(super) fn settings_section(
        &self,
        v: Option<&Value>,
        name: &str,
        what: &str,
    ) -> Result<Read> {
        let keys: Vec<&str> = section(name).map(|s| s.key).collect();
        match v {
            Some(v) => self.settings_in(self.object(v, name, what, &keys)?, name),
            None => Ok(Vec::new()),
        }
    }

    /// The table's keys of section `name` that the object `m` gives, read and checked.
    pub(super) fn settings_in(&self, m: &Map<String, Value>, name: &str) -> Result<Read> {
        let mut out = Vec::new();
        for spec in section(name) {
            if let Some(v) = m.get(spec.key) {
                out.push((spec, self.setting(spec, v, &join(name, spec.key))?));
            }
        }
        Ok(out)
    }

    /// The value `v` at `p` as the setting `spec` takes it.
    fn setting(&self, spec: &SettingSpec, v: &Value, p: &str) -> Result<SettingValue> {
        Ok(match spec.kind {
            Kind::Count { min, max, .. } => SettingValue::Count(self.uint(v, p, min, max)?),
            Kind::Positive { max } => {
                let a = self.positive(v, p)?;
                if let Some(m) = max.filter(|m| a > *m) {
                    return Err(
                        self.err(p, format!("must be at most {m}, got {}", self.written(p)))
                    );
                }
                SettingValue::Real(a)
            }
            Kind::OpenUnit => {
                let a = self.number(v, p)?;
                if !(a > 0.0 && a < 1.0) {
                    return Err(self.err(
                        p,
                        format!("must lie strictly between 0 and 1, got {}", self.written(p)),
                    ));
                }
                SettingValue::Real(a)
            }
            Kind::Flag => SettingValue::Flag(v.as_bool().ok_or_else(|| {
                self.err(p, format!("expected true or false, found {}", kind_of(v)))
            })?),
            Kind::Choice { what, names } => {
                let s = self.string(v, p)?;
                let found = names().into_iter().find(|(n, _)| *n == s);
                let Some((n, _)) = found else {
                    return Err(self.err(
                        p,
                        format!(
                            "unknown {what} {}; expected {}",
                            quoted(s),
                            names_list(names)
                        ),
                    ));
                };
                SettingValue::Name(n)
            }
        })
    }

    /// The photon cache's pair of spacings, checked together: the smallest may not
    /// exceed the largest (`m` is the "photons" section, when the file has one).
    pub(super) fn check_spacings(&self, m: Option<&Value>, c: &CacheSettings) -> Result<()> {
        if c.min_spacing <= c.max_spacing {
            return Ok(());
        }
        let p = "photons";
        let given = |key: &str| {
            m.and_then(Value::as_object)
                .is_some_and(|m| m.contains_key(key))
        };
        // The values as written, or the defaults as computed where a key is absent.
        let shown = |key: &str, v: f32| {
            if given(key) {
                self.written(&join(p, key))
            } else {
                format!("{v} (its default)")
            }
        };
        Err(self.err(
            &join(p, "cache_min_spacing"),
            format!(
                "{} is larger than cache_max_spacing {}",
                shown("cache_min_spacing", c.min_spacing),
                shown("cache_max_spacing", c.max_spacing)
            ),
        ))
    }
}
