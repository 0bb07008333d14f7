//! Brute-force bifurcation diagrams (thesis ch. 4.2, figs. 5.3–5.8): ramp a
//! parameter, at each value continue from the last state (so the run stays
//! on its attractor), discard a transient, then record every local maximum
//! and minimum of the observed states.

use crate::ode::{
    interior_extremum, Control, Integrator, IntegratorParams, NoObserver, OdeError, Step,
    StepObserver, SystemOde,
};
use crate::system::System;

/// Settings of a ramp. Defaults documented per field.
#[derive(Clone, Debug)]
pub struct SweepSettings {
    /// Time discarded at each parameter value. Default 100.
    pub transient: f64,
    /// Time recorded after it. Default 20.
    pub record: f64,
    /// Observed state indices.
    pub observed: Vec<usize>,
    /// Added to the state at each new parameter value `(state, amount)`:
    /// the small disturbance that keeps a ramp from sitting on an unstable
    /// equilibrium forever. Default none.
    pub disturbance: Vec<(usize, f64)>,
    /// Integration settings of each run.
    pub integrator: IntegratorParams,
}

/// The record at one parameter value.
#[derive(Clone, Debug)]
pub struct SweepPoint {
    /// The parameter value of the run.
    pub parameter: f64,
    /// Local maxima of each observed state, in time order.
    pub maxima: Vec<Vec<f64>>,
    /// Local minima of each observed state.
    pub minima: Vec<Vec<f64>>,
    /// The state at the end of the record.
    pub final_state: Vec<f64>,
}

struct Recorder<'a> {
    observed: &'a [usize],
    maxima: Vec<Vec<f64>>,
    minima: Vec<Vec<f64>>,
    work: Vec<f64>,
}

impl StepObserver for Recorder<'_> {
    fn wants_dense_output(&self) -> bool {
        true
    }
    fn on_step(&mut self, step: &Step<'_>) -> Control {
        for (k, &i) in self.observed.iter().enumerate() {
            if let Some(e) = interior_extremum(step, i, &mut self.work) {
                if e.maximum {
                    self.maxima[k].push(e.value);
                } else {
                    self.minima[k].push(e.value);
                }
            }
        }
        Control::Continue
    }
}

/// Run the ramp over `values` of parameter `index`, starting from `x0`;
/// `on_point` receives each record and may stop the ramp by returning false.
pub fn sweep<S: System + ?Sized>(
    system: &S,
    parameters: &[f64],
    index: usize,
    values: &[f64],
    x0: &[f64],
    settings: &SweepSettings,
    on_point: &mut dyn FnMut(&SweepPoint) -> bool,
) -> Result<(), (f64, OdeError)> {
    let n = system.dimension();
    let mut p = parameters.to_vec();
    let mut x = x0.to_vec();
    let mut integrator = Integrator::new(settings.integrator.clone(), n)
        .map_err(|e| (values.first().copied().unwrap_or(0.0), e))?;
    for &value in values {
        p[index] = value;
        for &(i, amount) in &settings.disturbance {
            x[i] += amount;
        }
        let ode = SystemOde::new(system, &p);
        let settled = integrator
            .integrate(&ode, 0.0, &x, settings.transient, &mut NoObserver)
            .map_err(|e| (value, e))?;
        let mut recorder = Recorder {
            observed: &settings.observed,
            maxima: vec![Vec::new(); settings.observed.len()],
            minima: vec![Vec::new(); settings.observed.len()],
            work: Vec::new(),
        };
        let end = integrator
            .integrate(
                &ode,
                settings.transient,
                &settled.x,
                settings.transient + settings.record,
                &mut recorder,
            )
            .map_err(|e| (value, e))?;
        x = end.x;
        let point = SweepPoint {
            parameter: value,
            maxima: recorder.maxima,
            minima: recorder.minima,
            final_state: x.clone(),
        };
        if !on_point(&point) {
            break;
        }
    }
    Ok(())
}

/// The values of a ramp from `from` to `to` in steps of `step` (a
/// One ramp of a sweep: the parameter values in order and the state it
/// starts from.
#[derive(Clone, Debug)]
pub struct Ramp {
    /// The parameter values, in the order they are visited.
    pub values: Vec<f64>,
    /// The state the first run starts from (state units).
    pub start: Vec<f64>,
}

/// Every ramp swept in parallel (rayon), each point handed to `on_point`
/// with its ramp's index on the calling thread in ramp order: all of ramp
/// 0, then ramp 1, ... (a later ramp's points wait until the ramps before
/// it are done), so files are the same whatever the thread count. Only the
/// ramps whose index is `selected` run (a shard; the others are skipped
/// and report no failure). Returns per ramp where it failed, if it did.
pub fn sweep_ramps<S: System + ?Sized>(
    system: &S,
    parameters: &[f64],
    index: usize,
    ramps: &[Ramp],
    settings: &SweepSettings,
    selected: &(dyn Fn(usize) -> bool + Sync),
    on_point: &mut dyn FnMut(usize, &SweepPoint),
) -> Vec<Option<(f64, OdeError)>> {
    use rayon::prelude::*;
    // `None` marks the end of a ramp.
    let (sender, receiver) = std::sync::mpsc::channel::<(usize, Option<SweepPoint>)>();
    std::thread::scope(|scope| {
        let worker = scope.spawn(|| {
            ramps
                .par_iter()
                .enumerate()
                .map_with(sender, |sender, (k, ramp)| {
                    if !selected(k) {
                        let _ = sender.send((k, None));
                        return None;
                    }
                    let failure = sweep(
                        system,
                        parameters,
                        index,
                        &ramp.values,
                        &ramp.start,
                        settings,
                        &mut |point| sender.send((k, Some(point.clone()))).is_ok(),
                    )
                    .err();
                    let _ = sender.send((k, None));
                    failure
                })
                .collect()
        });
        let mut waiting: Vec<Vec<SweepPoint>> = vec![Vec::new(); ramps.len()];
        let mut finished = vec![false; ramps.len()];
        let mut current = 0;
        for (k, point) in receiver {
            match point {
                Some(point) if k == current => on_point(k, &point),
                Some(point) => waiting[k].push(point),
                None => finished[k] = true,
            }
            // Hand on the ramps that are now next in line.
            while current < ramps.len() && finished[current] {
                current += 1;
                if let Some(next) = waiting.get_mut(current) {
                    for point in next.drain(..) {
                        on_point(current, &point);
                    }
                }
            }
        }
        worker.join().expect("sweep workers do not panic")
    })
}

/// The parameter values from `from` to `to` in steps of `step` (its
/// magnitude; the direction follows `to − from`), including both ends when
/// `to − from` is a whole number of steps.
pub fn ramp_values(from: f64, to: f64, step: f64) -> Vec<f64> {
    let span = to - from;
    let count = (span.abs() / step + 1e-9).floor() as usize;
    if count == 0 {
        return vec![from];
    }
    if (count as f64 * step - span.abs()).abs() <= 1e-9 * step {
        // A whole number of steps: divide the span so both ends are exact.
        return (0..=count)
            .map(|k| from + span * (k as f64 / count as f64))
            .collect();
    }
    let sign = if to >= from { 1.0 } else { -1.0 };
    (0..=count).map(|k| from + sign * k as f64 * step).collect()
}
