//! `bifur simulate`: integrate a problem in time and write the series.

use super::common::finite_number;
use super::common::IntegratorArgs;
use super::progress::DelayedProgress;
use super::{command_line, ProblemArgs, EXIT_PARTIAL};
use anyhow::{bail, Context, Result};
use bifur::io::series::{SeriesHeader, SeriesWriter};
use bifur::ode::{Control, Integrator, Step, StepObserver, SystemOde};
use bifur::problem::Problem;
use clap::Args;
use std::path::PathBuf;
use std::sync::atomic::Ordering;

#[derive(Args, Debug)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub problem: ProblemArgs,
    /// End time [s].
    #[arg(value_parser = finite_number, long = "t-end", value_name = "T", allow_hyphen_values = true)]
    pub t_end: f64,
    /// Start time [s].
    #[arg(value_parser = finite_number, long = "t-start", default_value_t = 0.0, allow_hyphen_values = true)]
    pub t_start: f64,
    #[command(flatten)]
    pub integrator: IntegratorArgs,
    /// Output interval [s]: rows at t_start + k·dt from the dense output.
    /// Without it, one row per accepted step.
    #[arg(value_parser = finite_number, long)]
    pub dt: Option<f64>,
    /// Columns to write, comma-separated states or outputs (default all; a
    /// beam track has over a thousand modal states).
    #[arg(long, value_delimiter = ',')]
    pub columns: Option<Vec<String>>,
    /// Output file: .json (bifur.series/1) or .csv. Without it only the final
    /// state is printed.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
}

/// Writes rows (every step, or sampled every `dt`) and drives the progress bar.
struct Recorder<'a> {
    writer: Option<&'a mut SeriesWriter>,
    /// The states followed by the system's outputs, for one row.
    row: RowBuilder<'a>,
    dt: Option<f64>,
    next_sample: f64,
    t_start: f64,
    t_end: f64,
    sample: Vec<f64>,
    progress: DelayedProgress,
    steps: usize,
    io_error: Option<std::io::Error>,
    /// Without --dt a row per step: the most rows the size limit allows
    /// (`None` with --force or --dt), and the time at which it was reached.
    row_limit: Option<usize>,
    limit_reached: Option<f64>,
}

/// The largest series written without --force [GiB] (docs/cli.md):
/// 1, or the value of `BIFUR_SERIES_LIMIT_GIB`.
fn series_limit_gib() -> f64 {
    std::env::var("BIFUR_SERIES_LIMIT_GIB")
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
        .filter(|v| *v > 0.0)
        .unwrap_or(1.0)
}

/// A row of a series: the state, then the system's outputs (see
/// [`bifur::system::System::outputs`]).
struct RowBuilder<'a> {
    system: &'a dyn bifur::system::System,
    parameters: &'a [f64],
    row: Vec<f64>,
    /// The columns written, as indices into `row`.
    columns: Vec<usize>,
    written: Vec<f64>,
}

impl RowBuilder<'_> {
    fn of(&mut self, t: f64, x: &[f64]) -> &[f64] {
        let n = x.len();
        self.row[..n].copy_from_slice(x);
        self.system
            .outputs(t, x, self.parameters, &mut self.row[n..]);
        self.written.clear();
        self.written
            .extend(self.columns.iter().map(|&k| self.row[k]));
        &self.written
    }
}

impl StepObserver for Recorder<'_> {
    fn wants_dense_output(&self) -> bool {
        self.dt.is_some() && self.writer.is_some()
    }

    fn on_step(&mut self, step: &Step<'_>) -> Control {
        self.steps += 1;
        if let Some(writer) = self.writer.as_deref_mut() {
            if self.dt.is_none() && self.row_limit.is_some_and(|limit| self.steps > limit) {
                self.limit_reached = Some(step.t_old);
                return Control::Stop;
            }
            let result = match self.dt {
                None => writer.write_row(step.t_new, self.row.of(step.t_new, step.x_new)),
                Some(dt) => {
                    let forward = self.t_end >= self.t_start;
                    let mut result = Ok(());
                    while result.is_ok()
                        && (if forward {
                            self.next_sample <= step.t_new
                        } else {
                            self.next_sample >= step.t_new
                        })
                    {
                        step.interpolate(self.next_sample, &mut self.sample);
                        let row = self.row.of(self.next_sample, &self.sample);
                        result = writer.write_row(self.next_sample, row);
                        let k = ((self.next_sample - self.t_start) / dt).round() + 1.0;
                        self.next_sample = self.t_start + if forward { k * dt } else { -k * dt };
                    }
                    result
                }
            };
            if let Err(e) = result {
                self.io_error = Some(e);
                return Control::Stop;
            }
        }
        if self.steps.is_multiple_of(64) {
            let (t, t0) = (step.t_new, self.t_start);
            self.progress
                .update((t - t0).abs(), || format!("t = {t:.4}"));
        }
        if bifur::util::interrupted() {
            return Control::Stop;
        }
        Control::Continue
    }
}

/// The columns `--columns` asks for, among the states and outputs `all`.
fn chosen_columns(args: &SimulateArgs, problem: &Problem, all: &[String]) -> Result<Vec<usize>> {
    Ok(match &args.columns {
        None => (0..all.len()).collect(),
        Some(chosen) => chosen
            .iter()
            .map(|name| {
                all.iter().position(|c| c == name.trim()).ok_or_else(|| {
                    anyhow::anyhow!(
                        "--columns: '{name}' is not a state or output of {} (e.g. {})",
                        problem.name,
                        all.iter().take(4).cloned().collect::<Vec<_>>().join(", ")
                    )
                })
            })
            .collect::<Result<_>>()?,
    })
}

/// The series file (`-o`), with its first row written.
fn series_writer(
    args: &SimulateArgs,
    problem: &Problem,
    column_names: Vec<String>,
    row: &mut RowBuilder,
) -> Result<Option<SeriesWriter>> {
    let system = problem.system.as_ref();
    Ok(match &args.output {
        Some(path) => {
            let units = std::iter::once(("t".to_string(), "s".to_string()))
                .chain(
                    column_names
                        .iter()
                        .filter_map(|c| problem.unit(c).map(|u| (c.clone(), u.to_string()))),
                )
                .collect();
            let header = SeriesHeader {
                problem: problem.name.clone(),
                command: command_line(),
                states: column_names,
                parameters: system
                    .parameter_names()
                    .iter()
                    .cloned()
                    .zip(problem.parameters.iter().copied())
                    .collect(),
                method: args.integrator.method.to_string(),
                rtol: args.integrator.rtol,
                atol: args.integrator.atol,
                units,
            };
            let mut writer = SeriesWriter::create(path, &header)
                .with_context(|| format!("cannot write {}", path.display()))?;
            writer.write_row(args.t_start, row.of(args.t_start, &problem.initial_state))?;
            Some(writer)
        }
        None => None,
    })
}

/// Close the file and say how the integration ended; the exit code.
/// Say on stderr when most steps were bounded by stability.
fn note_stiffness(stats: &bifur::ode::IntegrationStats) {
    if let Some(t) = stats.switched_to_stiff_at {
        eprintln!(
            "note: from t = {t} the steps were bounded by the explicit method's stability, not by the tolerance: the rest was integrated by the stiff method (rodas4, {} Jacobians)",
            stats.jacobian_evaluations
        );
    } else if stats.looks_stiff() {
        eprintln!(
            "note: the problem looks stiff: {} of the {} steps were bounded by the explicit method's stability, not by the tolerance; {}",
            stats.stiff_steps,
            stats.steps,
            bifur::ode::STIFF_ADVICE
        );
    }
}

fn report(
    args: &SimulateArgs,
    result: Result<bifur::ode::Outcome, bifur::ode::OdeError>,
    writer: Option<&mut SeriesWriter>,
    names: &[String],
) -> Result<i32> {
    match result {
        Ok(outcome) if outcome.stopped_early && bifur::util::interrupted() => {
            if let Some(writer) = writer {
                writer.finish(&outcome.stats, false, Some("interrupted"))?;
            }
            eprintln!("interrupted at t = {}", outcome.t);
            if let Some(path) = &args.output {
                println!("wrote {} (up to the interrupt)", path.display());
            }
            Ok(EXIT_PARTIAL)
        }
        Ok(outcome) => {
            if let Some(writer) = writer {
                writer.finish(&outcome.stats, true, None)?;
            }
            let landings = match outcome.stats.breakpoint_landings {
                0 => String::new(),
                n => format!(", {n} of them retried as steps onto a kink of the right-hand side"),
            };
            println!(
                "t = {} reached in {} steps ({} rejected{landings}, {} RHS evaluations)",
                outcome.t,
                outcome.stats.steps,
                outcome.stats.rejected_steps,
                outcome.stats.rhs_evaluations
            );
            for (name, value) in names.iter().zip(&outcome.x) {
                println!("  {name} = {value:.12e}");
            }
            note_stiffness(&outcome.stats);
            if let Some(path) = &args.output {
                println!("wrote {}", path.display());
            }
            Ok(0)
        }
        Err(error) => {
            let message = error.describe(names);
            match writer {
                Some(writer) => {
                    writer.finish(&Default::default(), false, Some(&message))?;
                    eprintln!("error: {message}");
                    eprintln!(
                        "the series up to the failure is in {}",
                        args.output.as_ref().expect("writer has a path").display()
                    );
                    Ok(EXIT_PARTIAL)
                }
                None => bail!("{message}"),
            }
        }
    }
}

pub fn run(args: SimulateArgs) -> Result<i32> {
    let problem = args.problem.load()?;
    if !args.t_end.is_finite() || args.t_end == args.t_start {
        bail!(
            "--t-end {} must be finite and differ from --t-start {}",
            args.t_end,
            args.t_start
        );
    }
    if let Some(dt) = args.dt {
        if !(dt > 0.0 && dt.is_finite()) {
            bail!("--dt {dt} must be a positive number");
        }
    }
    let params = args.integrator.params()?;
    let system = problem.system.as_ref();
    let n = system.dimension();
    let mut integrator = Integrator::new(params, n)?;
    let names = system.state_names().to_vec();
    let all: Vec<String> = names
        .iter()
        .chain(&system.output_names())
        .cloned()
        .collect();
    let columns = chosen_columns(&args, &problem, &all)?;
    let column_names: Vec<String> = columns.iter().map(|&k| all[k].clone()).collect();
    let width = column_names.len();
    if let (Some(dt), Some(_)) = (args.dt, &args.output) {
        // About 24 bytes per number written (CSV or JSON, e-format).
        let rows = ((args.t_end - args.t_start) / dt).abs();
        super::common::check_work(
            &format!(
                "the series ({rows:.3e} rows of {} columns)",
                column_names.len() + 1
            ),
            rows * (column_names.len() + 1) as f64 * 24.0 / f64::from(1u32 << 30),
            1.0,
            "GiB",
            "raise --dt, shorten the span or choose --columns",
        )?;
    }
    let mut row = RowBuilder {
        system,
        parameters: &problem.parameters,
        row: vec![0.0; all.len()],
        columns,
        written: Vec::new(),
    };
    let mut writer = series_writer(&args, &problem, column_names, &mut row)?;
    let ode = SystemOde::new(system, &problem.parameters);
    let mut recorder = Recorder {
        writer: writer.as_mut(),
        row,
        dt: args.dt,
        next_sample: args.t_start
            + args
                .dt
                .map_or(0.0, |dt| dt.copysign(args.t_end - args.t_start)),
        t_start: args.t_start,
        t_end: args.t_end,
        sample: vec![0.0; n],
        progress: DelayedProgress::new("simulate", (args.t_end - args.t_start).abs()),
        steps: 0,
        io_error: None,
        // About 24 bytes per number (as the --dt estimate above).
        row_limit: (args.dt.is_none() && !super::common::FORCE.load(Ordering::Relaxed)).then(
            || (series_limit_gib() * f64::from(1u32 << 30) / (24.0 * (width + 1) as f64)) as usize,
        ),
        limit_reached: None,
    };
    let result = integrator.integrate(
        &ode,
        args.t_start,
        &problem.initial_state,
        args.t_end,
        &mut recorder,
    );
    recorder.progress.finish();
    if let Some(e) = recorder.io_error.take() {
        return Err(e).context("writing the series failed");
    }
    let (limit_reached, rows) = (recorder.limit_reached, recorder.steps.saturating_sub(1));
    drop(recorder);
    if let (Some(t), Some(writer), Ok(outcome)) = (limit_reached, writer.as_mut(), &result) {
        let message = format!(
            "the series reached the limit of {} GiB ({rows} rows, one per step) at t = {t}: sample it with --dt, choose --columns, or add --force",
            series_limit_gib()
        );
        writer.finish(&outcome.stats, false, Some(&message))?;
        eprintln!("error: {message}");
        note_stiffness(&outcome.stats);
        return Ok(EXIT_PARTIAL);
    }
    report(&args, result, writer.as_mut(), &names)
}
