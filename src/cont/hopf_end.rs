//! The Hopf point of the equilibria next to a small periodic orbit: how a
//! periodic branch that shrinks onto an equilibrium confirms its end.
//!
//! Shooting fixes the orbit's phase by the plane through the last orbit's
//! start, normal to its velocity there. For a nearly harmonic orbit that is
//! not circular in the state variables (positions and velocities of very
//! different size) the plane misses the orbit's centre by a fraction of the
//! orbit's size, so an orbit smaller than that offset does not meet it: as the
//! branch shrinks, its start flips to the far side of the orbit before the
//! size reaches zero (measured on the KERF half car at HB2: the orbit size
//! stops at a quarter of the last accepted one). The flip is then confirmed
//! from the equilibria: a Hopf point within the step, at the orbit's
//! frequency.

use super::driver::{solve_at_fixed_parameter, ContinuationParams};
use super::equilibrium::EquilibriumProblem;
use crate::linalg::eigenvalues;
use crate::system::{equilibrium_jacobian, System};
use faer::Mat;

/// Relative distance of the critical eigenvalue's frequency from the
/// orbit's that still counts as the same oscillation (the frequency of a
/// small orbit differs from the linear one by O(amplitude²)).
const FREQUENCY_MATCH: f64 = 0.05;

/// Secant iterations on the critical real part before giving up.
const MAX_SECANT_STEPS: usize = 30;

/// A Hopf point of the equilibria.
#[derive(Clone, Debug, PartialEq)]
pub struct NearbyHopf {
    /// The parameter value at the Hopf point.
    pub parameter: f64,
    /// The equilibrium there [state units].
    pub state: Vec<f64>,
    /// The critical eigenvalue's imaginary part ω [rad/s].
    pub omega: f64,
}

/// The Hopf point of `system`'s equilibria next to the state `x` at
/// parameter `p` (parameter `index` of `parameters`) for the oscillation of
/// angular frequency `omega` [rad/s]: Newton for the equilibrium from `x`,
/// then the secant method on the real part of the eigenvalue nearest `iω`,
/// first step `step` in the parameter, the equilibrium followed by Newton.
/// `None` when an equilibrium is not found, no eigenvalue has a frequency
/// within 5 % of `omega`, or the secant does not converge.
pub fn hopf_point_near<S: System + ?Sized>(
    system: &S,
    parameters: &[f64],
    index: usize,
    x: &[f64],
    p: f64,
    omega: f64,
    step: f64,
) -> Option<NearbyHopf> {
    let n = system.dimension();
    let mut problem = EquilibriumProblem::new(system, parameters.to_vec(), index);
    let settings = ContinuationParams::default();
    let mut equilibrium = |guess: &[f64], at: f64| -> Option<Vec<f64>> {
        let mut y = guess.to_vec();
        y.push(at);
        let (solved, _) = solve_at_fixed_parameter(&mut problem, &y, &settings).ok()?;
        Some(solved[..n].to_vec())
    };
    let critical = |state: &[f64], at: f64| -> Option<(f64, f64)> {
        let mut values = parameters.to_vec();
        values[index] = at;
        let mut jacobian = Mat::zeros(n, n);
        equilibrium_jacobian(system, 0.0, state, &values, jacobian.as_mut());
        eigenvalues(&jacobian)?
            .into_iter()
            .filter(|z| z[1] > 0.0)
            .min_by(|a, b| {
                (a[1] - omega)
                    .hypot(a[0])
                    .total_cmp(&(b[1] - omega).hypot(b[0]))
            })
            .filter(|z| (z[1] - omega).abs() <= FREQUENCY_MATCH * omega)
            .map(|z| (z[0], z[1]))
    };
    let state = equilibrium(x, p)?;
    let (mut real_a, _) = critical(&state, p)?;
    let mut p_a = p;
    let first = if step != 0.0 {
        step
    } else {
        1e-6 * (1.0 + p.abs())
    };
    let mut p_b = p + first;
    let mut state_b = equilibrium(&state, p_b)?;
    let (mut real_b, _) = critical(&state_b, p_b)?;
    for _ in 0..MAX_SECANT_STEPS {
        if real_b == real_a {
            return None;
        }
        let next = p_b - real_b * (p_b - p_a) / (real_b - real_a);
        if !next.is_finite() {
            return None;
        }
        let state_next = equilibrium(&state_b, next)?;
        let (real_next, omega_next) = critical(&state_next, next)?;
        let converged = (next - p_b).abs() <= 1e-12 * (1.0 + next.abs()) || real_next == 0.0;
        (p_a, real_a) = (p_b, real_b);
        (p_b, real_b, state_b) = (next, real_next, state_next);
        if converged {
            return Some(NearbyHopf {
                parameter: p_b,
                state: state_b,
                omega: omega_next,
            });
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Hopf normal form `ż = (μ + iω) z − z|z|²` (ω = 2) shifted to
    /// the equilibrium (1, −1) and with the second state scaled by 30, so
    /// its orbits are ellipses: the Hopf point is at μ = 0.
    struct ShiftedHopf {
        names: Vec<String>,
    }

    impl System for ShiftedHopf {
        fn dimension(&self) -> usize {
            2
        }
        fn state_names(&self) -> &[String] {
            &self.names
        }
        fn parameter_names(&self) -> &[String] {
            &self.names[..1]
        }
        fn default_parameters(&self) -> Vec<f64> {
            vec![0.0]
        }
        fn rhs(&self, _t: f64, x: &[f64], p: &[f64], out: &mut [f64]) {
            let (u, v) = (x[0] - 1.0, (x[1] + 1.0) / 30.0);
            let r2 = u * u + v * v;
            out[0] = p[0] * u - 2.0 * v - u * r2;
            out[1] = 30.0 * (2.0 * u + p[0] * v - v * r2);
        }
    }

    fn system() -> ShiftedHopf {
        ShiftedHopf {
            names: vec!["u".into(), "v".into()],
        }
    }

    #[test]
    fn finds_the_hopf_point_from_an_orbit_state_away_from_it() {
        // From a point 0.1 off the equilibrium at μ = 0.03: the Hopf point
        // μ = 0 (the real part is μ itself; the equilibrium is found to
        // Newton's 1e-9 and the eigenvalues of entries up to 60 carry
        // rounding: 1e-10 allowed, 9e-12 measured), the equilibrium
        // (1, −1), ω = 2.
        let found = hopf_point_near(&system(), &[0.03], 0, &[1.1, -1.0], 0.03, 2.05, -0.01)
            .expect("a Hopf point");
        assert!(found.parameter.abs() < 1e-10, "{found:?}");
        assert!((found.state[0] - 1.0).abs() < 1e-10 && (found.state[1] + 1.0).abs() < 1e-9);
        assert!((found.omega - 2.0).abs() < 1e-10, "{found:?}");
    }

    #[test]
    fn another_frequency_is_not_this_orbits_hopf_point() {
        let found = hopf_point_near(&system(), &[0.03], 0, &[1.1, -1.0], 0.03, 3.0, -0.01);
        assert_eq!(found, None);
    }
}
