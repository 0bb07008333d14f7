//! Two-parameter curves, `bifur.curve/1`, as typed records: the curves of
//! `bifur fold2` (HB, LPC, PD, NS, BPC points continued in two parameters)
//! and the critical values of `bifur critical`.
//!
//! ```text
//! {"format": "bifur.curve/1", "problem": NAME, "command": "...", "version": "...",
//!  "type": "LPC"|"HB"|...|"critical", "parameters": [P, Q], "states": [...],
//!  "fixed": {...}, ...,
//!  "points": [{"index": i, "run": r, "par": [p, q], "state": [...], ...}],
//!  "special": [{"label": "GH1", "type": "GH", "index": i, ...}],
//!  "stop_reason": "...", "complete": true|false, "stats": {...}}
//! ```

use super::branch::StartRecord;
use super::formats;
use crate::field::UniqueMap;
use crate::linalg::Complex;
use serde::{Deserialize, Serialize};

/// The header of a curve file.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CurveHeader {
    /// The format name and version (`bifur.curve/1`).
    pub format: String,
    /// The problem's name.
    pub problem: String,
    /// The fingerprint of the problem file's text (absent before fold2
    /// kept resume states): `fold2 --resume` refuses an edited problem.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub problem_hash: Option<String>,
    /// The command line that wrote the file.
    pub command: String,
    /// The bifur version that wrote the file.
    pub version: String,
    /// The kind of point continued (`LPC`, `HB`, …) or `critical`.
    #[serde(rename = "type")]
    pub kind: String,
    /// The first and the second parameter.
    pub parameters: [String; 2],
    /// `critical`: the values of the second parameter.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub values: Option<Vec<f64>>,
    /// `critical`: the range of the first parameter searched.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range: Option<[f64; 2]>,
    /// Names of all states, in file order.
    pub states: Vec<String>,
    /// The other parameters' values.
    pub fixed: UniqueMap<f64>,
    /// SI units by state or parameter name (absent before 0.2).
    #[serde(default, skip_serializing_if = "UniqueMap::is_empty")]
    pub units: UniqueMap<String>,
    /// `fold2`: the branch file's point the curve started from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub start: Option<StartRecord>,
    /// `fold2` of cycles: how the orbits were shot.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shooting: Option<CurveShooting>,
    /// `critical`: the shard this file holds (`--shard`), absent for a
    /// whole run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<super::shard::Shard>,
}

impl CurveHeader {
    /// A header for a curve of `kind` in `parameters` of `problem`.
    pub fn new(
        problem: &str,
        command: String,
        kind: &str,
        parameters: [String; 2],
        states: &[String],
        fixed: UniqueMap<f64>,
    ) -> Self {
        Self {
            format: formats::CURVE.into(),
            problem: problem.into(),
            problem_hash: None,
            command,
            version: crate::VERSION.into(),
            kind: kind.into(),
            parameters,
            values: None,
            range: None,
            states: states.to_vec(),
            fixed,
            units: UniqueMap::default(),
            start: None,
            shooting: None,
            shard: None,
        }
    }
}

/// How the orbits of a curve of cycles were shot.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CurveShooting {
    /// Shooting segments per orbit.
    pub segments: usize,
    /// Whether orbits are solved over half the period.
    pub symmetric_half_period: bool,
    /// Relative integration tolerance.
    pub rtol: f64,
    /// Absolute integration tolerance.
    pub atol: f64,
}

/// One point of a `fold2` curve (the special points of a curve carry the
/// same fields after their label and type).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CurvePoint {
    /// Number of the point along its run.
    pub index: usize,
    /// Which direction from the start (0 or 1).
    pub run: usize,
    /// The two parameters' values.
    pub par: [f64; 2],
    /// The state (the orbit's start point on curves of cycles).
    pub state: Vec<f64>,
    /// NS curves: κ = cos θ of the multiplier pair e^{±iθ}, and θ [rad].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kappa: Option<f64>,
    /// NS curves: θ [rad].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angle: Option<f64>,
    /// HB curves: the Hopf frequency [rad/s].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub omega: Option<f64>,
    /// The period [s] (2π/ω on HB curves).
    pub period: f64,
    /// Curves of cycles: the Floquet multipliers (and, for half-period
    /// symmetric orbits, the half-period map's eigenvalues).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub multipliers: Option<Vec<Complex>>,
    /// Half-period symmetric orbits: eigenvalues of the half-period map.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub half_period_multipliers: Option<Vec<Complex>>,
    /// HB curves: the first Lyapunov coefficient and what its sign means
    /// (`supercritical`, `subcritical`, or `not defined`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub first_lyapunov_coefficient: Option<f64>,
    /// HB curves: `supercritical`, `subcritical` or `not defined`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub criticality: Option<String>,
    /// LPC curves: the fold's quadratic coefficient, and on which side of
    /// the fold in the first parameter the orbits exist (`above`, `below`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quadratic_coefficient: Option<f64>,
    /// LPC curves: `above` or `below` the fold in the first parameter.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orbits_exist: Option<String>,
    /// Newton iterations the corrector took.
    pub newton_iterations: usize,
}

/// The closing statistics of a `fold2` curve.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CurveStats {
    /// Points written.
    pub points: usize,
    /// Wall time [s].
    pub seconds: f64,
}

/// One value of the second parameter in a `critical` file: both critical
/// values and what sets the nonlinear one, or why they could not be found.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(untagged)]
pub enum CriticalRecord {
    /// Both critical values were searched for.
    Computed {
        /// Index into the second parameter's values.
        index: usize,
        /// The second parameter's value.
        par2: f64,
        /// The lowest Hopf point.
        linear: Option<f64>,
        /// The lowest parameter with a stable orbit.
        nonlinear: Option<f64>,
        /// The kind of point that sets it (`LPC`, `HB`, …) and its branch.
        set_by: Option<String>,
        /// The branch file of the point that sets it.
        branch: Option<String>,
        /// Every Hopf point found, and how many orbit branches were traced.
        hopf_points: Vec<f64>,
        /// Number of orbit branches traced.
        branches: usize,
        /// What the search noticed but did not stop for.
        warnings: Vec<String>,
    },
    /// The search failed at this value.
    Failed {
        /// Index into the second parameter's values.
        index: usize,
        /// The second parameter's value.
        par2: f64,
        /// The error message.
        error: String,
    },
}

/// Where the point setting the nonlinear critical value changes kind
/// between two values of the second parameter.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CriticalChange {
    /// The two values of the second parameter between which it changes.
    pub between: [f64; 2],
    /// The kind before (`LPC`, `HB`, ...), if any.
    pub from: Option<String>,
    /// The kind after, if any.
    pub to: Option<String>,
}

impl From<(f64, f64, Option<String>, Option<String>)> for CriticalChange {
    /// From `(q_a, q_b, kind at q_a, kind at q_b)`.
    fn from((qa, qb, from, to): (f64, f64, Option<String>, Option<String>)) -> Self {
        Self {
            between: [qa, qb],
            from,
            to,
        }
    }
}

/// The stop reason of a `critical` file with `failed` values failed.
pub fn critical_stop_reason(failed: usize) -> String {
    if failed == 0 {
        "all values computed".to_string()
    } else {
        format!("{failed} values failed (see their 'error' fields)")
    }
}

/// The closing statistics of a `critical` file.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CriticalStats {
    /// Values of the second parameter computed.
    pub values: usize,
    /// Values that failed.
    pub failed: usize,
    /// Wall time [s].
    pub seconds: f64,
    /// Worker threads used.
    pub threads: usize,
}

/// A point of a curve file as a reader needs it (both kinds of file).
#[derive(Clone, Debug, Deserialize)]
pub struct CurvePointRead {
    /// `fold2`: which direction from the start (0 or 1).
    #[serde(default)]
    pub run: Option<usize>,
    /// `fold2`: the two parameters' values.
    #[serde(default)]
    pub par: Option<[f64; 2]>,
    /// `critical`: the second parameter's value.
    #[serde(default)]
    pub par2: Option<f64>,
    /// `critical`: the linear critical value.
    #[serde(default)]
    pub linear: Option<f64>,
    /// `critical`: the nonlinear critical value.
    #[serde(default)]
    pub nonlinear: Option<f64>,
}

/// A special point of a curve file as a reader needs it.
#[derive(Clone, Debug, Deserialize)]
pub struct CurveSpecialRead {
    /// The label (`CP1`, `GH1`, `UZ1`, ...).
    pub label: String,
    /// The two parameters' values.
    pub par: [f64; 2],
    /// `fold2`: the point's state (the orbit's start for cycle curves).
    #[serde(default)]
    pub state: Option<Vec<f64>>,
    /// `fold2` of cycles: the orbit's period [s].
    #[serde(default)]
    pub period: Option<f64>,
}

/// A curve file read back.
#[derive(Clone, Debug, Deserialize)]
pub struct CurveFile {
    /// The header.
    #[serde(flatten)]
    pub header: CurveHeader,
    /// The regular points.
    #[serde(default)]
    pub points: Vec<CurvePointRead>,
    /// The special points.
    #[serde(default)]
    pub special: Vec<CurveSpecialRead>,
}
