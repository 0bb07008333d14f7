//! The stiff method (RODAS, order 4) against analytic solutions: its order
//! under step halving, L-stable steps on stiff linear and non-autonomous
//! problems, the default difference Jacobian, and the refusal of
//! variational equations.

use bifur::models::load_problem;
use bifur::ode::{
    flow_with_monodromy, Integrator, IntegratorParams, Method, MonodromyMethod, NoObserver,
    OdeError, OdeFunction, StepControl,
};
use faer::MatMut;
use std::path::Path;

/// Prothero–Robinson: x' = λ (x − g(t)) + g'(t), g = cos, exact x = cos t
/// from x(0) = 1 for every λ; λ = −1e6 1/s makes it stiff, and the
/// forcing tests the method's ∂f/∂t term.
struct ProtheroRobinson {
    lambda: f64,
    exact_jacobian: bool,
}

impl OdeFunction for ProtheroRobinson {
    fn dimension(&self) -> usize {
        1
    }
    fn eval(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = self.lambda * (x[0] - t.cos()) - t.sin();
    }
    fn jacobian(&self, t: f64, x: &[f64], mut jac: MatMut<'_, f64>) {
        if self.exact_jacobian {
            jac[(0, 0)] = self.lambda;
        } else {
            // The trait's default: forward differences.
            let mut base = [0.0];
            let mut moved = [0.0];
            let h = 1e-8;
            self.eval(t, x, &mut base);
            self.eval(t, &[x[0] + h], &mut moved);
            jac[(0, 0)] = (moved[0] - base[0]) / h;
        }
    }
}

/// x' = −x² from x(0) = 1 (exact 1/(1 + t)) and, coupled to it, the
/// rotation y' = z, z' = −y (exact cos t, −sin t): a nonlinear and a
/// linear part with analytic solutions, and the exact Jacobian (a
/// Rosenbrock method's order rests on it: a difference Jacobian, good to
/// about 1e-8, already shows as an error term of order 2 at these steps).
struct RiccatiAndRotation;

impl OdeFunction for RiccatiAndRotation {
    fn dimension(&self) -> usize {
        3
    }
    fn eval(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = -x[0] * x[0];
        dx[1] = x[2];
        dx[2] = -x[1];
    }
    fn jacobian(&self, _t: f64, x: &[f64], mut jac: MatMut<'_, f64>) {
        jac.fill(0.0);
        jac[(0, 0)] = -2.0 * x[0];
        jac[(1, 2)] = 1.0;
        jac[(2, 1)] = -1.0;
    }
    fn is_autonomous(&self) -> bool {
        true
    }
}

/// x' = A x with eigenvalues −1 and −1e5 1/s (A = S diag(−1, −1e5) S⁻¹,
/// S = [[1, 1], [0, 1]]): x(t) = S diag(e^{−t}, e^{−1e5 t}) S⁻¹ x0.
struct StiffLinear;

impl StiffLinear {
    const FAST: f64 = -1e5;
    fn matrix() -> [[f64; 2]; 2] {
        // S diag(a, b) S⁻¹ with S⁻¹ = [[1, −1], [0, 1]].
        let (a, b) = (-1.0, Self::FAST);
        [[a, b - a], [0.0, b]]
    }
    fn exact(t: f64, x0: [f64; 2]) -> [f64; 2] {
        let (ea, eb) = ((-t).exp(), (Self::FAST * t).exp());
        // S⁻¹ x0 = (x0₀ − x0₁, x0₁).
        let (u, v) = (x0[0] - x0[1], x0[1]);
        [ea * u + eb * v, eb * v]
    }
}

impl OdeFunction for StiffLinear {
    fn dimension(&self) -> usize {
        2
    }
    fn eval(&self, _t: f64, x: &[f64], dx: &mut [f64]) {
        let a = Self::matrix();
        dx[0] = a[0][0] * x[0] + a[0][1] * x[1];
        dx[1] = a[1][0] * x[0] + a[1][1] * x[1];
    }
    fn jacobian(&self, _t: f64, _x: &[f64], mut jac: MatMut<'_, f64>) {
        let a = Self::matrix();
        for i in 0..2 {
            for j in 0..2 {
                jac[(i, j)] = a[i][j];
            }
        }
    }
    fn jacobian_cost(&self) -> usize {
        0
    }
    fn is_autonomous(&self) -> bool {
        true
    }
}

fn rodas(rtol: f64, atol: f64) -> IntegratorParams {
    IntegratorParams {
        method: Method::Rodas4,
        rtol,
        atol,
        ..Default::default()
    }
}

#[test]
fn rodas_converges_with_order_four() {
    // Fixed steps h = 0.1, 0.05, 0.025 over t in [0, 2]; truth analytic. A
    // method of order 4 divides the global error by 2⁴ = 16 per halving;
    // the window 14–18.5 allows for the next term of the error expansion
    // (16.8 measured on the Riccati part alone).
    let t_end: f64 = 2.0;
    let truth = [1.0 / (1.0 + t_end), t_end.cos(), -t_end.sin()];
    let errors: Vec<f64> = [0.1, 0.05, 0.025]
        .iter()
        .map(|&h| {
            let params = IntegratorParams {
                step_control: StepControl::Fixed(h),
                ..rodas(1e-6, 1e-9)
            };
            let x = Integrator::new(params, 3)
                .unwrap()
                .integrate(
                    &RiccatiAndRotation,
                    0.0,
                    &[1.0, 1.0, 0.0],
                    t_end,
                    &mut NoObserver,
                )
                .unwrap()
                .x;
            (0..3).map(|i| (x[i] - truth[i]).abs()).fold(0.0, f64::max)
        })
        .collect();
    for pair in errors.windows(2) {
        let ratio = pair[0] / pair[1];
        assert!((14.0..18.5).contains(&ratio), "errors {errors:?}");
    }
}

#[test]
fn rodas_steps_across_a_stiff_mode_that_bounds_the_explicit_steps() {
    // Eigenvalues −1 and −1e5 1/s over 5 s from (2, 1). DOP853 is held at
    // h ≲ 6/1e5 (about 1.7e5 steps); RODAS, L-stable, steps by the slow mode
    // alone: a few hundred steps at rtol 1e-8. Its error against the exact
    // solution stays within 100·rtol of the largest component (the global
    // error of a tolerance-controlled run is a modest multiple of rtol).
    let x0 = [2.0, 1.0];
    let t_end = 5.0;
    let exact = StiffLinear::exact(t_end, x0);
    let outcome = Integrator::new(rodas(1e-8, 1e-12), 2)
        .unwrap()
        .integrate(&StiffLinear, 0.0, &x0, t_end, &mut NoObserver)
        .unwrap();
    let error = (outcome.x[0] - exact[0])
        .abs()
        .max((outcome.x[1] - exact[1]).abs());
    assert!(
        error < 100.0 * 1e-8 * exact[0].abs(),
        "error {error:e}, {:?}",
        outcome.stats
    );
    assert!(outcome.stats.steps < 1000, "{:?}", outcome.stats);
    assert_eq!(outcome.stats.jacobian_evaluations, outcome.stats.steps);
    assert_eq!(outcome.stats.stiff_steps, 0);
    let explicit = Integrator::new(
        IntegratorParams {
            rtol: 1e-8,
            atol: 1e-12,
            ..Default::default()
        },
        2,
    )
    .unwrap()
    .integrate(&StiffLinear, 0.0, &x0, t_end, &mut NoObserver)
    .unwrap();
    assert!(
        explicit.stats.steps > 100 * outcome.stats.steps,
        "dop853 {:?} against rodas4 {:?}",
        explicit.stats,
        outcome.stats
    );
    assert!(explicit.stats.looks_stiff());
}

#[test]
fn rodas_follows_a_stiff_forced_solution_with_exact_and_difference_jacobians() {
    // Prothero–Robinson, λ = −1e6 1/s, over 5 s: the exact solution cos t.
    // The error bound 100·rtol as above; both Jacobians give it (the
    // difference one is exact to about 1e-7 relative here, which a
    // Rosenbrock step feels only at that order).
    for exact_jacobian in [true, false] {
        let problem = ProtheroRobinson {
            lambda: -1e6,
            exact_jacobian,
        };
        let outcome = Integrator::new(rodas(1e-8, 1e-10), 1)
            .unwrap()
            .integrate(&problem, 0.0, &[1.0], 5.0, &mut NoObserver)
            .unwrap();
        let error = (outcome.x[0] - 5f64.cos()).abs();
        assert!(error < 1e-6, "exact J {exact_jacobian}: error {error:e}");
        assert!(outcome.stats.steps < 2000, "{:?}", outcome.stats);
    }
}

#[test]
fn variational_equations_refuse_the_stiff_method_with_a_reason() {
    let problem =
        load_problem(&Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/vanderpol.json"))
            .unwrap();
    let p = problem.system.default_parameters();
    let error = flow_with_monodromy(
        problem.system.as_ref(),
        &p,
        0.0,
        &[2.0, 0.0],
        1.0,
        &rodas(1e-8, 1e-10),
        MonodromyMethod::Variational,
    )
    .unwrap_err();
    let OdeError::InvalidParams(message) = &error else {
        panic!("{error:?}");
    };
    assert!(message.contains("explicit method"), "{message}");
}

#[test]
fn auto_goes_over_to_rodas_on_a_stiff_problem_and_stays_explicit_otherwise() {
    // The stiff linear problem: DOP853 until 50 of its steps in a row were
    // bounded by stability, then RODAS; far fewer steps than DOP853's
    // (above 1e5) and the exact solution to 100·rtol as with RODAS alone.
    let x0 = [2.0, 1.0];
    let auto = IntegratorParams {
        method: Method::Auto,
        ..rodas(1e-8, 1e-12)
    };
    let outcome = Integrator::new(auto.clone(), 2)
        .unwrap()
        .integrate(&StiffLinear, 0.0, &x0, 5.0, &mut NoObserver)
        .unwrap();
    let exact = StiffLinear::exact(5.0, x0);
    let error = (outcome.x[0] - exact[0])
        .abs()
        .max((outcome.x[1] - exact[1]).abs());
    let switched = outcome.stats.switched_to_stiff_at.expect("no switch");
    assert!(switched > 0.0 && switched < 0.1, "switched at {switched}");
    assert!(outcome.stats.steps < 2000, "{:?}", outcome.stats);
    assert!(error < 100.0 * 1e-8 * exact[0].abs(), "error {error:e}");
    // A problem that is not stiff: the same steps as DOP853, bit for bit.
    let dop853 = IntegratorParams {
        method: Method::Dop853,
        ..auto.clone()
    };
    let run = |params: IntegratorParams| {
        Integrator::new(params, 3)
            .unwrap()
            .integrate(
                &RiccatiAndRotation,
                0.0,
                &[1.0, 1.0, 0.0],
                10.0,
                &mut NoObserver,
            )
            .unwrap()
    };
    let (calm, explicit) = (run(auto), run(dop853));
    assert_eq!(calm.x, explicit.x);
    assert_eq!(calm.stats, explicit.stats);
    assert!(calm.stats.switched_to_stiff_at.is_none());
}

#[test]
fn an_unknown_method_is_refused_with_the_names_to_use() {
    let error = "rk4".parse::<Method>().unwrap_err();
    for name in ["auto", "dopri5", "dop853", "rodas4"] {
        assert!(error.contains(name), "{error}");
        assert_eq!(name.parse::<Method>().unwrap().name(), name);
    }
}
