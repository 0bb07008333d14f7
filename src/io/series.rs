//! Time series files: `bifur.series/1` JSON, or CSV when the file name ends in
//! `.csv`.
//!
//! JSON layout (rows are `[t, x_1, ..., x_n]` in the order of `columns`):
//! ```json
//! {"format": "bifur.series/1", "problem": "lorenz", "command": "...",
//!  "version": "0.1.0", "parameters": {"r": 28.0, ...}, "method": "dop853",
//!  "rtol": 1e-8, "atol": 1e-10, "columns": ["t", "x", "y", "z"],
//!  "rows": [[0.0, 1.0, 1.0, 1.0], ...],
//!  "stats": {...}, "complete": true}
//! ```
//! Rows reach the disk at least every half second, and the file is valid JSON
//! after every write.

use super::stream::JsonRecordFile;
use crate::ode::IntegrationStats;
use serde_json::{json, Map, Value};
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;
use std::time::{Duration, Instant};

/// The format string of time-series files.
pub const SERIES_FORMAT: &str = "bifur.series/1";

/// What a series file records about how it was made.
#[derive(Clone, Debug)]
pub struct SeriesHeader {
    pub problem: String,
    pub command: String,
    pub states: Vec<String>,
    pub parameters: Vec<(String, f64)>,
    pub method: String,
    pub rtol: f64,
    pub atol: f64,
}

enum Target {
    Json(JsonRecordFile),
    Csv(BufWriter<File>),
}

/// Writes rows of a time series as they are computed.
pub struct SeriesWriter {
    target: Target,
    last_flush: Instant,
}

const FLUSH_INTERVAL: Duration = Duration::from_millis(500);

impl SeriesWriter {
    /// Create the file; CSV when `path` ends in `.csv`, JSON otherwise.
    pub fn create(path: &Path, header: &SeriesHeader) -> io::Result<Self> {
        let is_csv = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("csv"));
        let target = if is_csv {
            let mut out = BufWriter::new(File::create(path)?);
            writeln!(out, "t,{}", header.states.join(","))?;
            Target::Csv(out)
        } else {
            let parameters: Map<String, Value> = header
                .parameters
                .iter()
                .map(|(k, v)| (k.clone(), json!(v)))
                .collect();
            let mut columns = vec!["t".to_string()];
            columns.extend(header.states.iter().cloned());
            let mut fields = Map::new();
            fields.insert("format".into(), json!(SERIES_FORMAT));
            fields.insert("problem".into(), json!(header.problem));
            fields.insert("command".into(), json!(header.command));
            fields.insert("version".into(), json!(crate::VERSION));
            fields.insert("parameters".into(), Value::Object(parameters));
            fields.insert("method".into(), json!(header.method));
            fields.insert("rtol".into(), json!(header.rtol));
            fields.insert("atol".into(), json!(header.atol));
            fields.insert("columns".into(), json!(columns));
            let mut file = JsonRecordFile::create(path, &fields, "rows")?;
            file.set_trailer("complete", &false)?;
            file.flush()?;
            Target::Json(file)
        };
        Ok(Self {
            target,
            last_flush: Instant::now(),
        })
    }

    /// Append the row `[t, x...]`.
    pub fn write_row(&mut self, t: f64, x: &[f64]) -> io::Result<()> {
        match &mut self.target {
            Target::Json(file) => {
                let mut row = Vec::with_capacity(x.len() + 1);
                row.push(t);
                row.extend_from_slice(x);
                file.push(&row)?;
            }
            Target::Csv(out) => {
                write!(out, "{t:e}")?;
                for v in x {
                    write!(out, ",{v:e}")?;
                }
                writeln!(out)?;
            }
        }
        if self.last_flush.elapsed() >= FLUSH_INTERVAL {
            self.flush()?;
        }
        Ok(())
    }

    /// Write everything queued to disk.
    pub fn flush(&mut self) -> io::Result<()> {
        self.last_flush = Instant::now();
        match &mut self.target {
            Target::Json(file) => file.flush(),
            Target::Csv(out) => out.flush(),
        }
    }

    /// Record the cost and whether the run reached its end (with the reason
    /// when it did not), and flush.
    pub fn finish(
        &mut self,
        stats: &IntegrationStats,
        complete: bool,
        stop_reason: Option<&str>,
    ) -> io::Result<()> {
        if let Target::Json(file) = &mut self.target {
            file.set_trailer("stats", stats)?;
            file.set_trailer("complete", &complete)?;
            if let Some(reason) = stop_reason {
                file.set_trailer("stop_reason", &reason)?;
            }
        }
        self.flush()
    }
}
