//! Contact patches, `bifur.patch/1` JSON or CSV (SI units).
//!
//! CSV columns `x, t, separation, pressure` [m, m, m, Pa], one row per grid
//! element (x longitudinal, t lateral in the contact plane towards the
//! field side; `separation` empty where the element was left out). JSON
//! adds the contact point, Hertz's ellipse, the grid and the solution's
//! summary, and stores the elements as `cells: [[x, t, separation|null,
//! pressure], …]`.

use super::formats;
use super::partial::PartialFile;
use crate::rail::patch::ContactPatch;
use serde::{Deserialize, Serialize};
use std::io::{self, Write};
use std::path::Path;

/// A patch file, `bifur.patch/1`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PatchFile {
    /// The format name and version (`bifur.patch/1`).
    pub format: String,
    /// The command line that wrote the file.
    pub command: String,
    /// The bifur version that wrote the file.
    pub version: String,
    /// Lateral wheelset displacement [m].
    pub y: f64,
    /// `right` or `left`.
    pub side: String,
    /// Normal force [N].
    pub normal_force: f64,
    /// The rigid contact point.
    pub contact: PatchContact,
    /// Hertz's ellipse at the contact point, where the curvatures give one.
    pub hertz: Option<HertzRecord>,
    /// The grid over the contact plane.
    pub grid: PatchGrid,
    /// The solution's summary.
    pub solution: PatchSolution,
    /// `(x, t, separation, pressure)` per element [m, m, m or null, Pa].
    pub cells: Vec<(f64, f64, Option<f64>, f64)>,
}

/// The rigid contact point the patch is centred on.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PatchContact {
    /// Lateral position of the contact point on the wheel profile [m].
    pub wheel_position: f64,
    /// Lateral position of the contact point on the rail profile [m].
    pub rail_position: f64,
    /// Contact angle [rad].
    pub contact_angle: f64,
    /// Rolling radius [m].
    pub rolling_radius: f64,
    /// Lateral curvature of the wheel profile [1/m].
    pub wheel_curvature: f64,
    /// Lateral curvature of the rail profile [1/m].
    pub rail_curvature: f64,
}

/// Hertz's solution at the same point and load.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct HertzRecord {
    /// Longitudinal semi-axis [m].
    pub a: f64,
    /// Lateral semi-axis [m].
    pub b: f64,
    /// Peak pressure [Pa].
    pub peak_pressure: f64,
    /// Approach of the bodies [m].
    pub approach: f64,
    /// Contact area [m²].
    pub area: f64,
}

/// The grid over the contact plane: x longitudinal, t lateral [m].
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PatchGrid {
    /// First longitudinal grid line [m].
    pub x0: f64,
    /// Last longitudinal grid line [m].
    pub x1: f64,
    /// Longitudinal elements.
    pub nx: usize,
    /// First lateral grid line [m].
    pub t0: f64,
    /// Last lateral grid line [m].
    pub t1: f64,
    /// Lateral elements.
    pub nt: usize,
}

/// The non-Hertzian solution's summary.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PatchSolution {
    /// Contact area [m²].
    pub area: f64,
    /// Peak pressure [Pa].
    pub peak_pressure: f64,
    /// Approach of the bodies [m].
    pub approach: f64,
    /// Lateral extent of the patch, from and to [m].
    pub lateral_extent: [f64; 2],
    /// Longitudinal half-length of the patch [m].
    pub longitudinal_half_length: f64,
}

/// What the patch was computed for.
pub struct PatchRequest<'a> {
    /// Lateral wheelset displacement [m] as given (for the named wheel).
    pub y: f64,
    /// `right` or `left`.
    pub side: &'a str,
    /// Normal force [N].
    pub normal_force: f64,
    /// The command line, for the file.
    pub command: &'a str,
}

/// Write `patch` to `path` (CSV when it ends in `.csv`).
pub fn write_patch(path: &Path, patch: &ContactPatch, request: &PatchRequest) -> io::Result<()> {
    let mut out = PartialFile::create(path)?;
    let grid = &patch.grid;
    let cell = |k: usize| {
        let (x, t) = grid.centre(k);
        let h = patch.separation[k];
        (x, t, h.is_finite().then_some(h), patch.solution.pressure[k])
    };
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"))
    {
        writeln!(out, "x,t,separation,pressure")?;
        for k in 0..grid.len() {
            let (x, t, h, p) = cell(k);
            let h = h.map_or(String::new(), |h| format!("{h:e}"));
            writeln!(out, "{x:e},{t:e},{h},{p:e}")?;
        }
    } else {
        let c = &patch.contact;
        let s = &patch.solution;
        let document = PatchFile {
            format: formats::PATCH.into(),
            command: request.command.into(),
            version: crate::VERSION.into(),
            y: request.y,
            side: request.side.into(),
            normal_force: request.normal_force,
            contact: PatchContact {
                wheel_position: c.wheel_position,
                rail_position: c.rail_position,
                contact_angle: c.contact_angle,
                rolling_radius: c.rolling_radius,
                wheel_curvature: c.wheel_curvature,
                rail_curvature: c.rail_curvature,
            },
            hertz: patch.hertz.as_ref().map(|h| HertzRecord {
                a: h.a,
                b: h.b,
                peak_pressure: h.peak_pressure,
                approach: h.approach,
                area: std::f64::consts::PI * h.a * h.b,
            }),
            grid: PatchGrid {
                x0: grid.x0,
                x1: grid.x1,
                nx: grid.nx,
                t0: grid.y0,
                t1: grid.y1,
                nt: grid.ny,
            },
            solution: PatchSolution {
                area: s.contact_area,
                peak_pressure: s.peak_pressure,
                approach: s.approach,
                lateral_extent: [patch.lateral_extent.0, patch.lateral_extent.1],
                longitudinal_half_length: patch.longitudinal_half_length,
            },
            cells: (0..grid.len()).map(cell).collect(),
        };
        serde_json::to_writer(&mut out, &document)?;
        writeln!(out)?;
    }
    out.commit()
}
