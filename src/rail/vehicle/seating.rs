//! Seating a displaced wheelset on the rails for a start
//! ([`crate::system::System::complete_start`]): with the elastic normal
//! contact a wheelset's z and φ are measured from its static position at
//! y = 0, so a start that sets only y (towards the flange, where the
//! rigid contact position rises by millimetres) would begin with the
//! wheels pressed deep into the rails or lifted off them.

use super::{Contact, Dof, RailwayVehicle};

/// Newton iterations of the seating before it settles for what it has.
const ITERATIONS: usize = 30;
/// Difference steps of the seating's 2 × 2 Jacobian [m, rad].
const STEP: f64 = 1e-9;
/// The longest Newton step [m, rad].
const MAX_STEP: [f64; 2] = [2e-5, 5e-5];
/// How far from the rigid contact position the balance may lie [m, rad]:
/// the static sink and the load shift between the wheels are tenths of a
/// millimetre; beyond, it has found another balance (a wheel lifted).
const REACH: [f64; 2] = [5e-4, 2e-3];

impl RailwayVehicle {
    /// Each wheelset whose lateral displacement is `given` (and neither its
    /// z nor its φ) is put on the rails: first at the table's rigid contact
    /// position at that y with the static sink, then z and φ by Newton to
    /// where the wheelset's own vertical and roll accelerations vanish
    /// (its normal forces carry its load and balance its roll moment, the
    /// rest of the vehicle as given). One note per seated wheelset.
    pub(super) fn seat_wheelsets(&self, p: &[f64], x: &mut [f64], given: &[bool]) -> Vec<String> {
        let Contact::Table(table) = &self.contact else {
            return Vec::new();
        };
        if table.normal.is_none() {
            return Vec::new();
        }
        let values = self.values_at(p);
        let mut notes = Vec::new();
        for b in 0..self.bodies.len() {
            let body = &self.bodies[b];
            let slots = [Dof::Lateral, Dof::Vertical, Dof::Roll].map(|d| body.states[d.slot()]);
            let [Some(y), Some(z), Some(phi)] = slots else {
                continue;
            };
            if !body.is_wheelset || !given[y] || given[z] || given[phi] || x[y] == 0.0 {
                continue;
            }
            // The table coordinate: against the rails' nominal position, or
            // the moving track body's as given.
            let rail = self.rails[b]
                .and_then(|r| self.bodies[r].states[Dof::Lateral.slot()])
                .map_or(0.0, |i| x[i]);
            let Some((z0, phi0)) = table.rigid_seat(x[y] - rail) else {
                continue;
            };
            x[z] = z0;
            x[phi] = phi0;
            let balanced = self.balance(&values, x, [z, phi]);
            notes.push(format!(
                "{}: seated on the rails at y = {:.3} mm: z = {:.4} mm, phi = {:.4} mrad{} \
                 (give {0}.z or {0}.phi to choose them)",
                body.name,
                1e3 * x[y],
                1e3 * x[z],
                1e3 * x[phi],
                if balanced {
                    ", its load and roll moment balanced"
                } else {
                    // On the flange the contact forces push the wheelset
                    // back laterally, so no balance exists next to it.
                    ", at the rigid contact position with the static sink (no balance of its load next to it)"
                },
            ));
        }
        notes
    }

    /// Newton on the states `[z, φ]` for zero rates of their velocities;
    /// true when it converged near where it started (else `x` is put back
    /// there).
    fn balance(&self, values: &[f64], x: &mut [f64], states: [usize; 2]) -> bool {
        let seat = states.map(|i| x[i]);
        let n = x.len();
        let mut rates = vec![0.0; n];
        let residual = |x: &[f64], rates: &mut Vec<f64>| -> Option<[f64; 2]> {
            self.rhs_with(0.0, x, values, rates);
            let r = states.map(|i| rates[i + 1]);
            r.iter().all(|v| v.is_finite()).then_some(r)
        };
        let norm = |r: &[f64; 2]| r[0].hypot(r[1]);
        let Some(mut r) = residual(x, &mut rates) else {
            return false;
        };
        'newton: for _ in 0..ITERATIONS {
            // A wheelset on 1e9 N/m accelerates by about 1 m/s² per
            // micrometre: 1e-7 m/s² is a picometre, near rounding.
            if norm(&r) < 1e-7 {
                break;
            }
            let mut jacobian = [[0.0; 2]; 2];
            for (k, &i) in states.iter().enumerate() {
                let keep = x[i];
                x[i] = keep + STEP;
                let plus = residual(x, &mut rates);
                x[i] = keep - STEP;
                let minus = residual(x, &mut rates);
                x[i] = keep;
                let (Some(plus), Some(minus)) = (plus, minus) else {
                    break 'newton;
                };
                for row in 0..2 {
                    jacobian[row][k] = (plus[row] - minus[row]) / (2.0 * STEP);
                }
            }
            let det = jacobian[0][0] * jacobian[1][1] - jacobian[0][1] * jacobian[1][0];
            if !(det.abs() > 0.0 && det.is_finite()) {
                break;
            }
            let mut step = [
                (jacobian[1][1] * r[0] - jacobian[0][1] * r[1]) / det,
                (jacobian[0][0] * r[1] - jacobian[1][0] * r[0]) / det,
            ];
            // A trust region: the balance sought is the one next to the
            // rigid contact position, not a far one with a wheel lifted.
            let longest = (step[0].abs() / MAX_STEP[0]).max(step[1].abs() / MAX_STEP[1]);
            if longest > 1.0 {
                step = step.map(|s| s / longest);
            }
            // Halve the step until the residual falls (a wheel lifting off
            // changes the slope).
            let start = states.map(|i| x[i]);
            let mut scale = 1.0;
            loop {
                for k in 0..2 {
                    x[states[k]] = start[k] - scale * step[k];
                }
                match residual(x, &mut rates) {
                    Some(trial) if norm(&trial) < norm(&r) => {
                        r = trial;
                        break;
                    }
                    _ if scale > 1e-6 => scale *= 0.5,
                    _ => break 'newton,
                }
            }
        }
        let near = (0..2).all(|k| (x[states[k]] - seat[k]).abs() <= REACH[k]);
        if norm(&r) < 1e-5 && near {
            return true;
        }
        for k in 0..2 {
            x[states[k]] = seat[k];
        }
        false
    }
}
