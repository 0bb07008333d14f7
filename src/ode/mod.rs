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
    Step, StepControl, StepObserver,
};
pub use monodromy::{
    flow_with_monodromy, flow_with_sensitivities, Flow, FlowSpan, MonodromyMethod,
};

use crate::system::System;

/// A first-order ODE `dx/dt = g(t, x)` as the integrators see it (parameters
/// already bound).
pub trait OdeFunction: Sync {
    /// Number of components of `x`.
    fn dimension(&self) -> usize;
    /// `dx = g(t, x)`.
    fn eval(&self, t: f64, x: &[f64], dx: &mut [f64]);
}

/// A [`System`] with its parameter vector bound, as an [`OdeFunction`].
pub struct SystemOde<'a, S: System + ?Sized> {
    pub system: &'a S,
    pub parameters: &'a [f64],
}

impl<'a, S: System + ?Sized> SystemOde<'a, S> {
    pub fn new(system: &'a S, parameters: &'a [f64]) -> Self {
        Self { system, parameters }
    }
}

impl<S: System + ?Sized> OdeFunction for SystemOde<'_, S> {
    fn dimension(&self) -> usize {
        self.system.dimension()
    }
    fn eval(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        self.system.rhs(t, x, self.parameters, dx);
    }
}
