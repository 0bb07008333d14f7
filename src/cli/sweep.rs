//! `bifur sweep`: the thesis's parameter ramp (brute-force bifurcation
//! diagram), written as it goes to a `bifur.sweep/1` file. Several starting
//! states (`--start`) and the reverse ramp (`--both`) run in parallel.

use super::common::{
    disturbances, fixed_parameters, non_negative, observed_states, parameter_index, positive,
    state_amounts, state_index, IntegratorArgs,
};
use super::common::{duration, finite_number};
use super::progress::DelayedProgress;
use super::{command_line, ProblemArgs, EXIT_PARTIAL};
use anyhow::{bail, Context, Result};
use bifur::analysis::sweep::{ramp_values, sweep_ramps, Ramp, SweepPoint, SweepSettings};
use bifur::field::UniqueMap;
use bifur::io::analysis::{
    PointStats, RampRecord, SweepHeader, SweepPointRecord, SweepSettingsRecord,
};
use bifur::io::formats;
use bifur::io::results::ResultFile;
use bifur::io::results::ResultHeader;
use bifur::io::shard::owned;
use bifur::system::System;
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct SweepArgs {
    #[command(flatten)]
    pub problem: ProblemArgs,
    /// The ramped parameter.
    #[arg(long)]
    pub par: String,
    /// First parameter value of the ramp.
    #[arg(value_parser = finite_number, long, allow_hyphen_values = true)]
    pub from: f64,
    /// Last parameter value of the ramp.
    #[arg(value_parser = finite_number, long, allow_hyphen_values = true)]
    pub to: f64,
    /// Parameter step (a magnitude; the ramp runs from --from to --to).
    #[arg(value_parser = finite_number, long, allow_hyphen_values = true)]
    pub step: f64,
    /// Time discarded at each parameter value [s].
    #[arg(value_parser = duration, long, default_value_t = 100.0, allow_hyphen_values = true)]
    pub transient: f64,
    /// Time recorded after the transient [s].
    #[arg(value_parser = duration, long, default_value_t = 20.0, allow_hyphen_values = true)]
    pub record: f64,
    /// Observed states (repeatable or comma-separated; default the first state).
    #[arg(long, value_delimiter = ',')]
    pub observe: Vec<String>,
    /// Added to a state at each new parameter value, STATE=AMOUNT (repeatable):
    /// the small disturbance of a real run, so a ramp cannot sit on an
    /// unstable equilibrium.
    #[arg(
        long = "disturb",
        value_name = "STATE=AMOUNT",
        allow_hyphen_values = true
    )]
    pub disturb: Vec<String>,
    /// A further starting state, NAME=VALUE[,NAME=VALUE...] over the initial
    /// state (repeatable); each start is its own ramp, run in parallel.
    #[arg(
        long = "start",
        value_name = "NAME=VALUE,...",
        allow_hyphen_values = true
    )]
    pub start: Vec<String>,
    /// Also ramp back from --to to --from (from the same starts), in parallel.
    #[arg(long)]
    pub both: bool,
    #[command(flatten)]
    pub integrator: IntegratorArgs,
    /// Run only shard K of N (`K/N`: every N-th ramp, from the K-th) into a
    /// self-contained file; `bifur merge` joins the N files into the whole
    /// sweep's.
    #[arg(long, value_parser = super::common::shard)]
    pub shard: Option<bifur::io::shard::Shard>,
    /// Output file (bifur.sweep/1).
    #[arg(short, long, default_value = "sweep.json")]
    pub output: PathBuf,
}

/// The file's record of one point of ramp `ramp`.
/// The trailer of a sharded sweep with each failed ramp's `[ramp,
/// message]`, which `bifur merge` joins into the whole sweep's stop reason.
pub const RAMP_FAILURES: &str = "ramp_failures";

fn point_record(ramp: usize, point: &SweepPoint, names: &[String]) -> SweepPointRecord {
    let by_name = |lists: &[Vec<f64>]| -> UniqueMap<Vec<f64>> {
        names.iter().cloned().zip(lists.iter().cloned()).collect()
    };
    SweepPointRecord {
        ramp,
        par: point.parameter,
        maxima: by_name(&point.maxima),
        minima: by_name(&point.minima),
        state: point.final_state.clone(),
    }
}

/// The ramps of the sweep: from each start (the initial state, or each
/// `--start`), up and, with `--both`, down again.
fn ramps(args: &SweepArgs, system: &dyn System, initial_state: &[f64]) -> Result<Vec<Ramp>> {
    let mut starts = vec![initial_state.to_vec()];
    for entry in &args.start {
        let mut x = initial_state.to_vec();
        for part in entry.split(',') {
            let (name, value) = super::parse_assignment(part, "--start")?;
            x[state_index(system, name, "--start")?] = value;
        }
        starts.push(x);
    }
    if !args.start.is_empty() {
        // With explicit starts, the plain initial state runs only if no
        // --start was given.
        starts.remove(0);
    }
    let count = (args.to - args.from).abs() / args.step;
    if count > 1e7 {
        bail!(
            "--from {} --to {} --step {}: {count:.3e} values; a ramp takes at most 1e7",
            args.from,
            args.to,
            args.step
        );
    }
    let forward = ramp_values(args.from, args.to, args.step);
    if forward.len() < 2 {
        bail!(
            "--from {} --to {} --step {}: the ramp has fewer than two values",
            args.from,
            args.to,
            args.step
        );
    }
    let mut ramps = Vec::new();
    for start in &starts {
        ramps.push(Ramp {
            values: forward.clone(),
            start: start.clone(),
        });
        if args.both {
            ramps.push(Ramp {
                values: ramp_values(args.to, args.from, args.step),
                start: start.clone(),
            });
        }
    }
    Ok(ramps)
}

/// The sweep file's header.
fn sweep_header(
    args: &SweepArgs,
    problem: &bifur::problem::Problem,
    index: usize,
    ramps: &[Ramp],
    settings: &SweepSettings,
) -> SweepHeader {
    let system = problem.system.as_ref();
    let names = system.state_names();
    let observed_names: Vec<String> = settings
        .observed
        .iter()
        .map(|&i| names[i].clone())
        .collect();
    SweepHeader {
        header: ResultHeader::new(formats::SWEEP, &problem.name, command_line())
            .with_units(problem.unit_map()),
        parameter: args.par.clone(),
        observe: observed_names,
        states: names.to_vec(),
        fixed: fixed_parameters(system, &problem.parameters, &[index]),
        ramps: ramps
            .iter()
            .enumerate()
            .map(|(k, r)| RampRecord {
                ramp: k,
                from: r.values[0],
                to: r.values[r.values.len() - 1],
                step: args.step,
                start: r.start.clone(),
            })
            .collect(),
        settings: SweepSettingsRecord {
            transient: settings.transient,
            record: settings.record,
            disturb: disturbances(names, &settings.disturbance),
            method: args.integrator.method.to_string(),
            rtol: args.integrator.rtol,
            atol: args.integrator.atol,
        },
        shard: args.shard.map(|shard| bifur::io::shard::Shard {
            items: ramps.len(),
            ..shard
        }),
    }
}

/// The sweep's settings from the options, checked.
fn sweep_settings(args: &SweepArgs, system: &dyn System) -> Result<SweepSettings> {
    for (value, option) in [(args.from, "--from"), (args.to, "--to")] {
        if !value.is_finite() {
            bail!("{option} {value}: must be a finite number");
        }
    }
    positive(args.step, "--step")?;
    Ok(SweepSettings {
        transient: non_negative(args.transient, "--transient")?,
        record: positive(args.record, "--record")?,
        observed: observed_states(system, &args.observe, "--observe")?,
        disturbance: state_amounts(system, &args.disturb, "--disturb")?,
        integrator: args.integrator.params()?,
    })
}

pub fn run(args: SweepArgs) -> Result<i32> {
    let problem = args.problem.load()?;
    let system = problem.system.as_ref();
    let index = parameter_index(system, &args.par, "--par")?;
    let settings = sweep_settings(&args, system)?;
    let ramps = ramps(&args, system, &problem.initial_state)?;
    let names = system.state_names();
    let observed_names: Vec<String> = settings
        .observed
        .iter()
        .map(|&i| names[i].clone())
        .collect();
    let header = sweep_header(&args, &problem, index, &ramps, &settings);
    let mut file = ResultFile::create(&args.output, &header, "points")
        .with_context(|| format!("cannot write {}", args.output.display()))?;
    let shard = args.shard;
    let total: usize = ramps
        .iter()
        .enumerate()
        .filter(|(k, _)| owned(shard, *k))
        .map(|(_, r)| r.values.len())
        .sum();
    let started = std::time::Instant::now();
    let mut progress = DelayedProgress::new("sweep", total as f64);
    let mut write_error = None;
    let mut on_point = |k: usize, point: &SweepPoint| {
        if write_error.is_none() {
            write_error = file.push(&point_record(k, point, &observed_names)).err();
        }
        let done = file.len();
        progress.update(done as f64, || {
            format!("{done}/{total}, {} = {:.6}", args.par, point.parameter)
        });
    };
    let failures = sweep_ramps(
        system,
        &problem.parameters,
        index,
        &ramps,
        &settings,
        &|k| owned(shard, k),
        &mut on_point,
    );
    progress.finish();
    if let Some(e) = write_error {
        eprintln!("error: writing {} failed: {e}", args.output.display());
    }
    let failures: Vec<(usize, String)> = failures
        .into_iter()
        .enumerate()
        .filter_map(|(k, f)| {
            f.map(|(p, e)| {
                let message = format!("ramp {k} at {} = {p}: {}", args.par, e.describe(names));
                (k, message)
            })
        })
        .collect();
    if shard.is_some() {
        // For `bifur merge`: each failed ramp's message, by ramp.
        file.set_trailer(RAMP_FAILURES, &failures)?;
    }
    let errors: Vec<String> = failures.into_iter().map(|(_, e)| e).collect();
    let stats = PointStats {
        points: file.len(),
        seconds: Some(started.elapsed().as_secs_f64()),
    };
    let complete = errors.is_empty() && file.len() == total;
    file.finish(
        &bifur::io::analysis::sweep_stop_reason(&errors),
        complete,
        &stats,
    )?;
    println!(
        "{} parameter values in {} ramp(s) written to {} ({:.2} s)",
        file.len(),
        ramps.len(),
        args.output.display(),
        started.elapsed().as_secs_f64()
    );
    for e in &errors {
        eprintln!("error: {e}");
    }
    Ok(if complete { 0 } else { EXIT_PARTIAL })
}
