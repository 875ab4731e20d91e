//! A strict serde deserialiser over a `toml::Value` tree, for the scenario schema and every other
//! parameter struct built from TOML or a Python dict.
//!
//! It differs from `toml::Value`'s own deserialiser in three ways, each closing a hole an input
//! could slip through:
//! - a struct (or an internally tagged enum) given as a list is refused: serde's derived structs
//!   accept a sequence of their fields in declaration order, so `reward = [0.5, 1, 0, 10]` would
//!   silently assign four weights by position;
//! - a `u64` field also accepts a decimal string, because TOML integers stop at `i64::MAX` while
//!   seeds and step counts use the full `u64` range (the bindings pass larger Python ints so);
//! - nesting deeper than [`MAX_NESTING`] is refused before it is recursed into;
//! - a key the result does not hold is refused: serde ignores the extra keys of a unit variant of
//!   an internally tagged enum (`motion = {kind = "static", typo = 1}`), so after deserialising,
//!   the result is serialised again and every input key must be found in it.
use serde::de::value::{MapDeserializer, SeqDeserializer};
use serde::de::{self, DeserializeOwned, IntoDeserializer, Visitor};
use serde::{forward_to_deserialize_any, Serialize, Serializer};
use toml::Value;

use crate::{Error, Result};

/// Deepest nesting of tables and lists accepted in a scenario, an override or a parameter dict
/// (the deepest real field, `uavs[i].sensor.matrix[x][z]`, is 5 levels down).
pub const MAX_NESTING: usize = 16;

/// Deserialises `T` from `value` strictly (see the module doc); the error is a
/// [`Error::Scenario`] whose path names the field at fault (`reward`, `uavs[0].sensor.sigma`).
pub fn from_value<T: DeserializeOwned + Serialize>(value: Value) -> Result<T> {
    check_depth(&value, "", 0)?;
    let parsed: T = serde_path_to_error::deserialize(Strict(value.clone())).map_err(|err| {
        let path = err.path().to_string();
        let path = if path == "." {
            "(top level)".to_string()
        } else {
            path
        };
        Error::Scenario {
            path,
            message: err.into_inner().to_string(),
        }
    })?;
    let written = Value::try_from(&parsed).map_err(|err| match above_i64(&value, "") {
        // A u64 beyond TOML's integers came in as its decimal string and fits its field, but
        // the field cannot hold more than `i64::MAX` (only seeds and step counts, written by
        // `serialize_u64`, can): every such field's valid range ends far below.
        Some((path, text)) => Error::Scenario {
            path,
            message: format!("must be at most {}, got {text}", i64::MAX),
        },
        None => Error::Scenario {
            path: "(top level)".into(),
            message: format!("cannot be written back as TOML: {err}"),
        },
    })?;
    check_keys_kept(&value, &written, "")?;
    Ok(parsed)
}

/// The path and text of the first decimal string in `value` that reads as a `u64` above
/// `i64::MAX` (how the bindings pass such an integer).
fn above_i64(value: &Value, path: &str) -> Option<(String, String)> {
    match value {
        Value::String(text) => text
            .parse::<u64>()
            .is_ok_and(|v| v > i64::MAX as u64)
            .then(|| (path.to_string(), text.clone())),
        Value::Table(table) => table
            .iter()
            .find_map(|(key, child)| above_i64(child, &join(path, key))),
        Value::Array(items) => items
            .iter()
            .enumerate()
            .find_map(|(i, child)| above_i64(child, &format!("{path}[{i}]"))),
        _ => None,
    }
}

/// Every key of `input` must be in `written` (the deserialised value serialised again).
fn check_keys_kept(input: &Value, written: &Value, path: &str) -> Result<()> {
    match (input, written) {
        (Value::Table(input), Value::Table(written)) => {
            for (key, child) in input {
                let child_path = join(path, key);
                match written.get(key) {
                    Some(kept) => check_keys_kept(child, kept, &child_path)?,
                    None => {
                        return Err(Error::Scenario {
                            path: child_path,
                            message: format!("unknown field `{key}`"),
                        })
                    }
                }
            }
            Ok(())
        }
        (Value::Array(input), Value::Array(written)) => input
            .iter()
            .zip(written)
            .enumerate()
            .try_for_each(|(i, (a, b))| check_keys_kept(a, b, &format!("{path}[{i}]"))),
        _ => Ok(()),
    }
}

/// Serialises a `u64` as a TOML integer when it fits in `i64`, else as its decimal string (which
/// [`from_value`] reads back), and as itself in a binary format: for `serialize_with` on seeds
/// and step counts.
pub fn serialize_u64<S: Serializer>(
    value: &u64,
    serializer: S,
) -> std::result::Result<S::Ok, S::Error> {
    if !serializer.is_human_readable() {
        // A binary format (a snapshot's postcard) holds every u64 as it is.
        return serializer.serialize_u64(*value);
    }
    match i64::try_from(*value) {
        Ok(v) => serializer.serialize_i64(v),
        Err(_) => serializer.serialize_str(&value.to_string()),
    }
}

/// Refuses a tree nested deeper than [`MAX_NESTING`] (iterating over children, recursing only
/// while under the bound, so a hostile depth costs nothing).
pub fn check_depth(value: &Value, path: &str, depth: usize) -> Result<()> {
    if depth > MAX_NESTING {
        return Err(Error::Scenario {
            path: if path.is_empty() {
                "(top level)".into()
            } else {
                path.into()
            },
            message: format!("nested more than {MAX_NESTING} levels deep"),
        });
    }
    match value {
        Value::Table(table) => table
            .iter()
            .try_for_each(|(key, child)| check_depth(child, &join(path, key), depth + 1)),
        Value::Array(items) => items
            .iter()
            .enumerate()
            .try_for_each(|(i, child)| check_depth(child, &format!("{path}[{i}]"), depth + 1)),
        _ => Ok(()),
    }
}

fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// Whether the visitor builds a struct or an internally tagged enum (its `expecting` text is
/// serde's `struct Name` / `internally tagged enum Name`): those must come from a table.
fn wants_table<'de, V: Visitor<'de>>(visitor: &V) -> bool {
    struct Expecting<'a, V>(&'a V);
    impl<'de, V: Visitor<'de>> std::fmt::Display for Expecting<'_, V> {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            self.0.expecting(f)
        }
    }
    let text = Expecting(visitor).to_string();
    text.starts_with("struct ") || text.starts_with("internally tagged enum ")
}

struct Strict(Value);

type DeError = de::value::Error;

impl<'de> IntoDeserializer<'de, DeError> for Strict {
    type Deserializer = Strict;
    fn into_deserializer(self) -> Strict {
        self
    }
}

impl<'de> de::Deserializer<'de> for Strict {
    type Error = DeError;

    fn deserialize_any<V: Visitor<'de>>(
        self,
        visitor: V,
    ) -> std::result::Result<V::Value, DeError> {
        match self.0 {
            Value::String(s) => visitor.visit_string(s),
            Value::Integer(i) => visitor.visit_i64(i),
            Value::Float(f) => visitor.visit_f64(f),
            Value::Boolean(b) => visitor.visit_bool(b),
            Value::Datetime(d) => visitor.visit_string(d.to_string()),
            Value::Array(items) => {
                if wants_table(&visitor) {
                    return Err(de::Error::custom(
                        "expected a table of named fields, got a list (fields are not positional)",
                    ));
                }
                let mut seq = SeqDeserializer::new(items.into_iter().map(Strict));
                let value = visitor.visit_seq(&mut seq)?;
                seq.end()?;
                Ok(value)
            }
            Value::Table(table) => {
                let mut map = MapDeserializer::new(table.into_iter().map(|(k, v)| (k, Strict(v))));
                let value = visitor.visit_map(&mut map)?;
                map.end()?;
                Ok(value)
            }
        }
    }

    fn deserialize_u64<V: Visitor<'de>>(
        self,
        visitor: V,
    ) -> std::result::Result<V::Value, DeError> {
        match self.0 {
            Value::String(s) => match s.parse::<u64>() {
                Ok(v) => visitor.visit_u64(v),
                Err(_) => Err(de::Error::invalid_value(
                    de::Unexpected::Str(&s),
                    &"an integer in 0..=18446744073709551615",
                )),
            },
            other => Strict(other).deserialize_any(visitor),
        }
    }

    fn deserialize_option<V: Visitor<'de>>(
        self,
        visitor: V,
    ) -> std::result::Result<V::Value, DeError> {
        visitor.visit_some(self)
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        visitor: V,
    ) -> std::result::Result<V::Value, DeError> {
        visitor.visit_newtype_struct(self)
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        _variants: &'static [&'static str],
        visitor: V,
    ) -> std::result::Result<V::Value, DeError> {
        match self.0 {
            Value::String(s) => visitor.visit_enum(s.into_deserializer()),
            other => Err(de::Error::invalid_type(
                unexpected(&other),
                &"a variant name",
            )),
        }
    }

    forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u128 f32 f64 char str string bytes byte_buf unit
        unit_struct seq tuple tuple_struct map struct identifier ignored_any
    }
}

fn unexpected(value: &Value) -> de::Unexpected<'_> {
    match value {
        Value::String(s) => de::Unexpected::Str(s),
        Value::Integer(i) => de::Unexpected::Signed(*i),
        Value::Float(f) => de::Unexpected::Float(*f),
        Value::Boolean(b) => de::Unexpected::Bool(*b),
        Value::Datetime(_) => de::Unexpected::Other("a datetime"),
        Value::Array(_) => de::Unexpected::Seq,
        Value::Table(_) => de::Unexpected::Map,
    }
}
