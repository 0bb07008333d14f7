//! `bifur eq`: continue equilibria in one parameter, with eigenvalues and the
//! HB / LP / BP points along the branch.

use super::common::duration;
use super::common::{
    fixed_parameters, print_special_points, problem_parameter, StepArgs, StepDefaults, STEPS,
};
use super::progress::DelayedProgress;
use super::ranges::parse_range;
use super::{command_line, ProblemArgs, EXIT_PARTIAL};
use anyhow::{anyhow, bail, Context, Result};
use bifur::cont::BranchPoint;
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
    #[arg(long)]
    pub resume: Option<PathBuf>,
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

/// Each special point, and the lowest Hopf point as the linear critical
/// value.
fn print_critical_values(args: &EqArgs, labels: &[Labelled]) {
    for l in labels {
        match l.omega {
            Some(w) => println!(
                "  {}: {} = {:.10} (omega = {w:.8}, period {:.8})",
                l.label,
                args.par,
                l.parameter,
                2.0 * std::f64::consts::PI / w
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
    let system = problem.system.as_ref();
    let index = problem_parameter(&problem, &args.par)?;
    let (low, high) = parse_range(&args.range, "--range")?;
    let parameters = problem.parameters.clone();
    let p0 = parameters[index];
    if p0 < low || p0 > high {
        bail!(
            "the starting value {} = {p0} lies outside --range {}; set it with --set {}=VALUE",
            args.par,
            args.range,
            args.par
        );
    }
    let defaults = StepDefaults {
        max_points: 500,
        ..STEPS
    };
    let params = args.steps.params(defaults, (low, high), 1e-9, 1.0)?;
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
    let mut guess = match args.t_transient {
        None => problem.initial_state.clone(),
        Some(t) => settled_state(system, &parameters, &problem.initial_state, t)?,
    };
    guess.push(p0);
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
    print_critical_values(&args, &labels);
    Ok(if failed { EXIT_PARTIAL } else { 0 })
}
