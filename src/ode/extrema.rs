//! Local extrema of a state component inside an integration step, located on
//! the dense output (bifurcation diagrams by "maximum of each oscillation",
//! orbit amplitudes).

use super::integrator::Step;
use crate::util::golden_section_minimum;

/// A local extremum of one component.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Extremum {
    /// Time of the extremum [s].
    pub t: f64,
    /// Value at the extremum (state unit).
    pub value: f64,
    /// True for a maximum, false for a minimum.
    pub maximum: bool,
}

/// The interior extremum of component `i` in `step`, if its derivative
/// changes sign there; found by golden section on the dense output to about
/// 1e-14 relative in time (the value is then accurate to rounding, the
/// function being flat there).
pub fn interior_extremum(step: &Step<'_>, i: usize, work: &mut Vec<f64>) -> Option<Extremum> {
    let (f0, f1) = (step.f_old[i], step.f_new[i]);
    if f0 * f1 >= 0.0 {
        return None;
    }
    let maximum = f0 > 0.0;
    work.resize(step.x_old.len(), 0.0);
    let cell = std::cell::RefCell::new(work);
    let value = |t: f64| {
        let mut w = cell.borrow_mut();
        step.interpolate(t, &mut w);
        if maximum {
            -w[i]
        } else {
            w[i]
        }
    };
    let tolerance = 1e-14 * (1.0 + step.t_old.abs());
    let (t, v) = golden_section_minimum(value, step.t_old, step.t_new, tolerance);
    Some(Extremum {
        t,
        value: if maximum { -v } else { v },
        maximum,
    })
}
