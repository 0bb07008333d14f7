//! Contact from real wheel and rail profiles: the geometry table of
//! [`crate::rail::geometry`] (rigid contact search, thesis §3.1), looked up
//! at the wheelset's lateral displacement, with Hertz ellipses (§3.2.1)
//! scaled from unit load, creepages with spin (eqs. 3.14–3.16), creep
//! forces by Kalker's linear theory or Shen–Hedrick–Elkins (eqs. 3.17–3.21)
//! and the projection of eq. 3.22.
//!
//! Normal forces are quasi-static: the wheelset's vertical position and
//! roll follow the table (they are not degrees of freedom here), and the two
//! normal forces balance the axle load and the roll moment about the
//! wheelset centre at the contact angles of the moment. The lateral
//! components of the normal forces give the gravitational stiffness and the
//! flange force; the elastic penetration of eq. 3.13 with z and φ as
//! degrees of freedom is not implemented yet.

use super::{Dof, Motion};
use crate::rail::creep::{creep_forces, CreepContact, CreepLaw, Creepages};
use crate::rail::hertz::{hertz_contact, Material};
use crate::rail::table::{ContactTable, Side, SideGeometry};

/// The prepared contact of a wheelset on its track.
#[derive(Clone, Debug)]
pub(crate) struct TableContact {
    pub table: ContactTable,
    /// Table rows' y [m] and the right wheel's Hertz semi-axes at 1 N [m]
    /// (the left wheel's at −y).
    pub unit_y: Vec<f64>,
    pub unit_axes: Vec<(f64, f64)>,
    /// Nominal rolling radius r0 (y = 0, right) [m].
    pub nominal_radius: f64,
    pub law: CreepLaw,
    pub material: Material,
    /// Quantity ids: static load per wheel [N], μ.
    pub wheel_load: usize,
    pub friction: usize,
}

/// Hertz semi-axes at 1 N for one side's geometry (half curvature sums:
/// longitudinal from the rolling circle in the contact plane, lateral from
/// the two profiles). `None` when the profiles conform (lateral sum ≤ 0).
pub(crate) fn unit_axes(side: &SideGeometry, material: &Material) -> Option<(f64, f64)> {
    let longitudinal = 0.5 * side.contact_angle.cos() / side.rolling_radius;
    let lateral = 0.5 * (side.wheel_curvature + side.rail_curvature);
    if lateral <= 0.0 {
        return None;
    }
    hertz_contact(longitudinal, lateral, 1.0, material).map(|h| (h.a, h.b))
}

impl TableContact {
    fn axes_at(&self, y: f64) -> (f64, f64) {
        let ys = &self.unit_y;
        let n = ys.len();
        let k = match ys.binary_search_by(|v| v.total_cmp(&y)) {
            Ok(k) => k.min(n - 2),
            Err(k) => k.clamp(1, n - 1) - 1,
        };
        let t = ((y - ys[k]) / (ys[k + 1] - ys[k])).clamp(0.0, 1.0);
        let (a0, b0) = self.unit_axes[k];
        let (a1, b1) = self.unit_axes[k + 1];
        (a0 + t * (a1 - a0), b0 + t * (b1 - b0))
    }

    /// d(roll)/dy of the table at `y` (central difference inside the table).
    fn roll_slope(&self, y: f64) -> f64 {
        let h = 1e-6;
        let (low, high) = self.table.range();
        let (ya, yb) = ((y - h).max(low), (y + h).min(high));
        match (
            self.table.side(Side::Right, yb),
            self.table.side(Side::Right, ya),
        ) {
            (Ok(p), Ok(m)) if yb > ya => (p.roll - m.roll) / (yb - ya),
            _ => 0.0,
        }
    }

    /// Add the contact forces on wheelset `b`; false when the wheelset left
    /// the table or the contact cannot be evaluated (the caller then
    /// returns a non-finite rate, which stops an integration with the state
    /// and time named).
    pub fn add_forces(&self, values: &[f64], speed: f64, b: usize, motion: &mut Motion) -> bool {
        let q = motion.position[b];
        let v = motion.velocity[b];
        let (y, psi) = (q[Dof::Lateral.slot()], q[Dof::Yaw.slot()]);
        let (y_dot, psi_dot, spin) = (
            v[Dof::Lateral.slot()],
            v[Dof::Yaw.slot()],
            v[Dof::Spin.slot()],
        );
        // One wheel and one rail profile, mirrored: the left wheel at y sees
        // what the right one sees at −y, which keeps the model exactly
        // symmetric (the two sides' contact searches agree only to their
        // tolerance).
        let (Ok(right), Ok(left)) = (
            self.table.side(Side::Right, y),
            self.table.side(Side::Right, -y),
        ) else {
            return false;
        };
        // Roll rate from the table's roll (positive lifting the right wheel,
        // i.e. thesis φ = −roll); its slope is even in y, taken as the mean
        // of the slopes at ±y so the mirror symmetry is exact.
        let roll_slope = 0.5 * (self.roll_slope(y) + self.roll_slope(-y));
        let phi_dot = -roll_slope * y_dot;
        let r0 = self.nominal_radius;
        let omega = -speed / r0 + spin;
        // Normal forces: vertical balance and zero roll moment.
        let axle_load = 2.0 * values[self.wheel_load];
        let (dr, dl) = (right.contact_angle, left.contact_angle);
        let arm_right = right.lateral_distance * dr.cos() - right.rolling_radius * dr.sin();
        let arm_left = left.lateral_distance * dl.cos() - left.rolling_radius * dl.sin();
        // N_r cos δr + N_l cos δl = W, N_r arm_r = N_l arm_l.
        let determinant = dr.cos() * arm_left + dl.cos() * arm_right;
        if determinant.abs() < 1e-12 {
            return false;
        }
        let normal_right = axle_load * arm_left / determinant;
        let normal_left = axle_load * arm_right / determinant;
        let mu = values[self.friction];
        let wheel =
            |s: usize, geometry: &SideGeometry, normal: f64, sign: f64| -> Option<[f64; 3]> {
                let delta = geometry.contact_angle;
                let a = geometry.lateral_distance;
                let r = geometry.rolling_radius;
                // Eqs. 3.14–3.16, straight rigid track (sign −1 right, +1 left
                // for the a ψ̇ terms).
                let creepages = Creepages {
                    longitudinal: 1.0 + (r * omega + sign * a * psi_dot) / speed,
                    lateral: -psi / delta.cos() + (y_dot - r * phi_dot) / (speed * delta.cos()),
                    spin: (-sign * omega * delta.sin() + psi_dot * delta.cos()) / speed,
                };
                let scale = normal.max(0.0).cbrt();
                let (a1, b1) = self.axes_at(if s == 0 { y } else { -y });
                if normal <= 0.0 {
                    return Some([0.0, 0.0, 0.0]);
                }
                // Kalker's coefficients are tabulated for 0.1 <= a/b <= 10;
                // a flange contact can be more elongated. Keep c = √(ab) and
                // clamp the ratio (the nearest tabulated shape).
                let (a, b) = (a1 * scale, b1 * scale);
                let c = (a * b).sqrt();
                let ratio = (a / b).clamp(0.1, 10.0).sqrt();
                let contact = CreepContact {
                    a: c * ratio,
                    b: c / ratio,
                    normal_force: normal,
                    friction: mu,
                };
                let forces = creep_forces(self.law, &contact, &creepages, &self.material).ok()?;
                Some([forces.longitudinal, forces.lateral, forces.spin_moment])
            };
        let (Some(tr), Some(tl)) = (
            wheel(0, &right, normal_right, -1.0),
            wheel(1, &left, normal_left, 1.0),
        ) else {
            return false;
        };
        let force = &mut motion.force[b];
        // Eq. 3.22, lateral components.
        force[Dof::Lateral.slot()] +=
            tr[1] * dr.cos() - normal_right * dr.sin() + tl[1] * dl.cos() + normal_left * dl.sin();
        // Yaw: contacts at y = +a_r and −a_l; the spin moments about the
        // contact normals, projected on z.
        force[Dof::Yaw.slot()] += -right.lateral_distance * tr[0]
            + left.lateral_distance * tl[0]
            + tr[2] * dr.cos()
            + tl[2] * dl.cos();
        force[Dof::Spin.slot()] += right.rolling_radius * tr[0] + left.rolling_radius * tl[0];
        true
    }
}
