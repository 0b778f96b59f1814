//! Typed MCAP metadata records. A record is a map of string keys to string values; a struct is
//! stored one key per top-level field: strings as they are, everything else as compact JSON,
//! and `None` (JSON `null`) left out.
//!
//! Reading is the inverse, field by field: a string field takes the value as it is (or, when
//! the value is itself a JSON string literal, as older `wbc.play.summary` records wrote
//! strings, its text), a top-level number is parsed exactly (as Rust parses it), anything else
//! is JSON. A missing key reads as `None` for an optional field; keys the struct does not name
//! are ignored.

use std::collections::BTreeMap;

use serde::de::{self, DeserializeOwned, DeserializeSeed, IntoDeserializer, MapAccess, Visitor};
use serde::{Deserializer, Serialize, forward_to_deserialize_any};
use serde_json::value::RawValue;

/// Why a value could not be stored in, or read from, a metadata record.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MetadataError {
    /// The value is not a struct of named fields.
    #[error("not a record of named fields: {0}")]
    NotARecord(String),
    /// One key's value does not read as its field.
    #[error("key {key} = {value}: {message}")]
    Field {
        /// The key.
        key: String,
        /// The value found (shortened).
        value: String,
        /// What is wrong.
        message: String,
    },
    /// The record as a whole (e.g. a missing key).
    #[error("{0}")]
    Invalid(String),
}

impl de::Error for MetadataError {
    fn custom<T: std::fmt::Display>(msg: T) -> Self {
        Self::Invalid(msg.to_string())
    }
}

/// `value` as a metadata record: one key per top-level field, strings raw, everything else as
/// compact JSON (objects with their fields in declaration order), `null` fields left out.
pub fn to_metadata<T: Serialize>(value: &T) -> Result<BTreeMap<String, String>, MetadataError> {
    let text =
        serde_json::to_string(value).map_err(|e| MetadataError::NotARecord(e.to_string()))?;
    let fields: BTreeMap<String, Box<RawValue>> = serde_json::from_str(&text).map_err(|_| {
        let what = serde_json::from_str::<serde_json::Value>(&text).map_or("?", |v| kind(&v));
        MetadataError::NotARecord(format!("a JSON {what}"))
    })?;
    let mut out = BTreeMap::new();
    for (k, v) in fields {
        let raw = v.get();
        if raw == "null" {
            continue;
        }
        let value = if raw.starts_with('"') {
            serde_json::from_str::<String>(raw).map_err(|e| MetadataError::Field {
                key: k.clone(),
                value: shorten(raw),
                message: e.to_string(),
            })?
        } else {
            raw.to_string()
        };
        out.insert(k, value);
    }
    Ok(out)
}

/// The struct stored in `record` by [`to_metadata`]; an error names the key at fault.
pub fn from_metadata<T: DeserializeOwned>(
    record: &BTreeMap<String, String>,
) -> Result<T, MetadataError> {
    T::deserialize(RecordDeserializer {
        entries: record.iter(),
        current: None,
    })
}

fn kind(v: &serde_json::Value) -> &'static str {
    match v {
        serde_json::Value::Null => "null",
        serde_json::Value::Bool(_) => "boolean",
        serde_json::Value::Number(_) => "number",
        serde_json::Value::String(_) => "string",
        serde_json::Value::Array(_) => "array",
        serde_json::Value::Object(_) => "object",
    }
}

/// The whole record, as a map.
struct RecordDeserializer<'a> {
    entries: std::collections::btree_map::Iter<'a, String, String>,
    current: Option<(&'a str, &'a str)>,
}

impl<'de> Deserializer<'de> for RecordDeserializer<'de> {
    type Error = MetadataError;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Self::Error> {
        visitor.visit_map(self)
    }

    forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        option unit unit_struct newtype_struct seq tuple tuple_struct map struct enum
        identifier ignored_any
    }
}

impl<'de> MapAccess<'de> for RecordDeserializer<'de> {
    type Error = MetadataError;

    fn next_key_seed<K: DeserializeSeed<'de>>(
        &mut self,
        seed: K,
    ) -> Result<Option<K::Value>, Self::Error> {
        let Some((k, v)) = self.entries.next() else {
            return Ok(None);
        };
        self.current = Some((k, v));
        seed.deserialize(k.as_str().into_deserializer()).map(Some)
    }

    fn next_value_seed<V: DeserializeSeed<'de>>(
        &mut self,
        seed: V,
    ) -> Result<V::Value, Self::Error> {
        let (key, raw) = self
            .current
            .take()
            .ok_or_else(|| MetadataError::Invalid("a value without its key".into()))?;
        seed.deserialize(FieldDeserializer { raw })
            .map_err(|e| MetadataError::Field {
                key: key.to_string(),
                value: shorten(raw),
                message: match e {
                    MetadataError::Field { message, .. } | MetadataError::Invalid(message) => {
                        message
                    }
                    MetadataError::NotARecord(m) => m,
                },
            })
    }
}

/// The first 60 characters of `raw`, for messages.
fn shorten(raw: &str) -> String {
    match raw.char_indices().nth(60) {
        Some((i, _)) => format!("{}…", &raw[..i]),
        None => raw.to_string(),
    }
}

/// One value of the record.
struct FieldDeserializer<'a> {
    raw: &'a str,
}

impl FieldDeserializer<'_> {
    fn json(&self) -> Result<serde_json::Value, MetadataError> {
        serde_json::from_str(self.raw).map_err(|e| MetadataError::Invalid(e.to_string()))
    }

    /// The value as a number Rust parses exactly, when it is one in JSON's syntax.
    fn number(&self) -> Option<f64> {
        let t = self.raw.trim();
        let starts = t.starts_with(|c: char| c == '-' || c.is_ascii_digit());
        if starts && serde_json::from_str::<serde_json::Number>(t).is_ok() {
            t.parse().ok()
        } else {
            None
        }
    }
}

fn json_err(e: serde_json::Error) -> MetadataError {
    MetadataError::Invalid(e.to_string())
}

impl<'de> Deserializer<'de> for FieldDeserializer<'de> {
    type Error = MetadataError;

    /// JSON where the value is JSON, else the text as a string.
    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Self::Error> {
        match self.json() {
            Ok(v) => v.deserialize_any(visitor).map_err(json_err),
            Err(_) => visitor.visit_borrowed_str(self.raw),
        }
    }

    fn deserialize_str<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Self::Error> {
        match self.json() {
            Ok(serde_json::Value::String(s)) if self.raw.starts_with('"') => {
                visitor.visit_string(s)
            }
            _ => visitor.visit_borrowed_str(self.raw),
        }
    }

    fn deserialize_string<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Self::Error> {
        self.deserialize_str(visitor)
    }

    fn deserialize_f64<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Self::Error> {
        match self.number() {
            Some(x) => visitor.visit_f64(x),
            None => self.deserialize_any(visitor),
        }
    }

    fn deserialize_f32<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Self::Error> {
        self.deserialize_f64(visitor)
    }

    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Self::Error> {
        if self.raw == "null" {
            visitor.visit_none()
        } else {
            visitor.visit_some(self)
        }
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        visitor: V,
    ) -> Result<V::Value, Self::Error> {
        visitor.visit_newtype_struct(self)
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        name: &'static str,
        variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, Self::Error> {
        match self.json() {
            Ok(v) => v
                .deserialize_enum(name, variants, visitor)
                .map_err(json_err),
            Err(_) => self
                .raw
                .into_deserializer()
                .deserialize_enum(name, variants, visitor),
        }
    }

    forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 char bytes byte_buf unit unit_struct
        seq tuple tuple_struct map struct identifier ignored_any
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    #[serde(rename_all = "lowercase")]
    enum Kind {
        Push,
        Pull,
    }

    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    struct Inner {
        a: [f64; 2],
        b: Vec<String>,
    }

    #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
    struct Record {
        name: String,
        numeric_name: String,
        kind: Kind,
        dt_s: f64,
        count: u64,
        flag: bool,
        maybe: Option<f64>,
        nothing: Option<f64>,
        note: Option<String>,
        inner: Inner,
        list: Vec<f64>,
    }

    fn sample() -> Record {
        Record {
            name: "push_box_10kg".into(),
            numeric_name: "2024".into(),
            kind: Kind::Pull,
            dt_s: 0.1 + 0.2,
            count: 7,
            flag: true,
            maybe: Some(-std::f64::consts::FRAC_PI_2),
            nothing: None,
            note: Some("a \"quoted\" note, with {braces}".into()),
            inner: Inner {
                a: [1e-6, 12.0],
                b: vec!["x".into()],
            },
            list: vec![0.005, 1.0 / 3.0],
        }
    }

    #[test]
    fn a_struct_round_trips_one_key_per_field() {
        let r = sample();
        let m = to_metadata(&r).unwrap();
        assert_eq!(m["name"], "push_box_10kg");
        assert_eq!(m["numeric_name"], "2024");
        assert_eq!(m["kind"], "pull");
        assert_eq!(m["flag"], "true");
        assert_eq!(m["inner"], r#"{"a":[1e-6,12.0],"b":["x"]}"#);
        assert!(!m.contains_key("nothing"), "None is left out");
        let back: Record = from_metadata(&m).unwrap();
        assert_eq!(back, r);
        // Exactly: the top-level number is parsed as Rust parses it.
        assert_eq!(back.dt_s.to_bits(), r.dt_s.to_bits());
    }

    #[test]
    fn older_spellings_read_too() {
        let mut m = to_metadata(&sample()).unwrap();
        m.insert("dt_s".into(), format!("{}", 0.1 + 0.2));
        m.insert("nothing".into(), "null".into());
        m.insert("note".into(), r#""quoted json""#.into());
        m.insert("extra".into(), "ignored".into());
        let back: Record = from_metadata(&m).unwrap();
        assert_eq!(back.nothing, None);
        assert_eq!(back.note.as_deref(), Some("quoted json"));
    }

    #[test]
    fn a_bad_value_names_its_key() {
        let mut m = to_metadata(&sample()).unwrap();
        m.insert("dt_s".into(), "fast".into());
        let e = from_metadata::<Record>(&m).unwrap_err();
        assert!(
            matches!(&e, MetadataError::Field { key, value, .. } if key == "dt_s" && value == "fast"),
            "{e}"
        );
        m.insert("dt_s".into(), "0.1".into());
        m.insert("kind".into(), "shove".into());
        let e = from_metadata::<Record>(&m).unwrap_err().to_string();
        assert!(e.contains("kind = shove") && e.contains("push"), "{e}");
        m.remove("kind");
        let e = from_metadata::<Record>(&m).unwrap_err().to_string();
        assert!(e.contains("missing field `kind`"), "{e}");
        assert!(matches!(
            to_metadata(&[1.0, 2.0]),
            Err(MetadataError::NotARecord(_))
        ));
    }
}
