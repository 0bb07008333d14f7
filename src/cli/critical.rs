//! `bifur critical`: the linear and nonlinear critical values of one
//! parameter (the speed) over a range of a second one, each value of the
//! second parameter run in parallel; a `bifur.curve/1` file of type
//! `critical`, written as the values finish.

use super::common::{finite_number, parameter_index, StepArgs, EQ_STEPS, STEPS};
use super::progress::DelayedProgress;
use super::ranges::parse_range;
use super::{command_line, ProblemArgs, EXIT_PARTIAL};
use anyhow::{bail, Context, Result};
use bifur::analysis::critical_map::{critical_changes, critical_values_over, CriticalGrid};
use bifur::cont::critical::{CriticalSettings, CriticalValues};
use bifur::cont::periodic::{ShootingSettings, SHOOTING_ATOL, SHOOTING_RTOL};
use bifur::io::curve::{CriticalChange, CriticalRecord, CriticalStats, CurveHeader};
use bifur::io::results::ResultFile;
use bifur::ode::IntegratorParams;
use bifur::system::System;
use clap::Args;

/// An optional name as the JSON the table shows (`"LPC"`, `null`).
fn json(value: &Option<String>) -> String {
    serde_json::to_string(value).unwrap_or_default()
}
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct CriticalArgs {
    #[command(flatten)]
    pub problem: ProblemArgs,
    /// The parameter whose critical values are sought (the speed).
    #[arg(long)]
    pub par: String,
    /// Its range MIN:MAX; equilibria start from the initial state at MIN.
    #[arg(long, allow_hyphen_values = true)]
    pub range: String,
    /// The second parameter.
    #[arg(long)]
    pub par2: String,
    /// Its range MIN:MAX.
    #[arg(long, allow_hyphen_values = true)]
    pub range2: String,
    /// Steps over the second parameter: STEPS + 1 values.
    #[arg(long, default_value_t = 10)]
    pub steps: usize,
    /// The arclength steps and the point budget of every branch, as for
    /// `eq` (the equilibria) and `continue` (the orbits).
    #[command(flatten)]
    pub arclength: StepArgs,
    /// Amplitude of the first orbit off a Hopf, PD or BPC point.
    #[arg(value_parser = finite_number, long, default_value_t = 1e-3)]
    pub amplitude: f64,
    /// Relative tolerance of the shooting integrations (the shooting
    /// default, as for `continue`).
    #[arg(value_parser = finite_number, long, default_value_t = SHOOTING_RTOL)]
    pub rtol: f64,
    /// Absolute tolerance of the shooting integrations.
    #[arg(value_parser = finite_number, long, default_value_t = SHOOTING_ATOL)]
    pub atol: f64,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Output file (bifur.curve/1, type critical).
    /// Compute only shard K of N (`K/N`: every N-th value of the second
    /// parameter, from the K-th) into a self-contained file; `bifur merge`
    /// joins the N files into the whole run's.
    #[arg(long, value_parser = super::common::shard)]
    pub shard: Option<bifur::io::shard::Shard>,
    #[arg(short, long, default_value = "critical.json")]
    pub output: PathBuf,
}

fn record(q: f64, index: usize, values: &Result<CriticalValues, String>) -> CriticalRecord {
    match values {
        Ok(v) => CriticalRecord::Computed {
            index,
            par2: q,
            linear: v.linear,
            nonlinear: v.nonlinear,
            set_by: v.source.as_ref().map(|s| s.kind.clone()),
            branch: v.source.as_ref().map(|s| s.branch.clone()),
            hopf_points: v.hopf_points.clone(),
            branches: v.branches,
            warnings: v.warnings.clone(),
        },
        Err(e) => CriticalRecord::Failed {
            index,
            par2: q,
            error: e.clone(),
        },
    }
}

/// The table `critical` prints: each value of the second parameter with
/// both critical values and what sets the nonlinear one.
fn print_table(
    args: &CriticalArgs,
    results: &[(f64, Result<CriticalValues, String>)],
    changes: &[CriticalChange],
) {
    println!(
        "{:>14} {:>16} {:>16}  set by",
        args.par2,
        format!("linear {}", args.par),
        format!("nonlinear {}", args.par)
    );
    let show = |v: Option<f64>| v.map_or("none".to_string(), |v| format!("{v:.8}"));
    for (q, r) in results {
        match r {
            Ok(v) => println!(
                "{q:>14.6} {:>16} {:>16}  {}",
                show(v.linear),
                show(v.nonlinear),
                v.source
                    .as_ref()
                    .map_or("-".to_string(), |s| format!("{} ({})", s.kind, s.branch))
            ),
            Err(e) => println!("{q:>14.6} failed: {e}"),
        }
        if let Ok(v) = r {
            for w in &v.warnings {
                println!("{:>14}   note: {w}", "");
            }
        }
    }
    for c in changes {
        println!(
            "the nonlinear value changes from {} to {} between {} = {} and {}",
            json(&c.from),
            json(&c.to),
            args.par2,
            c.between[0],
            c.between[1]
        );
    }
}

/// The shooting and continuation settings from the options, checked.
fn critical_settings(
    args: &CriticalArgs,
    system: &dyn System,
    range: (f64, f64),
) -> Result<CriticalSettings> {
    let mut shooting = ShootingSettings::for_system(system);
    shooting.integrator = IntegratorParams {
        rtol: args.rtol,
        atol: args.atol,
        ..shooting.integrator
    };
    shooting.integrator.validate()?;
    // The same defaults as `eq` and `continue`: steps from the range, the
    // states weighed in the model's state scale.
    let state_weight = system.arclength_scale().powi(-2);
    let equilibria = args.arclength.params(EQ_STEPS, range, 1e-9, state_weight)?;
    let orbits = args.arclength.params(STEPS, range, 1e-9, state_weight)?;
    Ok(CriticalSettings {
        range,
        equilibria,
        orbits,
        shooting,
        amplitude: args.amplitude,
    })
}

pub fn run(args: CriticalArgs) -> Result<i32> {
    let problem = args.problem.load_autonomous("critical")?;
    let system = problem.system.as_ref();
    let first = parameter_index(system, &args.par, "--par")?;
    let second = parameter_index(system, &args.par2, "--par2")?;
    if first == second {
        bail!("--par and --par2 are both '{}'", args.par);
    }
    let range = parse_range(&args.range, "--range")?;
    let (low2, high2) = parse_range(&args.range2, "--range2")?;
    if args.steps == 0 || args.steps > 100_000 {
        bail!("--steps {}: must lie in 1..=100000", args.steps);
    }
    if args.amplitude.is_nan() || args.amplitude <= 0.0 {
        bail!("--amplitude {}: must be positive", args.amplitude);
    }
    let values: Vec<f64> = (0..=args.steps)
        .map(|k| low2 + (high2 - low2) * k as f64 / args.steps as f64)
        .collect();
    let settings = critical_settings(&args, system, range)?;
    let mut header = CurveHeader::new(
        &problem.name,
        command_line(),
        "critical",
        [args.par.clone(), args.par2.clone()],
        system.state_names(),
        super::common::fixed_parameters(system, &problem.parameters, &[first, second]),
    );
    header.units = problem.unit_map();
    header.values = Some(values.clone());
    header.range = Some([range.0, range.1]);
    header.shard = args.shard.map(|shard| bifur::io::shard::Shard {
        items: values.len(),
        ..shard
    });
    let shard = args.shard;
    let selected = |i: usize| bifur::io::shard::owned(shard, i);
    let computed = bifur::io::shard::owned_count(shard, values.len());
    let mut file = ResultFile::create(&args.output, &header, "points")
        .with_context(|| format!("cannot write {}", args.output.display()))?;
    let threads = super::common::worker_threads(args.threads);
    let mut progress = DelayedProgress::new("critical", computed as f64);
    let mut write_error = None;
    let started = std::time::Instant::now();
    let mut done = 0;
    let mut on_value = |i: usize, q: f64, result: &Result<CriticalValues, String>| {
        if let Err(e) = file.push(&record(q, i, result)) {
            write_error = Some(e);
            return false;
        }
        done += 1;
        progress.update(done as f64, || {
            format!("{done}/{computed} values of {}", args.par2)
        });
        true
    };
    let grid = CriticalGrid {
        parameters: &problem.parameters,
        first,
        second,
        values: &values,
        initial_state: &problem.initial_state,
        selected: Some(&selected),
    };
    let results = critical_values_over(system, &grid, &settings, threads, &mut on_value)?;
    progress.finish();
    if let Some(e) = write_error {
        return Err(e).with_context(|| format!("writing {} failed", args.output.display()));
    }
    let changes: Vec<CriticalChange> = critical_changes(&results)
        .into_iter()
        .map(CriticalChange::from)
        .collect();
    file.set_trailer("changes", &changes)?;
    let failed = results.iter().filter(|(_, r)| r.is_err()).count();
    let seconds = started.elapsed().as_secs_f64();
    // Interrupted, the values are from the parts of their branches traced
    // (their records say which): the file is not complete.
    let interrupted = bifur::util::interrupted();
    let stop_reason = if interrupted {
        "interrupted".to_string()
    } else {
        bifur::io::curve::critical_stop_reason(failed)
    };
    file.finish(
        &stop_reason,
        failed == 0 && !interrupted,
        &CriticalStats {
            values: results.len(),
            failed,
            seconds,
            threads,
        },
    )?;
    print_table(&args, &results, &changes);
    println!("wrote {} ({seconds:.2} s)", args.output.display());
    Ok(if failed == 0 && !interrupted {
        0
    } else {
        EXIT_PARTIAL
    })
}
