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
        /// Index of the state whose value defines the plane.
        state: usize,
        /// The plane's value of that state (state units).
        value: f64,
        /// Which crossings count.
        direction: Direction,
    },
    /// Each local maximum of `x[state]`.
    Maximum {
        /// Index of the state.
        state: usize,
    },
}

struct Collector<'a, G: Fn(f64, &[f64]) -> f64> {
    section: Section,
    locator: EventLocator<G>,
    found: usize,
    wanted: usize,
    work: Vec<f64>,
    point: Vec<f64>,
    on_point: &'a mut dyn FnMut(f64, &[f64]) -> bool,
}

impl<G: Fn(f64, &[f64]) -> f64> StepObserver for Collector<'_, G> {
    fn wants_dense_output(&self) -> bool {
        true
    }
    fn on_step(&mut self, step: &Step<'_>) -> Control {
        let keep_going = match self.section {
            Section::Plane { .. } => match self.locator.check(step) {
                Some(hit) => {
                    self.found += 1;
                    (self.on_point)(hit.t, &hit.x)
                }
                None => true,
            },
            Section::Maximum { state } => match interior_extremum(step, state, &mut self.work) {
                Some(e) if e.maximum => {
                    self.point.resize(step.x_old.len(), 0.0);
                    step.interpolate(e.t, &mut self.point);
                    self.found += 1;
                    (self.on_point)(e.t, &self.point)
                }
                _ => true,
            },
        };
        if !keep_going || self.found >= self.wanted {
            Control::Stop
        } else {
            Control::Continue
        }
    }
}

/// How many section points to find and in what time: `count` points after
/// discarding `transient` [s], integrating for at most `max_time` [s].
#[derive(Clone, Copy, Debug)]
pub struct SectionLimits {
    /// Number of section points to collect.
    pub count: usize,
    /// Time integrated before collecting starts [s].
    pub transient: f64,
    /// Stop collecting after this much time [s].
    pub max_time: f64,
}

/// The section points within `limits`; each point `(t, x)` goes to
/// `on_point` as it is found (return false to stop). Returns the number of
/// points found.
pub fn poincare_section<S: System + ?Sized>(
    system: &S,
    parameters: &[f64],
    x0: &[f64],
    section: Section,
    limits: SectionLimits,
    params: &IntegratorParams,
    on_point: &mut dyn FnMut(f64, &[f64]) -> bool,
) -> Result<usize, OdeError> {
    let SectionLimits {
        count,
        transient,
        max_time,
    } = limits;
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
        found: 0,
        wanted: count,
        work: Vec::new(),
        point: Vec::new(),
        on_point,
    };
    integrator.integrate(
        &ode,
        transient,
        &settled.x,
        transient + max_time,
        &mut collector,
    )?;
    Ok(collector.found)
}
