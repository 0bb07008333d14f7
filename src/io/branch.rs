//! One-parameter branch files, `bifur.branch/1`, written point by point.
//!
//! ```text
//! {"format": "bifur.branch/1", "kind": "equilibrium"|"periodic", "problem": NAME,
//!  "parameter": P, "fixed": {other parameters: values}, "states": [names],
//!  "command": "...", "version": "...", (method settings...),
//!  "points": [{"index": i, "par": p, "state": [...], ...}, ...],
//!  "special": [{"label": "HB1", "type": "HB", "index": i, "par": p, ...}],
//!  "stop_reason": "...", "complete": true|false, "stats": {...}}
//! ```
//! The file is valid JSON after every point, so an interrupted run keeps its
//! points; `special` and the closing fields are rewritten with each point.

use super::stream::JsonRecordFile;
use super::FileError;
use serde_json::{json, Map, Value};
use std::collections::HashMap;
use std::io;
use std::path::Path;

/// The format string of branch files.
pub const BRANCH_FORMAT: &str = "bifur.branch/1";

/// What a branch file records about how it was made.
#[derive(Clone, Debug)]
pub struct BranchHeader {
    /// `equilibrium` or `periodic`.
    pub kind: &'static str,
    pub problem: String,
    pub parameter: String,
    /// The other parameters and their values.
    pub fixed: Vec<(String, f64)>,
    pub states: Vec<String>,
    pub command: String,
    /// Further fields (numerical settings, where the branch started).
    pub extra: Map<String, Value>,
}

/// Writes a branch file as points are computed.
pub struct BranchWriter {
    file: JsonRecordFile,
    special: Vec<Value>,
    counts: HashMap<String, usize>,
}

impl BranchWriter {
    pub fn create(path: &Path, header: &BranchHeader) -> io::Result<Self> {
        let mut fields = Map::new();
        fields.insert("format".into(), json!(BRANCH_FORMAT));
        fields.insert("kind".into(), json!(header.kind));
        fields.insert("problem".into(), json!(header.problem));
        fields.insert("parameter".into(), json!(header.parameter));
        let fixed: Map<String, Value> = header
            .fixed
            .iter()
            .map(|(k, v)| (k.clone(), json!(v)))
            .collect();
        fields.insert("fixed".into(), Value::Object(fixed));
        fields.insert("states".into(), json!(header.states));
        fields.insert("command".into(), json!(header.command));
        fields.insert("version".into(), json!(crate::VERSION));
        for (k, v) in &header.extra {
            fields.insert(k.clone(), v.clone());
        }
        let mut file = JsonRecordFile::create(path, &fields, "points")?;
        file.set_trailer("special", &Vec::<Value>::new())?;
        file.set_trailer("complete", &false)?;
        file.flush()?;
        Ok(Self {
            file,
            special: Vec::new(),
            counts: HashMap::new(),
        })
    }

    /// Append a point record and flush.
    pub fn push_point(&mut self, point: &Value) -> io::Result<()> {
        self.file.push(point)?;
        self.file.flush()
    }

    /// Record a special point of type `stem` (HB, LPC, ...); returns its label
    /// (HB1, HB2, ...). Written with the next point or at the finish.
    pub fn push_special(
        &mut self,
        stem: &str,
        mut record: Map<String, Value>,
    ) -> io::Result<String> {
        let count = self.counts.entry(stem.to_string()).or_insert(0);
        *count += 1;
        let label = format!("{stem}{count}");
        let mut ordered = Map::new();
        ordered.insert("label".into(), json!(label));
        ordered.insert("type".into(), json!(stem));
        ordered.append(&mut record);
        self.special.push(Value::Object(ordered));
        self.file.set_trailer("special", &self.special)?;
        Ok(label)
    }

    /// The special points so far.
    pub fn special(&self) -> &[Value] {
        &self.special
    }

    /// Close the file with the stop reason and statistics.
    pub fn finish(&mut self, stop_reason: &str, complete: bool, stats: &Value) -> io::Result<()> {
        self.file.set_trailer("special", &self.special)?;
        self.file.set_trailer("stop_reason", &stop_reason)?;
        self.file.set_trailer("complete", &complete)?;
        self.file.set_trailer("stats", stats)?;
        self.file.flush()
    }
}

/// Read a branch file, checking its format.
pub fn read_branch(path: &Path) -> Result<Value, FileError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| FileError::new(path, format!("cannot read the file: {e}")))?;
    let value: Value = serde_json::from_str(&text)
        .map_err(|e| FileError::new(path, format!("not valid JSON: {e}")))?;
    match value.get("format").and_then(Value::as_str) {
        Some(BRANCH_FORMAT) => Ok(value),
        Some(other) => Err(FileError::new(
            path,
            format!("field 'format' is '{other}', expected '{BRANCH_FORMAT}'"),
        )),
        None => Err(FileError::new(
            path,
            "field 'format' is missing; not a branch file",
        )),
    }
}

/// The special point `label` of a branch; the error lists the labels present.
pub fn find_special<'a>(
    branch: &'a Value,
    label: &str,
    path: &Path,
) -> Result<&'a Value, FileError> {
    let special = branch
        .get("special")
        .and_then(Value::as_array)
        .map(Vec::as_slice)
        .unwrap_or(&[]);
    special
        .iter()
        .find(|s| s.get("label").and_then(Value::as_str) == Some(label))
        .ok_or_else(|| {
            let labels: Vec<&str> = special
                .iter()
                .filter_map(|s| s.get("label").and_then(Value::as_str))
                .collect();
            FileError::new(
                path,
                format!(
                    "no special point '{label}' (the branch has: {})",
                    if labels.is_empty() {
                        "none".to_string()
                    } else {
                        labels.join(", ")
                    }
                ),
            )
        })
}

/// A numeric array field of a JSON object.
pub fn number_array(value: &Value, field: &str) -> Option<Vec<f64>> {
    value
        .get(field)?
        .as_array()?
        .iter()
        .map(Value::as_f64)
        .collect()
}
