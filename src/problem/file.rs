//! The problem file format `bifur.problem/1` as plain data, and its reading
//! with errors that give the field path and the line and column.

use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::Deserialize;
use std::fmt;
use std::marker::PhantomData;

/// The format string a problem file must carry.
pub const PROBLEM_FORMAT: &str = "bifur.problem/1";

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
    pub fn get(&self, key: &str) -> Option<&V> {
        self.0.iter().find(|(k, _)| k == key).map(|(_, v)| v)
    }
    pub fn keys(&self) -> impl Iterator<Item = &str> {
        self.0.iter().map(|(k, _)| k.as_str())
    }
    pub fn iter(&self) -> impl Iterator<Item = (&str, &V)> {
        self.0.iter().map(|(k, v)| (k.as_str(), v))
    }
    pub fn len(&self) -> usize {
        self.0.len()
    }
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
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

/// A whole problem file.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProblemFile {
    pub format: String,
    pub name: String,
    #[serde(default)]
    pub description: Option<String>,
    /// Where the model and its numbers come from (papers, codes).
    #[serde(default)]
    pub source: Option<String>,
    pub model: ModelSpec,
    /// Parameter names and default values.
    #[serde(default)]
    pub parameters: UniqueMap<f64>,
    /// Units of parameters (and states), for `bifur info`.
    #[serde(default)]
    pub units: UniqueMap<String>,
    /// Initial state values by name; states not listed start at zero.
    #[serde(default)]
    pub initial_state: UniqueMap<f64>,
}

/// The model inside a problem file, by kind.
#[derive(Clone, Debug, Deserialize)]
#[serde(tag = "kind")]
pub enum ModelSpec {
    /// Equations written as expressions.
    #[serde(rename = "ode")]
    Ode(OdeModelSpec),
    /// A railway vehicle assembled from bodies, suspension and contact.
    #[serde(rename = "railway")]
    Railway(Box<crate::rail::vehicle::spec::RailwaySpec>),
}

/// `"kind": "ode"`: states and their equations as text.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OdeModelSpec {
    pub states: Vec<String>,
    pub equations: UniqueMap<String>,
    #[serde(default)]
    pub definitions: UniqueMap<String>,
    /// Each state mapped to a state or its negative (`"x": "-x"`); states not
    /// listed map to themselves.
    #[serde(default)]
    pub symmetry: Option<UniqueMap<String>>,
}

/// Why a file could not be read: the field path (`parameters.mu`) when known,
/// the line and column when known, and the message.
#[derive(Clone, Debug, PartialEq)]
pub struct ReadError {
    pub field: Option<String>,
    pub line: Option<usize>,
    pub column: Option<usize>,
    pub message: String,
}

/// Parse `text` as a problem file.
pub fn parse_problem(text: &str) -> Result<ProblemFile, ReadError> {
    let mut json = serde_json::Deserializer::from_str(text);
    let result: Result<ProblemFile, _> = serde_path_to_error::deserialize(&mut json);
    let problem = result.map_err(|error| {
        let path = error.path().to_string();
        let inner = error.into_inner();
        let field = (path != "." && !inner.is_syntax() && !inner.is_eof()).then_some(path);
        // serde_json appends " at line L column C"; we report those separately.
        let message = inner.to_string();
        let message = match message.rfind(" at line ") {
            Some(at) => message[..at].to_string(),
            None => message,
        };
        ReadError {
            field,
            line: Some(inner.line()),
            column: Some(inner.column()),
            message,
        }
    })?;
    json.end().map_err(|error| ReadError {
        field: None,
        line: Some(error.line()),
        column: Some(error.column()),
        message: "unexpected text after the end of the JSON object".into(),
    })?;
    Ok(problem)
}
