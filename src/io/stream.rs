//! A JSON object with one growing array of records, kept valid on disk.
//!
//! Layout: `{ header fields..., "NAME": [ records... ], trailer fields... }`.
//! Each flush seeks back to the end of the last record and rewrites only the
//! new records and the (small) trailer, so the file is complete JSON after
//! every flush and the cost per record is independent of the file size.
//!
//! The file is written as its partial file (`NAME.partial.json`, see
//! [`crate::io::partial`]) and moved onto its target by
//! [`JsonRecordFile::commit`]; a run that fails before leaves the target
//! untouched and what it wrote in the partial file.

use serde::Serialize;
use serde_json::{Map, Value};
use std::fs::File;
use std::io::{self, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use crate::io::partial::{begin, commit};

/// A result file being written record by record.
pub struct JsonRecordFile {
    file: File,
    /// The target, written when the run commits.
    path: PathBuf,
    /// Where the records go until then.
    partial: PathBuf,
    committed: bool,
    /// Byte offset just past the last record written to disk.
    records_end: u64,
    records_on_disk: usize,
    pending: Vec<String>,
    trailer: Map<String, Value>,
}

impl JsonRecordFile {
    /// Start the file for `path` (as its partial file) with the given
    /// header fields and an empty array `array_name`.
    pub fn create(path: &Path, header: &Map<String, Value>, array_name: &str) -> io::Result<Self> {
        let partial = begin(path)?;
        let mut file = File::create(&partial)?;
        let mut text = String::from("{\n");
        for (key, value) in header {
            text.push_str(&format!(
                "  {}: {},\n",
                serde_json::to_string(key)?,
                serde_json::to_string(value)?
            ));
        }
        text.push_str(&format!("  {}: [", serde_json::to_string(array_name)?));
        file.write_all(text.as_bytes())?;
        let records_end = text.len() as u64;
        let mut writer = Self {
            file,
            path: path.to_path_buf(),
            partial,
            committed: false,
            records_end,
            records_on_disk: 0,
            pending: Vec::new(),
            trailer: Map::new(),
        };
        writer.flush()?;
        Ok(writer)
    }

    /// The file's path (its target).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Flush and move the file onto its target (once; later calls only
    /// flush, and later records still reach the file).
    pub fn commit(&mut self) -> io::Result<()> {
        self.flush()?;
        if !self.committed {
            commit(&self.partial, &self.path)?;
            self.committed = true;
        }
        Ok(())
    }

    /// Queue one record (written at the next [`JsonRecordFile::flush`]).
    pub fn push<T: Serialize>(&mut self, record: &T) -> io::Result<()> {
        self.pending.push(serde_json::to_string(record)?);
        Ok(())
    }

    /// Number of records pushed so far.
    pub fn len(&self) -> usize {
        self.records_on_disk + self.pending.len()
    }

    /// True when no record was pushed.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Set a field written after the array (e.g. statistics, special points).
    pub fn set_trailer<T: Serialize>(&mut self, key: &str, value: &T) -> io::Result<()> {
        self.trailer
            .insert(key.to_string(), serde_json::to_value(value)?);
        Ok(())
    }

    /// Write pending records and the trailer; the file is valid JSON afterwards.
    pub fn flush(&mut self) -> io::Result<()> {
        self.file.seek(SeekFrom::Start(self.records_end))?;
        let mut text = String::new();
        for record in self.pending.drain(..) {
            text.push_str(if self.records_on_disk == 0 {
                "\n    "
            } else {
                ",\n    "
            });
            text.push_str(&record);
            self.records_on_disk += 1;
        }
        self.records_end += text.len() as u64;
        text.push_str(if self.records_on_disk == 0 {
            "]"
        } else {
            "\n  ]"
        });
        for (key, value) in &self.trailer {
            text.push_str(&format!(
                ",\n  {}: {}",
                serde_json::to_string(key)?,
                serde_json::to_string(value)?
            ));
        }
        text.push_str("\n}\n");
        self.file.write_all(text.as_bytes())?;
        // The trailer may have shrunk: cut anything left over from before.
        let end = self.file.stream_position()?;
        self.file.set_len(end)?;
        self.file.flush()
    }
}

impl Drop for JsonRecordFile {
    /// An uncommitted file without records holds nothing worth keeping.
    fn drop(&mut self) {
        if !self.committed && self.records_on_disk == 0 && self.pending.is_empty() {
            let _ = std::fs::remove_file(&self.partial);
        }
    }
}
