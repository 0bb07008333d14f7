//! Result files of the analysis commands (`bifur.sweep/1`, `bifur.poincare/1`,
//! `bifur.lyapunov/1`, `bifur.map/1`): a header naming the format, the
//! problem, the command and the version, one array of records written as
//! they are computed (valid JSON after each), and closing fields
//! `stop_reason`, `complete`, `stats`.

use super::stream::JsonRecordFile;
use crate::field::UniqueMap;
use serde::Serialize;
use serde_json::Value;
use std::io;
use std::path::Path;

/// The fields every result file begins with.
#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct ResultHeader {
    /// The format name and version.
    pub format: String,
    /// The problem's name.
    pub problem: String,
    /// The command line that wrote the file.
    pub command: String,
    /// The bifur version that wrote the file.
    pub version: String,
    /// SI units by state or parameter name (absent before 0.2).
    #[serde(default, skip_serializing_if = "UniqueMap::is_empty")]
    pub units: UniqueMap<String>,
}

impl ResultHeader {
    /// The header of a `format` file of `problem` made by `command`.
    pub fn new(format: &str, problem: &str, command: String) -> Self {
        Self {
            format: format.into(),
            problem: problem.into(),
            command,
            version: crate::VERSION.into(),
            units: UniqueMap::default(),
        }
    }

    /// The same header with the problem's units.
    pub fn with_units(mut self, units: UniqueMap<String>) -> Self {
        self.units = units;
        self
    }
}

/// A result file being written record by record.
pub struct ResultFile {
    file: JsonRecordFile,
}

impl ResultFile {
    /// Create `path` with the fields of `header` (which begins with the
    /// format, the problem, the command and the version) and an empty
    /// array `array_name`.
    pub fn create<H: Serialize>(path: &Path, header: &H, array_name: &str) -> io::Result<Self> {
        let fields = match serde_json::to_value(header)? {
            Value::Object(map) => map,
            _ => return Err(io::Error::other("a header must serialize to an object")),
        };
        let mut file = JsonRecordFile::create(path, &fields, array_name)?;
        file.set_trailer("complete", &false)?;
        file.flush()?;
        Ok(Self { file })
    }

    /// Append one record and flush (the file stays valid JSON).
    pub fn push<T: Serialize>(&mut self, record: &T) -> io::Result<()> {
        self.file.push(record)?;
        self.file.flush()
    }

    /// Records written so far.
    pub fn len(&self) -> usize {
        self.file.len()
    }

    /// True before the first record.
    pub fn is_empty(&self) -> bool {
        self.file.is_empty()
    }

    /// Set a closing field (written at the next push or finish).
    pub fn set_trailer<T: Serialize>(&mut self, key: &str, value: &T) -> io::Result<()> {
        self.file.set_trailer(key, value)
    }

    /// Close with the stop reason and statistics, and move the file onto
    /// its target.
    pub fn finish<T: Serialize>(
        &mut self,
        stop_reason: &str,
        complete: bool,
        stats: &T,
    ) -> io::Result<()> {
        self.file.set_trailer("stop_reason", &stop_reason)?;
        self.file.set_trailer("complete", &complete)?;
        self.file.set_trailer("stats", stats)?;
        self.file.commit()
    }
}
