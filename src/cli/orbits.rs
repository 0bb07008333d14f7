//! `bifur continue`: continue periodic orbits by shooting, from a Hopf point,
//! from a PD/BPC point of an orbit branch (branch switching), from any point of
//! a periodic branch, or from an orbit found by simulation.

use super::common::{duration, finite_number};
use super::common::{
    fixed_parameters, load_branch_start, needed, print_special_points, print_unlocated,
    problem_parameter, special_kind, ShootingTolerances, StepArgs, STEPS,
};
use super::progress::DelayedProgress;
use super::ranges::parse_range;
use super::{command_line, parse_assignment, ProblemArgs, EXIT_PARTIAL};
use anyhow::{anyhow, bail, Context, Result};
use bifur::cont::branch_switch::{switch_start, SwitchPoint};
use bifur::cont::critical::lowest_stable_parameter;
use bifur::cont::orbit_start::{
    classify_symmetry, orbit_from_simulation, start_from_hopf, start_from_orbit, HopfPoint,
    KnownOrbit, OrbitStart,
};
use bifur::cont::periodic::{
    dense_beyond, OrbitSymmetry, PeriodicOrbitProblem, ShootingMethod, ShootingSettings,
    NEWTON_PICARD_BOUND, NEWTON_PICARD_DIMENSION,
};
use bifur::cont::{BranchPoint, BranchSummary, ContinuationParams, SpecialKind};
use bifur::io::branch::{
    BranchHeader, BranchKind, BranchWriter, ShootingRecord, SimulationStart, StartRecord,
};
use bifur::io::recorders::{
    write_periodic_branch, Labelled, OrbitBranchStart, OrbitLayout, OrbitRun, RunError,
};
use bifur::ode::{IntegratorParams, MonodromyMethod};
use bifur::problem::Problem;
use clap::{Args, ValueEnum};
use std::path::{Path, PathBuf};

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Shooting {
    Single,
    Multiple,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Monodromy {
    /// Variational equations with the system's Jacobian.
    Variational,
    /// Internal numerical differentiation (no Jacobian needed).
    Ind,
}

/// How the shooting's Newton matrix is built.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Newton {
    /// The whole monodromy matrix (n² variational states).
    Dense,
    /// The monodromy on its dominant subspace (Newton–Picard).
    NewtonPicard,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Way {
    Up,
    Down,
}

#[derive(Args, Debug)]
pub struct ContinueArgs {
    #[command(flatten)]
    pub problem: ProblemArgs,
    /// The continuation parameter.
    #[arg(long)]
    pub par: String,
    /// Parameter range MIN:MAX (negative values allowed).
    #[arg(long, allow_hyphen_values = true)]
    pub range: String,
    /// Branch file to start from (with --point).
    #[arg(long, requires = "point")]
    pub from: Option<PathBuf>,
    /// Take up the periodic branch in this file (an interrupted run's,
    /// or one that ran out of points) after its last point, with the same
    /// options; the output holds the file's points and the new ones.
    #[arg(long, conflicts_with_all = ["from", "from_simulation"])]
    pub resume: Option<PathBuf>,
    /// Label of the start point in the --from file: HB1 (Hopf), PD1 or BPC1
    /// (branch switching), or any special point of a periodic branch.
    #[arg(long)]
    pub point: Option<String>,
    /// Start from an orbit found by time integration at --at P=VALUE.
    #[arg(long = "from-simulation", conflicts_with = "from", requires = "at")]
    pub from_simulation: bool,
    /// Parameter value for --from-simulation, as P=VALUE.
    #[arg(long, allow_hyphen_values = true)]
    pub at: Option<String>,
    /// Transient discarded before measuring the period [s].
    #[arg(value_parser = duration, long = "t-transient", default_value_t = 200.0)]
    pub t_transient: f64,
    /// Which way in the parameter to go from a simulated or already periodic
    /// start (branches from HB, PD, BPC go the way the new orbits grow).
    #[arg(long, value_enum, default_value_t = Way::Up)]
    pub direction: Way,
    /// Single or multiple shooting.
    #[arg(long, value_enum, default_value_t = Shooting::Single)]
    pub shooting: Shooting,
    /// Number of segments for multiple shooting (integrated in parallel).
    #[arg(long, default_value_t = 4)]
    pub segments: usize,
    /// How segment maps are computed.
    #[arg(long, value_enum)]
    pub monodromy: Option<Monodromy>,
    /// How Newton's matrix is built: the whole monodromy, or Newton–Picard
    /// on the dominant multipliers (single shooting). Default: Newton–Picard
    /// from 40 states on, dense below, and dense from the point where the
    /// dominant subspace needs more than a quarter of the states.
    #[arg(long, value_enum)]
    pub method: Option<Newton>,
    /// Newton–Picard: every multiplier (of the half-period map, for
    /// half-period orbits) above this modulus is computed. Default: 0.5.
    #[arg(value_parser = finite_number, long = "multiplier-bound")]
    pub multiplier_bound: Option<f64>,
    /// Amplitude of the first orbit when leaving an HB, PD or BPC point, in
    /// state units.
    #[arg(value_parser = finite_number, long, default_value_t = 1e-3)]
    pub amplitude: f64,
    #[command(flatten)]
    pub steps: StepArgs,
    #[command(flatten)]
    pub tolerances: ShootingTolerances,
    /// Weight of the orbit's unknowns against the parameter in the
    /// arclength (ds² = w Σ dy² + dp²). Default: 1/scale² with the model's
    /// state scale (1 for ODE problems; 1e-2 m for vehicles, so 1e4), so
    /// folds of cycles are rounded with steps of useful size instead of
    /// sharp corners that the step jumps across.
    #[arg(value_parser = finite_number, long = "state-weight")]
    pub state_weight: Option<f64>,
    /// Output branch file (bifur.branch/1).
    #[arg(short, long, default_value = "po.json")]
    pub output: PathBuf,
}

impl ContinueArgs {
    /// The shooting settings from the options, checked.
    fn shooting_settings(&self, problem: &Problem) -> Result<ShootingSettings> {
        if self.shooting == Shooting::Multiple && self.segments < 2 {
            bail!(
                "--segments {} : multiple shooting needs at least 2 segments",
                self.segments
            );
        }
        // The dense Newton matrix of multiple shooting: (m n + 2)² numbers.
        let unknowns = (self.segments * problem.system.dimension() + 2) as f64;
        if self.shooting == Shooting::Multiple {
            super::common::check_work(
                &format!("the Newton matrix of {} segments", self.segments),
                unknowns * unknowns * 8.0 / f64::from(1u32 << 30),
                2.0,
                "GiB",
                "use fewer --segments",
            )?;
        }
        let mut settings = ShootingSettings::for_system(problem.system.as_ref());
        settings.segments = if self.shooting == Shooting::Multiple {
            self.segments
        } else {
            1
        };
        settings.integrator = self.tolerances.integrator(IntegratorParams::default())?;
        let bound = self.multiplier_bound.unwrap_or(NEWTON_PICARD_BOUND);
        if !(bound > 0.0 && bound < 1.0) {
            bail!("--multiplier-bound {bound} must lie between 0 and 1");
        }
        let dimension = problem.system.dimension();
        let newton = self.method.unwrap_or(
            if dimension >= NEWTON_PICARD_DIMENSION
                && self.shooting == Shooting::Single
                && self.monodromy != Some(Monodromy::Ind)
            {
                Newton::NewtonPicard
            } else {
                Newton::Dense
            },
        );
        if newton == Newton::NewtonPicard {
            if self.shooting == Shooting::Multiple {
                bail!(
                    "--method newton-picard works with single shooting (not --shooting multiple)"
                );
            }
            if self.monodromy == Some(Monodromy::Ind) {
                bail!(
                    "--method newton-picard integrates variational equations (not --monodromy ind)"
                );
            }
            // Chosen by size, it gives way to dense shooting where the
            // subspace grows past n/4; chosen by name, it stays.
            let dense_beyond = self.method.is_none().then(|| dense_beyond(dimension));
            settings.method = ShootingMethod::NewtonPicard {
                bound,
                dense_beyond,
            };
        }
        if let Some(method) = self.monodromy {
            settings.monodromy = match method {
                Monodromy::Variational => MonodromyMethod::Variational,
                Monodromy::Ind => MonodromyMethod::InternalDifferentiation,
            };
        }
        Ok(settings)
    }

    /// The direction along the parameter of a start from an orbit.
    fn direction(&self) -> f64 {
        if self.direction == Way::Up {
            1.0
        } else {
            -1.0
        }
    }

    /// The file's record of the shooting.
    fn shooting_record(
        &self,
        settings: &ShootingSettings,
        symmetry: OrbitSymmetry,
    ) -> ShootingRecord {
        let (newton, multiplier_bound, dense_beyond) = match settings.method_for(symmetry) {
            ShootingMethod::Dense => ("dense", None, None),
            ShootingMethod::NewtonPicard {
                bound,
                dense_beyond,
            } => ("newton-picard", Some(bound), dense_beyond),
        };
        ShootingRecord {
            segments: settings.segments,
            symmetric_half_period: symmetry == OrbitSymmetry::HalfPeriod,
            orbit_symmetry: format!("{symmetry:?}").to_lowercase(),
            monodromy: format!("{:?}", settings.monodromy),
            rtol: self.tolerances.rtol,
            atol: self.tolerances.atol,
            method: "dop853".into(),
            newton: newton.into(),
            multiplier_bound,
            dense_beyond,
        }
    }
}

/// How the branch begins: a start to correct, or a file to resume.
struct Begin {
    start: Option<OrbitStart>,
    resumed: Option<super::resume::Resumed>,
    record: StartRecord,
    shooting: ShootingRecord,
    symmetry: OrbitSymmetry,
    /// The parameter at the first point (or at the resumed one).
    parameter: f64,
    /// The phase condition's first reference state.
    reference: Vec<f64>,
    /// What the report calls the start.
    label: String,
}

/// The start of the branch, from `--resume` or from [`branch_start`].
fn begin_branch(
    args: &ContinueArgs,
    problem: &mut Problem,
    index: usize,
    settings: &ShootingSettings,
    params: &ContinuationParams,
) -> Result<Begin> {
    if let Some(path) = &args.resume {
        let resumed = super::resume::read_resumed(path, problem, &args.par)?;
        let shooting = args.shooting_record(settings, resumed.symmetry);
        if serde_json::to_value(&shooting)? != serde_json::to_value(&resumed.shooting)? {
            bail!(
                "{}: the branch was shot with {}, these options give {}; resume with the same options",
                path.display(),
                serde_json::to_string(&resumed.shooting)?,
                serde_json::to_string(&shooting)?
            );
        }
        let n = problem.system.dimension();
        let parameter = *resumed.state.y.last().expect("a resume state has unknowns");
        return Ok(Begin {
            start: None,
            record: resumed.start.clone(),
            shooting,
            symmetry: resumed.symmetry,
            parameter,
            reference: resumed.state.y[..n].to_vec(),
            label: resumed
                .start
                .point
                .clone()
                .unwrap_or_else(|| "the start".into()),
            resumed: Some(resumed),
        });
    }
    let (start, record) = branch_start(args, problem, index, settings, params)?;
    Ok(Begin {
        parameter: *start.guess.last().expect("parameter"),
        shooting: args.shooting_record(settings, start.symmetry),
        symmetry: start.symmetry,
        reference: start.reference.clone(),
        label: record.point.clone().unwrap_or_else(|| "the start".into()),
        start: Some(start),
        resumed: None,
        record,
    })
}

/// Where the branch starts (`--from FILE --point LABEL` or
/// `--from-simulation --at P=VALUE`), and the file's record of it.
fn branch_start(
    args: &ContinueArgs,
    problem: &mut Problem,
    index: usize,
    settings: &ShootingSettings,
    params: &ContinuationParams,
) -> Result<(OrbitStart, StartRecord)> {
    if let Some(path) = &args.from {
        let label = args.point.as_deref().expect("clap requires --point");
        let start = start_from_file(args, problem, index, settings, params, path, label)?;
        let record = StartRecord {
            from: Some(path.display().to_string()),
            point: Some(label.to_string()),
            ..Default::default()
        };
        Ok((start, record))
    } else if args.from_simulation {
        let (start, simulation) = start_from_simulated(args, problem, index, settings)?;
        let record = StartRecord {
            from_simulation: Some(simulation),
            ..Default::default()
        };
        Ok((start, record))
    } else {
        bail!("say where the branch starts: --from FILE --point LABEL, or --from-simulation --at {}=VALUE", args.par);
    }
}

/// A start at point `label` of the branch file `path`: from a Hopf point,
/// by branch switching at a PD or BPC point, or on an orbit of the branch.
fn start_from_file(
    args: &ContinueArgs,
    problem: &mut Problem,
    index: usize,
    settings: &ShootingSettings,
    params: &ContinuationParams,
    path: &Path,
    label: &str,
) -> Result<OrbitStart> {
    let branch = load_branch_start(problem, &args.problem, path, label)?;
    let special = branch.special(label, path)?;
    let kind = special_kind(special, problem.system.dimension(), path, label)?;
    let (system, state) = (problem.system.as_ref(), &special.state);
    let data = &special.data;
    Ok(match kind {
        SpecialKind::Hopf => start_from_hopf(
            system,
            &HopfPoint {
                parameter: problem.parameters[index],
                state,
                omega: needed(&data.omega, "omega", path, label)?,
                re: &needed(&data.eigenvector_re, "eigenvector_re", path, label)?,
                im: &needed(&data.eigenvector_im, "eigenvector_im", path, label)?,
            },
            args.amplitude,
            settings,
        )?,
        SpecialKind::PeriodDoubling | SpecialKind::BranchPointOfCycles => {
            let direction = needed(&data.direction, "direction", path, label)?;
            let point = SwitchPoint {
                orbit: KnownOrbit {
                    parameters: &problem.parameters,
                    index,
                    state,
                    period: needed(&special.period, "period", path, label)?,
                },
                kind,
                direction: &direction,
                multipliers: special.multipliers.as_deref(),
            };
            let switched = switch_start(system, &point, args.amplitude, settings, params)?;
            if let Some(first) = switched.rejected.first() {
                println!(
                    "The first orbit from {label} with --amplitude {first:e} had left the bifurcation (its multipliers had crossed the unit circle again, Newton had gone back to the parent orbit, or it did not converge): started with {:e}",
                    switched.amplitude
                );
            }
            switched.start
        }
        SpecialKind::Bautin | SpecialKind::CuspOfCycles | SpecialKind::UserPoint => {
            bail!("{}: point '{label}' ({kind}) belongs to a two-parameter curve; start orbits from an HB, LPC, PD, BPC or NS point of a branch file", path.display())
        }
        SpecialKind::Fold | SpecialKind::BranchPoint => {
            bail!("{}: point '{label}' is a {kind} of equilibria; periodic orbits start from an HB point", path.display())
        }
        SpecialKind::FoldOfCycles | SpecialKind::NeimarkSacker => {
            let period = needed(&special.period, "period", path, label)?;
            let parameters = &problem.parameters;
            let symmetry =
                classify_symmetry(system, parameters, state, period, &settings.integrator);
            start_from_orbit(
                system,
                &KnownOrbit {
                    parameters,
                    index,
                    state,
                    period,
                },
                symmetry,
                args.direction(),
                settings,
            )?
        }
    })
}

/// The integrator of the simulations a start settles by (`--from-simulation`
/// here, every cell of `bifur explore`, so that its branches start on the
/// attractors its cells found).
pub(super) fn simulation_integrator() -> IntegratorParams {
    IntegratorParams {
        rtol: 1e-10,
        atol: 1e-12,
        ..Default::default()
    }
}

/// A start on the orbit a simulation at `--at` settles on, and the record
/// of it for the file.
fn start_from_simulated(
    args: &ContinueArgs,
    problem: &mut Problem,
    index: usize,
    settings: &ShootingSettings,
) -> Result<(OrbitStart, SimulationStart)> {
    let at = args.at.as_deref().expect("clap requires --at");
    let (name, value) = parse_assignment(at, "--at")?;
    if name != args.par {
        bail!(
            "--at {at}: give the continuation parameter, --at {}=VALUE",
            args.par
        );
    }
    problem
        .set_parameter(name, value)
        .map_err(|e| anyhow!("--at {at}: {e}"))?;
    let system = problem.system.as_ref();
    let (x0, period) = orbit_from_simulation(
        system,
        &problem.parameters,
        &problem.initial_state,
        args.t_transient,
        &simulation_integrator(),
    )
    .map_err(|e| anyhow!("--from-simulation at {at}: {e}"))?;
    let parameters = &problem.parameters;
    let symmetry = classify_symmetry(system, parameters, &x0, period, &settings.integrator);
    eprintln!(
        "simulation settled on an orbit of period {period:.8} ({})",
        match symmetry {
            OrbitSymmetry::HalfPeriod => "symmetric",
            OrbitSymmetry::Spatial => "inside the symmetry plane",
            OrbitSymmetry::None => "no symmetry used",
        }
    );
    let start = start_from_orbit(
        system,
        &KnownOrbit {
            parameters,
            index,
            state: &x0,
            period,
        },
        symmetry,
        args.direction(),
        settings,
    )?;
    let record = SimulationStart {
        at: value,
        t_transient: args.t_transient,
        period,
    };
    Ok((start, record))
}

/// What `continue` prints at the end: the file, the special points and
/// the branch's nonlinear critical value.
fn print_report(
    args: &ContinueArgs,
    summary: &BranchSummary,
    labels: &[Labelled],
    stability: &[(f64, bool)],
    start: (f64, &str),
) {
    println!(
        "{} orbits written to {} ({})",
        summary.points,
        args.output.display(),
        summary.stop
    );
    for l in labels {
        println!("  {}: {} = {:.10}", l.label, args.par, l.parameter);
    }
    let special: Vec<(f64, String, usize)> = labels
        .iter()
        .map(|l| (l.parameter, l.label.clone(), l.index))
        .collect();
    match lowest_stable_parameter(stability, &special, start) {
        Some((value, by)) if critical_value_reached(value, &by, stability, start, &summary.stop) => {
            println!(
                "nonlinear critical value of {} on this branch (lowest {} with a stable orbit): {value:.10} ({by})",
                args.par, args.par
            )
        }
        Some((value, by)) => println!(
            "nonlinear critical value of {} not determined: the lowest stable orbit so far is at {} = {value:.10} ({by}), but the branch {} before it reached a fold of cycles",
            args.par, args.par, summary.stop
        ),
        None => println!("no stable orbit on this branch"),
    }
    print_special_points(labels);
    print_unlocated(&summary.unlocated);
}

/// True when the lowest stable parameter `by` sets is the branch's: a fold
/// of cycles (LPC), the start (a Hopf point with stable orbits growing
/// above it), or the lower end of the range reached with stable orbits. A
/// regular orbit the branch stopped at, by failure or by its point budget,
/// says nothing about what lies below it.
pub(super) fn critical_value_reached(
    value: f64,
    by: &str,
    stability: &[(f64, bool)],
    start: (f64, &str),
    stop: &bifur::cont::StopReason,
) -> bool {
    if by.starts_with("LPC") {
        return true;
    }
    // Left the range where the lowest stable orbit is: at its lower end
    // (also a start on the range's end).
    if matches!(stop, bifur::cont::StopReason::LeftRange { parameter }
        if (value - parameter).abs() <= 1e-9 * parameter.abs().max(1.0))
    {
        return true;
    }
    if by == start.1 {
        // The orbits after the start must exist above it and be stable.
        return stability
            .get(1..3)
            .is_some_and(|next| next.iter().all(|&(p, stable)| stable && p > start.0));
    }
    false
}

/// The branch file with its header.
fn branch_file(
    args: &ContinueArgs,
    problem: &Problem,
    index: usize,
    shooting: ShootingRecord,
    start: StartRecord,
) -> Result<BranchWriter> {
    let system = problem.system.as_ref();
    let mut header = BranchHeader::new(
        BranchKind::Periodic,
        problem,
        &args.par,
        fixed_parameters(system, &problem.parameters, &[index]),
        system.state_names(),
        command_line(),
    );
    header.shooting = Some(shooting);
    header.start = Some(start);
    BranchWriter::create(&args.output, &header)
        .with_context(|| format!("cannot write {}", args.output.display()))
}

pub fn run(args: ContinueArgs) -> Result<i32> {
    let mut problem = args.problem.load_autonomous("continue")?;
    let range = parse_range(&args.range, "--range")?;
    if !(args.amplitude > 0.0 && args.amplitude.is_finite()) {
        bail!("--amplitude {} must be positive", args.amplitude);
    }
    let settings = args.shooting_settings(&problem)?;
    let index = problem_parameter(&problem, &args.par)?;
    let state_weight = args
        .state_weight
        .unwrap_or_else(|| problem.system.arclength_scale().powi(-2));
    let params = args
        .steps
        .params(STEPS, range, args.tolerances.newton_tol, state_weight)?;
    let begin = begin_branch(&args, &mut problem, index, &settings, &params)?;
    let params = match &begin.start {
        Some(start) => start.bounded(&params),
        None => params,
    };
    let p_start = begin.parameter;
    if p_start < range.0 || p_start > range.1 {
        bail!(
            "the start lies at {} = {p_start}, outside --range {}",
            args.par,
            args.range
        );
    }
    let system = problem.system.as_ref();
    let mut writer = branch_file(&args, &problem, index, begin.shooting, begin.record)?;
    if let Some(resumed) = &begin.resumed {
        writer.replay(&resumed.points, &resumed.special)?;
    }
    let mut parameters = problem.parameters.clone();
    parameters[index] = p_start;
    let dense_from = begin.resumed.as_ref().and_then(|r| r.dense_from);
    let mut shooting = settings.clone();
    if dense_from.is_some() {
        shooting.method = ShootingMethod::Dense;
    }
    let mut orbits = PeriodicOrbitProblem::new(
        system,
        parameters.clone(),
        index,
        shooting,
        begin.symmetry,
        &begin.reference,
    );
    orbits.dense_from = dense_from;
    let mut progress = DelayedProgress::new("continue", args.steps.max_points(&STEPS) as f64);
    let mut on_progress = |index: usize, point: &BranchPoint| {
        progress.branch_point("orbits", index, point);
    };
    let layout = OrbitLayout {
        system,
        parameters,
        index,
        segments: settings.segments,
        symmetry: begin.symmetry,
        profile: IntegratorParams {
            rtol: 1e-10,
            atol: 1e-12,
            ..Default::default()
        },
    };
    let start = match begin.resumed {
        Some(resumed) => OrbitBranchStart::Resume {
            state: resumed.state,
            labels: resumed.labels,
            stability: resumed.stability,
        },
        None => OrbitBranchStart::Fresh(begin.start.as_ref().expect("a fresh start")),
    };
    let run = write_periodic_branch(
        &mut orbits,
        start,
        &params,
        layout,
        &mut writer,
        &mut on_progress,
    )
    .map_err(|e| match e {
        RunError::Continuation(e) => anyhow!(
            "the first orbit did not converge: {e} (try a smaller --amplitude or another start)"
        ),
        write => write.into(),
    })?;
    progress.finish();
    let OrbitRun {
        summary,
        labels,
        stability,
    } = run;
    if let (Some(from), Some(beyond)) = (orbits.dense_from, settings.dense_limit()) {
        println!(
            "Newton–Picard shooting gave way to dense from {} = {from:.10}: the dominant subspace needed more than {beyond} of {} directions",
            args.par,
            system.dimension()
        );
    }
    print_report(
        &args,
        &summary,
        &labels,
        &stability,
        (p_start, &begin.label),
    );
    Ok(if summary.stop.is_failure() {
        EXIT_PARTIAL
    } else {
        0
    })
}
