//! Observers that write a traced branch to its file as it is computed:
//! each point and special point becomes a typed record of
//! [`super::branch`]. What to show the user meanwhile (a progress bar) is
//! the caller's: it receives every point through `on_progress`.

use super::branch::{
    BranchWriter, EquilibriumPoint, EquilibriumSpecial, Orbit, OrbitPoint, OrbitSpecial,
    SpecialFields,
};
use crate::cont::mode_shares::{describe_shares, mode_shares};
use crate::cont::periodic::{orbit_profile, OrbitSymmetry};
use crate::cont::{BranchPoint, ContinuationObserver, SpecialPoint};
use crate::field::UniqueMap;
use crate::linalg::Complex;
use crate::ode::IntegratorParams;
use crate::system::System;

/// A located special point as the run reports it: its label, parameter
/// value and stability.
#[derive(Clone, Debug, PartialEq)]
pub struct Labelled {
    /// The label (`HB1`).
    pub label: String,
    /// The parameter value.
    pub parameter: f64,
    /// The stability of the point.
    pub stable: bool,
    /// The point's index on the branch (the point after which it lies).
    pub index: usize,
    /// The Hopf frequency [rad/s], for Hopf points.
    pub omega: Option<f64>,
    /// Hopf points: the state groups that move in the critical mode, with
    /// their shares (`kerf 41 %, ws1 38 %`).
    pub mode: Option<String>,
}

/// The smallest share of a mode that a Hopf point's description names.
const MODE_SHARE_SHOWN: f64 = 0.05;

/// Writes an equilibrium branch: one run of the driver (`run` counts the
/// directions traced from the same start; the second skips its start).
pub struct EquilibriumRecorder<'a> {
    /// The file written.
    pub writer: &'a mut BranchWriter,
    /// The system (for state names and stability).
    pub system: &'a dyn System,
    /// Which direction from the start (0 or 1).
    pub run: usize,
    /// Points written by earlier runs.
    pub offset: usize,
    /// Called after each point is written.
    pub on_progress: &'a mut dyn FnMut(usize, &BranchPoint),
    /// The special points written.
    pub labels: Vec<Labelled>,
    /// A failure to write, which stops the run.
    pub error: Option<std::io::Error>,
    /// User-point values to report at the start itself, where no step
    /// crosses them (the first run of a fresh branch; empty otherwise).
    pub marks_at_start: Vec<f64>,
}

impl EquilibriumRecorder<'_> {
    /// A user point (UZ) at the start for each of [`Self::marks_at_start`]
    /// that the start's parameter equals (to 1e-12 relative).
    fn user_points_at_start(&mut self, point: &BranchPoint) {
        let p = point.parameter();
        let marks = std::mem::take(&mut self.marks_at_start);
        for mark in marks
            .iter()
            .filter(|m| (*m - p).abs() <= 1e-12 * p.abs().max(1.0))
        {
            self.on_special(&SpecialPoint {
                kind: crate::cont::SpecialKind::UserPoint,
                point: point.clone(),
                after_index: 0,
                bracket: (*mark, *mark),
                data: crate::cont::driver::SpecialData::None,
            });
        }
    }
}

impl ContinuationObserver for EquilibriumRecorder<'_> {
    fn on_point(&mut self, index: usize, point: &BranchPoint) -> bool {
        if self.run > 0 && index == 0 {
            return true;
        }
        let n = self.system.dimension();
        let x = &point.y[..n];
        let record = EquilibriumPoint {
            index: self.offset + index,
            run: self.run,
            par: point.parameter(),
            state: x.to_vec(),
            norm: x.iter().map(|v| v * v).sum::<f64>().sqrt(),
            stable: point.analysis.stable,
            eigenvalues: point.analysis.spectrum.clone(),
            newton_iterations: point.newton_iterations,
        };
        if let Err(e) = self.writer.push_point(&record) {
            self.error = Some(e);
            return false;
        }
        if index == 0 {
            self.user_points_at_start(point);
        }
        (self.on_progress)(index, point);
        true
    }

    fn on_special(&mut self, special: &SpecialPoint) {
        let n = self.system.dimension();
        let mut record = EquilibriumSpecial {
            index: self.offset + special.after_index,
            run: self.run,
            par: special.point.parameter(),
            state: special.point.y[..n].to_vec(),
            bracket: [special.bracket.0, special.bracket.1],
            eigenvalues: special.point.analysis.spectrum.clone(),
            mode_shares: None,
            data: SpecialFields::from(&special.data),
        };
        let mut mode = None;
        if let (Some(re), Some(im)) = (&record.data.eigenvector_re, &record.data.eigenvector_im) {
            let shares = mode_shares(self.system.state_names(), re, im);
            if !shares.is_empty() {
                mode = Some(describe_shares(&shares, MODE_SHARE_SHOWN));
                record.mode_shares = Some(UniqueMap(shares));
            }
        }
        let (index, omega) = (record.index, record.data.omega);
        record_special(
            self.writer,
            &mut self.labels,
            &mut self.error,
            special,
            &record,
            LabelDetails { index, omega, mode },
        );
    }
}

/// What a special point's label carries besides the point.
struct LabelDetails {
    index: usize,
    omega: Option<f64>,
    mode: Option<String>,
}

/// Write `record` of `special` and keep its label (or the write error).
fn record_special<T: serde::Serialize>(
    writer: &mut BranchWriter,
    labels: &mut Vec<Labelled>,
    error: &mut Option<std::io::Error>,
    special: &SpecialPoint,
    record: &T,
    details: LabelDetails,
) {
    match writer.push_special(special.kind.label(), record) {
        Ok(label) => labels.push(Labelled {
            label,
            parameter: special.point.parameter(),
            stable: special.point.analysis.stable,
            index: details.index,
            omega: details.omega,
            mode: details.mode,
        }),
        Err(e) => *error = Some(e),
    }
}

/// How a periodic branch's orbits are laid out and profiled, for its
/// records.
pub struct OrbitLayout<'a> {
    /// The system (for state names and the orbit's profile).
    pub system: &'a dyn System,
    /// The parameter values (the continuation parameter's is replaced by
    /// each point's).
    pub parameters: Vec<f64>,
    /// The continuation parameter's index.
    pub index: usize,
    /// Shooting segments (the period follows the segments' states).
    pub segments: usize,
    /// Whether orbits are solved over half the period.
    pub symmetry: OrbitSymmetry,
    /// The integrator of each orbit's profile (max, min, norm).
    pub profile: IntegratorParams,
}

impl OrbitLayout<'_> {
    /// The record of the orbit at `point` (its profile by one integration
    /// over the period).
    pub fn orbit(&self, point: &BranchPoint) -> Orbit {
        let n = self.system.dimension();
        let x0 = &point.y[..n];
        let period = point.y[self.segments * n];
        let mut p = self.parameters.clone();
        p[self.index] = point.parameter();
        let names = self.system.state_names();
        let by_name = |values: &[f64]| -> UniqueMap<f64> {
            names.iter().cloned().zip(values.iter().copied()).collect()
        };
        let (max, min, norm, profile_error) =
            match orbit_profile(self.system, &p, x0, period, &self.profile) {
                Ok(profile) => (
                    Some(by_name(&profile.max)),
                    Some(by_name(&profile.min)),
                    Some(profile.l2_norm),
                    None,
                ),
                Err(e) => (None, None, None, Some(e.to_string())),
            };
        let (multipliers, half_period_multipliers) = self.multipliers(&point.analysis.spectrum);
        Orbit {
            par: point.parameter(),
            state: x0.to_vec(),
            period,
            max,
            min,
            norm,
            profile_error,
            stable: point.analysis.stable,
            symmetric: self
                .system
                .symmetry()
                .map(|_| self.symmetry == OrbitSymmetry::HalfPeriod),
            multipliers,
            half_period_multipliers,
            // The bound is on the half-period map's eigenvalues, the
            // multipliers' square roots, for a half-period orbit.
            unlisted_multipliers_below: point.analysis.spectrum_bound.map(|bound| {
                if self.symmetry == OrbitSymmetry::HalfPeriod {
                    bound * bound
                } else {
                    bound
                }
            }),
            trivial_multiplier_error: point.analysis.accuracy,
            detection_suspended: !point.analysis.reliable,
        }
    }

    /// The Floquet multipliers from the analysed spectrum: for a
    /// half-period symmetric orbit the spectrum is that of H, whose squares
    /// are the multipliers (both are recorded).
    fn multipliers(&self, spectrum: &[Complex]) -> (Vec<Complex>, Option<Vec<Complex>>) {
        if self.symmetry == OrbitSymmetry::HalfPeriod {
            let squared = spectrum
                .iter()
                .map(|z| [z[0] * z[0] - z[1] * z[1], 2.0 * z[0] * z[1]])
                .collect();
            (squared, Some(spectrum.to_vec()))
        } else {
            (spectrum.to_vec(), None)
        }
    }
}

/// Writes a periodic branch, and keeps each orbit's stability for the
/// branch's nonlinear critical value.
pub struct OrbitRecorder<'a> {
    /// The file written.
    pub writer: &'a mut BranchWriter,
    /// How the driver's unknowns map to orbits.
    pub layout: OrbitLayout<'a>,
    /// Called after each point is written.
    pub on_progress: &'a mut dyn FnMut(usize, &BranchPoint),
    /// The special points written.
    pub labels: Vec<Labelled>,
    /// `(parameter, stable)` of every orbit.
    pub stability: Vec<(f64, bool)>,
    /// A failure to write, which stops the run.
    pub error: Option<std::io::Error>,
}

impl ContinuationObserver for OrbitRecorder<'_> {
    fn on_point(&mut self, index: usize, point: &BranchPoint) -> bool {
        let record = OrbitPoint {
            index,
            orbit: self.layout.orbit(point),
            newton_iterations: point.newton_iterations,
        };
        if let Err(e) = self.writer.push_point(&record) {
            self.error = Some(e);
            return false;
        }
        self.stability
            .push((point.parameter(), point.analysis.stable));
        (self.on_progress)(index, point);
        true
    }

    fn on_special(&mut self, special: &SpecialPoint) {
        let record = OrbitSpecial {
            index: special.after_index,
            orbit: self.layout.orbit(&special.point),
            bracket: [special.bracket.0, special.bracket.1],
            data: SpecialFields::from(&special.data),
        };
        let index = special.after_index;
        record_special(
            self.writer,
            &mut self.labels,
            &mut self.error,
            special,
            &record,
            LabelDetails {
                index,
                omega: None,
                mode: None,
            },
        );
    }
}

/// Follow `tracer` to its end, giving `recorder` each event and `keep`
/// the tracer's state after each point (before the point is written, so
/// the file holds both together), for `--resume`.
fn follow_keeping_resume<P, R>(
    mut tracer: crate::cont::BranchTracer<'_, P>,
    recorder: &mut R,
    mut keep: impl FnMut(&mut R, crate::cont::ResumeState),
) -> Result<crate::cont::BranchSummary, crate::cont::ContError>
where
    P: crate::cont::ContinuationProblem + ?Sized,
    R: crate::cont::ContinuationObserver,
{
    use crate::cont::{BranchEvent, ResumeState, StopReason};
    while let Some(event) = tracer.next() {
        match event? {
            BranchEvent::Special(special) => recorder.on_special(&special),
            BranchEvent::Point { index, point } => {
                let state = ResumeState {
                    y: point.y.clone(),
                    tangent: point.tangent.clone(),
                    ds: tracer.step_size(),
                    points: index + 1,
                    run: None,
                    ended: None,
                };
                keep(recorder, state);
                if !recorder.on_point(index, &point) {
                    tracer.end(StopReason::Stopped);
                    break;
                }
            }
        }
    }
    Ok(tracer.summary().clone())
}

/// Trace the periodic branch, giving `recorder` each event and the file the
/// tracer's state after each point.
fn trace_recorded<S: System + ?Sized>(
    problem: &mut crate::cont::periodic::PeriodicOrbitProblem<'_, S>,
    start: &OrbitBranchStart<'_>,
    params: &crate::cont::ContinuationParams,
    recorder: &mut OrbitRecorder<'_>,
) -> Result<crate::cont::BranchSummary, crate::cont::ContError> {
    use crate::cont::BranchTracer;
    let tracer = match start {
        OrbitBranchStart::Fresh(start) => BranchTracer::start(
            problem,
            &start.guess,
            &start.constraint,
            &start.orientation,
            params,
        )?,
        OrbitBranchStart::Resume { state, .. } => BranchTracer::resume(problem, state, params)?,
    };
    follow_keeping_resume(tracer, recorder, |recorder, state| {
        if let Err(e) = recorder.writer.set_resume(&state) {
            recorder.error = Some(e);
        }
    })
}

/// Why a traced branch could not be written.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The first point did not converge (or a point could not be
    /// analysed).
    #[error("{0}")]
    Continuation(#[from] crate::cont::ContError),
    /// The file could not be written.
    #[error("writing the branch file failed: {0}")]
    Write(#[from] std::io::Error),
}

/// How an equilibrium branch run ended.
#[derive(Clone, Debug, Default)]
pub struct EquilibriumRun {
    /// The special points written.
    pub labels: Vec<Labelled>,
    /// Points written.
    pub points: usize,
    /// Newton iterations over the branch.
    pub newton_iterations: usize,
    /// How each direction ended, `up: …` or `down: …`.
    pub stops: Vec<String>,
    /// True when a direction ended by failure.
    pub failed: bool,
    /// Special points bracketed but not located, over both directions.
    pub unlocated: Vec<crate::cont::Unlocated>,
}

/// What an equilibrium branch is traced in: the system, its parameters
/// and the index of the continued one.
pub struct EquilibriumSetting<'a> {
    /// The system.
    pub system: &'a dyn System,
    /// All parameter values.
    pub parameters: &'a [f64],
    /// Index of the continued parameter.
    pub index: usize,
    /// Values of the continued parameter at which to report user points (UZ).
    pub marks: &'a [f64],
}

/// What an earlier file of an equilibrium branch holds of one run, for
/// `eq --resume`: the tracer's state after its last point and its records.
#[derive(Clone, Debug)]
pub struct EarlierRun {
    /// The tracer's state after the run's last point (and how it ended).
    pub state: crate::cont::ResumeState,
    /// The run's point records, in order.
    pub points: Vec<serde_json::Value>,
    /// The run's special-point records, in order.
    pub special: Vec<serde_json::Value>,
    /// Points the earlier file wrote before this run (its records'
    /// indices count from there).
    pub offset: usize,
}

/// Write an earlier run's records again, their indices shifted to start
/// at `offset` as they would in an uninterrupted file; the special points
/// are labelled anew in order (so HB2 stays HB2).
fn replay_run(
    writer: &mut BranchWriter,
    earlier: &EarlierRun,
    offset: usize,
    labels: &mut Vec<Labelled>,
) -> std::io::Result<()> {
    let shifted = |record: &serde_json::Value| {
        let mut record = record.clone();
        if let Some(index) = record["index"].as_u64() {
            record["index"] = (index as usize + offset)
                .saturating_sub(earlier.offset)
                .into();
        }
        record
    };
    let points: Vec<serde_json::Value> = earlier.points.iter().map(shifted).collect();
    let special: Vec<serde_json::Value> = earlier.special.iter().map(shifted).collect();
    let written = writer.replay(&points, &special)?;
    labels.extend(
        written
            .into_iter()
            .zip(&special)
            .map(|(label, record)| Labelled {
                label,
                parameter: record["par"].as_f64().unwrap_or(f64::NAN),
                stable: record["stable"].as_bool().unwrap_or(false),
                index: record["index"].as_u64().unwrap_or(0) as usize,
                omega: record["omega"].as_f64(),
                mode: record["mode_shares"].as_object().map(|shares| {
                    let shares: Vec<(String, f64)> = shares
                        .iter()
                        .map(|(k, v)| (k.clone(), v.as_f64().unwrap_or(0.0)))
                        .collect();
                    describe_shares(&shares, MODE_SHARE_SHOWN)
                }),
            }),
    );
    Ok(())
}

/// The equilibria from `guess` (states and parameter), traced in each of
/// `directions` (+1 up, −1 down) and written to `writer`; the start is
/// written once. `on_progress` sees every point. `earlier` holds, by run,
/// what an earlier file of the same branch computed (`eq --resume`): such
/// a run is written again and taken up after its last point unless it had
/// reached its end. The file keeps each run's tracer state after every
/// point (`resume`, a list by run).
pub fn write_equilibrium_branch(
    setting: &EquilibriumSetting,
    guess: &[f64],
    directions: &[f64],
    params: &crate::cont::ContinuationParams,
    earlier: &[EarlierRun],
    writer: &mut BranchWriter,
    on_progress: &mut dyn FnMut(usize, &BranchPoint),
) -> Result<EquilibriumRun, RunError> {
    use crate::cont::{BranchTracer, ResumeState, RunEnd, StopReason};
    let system = setting.system;
    let n = system.dimension();
    let mut constraint = vec![0.0; n + 1];
    constraint[n] = 1.0;
    let mut outcome = EquilibriumRun::default();
    // By run; `None` until the run's first point.
    let mut states: Vec<Option<ResumeState>> = Vec::new();
    for (run, direction) in directions.iter().enumerate() {
        let way = if *direction > 0.0 { "up" } else { "down" };
        let orientation: Vec<f64> = constraint.iter().map(|c| c * direction).collect();
        let mut recorder = EquilibriumRecorder {
            writer: &mut *writer,
            system,
            run,
            offset: outcome.points,
            on_progress: &mut *on_progress,
            labels: Vec::new(),
            error: None,
            marks_at_start: if run == 0 && earlier.is_empty() {
                setting.marks.to_vec()
            } else {
                Vec::new()
            },
        };
        let before = earlier.get(run);
        if let Some(before) = before {
            replay_run(
                recorder.writer,
                before,
                outcome.points,
                &mut recorder.labels,
            )?;
        }
        // A run that had reached its end stays as it was.
        if let Some(end) = before.and_then(|b| b.state.ended.as_ref().filter(|e| !e.resumable)) {
            let before = before.expect("checked");
            states.push(Some(before.state.clone()));
            outcome.labels.append(&mut recorder.labels);
            outcome.points += before.state.points - usize::from(run > 0);
            outcome.failed |= end.failed;
            outcome.stops.push(format!("{way}: {}", end.stop));
            continue;
        }
        let mut problem = crate::cont::equilibrium::EquilibriumProblem::new(
            system,
            setting.parameters.to_vec(),
            setting.index,
        );
        problem.marks = setting.marks.to_vec();
        let tracer = match before {
            Some(before) => BranchTracer::resume(&mut problem, &before.state, params)?,
            None => BranchTracer::start(&mut problem, guess, &constraint, &orientation, params)?,
        };
        states.push(before.map(|before| ResumeState {
            ended: None,
            ..before.state.clone()
        }));
        let summary = follow_keeping_resume(tracer, &mut recorder, |recorder, state| {
            states[run] = Some(ResumeState {
                run: Some(run),
                ..state
            });
            if let Err(e) = recorder.writer.set_resume(&states) {
                recorder.error = Some(e);
            }
        })?;
        let ended = states[run].as_mut().map(|state| &mut state.ended);
        *ended.ok_or_else(|| {
            crate::cont::ContError::Evaluation("a run ended before its first point".into())
        })? = Some(RunEnd {
            stop: summary.stop.to_string(),
            resumable: matches!(
                summary.stop,
                StopReason::MaxPoints | StopReason::Interrupted | StopReason::Stopped
            ),
            failed: summary.stop.is_failure(),
        });
        recorder.writer.set_resume(&states)?;
        if let Some(e) = recorder.error.take() {
            return Err(e.into());
        }
        outcome.labels.append(&mut recorder.labels);
        outcome.points += summary.points - usize::from(run > 0);
        outcome.newton_iterations += summary.newton_iterations;
        outcome.failed |= summary.stop.is_failure();
        outcome.stops.push(format!("{way}: {}", summary.stop));
        outcome.unlocated.extend(summary.unlocated);
    }
    Ok(outcome)
}

/// How a periodic branch run ended.
#[derive(Clone, Debug)]
pub struct OrbitRun {
    /// How the driver ended.
    pub summary: crate::cont::BranchSummary,
    /// The special points written.
    pub labels: Vec<Labelled>,
    /// `(parameter, stable)` of every orbit.
    pub stability: Vec<(f64, bool)>,
}

/// Where a periodic branch begins: a first orbit to correct, or the last
/// point of an earlier file of the same branch (`--resume`), whose labels
/// and stabilities are already written.
pub enum OrbitBranchStart<'a> {
    /// A start from a special point or a simulation.
    Fresh(&'a crate::cont::orbit_start::OrbitStart),
    /// The tracer's state after the last point of an earlier run.
    Resume {
        /// The state the file kept.
        state: crate::cont::ResumeState,
        /// The special points written before.
        labels: Vec<Labelled>,
        /// `(parameter, stable)` of the orbits written before.
        stability: Vec<(f64, bool)>,
    },
}

/// The periodic orbits of `problem` from `start`, traced and written to
/// `writer` point by point (with the tracer's state for `--resume`), the
/// file closed with the stop reason and the cost. When the first orbit
/// fails to converge the error says so and the file is left uncommitted
/// (an existing output keeps its content).
pub fn write_periodic_branch<S: System + ?Sized>(
    problem: &mut crate::cont::periodic::PeriodicOrbitProblem<'_, S>,
    start: OrbitBranchStart<'_>,
    params: &crate::cont::ContinuationParams,
    layout: OrbitLayout,
    writer: &mut BranchWriter,
    on_progress: &mut dyn FnMut(usize, &BranchPoint),
) -> Result<OrbitRun, RunError> {
    let (labels, stability) = match &start {
        OrbitBranchStart::Fresh(_) => (Vec::new(), Vec::new()),
        OrbitBranchStart::Resume {
            labels, stability, ..
        } => (labels.clone(), stability.clone()),
    };
    let mut recorder = OrbitRecorder {
        writer: &mut *writer,
        layout,
        on_progress,
        labels,
        stability,
        error: None,
    };
    let started = std::time::Instant::now();
    let outcome = trace_recorded(problem, &start, params, &mut recorder);
    let (labels, stability, error) = (recorder.labels, recorder.stability, recorder.error);
    if let Some(e) = error {
        return Err(e.into());
    }
    let mut stats = super::branch::BranchStats {
        integration: Some(problem.stats),
        seconds: Some(started.elapsed().as_secs_f64()),
        dense_from: problem.dense_from,
        ..Default::default()
    };
    // A first orbit that did not converge leaves the file uncommitted, so
    // an existing output keeps its content.
    let summary = outcome?;
    stats.points = Some(summary.points);
    stats.newton_iterations = Some(summary.newton_iterations);
    stats.seconds = Some(started.elapsed().as_secs_f64());
    writer.finish(
        &summary.stop.to_string(),
        !summary.stop.is_failure(),
        &stats,
    )?;
    Ok(OrbitRun {
        summary,
        labels,
        stability,
    })
}
