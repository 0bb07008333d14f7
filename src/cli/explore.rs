//! `bifur explore`: the attractors over a parameter range from many starts,
//! each periodic one not yet on a branch continued towards lower values
//! (and higher ones, with `--direction both`), and the nonlinear critical
//! value as the lowest over every branch.

use super::common::duration;
use super::orbits::{critical_value_reached, simulation_integrator, ContinueArgs};
use super::progress::DelayedProgress;
use super::ranges::parse_range;
use super::{command_line, parse_assignment, ProblemArgs, EXIT_PARTIAL};
use anyhow::{anyhow, bail, Context, Result};
use bifur::analysis::explore::{
    distinct_orbits, explore_cells, on_branch, Attractor, Cell, ExploreSettings, IrregularMotion,
    PeriodicAttractor,
};
use bifur::cont::critical::lowest_stable_parameter;
use bifur::cont::periodic::OrbitSymmetry;
use bifur::field::UniqueMap;
use bifur::io::branch::read_branch_with_fields;
use bifur::io::formats::EXPLORE;
use bifur::io::shard::{owned, Shard};
use clap::{Args, Parser};
use serde::Serialize;
use serde_json::Value;
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
pub struct ExploreArgs {
    #[command(flatten)]
    pub problem: ProblemArgs,
    /// The explored parameter.
    #[arg(long)]
    pub par: String,
    /// Parameter range MIN:MAX (negative values allowed).
    #[arg(long, allow_hyphen_values = true)]
    pub range: String,
    /// Parameter values simulated, equally spaced over the range (ends
    /// included).
    #[arg(long, default_value_t = 9)]
    pub values: usize,
    /// Starts: STATE=A1,A2,... sets that state of the initial state to each
    /// amplitude in turn (e.g. ws.y=0.5e-3,3e-3,8e-3: from small to flange
    /// contact); the other states as the problem (and --x0) give them.
    /// Repeat it for other states (ws.psi=...): each gives its own starts.
    #[arg(long, allow_hyphen_values = true, required = true)]
    pub perturb: Vec<String>,
    /// Random starts added to the listed ones: every perturbed state drawn
    /// uniformly within ± its largest listed |amplitude|, all at once.
    #[arg(long, default_value_t = 0)]
    pub random: usize,
    /// Seed of the random starts (the same seed, the same starts).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// State whose largest |value| over an orbit measures it (default: the
    /// first perturbed one).
    #[arg(long)]
    pub observe: Option<String>,
    /// Time integrated before a motion is examined [s].
    #[arg(value_parser = duration, long = "t-transient", default_value_t = 200.0)]
    pub t_transient: f64,
    /// Orbits per branch continued from an attractor.
    #[arg(long = "max-points", default_value_t = 100)]
    pub max_points: usize,
    /// Which way each attractor's branch is continued: `down` (towards the
    /// nonlinear critical value) or `both` (also up, a second file
    /// STEM-branchK-up.json: the whole family, its upper folds too).
    #[arg(long, value_enum, default_value_t = Ways::Both)]
    pub direction: Ways,
    /// Returns to a Poincaré section over which the largest Lyapunov
    /// exponent of a motion that does not close is averaged, to class it
    /// quasi-periodic or chaotic (0: leave it "not closed").
    #[arg(long = "lyapunov-returns", default_value_t = 500)]
    pub lyapunov_returns: usize,
    /// Output summary (bifur.explore/2); the branches go beside it as
    /// STEM-branchK.json (and STEM-branchK-up.json).
    #[arg(short, long, default_value = "explore.json")]
    pub output: PathBuf,
    /// Simulate only shard K of N (`K/N`: every N-th cell, values outer,
    /// starts inner) and trace nothing: `bifur merge` joins the shards'
    /// cells, and `explore --cells MERGED` with the same options traces
    /// their attractors.
    #[arg(long, value_parser = super::common::shard, conflicts_with = "cells")]
    pub shard: Option<Shard>,
    /// Take every cell from an explore file of the same exploration (a
    /// merged sharded run, or a whole one) instead of simulating them,
    /// then trace their attractors.
    #[arg(long)]
    pub cells: Option<PathBuf>,
}

/// A `continue` command line parsed as `bifur continue` parses it.
#[derive(Parser)]
struct ContinueLine {
    #[command(flatten)]
    args: ContinueArgs,
}

/// Which ways an attractor's branch goes.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq)]
pub enum Ways {
    Down,
    Both,
}

/// The states a start sets, by name, in the order given.
type Start = Vec<(String, f64)>;

/// One cell as the summary file records it.
#[derive(Serialize)]
struct CellRecord {
    par: f64,
    /// Index into the summary's `starts`.
    start: usize,
    attractor: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    period: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    size: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    symmetric: Option<bool>,
    /// Periodic cells: `none`, `half-period` or `spatial` (how the orbit
    /// lies to the system's symmetry).
    #[serde(skip_serializing_if = "Option::is_none")]
    symmetry: Option<&'static str>,
    /// Motions that do not close: their largest Lyapunov exponent [1/s]
    /// and mean return time [s].
    #[serde(skip_serializing_if = "Option::is_none")]
    largest_exponent: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    mean_return: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    message: Option<String>,
    /// The branch file the orbit lies on.
    #[serde(skip_serializing_if = "Option::is_none")]
    branch: Option<String>,
}

/// One continued branch.
#[derive(Serialize)]
struct BranchRecord {
    file: String,
    /// `down` or `up` from the attractor.
    direction: &'static str,
    /// Where it started: the attractor's parameter and start (index into
    /// the summary's `starts`).
    from_par: f64,
    from_start: usize,
    stop_reason: String,
    folds: Vec<(String, f64)>,
    /// The lowest parameter with a stable orbit on it, and what sets it,
    /// where the branch reached it.
    #[serde(skip_serializing_if = "Option::is_none")]
    lowest_stable: Option<(f64, String)>,
}

#[derive(Serialize)]
struct Summary {
    format: &'static str,
    problem: String,
    command: String,
    version: &'static str,
    parameter: String,
    observed: String,
    perturbed: Vec<String>,
    values: Vec<f64>,
    /// Each start's set states, `{name: value}`.
    starts: Vec<serde_json::Map<String, serde_json::Value>>,
    t_transient: f64,
    /// A shard's part of the run (its cells only, no branches).
    #[serde(skip_serializing_if = "Option::is_none")]
    shard: Option<Shard>,
    cells: Vec<CellRecord>,
    branches: Vec<BranchRecord>,
    /// The lowest stable parameter over every branch, with its branch file
    /// and what sets it; absent when no branch reached one.
    #[serde(skip_serializing_if = "Option::is_none")]
    nonlinear_critical: Option<(f64, String, String)>,
    /// False when the run was interrupted (SIGINT, SIGTERM): the cells not
    /// simulated say so, and no further branch was started.
    complete: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    stop_reason: Option<&'static str>,
}

pub fn run(args: ExploreArgs) -> Result<i32> {
    let problem = args.problem.load_autonomous("explore")?;
    let system = problem.system.as_ref();
    let range = parse_range(&args.range, "--range")?;
    if args.values < 2 {
        bail!("--values {}: give at least 2", args.values);
    }
    let index = super::common::problem_parameter(&problem, &args.par)?;
    let perturbations = args
        .perturb
        .iter()
        .map(|text| parse_perturb(text))
        .collect::<Result<Vec<_>>>()?;
    let state_index = |name: &str, option: &str| {
        system
            .state_names()
            .iter()
            .position(|s| s == name)
            .ok_or_else(|| anyhow!("{option}: '{name}' is not a state of {}", problem.name))
    };
    for (name, _) in &perturbations {
        state_index(name, "--perturb")?;
    }
    let perturbed: Vec<String> = perturbations.iter().map(|(name, _)| name.clone()).collect();
    let observed = args.observe.clone().unwrap_or_else(|| perturbed[0].clone());
    let observed_index = state_index(&observed, "--observe")?;
    let values: Vec<f64> = (0..args.values)
        .map(|k| range.0 + (range.1 - range.0) * k as f64 / (args.values - 1) as f64)
        .collect();
    let start_list = starts_of(&perturbations, args.random, args.seed);
    let given_by_x0 = args.problem.given_states(&problem);
    let starts: Vec<Vec<f64>> = start_list
        .iter()
        .map(|start| {
            let mut x = problem.initial_state.clone();
            let mut given = given_by_x0.clone();
            for (name, value) in start {
                if let Ok(i) = state_index(name, "--perturb") {
                    x[i] = *value;
                    given[i] = true;
                }
            }
            // Seat what the start displaced (a wheelset towards its flange).
            system.complete_start(&problem.parameters, &mut x, &given);
            x
        })
        .collect();
    let start_records = start_records(&start_list);
    let cells = match &args.cells {
        Some(path) => {
            let run = Exploration {
                problem: &problem.name,
                parameter: &args.par,
                observed: &observed,
                values: &values,
                starts: &start_records,
                t_transient: args.t_transient,
            };
            read_cells(path, &run)?
        }
        None => {
            let settings = ExploreSettings {
                index,
                values: &values,
                starts: &starts,
                transient: args.t_transient,
                integrator: &simulation_integrator(),
                observed: observed_index,
                lyapunov_returns: args.lyapunov_returns,
            };
            simulate_cells(&args, &problem, &settings)?
        }
    };
    let mut records: Vec<CellRecord> = cells.iter().map(cell_record).collect();
    let (branches, traced) = match args.shard {
        Some(_) => (Vec::new(), Vec::new()),
        None => trace_attractors(&args, &cells, &start_list, &observed)?,
    };
    // Which branch each periodic cell lies on.
    for (cell, record) in cells.iter().zip(records.iter_mut()) {
        if let Attractor::Periodic(orbit) = &cell.attractor {
            record.branch = traced
                .iter()
                .find(|t| on_branch(&t.orbits, cell.parameter, orbit, ON_BRANCH))
                .map(|t| t.file.clone());
        }
    }
    let (values_count, start_count) = (values.len(), start_list.len());
    let nonlinear_critical = branches
        .iter()
        .filter_map(|b| {
            b.lowest_stable
                .as_ref()
                .map(|(v, by)| (*v, by.clone(), b.file.clone()))
        })
        .min_by(|a, b| a.0.total_cmp(&b.0));
    let summary = Summary {
        format: EXPLORE,
        problem: problem.name.clone(),
        command: command_line(),
        version: bifur::VERSION,
        parameter: args.par.clone(),
        observed,
        perturbed,
        values,
        starts: start_records,
        t_transient: args.t_transient,
        shard: args.shard.map(|shard| Shard {
            items: values_count * start_count,
            ..shard
        }),
        cells: records,
        branches,
        nonlinear_critical,
        complete: !bifur::util::interrupted(),
        stop_reason: bifur::util::interrupted().then_some("interrupted"),
    };
    let text = serde_json::to_string_pretty(&summary)?;
    bifur::io::partial::write_file(&args.output, |file| {
        use std::io::Write;
        file.write_all(text.as_bytes())
    })
    .with_context(|| format!("cannot write {}", args.output.display()))?;
    report(&args, &summary);
    let found = summary.nonlinear_critical.is_some() || summary.shard.is_some();
    Ok(if found && summary.complete {
        0
    } else {
        EXIT_PARTIAL
    })
}

/// Each start's set states as the summary records them, `{name: value}`.
fn start_records(starts: &[Start]) -> Vec<serde_json::Map<String, Value>> {
    starts
        .iter()
        .map(|start| {
            start
                .iter()
                .map(|(name, value)| (name.clone(), serde_json::json!(value)))
                .collect()
        })
        .collect()
}

/// Simulate the cells of `settings` (a shard's, with `--shard`).
fn simulate_cells(
    args: &ExploreArgs,
    problem: &bifur::problem::Problem,
    settings: &ExploreSettings,
) -> Result<Vec<Cell>> {
    let total = settings.values.len() * settings.starts.len();
    let simulated = bifur::io::shard::owned_count(args.shard, total);
    super::common::check_work(
        &format!("{simulated} simulations of {} s", args.t_transient),
        simulated as f64,
        10_000.0,
        "cells",
        "use fewer --values or starts, or --shard",
    )?;
    eprintln!(
        "explore: {} values × {} starts, {} s each{}",
        settings.values.len(),
        settings.starts.len(),
        args.t_transient,
        args.shard
            .map(|s| format!("; shard {}/{}: {simulated} cells", s.index, s.count))
            .unwrap_or_default()
    );
    let shard = args.shard;
    Ok(explore_cells(
        problem.system.as_ref(),
        &problem.parameters,
        settings,
        &|i| owned(shard, i),
    ))
}

/// What makes two explore runs one exploration: the cells of one serve
/// the other (`--cells`).
struct Exploration<'a> {
    problem: &'a str,
    parameter: &'a str,
    observed: &'a str,
    values: &'a [f64],
    starts: &'a [serde_json::Map<String, Value>],
    t_transient: f64,
}

/// The cells of the explore file `path`, checked to be every cell of
/// `run`'s exploration, in grid order.
fn read_cells(path: &Path, run: &Exploration) -> Result<Vec<Cell>> {
    let name = path.display();
    let text = bifur::io::input::read_text(path, bifur::io::input::DATA_LIMIT)
        .with_context(|| format!("cannot read {name}"))?;
    let file: Value =
        serde_json::from_str(&text).with_context(|| format!("{name}: not a JSON file"))?;
    if file["format"] != EXPLORE {
        bail!(
            "{name}: not a {EXPLORE} file (field 'format': {})",
            file["format"]
        );
    }
    if !file["shard"].is_null() {
        bail!("{name}: one shard of a run; join the shards with bifur merge first");
    }
    if file["complete"] != true {
        bail!("{name}: an interrupted run (complete: false); rerun it or its shard");
    }
    let expected: [(&str, Value); 6] = [
        ("problem", run.problem.into()),
        ("parameter", run.parameter.into()),
        ("observed", run.observed.into()),
        ("values", serde_json::json!(run.values)),
        ("starts", serde_json::json!(run.starts)),
        ("t_transient", serde_json::json!(run.t_transient)),
    ];
    for (field, value) in &expected {
        if &file[*field] != value {
            bail!(
                "{name}: field '{field}' is {}, this run's is {value}: the cells are of another exploration",
                file[*field]
            );
        }
    }
    let records = file["cells"].as_array().cloned().unwrap_or_default();
    let starts = run.starts.len();
    if records.len() != run.values.len() * starts {
        bail!(
            "{name}: {} cells where the exploration has {} ({} values × {starts} starts)",
            records.len(),
            run.values.len() * starts,
            run.values.len()
        );
    }
    records
        .iter()
        .enumerate()
        .map(|(i, record)| {
            let cell =
                cell_from_record(record).with_context(|| format!("{name}: field 'cells[{i}]'"))?;
            if cell.parameter != run.values[i / starts] || cell.start != i % starts {
                bail!("{name}: field 'cells[{i}]' is out of grid order");
            }
            Ok(cell)
        })
        .collect()
}

/// A cell back from its record (the orbit's state is not recorded: the
/// branches start from their cell's start by simulation).
fn cell_from_record(record: &Value) -> Result<Cell> {
    let number = |field: &str| {
        record[field]
            .as_f64()
            .ok_or_else(|| anyhow!("no number '{field}'"))
    };
    let motion = || -> Result<IrregularMotion> {
        Ok(IrregularMotion {
            largest_exponent: number("largest_exponent")?,
            mean_return: number("mean_return")?,
        })
    };
    let attractor = match record["attractor"].as_str().unwrap_or_default() {
        "equilibrium" => Attractor::Equilibrium,
        "not closed" => Attractor::NotClosed,
        "quasi-periodic" => Attractor::QuasiPeriodic(motion()?),
        "chaotic" => Attractor::Chaotic(motion()?),
        "failed" => Attractor::Failed(record["message"].as_str().unwrap_or_default().into()),
        "periodic" => Attractor::Periodic(PeriodicAttractor {
            state: Vec::new(),
            period: number("period")?,
            size: number("size")?,
            symmetry: record["symmetry"]
                .as_str()
                .and_then(symmetry_from_name)
                .ok_or_else(|| anyhow!("no 'symmetry' (none, half-period or spatial)"))?,
        }),
        other => bail!("attractor '{other}' is not one explore writes"),
    };
    Ok(Cell {
        parameter: number("par")?,
        start: record["start"]
            .as_u64()
            .ok_or_else(|| anyhow!("no start index 'start'"))? as usize,
        attractor,
    })
}

/// The names of [`OrbitSymmetry`] in explore files.
const SYMMETRY_NAMES: [(OrbitSymmetry, &str); 3] = [
    (OrbitSymmetry::None, "none"),
    (OrbitSymmetry::HalfPeriod, "half-period"),
    (OrbitSymmetry::Spatial, "spatial"),
];

fn symmetry_name(symmetry: OrbitSymmetry) -> &'static str {
    SYMMETRY_NAMES
        .iter()
        .find(|(s, _)| *s == symmetry)
        .map_or("none", |(_, name)| name)
}

fn symmetry_from_name(name: &str) -> Option<OrbitSymmetry> {
    SYMMETRY_NAMES
        .iter()
        .find(|(_, n)| *n == name)
        .map(|(s, _)| *s)
}

/// A branch (continued towards lower values) from each periodic attractor
/// that no earlier branch passes, highest parameter first; the records and
/// each branch's orbits as `(parameter, period, size)`.
fn trace_attractors(
    args: &ExploreArgs,
    cells: &[Cell],
    starts: &[Start],
    observed: &str,
) -> Result<(Vec<BranchRecord>, Vec<Traced>)> {
    let stem = args
        .output
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "explore".into());
    let directory = args.output.parent().unwrap_or(Path::new(""));
    let mut branches: Vec<BranchRecord> = Vec::new();
    let mut traced: Vec<Traced> = Vec::new();
    // From the highest parameter down: each branch then passes the
    // attractors below it on its way, and they need no branch of their own.
    let mut distinct = distinct_orbits(cells);
    distinct.sort_by(|a, b| b.parameter.total_cmp(&a.parameter));
    let mut progress = DelayedProgress::new("explore", distinct.len() as f64);
    let mut number = 0;
    for (k, cell) in distinct.iter().enumerate() {
        progress.update(k as f64, || {
            format!("attractor {} of {}", k + 1, distinct.len())
        });
        if bifur::util::interrupted() {
            println!("interrupted: no further branch started");
            break;
        }
        let Attractor::Periodic(orbit) = &cell.attractor else {
            continue;
        };
        if traced
            .iter()
            .any(|t| on_branch(&t.orbits, cell.parameter, orbit, ON_BRANCH))
        {
            continue;
        }
        number += 1;
        let start = &starts[cell.start];
        println!(
            "branch {number} from {} = {} (start {}):",
            args.par,
            cell.parameter,
            describe_start(start)
        );
        let ways: &[&'static str] = match args.direction {
            Ways::Down => &["down"],
            Ways::Both => &["down", "up"],
        };
        for &way in ways {
            if bifur::util::interrupted() {
                break;
            }
            let suffix = if way == "up" { "-up" } else { "" };
            let file = directory.join(format!("{stem}-branch{number}{suffix}.json"));
            let line = continue_line(args, start, cell.parameter, way, &file);
            let parsed = ContinueLine::try_parse_from(&line)
                .map_err(|e| anyhow!("explore's continue line {line:?}: {e}"))?;
            if let Err(e) = super::orbits::run(parsed.args) {
                println!("  not continued {way}: {e:#}");
                continue;
            }
            let (record, points) = branch_record(&file, cell, observed, way)?;
            traced.push(Traced {
                file: record.file.clone(),
                orbits: points,
            });
            branches.push(record);
        }
    }
    progress.finish();
    Ok((branches, traced))
}

/// A branch's orbits as `(parameter, period, size of the observed state)`.
type BranchOrbits = Vec<(f64, f64, f64)>;

/// A continued branch: its file and orbits.
struct Traced {
    file: String,
    orbits: BranchOrbits,
}

/// Relative tolerance within which a simulated orbit lies on a continued
/// branch (period and size interpolated between its orbits): the branch's
/// steps are far finer than 2 % of either.
const ON_BRANCH: f64 = 0.02;

/// `--perturb STATE=A1,A2,...`.
fn parse_perturb(text: &str) -> Result<(String, Vec<f64>)> {
    let (name, list) = text
        .split_once('=')
        .ok_or_else(|| anyhow!("--perturb {text}: give STATE=A1,A2,..."))?;
    let amplitudes: Vec<f64> = list
        .split(',')
        .map(|v| v.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| anyhow!("--perturb {text}: the amplitudes must be numbers"))?;
    if amplitudes.is_empty() || amplitudes.iter().any(|a| !a.is_finite()) {
        bail!("--perturb {text}: give at least one finite amplitude");
    }
    let _ = parse_assignment(&format!("{name}={}", amplitudes[0]), "--perturb")?;
    Ok((name.to_string(), amplitudes))
}

/// The starts: each listed amplitude of each perturbed state alone, then
/// `random` starts with every perturbed state drawn uniformly within ± its
/// largest listed |amplitude| (seeded, so a run repeats).
fn starts_of(perturbations: &[(String, Vec<f64>)], random: usize, seed: u64) -> Vec<Start> {
    let mut starts: Vec<Start> = perturbations
        .iter()
        .flat_map(|(name, amplitudes)| amplitudes.iter().map(|a| vec![(name.clone(), *a)]))
        .collect();
    let mut rng = bifur::util::SplitMix64::new(seed);
    for _ in 0..random {
        starts.push(
            perturbations
                .iter()
                .map(|(name, amplitudes)| {
                    let bound = amplitudes.iter().fold(0.0f64, |m, a| m.max(a.abs()));
                    (name.clone(), rng.uniform(-bound, bound))
                })
                .collect(),
        );
    }
    starts
}

/// `ws.y = 0.003, ws.psi = -0.001`.
fn describe_start(start: &Start) -> String {
    start
        .iter()
        .map(|(name, value)| format!("{name} = {value}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The `continue --from-simulation` command line for the attractor of
/// `start` at `value`, towards lower values, into `file`.
fn continue_line(
    args: &ExploreArgs,
    start: &Start,
    value: f64,
    way: &str,
    file: &Path,
) -> Vec<String> {
    let mut line: Vec<String> = vec!["continue".into(), args.problem.problem.clone()];
    for set in &args.problem.set {
        line.extend(["--set".into(), set.clone()]);
    }
    for x0 in &args.problem.x0 {
        line.extend(["--x0".into(), x0.clone()]);
    }
    for (name, value) in start {
        line.extend(["--x0".into(), format!("{name}={value:e}")]);
    }
    line.extend([
        "--par".into(),
        args.par.clone(),
        "--range".into(),
        args.range.clone(),
        "--from-simulation".into(),
        "--at".into(),
        format!("{}={value:e}", args.par),
        "--t-transient".into(),
        args.t_transient.to_string(),
        "--direction".into(),
        way.into(),
        "--max-points".into(),
        args.max_points.to_string(),
        "-o".into(),
        file.display().to_string(),
    ]);
    line
}

fn cell_record(cell: &Cell) -> CellRecord {
    let mut record = CellRecord {
        par: cell.parameter,
        start: cell.start,
        attractor: "",
        period: None,
        size: None,
        symmetric: None,
        symmetry: None,
        largest_exponent: None,
        mean_return: None,
        message: None,
        branch: None,
    };
    match &cell.attractor {
        Attractor::Equilibrium => record.attractor = "equilibrium",
        Attractor::NotClosed => record.attractor = "not closed",
        Attractor::QuasiPeriodic(motion) | Attractor::Chaotic(motion) => {
            record.attractor = if matches!(cell.attractor, Attractor::Chaotic(_)) {
                "chaotic"
            } else {
                "quasi-periodic"
            };
            record.largest_exponent = Some(motion.largest_exponent);
            record.mean_return = Some(motion.mean_return);
        }
        Attractor::Failed(message) => {
            record.attractor = "failed";
            record.message = Some(message.clone());
        }
        Attractor::Periodic(orbit) => {
            record.attractor = "periodic";
            record.period = Some(orbit.period);
            record.size = Some(orbit.size);
            record.symmetric = Some(orbit.symmetry == OrbitSymmetry::HalfPeriod);
            record.symmetry = Some(symmetry_name(orbit.symmetry));
        }
    }
    record
}

/// The record of a branch file just written, and its orbits as
/// `(parameter, period, size of the observed state)`.
fn branch_record(
    file: &Path,
    cell: &Cell,
    observed: &str,
    way: &'static str,
) -> Result<(BranchRecord, BranchOrbits)> {
    let (branch, raw) = read_branch_with_fields(file)?;
    let mut orbits: BranchOrbits = Vec::with_capacity(branch.points.len());
    for (k, p) in branch.points.iter().enumerate() {
        let period = p
            .period
            .ok_or_else(|| anyhow!("{}: orbit {k} has no period", file.display()))?;
        let extreme = |values: &Option<UniqueMap<f64>>| {
            values
                .as_ref()
                .and_then(|m| m.get(observed))
                .map(|v| v.abs())
        };
        // An orbit whose profile could not be computed (the file says why
        // in its `profile_error`) cannot be matched: it is left out.
        if let Some((max, min)) = extreme(&p.max).zip(extreme(&p.min)) {
            orbits.push((p.par, period, max.max(min)));
        }
    }
    let stability: Vec<(f64, bool)> = branch
        .points
        .iter()
        .map(|p| (p.par, p.stable.unwrap_or(false)))
        .collect();
    let special: Vec<(f64, String, usize)> = branch
        .special
        .iter()
        .map(|s| (s.par, s.label.clone(), s.index.unwrap_or(0)))
        .collect();
    let folds = special
        .iter()
        .filter(|(_, label, _)| label.starts_with("LPC"))
        .map(|(v, label, _)| (label.clone(), *v))
        .collect();
    let stop_reason = raw["stop_reason"].as_str().unwrap_or("").to_string();
    let start = (cell.parameter, "the start");
    let stop = stop_of(&stop_reason);
    // A branch continued up from a stable attractor starts at its lowest
    // stable orbit without having looked below it: only its folds count.
    let lowest_stable = lowest_stable_parameter(&stability, &special, start)
        .filter(|(value, by)| critical_value_reached(*value, by, &stability, start, &stop))
        .filter(|(_, by)| way == "down" || by.starts_with("LPC"));
    Ok((
        BranchRecord {
            file: file.display().to_string(),
            direction: way,
            from_par: cell.parameter,
            from_start: cell.start,
            stop_reason,
            folds,
            lowest_stable,
        },
        orbits,
    ))
}

/// The stop of a branch file as the report's test needs it: leaving the
/// range at its low end counts (a stable branch down to the range's end).
fn stop_of(reason: &str) -> bifur::cont::StopReason {
    match reason
        .strip_prefix("reached the end of the parameter range at ")
        .and_then(|v| v.parse::<f64>().ok())
    {
        Some(parameter) => bifur::cont::StopReason::LeftRange { parameter },
        None => bifur::cont::StopReason::MaxPoints,
    }
}

fn report(args: &ExploreArgs, summary: &Summary) {
    if let Some(shard) = summary.shard {
        println!(
            "shard {}/{}: {} of {} cells simulated into {}; join the shards with bifur merge, \
             then explore --cells MERGED (the same options) traces their attractors",
            shard.index,
            shard.count,
            summary.cells.len(),
            shard.items,
            args.output.display()
        );
        return;
    }
    let count = |kind: &str| summary.cells.iter().filter(|c| c.attractor == kind).count();
    println!(
        "{} cells: {} equilibrium, {} periodic, {} quasi-periodic, {} chaotic, {} not closed, \
         {} failed; {} continued {}; summary in {}",
        summary.cells.len(),
        count("equilibrium"),
        count("periodic"),
        count("quasi-periodic"),
        count("chaotic"),
        count("not closed"),
        count("failed"),
        summary.branches.len(),
        if summary.branches.len() == 1 {
            "branch"
        } else {
            "branches"
        },
        args.output.display()
    );
    for c in summary.cells.iter().filter(|c| c.attractor == "chaotic") {
        println!(
            "  chaotic at {} = {} (start {}): largest Lyapunov exponent {:.4} 1/s",
            args.par,
            c.par,
            c.start,
            c.largest_exponent.unwrap_or(f64::NAN)
        );
    }
    for b in &summary.branches {
        let folds: Vec<String> = b
            .folds
            .iter()
            .map(|(l, v)| format!("{l} {v:.10}"))
            .collect();
        println!(
            "  {}: from {} = {}, folds [{}], {}",
            b.file,
            args.par,
            b.from_par,
            folds.join(", "),
            b.stop_reason
        );
    }
    match &summary.nonlinear_critical {
        Some((value, by, file)) => println!(
            "nonlinear critical value of {} (lowest {} with a stable orbit over every branch): {value:.10} ({by} of {file})",
            args.par, args.par
        ),
        None => println!(
            "nonlinear critical value of {} not determined: no branch reached a fold or the range's end with stable orbits",
            args.par
        ),
    }
}
