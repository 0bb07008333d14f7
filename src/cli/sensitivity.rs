//! `bifur sensitivity`: how a Hopf point (the linear critical speed) or a
//! fold of cycles (the nonlinear one) of a branch file moves with every
//! other parameter and every number of the vehicle, ranked, as a
//! `bifur.sensitivity/1` file and a bar chart.

use super::common::{load_branch_start, needed, special_kind, ShootingTolerances};
use super::{command_line, ProblemArgs};
use anyhow::{anyhow, bail, Context, Result};
use bifur::cont::orbit_start::{classify_symmetry, start_from_orbit, KnownOrbit};
use bifur::cont::periodic::{PeriodicOrbitProblem, ShootingMethod, ShootingSettings};
use bifur::cont::sensitivity::{
    fold_of_cycles_sensitivities, hopf_point_sensitivities, Sensitivities,
};
use bifur::cont::SpecialKind;
use bifur::io::sensitivity::{SensitivityEntry, SensitivityFile, SENSITIVITY_FORMAT};
use bifur::models::{load_with_numbers_as_parameters, ExposedNumber};
use bifur::problem::Problem;
use bifur::system::System;
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct SensitivityArgs {
    #[command(flatten)]
    pub problem: ProblemArgs,
    /// Branch file holding the point (from `eq` for HB, `continue` for LPC).
    #[arg(long)]
    pub from: PathBuf,
    /// Label of the point: an HB (Hopf) point of equilibria or an LPC
    /// (fold of cycles).
    #[arg(long)]
    pub point: String,
    /// How many of the largest to print and draw.
    #[arg(long, default_value_t = 10)]
    pub top: usize,
    #[command(flatten)]
    pub tolerances: ShootingTolerances,
    /// Output file (bifur.sensitivity/1).
    #[arg(short, long, default_value = "sensitivity.json")]
    pub output: PathBuf,
    /// Bar chart of the largest elasticities (.svg or .png) [default: the
    /// output with .svg].
    #[arg(long)]
    pub chart: Option<PathBuf>,
    /// Differentiate only shard K of N (`K/N`: every N-th quantity, from the
    /// K-th; each shard refines the point itself) into a self-contained
    /// file; `bifur merge` joins the N files into the whole run's.
    #[arg(long, value_parser = super::common::shard)]
    pub shard: Option<bifur::io::shard::Shard>,
}

/// What is differentiated: the problem's parameters, then the vehicle's
/// numbers (as parameters of value 1 scaling them).
struct Quantities {
    problem: Problem,
    numbers: Vec<ExposedNumber>,
    declared: usize,
}

/// The problem with its vehicle's numbers as parameters, at the values of
/// `problem` (the branch's fixed parameters and any `--set`).
fn quantities(problem: &Problem) -> Result<Quantities> {
    let (mut expanded, numbers) = load_with_numbers_as_parameters(&problem.file)?;
    let names = problem.system.parameter_names();
    for (name, value) in names.iter().zip(&problem.parameters) {
        expanded
            .set_parameter(name, *value)
            .map_err(|e| anyhow!("{}: {e}", problem.file.display()))?;
    }
    Ok(Quantities {
        problem: expanded,
        numbers,
        declared: names.len(),
    })
}

/// The sensitivities at the point, every parameter but the continued one.
fn compute(
    args: &SensitivityArgs,
    quantities: &Quantities,
    special: &bifur::io::branch::SpecialRead,
    kind: SpecialKind,
    first: usize,
    asked: &[usize],
) -> Result<Sensitivities> {
    let system: &dyn System = quantities.problem.system.as_ref();
    let parameters = quantities.problem.parameters.clone();
    let (path, label) = (&args.from, &args.point);
    match kind {
        SpecialKind::Hopf => {
            let data = &special.data;
            let omega = needed(&data.omega, "omega", path, label)?;
            let re = needed(&data.eigenvector_re, "eigenvector_re", path, label)?;
            let im = needed(&data.eigenvector_im, "eigenvector_im", path, label)?;
            Ok(hopf_point_sensitivities(
                system,
                parameters,
                first,
                (&special.state, omega),
                (&re, &im),
                asked,
            )?)
        }
        SpecialKind::FoldOfCycles => {
            let period = needed(&special.period, "period", path, label)?;
            let mut settings = ShootingSettings::for_system(system);
            settings.integrator = args.tolerances.integrator(settings.integrator)?;
            // The left null vector needs the whole F_z.
            settings.method = ShootingMethod::Dense;
            let state = &special.state;
            let symmetry =
                classify_symmetry(system, &parameters, state, period, &settings.integrator);
            let orbit = KnownOrbit {
                parameters: &parameters,
                index: first,
                state,
                period,
            };
            let start = start_from_orbit(system, &orbit, symmetry, 1.0, &settings)?;
            let inner = PeriodicOrbitProblem::new(
                system,
                parameters.clone(),
                first,
                settings,
                start.symmetry,
                &start.reference,
            );
            Ok(fold_of_cycles_sensitivities(
                inner,
                &start.guess,
                asked,
            )?)
        }
        other => bail!(
            "{}: point '{label}' is a {other} point; sensitivity takes an HB point of equilibria (the linear critical value) or an LPC (a fold of cycles, the nonlinear one)",
            path.display()
        ),
    }
}

/// The ranked entries: each quantity's derivative and elasticity.
fn entries(
    quantities: &Quantities,
    asked: &[usize],
    sensitivities: &Sensitivities,
) -> Vec<SensitivityEntry> {
    let problem = &quantities.problem;
    let names = problem.system.parameter_names();
    let at = sensitivities.parameter;
    let mut entries: Vec<SensitivityEntry> = asked
        .iter()
        .zip(&sensitivities.derivatives)
        .map(|(&k, &d)| {
            if k < quantities.declared {
                let value = problem.parameters[k];
                SensitivityEntry {
                    rank: 0,
                    name: names[k].clone(),
                    kind: "parameter".into(),
                    value,
                    unit: problem.unit(&names[k]).map(str::to_string),
                    derivative: d,
                    elasticity: value * d / at,
                }
            } else {
                // d is per unit of the scale s (the number is v·s, s = 1).
                let number = &quantities.numbers[k - quantities.declared];
                SensitivityEntry {
                    rank: 0,
                    name: number.field.clone(),
                    kind: "number".into(),
                    value: number.value,
                    unit: None,
                    derivative: d / number.value,
                    elasticity: d / at,
                }
            }
        })
        .collect();
    rank(&mut entries);
    entries
}

/// Order `entries` by |elasticity|, largest first, ties by name, and
/// number their ranks from 1 (also what `bifur merge` does to shards).
pub fn rank(entries: &mut [SensitivityEntry]) {
    entries.sort_by(|a, b| {
        b.elasticity
            .abs()
            .total_cmp(&a.elasticity.abs())
            .then_with(|| a.name.cmp(&b.name))
    });
    for (rank, entry) in entries.iter_mut().enumerate() {
        entry.rank = rank + 1;
    }
}

pub fn run(args: SensitivityArgs) -> Result<i32> {
    let mut problem = args.problem.load_autonomous("sensitivity")?;
    let branch = load_branch_start(&mut problem, &args.problem, &args.from, &args.point)?;
    let special = branch.special(&args.point, &args.from)?;
    let kind = special_kind(special, problem.system.dimension(), &args.from, &args.point)?;
    if args.top == 0 {
        bail!("--top 0: give how many of the largest to print, 1 or more");
    }
    let quantities = quantities(&problem)?;
    let system = quantities.problem.system.as_ref();
    let first = system.parameter_index(&branch.parameter).ok_or_else(|| {
        anyhow!(
            "{}: parameter '{}' is not the problem's",
            args.from.display(),
            branch.parameter
        )
    })?;
    let quantities_all: Vec<usize> = (0..system.parameter_names().len())
        .filter(|&k| k != first)
        .collect();
    let items = quantities_all.len();
    let asked: Vec<usize> = quantities_all
        .into_iter()
        .enumerate()
        .filter(|(position, _)| bifur::io::shard::owned(args.shard, *position))
        .map(|(_, k)| k)
        .collect();
    if items == 0 {
        bail!(
            "problem '{}' has no parameter besides '{}' and no vehicle numbers: nothing to differentiate",
            problem.name,
            branch.parameter
        );
    }
    eprintln!(
        "{} {}: {} parameters and {} vehicle numbers",
        kind.label(),
        args.point,
        quantities.declared - 1,
        quantities.numbers.len()
    );
    let started = std::time::Instant::now();
    let sensitivities = compute(&args, &quantities, special, kind, first, &asked)?;
    let seconds = started.elapsed().as_secs_f64();
    let entries = entries(&quantities, &asked, &sensitivities);
    let unit = problem.unit(&branch.parameter).map(str::to_string);
    let file = SensitivityFile {
        format: SENSITIVITY_FORMAT.into(),
        problem: problem.name.clone(),
        problem_hash: problem.content_hash.clone(),
        command: command_line(),
        version: bifur::VERSION.into(),
        from: args.from.display().to_string(),
        point: args.point.clone(),
        point_type: kind.label().into(),
        parameter: branch.parameter.clone(),
        value: sensitivities.parameter,
        unit,
        defect: sensitivities.defect,
        note: NOTE.into(),
        shard: args
            .shard
            .map(|shard| bifur::io::shard::Shard { items, ..shard }),
        entries,
    };
    file.write(&args.output)
        .with_context(|| format!("cannot write {}", args.output.display()))?;
    report(&args, &file, seconds)?;
    Ok(0)
}

/// What the file's note says was differentiated.
const NOTE: &str = "derivatives of the point's value of the continued parameter, from the adjoint (Hopf) or left null vector (fold of cycles) of its defining system; every declared parameter and every non-zero number of the vehicle description that may be an expression (masses, inertias, stiffnesses, dampings, loads, contact and creep numbers, the suspension elements' attachment coordinates); an element written once with mirror: true is changed on both sides together (its y on both sides by the same distance outwards); an element's at2 that defaults to its at moves with it; bodies' x, link points, profiles and table settings are fixed geometry and not differentiated";

/// Print the largest entries and draw the chart.
fn report(args: &SensitivityArgs, file: &SensitivityFile, seconds: f64) -> Result<()> {
    let unit = file.unit.as_deref().unwrap_or("");
    println!(
        "{} {} at {} = {:.8} {unit} (defect {:.1e}); {} quantities in {seconds:.1} s",
        file.point_type,
        file.point,
        file.parameter,
        file.value,
        file.defect,
        file.entries.len()
    );
    println!(
        "{:>4}  {:<44} {:>13} {:>14} {:>11}",
        "rank", "quantity", "value", "derivative", "elasticity"
    );
    let shown = &file.entries[..args.top.min(file.entries.len())];
    for entry in shown {
        println!(
            "{:>4}  {:<44} {:>13.6e} {:>14.6e} {:>11.5}",
            entry.rank, entry.name, entry.value, entry.derivative, entry.elasticity
        );
    }
    println!("wrote {}", args.output.display());
    if file.shard.is_some() {
        // A shard's largest are not the run's: `bifur merge`, then plot.
        return Ok(());
    }
    let chart = args
        .chart
        .clone()
        .unwrap_or_else(|| args.output.with_extension("svg"));
    match draw_chart(file, shown.len(), &chart, None) {
        Ok(()) => println!("wrote {}", chart.display()),
        Err(e) => eprintln!("warning: no chart: {e}"),
    }
    Ok(())
}

/// The bar chart of `file`'s `top` largest elasticities into `chart`
/// (`sensitivity` draws it beside its file, `bifur plot` from a file),
/// titled `title` or by the point.
pub fn draw_chart(
    file: &SensitivityFile,
    top: usize,
    chart: &std::path::Path,
    title: Option<&str>,
) -> Result<(), bifur::plot::render::PlotError> {
    let shown = &file.entries[..top.min(file.entries.len())];
    let bars: Vec<(String, f64)> = shown
        .iter()
        .map(|e| (e.name.clone(), e.elasticity))
        .collect();
    let unit = file.unit.as_deref().unwrap_or("");
    let title = title.map_or_else(
        || {
            format!(
                "{} of {} ({} = {:.3} {unit}): the {} largest",
                file.point,
                file.problem,
                file.parameter,
                file.value,
                shown.len()
            )
        },
        str::to_string,
    );
    let label = format!("elasticity (q/{0}) d{0}/dq [-]", file.parameter);
    bifur::plot::render_bars(&bars, &title, &label, chart)
}
