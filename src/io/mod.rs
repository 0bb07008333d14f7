//! Result files. Each carries a `format` string with a version
//! (`bifur.series/1`, ...), the command line and bifur version that made it,
//! and every parameter value, so a result can be reproduced.
//!
//! Files are written as the run goes and are valid JSON after every record
//! (see [`stream::JsonRecordFile`]), so an interrupted run keeps what it
//! computed.

pub mod analysis;
pub mod branch;
pub mod creep;
pub mod curve;
pub mod formats;
pub mod geometry;
pub mod input;
pub mod partial;
pub mod patch;
pub mod recorders;
pub mod results;
pub mod sensitivity;
pub mod series;
pub mod shard;
pub mod stream;

use std::path::PathBuf;
use thiserror::Error;

/// Why a result or data file could not be read: the file, the line where
/// the fault is (text files) and what is wrong.
#[derive(Clone, Debug, Error, PartialEq)]
#[error("{}{}: {message}", .path.display(), .line.map(|l| format!(" line {l}")).unwrap_or_default())]
pub struct FileError {
    /// The file.
    pub path: PathBuf,
    /// The 1-based line of the fault, for text files.
    pub line: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl FileError {
    /// A fault of the file `path` as a whole.
    pub fn new(path: &std::path::Path, message: impl std::fmt::Display) -> Self {
        Self {
            path: path.to_path_buf(),
            line: None,
            message: message.to_string(),
        }
    }

    /// A fault at `line` of the text file `path`.
    pub fn at_line(path: &std::path::Path, line: usize, message: impl std::fmt::Display) -> Self {
        Self {
            path: path.to_path_buf(),
            line: Some(line),
            message: message.to_string(),
        }
    }
}

/// The record of type `T` in the JSON `value` read from `path`; the error
/// names the file and the field.
pub fn from_json<T: serde::de::DeserializeOwned>(
    path: &std::path::Path,
    value: serde_json::Value,
) -> Result<T, FileError> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let field = e.path().to_string();
        FileError::new(path, format!("field '{field}': {}", e.into_inner()))
    })
}
