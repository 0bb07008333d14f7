//! `bifur continue`: continue periodic orbits by shooting, from a Hopf point,
//! from a PD/BPC point of an orbit branch (branch switching), from any point of
//! a periodic branch, or from an orbit found by simulation.

use super::progress::DelayedProgress;
use super::ranges::parse_range;
use super::{command_line, parse_assignment, ProblemArgs, EXIT_PARTIAL};
use anyhow::{anyhow, bail, Context, Result};
use bifur::cont::critical::lowest_stable_parameter;
use bifur::cont::orbit_start::{
    classify_symmetry, orbit_from_simulation, start_from_hopf, start_from_orbit, start_from_switch,
    OrbitStart,
};
use bifur::cont::periodic::{orbit_profile, OrbitSymmetry, PeriodicOrbitProblem, ShootingSettings};
use bifur::cont::{
    trace_branch, BranchPoint, ContinuationObserver, ContinuationParams, SpecialKind, SpecialPoint,
};
use bifur::io::branch::{find_special, number_array, read_branch, BranchHeader, BranchWriter};
use bifur::ode::{IntegratorParams, Method, MonodromyMethod};
use bifur::system::System;
use clap::{Args, ValueEnum};
use serde_json::{json, Map, Value};
use std::path::PathBuf;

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
    #[arg(long = "t-transient", default_value_t = 200.0)]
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
    /// Amplitude of the first orbit when leaving an HB, PD or BPC point, in
    /// state units.
    #[arg(long, default_value_t = 1e-3)]
    pub amplitude: f64,
    /// Most points on the branch.
    #[arg(long = "max-points", default_value_t = 300)]
    pub max_points: usize,
    /// First arclength step.
    #[arg(long, default_value_t = 0.01)]
    pub ds: f64,
    /// Largest arclength step.
    #[arg(long = "ds-max", default_value_t = 0.1)]
    pub ds_max: f64,
    /// Relative tolerance of the shooting integrations.
    #[arg(long, default_value_t = 1e-11)]
    pub rtol: f64,
    /// Absolute tolerance of the shooting integrations.
    #[arg(long, default_value_t = 1e-13)]
    pub atol: f64,
    /// Tolerance of the variational equations' sensitivities when the
    /// Jacobian is a finite-difference one (default 1e-4; vehicles with
    /// second contact patches or a track layout): tighter gives a
    /// more accurate monodromy matrix, at more steps on stiff models.
    /// Exact Jacobians hold the sensitivities to rtol/atol.
    #[arg(long = "sensitivity-tol")]
    pub sensitivity_tol: Option<f64>,
    /// Newton's tolerance on each corrected point: it stops when the
    /// update is below tol·(1 + the largest unknown). Raise it (e.g. 1e-8)
    /// when the shooting map of a stiff model is accurate only to about its
    /// integration tolerance and Newton stagnates just above 1e-9.
    #[arg(long = "newton-tol", default_value_t = 1e-9)]
    pub newton_tol: f64,
    /// Weight of the orbit's unknowns against the parameter in the
    /// arclength (ds² = w Σ dy² + dp²). Railway states are millimetres in
    /// metres against speeds in m/s: `1e6` counts them in millimetres, so
    /// folds of cycles are rounded with steps of useful size instead of
    /// sharp corners that the step must shrink to pass.
    #[arg(long = "state-weight", default_value_t = 1.0)]
    pub state_weight: f64,
    /// Output branch file (bifur.branch/1).
    #[arg(short, long, default_value = "po.json")]
    pub output: PathBuf,
}

/// Writes orbit points and special points to the branch file.
struct OrbitRecorder<'a> {
    writer: &'a mut BranchWriter,
    system: &'a dyn System,
    parameters: Vec<f64>,
    index: usize,
    segments: usize,
    symmetry: OrbitSymmetry,
    profile_params: IntegratorParams,
    progress: DelayedProgress,
    labels: Vec<(String, f64, bool)>,
    /// `(parameter, stable)` of every orbit and `(parameter, label, index)`
    /// of every special point, for the nonlinear critical value.
    stability: Vec<(f64, bool)>,
    special: Vec<(f64, String, usize)>,
    last_stable: Option<bool>,
    error: Option<String>,
}

impl OrbitRecorder<'_> {
    fn multipliers(&self, spectrum: &[[f64; 2]]) -> (Value, Option<Value>) {
        if self.symmetry == OrbitSymmetry::HalfPeriod {
            let squared: Vec<[f64; 2]> = spectrum
                .iter()
                .map(|z| [z[0] * z[0] - z[1] * z[1], 2.0 * z[0] * z[1]])
                .collect();
            (json!(squared), Some(json!(spectrum)))
        } else {
            (json!(spectrum), None)
        }
    }

    fn base_record(&self, point: &BranchPoint) -> Map<String, Value> {
        let n = self.system.dimension();
        let x0 = &point.y[..n];
        let period = point.y[self.segments * n];
        let mut p = self.parameters.clone();
        p[self.index] = point.parameter();
        let mut record = Map::new();
        record.insert("par".into(), json!(point.parameter()));
        record.insert("state".into(), json!(x0));
        record.insert("period".into(), json!(period));
        match orbit_profile(self.system, &p, x0, period, &self.profile_params) {
            Ok(profile) => {
                let names = self.system.state_names();
                let max: Map<String, Value> = names
                    .iter()
                    .zip(&profile.max)
                    .map(|(k, v)| (k.clone(), json!(v)))
                    .collect();
                let min: Map<String, Value> = names
                    .iter()
                    .zip(&profile.min)
                    .map(|(k, v)| (k.clone(), json!(v)))
                    .collect();
                record.insert("max".into(), Value::Object(max));
                record.insert("min".into(), Value::Object(min));
                record.insert("norm".into(), json!(profile.l2_norm));
            }
            Err(e) => {
                record.insert("profile_error".into(), json!(e.to_string()));
            }
        }
        record.insert("stable".into(), json!(point.analysis.stable));
        if self.system.symmetry().is_some() {
            record.insert(
                "symmetric".into(),
                json!(self.symmetry == OrbitSymmetry::HalfPeriod),
            );
        }
        let (multipliers, half) = self.multipliers(&point.analysis.spectrum);
        record.insert("multipliers".into(), multipliers);
        if let Some(half) = half {
            record.insert("half_period_multipliers".into(), half);
        }
        record.insert(
            "trivial_multiplier_error".into(),
            json!(point.analysis.accuracy),
        );
        if !point.analysis.reliable {
            record.insert("detection_suspended".into(), json!(true));
        }
        record
    }
}

impl ContinuationObserver for OrbitRecorder<'_> {
    fn on_point(&mut self, index: usize, point: &BranchPoint) -> bool {
        let mut record = Map::new();
        record.insert("index".into(), json!(index));
        record.append(&mut self.base_record(point));
        record.insert("newton_iterations".into(), json!(point.newton_iterations));
        if let Err(e) = self.writer.push_point(&Value::Object(record)) {
            self.error = Some(e.to_string());
            return false;
        }
        let (p, stable) = (point.parameter(), point.analysis.stable);
        self.stability.push((p, stable));
        self.last_stable = Some(stable);
        self.progress.update(index as f64, || {
            format!(
                "{} orbits, par = {p:.6}, {}",
                index + 1,
                if stable { "stable" } else { "unstable" }
            )
        });
        true
    }

    fn on_special(&mut self, special: &SpecialPoint) {
        let mut record = Map::new();
        record.insert("index".into(), json!(special.after_index));
        record.append(&mut self.base_record(&special.point));
        record.insert(
            "bracket".into(),
            json!([special.bracket.0, special.bracket.1]),
        );
        for (name, values) in &special.data {
            record.insert((*name).into(), json!(values));
        }
        match self.writer.push_special(special.kind.label(), record) {
            Ok(label) => {
                self.special.push((
                    special.point.parameter(),
                    label.clone(),
                    special.after_index,
                ));
                self.labels.push((
                    label,
                    special.point.parameter(),
                    special.point.analysis.stable,
                ))
            }
            Err(e) => self.error = Some(e.to_string()),
        }
    }
}

pub(super) fn field_f64(
    value: &Value,
    field: &str,
    path: &std::path::Path,
    label: &str,
) -> Result<f64> {
    value.get(field).and_then(Value::as_f64).ok_or_else(|| {
        anyhow!(
            "{}: point '{label}' has no number '{field}'",
            path.display()
        )
    })
}

pub(super) fn field_vec(
    value: &Value,
    field: &str,
    path: &std::path::Path,
    label: &str,
) -> Result<Vec<f64>> {
    number_array(value, field).ok_or_else(|| {
        anyhow!(
            "{}: point '{label}' has no numeric array '{field}'",
            path.display()
        )
    })
}

/// Read a branch file for a start at point `label`: apply its fixed
/// parameters, the point's parameter value, then the user's `--set` (except
/// on the branch parameter). Returns the branch and its parameter name.
pub(super) fn load_branch_start(
    problem: &mut bifur::problem::Problem,
    args: &ProblemArgs,
    path: &std::path::Path,
    label: &str,
) -> Result<(Value, String)> {
    let branch = read_branch(path).map_err(|e| anyhow!(e))?;
    let special = find_special(&branch, label, path).map_err(|e| anyhow!(e))?;
    // The branch's fixed parameters, then any --set on top.
    if let Some(fixed) = branch.get("fixed").and_then(Value::as_object) {
        for (name, value) in fixed {
            if let Some(v) = value.as_f64() {
                problem
                    .set_parameter(name, v)
                    .map_err(|e| anyhow!("{}: {e}", path.display()))?;
            }
        }
    }
    let branch_parameter = branch
        .get("parameter")
        .and_then(Value::as_str)
        .unwrap_or_default()
        .to_string();
    let par_value = field_f64(special, "par", path, label)?;
    problem
        .set_parameter(&branch_parameter, par_value)
        .map_err(|e| anyhow!("{}: field 'parameter': {e}", path.display()))?;
    for assignment in &args.set {
        let (name, value) = parse_assignment(assignment, "--set")?;
        if name != branch_parameter {
            problem
                .set_parameter(name, value)
                .map_err(|e| anyhow!("--set {assignment}: {e}"))?;
        }
    }
    Ok((branch, branch_parameter))
}

/// Where the branch starts (`--from FILE --point LABEL` or
/// `--from-simulation --at P=VALUE`), and how, for the file's `start`.
fn branch_start(
    args: &ContinueArgs,
    problem: &mut bifur::problem::Problem,
    index: usize,
    settings: &ShootingSettings,
) -> Result<(OrbitStart, Map<String, Value>)> {
    let mut started_from = Map::new();
    let start = if let Some(path) = &args.from {
        let label = args.point.as_deref().expect("clap requires --point");
        started_from.insert("from".into(), json!(path.display().to_string()));
        started_from.insert("point".into(), json!(label));
        start_from_file(args, problem, index, settings, path, label)?
    } else if args.from_simulation {
        let (start, record) = start_from_simulated(args, problem, index, settings)?;
        started_from.insert("from_simulation".into(), record);
        start
    } else {
        bail!("say where the branch starts: --from FILE --point LABEL, or --from-simulation --at {}=VALUE", args.par);
    };
    Ok((start, started_from))
}

/// The direction along the parameter of a start from an orbit.
fn direction(args: &ContinueArgs) -> f64 {
    if args.direction == Way::Up {
        1.0
    } else {
        -1.0
    }
}

/// A start at point `label` of the branch file `path`: from a Hopf point,
/// by branch switching at a PD or BPC point, or on an orbit of the branch.
fn start_from_file(
    args: &ContinueArgs,
    problem: &mut bifur::problem::Problem,
    index: usize,
    settings: &ShootingSettings,
    path: &std::path::Path,
    label: &str,
) -> Result<OrbitStart> {
    let direction = direction(args);
    let (branch, _) = load_branch_start(problem, &args.problem, path, label)?;
    let special = find_special(&branch, label, path).map_err(|e| anyhow!(e))?;
    let (kind, state) =
        super::common::special_kind_and_state(special, problem.system.dimension(), path, label)?;
    let system = problem.system.as_ref();
    let p_start = problem.parameters[index];
    Ok(match kind {
        SpecialKind::Hopf => {
            let omega = field_f64(special, "omega", path, label)?;
            let re = field_vec(special, "eigenvector_re", path, label)?;
            let im = field_vec(special, "eigenvector_im", path, label)?;
            start_from_hopf(
                system,
                p_start,
                &state,
                omega,
                &re,
                &im,
                args.amplitude,
                settings,
            )?
        }
        SpecialKind::PeriodDoubling | SpecialKind::BranchPointOfCycles => {
            let period = field_f64(special, "period", path, label)?;
            let w = field_vec(special, "direction", path, label)?;
            start_from_switch(
                system,
                &problem.parameters,
                index,
                kind,
                &state,
                period,
                &w,
                args.amplitude,
                settings,
            )?
        }
        SpecialKind::Bautin | SpecialKind::CuspOfCycles | SpecialKind::UserPoint => {
            bail!("{}: point '{label}' ({kind}) belongs to a two-parameter curve; start orbits from an HB, LPC, PD, BPC or NS point of a branch file", path.display())
        }
        SpecialKind::Fold | SpecialKind::BranchPoint => {
            bail!("{}: point '{label}' is a {kind} of equilibria; periodic orbits start from an HB point", path.display())
        }
        SpecialKind::FoldOfCycles | SpecialKind::NeimarkSacker => {
            let period = field_f64(special, "period", path, label)?;
            let symmetry = classify_symmetry(
                system,
                &problem.parameters,
                &state,
                period,
                &settings.integrator,
            );
            start_from_orbit(
                system,
                &problem.parameters,
                index,
                &state,
                period,
                symmetry,
                direction,
                settings,
            )?
        }
    })
}

/// A start on the orbit a simulation at `--at` settles on, and the record
/// of it for the file.
fn start_from_simulated(
    args: &ContinueArgs,
    problem: &mut bifur::problem::Problem,
    index: usize,
    settings: &ShootingSettings,
) -> Result<(OrbitStart, Value)> {
    let direction = direction(args);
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
    let integration = IntegratorParams {
        rtol: 1e-10,
        atol: 1e-12,
        ..Default::default()
    };
    let (x0, period) = orbit_from_simulation(
        system,
        &problem.parameters,
        &problem.initial_state,
        args.t_transient,
        &integration,
    )
    .map_err(|e| anyhow!("--from-simulation at {at}: {e}"))?;
    let symmetry = classify_symmetry(
        system,
        &problem.parameters,
        &x0,
        period,
        &settings.integrator,
    );
    let record = json!({"at": value, "t_transient": args.t_transient, "period": period});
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
        &problem.parameters,
        index,
        &x0,
        period,
        symmetry,
        direction,
        settings,
    )?;
    Ok((start, record))
}

impl ContinueArgs {
    /// The shooting settings from the options, checked.
    fn shooting_settings(&self, system: &dyn System) -> Result<ShootingSettings> {
        if self.shooting == Shooting::Multiple && self.segments < 2 {
            bail!(
                "--segments {} : multiple shooting needs at least 2 segments",
                self.segments
            );
        }
        let mut settings = ShootingSettings::for_system(system);
        settings.segments = if self.shooting == Shooting::Multiple {
            self.segments
        } else {
            1
        };
        settings.integrator = IntegratorParams {
            method: Method::Dop853,
            rtol: self.rtol,
            atol: self.atol,
            sensitivity_tolerance: self.sensitivity_tol,
            ..Default::default()
        };
        settings.integrator.validate()?;
        if let Some(method) = self.monodromy {
            settings.monodromy = match method {
                Monodromy::Variational => MonodromyMethod::Variational,
                Monodromy::Ind => MonodromyMethod::InternalDifferentiation,
            };
        }
        Ok(settings)
    }

    /// The continuation settings over the range `low..high`, checked.
    fn continuation_params(&self, low: f64, high: f64) -> Result<ContinuationParams> {
        let params = ContinuationParams {
            ds: self.ds,
            ds_max: self.ds_max,
            max_points: self.max_points,
            parameter_min: low,
            parameter_max: high,
            newton_tolerance: self.newton_tol,
            state_weight: self.state_weight,
            ..Default::default()
        };
        params.validate()?;
        Ok(params)
    }
}

/// What `continue` prints at the end: the file, the special points and
/// the branch's nonlinear critical value.
fn print_report(
    args: &ContinueArgs,
    summary: &bifur::cont::BranchSummary,
    labels: &[(String, f64, bool)],
    stability: &[(f64, bool)],
    special_points: &[(f64, String, usize)],
    start: (f64, &str),
) {
    println!(
        "{} orbits written to {} ({})",
        summary.points,
        args.output.display(),
        summary.stop
    );
    for (label, p, _) in labels {
        println!("  {label}: {} = {p:.10}", args.par);
    }
    match lowest_stable_parameter(stability, special_points, start) {
        Some((value, by)) => println!(
            "nonlinear critical value of {} on this branch (lowest {} with a stable orbit): {value:.10} ({by})",
            args.par, args.par
        ),
        None => println!("no stable orbit on this branch"),
    }
    let list: Vec<&str> = labels.iter().map(|(l, _, _)| l.as_str()).collect();
    println!(
        "special points: {}",
        if list.is_empty() {
            "none".into()
        } else {
            list.join(" ")
        }
    );
}

pub fn run(args: ContinueArgs) -> Result<i32> {
    let mut problem = args.problem.load_autonomous("continue")?;
    let (low, high) = parse_range(&args.range, "--range")?;
    if !(args.amplitude > 0.0 && args.amplitude.is_finite()) {
        bail!("--amplitude {} must be positive", args.amplitude);
    }
    let settings = args.shooting_settings(problem.system.as_ref())?;
    let names: Vec<String> = problem.system.parameter_names().to_vec();
    let index = names.iter().position(|n| *n == args.par).ok_or_else(|| {
        anyhow!(
            "--par {}: not a parameter of '{}' (parameters: {})",
            args.par,
            problem.name,
            names.join(", ")
        )
    })?;
    let params = args.continuation_params(low, high)?;
    let (start, started_from) = branch_start(&args, &mut problem, index, &settings)?;
    let p_start = *start.guess.last().expect("parameter");
    if p_start < low || p_start > high {
        bail!(
            "the start lies at {} = {p_start}, outside --range {}",
            args.par,
            args.range
        );
    }
    let system = problem.system.as_ref();
    let mut extra = Map::new();
    extra.insert(
        "shooting".into(),
        json!({
            "segments": settings.segments,
            "symmetric_half_period": start.symmetry == OrbitSymmetry::HalfPeriod,
            "orbit_symmetry": format!("{:?}", start.symmetry).to_lowercase(),
            "monodromy": format!("{:?}", settings.monodromy),
            "rtol": args.rtol, "atol": args.atol, "method": "dop853",
        }),
    );
    let start_label = started_from
        .get("point")
        .and_then(Value::as_str)
        .unwrap_or("the start")
        .to_string();
    extra.insert("start".into(), Value::Object(started_from));
    let header = BranchHeader {
        kind: "periodic",
        problem: problem.name.clone(),
        parameter: args.par.clone(),
        fixed: names
            .iter()
            .zip(&problem.parameters)
            .filter(|(n, _)| **n != args.par)
            .map(|(n, v)| (n.clone(), *v))
            .collect(),
        states: system.state_names().to_vec(),
        command: command_line(),
        extra,
    };
    let mut writer = BranchWriter::create(&args.output, &header)
        .with_context(|| format!("cannot write {}", args.output.display()))?;
    let mut parameters = problem.parameters.clone();
    parameters[index] = p_start;
    let mut orbits = PeriodicOrbitProblem::new(
        system,
        parameters.clone(),
        index,
        settings.clone(),
        start.symmetry,
        &start.reference,
    );
    let mut recorder = OrbitRecorder {
        writer: &mut writer,
        system,
        parameters,
        index,
        segments: settings.segments,
        symmetry: start.symmetry,
        profile_params: IntegratorParams {
            rtol: 1e-10,
            atol: 1e-12,
            ..Default::default()
        },
        progress: DelayedProgress::new("continue", args.max_points as f64),
        labels: Vec::new(),
        stability: Vec::new(),
        special: Vec::new(),
        last_stable: None,
        error: None,
    };
    let started = std::time::Instant::now();
    let outcome = trace_branch(
        &mut orbits,
        &start.guess,
        &start.constraint,
        &start.orientation,
        &params,
        &mut recorder,
    );
    recorder.progress.finish();
    if let Some(e) = recorder.error.take() {
        bail!("writing the branch file failed: {e}");
    }
    let labels = std::mem::take(&mut recorder.labels);
    let stability = std::mem::take(&mut recorder.stability);
    let special_points = std::mem::take(&mut recorder.special);
    let stats = json!({
        "integration": orbits.stats,
        "seconds": started.elapsed().as_secs_f64(),
    });
    let summary = match outcome {
        Ok(summary) => summary,
        Err(error) => {
            writer.finish(
                &format!("the first orbit did not converge: {error}"),
                false,
                &stats,
            )?;
            bail!("the first orbit did not converge: {error} (try a smaller --amplitude or another start)");
        }
    };
    writer.finish(
        &summary.stop.to_string(),
        !summary.stop.is_failure(),
        &json!({
            "points": summary.points,
            "newton_iterations": summary.newton_iterations,
            "integration": orbits.stats,
            "seconds": started.elapsed().as_secs_f64(),
        }),
    )?;
    print_report(
        &args,
        &summary,
        &labels,
        &stability,
        &special_points,
        (p_start, &start_label),
    );
    Ok(if summary.stop.is_failure() {
        EXIT_PARTIAL
    } else {
        0
    })
}
