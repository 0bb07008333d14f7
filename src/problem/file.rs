//! The problem file format `bifur.problem/1` as plain data, and its reading
//! with errors that give the field path and the line and column.

pub use crate::field::UniqueMap;
use crate::field::{join_path, split_nested_path};
use serde::de::DeserializeOwned;
use serde::Deserialize;

/// The format string a problem file must carry.
pub const PROBLEM_FORMAT: &str = "bifur.problem/1";

/// A whole problem file; `M` is the model's description, whose kinds the
/// layer that knows them all supplies (`crate::models::ModelSpec`).
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProblemFile<M> {
    /// The format name and version (`bifur.problem/1`).
    pub format: String,
    /// The problem's name.
    pub name: String,
    /// What the problem is, in a sentence or two.
    #[serde(default)]
    pub description: Option<String>,
    /// Where the model and its numbers come from (papers, codes).
    #[serde(default)]
    pub source: Option<String>,
    /// The model: ODEs as text or a railway vehicle.
    pub model: M,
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

/// `"kind": "ode"`: states and their equations as text.
#[derive(Clone, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OdeModelSpec {
    /// State names, in order.
    pub states: Vec<String>,
    /// Each state's equation `dx/dt = ...`, as text.
    pub equations: UniqueMap<String>,
    /// Named intermediate expressions the equations may use.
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
    /// The field path (`parameters.mu`), when known.
    pub field: Option<String>,
    /// The line (from 1), when known.
    pub line: Option<usize>,
    /// The column (from 1), when known.
    pub column: Option<usize>,
    /// What is wrong.
    pub message: String,
}

/// Parse `text` as a problem file.
pub fn parse_problem<M: DeserializeOwned>(text: &str) -> Result<ProblemFile<M>, ReadError> {
    let mut json = serde_json::Deserializer::from_str(text);
    let result: Result<ProblemFile<M>, _> = serde_path_to_error::deserialize(&mut json);
    let problem = result.map_err(|error| {
        let path = error.path().to_string();
        let inner = error.into_inner();
        // serde_json appends " at line L column C"; we report those separately.
        let message = inner.to_string();
        let message = match message.rfind(" at line ") {
            Some(at) => &message[..at],
            None => &message,
        };
        // Inside a tagged object the path below it travels in the text.
        let (nested, message) = split_nested_path(message);
        let path = join_path(&path, nested.unwrap_or("."));
        let field = (path != "." && !path.is_empty() && !inner.is_syntax() && !inner.is_eof())
            .then_some(path);
        let message = message.to_string();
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
