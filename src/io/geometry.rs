//! Geometry tables, `bifur.geometry/1` JSON or CSV (SI units).
//!
//! Columns: `y roll z r_r r_l delta_r delta_l a_r a_l curv_wheel_r
//! curv_wheel_l curv_rail_r curv_rail_l s_wheel_r s_wheel_l s_rail_r s_rail_l
//! z_contact_r z_contact_l two_point_r two_point_l a_rail_r a_rail_l`, and
//! for second contacts in two-point zones `second_gap_* second_r_*
//! second_delta_* second_a_*` (NaN / null where there is none) ([m], [rad], [1/m];
//! two-point flags 0/1). JSON adds `jumps` and `two_point` intervals.

use super::formats;
use super::partial::PartialFile;
use crate::rail::geometry::{GeometryRow, GeometryTable, SideContact};
use serde_json::json;
use std::io::{self, Write};
use std::path::Path;

/// Column names, in order.
pub const COLUMNS: [&str; 31] = [
    "y",
    "roll",
    "z",
    "r_r",
    "r_l",
    "delta_r",
    "delta_l",
    "a_r",
    "a_l",
    "curv_wheel_r",
    "curv_wheel_l",
    "curv_rail_r",
    "curv_rail_l",
    "s_wheel_r",
    "s_wheel_l",
    "s_rail_r",
    "s_rail_l",
    "z_contact_r",
    "z_contact_l",
    "two_point_r",
    "two_point_l",
    "a_rail_r",
    "a_rail_l",
    "second_gap_r",
    "second_gap_l",
    "second_r_r",
    "second_r_l",
    "second_delta_r",
    "second_delta_l",
    "second_a_r",
    "second_a_l",
];

/// A second contact's field, NaN (JSON null) where there is none.
fn second(contact: Option<SideContact>, field: impl Fn(&SideContact) -> f64) -> f64 {
    contact.as_ref().map_or(f64::NAN, field)
}

fn values(row: &GeometryRow) -> [f64; 31] {
    let (r, l) = (&row.right, &row.left);
    [
        row.y,
        row.roll,
        row.z,
        r.rolling_radius,
        l.rolling_radius,
        r.contact_angle,
        l.contact_angle,
        r.lateral_distance,
        l.lateral_distance,
        r.wheel_curvature,
        l.wheel_curvature,
        r.rail_curvature,
        l.rail_curvature,
        r.wheel_position,
        l.wheel_position,
        r.rail_position,
        l.rail_position,
        r.height,
        l.height,
        f64::from(u8::from(r.two_point)),
        f64::from(u8::from(l.two_point)),
        r.rail_lateral,
        l.rail_lateral,
        second(row.right_second, |c| c.gap),
        second(row.left_second, |c| c.gap),
        second(row.right_second, |c| c.rolling_radius),
        second(row.left_second, |c| c.rolling_radius),
        second(row.right_second, |c| c.contact_angle),
        second(row.left_second, |c| c.contact_angle),
        second(row.right_second, |c| c.lateral_distance),
        second(row.left_second, |c| c.lateral_distance),
    ]
}

/// Write `table` to `path` (CSV when it ends in `.csv`).
pub fn write_geometry(path: &Path, table: &GeometryTable, command: &str) -> io::Result<()> {
    let mut out = PartialFile::create(path)?;
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("csv"))
    {
        writeln!(out, "{}", COLUMNS.join(","))?;
        for row in &table.rows {
            let line: Vec<String> = values(row).iter().map(|v| format!("{v:e}")).collect();
            writeln!(out, "{}", line.join(","))?;
        }
    } else {
        let rows: Vec<Vec<f64>> = table.rows.iter().map(|r| values(r).to_vec()).collect();
        let jumps: Vec<_> = table
            .jumps
            .iter()
            .map(|(a, b, s)| json!({"y_before": a, "y_after": b, "side": s}))
            .collect();
        let two: Vec<_> = table
            .two_point
            .iter()
            .map(|(a, b, s)| json!({"y_from": a, "y_to": b, "side": s}))
            .collect();
        let document = json!({
            "format": formats::GEOMETRY, "command": command, "version": crate::VERSION,
            "columns": COLUMNS, "rows": rows, "jumps": jumps, "two_point": two,
        });
        serde_json::to_writer(&mut out, &document)?;
        writeln!(out)?;
    }
    out.commit()
}
