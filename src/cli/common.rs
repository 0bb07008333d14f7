//! Options and lookups shared by the analysis subcommands.

use super::{parse_assignment, ProblemArgs};
use anyhow::{anyhow, bail, Result};
use bifur::cont::periodic::{SHOOTING_ATOL, SHOOTING_RTOL};
use bifur::cont::ContinuationParams;
use bifur::field::UniqueMap;
use bifur::io::branch::{read_branch, BranchFile, SpecialRead};
use bifur::ode::{IntegratorParams, Method};
use bifur::system::System;
use clap::Args;

/// Integrator settings as options.
#[derive(Args, Clone, Debug)]
pub struct IntegratorArgs {
    /// Integration method: auto (DOP853, going over to RODAS when its steps are bounded by stability, and saying so), dopri5, dop853, or rodas4 for stiff problems (the L-stable Rosenbrock method with the model's Jacobian).
    #[arg(long, default_value = "auto")]
    pub method: Method,
    /// Relative tolerance.
    #[arg(value_parser = finite_number, long, default_value_t = 1e-8)]
    pub rtol: f64,
    /// Absolute tolerance (state units).
    #[arg(value_parser = finite_number, long, default_value_t = 1e-10)]
    pub atol: f64,
    /// Largest step [s].
    #[arg(value_parser = finite_number, long = "max-step")]
    pub max_step: Option<f64>,
    /// Most integration steps per integration.
    #[arg(long = "max-steps", default_value_t = 10_000_000)]
    pub max_steps: usize,
}

impl IntegratorArgs {
    /// The settings, checked.
    pub fn params(&self) -> Result<IntegratorParams> {
        let params = IntegratorParams {
            method: self.method,
            rtol: self.rtol,
            atol: self.atol,
            max_step: self.max_step.unwrap_or(f64::INFINITY),
            max_steps: self.max_steps,
            ..IntegratorParams::default()
        };
        params.validate()?;
        Ok(params)
    }
}

/// Index of state `name`, or an error listing the states.
pub fn state_index(system: &dyn System, name: &str, option: &str) -> Result<usize> {
    system.state_index(name.trim()).ok_or_else(|| {
        anyhow!(
            "{option} {name}: not a state (states: {})",
            system.state_names().join(", ")
        )
    })
}

/// Index of parameter `name`, or an error listing the parameters.
pub fn parameter_index(system: &dyn System, name: &str, option: &str) -> Result<usize> {
    system.parameter_index(name.trim()).ok_or_else(|| {
        anyhow!(
            "{option} {name}: not a parameter (parameters: {})",
            system.parameter_names().join(", ")
        )
    })
}

/// Observed states by name; the first state when none is given.
pub fn observed_states(system: &dyn System, names: &[String], option: &str) -> Result<Vec<usize>> {
    if names.is_empty() {
        return Ok(vec![0]);
    }
    names
        .iter()
        .map(|n| state_index(system, n, option))
        .collect()
}

/// `STATE=AMOUNT` entries into `(state index, amount)`.
pub fn state_amounts(
    system: &dyn System,
    entries: &[String],
    option: &str,
) -> Result<Vec<(usize, f64)>> {
    entries
        .iter()
        .map(|entry| {
            let (name, amount) = parse_assignment(entry, option)?;
            if !amount.is_finite() {
                bail!("{option} {entry}: the amount must be finite");
            }
            Ok((state_index(system, name, option)?, amount))
        })
        .collect()
}

/// A time option that must be positive and finite.
pub fn positive(value: f64, option: &str) -> Result<f64> {
    if value.is_nan() || value <= 0.0 || value.is_infinite() {
        bail!("{option} {value}: must be a positive number");
    }
    Ok(value)
}

/// A time option that must be non-negative and finite.
pub fn non_negative(value: f64, option: &str) -> Result<f64> {
    if value.is_nan() || value < 0.0 || value.is_infinite() {
        bail!("{option} {value}: must be zero or a positive number");
    }
    Ok(value)
}

/// Names and values of the parameters except `skip`, in order.
pub fn fixed_parameters(system: &dyn System, values: &[f64], skip: &[usize]) -> UniqueMap<f64> {
    system
        .parameter_names()
        .iter()
        .zip(values)
        .enumerate()
        .filter(|(k, _)| !skip.contains(k))
        .map(|(_, (name, v))| (name.clone(), *v))
        .collect()
}

/// Worker threads: `requested`, or one per core for 0.
pub fn worker_threads(requested: usize) -> usize {
    if requested == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        requested
    }
}

/// The special point `label` of a branch file: its kind, checked against
/// the problem's dimension.
pub fn special_kind(
    special: &SpecialRead,
    dimension: usize,
    path: &std::path::Path,
    label: &str,
) -> Result<bifur::cont::SpecialKind> {
    let kind = bifur::cont::SpecialKind::from_label(&special.kind).ok_or_else(|| {
        anyhow!(
            "{}: point '{label}' has an unknown type '{}'",
            path.display(),
            special.kind
        )
    })?;
    if special.state.len() != dimension {
        bail!(
            "{}: point '{label}' has {} states, the problem has {dimension}",
            path.display(),
            special.state.len()
        );
    }
    Ok(kind)
}

/// The arclength steps of a continuation, each default per command (the
/// command's documentation gives it).
#[derive(Args, Clone, Debug)]
pub struct StepArgs {
    /// First arclength step [default 0.01 or 1/400 of the range, whichever
    /// is larger].
    #[arg(value_parser = finite_number, long)]
    pub ds: Option<f64>,
    /// Largest arclength step [default 0.1 (fold2: 0.05) or 1/40 of the
    /// range, whichever is larger].
    #[arg(value_parser = finite_number, long = "ds-max")]
    pub ds_max: Option<f64>,
    /// Most points on the branch, per direction [default 300; eq: 500].
    #[arg(long = "max-points")]
    pub max_points: Option<usize>,
}

/// Default first step as a fraction of the parameter range's width.
pub const FIRST_STEP_FRACTION: f64 = 1.0 / 400.0;

/// Default largest step as a fraction of the parameter range's width.
pub const LARGEST_STEP_FRACTION: f64 = 1.0 / 40.0;

/// A command's defaults for [`StepArgs`].
pub struct StepDefaults {
    pub ds: f64,
    pub ds_max: f64,
    pub max_points: usize,
}

/// The defaults of `continue` and of `critical`'s orbit branches.
pub const STEPS: StepDefaults = StepDefaults {
    ds: 0.01,
    ds_max: 0.1,
    max_points: 300,
};

/// The defaults of `eq` and of `critical`'s equilibrium branch.
pub const EQ_STEPS: StepDefaults = StepDefaults {
    max_points: 500,
    ..STEPS
};

impl StepArgs {
    /// The continuation settings over `range` with the command's
    /// `defaults`, Newton's tolerance and the state weight, checked.
    pub fn params(
        &self,
        defaults: StepDefaults,
        range: (f64, f64),
        newton_tolerance: f64,
        state_weight: f64,
    ) -> Result<ContinuationParams> {
        // Steps scale with the range, so that a parameter in N/m or km/h
        // needs no --ds: at least 1/400 (first step) and 1/40 (largest) of it.
        let width = (range.1 - range.0).abs();
        let scaled = |least: f64, fraction: f64| {
            if width.is_finite() {
                least.max(width * fraction)
            } else {
                least
            }
        };
        let params = ContinuationParams {
            ds: self.ds.unwrap_or(scaled(defaults.ds, FIRST_STEP_FRACTION)),
            ds_max: self
                .ds_max
                .unwrap_or(scaled(defaults.ds_max, LARGEST_STEP_FRACTION)),
            max_points: self.max_points.unwrap_or(defaults.max_points),
            parameter_min: range.0,
            parameter_max: range.1,
            newton_tolerance,
            state_weight,
            ..Default::default()
        };
        params.validate()?;
        Ok(params)
    }

    /// The most points, with the command's default.
    pub fn max_points(&self, defaults: &StepDefaults) -> usize {
        self.max_points.unwrap_or(defaults.max_points)
    }
}

/// The tolerances of shooting: the integrations', the variational
/// sensitivities' and Newton's.
#[derive(Args, Clone, Debug)]
pub struct ShootingTolerances {
    /// Relative tolerance of the shooting integrations.
    #[arg(value_parser = finite_number, long, default_value_t = SHOOTING_RTOL)]
    pub rtol: f64,
    /// Absolute tolerance of the shooting integrations.
    #[arg(value_parser = finite_number, long, default_value_t = SHOOTING_ATOL)]
    pub atol: f64,
    /// Tolerance of the variational equations' sensitivities when the
    /// Jacobian is a finite-difference one (default 1e-4; vehicles with
    /// second contact patches or a track layout): tighter gives a
    /// more accurate monodromy matrix, at more steps on stiff models.
    /// Exact Jacobians hold the sensitivities to rtol/atol.
    #[arg(value_parser = finite_number, long = "sensitivity-tol")]
    pub sensitivity_tol: Option<f64>,
    /// Newton's tolerance on each corrected point: it stops when the
    /// update of the states is below tol·(1 + the largest state) and that
    /// of the parameters below tol·(1 + the largest parameter). Raise it
    /// (e.g. 1e-8) when the shooting map of a stiff model is accurate only
    /// to about its integration tolerance and Newton stagnates just above
    /// 1e-9.
    #[arg(value_parser = finite_number, long = "newton-tol", default_value_t = 1e-9)]
    pub newton_tol: f64,
}

impl ShootingTolerances {
    /// The shooting integrator (DOP853) at these tolerances, checked.
    pub fn integrator(&self, base: IntegratorParams) -> Result<IntegratorParams> {
        let params = IntegratorParams {
            method: Method::Dop853,
            rtol: self.rtol,
            atol: self.atol,
            sensitivity_tolerance: self.sensitivity_tol,
            ..base
        };
        params.validate()?;
        Ok(params)
    }
}

/// Read a branch file for a start at point `label`: apply its fixed
/// parameters, the point's parameter value, then the user's `--set` (except
/// on the branch parameter). Returns the branch.
pub fn load_branch_start(
    problem: &mut bifur::problem::Problem,
    args: &ProblemArgs,
    path: &std::path::Path,
    label: &str,
) -> Result<BranchFile> {
    let branch = read_branch(path)?;
    check_branch_problem(&branch, problem, path)?;
    let special = branch.special(label, path)?;
    set_start_parameters(
        problem,
        path,
        branch.fixed.iter().map(|(name, v)| (name, *v)),
        &[(&branch.parameter, special.par)],
        &args.set,
    )?;
    Ok(branch)
}

/// The parameters of a start read from `path`: the file's fixed values,
/// then the start's own (`start`, the continued parameter first), then
/// every `--set` on top except of the first of `start`, whose value the
/// start point decides. One order for every command that starts from a
/// file.
pub fn set_start_parameters<'a>(
    problem: &mut bifur::problem::Problem,
    path: &std::path::Path,
    fixed: impl Iterator<Item = (&'a str, f64)>,
    start: &[(&'a str, f64)],
    sets: &[String],
) -> Result<()> {
    let set = |problem: &mut bifur::problem::Problem, name: &str, value: f64| {
        problem
            .set_parameter(name, value)
            .map_err(|e| anyhow!("{}: {e}", path.display()))
    };
    for (name, value) in fixed.chain(start.iter().copied()) {
        set(problem, name, value)?;
    }
    for assignment in sets {
        let (name, value) = parse_assignment(assignment, "--set")?;
        if start.first().is_none_or(|(first, _)| *first != name) {
            problem
                .set_parameter(name, value)
                .map_err(|e| anyhow!("--set {assignment}: {e}"))?;
        }
    }
    Ok(())
}

/// A field a start needs from special point `label` of `path`.
pub fn needed<T: Clone>(
    value: &Option<T>,
    field: &str,
    path: &std::path::Path,
    label: &str,
) -> Result<T> {
    value
        .clone()
        .ok_or_else(|| anyhow!("{}: point '{label}' has no value '{field}'", path.display()))
}

/// Disturbances `(state, amount)` as the files record them, one
/// `{STATE: amount}` each.
pub fn disturbances(names: &[String], amounts: &[(usize, f64)]) -> Vec<UniqueMap<f64>> {
    amounts
        .iter()
        .map(|(i, a)| UniqueMap(vec![(names[*i].clone(), *a)]))
        .collect()
}

/// Index of the continuation parameter `name` of `problem`, or an error
/// naming the problem and listing its parameters.
pub fn problem_parameter(problem: &bifur::problem::Problem, name: &str) -> Result<usize> {
    let system = problem.system.as_ref();
    system.parameter_index(name).ok_or_else(|| {
        anyhow!(
            "--par {name}: not a parameter of '{}' (parameters: {})",
            problem.name,
            system.parameter_names().join(", ")
        )
    })
}

/// Print the labels of the special points found, or `none`.
pub fn print_special_points(labels: &[bifur::io::recorders::Labelled]) {
    let list: Vec<&str> = labels.iter().map(|l| l.label.as_str()).collect();
    let list = if list.is_empty() {
        "none".to_string()
    } else {
        list.join(" ")
    };
    println!("special points: {list}");
}

/// Warn of the special points a branch bracketed but could not locate.
pub fn print_unlocated(unlocated: &[bifur::cont::Unlocated]) {
    for point in unlocated {
        eprintln!("warning: {point}");
    }
}

/// Every number option: a finite number, or clap's error naming the
/// option (NaN and infinities would flow silently into a run).
pub fn finite_number(text: &str) -> Result<f64, String> {
    let value: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("'{text}' is not a number"))?;
    if value.is_finite() {
        Ok(value)
    } else {
        Err(format!("{text} is not a finite number"))
    }
}

/// A `--shard K/N` option.
pub fn shard(text: &str) -> Result<bifur::io::shard::Shard, String> {
    bifur::io::shard::Shard::parse(text)
}

/// A duration option [s]: a finite number, not negative.
pub fn duration(text: &str) -> Result<f64, String> {
    let value = finite_number(text)?;
    if value < 0.0 {
        return Err(format!(
            "{text} s is negative; a duration must be 0 or more"
        ));
    }
    Ok(value)
}

/// Refuse a branch file of another problem, or of another version of this
/// problem's file (its recorded fingerprint differs).
pub fn check_branch_problem(
    branch: &BranchFile,
    problem: &bifur::problem::Problem,
    path: &std::path::Path,
) -> Result<()> {
    if branch.problem != problem.name {
        bail!(
            "{}: the branch is of problem '{}', not of '{}' ({}); start from a branch of this problem",
            path.display(),
            branch.problem,
            problem.name,
            problem.file.display()
        );
    }
    if branch
        .problem_hash
        .as_ref()
        .is_some_and(|hash| *hash != problem.content_hash)
    {
        bail!(
            "{}: the branch was computed for another version of problem '{}' ({} has changed since: content hash {} against {}); recompute the branch",
            path.display(),
            branch.problem,
            problem.file.display(),
            branch.problem_hash.as_deref().unwrap_or_default(),
            problem.content_hash
        );
    }
    Ok(())
}

/// Set by `--force`: work estimated above the limits goes ahead.
pub static FORCE: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Refuse work estimated at `amount` (of `unit`) above `limit`, saying what
/// it is and what to change, unless `--force` was given.
pub fn check_work(what: &str, amount: f64, limit: f64, unit: &str, advice: &str) -> Result<()> {
    if amount > limit && !FORCE.load(std::sync::atomic::Ordering::Relaxed) {
        bail!(
            "{what} is estimated at {amount:.3e} {unit}, above the limit of {limit:.0e} {unit}: {advice}, or add --force"
        );
    }
    Ok(())
}

/// How a series file is sampled: the abscissa column (if any) and the
/// interval between samples [s or m].
pub struct EvenSampling {
    /// The abscissa's column name, when the file has one.
    pub abscissa: Option<String>,
    /// The interval between samples.
    pub interval: f64,
}

impl EvenSampling {
    /// True for a series along the track (its abscissa is `x`, in metres),
    /// whose rates are per metre rather than per second.
    pub fn along_track(&self) -> bool {
        self.abscissa
            .as_deref()
            .is_some_and(|a| a.eq_ignore_ascii_case("x"))
    }

    /// The columns that are not the abscissa.
    pub fn data_columns<'a>(
        &'a self,
        table: &'a bifur::io::series::SeriesTable,
    ) -> impl Iterator<Item = &'a String> + 'a {
        table
            .columns
            .iter()
            .filter(move |c| Some(c.as_str()) != self.abscissa.as_deref())
    }
}

/// The sampling of `table` read from `path`: the interval `given` (an
/// option's value), else the spacing of the first of the `abscissa` columns
/// the file has (case-insensitive), which must be even to 1e-6.
pub fn even_sampling(
    path: &std::path::Path,
    table: &bifur::io::series::SeriesTable,
    abscissa: &[&str],
    given: Option<f64>,
) -> Result<EvenSampling> {
    let found = abscissa.iter().find_map(|name| {
        table
            .columns
            .iter()
            .find(|c| c.eq_ignore_ascii_case(name))
            .cloned()
    });
    if let Some(dt) = given {
        return Ok(EvenSampling {
            abscissa: found,
            interval: positive(dt, "--dt")?,
        });
    }
    let name = found.ok_or_else(|| {
        anyhow!(
            "{}: no {} column; give the sampling interval with --dt",
            path.display(),
            abscissa.join(" or ")
        )
    })?;
    let values = table.column(&name).unwrap_or_default();
    if values.len() < 2 {
        bail!("{}: fewer than two samples", path.display());
    }
    let interval = (values[values.len() - 1] - values[0]) / (values.len() - 1) as f64;
    let uneven = values
        .windows(2)
        .map(|w| ((w[1] - w[0]) - interval).abs())
        .fold(0.0, f64::max);
    if interval.is_nan() || interval <= 0.0 || uneven > 1e-6 * interval.abs().max(1e-300) + 1e-12 {
        bail!(
            "{}: the {name} column is not equally spaced (spacing {interval:e}, deviation {uneven:e}); resample it or give --dt",
            path.display()
        );
    }
    Ok(EvenSampling {
        abscissa: Some(name),
        interval,
    })
}

/// The values of column `name` of `table` (read from `path`), or an error
/// naming `option` and the columns there are.
pub fn sampled_column(
    path: &std::path::Path,
    table: &bifur::io::series::SeriesTable,
    name: &str,
    option: &str,
) -> Result<Vec<f64>> {
    table.column(name).ok_or_else(|| {
        anyhow!(
            "{option} {name}: not a column of {} (columns: {})",
            path.display(),
            table.columns.join(", ")
        )
    })
}
