//! Maps over a two-parameter grid (thesis §8.3): the transient response to
//! a disturbance (figs. 8.11–8.14) and the largest real part of the
//! equilibrium's eigenvalues (figs. 8.7, 8.8). Cells are independent and run
//! in parallel; results reach the caller as they finish.

use crate::cont::equilibrium::EquilibriumProblem;
use crate::cont::{solve_at_fixed_parameter, ContError, ContinuationParams};
use crate::linalg::eigenvalues;
use crate::ode::SystemOde;
use crate::ode::{Control, Integrator, IntegratorParams, NoObserver, OdeError, Step, StepObserver};
use crate::system::System;
use faer::Mat;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use thiserror::Error;

/// Settings of a transient map cell.
#[derive(Clone, Debug)]
pub struct TransientSettings {
    /// Added to the start state: `(state, amount)` [state units].
    pub disturbance: Vec<(usize, f64)>,
    /// Time after the disturbance at which the motion is examined [s].
    pub duration: f64,
    /// Length of the examined window `[duration, duration + window]` [s].
    pub window: f64,
    /// Observed states.
    pub observed: Vec<usize>,
    /// Integration settings of each transient run.
    pub integrator: IntegratorParams,
}

struct LargestDisplacement<'a> {
    observed: &'a [usize],
    from: f64,
    largest: Vec<f64>,
    work: Vec<f64>,
}

impl StepObserver for LargestDisplacement<'_> {
    fn wants_dense_output(&self) -> bool {
        true
    }
    fn on_step(&mut self, step: &Step<'_>) -> Control {
        if step.t_new < self.from {
            return Control::Continue;
        }
        // Ends of the step and interior extrema bound |x| over the step.
        for (k, &i) in self.observed.iter().enumerate() {
            let mut m = self.largest[k].max(step.x_new[i].abs());
            if step.t_old >= self.from {
                m = m.max(step.x_old[i].abs());
            }
            if let Some(e) = crate::ode::interior_extremum(step, i, &mut self.work) {
                if e.t >= self.from {
                    m = m.max(e.value.abs());
                }
            }
            self.largest[k] = m;
        }
        Control::Continue
    }
}

/// The largest |x_k| of each observed state over the examined window after
/// disturbing `x_start` [state units].
pub fn transient_response<S: System + ?Sized>(
    system: &S,
    parameters: &[f64],
    x_start: &[f64],
    settings: &TransientSettings,
) -> Result<Vec<f64>, OdeError> {
    let n = system.dimension();
    let mut x = x_start.to_vec();
    for &(i, amount) in &settings.disturbance {
        x[i] += amount;
    }
    let ode = SystemOde::new(system, parameters);
    let mut integrator = Integrator::new(settings.integrator.clone(), n)?;
    let settled = integrator.integrate(&ode, 0.0, &x, settings.duration, &mut NoObserver)?;
    let mut observer = LargestDisplacement {
        observed: &settings.observed,
        from: settings.duration,
        largest: settings
            .observed
            .iter()
            .map(|&i| settled.x[i].abs())
            .collect(),
        work: Vec::new(),
    };
    integrator.integrate(
        &ode,
        settings.duration,
        &settled.x,
        settings.duration + settings.window,
        &mut observer,
    )?;
    Ok(observer.largest)
}

/// Why a grid cell or the grid could not be computed.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum MapError {
    /// The problem has no parameters to map over.
    #[error("the problem has no parameters")]
    NoParameters,
    /// The equilibrium search failed.
    #[error("no equilibrium near the initial state: {0}")]
    NoEquilibrium(ContError),
    /// The eigenvalue solver did not converge.
    #[error("the eigenvalue solver failed")]
    Eigenvalues,
    /// The worker threads could not be started.
    #[error("cannot start {threads} threads: {message}")]
    Threads {
        /// Threads asked for.
        threads: usize,
        /// The system's message.
        message: String,
    },
}

/// The equilibrium at one grid cell and its rightmost eigenvalue.
#[derive(Clone, Debug)]
pub struct EquilibriumStability {
    /// The equilibrium state (state units).
    pub state: Vec<f64>,
    /// `[re, im]` of the eigenvalue with the largest real part [1/s, rad/s].
    pub rightmost: [f64; 2],
}

/// Newton from `guess` for the equilibrium at `parameters`, then the
/// eigenvalue with the largest real part.
pub fn equilibrium_stability<S: System + ?Sized>(
    system: &S,
    parameters: &[f64],
    guess: &[f64],
) -> Result<EquilibriumStability, MapError> {
    let n = system.dimension();
    // The equilibrium problem continues parameter 0; it is held fixed here.
    if parameters.is_empty() {
        return Err(MapError::NoParameters);
    }
    let mut problem = EquilibriumProblem::new(system, parameters.to_vec(), 0);
    let mut y = guess.to_vec();
    y.push(parameters[0]);
    let (solution, jacobian) =
        solve_at_fixed_parameter(&mut problem, &y, &ContinuationParams::default())
            .map_err(MapError::NoEquilibrium)?;
    let jx = Mat::from_fn(n, n, |i, j| jacobian[(i, j)]);
    let spectrum = eigenvalues(&jx).ok_or(MapError::Eigenvalues)?;
    let rightmost = spectrum
        .iter()
        .copied()
        .max_by(|a, b| {
            a[0].total_cmp(&b[0])
                .then(a[1].abs().total_cmp(&b[1].abs()))
        })
        .ok_or(MapError::Eigenvalues)?;
    Ok(EquilibriumStability {
        state: solution[..n].to_vec(),
        rightmost: [rightmost[0], rightmost[1].abs()],
    })
}

/// One finished grid cell: indices into the two value lists and the result.
pub struct GridCell<T> {
    /// Row index of the cell (first parameter).
    pub i: usize,
    /// Column index of the cell (second parameter).
    pub j: usize,
    /// The two parameter values of the cell.
    pub values: (f64, f64),
    /// What the cell's computation gave.
    pub result: T,
}

/// Evaluate `cell(p, q)` on every point of `first × second`, in parallel
/// on `threads` threads (0: one per core); `on_cell` receives the results
/// on the calling thread in grid order (`i` then `j`), each as soon as the
/// cells before it are done (to write files and drive a progress bar), and
/// may stop the rest by returning false. An interrupt
/// ([`crate::util::interrupted`]) stops the rest too. Only the cells whose
/// grid index `i·len(second) + j` is `selected` are computed (a shard of
/// the grid; `&|_| true` for all).
pub fn run_grid<T: Send>(
    first: &[f64],
    second: &[f64],
    threads: usize,
    selected: &(dyn Fn(usize) -> bool + Sync),
    cell: impl Fn(f64, f64) -> T + Sync,
    on_cell: &mut dyn FnMut(GridCell<T>) -> bool,
) -> Result<(), MapError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| MapError::Threads {
            threads,
            message: e.to_string(),
        })?;
    let columns = second.len();
    let jobs: Vec<(usize, usize)> = (0..first.len())
        .flat_map(|i| (0..columns).map(move |j| (i, j)))
        .filter(|&(i, j)| selected(i * columns + j))
        .collect();
    let stop = AtomicBool::new(false);
    let (sender, receiver) = std::sync::mpsc::channel();
    pool.in_place_scope(|scope| {
        let (stop, cell, jobs) = (&stop, &cell, &jobs);
        scope.spawn(move |_| {
            jobs.par_iter().for_each_with(sender, |sender, &(i, j)| {
                if stop.load(Ordering::Relaxed) {
                    return;
                }
                let values = (first[i], second[j]);
                let result = cell(values.0, values.1);
                let _ = sender.send(GridCell {
                    i,
                    j,
                    values,
                    result,
                });
            });
        });
        // The calling thread is not one of the pool's: it collects results
        // while the pool computes them, and hands them on in grid order
        // (row by row), whatever the thread count, so files are the same
        // on 1 and on 2 threads.
        let mut waiting = std::collections::BTreeMap::new();
        let mut next = 0;
        let mut deliver = |finished: GridCell<T>| {
            if !on_cell(finished) {
                stop.store(true, Ordering::Relaxed);
            }
        };
        for finished in receiver {
            waiting.insert(finished.i * columns + finished.j, finished);
            while let Some(ready) = jobs
                .get(next)
                .and_then(|&(i, j)| waiting.remove(&(i * columns + j)))
            {
                deliver(ready);
                next += 1;
            }
            if crate::util::interrupted() {
                stop.store(true, Ordering::Relaxed);
            }
        }
        // After an early stop: what was computed, still in grid order.
        for (_, late) in waiting {
            deliver(late);
        }
    });
    Ok(())
}
