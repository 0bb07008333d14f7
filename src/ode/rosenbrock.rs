//! The stiff method: RODAS, the L-stable, stiffly accurate Rosenbrock method
//! of order 4 with an embedded order-3 solution (E. Hairer, G. Wanner,
//! *Solving Ordinary Differential Equations II*, 2nd ed., Springer 1996,
//! §IV.7, table 7.3 "RODAS", in the transformed form of eq. 7.25 that needs
//! no matrix products).
//!
//! One step solves six linear systems with the same matrix
//! `W = I/(hγ) − J(t, x)`, `J` the exact Jacobian of the model at the step's
//! start (one evaluation per accepted step; a rejected step reuses it):
//!
//! `W U_i = f(t + α_i h, x + Σ_{j<i} a_ij U_j) + Σ_{j<i} (c_ij / h) U_j + γ_i h ∂f/∂t`,
//! `x_new = x + Σ m_i U_i`, error estimate `U_6` (the method is stiffly
//! accurate: `x_new` is the sixth stage's state plus `U_6`).
//!
//! L-stability is what makes the method step across the contact modes of a
//! railway vehicle (eigenvalues to 1e4 1/s on an elastic contact, far more
//! on a beam track) with steps set by the motion itself.
#![allow(clippy::excessive_precision)]

use super::OdeFunction;
use crate::linalg::LuWorkspace;
use faer::Mat;

/// Number of stages.
pub const STAGES: usize = 6;

/// The diagonal coefficient γ of RODAS.
pub const GAMMA: f64 = 0.25;

/// Nodes `α_i`: stage `i` is evaluated at `t + α_i h`.
pub const ALPHA: [f64; STAGES] = [0.0, 0.386, 0.21, 0.63, 1.0, 1.0];

/// `γ_i = Σ_j γ_ij`: the weight of `h ∂f/∂t` in stage `i`.
pub const GAMMA_SUM: [f64; STAGES] = [0.25, -0.1043, 0.1035, -0.0362, 0.0, 0.0];

/// The stage states' coefficients `a_ij` (transformed form, strictly lower).
pub const A: [[f64; STAGES]; STAGES] = [
    [0.0; STAGES],
    [1.544, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.9466785280815826, 0.2557011698983284, 0.0, 0.0, 0.0, 0.0],
    [
        3.314825187068521,
        2.896124015972201,
        0.9986419139977817,
        0.0,
        0.0,
        0.0,
    ],
    // Stages 5 and 6 sit on partial sums of the solution (the method is
    // stiffly accurate).
    [M[0], M[1], M[2], M[3], 0.0, 0.0],
    [M[0], M[1], M[2], M[3], M[4], 0.0],
];

/// The coupling coefficients `c_ij` of earlier stages in stage `i`
/// (transformed form, strictly lower).
pub const C: [[f64; STAGES]; STAGES] = [
    [0.0; STAGES],
    [-5.6688, 0.0, 0.0, 0.0, 0.0, 0.0],
    [-2.430093356833875, -0.2063599157091915, 0.0, 0.0, 0.0, 0.0],
    [
        -0.1073529058151375,
        -9.594562251023355,
        -20.47028614809616,
        0.0,
        0.0,
        0.0,
    ],
    [
        7.496443313967647,
        -10.24680431464352,
        -33.99990352819905,
        11.7089089320616,
        0.0,
        0.0,
    ],
    [
        8.083246795921522,
        -7.981132988064893,
        -31.52159432874371,
        16.31930543123136,
        -6.058818238834054,
        0.0,
    ],
];

/// Weights `m_i` of the solution.
pub const M: [f64; STAGES] = [
    1.221224509226641,
    6.019134481288629,
    12.53708332932087,
    -0.687886036105895,
    1.0,
    1.0,
];

/// The Jacobian of one step's start and the factored step matrix, kept
/// across the rejected attempts of that step.
pub struct RosenbrockWork {
    jacobian: Mat<f64>,
    step_matrix: Mat<f64>,
    lu: LuWorkspace,
    /// `∂f/∂t` at the step's start (zero for autonomous functions).
    time_derivative: Vec<f64>,
    rates: Vec<f64>,
    column: Mat<f64>,
    /// True while `jacobian` belongs to the current step's start.
    current: bool,
    /// Jacobian evaluations so far.
    pub jacobian_evaluations: usize,
    /// Right-hand-side evaluations spent on `∂f/∂t` and on difference
    /// Jacobians.
    pub extra_rhs_evaluations: usize,
}

impl RosenbrockWork {
    /// Work space for dimension `n`.
    pub fn new(n: usize) -> Self {
        Self {
            jacobian: Mat::zeros(n, n),
            step_matrix: Mat::zeros(n, n),
            lu: LuWorkspace::new(n),
            time_derivative: vec![0.0; n],
            rates: vec![0.0; n],
            column: Mat::zeros(n, 1),
            current: false,
            jacobian_evaluations: 0,
            extra_rhs_evaluations: 0,
        }
    }

    /// The step moved on: the next attempt needs a new Jacobian.
    pub fn step_accepted(&mut self) {
        self.current = false;
    }

    /// One attempt from `(t, x)` with signed step `h`; `rate` is `f(t, x)`.
    /// Fills `stages` with `U_1..U_6` and `x_new` with the solution.
    /// Returns false when a linear solve came out non-finite (the caller
    /// rejects the step).
    #[allow(clippy::too_many_arguments)]
    pub fn attempt<F: OdeFunction + ?Sized>(
        &mut self,
        f: &F,
        t: f64,
        x: &[f64],
        rate: &[f64],
        h: f64,
        stages: &mut [Vec<f64>],
        x_stage: &mut [f64],
        x_new: &mut [f64],
    ) -> bool {
        let n = x.len();
        if !self.current {
            f.jacobian(t, x, self.jacobian.as_mut());
            self.jacobian_evaluations += 1;
            self.extra_rhs_evaluations += f.jacobian_cost();
            if f.is_autonomous() {
                self.time_derivative.fill(0.0);
            } else {
                // Forward difference in time at the step's start.
                let delta = (f64::EPSILON * t.abs().max(1e-5)).sqrt();
                f.eval(t + delta, x, &mut self.rates);
                self.extra_rhs_evaluations += 1;
                for i in 0..n {
                    self.time_derivative[i] = (self.rates[i] - rate[i]) / delta;
                }
            }
            self.current = true;
        }
        let diagonal = 1.0 / (h * GAMMA);
        for j in 0..n {
            for i in 0..n {
                self.step_matrix[(i, j)] = -self.jacobian[(i, j)];
            }
            self.step_matrix[(j, j)] += diagonal;
        }
        self.lu.factor(self.step_matrix.as_ref());
        for s in 0..STAGES {
            if s == 0 {
                self.rates.copy_from_slice(rate);
            } else {
                x_stage.copy_from_slice(x);
                for (j, u) in stages.iter().enumerate().take(s) {
                    let a = A[s][j];
                    if a != 0.0 {
                        for i in 0..n {
                            x_stage[i] += a * u[i];
                        }
                    }
                }
                f.eval(t + ALPHA[s] * h, x_stage, &mut self.rates);
            }
            for i in 0..n {
                let mut value = self.rates[i] + GAMMA_SUM[s] * h * self.time_derivative[i];
                for (j, u) in stages.iter().enumerate().take(s) {
                    value += C[s][j] / h * u[i];
                }
                self.column[(i, 0)] = value;
            }
            if !self.lu.solve_in_place(self.column.as_mut()) {
                return false;
            }
            for i in 0..n {
                stages[s][i] = self.column[(i, 0)];
            }
        }
        x_new.copy_from_slice(x);
        for (s, u) in stages.iter().enumerate().take(STAGES) {
            for i in 0..n {
                x_new[i] += M[s] * u[i];
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::MatMut;

    /// x' = λ x with its exact Jacobian.
    struct Linear(f64);

    impl OdeFunction for Linear {
        fn dimension(&self) -> usize {
            1
        }
        fn eval(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
            dx[0] = self.0 * x[0];
        }
        fn jacobian(&self, _t: f64, _x: &[f64], mut jac: MatMut<'_, f64>) {
            jac[(0, 0)] = self.0;
        }
        fn is_autonomous(&self) -> bool {
            true
        }
    }

    /// The stability function R(z) of one step, x_new for x = 1, h = 1.
    fn stability_function(z: f64) -> f64 {
        let mut work = RosenbrockWork::new(1);
        let mut stages = vec![vec![0.0]; STAGES];
        let (mut x_stage, mut x_new) = ([0.0], [0.0]);
        assert!(work.attempt(
            &Linear(z),
            0.0,
            &[1.0],
            &[z],
            1.0,
            &mut stages,
            &mut x_stage,
            &mut x_new
        ));
        x_new[0]
    }

    /// The coefficients as typed against what they must give: order 4
    /// (R(z) − e^z = O(z^5): 7e-14 measured at z = 0.01, and dividing by
    /// 2^5 when z halves, 32.4 measured, within 25–39 for the next term),
    /// and L-stability (R(z) → 0 like 1/z: 9e-8 measured at z = −1e8, where a
    /// mistyped digit leaves a constant).
    #[test]
    fn the_stability_function_has_order_four_and_vanishes_at_infinity() {
        let error = |z: f64| stability_function(z) - z.exp();
        let ratio = error(0.02) / error(0.01);
        assert!((25.0..39.0).contains(&ratio), "ratio {ratio}");
        assert!(error(0.01).abs() < 1e-12, "{:e}", error(0.01));
        assert!(stability_function(-1e8).abs() < 1e-6);
        assert!(stability_function(-1e3).abs() < 1e-2);
    }
}
