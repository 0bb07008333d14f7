//! Conical wheels on knife-edge rails: rolling radii `r0 ± λ y`, contact
//! points at `±a0`, Kalker's linear creep (eq. 3.17 without spin), the
//! creepages of eqs. 3.14–3.15 linearised for small contact angles,
//! optional saturation by the cubic of eq. 3.20 and a dead-band flange
//! spring — the lateral model of the Cooperrider bogie and of most
//! textbook wheelsets.

use super::{Dof, RailPosition, WheelsetForces, SLOTS};
use crate::dual::Scalar;
use crate::rail::creep::saturation_factor;

/// Quantity ids of the conical contact.
#[derive(Clone, Debug)]
pub(crate) struct ConicalContact {
    pub conicity: usize,
    pub rolling_radius: usize,
    pub half_gauge: usize,
    pub f11: usize,
    pub f22: usize,
    /// (μ, N) ids.
    pub saturation: Option<(usize, usize)>,
    /// (δ, k, w) ids.
    pub flange: Option<(usize, usize, usize)>,
}

/// The dead-band flange spring `−k (y ∓ δ)` beyond the clearance `±δ`,
/// with its corners rounded over a width `w` (`k w ln(1 + e^((|y|−δ)/w))`
/// on each side; `w = 0` gives the sharp dead band). The rounding keeps the
/// shooting map differentiable where an orbit grazes the flange; with
/// `w = 0.1 mm` the force differs from the sharp one by at most
/// `k w ln 2 ≈ 1 kN` at the corner and by less than 1e-9 N a millimetre
/// away.
pub(crate) fn flange_force<S: Scalar>(y: S, clearance: f64, stiffness: f64, smoothing: f64) -> S {
    let side = |u: S| {
        if smoothing > 0.0 {
            let s = u / smoothing;
            // softplus without overflow
            if s.value() > 30.0 {
                s * smoothing
            } else {
                s.exp().ln_1p() * smoothing
            }
        } else if u.value() > 0.0 {
            u
        } else {
            S::constant(0.0)
        }
    };
    -((side(y - clearance) - side(-y - clearance)) * stiffness)
}

impl ConicalContact {
    /// The contact forces on a wheelset with coordinates `q` and velocities
    /// `v` over rails at `rails`, and their reaction on its track body
    /// (moving track). The rails' mean lateral position and velocity
    /// (track body and irregularities) enter the creepage and the flange
    /// clearance (eqs. 3.6 and 3.15); the conical model has one contact
    /// coordinate, so a gauge variation is averaged.
    pub(crate) fn forces<S: Scalar>(
        &self,
        values: &[f64],
        wheel_load: Option<usize>,
        speed: f64,
        q: &[S; SLOTS],
        v: &[S; SLOTS],
        rails: &RailPosition<S>,
    ) -> WheelsetForces<S> {
        let (lambda, r0, a0) = (
            values[self.conicity],
            values[self.rolling_radius],
            values[self.half_gauge],
        );
        let (f11, f22) = (values[self.f11], values[self.f22]);
        let rail_y = (rails.lateral[0] + rails.lateral[1]) * 0.5;
        let rail_y_dot = (rails.lateral_velocity[0] + rails.lateral_velocity[1]) * 0.5;
        let (y, psi) = (q[Dof::Lateral.slot()] - rail_y, q[Dof::Yaw.slot()]);
        let (y_dot, psi_dot) = (v[Dof::Lateral.slot()] - rail_y_dot, v[Dof::Yaw.slot()]);
        let spin = v[Dof::Spin.slot()];
        let (r_right, r_left) = (y * lambda + r0, -(y * lambda) + r0);
        // In a curve the wheelset's yaw rate is ψ̇ + V/R (its track frame
        // turns), and the outer wheel runs the longer way: the a/R terms.
        let curvature = rails.curvature;
        let yaw_rate = psi_dot + speed * curvature;
        // Eq. 3.14 with Ω = −V/r0 + ϑ (eq. 2.1).
        let xi_x_right = -(r_right / r0) + 1.0 + (r_right * spin - yaw_rate * a0) / speed;
        let xi_x_left = -(r_left / r0) + 1.0 + (r_left * spin + yaw_rate * a0) / speed;
        // Eq. 3.15 for small contact angles.
        let xi_y_right = -(psi * (1.0 - a0 * curvature)) + y_dot / speed;
        let xi_y_left = -(psi * (1.0 + a0 * curvature)) + y_dot / speed;
        let wheel = |xi_x: S, xi_y: S| -> (S, S) {
            let (tx, ty) = (-(xi_x * f11), -(xi_y * f22));
            match self.saturation {
                Some((mu, load)) => {
                    let limit = S::constant(values[mu] * values[wheel_load.unwrap_or(load)]);
                    let factor = saturation_factor(tx.hypot(ty), limit);
                    (tx * factor, ty * factor)
                }
                None => (tx, ty),
            }
        };
        let (tx_right, ty_right) = wheel(xi_x_right, xi_y_right);
        let (tx_left, ty_left) = wheel(xi_x_left, xi_y_left);
        let mut lateral = ty_right + ty_left;
        if let Some((clearance, stiffness, smoothing)) = self.flange {
            lateral += flange_force(y, values[clearance], values[stiffness], values[smoothing]);
        }
        let zero = S::constant(0.0);
        let mut wheelset = [zero; SLOTS];
        wheelset[Dof::Lateral.slot()] = lateral;
        // Right contact at y = +a0, left at −a0: M_z = x F_y − y F_x.
        wheelset[Dof::Yaw.slot()] = (tx_left - tx_right) * a0;
        // Contact points r below the axle: M_y = z F_x.
        wheelset[Dof::Spin.slot()] = r_right * tx_right + r_left * tx_left;
        WheelsetForces {
            wheelset,
            track: [-lateral, zero],
            // Not resolved per wheel (the flange force is the wheelset's).
            rail_lateral: None,
            rail_vertical: None,
        }
    }
}
