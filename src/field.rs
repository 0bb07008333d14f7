//! Errors in one field of an input description (a problem file, a vehicle
//! description), shared by every layer that reads descriptions: the field's
//! path (`model.bodies[2].mass`) and what is wrong with it.

use thiserror::Error;

/// An error in one field of a description.
#[derive(Clone, Debug, Error, PartialEq)]
#[error("field '{field}': {message}")]
pub struct FieldError {
    /// The field's path in the file, e.g. `model.contact.friction`.
    pub field: String,
    /// What is wrong, and what would be right.
    pub message: String,
}

impl FieldError {
    /// An error at `field` saying `message` (text, or another error).
    pub fn new(field: impl Into<String>, message: impl std::fmt::Display) -> Self {
        Self {
            field: field.into(),
            message: message.to_string(),
        }
    }
}

use serde::de::{self, DeserializeOwned, Deserializer, MapAccess, Visitor};
use serde::Deserialize;
use std::fmt;
use std::marker::PhantomData;

/// A JSON object read in file order that refuses duplicate keys (serde's maps
/// would silently keep the last one).
#[derive(Clone, Debug, PartialEq)]
pub struct UniqueMap<V>(pub Vec<(String, V)>);

impl<V> Default for UniqueMap<V> {
    fn default() -> Self {
        UniqueMap(Vec::new())
    }
}

impl<V> UniqueMap<V> {
    /// The value of `key`, if present.
    pub fn get(&self, key: &str) -> Option<&V> {
        self.0.iter().find(|(k, _)| k == key).map(|(_, v)| v)
    }
    /// The keys in file order.
    pub fn keys(&self) -> impl Iterator<Item = &str> {
        self.0.iter().map(|(k, _)| k.as_str())
    }
    /// The entries in file order.
    pub fn iter(&self) -> impl Iterator<Item = (&str, &V)> {
        self.0.iter().map(|(k, v)| (k.as_str(), v))
    }
    /// Number of entries.
    pub fn len(&self) -> usize {
        self.0.len()
    }
    /// True without entries.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

impl<V: serde::Serialize> serde::Serialize for UniqueMap<V> {
    /// As a JSON object in the entries' order.
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

impl<V> FromIterator<(String, V)> for UniqueMap<V> {
    fn from_iter<I: IntoIterator<Item = (String, V)>>(iter: I) -> Self {
        UniqueMap(iter.into_iter().collect())
    }
}

impl<'de, V: Deserialize<'de>> Deserialize<'de> for UniqueMap<V> {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct UniqueVisitor<V>(PhantomData<V>);
        impl<'de, V: Deserialize<'de>> Visitor<'de> for UniqueVisitor<V> {
            type Value = UniqueMap<V>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("an object with unique keys")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
                let mut entries: Vec<(String, V)> = Vec::new();
                while let Some(key) = map.next_key::<String>()? {
                    if entries.iter().any(|(k, _)| *k == key) {
                        return Err(de::Error::custom(format!("duplicate key '{key}'")));
                    }
                    let value = map.next_value()?;
                    entries.push((key, value));
                }
                Ok(UniqueMap(entries))
            }
        }
        deserializer.deserialize_map(UniqueVisitor(PhantomData))
    }
}

/// Separates a field path nested inside a tagged object from the message
/// in a serde error's text (see [`deserialize_tagged`]).
const PATH_MARK: char = '\u{1f}';

/// Join a field path and a path below it (`model` + `contact.law`, or
/// `bodies` + `[2].mass`); `.` is serde_path_to_error's empty path.
pub fn join_path(outer: &str, inner: &str) -> String {
    match (outer, inner) {
        (".", inner) | ("", inner) => inner.to_string(),
        (outer, "." | "") => outer.to_string(),
        (outer, inner) if inner.starts_with('[') => format!("{outer}{inner}"),
        (outer, inner) => format!("{outer}.{inner}"),
    }
}

/// Split a serde error's text into the field path nested in it by
/// [`deserialize_tagged`] (if any) and the message.
pub fn split_nested_path(message: &str) -> (Option<&str>, &str) {
    match message.split_once(PATH_MARK) {
        Some((path, rest)) => (Some(path), rest),
        None => (None, message),
    }
}

/// Deserialize an object whose `"kind"` names which of `kinds` it is:
/// `build(k, rest)` makes variant `kinds[k]` from the object without its
/// `kind` key. Unlike serde's internally tagged enums (which buffer the
/// object and lose the position inside it), an error inside keeps its
/// field path: the text carries it before a mark that
/// [`split_nested_path`] takes apart, so `model.contact.law` is reported,
/// not `model`. Duplicate keys are refused as everywhere in problem files.
pub fn deserialize_tagged<'de, D, T>(
    deserializer: D,
    kinds: &[&str],
    build: impl FnOnce(usize, serde_json::Value) -> Result<T, NestedError>,
) -> Result<T, D::Error>
where
    D: Deserializer<'de>,
{
    let object = UniqueMap::<serde_json::Value>::deserialize(deserializer)?;
    let mut rest = serde_json::Map::new();
    let mut kind = None;
    for (key, value) in object.0 {
        if key == "kind" {
            kind = Some(value);
        } else {
            rest.insert(key, value);
        }
    }
    let listed = kinds
        .iter()
        .map(|k| format!("`{k}`"))
        .collect::<Vec<_>>()
        .join(", ");
    let kind = match kind {
        None => return Err(de::Error::custom("missing field `kind`")),
        Some(serde_json::Value::String(kind)) => kind,
        Some(other) => {
            return Err(de::Error::custom(format!(
                "kind {other} is not a string; expected one of {listed}"
            )))
        }
    };
    let Some(index) = kinds.iter().position(|k| *k == kind) else {
        return Err(de::Error::custom(format!(
            "unknown variant `{kind}`, expected one of {listed}"
        )));
    };
    build(index, serde_json::Value::Object(rest)).map_err(|e| de::Error::custom(e.0))
}

/// An error inside a tagged object, its field path marked in the text.
#[derive(Debug)]
pub struct NestedError(String);

/// Deserialize `T` from the JSON `value` (the rest of a tagged object),
/// keeping the field path of an error for [`deserialize_tagged`].
pub fn from_nested<T: DeserializeOwned>(value: serde_json::Value) -> Result<T, NestedError> {
    serde_path_to_error::deserialize(value).map_err(|error| {
        let path = error.path().to_string();
        let message = error.into_inner().to_string();
        let (inner, message) = split_nested_path(&message);
        let path = join_path(&path, inner.unwrap_or("."));
        NestedError(format!("{path}{PATH_MARK}{message}"))
    })
}
