//! [`LearnerSettings`]: one learner's settings in serde form, the learner's name and its
//! fields, whatever the learner's settings type; what settings files, `--learner-config`,
//! Python's `settings=` and the tuner's sampler hold, for a built-in learner or one
//! registered by another crate ([`super::registry`]).
//!
//! The serde form is the settings files' (SPEC §10): one table named after the learner
//! with any subset of its fields, `{"spsa": {"a": 0.5}}` or, in TOML, `[spsa]` then
//! `a = 0.5`. Deserializing reads only that shape; the fields are checked, completed with
//! the reference values and validated by the learner's registry entry
//! ([`super::Registry::resolve`], or [`LearnerSettings::validate`] for the built-ins), which
//! returns them complete and in the settings type's field order, the order they are
//! written in. Values keep their exact serde value (an `f64` stays the same `f64`).

use std::fmt;

use serde::de::{self, IgnoredAny, MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use serde_json::Value;

use super::settings_error::SettingsError;

/// The settings of one learner: its registry name and (some of) its fields.
#[derive(Debug, Clone, PartialEq)]
pub struct LearnerSettings {
    learner: String,
    fields: Vec<(String, Value)>,
}

impl LearnerSettings {
    /// `typed` (a settings value of the learner `learner`) in serde form, its fields in
    /// the type's order.
    pub fn from_typed<S: Serialize>(learner: &str, typed: &S) -> Self {
        LearnerSettings {
            learner: learner.to_owned(),
            fields: ordered_fields(typed),
        }
    }

    /// Unchecked settings of `learner` from the fields of the object `fields` (anything
    /// else gives none); check them with [`super::Registry::resolve`].
    pub fn from_fields(learner: &str, fields: serde_json::Map<String, Value>) -> Self {
        LearnerSettings {
            learner: learner.to_owned(),
            fields: fields.into_iter().collect(),
        }
    }

    /// The registry name of the learner these settings are for.
    pub fn learner(&self) -> &str {
        &self.learner
    }

    /// The value of `field`, if the settings give it.
    pub fn get(&self, field: &str) -> Option<&Value> {
        self.fields.iter().find(|(k, _)| k == field).map(|(_, v)| v)
    }

    /// Sets `field` to `value` (in its place, or after the others).
    pub fn set(&mut self, field: &str, value: Value) {
        match self.fields.iter_mut().find(|(k, _)| k == field) {
            Some((_, v)) => *v = value,
            None => self.fields.push((field.to_owned(), value)),
        }
    }

    /// The fields, in order.
    pub fn fields(&self) -> impl Iterator<Item = (&str, &Value)> {
        self.fields.iter().map(|(k, v)| (k.as_str(), v))
    }

    /// The fields as a JSON object.
    pub fn fields_value(&self) -> Value {
        Value::Object(self.fields.iter().cloned().collect())
    }

    /// The settings as the learner's settings type `S` (the fields it leaves out at `S`'s
    /// defaults; not validated).
    pub fn typed<S: serde::de::DeserializeOwned>(&self) -> Result<S, SettingsError> {
        serde_json::from_value(self.fields_value()).map_err(|e| SettingsError::Fields {
            learner: self.learner.clone(),
            message: e.to_string(),
        })
    }
}

/// The top-level fields of `typed`'s serde form, in its order, with their exact values
/// (taken from [`serde_json::to_value`], the order from the serialized text; nothing is
/// parsed back from text). A value that does not serialize as a map gives no fields.
fn ordered_fields<S: Serialize>(typed: &S) -> Vec<(String, Value)> {
    let Ok(Value::Object(mut values)) = serde_json::to_value(typed) else {
        return Vec::new();
    };
    let order = serde_json::to_string(typed)
        .ok()
        .and_then(|t| serde_json::from_str::<KeyOrder>(&t).ok())
        .map(|k| k.0)
        .unwrap_or_default();
    let mut out: Vec<(String, Value)> = order
        .into_iter()
        .filter_map(|k| values.remove(&k).map(|v| (k, v)))
        .collect();
    out.extend(values);
    out
}

/// The keys of a JSON object, in the text's order.
struct KeyOrder(Vec<String>);

impl<'de> Deserialize<'de> for KeyOrder {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = KeyOrder;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a map")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<KeyOrder, A::Error> {
                let mut keys = Vec::new();
                while let Some((k, IgnoredAny)) = map.next_entry::<String, IgnoredAny>()? {
                    keys.push(k);
                }
                Ok(KeyOrder(keys))
            }
        }
        d.deserialize_map(V)
    }
}

/// A learner's fields, in the input's order.
struct Fields(Vec<(String, Value)>);

impl<'de> Deserialize<'de> for Fields {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Fields;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a table of the learner's settings fields")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Fields, A::Error> {
                let mut fields: Vec<(String, Value)> = Vec::new();
                while let Some((k, v)) = map.next_entry::<String, Value>()? {
                    if fields.iter().any(|(o, _)| *o == k) {
                        return Err(de::Error::custom(format!("field `{k}` twice")));
                    }
                    fields.push((k, v));
                }
                Ok(Fields(fields))
            }
        }
        d.deserialize_map(V)
    }
}

struct FieldsRef<'a>(&'a [(String, Value)]);

impl Serialize for FieldsRef<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in self.0 {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

impl Serialize for LearnerSettings {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(1))?;
        map.serialize_entry(&self.learner, &FieldsRef(&self.fields))?;
        map.end()
    }
}

impl<'de> Deserialize<'de> for LearnerSettings {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = LearnerSettings;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("one table named after the learner, e.g. `{\"spsa\": {\"a\": 0.5}}`")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<LearnerSettings, A::Error> {
                let Some((learner, Fields(fields))) = map.next_entry::<String, Fields>()? else {
                    return Err(de::Error::custom(
                        "no learner table: give one named after the learner, e.g. `[spsa]`",
                    ));
                };
                if let Some(other) = map.next_key::<String>()? {
                    return Err(de::Error::custom(format!(
                        "two learner tables, `{learner}` and `{other}`: give one"
                    )));
                }
                Ok(LearnerSettings { learner, fields })
            }
        }
        d.deserialize_map(V)
    }
}
