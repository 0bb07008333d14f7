//! Ranked sensitivities of a bifurcation point, `bifur.sensitivity/1` JSON:
//! how the Hopf point or fold of cycles moves in the continued parameter
//! for a change of every other parameter and vehicle number (SI units).

use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::Path;

/// The format string of sensitivity files.
pub const SENSITIVITY_FORMAT: &str = "bifur.sensitivity/1";

/// A sensitivity file.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SensitivityFile {
    /// `bifur.sensitivity/1`.
    pub format: String,
    /// The problem's name.
    pub problem: String,
    /// The problem file's fingerprint (as in branch files).
    pub problem_hash: String,
    /// The command line that wrote the file.
    pub command: String,
    /// The bifur version that wrote the file.
    pub version: String,
    /// The branch file and the label of the point.
    pub from: String,
    /// The point's label in that file (`HB1`, `LPC1`).
    pub point: String,
    /// `HB` or `LPC`.
    pub point_type: String,
    /// The continued parameter P whose value at the point moves.
    pub parameter: String,
    /// P at the point (after refinement for a Hopf point), in its unit.
    pub value: f64,
    /// P's unit, where the problem gives it.
    #[serde(default)]
    pub unit: Option<String>,
    /// How well the point satisfies its defining condition (see
    /// `bifur::cont::sensitivity::Sensitivities::defect`).
    pub defect: f64,
    /// What was and was not differentiated, in words.
    pub note: String,
    /// The shard this file holds (`--shard`), absent for a whole run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<super::shard::Shard>,
    /// One entry per parameter or number, largest |elasticity| first (ties
    /// by name).
    pub entries: Vec<SensitivityEntry>,
}

/// The sensitivity of P to one quantity q.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SensitivityEntry {
    /// Rank by |elasticity|, from 1.
    pub rank: usize,
    /// The parameter's name, or the vehicle number's field
    /// (`suspension.yaw_damper.damping.x`).
    pub name: String,
    /// `parameter` (declared in the problem) or `number` (a number of the
    /// vehicle description).
    pub kind: String,
    /// q's value, in its SI unit.
    pub value: f64,
    /// q's unit, where known.
    #[serde(default)]
    pub unit: Option<String>,
    /// dP/dq [P's unit per q's unit]; for a number (all changed together
    /// where the description mirrors an element), per unit of the number.
    pub derivative: f64,
    /// (q/P)·dP/dq [-]: the relative change of P per relative change of q.
    pub elasticity: f64,
}

impl SensitivityFile {
    /// Write the file to `path` (pretty JSON, through a partial file).
    pub fn write(&self, path: &Path) -> std::io::Result<()> {
        super::partial::write_file(path, |out| -> std::io::Result<()> {
            serde_json::to_writer_pretty(&mut *out, self)?;
            writeln!(out)
        })
    }
}
