//! Contact from real wheel and rail profiles: the geometry table of
//! [`crate::rail::geometry`] (rigid contact search, thesis §3.1), looked up
//! at the wheelset's lateral displacement, with Hertz ellipses (§3.2.1)
//! scaled from unit load, creepages with spin (eqs. 3.14–3.16), creep
//! forces by Kalker's linear theory or Shen–Hedrick–Elkins (eqs. 3.17–3.21)
//! and the projection of eq. 3.22.
//!
//! Normal forces are either quasi-static — the wheelset's vertical position
//! and roll follow the table (they are not degrees of freedom), and the two
//! normal forces balance the axle load and the roll moment about the
//! wheelset centre — or elastic (§3.2.2): z and φ are degrees of freedom,
//! each wheel's penetration into its rail follows eq. 3.13 about the rigid
//! contact position of the table, and the normal force follows from a
//! constant Hertzian spring (eq. 3.12) or the Hertz law (eq. 3.10). Either
//! way the lateral components of the normal forces give the gravitational
//! stiffness and the flange force.
//!
//! Displacements are measured from the static equilibrium of the centred
//! wheelset: in the elastic model the wheelset carries the static axle load
//! (its weight and the suspension's preload) as a constant force, and its
//! centre sits the static sink below the rigid contact position, found in
//! closed form from the normal law (the vertical balance N cos δ0 = load).

use super::contact_patch::{main_patch, Patch, UnitContact};
use super::two_point::PatchTracks;
use super::{add_point_force, Dof, RailPosition, WheelsetForces, SLOTS};
use crate::dual::Scalar;
use crate::numeric::roots;
use crate::rail::creep::CreepForces;
use crate::rail::creep::{
    closed_form_creep_forces, creep_forces, kalker_row_ratios, CreepContact, CreepLaw, Creepages,
};
use crate::rail::hertz::Material;
use crate::rail::table::{hermite, ContactTable, Side, SideGeometry};

/// The prepared contact of a wheelset on its track.
#[derive(Clone, Debug)]
pub(crate) struct TableContact {
    pub table: ContactTable,
    /// Table rows' y [m] and the right wheel's Hertz semi-axes and
    /// approach at 1 N [m] (the left wheel's at −y).
    pub unit_y: Vec<f64>,
    pub unit_contacts: Vec<UnitContact>,
    /// Knot slopes of a, b, q(1) against y for the monotone interpolant
    /// (empty: linear), so the creep coefficients have no kinks where the
    /// geometry has none.
    pub unit_slopes: Vec<[f64; 3]>,
    /// The right wheel's geometry with the wheelset centred (y = 0): the
    /// nominal rolling radius r0 and the static contact angle δ0.
    pub centre: SideGeometry,
    pub law: CreepLaw,
    pub material: Material,
    /// Quantity ids: static load per wheel [N], μ.
    pub wheel_load: usize,
    pub friction: usize,
    /// Quantity ids of the factors on Kalker's C11, C22, C23/C33.
    pub creep_factors: [usize; 3],
    /// Elastic normal contact; `None`: quasi-static normal forces.
    pub normal: Option<NormalLaw>,
    /// Second contact patches in two-point zones (elastic contact only);
    /// `None`: one patch per wheel.
    pub patches: Option<PatchTracks>,
    /// Every patch of the right wheel with the wheelset centred (the main
    /// contact first), for the static sink.
    pub centre_patches: Vec<Patch>,
}

/// How an elastic contact's normal force follows from its penetration q.
#[derive(Clone, Copy, Debug)]
pub(crate) enum NormalLaw {
    /// N = c_hertz q (eq. 3.12); the quantity id of c_hertz [N/m].
    Constant(usize),
    /// N = (q / q(1))^{3/2} (eq. 3.10).
    Hertz,
}

/// Penetration [m] of the right wheel into its rail at `patch` (positive:
/// pressed together) for a wheelset at vertical position `z` (down) and roll
/// `phi` (right side down) over the table's rigid contact position `rigid`,
/// `sink` [m] below the rigid contact position at y = 0: the normal
/// component of the wheel point's displacement from the rigid contact
/// position (eq. 3.13 with Δp_z = −penetration), less the patch's gap
/// measured along its normal. The left wheel is the right one mirrored.
fn penetration<S: Scalar>(patch: &Patch<S>, rigid: &SideGeometry<S>, z: S, phi: S, sink: f64) -> S {
    let (sin, cos) = patch.contact_angle.sin_cos();
    // The rigid position in these axes: z down, φ right side down.
    let roll = phi + rigid.roll;
    let drop = z + rigid.height + sink;
    -(sin * patch.rolling_radius * roll) + cos * (drop + patch.lateral_distance * roll - patch.gap)
}

/// A wheelset's motion as its contact patches' creepages need it (thesis
/// eqs. 3.14–3.16).
#[derive(Clone, Copy)]
struct WheelMotion<S> {
    /// Forward speed V [m/s].
    speed: f64,
    /// Rotation rate about the axle, ϑ − V/r0 [rad/s].
    omega: S,
    /// Yaw angle ψ [rad].
    psi: S,
    /// Yaw rate in the track frame, ψ̇ + V/R [rad/s].
    yaw_rate: S,
    /// Track curvature 1/R [1/m].
    curvature: f64,
    /// Roll rate φ̇ [rad/s].
    phi_dot: S,
    /// Lateral velocity of each wheel over its rail (right, left) [m/s].
    y_dot_side: [S; 2],
    /// Coefficient of adhesion μ [-].
    friction: f64,
    /// Factors on Kalker's C11, C22, C23/C33 [-].
    creep_factors: [f64; 3],
}

impl TableContact {
    /// A wheelset at lateral displacement `y` [m] on rigid rails, as its
    /// states: vertical position z [m, down] and roll φ [rad] that put it
    /// at the table's rigid contact position there, sunk by the static
    /// sink as at y = 0 (both wheels' roll terms of eq. 3.13 cancel).
    /// `None` outside the table.
    pub(crate) fn rigid_seat(&self, y: f64) -> Option<(f64, f64)> {
        let side = self.table.side(Side::Right, y).ok()?;
        Some((self.centre.height - side.height, -side.roll))
    }

    /// The right wheel's kinks in its table coordinate [m]: the table's
    /// knots, and where the Hertz ellipse's a/b passes a row of Kalker's
    /// table (the creep coefficients are interpolated linearly between
    /// its rows). The left wheel's are these negated.
    pub(crate) fn kinks(&self) -> Vec<f64> {
        // The unit contacts are tabulated at the same rows (`unit_y`).
        let mut kinks = self.table.knots().to_vec();
        let ratio = |y: f64| {
            let unit = self.unit_at(y);
            unit.a / unit.b
        };
        // a/b need not be monotone between knots: four pieces per interval.
        const PIECES: usize = 4;
        for interval in self.unit_y.windows(2) {
            let width = (interval[1] - interval[0]) / PIECES as f64;
            for piece in 0..PIECES {
                let low = interval[0] + width * piece as f64;
                let high = low + width;
                let (r_low, r_high) = (ratio(low), ratio(high));
                for row in kalker_row_ratios() {
                    if (r_low - row) * (r_high - row) < 0.0 {
                        let rising = r_high > r_low;
                        let at =
                            roots::bisection(low, high, 1e-15, 200, |y| (ratio(y) < row) == rising);
                        kinks.push(at);
                    }
                }
            }
        }
        kinks
    }

    pub(crate) fn unit_at<S: Scalar>(&self, y: S) -> UnitContact<S> {
        let ys = &self.unit_y;
        let k = crate::util::knot_interval(ys, y.value());
        let h = ys[k + 1] - ys[k];
        let t = ((y - ys[k]) / h).clamp(0.0, 1.0);
        let (u0, u1) = (self.unit_contacts[k], self.unit_contacts[k + 1]);
        let mix = |c: usize, v0: f64, v1: f64| match self.unit_slopes.get(k..k + 2) {
            Some([d0, d1]) => hermite(v0, v1, d0[c], d1[c], -t + 1.0, h),
            _ => t * (v1 - v0) + v0,
        };
        UnitContact {
            a: mix(0, u0.a, u1.a),
            b: mix(1, u0.b, u1.b),
            approach: mix(2, u0.approach, u1.approach),
        }
    }

    /// Normal force [N] at penetration `q` [m] with the unit contact `unit`.
    fn normal_force<S: Scalar>(law: NormalLaw, values: &[f64], q: S, unit: &UnitContact<S>) -> S {
        if q.value() <= 0.0 {
            return S::constant(0.0);
        }
        match law {
            NormalLaw::Constant(c) => q * values[c],
            NormalLaw::Hertz => (q / unit.approach).powf(1.5),
        }
    }

    /// The static sink [m] of the centred wheelset below its rigid contact
    /// position: the drop d at which the patches' normal forces carry the
    /// wheel load, Σ N(cos δ (d − gap)) cos δ = load. With one patch this
    /// is closed form for both laws; a second patch loaded at rest is
    /// added by Newton's method from the one-patch drop, which lies above
    /// the root of this convex, increasing function, so the iteration
    /// descends to it monotonically.
    fn static_sink(&self, law: NormalLaw, values: &[f64], load: f64) -> f64 {
        let main = &self.centre_patches[0];
        let cos = main.contact_angle.cos();
        let normal = load / cos;
        let q0 = match law {
            NormalLaw::Constant(c) => normal / values[c],
            NormalLaw::Hertz => main.unit.approach * normal.powf(2.0 / 3.0),
        };
        let drop = q0 / cos;
        let others = &self.centre_patches[1..];
        if others.iter().all(|p| p.gap >= drop) {
            return drop;
        }
        let stop = roots::NewtonStop {
            absolute: 0.0,
            relative: 1e-14,
            max_iterations: 60,
        };
        roots::newton(drop, None, stop, |drop| {
            let (mut residual, mut slope) = (-load, 0.0);
            for patch in &self.centre_patches {
                let cos = patch.contact_angle.cos();
                let q = cos * (drop - patch.gap);
                if q > 0.0 {
                    let (n, dn) = match law {
                        NormalLaw::Constant(c) => (values[c] * q, values[c]),
                        NormalLaw::Hertz => {
                            let ratio = q / patch.unit.approach;
                            (ratio.powf(1.5), 1.5 * ratio.sqrt() / patch.unit.approach)
                        }
                    };
                    residual += n * cos;
                    slope += dn * cos * cos;
                }
            }
            (residual, slope)
        })
    }

    /// Which wheel's table coordinate lies outside the geometry table, with
    /// the coordinate and the table's range; `None` when both are inside.
    pub(crate) fn outside_table(
        &self,
        q: &[f64; SLOTS],
        rails: &RailPosition<f64>,
    ) -> Option<String> {
        let lateral = q[Dof::Lateral.slot()];
        // As in `forces`: the left wheel is looked up at minus its coordinate.
        let right = self.table.side(Side::Right, lateral - rails.lateral[0]);
        let left = self.table.side(Side::Right, -(lateral - rails.lateral[1]));
        match (right, left) {
            (Err(e), _) => Some(format!("the right wheel's {e}")),
            (_, Err(e)) => Some(format!("the left wheel's (mirrored) {e}")),
            _ => None,
        }
    }

    /// d(roll)/dy of the table at `y` (central difference inside the table).
    fn roll_slope<S: Scalar>(&self, y: S) -> S {
        let h = 1e-6;
        let (low, high) = self.table.range();
        let ya = if y.value() - h < low {
            S::constant(low)
        } else {
            y - h
        };
        let yb = if y.value() + h > high {
            S::constant(high)
        } else {
            y + h
        };
        match (
            self.table.side(Side::Right, yb),
            self.table.side(Side::Right, ya),
        ) {
            (Ok(p), Ok(m)) if yb.value() > ya.value() => (p.roll - m.roll) / (yb - ya),
            _ => S::constant(0.0),
        }
    }

    /// True when [`TableContact::forces`] over [`crate::dual::Dual`] gives
    /// the exact derivatives: second patches (their interpolation between
    /// rows is f64) and FASTSIM are not written over [`Scalar`].
    pub fn differentiable(&self) -> bool {
        self.patches.is_none() && !matches!(self.law, CreepLaw::Fastsim { .. })
    }

    /// The contact forces on a wheelset with coordinates `q` and velocities
    /// `v` (slots of [`Motion`]) over rails at `rails`: the generalised
    /// forces on the wheelset and the lateral and vertical force on its
    /// track body; `None` when the wheelset left the table or the contact
    /// cannot be evaluated (the caller then returns a non-finite rate,
    /// which stops an integration with the state and time named).
    ///
    /// `rails` is where the rails under the wheelset are (the moving track's
    /// body and the irregularities): each side's table coordinate is
    /// y_w − y_rail of that side (eq. 3.6), the lateral creepage takes that
    /// rail's velocity (eq. 3.15), the penetration its vertical position (eq.
    /// 3.13). The track body gets the reaction, less the static axle load
    /// its springs carry at the static equilibrium.
    pub(crate) fn forces<S: Scalar>(
        &self,
        values: &[f64],
        wheel_load: Option<usize>,
        speed: f64,
        q: &[S; SLOTS],
        v: &[S; SLOTS],
        rails: &RailPosition<S>,
    ) -> Option<WheelsetForces<S>> {
        let zero = S::constant(0.0);
        let load = values[wheel_load.unwrap_or(self.wheel_load)];
        let lateral = Dof::Lateral.slot();
        // Right and left table coordinates; the left wheel is looked up as the
        // right one at minus its coordinate.
        let y_side = [0, 1].map(|s| q[lateral] - rails.lateral[s]);
        let y_dot_side = [0, 1].map(|s| v[lateral] - rails.lateral_velocity[s]);
        // One wheel and one rail profile, mirrored: the left wheel at y sees
        // what the right one sees at −y, which keeps the model exactly
        // symmetric (the two sides' contact searches agree only to their
        // tolerance).
        let (Ok(right), Ok(left)) = (
            self.table.side(Side::Right, y_side[0]),
            self.table.side(Side::Right, -y_side[1]),
        ) else {
            return None;
        };
        let rigid = [right, left];
        let patches = self.wheel_patches(y_side, &rigid);
        let mut normals = [[zero; 5]; 2];
        let mut wheelset = [zero; SLOTS];
        let phi_dot = match self.normal {
            Some(law) => {
                normals = self.elastic_normals(law, values, load, q, rails, &rigid, &patches);
                // The static axle load: the wheelset's weight and the
                // suspension's preload, constant (displacements are from the
                // static equilibrium).
                wheelset[Dof::Vertical.slot()] += S::constant(2.0 * load);
                v[Dof::Roll.slot()]
            }
            None => {
                let y = (y_side[0] + y_side[1]) * 0.5;
                let y_dot = (y_dot_side[0] + y_dot_side[1]) * 0.5;
                self.quasi_static_normals(load, y, y_dot, &rigid, &mut normals)?
            }
        };
        let omega = v[Dof::Spin.slot()] - speed / self.centre.rolling_radius;
        let motion = WheelMotion {
            speed,
            omega,
            psi: q[Dof::Yaw.slot()],
            // In a curve the wheelset's yaw rate is ψ̇ + V/R: its track
            // frame turns.
            yaw_rate: v[Dof::Yaw.slot()] + speed * rails.curvature,
            curvature: rails.curvature,
            phi_dot,
            y_dot_side,
            friction: values[self.friction],
            creep_factors: self.creep_factors.map(|q| values[q]),
        };
        let mut on_rails = [zero; 2];
        let mut lateral_on_wheels = [zero; 2];
        let mut vertical_on_wheels = [zero; 2];
        for s in 0..2 {
            let sign = if s == 0 { -1.0 } else { 1.0 };
            for (patch, &normal) in patches[s].iter().zip(&normals[s]) {
                let Some(patch) = patch else { continue };
                let t = self.patch_creep(&motion, s, patch, normal, sign)?;
                // Eq. 3.22: creep forces in the contact plane and the normal
                // force, in track axes (x, y, z down), at the contact point
                // (0, ±a, r) from the wheelset centre. Right: tangent
                // (cos δ, −sin δ), normal (−sin δ, −cos δ) in (y, z); the
                // left mirrored.
                let (sin, cos) = patch.contact_angle.sin_cos();
                let on_wheel = [
                    t.longitudinal,
                    t.lateral * cos + normal * sin * sign,
                    t.lateral * sin * sign - normal * cos,
                ];
                add_point_force(
                    &mut wheelset,
                    &[zero, patch.lateral_distance * -sign, patch.rolling_radius],
                    &on_wheel,
                );
                // The spin moment about the contact normal, projected on z.
                wheelset[Dof::Yaw.slot()] += t.spin_moment * cos;
                wheelset[Dof::Spin.slot()] += patch.rolling_radius * t.longitudinal;
                on_rails[0] += on_wheel[1];
                on_rails[1] += on_wheel[2];
                lateral_on_wheels[s] += on_wheel[1];
                vertical_on_wheels[s] += on_wheel[2];
            }
        }
        Some(WheelsetForces {
            wheelset,
            track: [-on_rails[0], -(on_rails[1] + 2.0 * load)],
            rail_lateral: Some(lateral_on_wheels.map(|f| -f)),
            // The whole normal force (the beams carry the moving wheel load).
            rail_vertical: Some(vertical_on_wheels.map(|f| -f)),
        })
    }

    /// Each wheel's patches at table coordinates `y_side` (right, left):
    /// the main contact from the table's interpolant `rigid`, and in
    /// two-point zones the other patches.
    fn wheel_patches<S: Scalar>(
        &self,
        y_side: [S; 2],
        rigid: &[SideGeometry<S>; 2],
    ) -> [[Option<Patch<S>>; 5]; 2] {
        // Hertz at 1 N per side, for the normal law and the creep ellipse.
        let units = [self.unit_at(y_side[0]), self.unit_at(-y_side[1])];
        let mut patches: [[Option<Patch<S>>; 5]; 2] = [[None; 5]; 2];
        for (s, coordinate) in [y_side[0], -y_side[1]].into_iter().enumerate() {
            let main = Some(main_patch(&rigid[s], units[s]));
            match (&self.patches, self.normal) {
                (Some(tracks), Some(_)) => {
                    let (others, main_continues) = tracks.at(coordinate.value());
                    if main_continues {
                        patches[s][0] = main;
                    }
                    for (slot, other) in patches[s][1..].iter_mut().zip(&others) {
                        *slot = other.map(|p| p.lift());
                    }
                }
                _ => patches[s][0] = main,
            }
        }
        patches
    }

    /// Elastic normal forces of every patch (thesis eqs. 3.10–3.13): z and
    /// φ are states; the left wheel is the right one mirrored (state
    /// (−y, z, −φ)).
    #[allow(clippy::too_many_arguments)]
    fn elastic_normals<S: Scalar>(
        &self,
        law: NormalLaw,
        values: &[f64],
        load: f64,
        q: &[S; SLOTS],
        rails: &RailPosition<S>,
        rigid: &[SideGeometry<S>; 2],
        patches: &[[Option<Patch<S>>; 5]; 2],
    ) -> [[S; 5]; 2] {
        let mut normals = [[S::constant(0.0); 5]; 2];
        let z = [0, 1].map(|s| q[Dof::Vertical.slot()] - rails.vertical[s]);
        let phi = [q[Dof::Roll.slot()], -q[Dof::Roll.slot()]];
        // The sink is measured from the rigid contact position of the
        // centred wheelset as the interpolant gives it (with the rows half a
        // step off the centre, not exactly the table's 0).
        let sink = self.static_sink(law, values, load) - self.centre.height;
        for s in 0..2 {
            for (patch, normal) in patches[s].iter().zip(&mut normals[s]) {
                if let Some(patch) = patch {
                    let depth = penetration(patch, &rigid[s], z[s], phi[s], sink);
                    *normal = Self::normal_force(law, values, depth, &patch.unit);
                }
            }
        }
        normals
    }

    /// Quasi-static normal forces of the main patches (vertical balance and
    /// zero roll moment) at mean table coordinate `y` moving at `y_dot`;
    /// returns the roll rate φ̇ the table's roll gives. `None` where the
    /// balance is singular.
    fn quasi_static_normals<S: Scalar>(
        &self,
        wheel_load: f64,
        y: S,
        y_dot: S,
        rigid: &[SideGeometry<S>; 2],
        normals: &mut [[S; 5]; 2],
    ) -> Option<S> {
        let [right, left] = rigid;
        // Roll rate from the table's roll (positive lifting the right
        // wheel, i.e. thesis φ = −roll); its slope is even in y, taken as
        // the mean of the slopes at ±y so the mirror symmetry is exact.
        let roll_slope = (self.roll_slope(y) + self.roll_slope(-y)) * 0.5;
        let axle_load = 2.0 * wheel_load;
        let (sin_r, cos_r) = right.contact_angle.sin_cos();
        let (sin_l, cos_l) = left.contact_angle.sin_cos();
        let arm_right = right.lateral_distance * cos_r - right.rolling_radius * sin_r;
        let arm_left = left.lateral_distance * cos_l - left.rolling_radius * sin_l;
        // N_r cos δr + N_l cos δl = W, N_r arm_r = N_l arm_l.
        let determinant = cos_r * arm_left + cos_l * arm_right;
        if determinant.value().abs() < 1e-12 {
            return None;
        }
        normals[0][0] = arm_left * axle_load / determinant;
        normals[1][0] = arm_right * axle_load / determinant;
        Some(-(roll_slope * y_dot))
    }

    /// Creep forces (Tx, Ty, Mz) of one patch with normal force `normal` on
    /// wheel `s` (sign −1 right, +1 left for the a ψ̇ and a/R terms of eqs.
    /// 3.14–3.16; the spin gets the frame's yaw rate too, which eq. 3.16
    /// omits). `None` where the creep law fails.
    fn patch_creep<S: Scalar>(
        &self,
        motion: &WheelMotion<S>,
        s: usize,
        patch: &Patch<S>,
        normal: S,
        sign: f64,
    ) -> Option<CreepForces<S>> {
        let zero = S::constant(0.0);
        let WheelMotion {
            speed,
            omega,
            psi,
            yaw_rate,
            curvature,
            phi_dot,
            friction,
            creep_factors,
            ..
        } = *motion;
        let (sin, cos) = patch.contact_angle.sin_cos();
        let r = patch.rolling_radius;
        let a = patch.lateral_distance;
        let creepages = Creepages {
            longitudinal: (r * omega + a * yaw_rate * sign) / speed + 1.0,
            lateral: -(psi * (a * (sign * curvature) + 1.0)) / cos
                + (motion.y_dot_side[s] - r * phi_dot) / (cos * speed),
            spin: (-(omega * sin * sign) + yaw_rate * cos) / speed,
        };
        if normal.value() <= 0.0 {
            return Some(CreepForces {
                longitudinal: zero,
                lateral: zero,
                spin_moment: zero,
            });
        }
        let scale = normal.cbrt();
        // Kalker's coefficients are tabulated for 0.1 <= a/b <= 10; a
        // flange contact can be more elongated. Keep c = √(ab) and clamp
        // the ratio (the nearest tabulated shape).
        let (a, b) = (patch.unit.a * scale, patch.unit.b * scale);
        let c = (a * b).sqrt();
        let ratio = (a / b).clamp(0.1, 10.0).sqrt();
        let contact = CreepContact {
            a: c * ratio,
            b: c / ratio,
            normal_force: normal,
            friction,
            coefficient_factors: creep_factors,
        };
        let saturate = match self.law {
            CreepLaw::Linear => false,
            CreepLaw::ShenHedrickElkins => true,
            CreepLaw::Fastsim { .. } => return self.fastsim_values(&contact, &creepages),
            // Refused when the problem loads.
            CreepLaw::Polach => return None,
        };
        closed_form_creep_forces(saturate, &contact, &creepages, &self.material).ok()
    }

    /// FASTSIM on values only: [`TableContact::differentiable`] is false for
    /// FASTSIM, so the Jacobian differences this contact instead of reading
    /// derivatives from here.
    fn fastsim_values<S: Scalar>(
        &self,
        contact: &CreepContact<S>,
        creepages: &Creepages<S>,
    ) -> Option<CreepForces<S>> {
        let f = creep_forces(
            self.law,
            &CreepContact {
                a: contact.a.value(),
                b: contact.b.value(),
                normal_force: contact.normal_force.value(),
                friction: contact.friction,
                coefficient_factors: contact.coefficient_factors,
            },
            &Creepages {
                longitudinal: creepages.longitudinal.value(),
                lateral: creepages.lateral.value(),
                spin: creepages.spin.value(),
            },
            &self.material,
        )
        .ok()?;
        Some(CreepForces {
            longitudinal: S::constant(f.longitudinal),
            lateral: S::constant(f.lateral),
            spin_moment: S::constant(f.spin_moment),
        })
    }
}
