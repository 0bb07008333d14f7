//! Where periodic-orbit branches start: at a Hopf point (the small orbit along
//! the critical eigenvector), at a period-doubling or symmetry-breaking point
//! of another orbit branch (branch switching), or at an orbit found by time
//! integration.

use super::driver::{ContError, ContinuationParams, SpecialKind};
use super::periodic::{
    orbit_profile, sample_trajectory, symmetry_defects, OrbitSymmetry, ShootingSettings,
};
use crate::linalg::{largest_difference, norm};
use crate::ode::{
    Control, Direction, EventLocator, Integrator, IntegratorParams, NoObserver, Step, StepObserver,
    SystemOde,
};
use crate::system::System;
use std::f64::consts::PI;

/// A first guess for `trace_branch`, with the constraint that fixes the start
/// and the phase reference.
#[derive(Clone, Debug)]
pub struct OrbitStart {
    /// `(x_0, …, x_(m−1), T, p)`.
    pub guess: Vec<f64>,
    /// Row that fixes the start (`constraint·(y − guess) = 0`).
    pub constraint: Vec<f64>,
    /// The branch runs where the tangent has a positive product with this.
    pub orientation: Vec<f64>,
    /// How the orbit relates to the symmetry.
    pub symmetry: OrbitSymmetry,
    /// Phase reference `x_ref`.
    pub reference: Vec<f64>,
    /// The largest first arclength step the start allows, where the new
    /// branch lies that close to another one (a branch switch): a longer
    /// first step can land back on the parent branch.
    pub first_step: Option<f64>,
}

impl OrbitStart {
    /// `params` with the first step shortened to what the start allows.
    pub fn bounded(&self, params: &ContinuationParams) -> ContinuationParams {
        let mut bounded = params.clone();
        if let Some(step) = self.first_step {
            bounded.ds = bounded.ds.min(step);
        }
        bounded
    }
}

fn close(a: &[f64], b: &[f64], tolerance: f64) -> bool {
    a.iter().zip(b).all(|(u, v)| (u - v).abs() <= tolerance)
}

fn unknowns(segments: &[f64], period: f64, parameter: f64) -> Vec<f64> {
    let mut y = segments.to_vec();
    y.push(period);
    y.push(parameter);
    y
}

/// A Hopf point: the parameter value, the equilibrium, the frequency
/// [rad/s] and the critical eigenvector `re + i·im`.
#[derive(Clone, Copy, Debug)]
pub struct HopfPoint<'a> {
    /// Parameter value at the Hopf point.
    pub parameter: f64,
    /// Equilibrium state at the Hopf point (state units).
    pub state: &'a [f64],
    /// Hopf frequency [rad/s].
    pub omega: f64,
    /// Real part of the critical eigenvector.
    pub re: &'a [f64],
    /// Imaginary part of the critical eigenvector.
    pub im: &'a [f64],
}

/// A known periodic orbit: the parameters (the continued one at `index`),
/// a state on the orbit and the period [s].
#[derive(Clone, Copy, Debug)]
pub struct KnownOrbit<'a> {
    /// All parameter values at the orbit.
    pub parameters: &'a [f64],
    /// Index of the continued parameter.
    pub index: usize,
    /// A point on the orbit (state units).
    pub state: &'a [f64],
    /// The orbit's period [s].
    pub period: f64,
}

/// The small orbit born at a Hopf point `x_h` with frequency `omega` and
/// critical eigenvector `re + i·im` (|re| = 1): `x(t) = x_h + ε (re cos ωt −
/// im sin ωt)`, started a quarter period after its largest excursion (at
/// `x_h − ε im`, nearest the equilibrium) with its size `ε = amplitude`.
/// The branch then runs the way the orbits grow.
pub fn start_from_hopf<S: System + ?Sized>(
    system: &S,
    hopf: &HopfPoint,
    amplitude: f64,
    settings: &ShootingSettings,
) -> Result<OrbitStart, ContError> {
    let HopfPoint {
        parameter,
        state: x_h,
        omega,
        re,
        im,
    } = *hopf;
    let n = system.dimension();
    if omega.is_nan() || omega <= 0.0 || re.len() != n || im.len() != n || x_h.len() != n {
        return Err(ContError::Evaluation(
            "the Hopf point record lacks omega or its eigenvector".into(),
        ));
    }
    let scale = 1e-7 * (1.0 + norm(x_h));
    let symmetry = match system.symmetry() {
        Some(s) if close(&s.applied(x_h), x_h, scale) => {
            let minus_re: Vec<f64> = re.iter().map(|v| -v).collect();
            let minus_im: Vec<f64> = im.iter().map(|v| -v).collect();
            if close(&s.applied(re), &minus_re, 1e-6) && close(&s.applied(im), &minus_im, 1e-6) {
                OrbitSymmetry::HalfPeriod
            } else if close(&s.applied(re), re, 1e-6) && close(&s.applied(im), im, 1e-6) {
                OrbitSymmetry::Spatial
            } else {
                OrbitSymmetry::None
            }
        }
        _ => OrbitSymmetry::None,
    };
    let period = 2.0 * PI / omega;
    let m = settings.segments;
    let fraction = if symmetry == OrbitSymmetry::HalfPeriod {
        0.5 / m as f64
    } else {
        1.0 / m as f64
    };
    // The orbit starts a quarter period after its largest excursion `re`
    // (|re| = 1 ≥ |im|, re ⟂ im), at `−im`: where it is nearest the
    // equilibrium. The phase plane (through the start, normal to the
    // velocity) then contains the direction in which the orbits grow, and
    // the start stays there as they grow; from the far end `re` it slides
    // round the orbit, fast for an eccentric one (measured: a Hopf normal
    // form with its second state scaled by 30 stopped after five orbits,
    // the tangent turning by 77° in one step). A nearly flat ellipse (|im|
    // below 1e-3) starts at `re`.
    let im_length = norm(im);
    let quarter = if im_length > 1e-3 { 0.5 * PI } else { 0.0 };
    let mut segments = Vec::with_capacity(m * n);
    for i in 0..m {
        let t = i as f64 * fraction * period;
        let (s, c) = (omega * t + quarter).sin_cos();
        for k in 0..n {
            segments.push(x_h[k] + amplitude * (re[k] * c - im[k] * s));
        }
    }
    let guess = unknowns(&segments, period, parameter);
    let mut constraint = vec![0.0; guess.len()];
    for k in 0..n {
        constraint[k] = if quarter > 0.0 {
            -im[k] / im_length
        } else {
            re[k]
        };
    }
    Ok(OrbitStart {
        reference: guess[..n].to_vec(),
        orientation: constraint.clone(),
        guess,
        constraint,
        symmetry,
        first_step: None,
    })
}

/// Decide how an orbit through `x0` with period `period` relates to the
/// symmetry (relative defects below 1e-6 count as symmetric).
pub fn classify_symmetry<S: System + ?Sized>(
    system: &S,
    parameters: &[f64],
    x0: &[f64],
    period: f64,
    params: &IntegratorParams,
) -> OrbitSymmetry {
    let scale = 1e-6 * (1.0 + x0.iter().fold(0.0f64, |m, v| m.max(v.abs())));
    match symmetry_defects(system, parameters, x0, period, params) {
        Some((_, spatial)) if spatial <= scale => OrbitSymmetry::Spatial,
        Some((half, _)) if half <= scale => OrbitSymmetry::HalfPeriod,
        _ => OrbitSymmetry::None,
    }
}

/// A known orbit through `x0` with period `period` at fixed parameter; the
/// branch runs in the direction `direction` (+1 up, −1 down) of the
/// parameter.
pub fn start_from_orbit<S: System + ?Sized>(
    system: &S,
    orbit: &KnownOrbit,
    symmetry: OrbitSymmetry,
    direction: f64,
    settings: &ShootingSettings,
) -> Result<OrbitStart, ContError> {
    let KnownOrbit {
        parameters,
        index,
        state: x0,
        period,
    } = *orbit;
    let m = settings.segments;
    let fraction = if symmetry == OrbitSymmetry::HalfPeriod {
        0.5 / m as f64
    } else {
        1.0 / m as f64
    };
    let segments = sample_trajectory(
        system,
        parameters,
        x0,
        fraction * period,
        m,
        &settings.integrator,
    )?;
    let guess = unknowns(&segments, period, parameters[index]);
    let mut constraint = vec![0.0; guess.len()];
    let last = guess.len() - 1;
    constraint[last] = 1.0;
    let mut orientation = vec![0.0; guess.len()];
    orientation[last] = direction;
    Ok(OrbitStart {
        reference: x0.to_vec(),
        guess,
        constraint,
        orientation,
        symmetry,
        first_step: None,
    })
}

/// The new branch at a PD point (period 2T, displaced along the eigenvector
/// of the multiplier −1) or a BPC point (period T, displaced along the
/// eigenvector that breaks the symmetry), from the orbit `(x0, period)`.
pub fn start_from_switch<S: System + ?Sized>(
    system: &S,
    orbit: &KnownOrbit,
    kind: SpecialKind,
    direction: &[f64],
    amplitude: f64,
    settings: &ShootingSettings,
) -> Result<OrbitStart, ContError> {
    let KnownOrbit {
        parameters,
        index,
        state: x0,
        period,
    } = *orbit;
    let n = system.dimension();
    let new_period = match kind {
        SpecialKind::PeriodDoubling => 2.0 * period,
        SpecialKind::BranchPointOfCycles => period,
        other => {
            return Err(ContError::Evaluation(format!(
                "cannot switch branches at a {other} point"
            )))
        }
    };
    if direction.len() != n {
        return Err(ContError::Evaluation(
            "the special point record lacks its eigenvector".into(),
        ));
    }
    let length = norm(direction);
    let w: Vec<f64> = direction.iter().map(|v| v / length).collect();
    let start: Vec<f64> = x0.iter().zip(&w).map(|(x, v)| x + amplitude * v).collect();
    let m = settings.segments;
    let segments = sample_trajectory(
        system,
        parameters,
        &start,
        new_period / m as f64,
        m,
        &settings.integrator,
    )?;
    let guess = unknowns(&segments, new_period, parameters[index]);
    let mut constraint = vec![0.0; guess.len()];
    constraint[..n].copy_from_slice(&w);
    Ok(OrbitStart {
        reference: start,
        orientation: constraint.clone(),
        guess,
        constraint,
        symmetry: OrbitSymmetry::None,
        first_step: None,
    })
}

/// Where a simulated motion settles ([`settle`]).
#[derive(Clone, Debug, PartialEq)]
pub enum Settled {
    /// A periodic orbit: a state on it and its period.
    Orbit {
        /// A state on the orbit.
        state: Vec<f64>,
        /// The period.
        period: f64,
    },
    /// The motion decays towards an equilibrium (the message says how).
    Equilibrium {
        /// What was seen.
        message: String,
    },
    /// The motion does not close on itself within 50 returns (chaos, a
    /// torus, or not settled yet).
    NotClosed {
        /// What was seen.
        message: String,
        /// Where the motion was last (after the transient and the returns).
        state: Vec<f64>,
        /// The mean time between its returns to the section [time units],
        /// where it returned at all.
        mean_return: Option<f64>,
    },
}

/// Settle on an attractor for `transient` time units, then find its period
/// from returns to the section through the current point, normal to the
/// flow. Returns `(x0, T)` once a return closes on an earlier one to within
/// 1e-6 relative; an
/// error when the motion settles to an equilibrium or does not close (chaos,
/// a torus) within 50 returns.
pub fn orbit_from_simulation<S: System + ?Sized>(
    system: &S,
    parameters: &[f64],
    x_start: &[f64],
    transient: f64,
    params: &IntegratorParams,
) -> Result<(Vec<f64>, f64), ContError> {
    match settle(system, parameters, x_start, transient, params)? {
        Settled::Orbit { state, period } => Ok((state, period)),
        Settled::Equilibrium { message } | Settled::NotClosed { message, .. } => {
            Err(ContError::Evaluation(message))
        }
    }
}

/// The time of the latest earlier crossing within `tolerance` (largest
/// component) of `x`, if any: the shortest period that closes.
fn closed_on(crossings: &[(f64, Vec<f64>)], x: &[f64], tolerance: f64) -> Option<f64> {
    crossings
        .iter()
        .rev()
        .find_map(|(t, earlier)| (largest_difference(x, earlier) <= tolerance).then_some(*t))
}

/// Integrate for `transient` time units from `x_start`, then say where the
/// motion settles: a periodic orbit (a return to the section through the
/// current point, normal to the flow, closes on an earlier return to within
/// 1e-6 of the motion's size), an equilibrium (the speed vanishes, or falls at every
/// return, or dies away before a return), or neither within 50 returns
/// (each looked for over at most `max(transient, 100)`). An error when the
/// integration fails.
pub fn settle<S: System + ?Sized>(
    system: &S,
    parameters: &[f64],
    x_start: &[f64],
    transient: f64,
    params: &IntegratorParams,
) -> Result<Settled, ContError> {
    let n = system.dimension();
    let ode = SystemOde::new(system, parameters);
    let mut integrator =
        Integrator::new(params.clone(), n).map_err(|e| ContError::Evaluation(e.to_string()))?;
    let mut start_velocity = vec![0.0; n];
    system.rhs(0.0, x_start, parameters, &mut start_velocity);
    let start_speed = norm(&start_velocity);
    let mut x = integrator
        .integrate(&ode, 0.0, x_start, transient, &mut NoObserver)
        .map_err(|e| ContError::Evaluation(e.describe(system.state_names())))?
        .x;
    struct Returns<G: Fn(f64, &[f64]) -> f64> {
        locator: EventLocator<G>,
        hit: Option<(f64, Vec<f64>)>,
    }
    impl<G: Fn(f64, &[f64]) -> f64> StepObserver for Returns<G> {
        fn wants_dense_output(&self) -> bool {
            true
        }
        fn on_step(&mut self, step: &Step<'_>) -> Control {
            match self.locator.check(step) {
                Some(hit) => {
                    self.hit = Some((hit.t, hit.x));
                    Control::Stop
                }
                None => Control::Continue,
            }
        }
    }
    let mut t = transient;
    // The speed at each return to the section: a motion whose speed keeps
    // falling decays towards an equilibrium, however small its gap.
    let mut speeds: Vec<f64> = Vec::new();
    let mut returns_seen = 0usize;
    // One section for the whole search, through the state after the
    // transient and normal to its velocity; every return is compared with
    // every earlier one, so an orbit that crosses the section k times per
    // period (a period-doubled orbit, a period-3 window) closes after k
    // returns. (A section moved to each return compared only neighbouring
    // crossings, which on such an orbit never meet.)
    let mut anchor_velocity = vec![0.0; n];
    system.rhs(t, &x, parameters, &mut anchor_velocity);
    let anchor = x.clone();
    let normal = anchor_velocity;
    let mut crossings: Vec<(f64, Vec<f64>)> = vec![(t, x.clone())];
    for _ in 0..50 {
        let mut velocity = vec![0.0; n];
        system.rhs(t, &x, parameters, &mut velocity);
        let speed = norm(&velocity);
        speeds.push(speed);
        // At rest: the rates at the integration's noise, or a motion whose
        // speed fell by DECAYED from the start's (a model's rates at its
        // equilibrium carry noise of about 1e-8: a return through that
        // noise once closed "to 1e-6" and was taken for an orbit).
        let at_noise = speed <= 1e-10 * (1.0 + norm(&x));
        let decayed = speed <= DECAYED * start_speed;
        if at_noise || decayed {
            return Ok(if speeds.len() > 1 {
                decays(&speeds)
            } else if at_noise {
                Settled::Equilibrium {
                    message: format!(
                        "the motion settled to an equilibrium (|f| = {speed:e}); no periodic orbit to start from"
                    ),
                }
            } else {
                Settled::Equilibrium {
                    message: format!(
                        "the simulated motion decays towards an equilibrium (its speed fell from \
                         {start_speed:e} at the start to {speed:e} after {transient} s): no \
                         periodic orbit to start from"
                    ),
                }
            });
        }
        let (anchor, normal) = (anchor.clone(), normal.clone());
        let section = move |_t: f64, y: &[f64]| -> f64 {
            y.iter()
                .zip(&anchor)
                .zip(&normal)
                .map(|((a, b), c)| (a - b) * c)
                .sum()
        };
        let mut returns = Returns {
            locator: EventLocator::new(section, Direction::Rising).starting_on_the_zero_set(),
            hit: None,
        };
        // A return is looked for over one more transient at most: a motion
        // that takes longer has not settled on an orbit of this time scale,
        // and an unbounded search of a decaying motion spends the step
        // budget (measured: a million steps on the KERF half car at 20 m/s).
        let searched = integrator
            .integrate(&ode, t, &x, t + transient.max(RETURN_HORIZON), &mut returns)
            .map_err(|e| ContError::Evaluation(e.describe(system.state_names())))?;
        let Some((t_return, x_return)) = returns.hit else {
            // No return: a motion that died away (a spiral into a focus
            // underflows the section's test), or one that left for good.
            let mut end_velocity = vec![0.0; n];
            system.rhs(searched.t, &searched.x, parameters, &mut end_velocity);
            speeds.push(norm(&end_velocity));
            if norm(&end_velocity) < 1e-3 * speeds[0] {
                return Ok(decays(&speeds));
            }
            return Ok(Settled::NotClosed {
                message: "the simulated motion does not return to the Poincaré section".into(),
                state: searched.x,
                mean_return: (t > transient).then(|| (t - transient) / returns_seen as f64),
            });
        };
        // The gap is measured against the motion's own size, about its
        // speed times the time between crossings over 2π: an absolute bound
        // would call a motion decayed to 1e-9 an orbit. The latest earlier
        // crossing that closes gives the period (the shortest).
        let amplitude = speed * (t_return - t) / (2.0 * std::f64::consts::PI);
        if let Some(t_earlier) = closed_on(&crossings, &x_return, CLOSURE * amplitude) {
            let period = orbit_period(system, parameters, &x_return, t_return - t_earlier, params)?;
            return Ok(Settled::Orbit {
                period,
                state: x_return,
            });
        }
        crossings.push((t_return, x_return.clone()));
        x = x_return;
        t = t_return;
        returns_seen += 1;
    }
    let (first, last) = (speeds[0], speeds[speeds.len() - 1]);
    if speeds.windows(2).all(|w| w[1] < w[0]) && last < 0.5 * first {
        return Ok(decays(&speeds));
    }
    Ok(Settled::NotClosed {
        message: "the simulated motion does not close on itself within 50 returns (not periodic, or not settled: \
         raise --t-transient)"
            .into(),
        mean_return: Some((t - transient) / returns_seen as f64),
        state: x,
    })
}

/// Sub-periods tried by [`own_period`]: period / j for j up to this.
const SUBPERIODS: usize = 6;

/// How near the start, as a fraction of the orbit's extent, the state
/// must come back after a sub-period: far above the transient a settled
/// orbit still carries (1e-6 of its size at the closure) and far below
/// the gap of a true period-j orbit, O(its size) except within about
/// 1e-6 of the parameter of its period doubling.
const SUBPERIOD_CLOSURE: f64 = 1e-3;

/// The orbit's own period. The returns' first closure can come after k
/// periods where a slowly dying transient turns about the orbit (a
/// multiplier near −1, or a pair at an angle near 2π/k) (measured: the
/// KERF half car without ϑ at 120 m/s closed after 2 and after 5 periods
/// of one orbit, and explore traced it three times).
/// The smallest `period / j`, j ≤ [`SUBPERIODS`], after which the state
/// comes back within [`SUBPERIOD_CLOSURE`] of the orbit's `extent` (the
/// largest range of a state over the orbit) is its period.
fn own_period<S: System + ?Sized>(
    system: &S,
    p: &[f64],
    state: &[f64],
    period: f64,
    extent: f64,
    integrator: &IntegratorParams,
) -> f64 {
    let n = state.len();
    for j in (2..=SUBPERIODS).rev() {
        let part = period / j as f64;
        let Ok(samples) = sample_trajectory(system, p, state, part, 2, integrator) else {
            continue;
        };
        let gap = samples[n..]
            .iter()
            .zip(state)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        if gap <= SUBPERIOD_CLOSURE * extent {
            return part;
        }
    }
    period
}

/// The own period ([`own_period`]) of the orbit through `state` whose
/// returns closed after `closure`, measured against its extent (the
/// largest range of a state over the closure).
fn orbit_period<S: System + ?Sized>(
    system: &S,
    parameters: &[f64],
    state: &[f64],
    closure: f64,
    params: &IntegratorParams,
) -> Result<f64, ContError> {
    let profile = orbit_profile(system, parameters, state, closure, params)?;
    let extent = profile
        .max
        .iter()
        .zip(&profile.min)
        .map(|(a, b)| a - b)
        .fold(0.0, f64::max);
    Ok(own_period(
        system, parameters, state, closure, extent, params,
    ))
}

/// A simulated motion whose speed fell at every return.
fn decays(speeds: &[f64]) -> Settled {
    Settled::Equilibrium {
        message: format!(
            "the simulated motion decays towards an equilibrium (its speed fell from {:e} to {:e} \
             over {} returns to the section): no periodic orbit to start from",
            speeds[0],
            speeds[speeds.len() - 1],
            speeds.len()
        ),
    }
}

/// A simulated return closes the orbit when it comes back within this
/// fraction of the motion's size.
const CLOSURE: f64 = 1e-6;

/// A motion whose speed has fallen to this fraction of its start's has
/// decayed: an orbit reached from a start far off keeps a speed within a
/// few orders of magnitude of the start's, a motion at rest falls to the
/// rates' noise (1e-8 on the KERF half car at 20 m/s, measured).
const DECAYED: f64 = 1e-6;

/// The shortest time a return to the section is looked for (time units of
/// the system), for transients shorter than this.
const RETURN_HORIZON: f64 = 100.0;

#[cfg(test)]
mod tests {
    use super::*;

    /// The Hopf normal form `ż = (μ + i) z − z|z|²`: at μ = 1 the unit
    /// circle, period 2π.
    struct HopfNormalForm {
        names: Vec<String>,
    }

    impl System for HopfNormalForm {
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
            vec![1.0]
        }
        fn rhs(&self, _t: f64, x: &[f64], p: &[f64], out: &mut [f64]) {
            let r2 = x[0] * x[0] + x[1] * x[1];
            out[0] = p[0] * x[0] - x[1] - x[0] * r2;
            out[1] = x[0] + p[0] * x[1] - x[1] * r2;
        }
    }

    #[test]
    fn an_orbit_closed_after_several_periods_gets_its_own_period() {
        // Given as closing after 2π·k (k = 1, 2, 3, 6) the circle gets 2π
        // back, to the integrator's tolerance; given a period that is no
        // multiple of its own (3π: after 3π/2, π, … the state is a quarter
        // or half turn away) it keeps it, as a true period-2 orbit would.
        let system = HopfNormalForm {
            names: vec!["x".into(), "y".into()],
        };
        let integrator = IntegratorParams {
            rtol: 1e-10,
            atol: 1e-12,
            ..Default::default()
        };
        let tau = 2.0 * std::f64::consts::PI;
        for k in [1.0, 2.0, 3.0, 6.0] {
            let found = own_period(&system, &[1.0], &[1.0, 0.0], k * tau, 2.0, &integrator);
            assert!((found - tau).abs() < 1e-9, "{k}: {found}");
        }
        let kept = own_period(&system, &[1.0], &[1.0, 0.0], 1.5 * tau, 2.0, &integrator);
        assert_eq!(kept, 1.5 * tau);
    }
}
