//! `bifur transient` and `bifur eigmap`: two-parameter grid maps (thesis
//! figs. 8.7–8.8 and 8.11–8.14), cells in parallel, written as they finish
//! to a `bifur.map/1` file.

use super::common::{
    disturbances, fixed_parameters, non_negative, observed_states, parameter_index, positive,
    state_amounts, IntegratorArgs,
};
use super::common::{duration, finite_number};
use super::progress::DelayedProgress;
use super::ranges::parse_range;
use super::{command_line, ProblemArgs, EXIT_PARTIAL};
use anyhow::{anyhow, bail, Context, Result};
use bifur::analysis::maps::{
    equilibrium_stability, run_grid, transient_response, TransientSettings,
};
use bifur::io::analysis::{CellResult, MapCell, MapHeader, MapStats, TransientSettingsRecord};
use bifur::io::formats;
use bifur::io::results::ResultFile;
use bifur::io::results::ResultHeader;
use bifur::io::shard::owned;
use bifur::problem::Problem;
use clap::Args;
use std::path::PathBuf;

/// The two-parameter grid.
#[derive(Args, Debug)]
pub struct GridArgs {
    #[command(flatten)]
    pub problem: ProblemArgs,
    /// First grid parameter (the x axis of the map).
    #[arg(long)]
    pub par: String,
    /// Its range MIN:MAX.
    #[arg(long, allow_hyphen_values = true)]
    pub range: String,
    /// Steps along it: STEPS + 1 values from MIN to MAX.
    #[arg(long, default_value_t = 20)]
    pub steps: usize,
    /// Space the first parameter's values geometrically (a log axis; MIN > 0).
    #[arg(long)]
    pub log: bool,
    /// Second grid parameter (the y axis).
    #[arg(long)]
    pub par2: String,
    /// Its range MIN:MAX.
    #[arg(long, allow_hyphen_values = true)]
    pub range2: String,
    /// Steps along it: STEPS2 + 1 values.
    #[arg(long, default_value_t = 20)]
    pub steps2: usize,
    /// Space the second parameter's values geometrically (a log axis; MIN > 0).
    #[arg(long)]
    pub log2: bool,
    /// Worker threads (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Compute only shard K of N (`K/N`: every N-th cell in grid order,
    /// from the K-th) into a self-contained file; `bifur merge` joins the N
    /// files into the whole map's.
    #[arg(long, value_parser = super::common::shard)]
    pub shard: Option<bifur::io::shard::Shard>,
    /// Output file (bifur.map/1).
    #[arg(short, long, default_value = "map.json")]
    pub output: PathBuf,
}

#[derive(Args, Debug)]
pub struct TransientArgs {
    #[command(flatten)]
    pub grid: GridArgs,
    /// Disturbance of the start state, STATE=AMOUNT (repeatable).
    #[arg(
        long = "disturb",
        value_name = "STATE=AMOUNT",
        allow_hyphen_values = true,
        required = true
    )]
    pub disturb: Vec<String>,
    /// Time after the disturbance at which the motion is examined [s].
    #[arg(value_parser = finite_number, long = "t", default_value_t = 3.0)]
    pub duration: f64,
    /// Length of the examined window after it [s]: the map shows the largest
    /// |state| over [t, t + window].
    #[arg(value_parser = duration, long, default_value_t = 1.0)]
    pub window: f64,
    /// Observed states (comma-separated or repeated; default the first state).
    #[arg(long, value_delimiter = ',')]
    pub observe: Vec<String>,
    #[command(flatten)]
    pub integrator: IntegratorArgs,
}

#[derive(Args, Debug)]
pub struct EigmapArgs {
    #[command(flatten)]
    pub grid: GridArgs,
}

/// Grid values and the file header common to both maps.
struct Grid {
    problem: Problem,
    indices: [usize; 2],
    values: [Vec<f64>; 2],
}

/// STEPS + 1 values over `range`, evenly spaced or (`log`) geometrically.
fn grid_values(range: &str, steps: usize, log: bool, option: &str) -> Result<Vec<f64>> {
    let (low, high) = parse_range(range, option)?;
    if steps == 0 || steps > 10_000 {
        bail!("{option}: the steps must lie in 1..=10000 (got {steps})");
    }
    if log && low <= 0.0 {
        bail!("{option}: a log axis needs MIN > 0 (got {low})");
    }
    Ok((0..=steps)
        .map(|k| {
            let fraction = k as f64 / steps as f64;
            match (log, k) {
                // The ends exactly as given.
                (true, 0) => low,
                (true, k) if k == steps => high,
                (true, _) => low * (high / low).powf(fraction),
                (false, _) => low + (high - low) * fraction,
            }
        })
        .collect())
}

impl GridArgs {
    fn grid(&self) -> Result<Grid> {
        let problem = self.problem.load()?;
        let system = problem.system.as_ref();
        let first = parameter_index(system, &self.par, "--par")?;
        let second = parameter_index(system, &self.par2, "--par2")?;
        if first == second {
            bail!(
                "--par and --par2 are both '{}'; give two different parameters",
                self.par
            );
        }
        Ok(Grid {
            values: [
                grid_values(&self.range, self.steps, self.log, "--range")?,
                grid_values(&self.range2, self.steps2, self.log2, "--range2")?,
            ],
            indices: [first, second],
            problem,
        })
    }

    fn header(&self, grid: &Grid, kind: &str) -> MapHeader {
        let system = grid.problem.system.as_ref();
        MapHeader {
            header: ResultHeader::new(formats::MAP, &grid.problem.name, command_line())
                .with_units(grid.problem.unit_map()),
            kind: kind.into(),
            parameters: [self.par.clone(), self.par2.clone()],
            values: grid.values.clone(),
            log_axes: [self.log, self.log2],
            states: system.state_names().to_vec(),
            fixed: fixed_parameters(system, &grid.problem.parameters, &grid.indices),
            observe: None,
            settings: None,
            shard: self.shard.map(|shard| bifur::io::shard::Shard {
                items: grid.values[0].len() * grid.values[1].len(),
                ..shard
            }),
        }
    }
}

/// Run the grid, writing each cell's record; returns the exit code.
fn write_map(
    args: &GridArgs,
    grid: &Grid,
    header: MapHeader,
    label: &str,
    cell: impl Fn(&[f64]) -> CellResult + Sync,
) -> Result<i32> {
    let mut file = ResultFile::create(&args.output, &header, "points")
        .with_context(|| format!("cannot write {}", args.output.display()))?;
    let cells = grid.values[0].len() * grid.values[1].len();
    let shard = args.shard;
    let total = bifur::io::shard::owned_count(shard, cells);
    let mut progress = DelayedProgress::new(label, total as f64);
    let started = std::time::Instant::now();
    let mut write_error = None;
    let mut failed = 0usize;
    let base = &grid.problem.parameters;
    let indices = grid.indices;
    let threads = super::common::worker_threads(args.threads);
    run_grid(
        &grid.values[0],
        &grid.values[1],
        threads,
        &|c| owned(shard, c),
        |p, q| {
            let mut parameters = base.clone();
            parameters[indices[0]] = p;
            parameters[indices[1]] = q;
            cell(&parameters)
        },
        &mut |finished| {
            if matches!(finished.result, CellResult::Failed { .. }) {
                failed += 1;
            }
            let record = MapCell {
                i: finished.i,
                j: finished.j,
                par: [finished.values.0, finished.values.1],
                result: finished.result,
            };
            if let Err(e) = file.push(&record) {
                write_error = Some(e);
                return false;
            }
            let done = file.len();
            progress.update(done as f64, || format!("{done}/{total} cells"));
            true
        },
    )
    .map_err(|e| anyhow!(e))?;
    progress.finish();
    if let Some(e) = write_error {
        return Err(e).with_context(|| format!("writing {} failed", args.output.display()));
    }
    let seconds = started.elapsed().as_secs_f64();
    let stats = MapStats {
        cells: file.len(),
        failed,
        seconds,
        cells_per_second: file.len() as f64 / seconds,
        threads,
    };
    let complete = failed == 0;
    file.finish(
        &bifur::io::analysis::map_stop_reason(failed, total),
        complete,
        &stats,
    )?;
    println!(
        "{total} cells written to {} in {seconds:.2} s ({:.1} cells/s on {} threads){}",
        args.output.display(),
        total as f64 / seconds,
        threads,
        if failed > 0 {
            format!("; {failed} failed")
        } else {
            String::new()
        }
    );
    Ok(if complete { 0 } else { EXIT_PARTIAL })
}

pub fn run_transient(args: TransientArgs) -> Result<i32> {
    let grid = args.grid.grid()?;
    let system = grid.problem.system.as_ref();
    let settings = TransientSettings {
        disturbance: state_amounts(system, &args.disturb, "--disturb")?,
        duration: non_negative(args.duration, "--t")?,
        window: positive(args.window, "--window")?,
        observed: observed_states(system, &args.observe, "--observe")?,
        integrator: args.integrator.params()?,
    };
    let names = system.state_names();
    let observed: Vec<String> = settings
        .observed
        .iter()
        .map(|&i| names[i].clone())
        .collect();
    let mut header = args.grid.header(&grid, "transient");
    header.observe = Some(observed.clone());
    header.settings = Some(TransientSettingsRecord {
        disturb: disturbances(names, &settings.disturbance),
        t: settings.duration,
        window: settings.window,
        rtol: settings.integrator.rtol,
        atol: settings.integrator.atol,
    });
    let start = &grid.problem.initial_state;
    write_map(
        &args.grid,
        &grid,
        header,
        "transient",
        |parameters| match transient_response(system, parameters, start, &settings) {
            Ok(largest) => CellResult::Transient {
                max: observed.iter().cloned().zip(largest).collect(),
            },
            Err(e) => CellResult::Failed {
                error: e.describe(names),
            },
        },
    )
}

pub fn run_eigmap(args: EigmapArgs) -> Result<i32> {
    args.grid.problem.load_autonomous("eigmap")?;
    let grid = args.grid.grid()?;
    let system = grid.problem.system.as_ref();
    let header = args.grid.header(&grid, "eigenvalues");
    let guess = &grid.problem.initial_state;
    write_map(
        &args.grid,
        &grid,
        header,
        "eigmap",
        |parameters| match equilibrium_stability(system, parameters, guess) {
            Ok(s) => CellResult::Eigenvalue {
                max_real: s.rightmost[0],
                imag: s.rightmost[1],
                stable: s.rightmost[0] < 0.0,
                state: s.state,
            },
            Err(e) => CellResult::Failed {
                error: e.to_string(),
            },
        },
    )
}
