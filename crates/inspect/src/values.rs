//! The numbers of the view models: every float a view shows is held already rounded
//! to [`SIGNIFICANT_DIGITS`], so the JSON, the text, the figure captions and the page
//! all render the same value and cannot disagree.

use super::json::{num, SIGNIFICANT_DIGITS};
use glam::Vec3;
use photonscope_core::material::Rgb;
use schemars::{json_schema, JsonSchema, Schema, SchemaGenerator};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::borrow::Cow;

/// A float as the debugger shows it: rounded to [`SIGNIFICANT_DIGITS`] significant
/// digits when it is made. Serialised as a JSON number (whole numbers without a
/// fraction), or as `"NaN"`, `"inf"` or `"-inf"`, which JSON numbers cannot hold.
#[derive(Clone, Copy, Debug, Default, PartialEq, PartialOrd)]
pub struct Num(f64);

impl Num {
    /// `x` rounded to the shown digits.
    pub fn new(x: impl Into<f64>) -> Self {
        let x = x.into();
        Num(match num(x) {
            serde_json::Value::Number(n) => n.as_f64().unwrap_or(x),
            _ => x,
        })
    }

    /// The rounded value.
    pub fn get(self) -> f64 {
        self.0
    }
}

impl std::fmt::Display for Num {
    /// The value as text shows it (4 significant digits).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&super::text::sig(self.0))
    }
}

impl Serialize for Num {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        num(self.0).serialize(s)
    }
}

impl<'de> Deserialize<'de> for Num {
    /// A number as [`Serialize`] writes it: a JSON number, or `"NaN"`, `"inf"` or
    /// `"-inf"`. It was rounded when it was made, so it is taken as it is.
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        /// The two forms a number is written in.
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Written {
            Number(f64),
            Word(String),
        }
        match Written::deserialize(d)? {
            Written::Number(x) => Ok(Num(x)),
            Written::Word(w) => match w.as_str() {
                "NaN" => Ok(Num(f64::NAN)),
                "inf" => Ok(Num(f64::INFINITY)),
                "-inf" => Ok(Num(f64::NEG_INFINITY)),
                _ => Err(serde::de::Error::custom(format!(
                    "expected a number, \"NaN\", \"inf\" or \"-inf\", found \"{w}\""
                ))),
            },
        }
    }
}

impl JsonSchema for Num {
    fn schema_name() -> Cow<'static, str> {
        "Num".into()
    }

    fn json_schema(_: &mut SchemaGenerator) -> Schema {
        json_schema!({
            "description": format!("A float rounded to {SIGNIFICANT_DIGITS} significant digits; \"NaN\", \"inf\" and \"-inf\" stand for the values JSON numbers cannot hold"),
            "anyOf": [{ "type": "number" }, { "enum": ["NaN", "inf", "-inf"] }]
        })
    }
}

/// A vector or colour of three rounded numbers.
pub type Num3 = [Num; 3];

/// A vector as three rounded numbers.
pub fn v3(v: Vec3) -> Num3 {
    v.to_array().map(Num::new)
}

/// A colour as three rounded numbers.
pub fn c3(c: Rgb) -> Num3 {
    v3(c)
}

/// A double-precision vector as three rounded numbers.
pub fn d3(v: glam::DVec3) -> Num3 {
    v.to_array().map(Num::new)
}

/// `(x, y, z)` as text shows a vector of the model.
pub fn t3(v: &Num3) -> String {
    format!("({}, {}, {})", v[0], v[1], v[2])
}

/// The sum of a colour's channels.
pub fn sum3(v: &Num3) -> f64 {
    v.iter().map(|x| x.get()).sum()
}

/// A view model serialised in the layout of the dumps (`super::json::to_text`).
pub fn to_text<T: Serialize>(model: &T) -> String {
    super::json::to_text(&serde_json::to_value(model).unwrap_or_default())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn num_is_rounded_once_and_shown_the_same_everywhere() {
        let x = Num::new(1.0f64 / 3.0);
        assert_eq!(x.get(), 0.333333);
        assert_eq!(serde_json::to_string(&x).unwrap(), "0.333333");
        assert_eq!(x.to_string(), "0.3333");
        assert_eq!(serde_json::to_string(&Num::new(2.0)).unwrap(), "2");
        assert_eq!(
            serde_json::to_string(&Num::new(f64::NAN)).unwrap(),
            "\"NaN\""
        );
        // Rounding a rounded number changes nothing.
        assert_eq!(Num::new(x.get()), x);
    }
}
