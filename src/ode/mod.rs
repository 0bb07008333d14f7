//! Explicit adaptive Runge–Kutta integration: Dormand–Prince 5(4) and 8(5,3)
//! with PI step-size control, dense output, event location, and monodromy
//! matrices by variational equations or by internal numerical differentiation.

pub mod events;
pub mod extrema;
pub mod integrator;
pub mod monodromy;
pub mod tableau;

pub use events::{Direction, EventHit, EventLocator};
pub use extrema::{interior_extremum, Extremum};
pub use integrator::{
    Control, IntegrationStats, Integrator, IntegratorParams, Method, NoObserver, OdeError, Outcome,
    Step, StepControl, StepObserver, STIFF_ADVICE,
};
pub use monodromy::{
    flow_along_directions, flow_with_monodromy, flow_with_sensitivities, DirectionalFlow, Flow,
    FlowSpan, MonodromyMethod,
};

use crate::system::{BoundSystem, System};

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
}

/// A [`System`] with its parameter vector bound ([`System::bind`]), as an
/// [`OdeFunction`].
pub struct SystemOde<'a> {
    system: Box<dyn BoundSystem + 'a>,
    dimension: usize,
}

impl<'a> SystemOde<'a> {
    /// `system` at `parameters`.
    pub fn new<S: System + ?Sized>(system: &'a S, parameters: &[f64]) -> Self {
        Self {
            system: system.bind(parameters),
            dimension: system.dimension(),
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
}
