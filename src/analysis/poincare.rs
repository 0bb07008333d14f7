//! Poincaré sections: the states where a trajectory crosses a hyperplane
//! `x_k = value` in a chosen direction (located on the dense output), or where
//! a state has a local maximum (the "section at each maximum" of thesis
//! fig. 5.8).

use crate::ode::{
    interior_extremum, Control, Direction, EventLocator, Integrator, IntegratorParams, NoObserver,
    OdeError, Step, StepObserver, SystemOde,
};
use crate::system::System;

/// Which section.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Section {
    /// `x[state] = value`, crossed in `direction`.
    Plane {
        state: usize,
        value: f64,
        direction: Direction,
    },
    /// Each local maximum of `x[state]`.
    Maximum { state: usize },
}

struct Collector<G: Fn(f64, &[f64]) -> f64> {
    section: Section,
    locator: EventLocator<G>,
    points: Vec<(f64, Vec<f64>)>,
    wanted: usize,
    work: Vec<f64>,
}

impl<G: Fn(f64, &[f64]) -> f64> StepObserver for Collector<G> {
    fn wants_dense_output(&self) -> bool {
        true
    }
    fn on_step(&mut self, step: &Step<'_>) -> Control {
        match self.section {
            Section::Plane { .. } => {
                if let Some(hit) = self.locator.check(step) {
                    self.points.push((hit.t, hit.x));
                }
            }
            Section::Maximum { state } => {
                if let Some(e) = interior_extremum(step, state, &mut self.work) {
                    if e.maximum {
                        let mut x = vec![0.0; step.x_old.len()];
                        step.interpolate(e.t, &mut x);
                        self.points.push((e.t, x));
                    }
                }
            }
        }
        if self.points.len() >= self.wanted {
            Control::Stop
        } else {
            Control::Continue
        }
    }
}

/// Up to `count` section points `(t, x)` after discarding `transient`,
/// integrating for at most `max_time`.
pub fn poincare_section<S: System + ?Sized>(
    system: &S,
    parameters: &[f64],
    x0: &[f64],
    section: Section,
    count: usize,
    transient: f64,
    max_time: f64,
    params: &IntegratorParams,
) -> Result<Vec<(f64, Vec<f64>)>, OdeError> {
    let n = system.dimension();
    let ode = SystemOde::new(system, parameters);
    let mut integrator = Integrator::new(params.clone(), n)?;
    let settled = integrator.integrate(&ode, 0.0, x0, transient, &mut NoObserver)?;
    let (state, value, direction) = match section {
        Section::Plane {
            state,
            value,
            direction,
        } => (state, value, direction),
        Section::Maximum { state } => (state, 0.0, Direction::Either),
    };
    let g = move |_t: f64, x: &[f64]| x[state] - value;
    let mut collector = Collector {
        section,
        locator: EventLocator::new(g, direction),
        points: Vec::new(),
        wanted: count,
        work: Vec::new(),
    };
    integrator.integrate(
        &ode,
        transient,
        &settled.x,
        transient + max_time,
        &mut collector,
    )?;
    Ok(collector.points)
}
