//! Rigid wheel/rail contact-point search and geometry tables (thesis §3.1,
//! like Kik's RSGEO): for each lateral wheelset displacement `y` (yaw
//! neglected) the roll angle `φ` and vertical position `z` at which both
//! wheels touch their rails, and per side the rolling radius, contact angle,
//! contact positions and profile curvatures.
//!
//! Cross-section in track axes: `Y` to the right, `Z` up. The right wheel's
//! surface in wheelset axes is `(d_w + s, −(r0 + ρ(s)))`, `d_w` the lateral
//! position of the tread datum (half the flange-back spacing plus the datum
//! offset), `ρ` the wheel profile; the left wheel is its mirror image. The
//! wheelset is placed at `(y, z)` and rolled by `φ` (positive lifts the right
//! wheel). The right rail surface is `(g, 0) + R(β)(s', −d(s'))`, `d` the rail
//! profile (depth), `β` the inclination (the rail leans towards the track
//! centre), `g` fixed by the gauge measured `gauge_depth` below the rail top.
//! Contact is where the vertical gap between wheel and rail is smallest, and
//! zero on both sides: for a trial roll angle the gaps fix `z`, and `φ` is
//! found by the secant method until both minima vanish together.

use super::profile::Profile;
use crate::numeric::roots;
use crate::util::golden_section_minimum;
use serde::Serialize;
use thiserror::Error;

/// How the rails are placed laterally.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RailPlacement {
    /// Gauge [m] between the gauge faces, measured `depth` [m] below the top.
    Gauge {
        /// Gauge [m].
        gauge: f64,
        /// Depth below the rail top where the gauge is measured [m].
        depth: f64,
    },
    /// The rail profile origin at `Y = ±position` [m] (analytic tests).
    Position(f64),
}

/// Track and wheelset set-up of a geometry computation. Defaults: the
/// Manchester benchmark (gauge 1435 mm at 14 mm, flange-back spacing 1360 mm,
/// datum 70 mm from the flange back, r0 = 460 mm) on rails inclined 1:40.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackSetup {
    /// Where the rails are.
    pub rails: RailPlacement,
    /// Rail inclination angle β [rad] (atan(1/40) for 1:40; 0 for a profile
    /// already canted).
    pub inclination: f64,
    /// Flange-back spacing [m].
    pub flange_back_spacing: f64,
    /// Lateral distance of the wheel profile datum (s = 0) from the flange back [m].
    pub datum_offset: f64,
    /// Nominal rolling radius at the datum [m].
    pub nominal_radius: f64,
}

impl Default for TrackSetup {
    fn default() -> Self {
        Self {
            rails: RailPlacement::Gauge {
                gauge: 1.435,
                depth: 0.014,
            },
            inclination: (1.0f64 / 40.0).atan(),
            flange_back_spacing: 1.360,
            datum_offset: 0.070,
            nominal_radius: 0.460,
        }
    }
}

impl TrackSetup {
    /// Lateral position of the wheel datum from the wheelset centre [m].
    pub fn datum_position(&self) -> f64 {
        0.5 * self.flange_back_spacing + self.datum_offset
    }
}

/// Settings of the table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GeometryParams {
    /// Largest |y| [m]. Default 0.010.
    pub range: f64,
    /// Step in y [m]. Default 0.05e-3.
    pub step: f64,
    /// A second contact within this vertical gap [m] is flagged as two-point
    /// contact. Default 0.1e-3.
    pub two_point_gap: f64,
    /// A move of the contact point on the wheel larger than this between
    /// neighbouring rows is flagged as a jump [m]. Default 1e-3.
    pub jump: f64,
    /// Rows at y = ±(k − ½)·step instead of k·step (reaching half a step
    /// beyond the range), so that y = 0 lies inside a row interval: a
    /// piecewise interpolant is then one smooth cubic about the centred
    /// wheelset, whose left wheel reads the table at −y, instead of having a
    /// knot there whose jump in curvature acts like a y·|y| term on small
    /// orbits. Default false (a row at y = 0).
    pub staggered: bool,
}

impl Default for GeometryParams {
    fn default() -> Self {
        Self {
            range: 0.010,
            step: 0.05e-3,
            two_point_gap: 0.1e-3,
            jump: 1e-3,
            staggered: false,
        }
    }
}

/// One side's contact.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct SideContact {
    /// Rolling radius [m].
    pub rolling_radius: f64,
    /// Contact angle [rad] (positive towards flange contact).
    pub contact_angle: f64,
    /// Lateral distance of the contact point from the wheelset centre [m].
    pub lateral_distance: f64,
    /// Contact position on the wheel profile (canonical s) [m].
    pub wheel_position: f64,
    /// Contact position on the rail profile (canonical s) [m].
    pub rail_position: f64,
    /// Lateral distance of the rail contact point from the track centre [m]
    /// (`a_rail` of thesis eq. B.3).
    pub rail_lateral: f64,
    /// Height of the contact point in track axes [m].
    pub height: f64,
    /// Wheel profile curvature at the contact [1/m] (positive convex).
    pub wheel_curvature: f64,
    /// Rail profile curvature at the contact [1/m] (positive convex).
    pub rail_curvature: f64,
    /// A second contact point lies within the two-point gap.
    pub two_point: bool,
    /// Vertical gap at this contact [m]: 0 for the main contact, the
    /// remaining gap for a second one.
    pub gap: f64,
}

/// One row of the geometry table.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct GeometryRow {
    /// Lateral wheelset displacement [m] (positive towards the right rail).
    pub y: f64,
    /// Roll angle [rad].
    pub roll: f64,
    /// Vertical position of the wheelset centre relative to y = 0 [m].
    pub z: f64,
    /// Contact on the right wheel.
    pub right: SideContact,
    /// Contact on the left wheel.
    pub left: SideContact,
    /// Second contacts in two-point zones (independent patches).
    pub right_second: Option<SideContact>,
    /// Second contact on the left wheel, in two-point zones.
    pub left_second: Option<SideContact>,
}

/// Why a table could not be computed.
#[derive(Clone, Debug, PartialEq, Error)]
#[error("{0}")]
pub struct GeometryError(pub String);

/// A computed table with its flagged intervals.
#[derive(Clone, Debug)]
pub struct GeometryTable {
    /// Rows by increasing lateral displacement.
    pub rows: Vec<GeometryRow>,
    /// `(y_before, y_after, side)` where the contact point jumps on the wheel.
    pub jumps: Vec<(f64, f64, &'static str)>,
    /// `(y_from, y_to, side)` intervals of two-point contact.
    pub two_point: Vec<(f64, f64, &'static str)>,
}

/// Wheel and rail of one side, placed.
#[derive(Clone)]
struct Pair<'a> {
    wheel: &'a Profile,
    rail: &'a Profile,
    /// Lateral offset of the rail profile origin [m].
    rail_offset: f64,
    inclination: f64,
    datum: f64,
    radius: f64,
    /// The lateral positions [m] (relative to the rail offset) where a
    /// vertical line may meet the placed rail more than once: `None` when
    /// the rail does not overhang.
    overhang: Option<(f64, f64)>,
    /// The rail's knots `(s, Y − rail offset)` as placed, for the search of
    /// every crossing where Newton's method does not serve.
    knots: Vec<(f64, f64)>,
}

/// The rail turned by `inclination`: its knots `(s, Y − rail offset)`, and
/// where it overhangs — the range of lateral positions (from the rail's
/// origin) swept by the knot intervals along which the lateral coordinate
/// does not rise, i.e. where a vertical line can meet the rail more than
/// once; `None` when it rises everywhere.
#[allow(clippy::type_complexity)]
fn placed_rail(rail: &Profile, inclination: f64) -> (Vec<(f64, f64)>, Option<(f64, f64)>) {
    let (sb, cb) = inclination.sin_cos();
    let knots: Vec<(f64, f64)> = rail.knots().map(|(s, d)| (s, s * cb + d * sb)).collect();
    let rises: Vec<bool> = knots
        .iter()
        .map(|&(s, _)| cb + rail.evaluate(s).1 * sb > 0.0)
        .collect();
    let mut range: Option<(f64, f64)> = None;
    for (k, pair) in knots.windows(2).enumerate() {
        let [(_, y0), (_, y1)] = [pair[0], pair[1]];
        if y1 <= y0 || !rises[k] || !rises[k + 1] {
            let (lo, hi) = (y0.min(y1), y0.max(y1));
            range = Some(match range {
                None => (lo, hi),
                Some((a, b)) => (a.min(lo), b.max(hi)),
            });
        }
    }
    (knots, range)
}

/// Vertical gap samples of one side: `(wheel s, gap)` per sample, and the
/// refined minimum.
struct SideGaps {
    samples: Vec<(f64, f64)>,
    best_s: f64,
    best_gap: f64,
}

/// Samples per side of [`Pair::nearest_minimum`]'s window: 4 mm at the
/// 0.1 mm spacing, wider than the 2 mm that separates two contact patches.
const NEAR_SAMPLES: usize = 40;

/// Evenly spaced wheel coordinates `lo + (hi − lo) k / count`, k = 0..=count [m].
#[derive(Clone, Copy, Debug)]
struct SampleGrid {
    lo: f64,
    hi: f64,
    count: usize,
}

impl SampleGrid {
    fn at(&self, k: usize) -> f64 {
        self.lo + (self.hi - self.lo) * k as f64 / self.count as f64
    }
}

impl<'a> Pair<'a> {
    /// The pair placed by the set-up (the rail by its gauge).
    fn placed(
        wheel: &'a Profile,
        rail: &'a Profile,
        setup: &TrackSetup,
    ) -> Result<Self, GeometryError> {
        let (knots, overhang) = placed_rail(rail, setup.inclination);
        Ok(Pair {
            wheel,
            rail,
            rail_offset: rail_offset(rail, setup)?,
            inclination: setup.inclination,
            datum: setup.datum_position(),
            radius: setup.nominal_radius,
            overhang,
            knots,
        })
    }

    /// Rail surface `(Y, Z)` in track axes at rail coordinate `s'` (right
    /// side, before mirroring), with its slope `dZ/dY`.
    fn rail_point(&self, s: f64) -> (f64, f64, f64) {
        let (d, d1, _) = self.rail.evaluate(s);
        let (sb, cb) = self.inclination.sin_cos();
        let y = self.rail_offset + s * cb + d * sb;
        let z = s * sb - d * cb;
        let slope = (sb - d1 * cb) / (cb + d1 * sb);
        (y, z, slope)
    }

    /// The rail coordinate at track position `Y`, if the rail is there:
    /// where a vertical line at `Y` meets the rail's surface, and where a
    /// turned rail overhangs (a UIC60 head's lower gauge face, slope −54,
    /// turned past 1:54 more than its file — the Manchester rail, canted
    /// 1:40, set to 1:20) and the line meets it more than once, the highest
    /// of those points, the one a wheel coming down touches. Newton's method
    /// from the untilted guess serves the usual single crossing; where its
    /// slope `dY/ds` is not positive or it does not land on `Y`, every knot
    /// interval of the profile that spans `Y` is solved by Brent's method.
    fn rail_at(&self, target: f64) -> Option<f64> {
        let (lo, hi) = self.rail.range();
        let (sb, cb) = self.inclination.sin_cos();
        let across = |s: f64| {
            let (d, d1, _) = self.rail.evaluate(s);
            (self.rail_offset + s * cb + d * sb - target, cb + d1 * sb)
        };
        let start = ((target - self.rail_offset) / cb).clamp(lo, hi);
        let stop = roots::NewtonStop {
            absolute: 1e-13,
            relative: 0.0,
            max_iterations: 30,
        };
        let s = roots::newton(start, None, stop, across);
        let (miss, slope) = across(s);
        let inside = s >= lo - 1e-12 && s <= hi + 1e-12;
        let single = match self.overhang {
            None => true,
            Some((a, b)) => {
                let y = target - self.rail_offset;
                // A margin for the spline's bulge between knots.
                y < a - 1e-4 || y > b + 1e-4
            }
        };
        if inside && miss.abs() <= 1e-10 && slope > 0.0 && single {
            return Some(s);
        }
        self.highest_crossing(target, &across)
    }

    /// The highest crossing of the vertical line at `target` with the
    /// rail, from every knot interval whose ends lie on both sides of it
    /// (scanned on the stored knots), solved by Brent's method in each;
    /// `across(s)` is `(Y(s) − target, dY/ds)`.
    fn highest_crossing(&self, target: f64, across: &impl Fn(f64) -> (f64, f64)) -> Option<f64> {
        let level = target - self.rail_offset;
        let mut best: Option<(f64, f64)> = None;
        for pair in self.knots.windows(2) {
            let [(a, ya), (b, yb)] = [pair[0], pair[1]];
            if (ya - level) * (yb - level) > 0.0 {
                continue;
            }
            let (fa, fb) = (across(a).0, across(b).0);
            if fa * fb > 0.0 {
                continue;
            }
            let s = roots::brent(a, b, fa, fb, |s| across(s).0);
            let (_, z, _) = self.rail_point(s);
            if best.is_none_or(|(_, top)| z > top) {
                best = Some((s, z));
            }
        }
        best.map(|(s, _)| s)
    }

    /// Wheel surface point in track axes for wheelset `(y, φ)` (z = 0), with
    /// `side` = +1 right, −1 left (mirrored in Y).
    fn wheel_point(&self, s: f64, y: f64, roll: f64, side: f64) -> (f64, f64) {
        let (rho, _, _) = self.wheel.evaluate(s);
        let (qy, qz) = (side * (self.datum + s), -(self.radius + rho));
        let (sr, cr) = roll.sin_cos();
        (y + qy * cr - qz * sr, qy * sr + qz * cr)
    }

    /// Vertical gap between wheel and rail at wheel coordinate `s`.
    fn gap(&self, s: f64, y: f64, roll: f64, side: f64) -> Option<f64> {
        let (wy, wz) = self.wheel_point(s, y, roll, side);
        let rail_s = self.rail_at(side * wy)?;
        let (_, rz, _) = self.rail_point(rail_s);
        Some(wz - rz)
    }

    /// The wheel coordinates sampled for one side's gap: `count + 1` points
    /// evenly over `[lo, hi]`, only where the wheel can lie over the rail
    /// (the rail's lateral extent mapped to wheel coordinates, widened by
    /// the roll's lateral shift r φ and 2 mm), at least 60 samples and ten
    /// across the rail, so that narrow rails (a knife edge) are resolved.
    /// `None` when the wheel cannot lie over the rail.
    fn sample_grid(&self, y: f64, roll: f64, side: f64, spacing: f64) -> Option<SampleGrid> {
        let (wheel_lo, wheel_hi) = self.wheel.range();
        let (rail_lo, rail_hi) = self.rail.range();
        let (y_a, _, _) = self.rail_point(rail_lo);
        let (y_b, _, _) = self.rail_point(rail_hi);
        let margin = self.radius * roll.abs() + 2e-3;
        let to_wheel = |track_y: f64| side * track_y - side * y - self.datum;
        let (w_a, w_b) = (to_wheel(side * y_a.min(y_b)), to_wheel(side * y_a.max(y_b)));
        let lo = wheel_lo.max(w_a.min(w_b) - margin);
        let hi = wheel_hi.min(w_a.max(w_b) + margin);
        if hi.is_nan() || lo.is_nan() || hi <= lo {
            return None;
        }
        let rail_width = (y_b - y_a).abs().max(1e-9);
        let count =
            (((hi - lo) / spacing.min(0.1 * rail_width)).ceil() as usize).clamp(60, 200_000);
        Some(SampleGrid { lo, hi, count })
    }

    /// The gap's minimum refined by golden sections between the samples
    /// next to the smallest one, `samples[best_index]`: `(s, gap)`.
    fn refined_minimum(
        &self,
        samples: &[(f64, f64)],
        best_index: usize,
        y: f64,
        roll: f64,
        side: f64,
    ) -> (f64, f64) {
        let best = samples[best_index];
        let left = samples[best_index.saturating_sub(1)].0;
        let right = samples[(best_index + 1).min(samples.len() - 1)].0;
        let f = |s: f64| self.gap(s, y, roll, side).unwrap_or(f64::INFINITY);
        let (s_best, g_best) = golden_section_minimum(f, left, right, 1e-12);
        if g_best <= best.1 {
            (s_best, g_best)
        } else {
            best
        }
    }

    /// The gap `(s, gap)` at the grid's samples `indices`, skipping those
    /// where the wheel is not over the rail, and the index of the smallest
    /// (the first of equal ones).
    fn sampled(
        &self,
        grid: &SampleGrid,
        indices: std::ops::RangeInclusive<usize>,
        y: f64,
        roll: f64,
        side: f64,
    ) -> (Vec<(f64, f64)>, usize) {
        let mut samples = Vec::with_capacity(indices.clone().count());
        let mut best = f64::INFINITY;
        let mut best_index = 0;
        for k in indices {
            let s = grid.at(k);
            if let Some(g) = self.gap(s, y, roll, side) {
                if g < best {
                    best = g;
                    best_index = samples.len();
                }
                samples.push((s, g));
            }
        }
        (samples, best_index)
    }

    /// The gap sampled over the whole grid, and its refined minimum.
    fn gaps(&self, y: f64, roll: f64, side: f64, spacing: f64) -> SideGaps {
        let none = || SideGaps {
            samples: Vec::new(),
            best_s: f64::NAN,
            best_gap: f64::INFINITY,
        };
        let Some(grid) = self.sample_grid(y, roll, side, spacing) else {
            return none();
        };
        let (samples, best_index) = self.sampled(&grid, 0..=grid.count, y, roll, side);
        if samples.is_empty() {
            return none();
        }
        let (best_s, best_gap) = self.refined_minimum(&samples, best_index, y, roll, side);
        SideGaps {
            samples,
            best_s,
            best_gap,
        }
    }

    /// The refined minimum of the gap among the grid's samples within
    /// [`NEAR_SAMPLES`] of wheel coordinate `near` [m]: the same numbers as
    /// [`Pair::gaps`] when the whole grid's smallest sample lies there, at a
    /// tenth of the cost. `None` when the window's smallest sample is at its
    /// edge, where a smaller one may lie outside.
    fn nearest_minimum(
        &self,
        y: f64,
        roll: f64,
        side: f64,
        spacing: f64,
        near: f64,
    ) -> Option<(f64, f64)> {
        let grid = self.sample_grid(y, roll, side, spacing)?;
        let centre = ((near - grid.lo) / (grid.hi - grid.lo) * grid.count as f64).round();
        if !centre.is_finite() {
            return None;
        }
        let centre = centre.clamp(0.0, grid.count as f64) as usize;
        let first = centre.saturating_sub(NEAR_SAMPLES);
        let last = (centre + NEAR_SAMPLES).min(grid.count);
        let (samples, best_index) = self.sampled(&grid, first..=last, y, roll, side);
        if samples.is_empty() {
            return None;
        }
        // At the window's edge the minimum may lie beyond it (unless the
        // edge is the grid's own).
        let at_low_edge = best_index == 0 && first > 0;
        let at_high_edge = best_index == samples.len() - 1 && last < grid.count;
        if at_low_edge || at_high_edge {
            return None;
        }
        Some(self.refined_minimum(&samples, best_index, y, roll, side))
    }

    /// The contact data at wheel coordinate `s` of the wheelset at `pose`,
    /// with its vertical `gap` [m] (0 for the main contact).
    fn contact_at(&self, s: f64, pose: &Pose, gap: f64, two_point: bool) -> SideContact {
        let Pose { y, roll, side, z } = *pose;
        let (rho, rho1, _) = self.wheel.evaluate(s);
        let (wy, wz) = self.wheel_point(s, y, roll, side);
        let rail_s = self.rail_at(side * wy).unwrap_or(f64::NAN);
        let (rail_y, _, rail_slope) = self.rail_point(rail_s);
        // The wheel's slope in the same (mirrored for the left) axes. At a
        // tangent contact both are equal; take the one of the flatter surface,
        // which the location error of the minimum disturbs least.
        let (sr, cr) = (side * roll).sin_cos();
        let wheel_slope = (sr - rho1 * cr) / (cr + rho1 * sr);
        let slope = if self.wheel.curvature(s).abs() <= self.rail.curvature(rail_s).abs() {
            wheel_slope
        } else {
            rail_slope
        };
        SideContact {
            rolling_radius: self.radius + rho,
            contact_angle: slope.atan(),
            lateral_distance: self.datum + s,
            wheel_position: s,
            rail_position: rail_s,
            rail_lateral: rail_y,
            height: wz + z,
            wheel_curvature: -self.wheel.curvature(s),
            rail_curvature: self.rail.curvature(rail_s),
            two_point,
            gap,
        }
    }

    /// The main contact and, where another local minimum of the gap lies
    /// more than 2 mm away and within `two_point_gap`, the second contact
    /// (thesis §3.2.2: the two patches are treated independently).
    fn contact(
        &self,
        gaps: &SideGaps,
        pose: &Pose,
        two_point_gap: f64,
    ) -> (SideContact, Option<SideContact>) {
        let Pose { y, roll, side, .. } = *pose;
        let s = gaps.best_s;
        let mut second: Option<(f64, f64)> = None;
        for w in gaps.samples.windows(3) {
            let (s1, g1) = w[1];
            if g1 <= w[0].1
                && g1 <= w[2].1
                && (s1 - s).abs() > 2e-3
                && g1 - gaps.best_gap < two_point_gap
            {
                // Refine the local minimum between the neighbouring samples.
                let f = |t: f64| self.gap(t, y, roll, side).unwrap_or(f64::INFINITY);
                let (t, g) = golden_section_minimum(f, w[0].0, w[2].0, 1e-12);
                let g = g - gaps.best_gap;
                if second.is_none_or(|(_, best)| g < best) {
                    second = Some((t, g.max(0.0)));
                }
            }
        }
        let main = self.contact_at(s, pose, 0.0, second.is_some());
        let other = second.map(|(t, g)| self.contact_at(t, pose, g, true));
        (main, other)
    }
}

/// Where a wheelset is for one side's contact search: lateral
/// displacement `y` [m], roll [rad], the side (+1 right, −1 left, mirrored
/// in Y) and the height `z` [m] it is lowered to.
#[derive(Clone, Copy, Debug)]
struct Pose {
    y: f64,
    roll: f64,
    side: f64,
    z: f64,
}

/// Lateral offset of the rail profile origin for a placement.
fn rail_offset(rail: &Profile, setup: &TrackSetup) -> Result<f64, GeometryError> {
    match setup.rails {
        RailPlacement::Position(p) => Ok(p),
        RailPlacement::Gauge { gauge, depth } => {
            let probe = Pair {
                wheel: rail,
                rail,
                rail_offset: 0.0,
                inclination: setup.inclination,
                datum: 0.0,
                radius: 0.0,
                overhang: None,
                knots: Vec::new(),
            };
            let (lo, hi) = rail.range();
            let count = 4000;
            let points: Vec<(f64, f64, f64)> = (0..=count)
                .map(|k| lo + (hi - lo) * k as f64 / count as f64)
                .map(|s| {
                    let (y, z, _) = probe.rail_point(s);
                    (s, y, z)
                })
                .collect();
            let (top_index, top) = points
                .iter()
                .enumerate()
                .max_by(|a, b| a.1 .2.total_cmp(&b.1 .2))
                .map(|(k, p)| (k, p.2))
                .expect("points");
            let level = top - depth;
            // Walk from the top towards the gauge side (smaller s).
            for k in (1..=top_index).rev() {
                let (a, b) = (points[k - 1], points[k]);
                if (a.2 - level) * (b.2 - level) <= 0.0 && a.2 != b.2 {
                    let t = (level - a.2) / (b.2 - a.2);
                    let y_gauge = a.1 + t * (b.1 - a.1);
                    return Ok(0.5 * gauge - y_gauge);
                }
            }
            Err(GeometryError(format!(
                "the rail profile does not reach {:.1} mm below its top on the gauge side; cannot place it by the gauge",
                depth * 1e3
            )))
        }
    }
}

/// Contact of the wheelset at lateral displacement `y`, starting the roll
/// search at `roll_guess`. `near` is where the neighbouring row's contacts
/// lie on the wheels `[right, left]` (wheel coordinates [m]): the roll's
/// iterations then sample the gap only there, and the whole wheel once at
/// the solution, which confirms that no other point of the wheel is nearer
/// the rail (else the search is repeated on the whole wheel throughout).
fn solve_row(
    right: &Pair,
    left: &Pair,
    y: f64,
    roll_guess: f64,
    near: Option<[f64; 2]>,
    params: &GeometryParams,
) -> Option<GeometryRow> {
    let spacing = 0.1e-3;
    let mismatch = |roll: f64| -> Option<(f64, SideGaps, SideGaps)> {
        let r = right.gaps(y, roll, 1.0, spacing);
        let l = left.gaps(y, roll, -1.0, spacing);
        if !r.best_gap.is_finite() || !l.best_gap.is_finite() {
            return None;
        }
        Some((l.best_gap - r.best_gap, r, l))
    };
    // Secant on the roll angle, its steps clamped to 0.02 rad.
    let settings = roots::SecantSettings {
        max_step: 0.02,
        f_tolerance: 1e-13,
        x_tolerance: 1e-15,
        flat: 1e-18,
        max_iterations: 60,
    };
    let whole_wheel = || -> Option<(f64, SideGaps, SideGaps)> {
        let b = roots::secant(roll_guess, roll_guess + 1e-5, &settings, |roll| {
            mismatch(roll).map(|m| m.0)
        })?;
        let (_, r, l) = mismatch(b)?;
        Some((b, r, l))
    };
    let near_contacts = |near: [f64; 2]| -> Option<(f64, SideGaps, SideGaps)> {
        // The minima found last, per side `(s, gap)`, each search centred
        // on the one before.
        let mut last = [(near[0], f64::NAN), (near[1], f64::NAN)];
        let b = roots::secant(roll_guess, roll_guess + 1e-5, &settings, |roll| {
            for (k, (pair, side)) in [(right, 1.0), (left, -1.0)].into_iter().enumerate() {
                last[k] = match pair.nearest_minimum(y, roll, side, spacing, last[k].0) {
                    Some(found) => found,
                    None => {
                        let g = pair.gaps(y, roll, side, spacing);
                        (g.best_s, g.best_gap)
                    }
                };
                if !last[k].1.is_finite() {
                    return None;
                }
            }
            Some(last[1].1 - last[0].1)
        })?;
        let (_, r, l) = mismatch(b)?;
        let confirmed = (r.best_s, r.best_gap) == last[0] && (l.best_s, l.best_gap) == last[1];
        confirmed.then_some((b, r, l))
    };
    let (b, r, l) = near.and_then(near_contacts).or_else(whole_wheel)?;
    // Lower the wheelset until it touches: z = −min gap (right = left now).
    let z = -r.best_gap;
    let pose = |side: f64| Pose {
        y,
        roll: b,
        side,
        z,
    };
    let (right_main, right_second) = right.contact(&r, &pose(1.0), params.two_point_gap);
    let (left_main, left_second) = left.contact(&l, &pose(-1.0), params.two_point_gap);
    Some(GeometryRow {
        y,
        roll: b,
        z,
        right: right_main,
        left: left_main,
        right_second,
        left_second,
    })
}

/// The geometry table of `wheel` on `rail` (the same profiles on both sides,
/// mirrored for the left).
pub fn geometry_table(
    wheel: &Profile,
    rail: &Profile,
    setup: &TrackSetup,
    params: &GeometryParams,
) -> Result<GeometryTable, GeometryError> {
    if !(params.step > 0.0 && params.range > 0.0) {
        return Err(GeometryError("the range and step must be positive".into()));
    }
    let right = Pair::placed(wheel, rail, setup)?;
    let left = right.clone();
    let count = (params.range / params.step).round() as usize;
    let centre = solve_row(&right, &left, 0.0, 0.0, None, params).ok_or_else(|| {
        GeometryError(
            "no contact with the wheelset centred: check the gauge, inclination and profiles"
                .into(),
        )
    })?;
    // Staggered rows sit half a step off the centre, which is then not a row.
    let (mut rows, half, count) = if params.staggered {
        (Vec::new(), 0.5, count + 1)
    } else {
        (vec![centre], 0.0, count)
    };
    // March outwards from the centre in both directions (warm starts), the
    // two directions on two threads.
    let march = |sign: f64| -> Result<Vec<GeometryRow>, GeometryError> {
        let mut rows = Vec::with_capacity(count);
        let mut roll = centre.roll;
        let mut near = [centre.right.wheel_position, centre.left.wheel_position];
        for k in 1..=count {
            let y = sign * (k as f64 - half) * params.step;
            let row = solve_row(&right, &left, y, roll, Some(near), params).ok_or_else(|| {
                GeometryError(format!("no contact found at y = {:.3} mm", y * 1e3))
            })?;
            roll = row.roll;
            near = [row.right.wheel_position, row.left.wheel_position];
            rows.push(row);
        }
        Ok(rows)
    };
    let (up, down) = rayon::join(|| march(1.0), || march(-1.0));
    let (mut up, mut down) = (up?, down?);
    down.reverse();
    let mut all = down;
    all.append(&mut rows);
    all.append(&mut up);
    let z0 = centre.z;
    for row in &mut all {
        row.z -= z0;
    }
    let mut jumps = Vec::new();
    let mut two_point = Vec::new();
    for (side, pick) in [("right", 0usize), ("left", 1usize)] {
        let get = |row: &GeometryRow| if pick == 0 { row.right } else { row.left };
        for w in all.windows(2) {
            if (get(&w[1]).wheel_position - get(&w[0]).wheel_position).abs() > params.jump {
                jumps.push((w[0].y, w[1].y, side));
            }
        }
        let mut start: Option<f64> = None;
        for (k, row) in all.iter().enumerate() {
            match (get(row).two_point, start) {
                (true, None) => start = Some(row.y),
                (false, Some(s)) => {
                    two_point.push((s, all[k - 1].y, side));
                    start = None;
                }
                _ => {}
            }
        }
        if let Some(s) = start {
            two_point.push((s, all[all.len() - 1].y, side));
        }
    }
    Ok(GeometryTable {
        rows: all,
        jumps,
        two_point,
    })
}

/// The right wheel's and rail's cross-sections about their contact, the
/// wheelset at lateral displacement `y` and touching (the input of the
/// non-Hertzian patch, [`crate::rail::patch`]). The left wheel at `y` is
/// the right one at `−y` (the same profiles, mirrored).
#[derive(Clone, Debug)]
pub struct ContactSection {
    /// The solved row (its `z` is the absolute lowering, not relative to
    /// the centred wheelset).
    pub row: GeometryRow,
    /// Wheel surface points `(Y, Z)` [m] in track axes (Z up), ordered along
    /// the profile, within `half_width` of the contact point.
    pub wheel: Vec<(f64, f64)>,
    /// Rail surface points `(Y, Z)` [m], likewise.
    pub rail: Vec<(f64, f64)>,
}

/// The contact of the right wheel at lateral displacement `y` [m] and the
/// two cross-sections sampled every `spacing` [m] over `half_width` [m]
/// either side of the contact point. The roll search is warm-started by
/// marching from the centred wheelset in steps of at most 0.1 mm, as the
/// table does.
pub fn contact_section(
    wheel: &Profile,
    rail: &Profile,
    setup: &TrackSetup,
    y: f64,
    half_width: f64,
    spacing: f64,
) -> Result<ContactSection, GeometryError> {
    if !(y.is_finite() && half_width > 0.0 && spacing > 0.0 && spacing < half_width) {
        return Err(GeometryError(format!(
            "need a finite y and 0 < spacing < half width (got y = {y}, half width = {half_width}, spacing = {spacing})"
        )));
    }
    let pair = Pair::placed(wheel, rail, setup)?;
    let params = GeometryParams::default();
    let steps = ((y.abs() / 1e-4).ceil() as usize).max(1);
    let mut roll = 0.0;
    let mut row = None;
    for k in 0..=steps {
        let at = y * k as f64 / steps as f64;
        let solved = solve_row(&pair, &pair, at, roll, None, &params)
            .ok_or_else(|| GeometryError(format!("no contact found at y = {:.3} mm", at * 1e3)))?;
        roll = solved.roll;
        row = Some(solved);
    }
    let row = row.expect("at least one row");
    let contact = row.right;
    let count = (2.0 * half_width / spacing).ceil() as usize;
    let (wheel_lo, wheel_hi) = wheel.range();
    let wheel_points = (0..=count)
        .map(|k| contact.wheel_position - half_width + 2.0 * half_width * k as f64 / count as f64)
        .filter(|s| *s >= wheel_lo && *s <= wheel_hi)
        .map(|s| {
            let (wy, wz) = pair.wheel_point(s, y, row.roll, 1.0);
            (wy, wz + row.z)
        })
        .collect();
    let (rail_lo, rail_hi) = rail.range();
    let rail_points = (0..=count)
        .map(|k| contact.rail_position - half_width + 2.0 * half_width * k as f64 / count as f64)
        .filter(|s| *s >= rail_lo && *s <= rail_hi)
        .map(|s| {
            let (ry, rz, _) = pair.rail_point(s);
            (ry, rz)
        })
        .collect();
    Ok(ContactSection {
        row,
        wheel: wheel_points,
        rail: rail_points,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rail::profile::ProfileKind;

    /// A rail head whose gauge face (s < 0) drops with slope −54 (as the
    /// lower gauge face of UIC60 does) below a crown of radius 0.3 m.
    fn steep_faced_rail() -> Profile {
        let points: Vec<(f64, f64)> = (0..=400)
            .map(|k| {
                let s = -0.012 + 0.040 * k as f64 / 400.0;
                let depth = if s < -0.01 {
                    s * s / 0.6 - 54.0 * (s + 0.01)
                } else {
                    s * s / 0.6
                };
                (s, depth)
            })
            .collect();
        Profile::from_points(points, ProfileKind::Rail, 0.0).unwrap()
    }

    #[test]
    fn a_vertical_line_meets_an_overhanging_rail_at_its_highest_point() {
        // Turned by 0.03 rad the face overhangs (1 − 54 · 0.03 < 0): lines
        // over it meet the rail three times. `rail_at` must return the
        // highest of them, found here by dense sampling of the profile
        // (1e5 points, interpolated linearly at the crossing: good to about
        // 1e-9 m); not
        // turned, the rail rises everywhere and Newton's single crossing
        // stands.
        let rail = steep_faced_rail();
        for (inclination, overhangs) in [(0.0, false), (0.03, true)] {
            let (knots, overhang) = placed_rail(&rail, inclination);
            let pair = Pair {
                wheel: &rail,
                rail: &rail,
                rail_offset: 0.0,
                inclination,
                datum: 0.0,
                radius: 0.0,
                overhang,
                knots,
            };
            assert_eq!(
                pair.overhang.is_some(),
                overhangs,
                "inclination {inclination}"
            );
            let (lo, hi) = rail.range();
            let dense: Vec<(f64, f64)> = (0..=100_000)
                .map(|k| {
                    let (y, z, _) = pair.rail_point(lo + (hi - lo) * k as f64 / 1e5);
                    (y, z)
                })
                .collect();
            for target in [-0.0118, -0.0112, -0.0105, -0.009, 0.0, 0.015] {
                let highest = dense
                    .windows(2)
                    .filter(|w| (w[0].0 - target) * (w[1].0 - target) <= 0.0)
                    .map(|w| {
                        let t = (target - w[0].0) / (w[1].0 - w[0].0);
                        w[0].1 + t * (w[1].1 - w[0].1)
                    })
                    .fold(f64::NEG_INFINITY, f64::max);
                let Some(s) = pair.rail_at(target) else {
                    assert!(highest == f64::NEG_INFINITY, "{target}: no crossing found");
                    continue;
                };
                let (y, z, _) = pair.rail_point(s);
                assert!((y - target).abs() < 1e-12, "{inclination} {target}: Y {y}");
                assert!(
                    (z - highest).abs() < 1e-8,
                    "{inclination} {target}: Z {z} against the highest {highest}"
                );
            }
        }
    }

    /// The Manchester benchmark's S1002 wheel on its UIC60 rail (canted
    /// 1:40 in the file), turned a further `inclination`.
    fn manchester(inclination: f64) -> (Profile, Profile, TrackSetup) {
        let read = |name: &str, kind: ProfileKind| {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("tests/data/profiles")
                .join(name);
            let text = std::fs::read_to_string(path).unwrap();
            Profile::from_text(&text, kind, &Default::default()).unwrap()
        };
        let setup = TrackSetup {
            inclination,
            ..Default::default()
        };
        (
            read("MBench_S1002_v3.prw", ProfileKind::Wheel),
            read("MBench_UIC60_v3.prr", ProfileKind::Rail),
            setup,
        )
    }

    #[test]
    fn the_search_near_the_last_contact_gives_the_whole_wheels_minimum() {
        // Truth: the whole wheel's scan. Centred on that scan's minimum the
        // window returns it bit for bit (the same samples and the same
        // golden section), over the tread, the jump to the flange
        // (6–6.4 mm) and flange contact, at 1:40 and 1:20.
        for inclination in [0.0, 0.025] {
            let (wheel, rail, setup) = manchester(inclination);
            let pair = Pair::placed(&wheel, &rail, &setup).unwrap();
            for y_mm in [-9.0, -6.2, -3.0, 0.0, 0.01, 2.5, 5.9, 6.1, 6.3, 6.5, 9.0] {
                let y = y_mm * 1e-3;
                for (roll, side) in [(0.0, 1.0), (2e-4, -1.0), (-1e-3, 1.0)] {
                    let whole = pair.gaps(y, roll, side, 0.1e-3);
                    let near = pair.nearest_minimum(y, roll, side, 0.1e-3, whole.best_s);
                    assert_eq!(
                        near,
                        Some((whole.best_s, whole.best_gap)),
                        "1:{inclination} y {y_mm} mm roll {roll} side {side}"
                    );
                }
            }
            // Whole rows, searched near the neighbouring row's contacts
            // and on the whole wheel, agree: roll and lowering to 1e-15 (the
            // secant's tolerance on the roll balance, 1e-13 m, over a
            // lever of a metre), contact points to 1e-8 m (the gap is
            // flat across a conformal flange contact).
            let params = GeometryParams::default();
            let mut previous = solve_row(&pair, &pair, 0.0, 0.0, None, &params).unwrap();
            for k in 1..=60 {
                let y = 1e-4 * k as f64 + 2e-3 * (k > 30) as u8 as f64;
                let near = [previous.right.wheel_position, previous.left.wheel_position];
                let fast = solve_row(&pair, &pair, y, previous.roll, Some(near), &params).unwrap();
                let whole = solve_row(&pair, &pair, y, previous.roll, None, &params).unwrap();
                assert!((fast.roll - whole.roll).abs() < 1e-15, "y {y}: roll");
                assert!((fast.z - whole.z).abs() < 1e-15, "y {y}: z");
                for (a, b) in [(fast.right, whole.right), (fast.left, whole.left)] {
                    assert!((a.wheel_position - b.wheel_position).abs() < 1e-8, "y {y}");
                    assert!((a.rail_position - b.rail_position).abs() < 1e-8, "y {y}");
                }
                // A hint 20 mm off the contact (the window holds another
                // part of the wheel) is caught by the whole wheel's scan at
                // the solution: the row is the whole wheel's, bit for bit.
                let astray = [near[0] + 0.02, near[1] - 0.02];
                let caught =
                    solve_row(&pair, &pair, y, previous.roll, Some(astray), &params).unwrap();
                assert_eq!(
                    (caught.roll, caught.z),
                    (whole.roll, whole.z),
                    "y {y}: astray"
                );
                assert_eq!(caught.right.wheel_position, whole.right.wheel_position);
                previous = fast;
            }
        }
    }
}
