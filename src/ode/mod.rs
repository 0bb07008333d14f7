//! Adaptive integration: the explicit Runge–Kutta pairs Dormand–Prince 5(4)
//! and 8(5,3) and the stiff Rosenbrock method RODAS, with PI step-size
//! control, dense output, event location, and monodromy matrices by
//! variational equations or by internal numerical differentiation.

pub mod breakpoints;
pub mod events;
pub mod extrema;
pub mod integrator;
pub mod monodromy;
pub mod rosenbrock;
pub mod tableau;

pub use events::{Direction, EventHit, EventLocator};
pub use extrema::{interior_extremum, Extremum};
pub use integrator::{
    Control, IntegrationStats, Integrator, IntegratorParams, Method, NoObserver, OdeError, Outcome,
    Step, StepControl, StepObserver, STIFF_ADVICE,
};
pub use monodromy::{
    flow_along_directions, flow_parameter_sensitivity, flow_with_monodromy,
    flow_with_sensitivities, DirectionalFlow, Flow, FlowSpan, MonodromyMethod,
};

use crate::system::{BoundSystem, Breakpoints, System};
use faer::MatMut;

/// A first-order ODE `dx/dt = g(t, x)` as the integrators see it (parameters
/// already bound).
pub trait OdeFunction: Sync {
    /// Number of components of `x`.
    fn dimension(&self) -> usize;
    /// `dx = g(t, x)`.
    fn eval(&self, t: f64, x: &[f64], dx: &mut [f64]);
    /// Why `g` is not finite at `(t, x)` in the model's own terms (a
    /// wheelset outside its geometry table, with the table's range), if
    /// the model can tell; asked only when an integration fails.
    fn explain_non_finite(&self, _t: f64, _x: &[f64]) -> Option<String> {
        None
    }
    /// `∂g/∂x` at `(t, x)` into `jac` (n × n), for the stiff method.
    /// Default: forward differences, n evaluations of `g`, with Hairer's
    /// increments `sqrt(ε max(1e-5, |x_j|))` (they stay well above rounding
    /// for a component at zero).
    fn jacobian(&self, t: f64, x: &[f64], mut jac: MatMut<'_, f64>) {
        let n = x.len();
        let (mut base, mut moved) = (vec![0.0; n], vec![0.0; n]);
        self.eval(t, x, &mut base);
        let mut shifted = x.to_vec();
        for j in 0..n {
            let h = (f64::EPSILON * x[j].abs().max(1e-5)).sqrt();
            shifted[j] = x[j] + h;
            self.eval(t, &shifted, &mut moved);
            shifted[j] = x[j];
            for i in 0..n {
                jac[(i, j)] = (moved[i] - base[i]) / h;
            }
        }
    }
    /// Evaluations of `g` that one [`OdeFunction::jacobian`] costs (0 for
    /// an exact Jacobian), for the run's statistics.
    fn jacobian_cost(&self) -> usize {
        self.dimension() + 1
    }
    /// True when `g` does not depend on `t`, so the stiff method needs no
    /// `∂g/∂t`. Default: false.
    fn is_autonomous(&self) -> bool {
        false
    }
    /// Coordinates of the state at which `g` has kinks, for the integrator
    /// to land its steps on after a rejection. Default: none.
    fn breakpoints(&self) -> &[Breakpoints] {
        &[]
    }
}

/// A [`System`] with its parameter vector bound ([`System::bind`]), as an
/// [`OdeFunction`].
pub struct SystemOde<'a> {
    system: Box<dyn BoundSystem + 'a>,
    dimension: usize,
    exact_jacobian: bool,
    autonomous: bool,
    breakpoints: &'a [Breakpoints],
}

impl<'a> SystemOde<'a> {
    /// `system` at `parameters`.
    pub fn new<S: System + ?Sized>(system: &'a S, parameters: &[f64]) -> Self {
        Self {
            system: system.bind(parameters),
            dimension: system.dimension(),
            exact_jacobian: system.has_exact_jacobian(),
            autonomous: system.is_autonomous(),
            breakpoints: system.breakpoints(),
        }
    }
}

impl OdeFunction for SystemOde<'_> {
    fn dimension(&self) -> usize {
        self.dimension
    }
    fn eval(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        self.system.rhs(t, x, dx);
    }
    fn explain_non_finite(&self, t: f64, x: &[f64]) -> Option<String> {
        self.system.explain_non_finite(t, x)
    }
    fn jacobian(&self, t: f64, x: &[f64], jac: MatMut<'_, f64>) {
        self.system.jacobian(t, x, jac);
    }
    fn jacobian_cost(&self) -> usize {
        // The systems' own difference Jacobian is central: 2n evaluations.
        if self.exact_jacobian {
            0
        } else {
            2 * self.dimension
        }
    }
    fn is_autonomous(&self) -> bool {
        self.autonomous
    }
    fn breakpoints(&self) -> &[Breakpoints] {
        self.breakpoints
    }
}
