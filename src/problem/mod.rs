//! Problem files (`problems/*.json`, format `bifur.problem/1`): reading,
//! checking, and turning them into a [`System`] with parameter values and an
//! initial state.
//!
//! This layer knows the generic parts of a problem file and the `ode`
//! model kind; the model kinds of higher layers (a railway vehicle) are
//! dispatched by `crate::models`, which builds the system and hands it to
//! [`Problem::from_parts`].
//!
//! Every error names the file and the field (or the line and column for JSON
//! syntax) and says what is wrong.

pub mod file;
pub mod ode_model;

pub use crate::field::FieldError;
use crate::system::System;
use file::{ProblemFile, ReadError, PROBLEM_FORMAT};
use std::fmt;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why a parameter or initial state cannot be set.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum OverrideError {
    /// The name is not a parameter (state) of the problem.
    #[error("'{name}' is not a {what} of problem '{problem}' ({what}s: {known})")]
    Unknown {
        /// `parameter` or `state`.
        what: &'static str,
        /// The name given.
        name: String,
        /// The problem's name.
        problem: String,
        /// The names it has, listed.
        known: String,
    },
    /// The value puts the model outside its domain.
    #[error("parameter '{name}' = {value} is outside the model's domain: {reason}")]
    OutsideDomain {
        /// The name given.
        name: String,
        /// The value given.
        value: f64,
        /// What the model refuses.
        reason: String,
    },
    /// The value is not finite.
    #[error("{what} '{name}' must be finite, not {value}")]
    NotFinite {
        /// `parameter` or `state`.
        what: &'static str,
        /// The name given.
        name: String,
        /// The value given.
        value: f64,
    },
}

/// Why a problem could not be loaded.
#[derive(Clone, Debug, Error, PartialEq)]
pub struct ProblemError {
    /// The problem file.
    pub file: PathBuf,
    /// The field path, when known.
    pub field: Option<String>,
    /// The line (from 1), when known.
    pub line: Option<usize>,
    /// The column (from 1), when known.
    pub column: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl ProblemError {
    /// The file could not be read at all.
    pub fn unreadable(path: &Path, error: &std::io::Error) -> Self {
        Self {
            file: path.to_path_buf(),
            field: None,
            line: None,
            column: None,
            message: format!("cannot read the file: {error}"),
        }
    }

    /// The file is not valid JSON or does not fit the format.
    pub fn unparsable(path: &Path, error: ReadError) -> Self {
        Self {
            file: path.to_path_buf(),
            field: error.field,
            line: error.line,
            column: error.column,
            message: error.message,
        }
    }

    /// A field of the file is wrong.
    pub fn in_field(path: &Path, error: FieldError) -> Self {
        Self {
            file: path.to_path_buf(),
            field: Some(error.field),
            line: None,
            column: None,
            message: error.message,
        }
    }
}

/// `FILE: field 'F' (line L, column C): message`, the parts that are known.
impl fmt::Display for ProblemError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some(field) = &self.field {
            write!(f, ": field '{field}'")?;
        }
        if let (Some(line), Some(column)) = (self.line, self.column) {
            write!(f, " (line {line}, column {column})")?;
        }
        write!(f, ": {}", self.message)
    }
}

/// A loaded problem: the system, the parameter values in use and the initial
/// state.
pub struct Problem {
    /// The problem's name.
    pub name: String,
    /// The file it was loaded from.
    pub file: PathBuf,
    /// What the problem is.
    pub description: Option<String>,
    /// Where the model and its numbers come from.
    pub source: Option<String>,
    /// The system of ODEs.
    pub system: Box<dyn System + Send + Sync>,
    /// FNV-1a hash of the problem file's text (16 hex digits), recorded in
    /// branch files so that a start from one is checked against the
    /// problem it was computed for.
    pub content_hash: String,
    /// Current parameter values (file defaults, then any overrides).
    pub parameters: Vec<f64>,
    /// Initial state (file values, zeros elsewhere, then any overrides).
    pub initial_state: Vec<f64>,
    /// Units by parameter or state name, where the file gives them.
    pub units: Vec<(String, String)>,
}

impl fmt::Debug for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Problem")
            .field("name", &self.name)
            .field("file", &self.file)
            .field("parameters", &self.parameters)
            .field("initial_state", &self.initial_state)
            .finish()
    }
}

impl<M> ProblemFile<M> {
    /// Check the parts every problem file has, before its model is built:
    /// the format string and the name.
    pub fn check_header(&self) -> Result<(), FieldError> {
        if self.format != PROBLEM_FORMAT {
            return Err(FieldError::new(
                "format",
                format!(
                    "'{}' is not a known format; expected '{PROBLEM_FORMAT}'",
                    self.format
                ),
            ));
        }
        if self.name.trim().is_empty() {
            return Err(FieldError::new("name", "the problem needs a name"));
        }
        Ok(())
    }
}

impl Problem {
    /// The problem of `file` (header checked) with its model built as
    /// `system`: initial state and units checked against the system's
    /// names. The system's own state units fill in those the file does not
    /// give.
    pub fn from_parts<M>(
        file: ProblemFile<M>,
        system: Box<dyn System + Send + Sync>,
        path: &Path,
    ) -> Result<Problem, FieldError> {
        let mut initial_state = vec![0.0; system.dimension()];
        for (name, value) in file.initial_state.iter() {
            let field = format!("initial_state.{name}");
            let i = system.state_index(name).ok_or_else(|| {
                FieldError::new(
                    &field,
                    format!(
                        "'{name}' is not a state (states: {})",
                        system.state_names().join(", ")
                    ),
                )
            })?;
            initial_state[i] = *value;
        }
        for (name, _) in file.units.iter() {
            if system.state_index(name).is_none() && system.parameter_index(name).is_none() {
                return Err(FieldError::new(
                    format!("units.{name}"),
                    format!("'{name}' is neither a state nor a parameter"),
                ));
            }
        }
        let mut units = file.units.0;
        for (i, name) in system.state_names().iter().enumerate() {
            if !units.iter().any(|(n, _)| n == name) {
                if let Some(unit) = system.state_unit(i) {
                    units.push((name.clone(), unit.to_string()));
                }
            }
        }
        for (i, name) in system.output_names().iter().enumerate() {
            if let Some(unit) = system.output_unit(i) {
                units.push((name.clone(), unit.to_string()));
            }
        }
        Ok(Problem {
            name: file.name,
            file: path.to_path_buf(),
            description: file.description,
            source: file.source,
            parameters: system.default_parameters(),
            system,
            initial_state,
            units,
            content_hash: String::new(),
        })
    }

    /// Set a parameter by name; the error lists the known names.
    pub fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), OverrideError> {
        let names = self.system.parameter_names();
        match names.iter().position(|n| n == name) {
            Some(i) if value.is_finite() => {
                let previous = std::mem::replace(&mut self.parameters[i], value);
                if let Err(reason) = self.system.check_parameters(&self.parameters) {
                    self.parameters[i] = previous;
                    return Err(OverrideError::OutsideDomain {
                        name: name.to_string(),
                        value,
                        reason,
                    });
                }
                Ok(())
            }
            Some(_) => Err(OverrideError::NotFinite {
                what: "parameter",
                name: name.to_string(),
                value,
            }),
            None => Err(OverrideError::Unknown {
                what: "parameter",
                name: name.to_string(),
                problem: self.name.clone(),
                known: if names.is_empty() {
                    "none".to_string()
                } else {
                    names.join(", ")
                },
            }),
        }
    }

    /// Set an initial state component by name; the error lists the states.
    pub fn set_initial_state(&mut self, name: &str, value: f64) -> Result<(), OverrideError> {
        match self.system.state_index(name) {
            Some(i) if value.is_finite() => {
                self.initial_state[i] = value;
                Ok(())
            }
            Some(_) => Err(OverrideError::NotFinite {
                what: "state",
                name: name.to_string(),
                value,
            }),
            None => Err(OverrideError::Unknown {
                what: "state",
                name: name.to_string(),
                problem: self.name.clone(),
                known: self.system.state_names().join(", "),
            }),
        }
    }

    /// Every known unit by parameter or state name, for a result file's
    /// `units` field (what lets a plot show metres as mm).
    pub fn unit_map(&self) -> crate::field::UniqueMap<String> {
        crate::field::UniqueMap(self.units.clone())
    }

    /// The unit of a parameter or state, if the file gives one.
    pub fn unit(&self, name: &str) -> Option<&str> {
        self.units
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, u)| u.as_str())
    }
}

/// The environment variable naming more directories of problem files
/// (separated like `PATH`).
pub const PROBLEMS_VARIABLE: &str = "BIFUR_PROBLEMS";

/// A problem name that no search place holds.
#[derive(Clone, Debug, Error, PartialEq)]
#[error("no problem file '{name}': looked for {}", .searched.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", "))]
pub struct ProblemNotFound {
    /// The name or path given.
    pub name: String,
    /// Every file looked for, in order.
    pub searched: Vec<PathBuf>,
}

/// Where a bundled problem name is looked for, in order: `./problems`, each
/// directory of `BIFUR_PROBLEMS`, and the `problems/` of the source tree
/// bifur was built from (so `bifur simulate lorenz` works from any
/// directory on the machine that built it).
pub fn problem_directories() -> Vec<PathBuf> {
    let mut directories = vec![PathBuf::from("problems")];
    if let Some(paths) = std::env::var_os(PROBLEMS_VARIABLE) {
        directories.extend(std::env::split_paths(&paths).filter(|p| !p.as_os_str().is_empty()));
    }
    directories.push(Path::new(env!("CARGO_MANIFEST_DIR")).join("problems"));
    directories
}

/// Find a problem: `name_or_path` as a path if it exists, else
/// `NAME.json` in each of [`problem_directories`]. The error lists every
/// place looked in.
pub fn resolve_problem_path(name_or_path: &str) -> Result<PathBuf, ProblemNotFound> {
    let direct = PathBuf::from(name_or_path);
    // Anything that exists and is not a directory is read (and a device or
    // pipe stopped by the size limit of the reader).
    if direct.exists() && !direct.is_dir() {
        return Ok(direct);
    }
    let mut searched = vec![direct.clone()];
    // A name, not a path: look in the problem directories.
    if direct.components().count() == 1 {
        let file = if direct.extension().is_some_and(|e| e == "json") {
            direct.clone()
        } else {
            PathBuf::from(format!("{name_or_path}.json"))
        };
        for directory in problem_directories() {
            let candidate = directory.join(&file);
            if candidate.is_file() {
                return Ok(candidate);
            }
            searched.push(candidate);
        }
    }
    Err(ProblemNotFound {
        name: name_or_path.to_string(),
        searched,
    })
}
