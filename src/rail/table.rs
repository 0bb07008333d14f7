//! Interpolation of a geometry table inside the right-hand side.
//!
//! Each side's quantities are looked up at that side's own table coordinate
//! (thesis eq. 3.6) `y_contact = y_w − y_rail − y_irr`, which with the
//! gauge-shift approximation of eq. 3.5 accounts for rail motion, gauge
//! variation and lateral irregularities with one table. Two interpolants, as
//! thesis §5.3 compares: piecewise linear (continuous, kinks at the knots) and
//! natural cubic spline (continuous slope and curvature, but overshoot next to
//! jumps). A coordinate outside the table is an error, never an extrapolation.

use super::geometry::{GeometryRow, GeometryTable};
use super::profile::smoothing_spline;
use crate::dual::Scalar;
use thiserror::Error;

/// The interpolant.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation {
    /// Linear between rows.
    Linear,
    /// A natural cubic spline through the rows.
    CubicSpline,
    /// Monotone piecewise cubic Hermite (Fritsch–Carlson slopes).
    Monotone,
}

/// Which wheel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Side {
    /// The right wheel and rail.
    Right,
    /// The left wheel and rail.
    Left,
}

/// One side's interpolated geometry (`T`: `f64`, or a [`crate::dual::Dual`]
/// carrying derivatives).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SideGeometry<T = f64> {
    /// Rolling radius [m].
    pub rolling_radius: T,
    /// Contact angle [rad].
    pub contact_angle: T,
    /// Lateral distance of the contact from the wheelset centre [m].
    pub lateral_distance: T,
    /// Wheel and rail profile curvatures at the contact [1/m].
    pub wheel_curvature: T,
    /// Rail profile curvature at the contact [1/m].
    pub rail_curvature: T,
    /// Wheelset roll [rad] and centre height [m] at this coordinate.
    pub roll: T,
    /// Wheelset centre height [m].
    pub height: T,
}

/// A coordinate outside the table.
#[derive(Clone, Copy, Debug, Error, PartialEq)]
#[error(
    "table coordinate y = {:.6} mm lies outside the geometry table [{:.3}, {:.3}] mm",
    .y * 1e3,
    .low * 1e3,
    .high * 1e3
)]
pub struct OutOfTable {
    /// The coordinate asked for [m].
    pub y: f64,
    /// The table's range [m].
    pub low: f64,
    /// Upper end of the range [m].
    pub high: f64,
}

const COLUMNS: usize = 7;

/// A geometry table prepared for fast lookup.
#[derive(Clone, Debug)]
pub struct ContactTable {
    y: Vec<f64>,
    /// Per side, per column, values at the knots.
    values: [[Vec<f64>; COLUMNS]; 2],
    /// Per side, per column, at the knots: second derivatives for the
    /// spline, first derivatives for the monotone cubic (zeros for linear).
    knot_derivatives: [[Vec<f64>; COLUMNS]; 2],
    interpolation: Interpolation,
}

fn side_columns(row: &GeometryRow, side: Side) -> [f64; COLUMNS] {
    let c = if side == Side::Right {
        &row.right
    } else {
        &row.left
    };
    [
        c.rolling_radius,
        c.contact_angle,
        c.lateral_distance,
        c.wheel_curvature,
        c.rail_curvature,
        row.roll,
        row.z,
    ]
}

/// Why a geometry table cannot be interpolated.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum TableError {
    /// Fewer than three rows.
    #[error("a geometry table needs at least 3 rows")]
    TooFewRows {
        /// Rows given.
        rows: usize,
    },
    /// The lateral displacements do not increase.
    #[error("the geometry table's y must increase")]
    NotIncreasing,
}

/// Smooth the wheel and rail curvature columns of `table` (both sides)
/// with a cubic smoothing spline of equivalent bandwidth `width` [m]
/// (λ = width⁴ / mean row spacing: Silverman's equivalent kernel of the
/// smoothing spline, Ann. Statist. 12 (1984) 898), leaving every other
/// column as computed: the thesis's §5.3 smoothing of the curvature jumps
/// (fig. 5.10) that change the contact ellipse.
pub fn smooth_curvatures(table: &mut GeometryTable, width: f64) {
    let rows = &mut table.rows;
    if rows.len() < 3 {
        return;
    }
    let y: Vec<f64> = rows.iter().map(|r| r.y).collect();
    let spacing = (y[y.len() - 1] - y[0]) / (y.len() - 1) as f64;
    let lambda = width.powi(4) / spacing;
    type Column = fn(&mut GeometryRow) -> &mut f64;
    let columns: [Column; 4] = [
        |r| &mut r.right.wheel_curvature,
        |r| &mut r.right.rail_curvature,
        |r| &mut r.left.wheel_curvature,
        |r| &mut r.left.rail_curvature,
    ];
    for column in columns {
        let values: Vec<f64> = rows.iter_mut().map(|r| *column(r)).collect();
        let (smoothed, _) = smoothing_spline(&y, &values, lambda);
        for (row, value) in rows.iter_mut().zip(smoothed) {
            *column(row) = value;
        }
    }
}

impl ContactTable {
    /// From a computed table (rows must have increasing, evenly or unevenly spaced y).
    pub fn new(table: &GeometryTable, interpolation: Interpolation) -> Result<Self, TableError> {
        let rows = &table.rows;
        if rows.len() < 3 {
            return Err(TableError::TooFewRows { rows: rows.len() });
        }
        if rows.windows(2).any(|w| w[1].y <= w[0].y) {
            return Err(TableError::NotIncreasing);
        }
        let y: Vec<f64> = rows.iter().map(|r| r.y).collect();
        let mut values: [[Vec<f64>; COLUMNS]; 2] = Default::default();
        let mut knot_derivatives: [[Vec<f64>; COLUMNS]; 2] = Default::default();
        for (s, side) in [Side::Right, Side::Left].into_iter().enumerate() {
            for c in 0..COLUMNS {
                let column: Vec<f64> = rows.iter().map(|r| side_columns(r, side)[c]).collect();
                knot_derivatives[s][c] = match interpolation {
                    Interpolation::Linear => vec![0.0; column.len()],
                    Interpolation::CubicSpline => smoothing_spline(&y, &column, 0.0).1,
                    Interpolation::Monotone => monotone_slopes(&y, &column),
                };
                values[s][c] = column;
            }
        }
        Ok(Self {
            y,
            values,
            knot_derivatives,
            interpolation,
        })
    }

    /// The rows' table coordinates [m], ascending: the interpolant's knots.
    pub fn knots(&self) -> &[f64] {
        &self.y
    }

    /// The table's range of y [m].
    pub fn range(&self) -> (f64, f64) {
        (self.y[0], self.y[self.y.len() - 1])
    }

    /// `side`'s geometry at table coordinate `y_contact` [m] (eq. 3.6).
    pub fn side<S: Scalar>(&self, side: Side, y_contact: S) -> Result<SideGeometry<S>, OutOfTable> {
        let (low, high) = self.range();
        let y = y_contact.value();
        if !(y >= low && y <= high) {
            return Err(OutOfTable { y, low, high });
        }
        let k = crate::util::knot_interval(&self.y, y);
        let h = self.y[k + 1] - self.y[k];
        let a = (-y_contact + self.y[k + 1]) / h;
        let b = (y_contact - self.y[k]) / h;
        let s = if side == Side::Right { 0 } else { 1 };
        let value = |c: usize| {
            let (v, m) = (&self.values[s][c], &self.knot_derivatives[s][c]);
            let linear = a * v[k] + b * v[k + 1];
            match self.interpolation {
                Interpolation::Linear => linear,
                Interpolation::CubicSpline => {
                    linear + ((a * a * a - a) * m[k] + (b * b * b - b) * m[k + 1]) * h * h / 6.0
                }
                // Hermite form: the linear part plus the slopes' corrections
                // (a + b = 1).
                Interpolation::Monotone => hermite(v[k], v[k + 1], m[k], m[k + 1], a, h),
            }
        };
        Ok(SideGeometry {
            rolling_radius: value(0),
            contact_angle: value(1),
            lateral_distance: value(2),
            wheel_curvature: value(3),
            rail_curvature: value(4),
            roll: value(5),
            height: value(6),
        })
    }

    /// The interpolant.
    pub fn interpolation(&self) -> Interpolation {
        self.interpolation
    }

    /// Eq. 3.6: the table coordinate of a side from the wheelset's lateral
    /// position, that rail's lateral position and its lateral irregularity [m].
    pub fn contact_coordinate(wheelset_y: f64, rail_y: f64, irregularity_y: f64) -> f64 {
        wheelset_y - rail_y - irregularity_y
    }
}

/// Knot slopes of the monotone piecewise cubic Hermite interpolant
/// (Fritsch and Carlson 1980, with Fritsch and Butland's weighted harmonic
/// mean): zero where the data turn, so the interpolant never overshoots.
pub(crate) fn monotone_slopes(x: &[f64], v: &[f64]) -> Vec<f64> {
    let n = x.len();
    let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let secant: Vec<f64> = (0..n - 1).map(|k| (v[k + 1] - v[k]) / h[k]).collect();
    let mut slope = vec![0.0; n];
    for k in 1..n - 1 {
        let (left, right) = (secant[k - 1], secant[k]);
        if left * right > 0.0 {
            let w1 = 2.0 * h[k] + h[k - 1];
            let w2 = h[k] + 2.0 * h[k - 1];
            slope[k] = (w1 + w2) / (w1 / left + w2 / right);
        }
    }
    // Ends: the one-sided three-point slope, limited to keep monotonicity.
    let end = |h0: f64, h1: f64, s0: f64, s1: f64| {
        let d = ((2.0 * h0 + h1) * s0 - h0 * s1) / (h0 + h1);
        if d * s0 <= 0.0 {
            0.0
        } else if s0 * s1 <= 0.0 && d.abs() > 3.0 * s0.abs() {
            3.0 * s0
        } else {
            d
        }
    };
    if n > 2 {
        slope[0] = end(h[0], h[1], secant[0], secant[1]);
        slope[n - 1] = end(h[n - 2], h[n - 3], secant[n - 2], secant[n - 3]);
    } else {
        slope[0] = secant[0];
        slope[1] = secant[0];
    }
    slope
}

/// The cubic Hermite interpolant on a knot interval of width `h` with end
/// values `v0`, `v1` and end slopes `d0`, `d1`, at the point whose distance
/// from the right end is the fraction `a` of `h`: the linear part plus the
/// slopes' corrections.
pub(crate) fn hermite<S: Scalar>(v0: f64, v1: f64, d0: f64, d1: f64, a: S, h: f64) -> S {
    let b = -a + 1.0;
    let secant = (v1 - v0) / h;
    a * v0 + b * v1 + a * b * h * (a * (d0 - secant) - b * (d1 - secant))
}
