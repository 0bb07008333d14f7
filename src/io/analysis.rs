//! The brute-force tools' files as typed records: sweeps
//! (`bifur.sweep/1`), Poincaré sections (`bifur.poincare/1`), Lyapunov
//! exponents (`bifur.lyapunov/1`) and grid maps (`bifur.map/1`). Each
//! begins with [`ResultHeader`]'s fields; docs/formats.md describes them.

use super::results::ResultHeader;
use crate::field::UniqueMap;
use serde::{Deserialize, Serialize};

/// The header of a sweep file.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SweepHeader {
    #[serde(flatten)]
    pub header: ResultHeader,
    /// The parameter ramped.
    pub parameter: String,
    /// The states whose extrema are recorded.
    pub observe: Vec<String>,
    pub states: Vec<String>,
    pub fixed: UniqueMap<f64>,
    pub ramps: Vec<RampRecord>,
    pub settings: SweepSettingsRecord,
}

/// One ramp of a sweep.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RampRecord {
    pub ramp: usize,
    pub from: f64,
    pub to: f64,
    pub step: f64,
    /// The state the ramp starts from.
    pub start: Vec<f64>,
}

/// How a sweep integrates at each parameter value.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SweepSettingsRecord {
    /// Time discarded at each value [s].
    pub transient: f64,
    /// Time over which extrema are recorded [s].
    pub record: f64,
    /// Disturbances added at each value, one `{state: amount}` each.
    pub disturb: Vec<UniqueMap<f64>>,
    pub method: String,
    pub rtol: f64,
    pub atol: f64,
}

/// One parameter value of a sweep: the extrema of each observed state and
/// the final state.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SweepPointRecord {
    pub ramp: usize,
    pub par: f64,
    pub maxima: UniqueMap<Vec<f64>>,
    pub minima: UniqueMap<Vec<f64>>,
    pub state: Vec<f64>,
}

/// The closing statistics of sweeps and sections.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct PointStats {
    pub points: usize,
    /// Wall time [s].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seconds: Option<f64>,
}

/// The header of a Poincaré section file.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PoincareHeader {
    #[serde(flatten)]
    pub header: ResultHeader,
    pub states: Vec<String>,
    pub parameters: UniqueMap<f64>,
    pub section: SectionRecord,
    /// Time discarded before the first point [s].
    pub transient: f64,
}

/// The section: a plane `state = value` crossed in a direction, or every
/// maximum of a state.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum SectionRecord {
    Plane {
        state: String,
        value: f64,
        /// `rising`, `falling` or `either`.
        direction: String,
    },
    Maximum {
        state: String,
    },
}

/// One point of a section.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SectionPoint {
    /// Time [s].
    pub t: f64,
    pub state: Vec<f64>,
}

/// The header of a Lyapunov file: of a problem (its states and
/// parameters) or of a measured series (its file and column).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LyapunovHeader {
    #[serde(flatten)]
    pub header: ResultHeader,
    pub method: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub states: Option<Vec<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parameters: Option<UniqueMap<f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub series: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub column: Option<String>,
    pub settings: LyapunovSettingsRecord,
}

/// The settings of a Lyapunov estimate.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(untagged)]
pub enum LyapunovSettingsRecord {
    /// Of a problem: variational equations and QR.
    Problem {
        exponents: usize,
        /// Averaging time [s].
        t: f64,
        transient: f64,
        /// Time between orthonormalisations [s].
        interval: f64,
        rtol: f64,
        atol: f64,
    },
    /// Of a series: time-delay embedding (times in seconds).
    Series {
        dt: f64,
        embedding: usize,
        delay: f64,
        evolve: f64,
        scale_min: f64,
        scale_max: f64,
        theiler_window: f64,
    },
}

/// The closing statistics of a Lyapunov file.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct LyapunovStats {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rows: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub replacements: Option<usize>,
}

/// The header of a map over two parameters.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct MapHeader {
    #[serde(flatten)]
    pub header: ResultHeader,
    /// `transient` or `eigenvalues`.
    pub kind: String,
    pub parameters: [String; 2],
    /// The grid's values of each parameter.
    pub values: [Vec<f64>; 2],
    pub states: Vec<String>,
    pub fixed: UniqueMap<f64>,
    /// `transient`: the observed states and the disturbance.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub observe: Option<Vec<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settings: Option<TransientSettingsRecord>,
}

/// How a transient map disturbs and integrates each cell.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TransientSettingsRecord {
    pub disturb: Vec<UniqueMap<f64>>,
    /// Integration time [s].
    pub t: f64,
    /// The final window whose largest displacement is recorded [s].
    pub window: f64,
    pub rtol: f64,
    pub atol: f64,
}

/// One cell of a map.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct MapCell {
    pub i: usize,
    pub j: usize,
    pub par: [f64; 2],
    #[serde(flatten)]
    pub result: CellResult,
}

/// What a cell found.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(untagged)]
pub enum CellResult {
    /// `eigenvalues`: the rightmost eigenvalue of the equilibrium.
    Eigenvalue {
        max_real: f64,
        imag: f64,
        stable: bool,
        state: Vec<f64>,
    },
    /// `transient`: the largest displacement of each observed state.
    Transient { max: UniqueMap<f64> },
    /// Why the cell could not be computed.
    Failed { error: String },
}

/// The closing statistics of a map.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct MapStats {
    pub cells: usize,
    pub failed: usize,
    /// Wall time [s].
    pub seconds: f64,
    pub cells_per_second: f64,
    pub threads: usize,
}

/// A sweep file read back.
#[derive(Clone, Debug, Deserialize)]
pub struct SweepFile {
    #[serde(flatten)]
    pub header: SweepHeader,
    #[serde(default)]
    pub points: Vec<SweepPointRecord>,
}

/// A Poincaré section file read back.
#[derive(Clone, Debug, Deserialize)]
pub struct PoincareFile {
    #[serde(flatten)]
    pub header: PoincareHeader,
    #[serde(default)]
    pub points: Vec<SectionPoint>,
}

/// A map file read back.
#[derive(Clone, Debug, Deserialize)]
pub struct MapFile {
    #[serde(flatten)]
    pub header: MapHeader,
    #[serde(default)]
    pub points: Vec<MapCell>,
}

/// A Lyapunov file read back: its trace of `[t, λ1, λ2, …]` rows.
#[derive(Clone, Debug, Deserialize)]
pub struct LyapunovFile {
    #[serde(default)]
    pub trace: Vec<Vec<f64>>,
}
