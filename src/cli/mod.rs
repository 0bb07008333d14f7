//! Command-line interface: parse, check arguments into settings, call the
//! library, write results. One file per subcommand.
//!
//! Exit codes: 0 success; 2 error (nothing or nothing useful written);
//! 3 the run stopped early but wrote valid partial results.

mod comfort;
mod common;
mod conicity;
mod creep;
mod critical;
mod curve_resume;
mod eq;
mod explore;
mod fold2;
mod geometry;
mod info;
mod irregularity;
mod lyapunov;
mod maps;
mod merge;
mod orbits;
mod patch;
mod plot;
mod poincare;
mod profile;
mod progress;
mod ranges;
mod resume;
mod sensitivity;
mod simulate;
mod spectrum;
mod sweep;

use anyhow::{anyhow, Context, Result};
use bifur::models::load_problem;
use bifur::problem::{resolve_problem_path, Problem};
use clap::{Args, Parser, Subcommand};

/// Exit code for a run that stopped early but wrote valid partial results.
pub const EXIT_PARTIAL: i32 = 3;

#[derive(Parser)]
#[command(
    name = "bifur",
    version,
    about = "Continuation and bifurcation analysis for railway vehicle dynamics"
)]
struct Cli {
    /// Run even when the work is estimated above the limits (more than
    /// 1 GiB written, or a Newton matrix of more than 2 GiB, or a FASTSIM
    /// grid of more than a million elements).
    #[arg(long, global = true)]
    force: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Integrate a problem in time and write the time series.
    Simulate(simulate::SimulateArgs),
    /// Print the states, parameters and symmetry of a problem.
    Info(info::InfoArgs),
    /// Continue equilibria in one parameter: eigenvalues, Hopf points, folds.
    Eq(eq::EqArgs),
    /// Continue periodic orbits by shooting (from HB, PD, BPC or a simulation).
    Continue(orbits::ContinueArgs),
    /// Continue an LPC, PD, BPC or HB point in two parameters.
    Fold2(fold2::Fold2Args),
    /// Linear and nonlinear critical values against a second parameter.
    Critical(critical::CriticalArgs),
    /// Attractors from many starts over a parameter range, each continued.
    Explore(explore::ExploreArgs),
    /// How an HB or LPC point moves with every parameter and vehicle number, ranked.
    Sensitivity(sensitivity::SensitivityArgs),
    /// Equivalent conicity against amplitude from a Δr(y) function (EN 15302).
    Conicity(conicity::ConicityArgs),
    /// Creep forces of one contact (linear, Shen–Hedrick–Elkins, FASTSIM, Polach).
    Creep(creep::CreepArgs),
    /// Wheel/rail contact geometry table from wheel and rail profiles.
    Geometry(geometry::GeometryArgs),
    /// Read and smooth one wheel or rail profile; report its curvature.
    Profile(profile::ProfileArgs),
    /// Non-Hertzian contact patch of one wheel from the profiles, beside Hertz.
    Patch(patch::PatchArgs),
    /// Brute-force bifurcation diagram: ramp a parameter, record maxima.
    Sweep(sweep::SweepArgs),
    /// Poincaré section points (a plane, or every maximum of a state).
    Poincare(poincare::PoincareArgs),
    /// Lyapunov exponents of a problem, or of a measured series (--series).
    Lyapunov(lyapunov::LyapunovArgs),
    /// Map of the largest displacement after a disturbance over a 2-D grid.
    Transient(maps::TransientArgs),
    /// Map of the equilibrium's largest eigenvalue real part over a 2-D grid.
    Eigmap(maps::EigmapArgs),
    /// Plot result files (overlaid) to SVG or PNG.
    Plot(plot::PlotArgs),
    /// Join the files of a run cut by --shard K/N into the whole run's file.
    Merge(merge::MergeArgs),
    /// A random track from a published irregularity spectrum (ORE/ERRI B176).
    Irregularity(irregularity::IrregularityArgs),
    /// Power spectral densities of a series' columns, optionally low-passed.
    Spectrum(spectrum::SpectrumArgs),
    /// Sperling's ride comfort index Wz of a series' accelerations.
    Comfort(comfort::ComfortArgs),
}

/// The problem and the overrides every subcommand takes.
#[derive(Args, Clone, Debug)]
pub struct ProblemArgs {
    /// Problem file, or the name of a bundled problem in problems/ (e.g. lorenz).
    pub problem: String,
    /// Override a parameter: --set NAME=VALUE (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
    /// Override an initial state: --x0 NAME=VALUE (repeatable).
    #[arg(long = "x0", value_name = "NAME=VALUE")]
    pub x0: Vec<String>,
}

impl ProblemArgs {
    /// Load the problem and apply the overrides.
    pub fn load(&self) -> Result<Problem> {
        let path = resolve_problem_path(&self.problem)?;
        let mut problem = load_problem(&path)?;
        for assignment in &self.set {
            let (name, value) = parse_assignment(assignment, "--set")?;
            problem
                .set_parameter(name, value)
                .map_err(|e| anyhow!("--set {assignment}: {e}"))?;
        }
        for assignment in &self.x0 {
            let (name, value) = parse_assignment(assignment, "--x0")?;
            problem
                .set_initial_state(name, value)
                .map_err(|e| anyhow!("--x0 {assignment}: {e}"))?;
        }
        let given = self.given_states(&problem);
        if given.contains(&true) {
            let mut x = problem.initial_state.clone();
            for note in problem
                .system
                .complete_start(&problem.parameters, &mut x, &given)
            {
                eprintln!("note: {note}");
            }
            problem.initial_state = x;
        }
        Ok(problem)
    }

    /// Which of `problem`'s states `--x0` sets (for
    /// [`bifur::system::System::complete_start`]); names it does not know
    /// are [`ProblemArgs::load`]'s to refuse.
    pub fn given_states(&self, problem: &Problem) -> Vec<bool> {
        let mut given = vec![false; problem.system.dimension()];
        for assignment in &self.x0 {
            let index = parse_assignment(assignment, "--x0")
                .ok()
                .and_then(|(name, _)| problem.system.state_index(name));
            if let Some(i) = index {
                given[i] = true;
            }
        }
        given
    }

    /// [`ProblemArgs::load`] for the commands that look for equilibria and
    /// periodic orbits, which a time-dependent right-hand side has not.
    pub fn load_autonomous(&self, command: &str) -> Result<Problem> {
        let problem = self.load()?;
        if !problem.system.is_autonomous() {
            return Err(anyhow!(
                "{}: the right-hand side depends on time (t in an equation, track irregularities or a curve layout), so `bifur {command}` has no equilibria or periodic orbits to find; run `bifur simulate`, `sweep`, `transient` or `poincare`, or remove the time dependence",
                self.problem
            ));
        }
        Ok(problem)
    }
}

/// `NAME=VALUE` into its parts.
pub fn parse_assignment<'a>(text: &'a str, option: &str) -> Result<(&'a str, f64)> {
    let (name, value) = text
        .split_once('=')
        .ok_or_else(|| anyhow!("{option} {text}: expected NAME=VALUE, e.g. {option} mu=0.1"))?;
    let value: f64 = value
        .trim()
        .parse()
        .with_context(|| format!("{option} {text}: '{value}' is not a number"))?;
    Ok((name.trim(), value))
}

/// The command line as typed, for result files.
pub fn command_line() -> String {
    std::env::args().collect::<Vec<_>>().join(" ")
}

/// On the first SIGINT or SIGTERM, ask the run to finish the point it is
/// computing, write its file (`stop_reason: "interrupted"`) and exit 3; on
/// a second, exit at once with 130 (the partial file keeps what was
/// written).
fn handle_interrupts() {
    let result = ctrlc::set_handler(|| {
        if bifur::util::interrupted() {
            eprintln!("\ninterrupted again: stopping now");
            std::process::exit(130);
        }
        eprintln!("\ninterrupted: finishing the current point (again to stop at once)");
        bifur::util::request_interrupt();
    });
    if let Err(error) = result {
        eprintln!(
            "warning: interrupts cannot be caught ({error}); an interrupt loses the run's file"
        );
    }
}

/// Run the CLI and return the exit code.
pub fn run() -> i32 {
    handle_interrupts();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    common::FORCE.store(cli.force, std::sync::atomic::Ordering::Relaxed);
    let result = match cli.command {
        Command::Simulate(args) => simulate::run(args),
        Command::Info(args) => info::run(args),
        Command::Eq(args) => eq::run(args),
        Command::Continue(args) => orbits::run(args),
        Command::Fold2(args) => fold2::run(args),
        Command::Critical(args) => critical::run(args),
        Command::Explore(args) => explore::run(args),
        Command::Sensitivity(args) => sensitivity::run(args),
        Command::Conicity(args) => conicity::run(args),
        Command::Patch(args) => patch::run(args),
        Command::Creep(args) => creep::run(args),
        Command::Geometry(args) => geometry::run(args),
        Command::Profile(args) => profile::run(args),
        Command::Sweep(args) => sweep::run(args),
        Command::Poincare(args) => poincare::run(args),
        Command::Lyapunov(args) => lyapunov::run(args),
        Command::Transient(args) => maps::run_transient(args),
        Command::Eigmap(args) => maps::run_eigmap(args),
        Command::Plot(args) => plot::run(args),
        Command::Merge(args) => merge::run(args),
        Command::Irregularity(args) => irregularity::run(args),
        Command::Spectrum(args) => spectrum::run(args),
        Command::Comfort(args) => comfort::run(args),
    };
    match result {
        Ok(code) => code,
        Err(error) => {
            eprintln!("error: {error}");
            for cause in error.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            2
        }
    }
}
