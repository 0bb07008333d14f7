//! `bifur fold2 --resume FILE`: take up a two-parameter curve after the
//! last point of each run that had not reached its end (interrupted,
//! killed or out of points), from the tracer states the curve file keeps
//! (`resume`, a list by run).

use anyhow::{bail, Context, Result};
use bifur::cont::ResumeState;
use bifur::io::curve::CurveHeader;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// What an earlier curve file gives a resumed run.
pub struct ResumedCurve {
    /// The file read.
    pub path: PathBuf,
    /// Its header, as written.
    header: Value,
    /// Its regular points, as written, in file order.
    pub points: Vec<Value>,
    /// Its special points, as written.
    pub special: Vec<Value>,
    /// The tracer's state after each run's last point, by run (`None` for
    /// a run not begun).
    pub states: Vec<Option<ResumeState>>,
    /// The special points bracketed but not located, in words (`down: …`,
    /// `up: …`).
    pub unlocated: Vec<String>,
}

/// The header fields a resumed run must share with the file (the command
/// line and the version may differ).
const SHARED_FIELDS: [&str; 10] = [
    "format",
    "problem",
    "problem_hash",
    "type",
    "parameters",
    "states",
    "fixed",
    "units",
    "start",
    "shooting",
];

impl ResumedCurve {
    /// Read `path`: a fold2 curve file with its resume states.
    pub fn read(path: &Path) -> Result<Self> {
        let text = bifur::io::input::read_text(path, bifur::io::input::DATA_LIMIT)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let mut raw: Value = serde_json::from_str(&text)
            .with_context(|| format!("{}: not valid JSON", path.display()))?;
        let format = raw.get("format").and_then(Value::as_str).unwrap_or("none");
        if format != bifur::io::formats::CURVE {
            bail!(
                "{}: field 'format' is '{format}'; --resume takes a fold2 curve file ({})",
                path.display(),
                bifur::io::formats::CURVE
            );
        }
        let Some(states) = raw.get_mut("resume").map(Value::take) else {
            bail!(
                "{}: no 'resume' field (it was written before fold2 kept the tracer's state); start a new curve from one of its special points with --from {} --point LABEL",
                path.display(),
                path.display()
            );
        };
        let states: Vec<Option<ResumeState>> = serde_json::from_value(states)
            .with_context(|| format!("{}: field 'resume' (a list by run)", path.display()))?;
        let mut take_list = |name: &str| -> Result<Vec<Value>> {
            match raw.get_mut(name).map(Value::take) {
                None => Ok(Vec::new()),
                Some(Value::Array(items)) => Ok(items),
                Some(_) => bail!("{}: field '{name}' is not a list", path.display()),
            }
        };
        let points = take_list("points")?;
        let special = take_list("special")?;
        let unlocated = take_list("unlocated")?
            .into_iter()
            .map(|v| v.as_str().map(str::to_string))
            .collect::<Option<Vec<String>>>()
            .with_context(|| {
                format!(
                    "{}: field 'unlocated' is not a list of texts",
                    path.display()
                )
            })?;
        for (k, point) in points.iter().enumerate() {
            let run = run_of(point);
            if run.is_none_or(|r| r >= states.len().max(2)) {
                bail!(
                    "{}: field 'points[{k}].run' is missing or not 0 or 1",
                    path.display()
                );
            }
        }
        Ok(Self {
            path: path.to_path_buf(),
            header: raw,
            points,
            special,
            states,
            unlocated,
        })
    }

    /// The start the curve was begun from: `(--from, --point)`.
    pub fn start(&self) -> Result<(PathBuf, String)> {
        let start = &self.header["start"];
        match (start["from"].as_str(), start["point"].as_str()) {
            (Some(from), Some(point)) => Ok((PathBuf::from(from), point.to_string())),
            _ => bail!(
                "{}: field 'start' does not name the file and point the curve began from",
                self.path.display()
            ),
        }
    }

    /// Refuse options that would continue another curve than the file's:
    /// every shared header field must be as these options give it.
    pub fn check(&self, header: &CurveHeader) -> Result<()> {
        let ours = serde_json::to_value(header)?;
        for field in SHARED_FIELDS {
            let (theirs, mine) = (&self.header[field], &ours[field]);
            if theirs != mine && field == "problem_hash" {
                bail!(
                    "{}: field 'problem_hash' is {theirs}, the problem file's text now gives {mine}: the problem was edited since the curve was computed",
                    self.path.display()
                );
            }
            if theirs != mine {
                bail!(
                    "{}: field '{field}' is {}, these options give {}; resume with the options the curve was computed with",
                    self.path.display(),
                    shorten(theirs),
                    shorten(mine)
                );
            }
        }
        Ok(())
    }

    /// The run's records, in file order.
    pub fn points_of(&self, run: usize) -> impl Iterator<Item = &Value> {
        self.points.iter().filter(move |p| run_of(p) == Some(run))
    }

    /// The run's unlocated special points, in words.
    pub fn unlocated_of(&self, run: usize) -> impl Iterator<Item = &String> {
        let way = if run == 0 { "down:" } else { "up:" };
        self.unlocated.iter().filter(move |u| u.starts_with(way))
    }

    /// The run's special points, in file order.
    pub fn special_of(&self, run: usize) -> impl Iterator<Item = &Value> {
        self.special.iter().filter(move |p| run_of(p) == Some(run))
    }
}

/// The `run` field of a record.
fn run_of(record: &Value) -> Option<usize> {
    record
        .get("run")
        .and_then(Value::as_u64)
        .map(|r| r as usize)
}

/// A JSON value for an error message, cut to a readable length.
fn shorten(value: &Value) -> String {
    let text = value.to_string();
    if text.chars().count() <= 200 {
        text
    } else {
        format!("{}…", text.chars().take(200).collect::<String>())
    }
}
