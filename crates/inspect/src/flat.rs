//! Reading back a model struct that flattens an internally tagged enum (its data)
//! beside fields of its own (`indent`, `text`), refusing a field that neither knows.
//!
//! serde's `#[serde(flatten)]` does not combine with `#[serde(deny_unknown_fields)]`:
//! the flattened part takes whatever keys are left, so a stray field would pass
//! silently. Here the struct's own keys are taken out of the object first, each part is
//! read from its own keys with unknown fields refused (the enum's variants and the
//! own-fields struct both deny them), and the enum's tag picks its variant as before.

use serde::de::{DeserializeOwned, Error};
use serde::{Deserialize, Deserializer};
use serde_json::{Map, Value};

/// Reads an object as its own fields `own_keys` (into `Own`) and the flattened rest
/// (into `Data`), each refusing what it does not know.
pub(crate) fn read_flat<'de, D, Own, Data>(d: D, own_keys: &[&str]) -> Result<(Own, Data), D::Error>
where
    D: Deserializer<'de>,
    Own: DeserializeOwned,
    Data: DeserializeOwned,
{
    let mut rest = Map::<String, Value>::deserialize(d)?;
    let own: Map<String, Value> = own_keys
        .iter()
        .filter_map(|k| rest.remove(*k).map(|v| (k.to_string(), v)))
        .collect();
    let own = Own::deserialize(Value::Object(own)).map_err(D::Error::custom)?;
    let data = Data::deserialize(Value::Object(rest)).map_err(D::Error::custom)?;
    Ok((own, data))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Deserialize, PartialEq)]
    #[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
    enum Data {
        Point { x: u32 },
    }

    #[derive(Debug, Deserialize, PartialEq)]
    #[serde(deny_unknown_fields)]
    struct Own {
        text: String,
    }

    fn read(json: &str) -> Result<(Own, Data), serde_json::Error> {
        let mut d = serde_json::Deserializer::from_str(json);
        read_flat(&mut d, &["text"])
    }

    #[test]
    fn both_parts_read_and_a_stray_field_is_refused() {
        let (own, data) = read(r#"{"kind": "point", "x": 3, "text": "t"}"#).unwrap();
        assert_eq!((own.text.as_str(), data), ("t", Data::Point { x: 3 }));
        let e = read(r#"{"kind": "point", "x": 3, "text": "t", "y": 1}"#).unwrap_err();
        assert!(e.to_string().contains("unknown field `y`"), "{e}");
        let e = read(r#"{"kind": "point", "x": 3}"#).unwrap_err();
        assert!(e.to_string().contains("missing field `text`"), "{e}");
    }
}
