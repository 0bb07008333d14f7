//! `bifur eq`: continue equilibria in one parameter, with eigenvalues and the
//! HB / LP / BP points along the branch.

use super::common::duration;
use super::common::{
    finite_number, fixed_parameters, load_branch_start, print_special_points, print_unlocated,
    problem_parameter, StepArgs, EQ_STEPS,
};
use super::progress::DelayedProgress;
use super::ranges::parse_range;
use super::{command_line, ProblemArgs, EXIT_PARTIAL};
use anyhow::{anyhow, bail, Context, Result};
use bifur::cont::equilibrium::EquilibriumProblem;
use bifur::cont::{solve_at_fixed_parameter, BranchPoint, ContinuationParams};
use bifur::io::branch::{BranchHeader, BranchKind, BranchStats, BranchWriter};
use bifur::io::recorders::{
    write_equilibrium_branch, EquilibriumRun, EquilibriumSetting, Labelled, RunError,
};
use bifur::ode::integrator::{Integrator, NoObserver};
use bifur::ode::{IntegratorParams, SystemOde};
use bifur::system::System;
use clap::{Args, ValueEnum};
use std::path::PathBuf;

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Direction {
    Up,
    Down,
    Both,
}

#[derive(Args, Debug)]
pub struct EqArgs {
    #[command(flatten)]
    pub problem: ProblemArgs,
    /// The continuation parameter.
    #[arg(long)]
    pub par: String,
    /// Parameter range MIN:MAX (negative values allowed: --range -0.5:0.5).
    #[arg(long, allow_hyphen_values = true)]
    pub range: String,
    /// Which way to go from the starting point.
    #[arg(long, value_enum, default_value_t = Direction::Both)]
    pub direction: Direction,
    #[command(flatten)]
    pub steps: StepArgs,
    /// Output branch file (bifur.branch/1).
    #[arg(short, long, default_value = "eq.json")]
    pub output: PathBuf,
    /// Integrate this long [s] from the initial state at the starting
    /// parameters and start Newton's method where the motion has settled:
    /// the quasi-static position of a vehicle in a curve lies centimetres
    /// from rest, too far for Newton's method from there (thesis §4.1
    /// finds it by time integration).
    #[arg(value_parser = duration, long = "t-transient")]
    pub t_transient: Option<f64>,
    /// Take up the branch of an earlier file (interrupted, killed, or out
    /// of points) after the last point of each run, with the same options;
    /// the output holds the file's points and the new ones.
    #[arg(long, conflicts_with_all = ["from", "t_transient"])]
    pub resume: Option<PathBuf>,
    /// Values of the parameter at which to report user points (UZ),
    /// comma-separated: starts for a branch in another parameter
    /// (`--from`).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, value_parser = finite_number)]
    pub mark: Vec<f64>,
    /// Equilibrium branch file to start from, at its special point
    /// `--point` (a UZ, LP, BP or HB), continuing in `--par` (the file's
    /// parameter or another); the file's other parameter values hold
    /// unless `--set` changes them.
    #[arg(long, requires = "point", conflicts_with = "t_transient")]
    pub from: Option<PathBuf>,
    /// Label of the start point in the `--from` file (e.g. UZ1).
    #[arg(long, requires = "from")]
    pub point: Option<String>,
}

/// The state and parameters at special point `label` of the equilibrium
/// branch `path`, set on `problem` (the file's fixed parameters, the
/// point's value, then `--set`).
fn start_from_file(
    problem: &mut bifur::problem::Problem,
    args: &EqArgs,
    path: &std::path::Path,
    label: &str,
) -> Result<Vec<f64>> {
    let branch = load_branch_start(problem, &args.problem, path, label)?;
    if branch.kind != BranchKind::Equilibrium {
        bail!(
            "{}: a branch of periodic orbits; eq starts from points of equilibrium branches (bifur eq)",
            path.display()
        );
    }
    Ok(branch.special(label, path)?.state.clone())
}

/// The state after integrating `duration` [s] from `x0` at `parameters`.
fn settled_state(
    system: &dyn System,
    parameters: &[f64],
    x0: &[f64],
    duration: f64,
) -> Result<Vec<f64>> {
    if !(duration.is_finite() && duration > 0.0) {
        bail!("--t-transient {duration}: must be a positive time [s]");
    }
    let ode = SystemOde::new(system, parameters);
    let mut integrator = Integrator::new(IntegratorParams::default(), x0.len())?;
    let outcome = integrator
        .integrate(&ode, 0.0, x0, duration, &mut NoObserver)
        .map_err(|e| anyhow!("--t-transient: {}", e.describe(system.state_names())))?;
    Ok(outcome.x)
}

/// Seconds of simulation at a time, and at most, that `eq` spends on its
/// own looking for a start when Newton's method does not converge from the
/// initial state (a vehicle's quasi-static position in a curve settles in
/// about a second; KERF in its 600 m curve: 2 s).
const SETTLING_CHUNK: f64 = 1.0;
const SETTLING_LIMIT: f64 = 20.0;

/// Where the branch starts when the problem's own value of the parameter
/// gives no equilibrium, neither from the initial state nor from where a
/// simulation settles (a vehicle in a curve above its nonlinear critical
/// speed hunts and climbs the flange in the transient): the first of the
/// range's ends and quarter points, nearest the problem's value first,
/// where one does. Returns the state and the parameter value, or `None`.
fn start_elsewhere(
    system: &dyn System,
    parameters: &[f64],
    index: usize,
    initial: &[f64],
    params: &ContinuationParams,
) -> Option<(Vec<f64>, f64)> {
    let (low, high, p0) = (
        params.parameter_min,
        params.parameter_max,
        parameters[index],
    );
    let mut candidates: Vec<f64> = (0..=4)
        .map(|k| low + (high - low) * k as f64 / 4.0)
        .filter(|q| (q - p0).abs() > 1e-9 * (1.0 + p0.abs()))
        .collect();
    candidates.sort_by(|a, b| (a - p0).abs().total_cmp(&(b - p0).abs()));
    candidates.into_iter().find_map(|q| {
        let mut at = parameters.to_vec();
        at[index] = q;
        system.check_parameters(&at).ok()?;
        let (state, _) = settled_start(system, &at, index, initial, params)?;
        Some((state, q))
    })
}

/// Where Newton's method starts at `parameters`, and the time simulated to
/// reach it: the initial state (0 s) when Newton converges from it;
/// otherwise the state after simulating one more second at a time (up to
/// [`SETTLING_LIMIT`]) until it does — a stable equilibrium far from the
/// initial state, as in a curve; `None` when nothing converges.
fn settled_start(
    system: &dyn System,
    parameters: &[f64],
    index: usize,
    initial: &[f64],
    params: &ContinuationParams,
) -> Option<(Vec<f64>, f64)> {
    let converges = |state: &[f64]| {
        let mut problem = EquilibriumProblem::new(system, parameters.to_vec(), index);
        let mut guess = state.to_vec();
        guess.push(parameters[index]);
        solve_at_fixed_parameter(&mut problem, &guess, params).is_ok()
    };
    if converges(initial) {
        return Some((initial.to_vec(), 0.0));
    }
    let mut state = initial.to_vec();
    let mut time = 0.0;
    while time < SETTLING_LIMIT {
        state = settled_state(system, parameters, &state, SETTLING_CHUNK).ok()?;
        time += SETTLING_CHUNK;
        if converges(&state) {
            return Some((state, time));
        }
    }
    None
}

/// The state and parameter value a new branch starts from: where Newton
/// converges at the problem's value ([`settled_start`], said when it
/// simulated); else, with both directions (the branch may then start
/// anywhere in the range and still cover it), where the range has an
/// equilibrium ([`start_elsewhere`], said); else the initial state, whose
/// branch then fails with Newton's own error.
fn fresh_start(
    args: &EqArgs,
    system: &dyn System,
    parameters: &[f64],
    index: usize,
    initial: &[f64],
    params: &ContinuationParams,
) -> (Vec<f64>, f64) {
    let p0 = parameters[index];
    if let Some((state, time)) = settled_start(system, parameters, index, initial, params) {
        if time > 0.0 {
            println!(
                "Newton's method did not converge from the initial state; it started \
                 from the state after {time:.0} s of simulation (--t-transient to choose)"
            );
        }
        return (state, p0);
    }
    if matches!(args.direction, Direction::Both) {
        if let Some((state, q)) = start_elsewhere(system, parameters, index, initial, params) {
            println!(
                "no equilibrium found at {} = {p0} (from the initial state, nor after \
                 simulating {SETTLING_LIMIT:.0} s); the branch starts at {} = {q}, where one was",
                args.par, args.par
            );
            return (state, q);
        }
    }
    (initial.to_vec(), p0)
}

/// Each special point, and the lowest Hopf point as the linear critical
/// value.
fn print_critical_values(args: &EqArgs, labels: &[Labelled]) {
    for l in labels {
        match l.omega {
            Some(w) => println!(
                "  {}: {} = {:.10} (omega = {w:.8}, period {:.8}){}",
                l.label,
                args.par,
                l.parameter,
                2.0 * std::f64::consts::PI / w,
                l.mode
                    .as_ref()
                    .map(|m| format!("; mode: {m}"))
                    .unwrap_or_default()
            ),
            None => println!("  {}: {} = {:.10}", l.label, args.par, l.parameter),
        }
    }
    let hopf = labels.iter().filter(|l| l.label.starts_with("HB"));
    match hopf.min_by(|a, b| a.parameter.total_cmp(&b.parameter)) {
        Some(l) => println!(
            "linear critical value of {} (lowest Hopf point, {}): {:.10}",
            args.par, l.label, l.parameter
        ),
        None => println!("no Hopf point in {} = {}", args.par, args.range),
    }
    print_special_points(labels);
}

pub fn run(args: EqArgs) -> Result<i32> {
    let mut problem = args.problem.load_autonomous("eq")?;
    let earlier = match &args.resume {
        Some(path) => super::resume::read_resumed_equilibria(path, &mut problem, &args.par)?,
        None => Vec::new(),
    };
    let from_file = match (&args.from, &args.point) {
        (Some(path), Some(label)) => Some(start_from_file(&mut problem, &args, path, label)?),
        _ => None,
    };
    let system = problem.system.as_ref();
    let index = problem_parameter(&problem, &args.par)?;
    let (low, high) = parse_range(&args.range, "--range")?;
    let parameters = problem.parameters.clone();
    let p0 = parameters[index];
    if p0 < low || p0 > high {
        match (&args.from, &args.point) {
            (Some(path), Some(label)) => bail!(
                "{}: at point {label}, {} = {p0}, outside --range {}",
                path.display(),
                args.par,
                args.range
            ),
            _ => bail!(
                "the starting value {} = {p0} lies outside --range {}; set it with --set {}=VALUE",
                args.par,
                args.range,
                args.par
            ),
        }
    }
    // The states weighed in the model's state scale, as for `continue`.
    let state_weight = system.arclength_scale().powi(-2);
    let params = args
        .steps
        .params(EQ_STEPS, (low, high), 1e-9, state_weight)?;
    let header = BranchHeader::new(
        BranchKind::Equilibrium,
        &problem,
        &args.par,
        fixed_parameters(system, &parameters, &[index]),
        system.state_names(),
        command_line(),
    );
    let mut writer = BranchWriter::create(&args.output, &header)
        .with_context(|| format!("cannot write {}", args.output.display()))?;
    // --from conflicts with --t-transient and --resume.
    let (mut guess, start) = match (from_file, args.t_transient) {
        (Some(state), _) => (state, p0),
        (None, Some(t)) => (
            settled_state(system, &parameters, &problem.initial_state, t)?,
            p0,
        ),
        (None, None) if earlier.is_empty() => fresh_start(
            &args,
            system,
            &parameters,
            index,
            &problem.initial_state,
            &params,
        ),
        (None, None) => (problem.initial_state.clone(), p0),
    };
    guess.push(start);
    let directions: &[f64] = match args.direction {
        Direction::Up => &[1.0],
        Direction::Down => &[-1.0],
        Direction::Both => &[-1.0, 1.0],
    };
    let mut progress = DelayedProgress::new("eq", params.max_points as f64);
    let mut on_progress = |index: usize, point: &BranchPoint| {
        progress.branch_point("points", index, point);
    };
    let setting = EquilibriumSetting {
        system,
        parameters: &parameters,
        index,
        marks: &args.mark,
    };
    let run = write_equilibrium_branch(
        &setting,
        &guess,
        directions,
        &params,
        &earlier,
        &mut writer,
        &mut on_progress,
    )
    .map_err(|e| match e {
        RunError::Continuation(e) => anyhow!(
            "no equilibrium near the initial state at {} = {p0}: {e}{}",
            args.par,
            if args.t_transient.is_none() {
                " (--t-transient T starts Newton's method where a simulation of T seconds settles, e.g. a vehicle's quasi-static position in a curve)"
            } else {
                ""
            }
        ),
        write => write.into(),
    })?;
    progress.finish();
    let EquilibriumRun {
        labels,
        points: points_written,
        newton_iterations,
        stops,
        failed,
        unlocated,
    } = run;
    let stats = BranchStats {
        points: Some(points_written),
        newton_iterations: Some(newton_iterations),
        ..Default::default()
    };
    writer.finish(&stops.join("; "), !failed, &stats)?;
    println!(
        "{points_written} equilibria written to {}",
        args.output.display()
    );
    for stop in &stops {
        println!("  {stop}");
    }
    print_unlocated(&unlocated);
    print_critical_values(&args, &labels);
    Ok(if failed { EXIT_PARTIAL } else { 0 })
}
