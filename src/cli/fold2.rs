//! `bifur fold2`: continue a fold of cycles (LPC) or a Hopf point (HB) of
//! a branch file in two parameters, writing a `bifur.curve/1` file point by
//! point: the nonlinear or linear critical speed against a second parameter.

use super::common::parameter_index;
use super::orbits::{field_f64, field_vec, load_branch_start};
use super::progress::DelayedProgress;
use super::ranges::parse_range;
use super::{command_line, ProblemArgs, EXIT_PARTIAL};
use anyhow::{anyhow, bail, Context, Result};
use bifur::cont::fold_curve::{CycleCurve, CycleCurveKind};
use bifur::cont::hopf_curve::HopfCurveProblem;
use bifur::cont::orbit_start::{classify_symmetry, start_from_orbit};
use bifur::cont::periodic::{OrbitSymmetry, PeriodicOrbitProblem, ShootingSettings};
use bifur::cont::{
    trace_branch, BranchPoint, ContinuationObserver, ContinuationParams, ContinuationProblem,
    SpecialKind, SpecialPoint,
};
use bifur::io::branch::find_special;
use bifur::io::results::ResultFile;
use bifur::ode::IntegratorParams;
use bifur::system::System;
use clap::Args;
use serde_json::{json, Map, Value};
use std::cell::RefCell;
use std::collections::{HashMap, VecDeque};
use std::path::PathBuf;
use std::rc::Rc;

#[derive(Args, Debug)]
pub struct Fold2Args {
    #[command(flatten)]
    pub problem: ProblemArgs,
    /// Branch file holding the start point.
    #[arg(long)]
    pub from: PathBuf,
    /// Label of the start point: an LPC (fold of cycles) or HB (Hopf) point.
    #[arg(long)]
    pub point: String,
    /// The first parameter (the branch file's parameter).
    #[arg(long)]
    pub par: String,
    /// The second parameter.
    #[arg(long)]
    pub par2: String,
    /// Range of the second parameter MIN:MAX; the curve is traced both ways
    /// from the start until it leaves it.
    #[arg(long, allow_hyphen_values = true)]
    pub range2: String,
    /// Range of the first parameter; the curve stops where it leaves it.
    #[arg(long, allow_hyphen_values = true)]
    pub range: Option<String>,
    /// Values of the second parameter at which to report user points (UZ),
    /// comma-separated.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub mark: Vec<f64>,
    /// Most points per direction.
    #[arg(long = "max-points", default_value_t = 300)]
    pub max_points: usize,
    /// First arclength step.
    #[arg(long, default_value_t = 0.01)]
    pub ds: f64,
    /// Largest arclength step.
    #[arg(long = "ds-max", default_value_t = 0.05)]
    pub ds_max: f64,
    /// Shooting segments for fold-of-cycles curves (1: single shooting).
    #[arg(long, default_value_t = 1)]
    pub segments: usize,
    /// Relative tolerance of the shooting integrations.
    #[arg(long, default_value_t = 1e-11)]
    pub rtol: f64,
    /// Absolute tolerance of the shooting integrations.
    #[arg(long, default_value_t = 1e-13)]
    pub atol: f64,
    /// Tolerance of the variational sensitivities with a finite-difference
    /// Jacobian (default 1e-4), as for `continue`.
    #[arg(long = "sensitivity-tol")]
    pub sensitivity_tol: Option<f64>,
    /// Newton's tolerance on each corrected point: it stops when the
    /// update is below tol·(1 + the largest unknown). Raise it (e.g. 1e-8)
    /// when the shooting map of a stiff model is accurate only to about its
    /// integration tolerance and Newton stagnates just above 1e-9.
    #[arg(long = "newton-tol", default_value_t = 1e-9)]
    pub newton_tol: f64,
    /// Output curve file (bifur.curve/1).
    #[arg(short, long, default_value = "curve.json")]
    pub output: PathBuf,
}

/// The curve being continued.
#[derive(Clone)]
enum Curve<'a> {
    Hopf(HopfCurveProblem<'a, dyn System + 'a>),
    Fold(Box<CycleCurve<'a, dyn System + 'a>>),
}

struct CurveRecorder<'a> {
    file: &'a mut ResultFile,
    n: usize,
    segments: usize,
    symmetric: bool,
    kind: SpecialKind,
    run: usize,
    skip_first: bool,
    first_range: (f64, f64),
    special: Vec<Value>,
    counts: HashMap<&'static str, usize>,
    labels: Vec<String>,
    progress: DelayedProgress,
    /// Extra fields of recently analysed points (Lyapunov coefficient,
    /// fold side), looked up by the point's unknowns.
    log: ExtrasLog,
    error: Option<std::io::Error>,
    left_range: Option<f64>,
    points: usize,
    /// Where P sits in the unknowns, counted from the end (Q is last; NS
    /// curves have κ between).
    p_from_end: usize,
}

impl CurveRecorder<'_> {
    fn record(&self, point: &BranchPoint) -> Map<String, Value> {
        let y = &point.y;
        let k = y.len();
        let mut record = Map::new();
        record.insert("run".into(), json!(self.run));
        record.insert("par".into(), json!([y[k - self.p_from_end], y[k - 1]]));
        record.insert("state".into(), json!(&y[..self.n]));
        if self.kind == SpecialKind::NeimarkSacker {
            // κ = cos θ of the multiplier pair e^{±iθ}.
            let kappa = y[k - 2];
            record.insert("kappa".into(), json!(kappa));
            record.insert("angle".into(), json!(kappa.clamp(-1.0, 1.0).acos()));
        }
        match self.kind {
            SpecialKind::Hopf => {
                record.insert("omega".into(), json!(y[3 * self.n]));
                record.insert(
                    "period".into(),
                    json!(2.0 * std::f64::consts::PI / y[3 * self.n]),
                );
            }
            _ => {
                record.insert("period".into(), json!(y[self.segments * self.n]));
                if self.symmetric {
                    // The spectrum is that of the half-period map H; M = H².
                    let squared: Vec<[f64; 2]> = point
                        .analysis
                        .spectrum
                        .iter()
                        .map(|z| [z[0] * z[0] - z[1] * z[1], 2.0 * z[0] * z[1]])
                        .collect();
                    record.insert("multipliers".into(), json!(squared));
                    record.insert(
                        "half_period_multipliers".into(),
                        json!(point.analysis.spectrum),
                    );
                } else {
                    record.insert("multipliers".into(), json!(point.analysis.spectrum));
                }
            }
        }
        if let Some((_, extra)) = self.log.borrow().iter().rev().find(|(z, _)| *z == point.y) {
            for (key, value) in extra {
                record.insert(key.clone(), value.clone());
            }
        }
        record.insert("newton_iterations".into(), json!(point.newton_iterations));
        record
    }
}

impl ContinuationObserver for CurveRecorder<'_> {
    fn on_point(&mut self, index: usize, point: &BranchPoint) -> bool {
        let k = point.y.len();
        let p = point.y[k - self.p_from_end];
        if p < self.first_range.0 || p > self.first_range.1 {
            self.left_range = Some(p);
            return false;
        }
        if self.skip_first && index == 0 {
            return true;
        }
        let mut record = Map::new();
        record.insert("index".into(), json!(self.points));
        record.append(&mut self.record(point));
        if let Err(e) = self.file.push(&Value::Object(record)) {
            self.error = Some(e);
            return false;
        }
        self.points += 1;
        let q = point.y[k - 1];
        self.progress.update(index as f64, || {
            format!("{} points, ({p:.6}, {q:.6})", index + 1)
        });
        true
    }

    fn on_special(&mut self, special: &SpecialPoint) {
        let stem = special.kind.label();
        let count = self.counts.entry(stem).or_insert(0);
        *count += 1;
        let label = format!("{stem}{count}");
        let mut record = Map::new();
        record.insert("label".into(), json!(label));
        record.insert("type".into(), json!(stem));
        record.insert("index".into(), json!(self.points));
        record.append(&mut self.record(&special.point));
        self.special.push(Value::Object(record));
        self.labels.push(format!(
            "{label} at ({:.8}, {:.8})",
            special.point.y[special.point.y.len() - self.p_from_end],
            special.point.parameter()
        ));
        if let Err(e) = self.file.set_trailer("special", &self.special) {
            self.error = Some(e);
        }
    }
}

type ExtrasLog = Rc<RefCell<VecDeque<(Vec<f64>, Map<String, Value>)>>>;

/// Wraps a curve problem to log per-point extras for the recorder.
struct Observed<'a, 'b> {
    curve: &'b mut Curve<'a>,
    log: ExtrasLog,
}

impl ContinuationProblem for Observed<'_, '_> {
    fn equations(&self) -> usize {
        match &self.curve {
            Curve::Hopf(c) => c.equations(),
            Curve::Fold(c) => c.equations(),
        }
    }
    fn evaluate(
        &mut self,
        y: &[f64],
        residual: &mut [f64],
        jacobian: &mut faer::Mat<f64>,
    ) -> Result<(), bifur::cont::ContError> {
        match &mut self.curve {
            Curve::Hopf(c) => c.evaluate(y, residual, jacobian),
            Curve::Fold(c) => c.evaluate(y, residual, jacobian),
        }
    }
    fn analyse(
        &mut self,
        y: &[f64],
        jacobian: &faer::Mat<f64>,
        tangent: &[f64],
    ) -> Result<bifur::cont::PointAnalysis, bifur::cont::ContError> {
        let analysis = match &mut self.curve {
            Curve::Hopf(c) => c.analyse(y, jacobian, tangent),
            Curve::Fold(c) => c.analyse(y, jacobian, tangent),
        }?;
        let mut log = self.log.borrow_mut();
        if log.len() >= 64 {
            log.pop_front();
        }
        log.push_back((y.to_vec(), extras(self.curve)));
        Ok(analysis)
    }
    fn accept(&mut self, y: &[f64]) {
        match &mut self.curve {
            Curve::Hopf(c) => c.accept(y),
            Curve::Fold(c) => c.accept(y),
        }
    }
    fn parameter_unknowns(&self) -> usize {
        match &self.curve {
            Curve::Hopf(c) => c.parameter_unknowns(),
            Curve::Fold(c) => c.parameter_unknowns(),
        }
    }
}

fn extras(curve: &Curve<'_>) -> Map<String, Value> {
    let mut extra = Map::new();
    match curve {
        Curve::Hopf(c) => {
            match c.last_lyapunov {
                Some(l1) => {
                    extra.insert("first_lyapunov_coefficient".into(), json!(l1));
                    extra.insert(
                        "criticality".into(),
                        json!(if l1 < 0.0 {
                            "supercritical"
                        } else {
                            "subcritical"
                        }),
                    );
                }
                // Not smooth enough at the equilibrium for a normal form
                // (see first_lyapunov_coefficient).
                None => {
                    extra.insert("criticality".into(), json!("not defined"));
                }
            }
        }
        Curve::Fold(c) => {
            if let Some(a) = c.quadratic_coefficient() {
                extra.insert("quadratic_coefficient".into(), json!(a));
            }
            let side = c.orbit_side();
            if side != 0.0 {
                extra.insert(
                    "orbits_exist".into(),
                    json!(if side > 0.0 { "above" } else { "below" }),
                );
            }
        }
    }
    extra
}

/// Where a curve starts: the special point's kind and state, the two
/// parameters' indices and the shooting settings.
struct CurveStart<'s> {
    kind: SpecialKind,
    state: &'s [f64],
    first: usize,
    second: usize,
    settings: &'s ShootingSettings,
}

/// The curve problem of the start point `special` and its first guess.
fn curve_problem<'a>(
    args: &Fold2Args,
    system: &'a dyn System,
    parameters: Vec<f64>,
    special: &Value,
    start_point: &CurveStart,
) -> Result<(Curve<'a>, Vec<f64>)> {
    let CurveStart {
        kind,
        state,
        first,
        second,
        settings,
    } = *start_point;
    let (path, label) = (&args.from, &args.point);
    Ok(match kind {
        SpecialKind::Hopf => {
            let omega = field_f64(special, "omega", path, label)?;
            let re = field_vec(special, "eigenvector_re", path, label)?;
            let im = field_vec(special, "eigenvector_im", path, label)?;
            let mut hopf = HopfCurveProblem::new(system, parameters, first, second, &re, &im);
            hopf.marks = args.mark.clone();
            let guess = hopf.initial_guess(state, omega);
            (Curve::Hopf(hopf), guess)
        }
        SpecialKind::FoldOfCycles
        | SpecialKind::PeriodDoubling
        | SpecialKind::BranchPointOfCycles
        | SpecialKind::NeimarkSacker => {
            let period = field_f64(special, "period", path, label)?;
            let symmetry = classify_symmetry(system, &parameters, state, period, &settings.integrator);
            let start = start_from_orbit(system, &parameters, first, state, period, symmetry, 1.0, settings)?;
            let inner = PeriodicOrbitProblem::new(
                system,
                parameters,
                first,
                settings.clone(),
                start.symmetry,
                &start.reference,
            );
            let curve_kind = if kind == SpecialKind::FoldOfCycles {
                CycleCurveKind::Fold
            } else if kind == SpecialKind::NeimarkSacker {
                if args.segments > 1 {
                    bail!("--segments {}: NS curves use single shooting", args.segments);
                }
                CycleCurveKind::NeimarkSacker
            } else {
                if args.segments > 1 {
                    bail!("--segments {}: PD and BPC curves use single shooting", args.segments);
                }
                match (kind, start.symmetry) {
                    (SpecialKind::BranchPointOfCycles, OrbitSymmetry::Spatial) => {
                        CycleCurveKind::AntisymmetricBranch
                    }
                    (SpecialKind::BranchPointOfCycles, OrbitSymmetry::HalfPeriod)
                    | (SpecialKind::PeriodDoubling, _) => CycleCurveKind::Flip,
                    _ => bail!("{}: point '{label}' is a BPC of an orbit without symmetry; a BPC can be continued on a half-period symmetric orbit (multiplier -1 of H) or one a spatial symmetry fixes (multiplier +1 on the antisymmetric subspace)", path.display()),
                }
            };
            let mut fold = CycleCurve::new(inner, curve_kind, second, &start.guess)?;
            fold.marks = args.mark.clone();
            let guess = fold.initial_guess(&start.guess);
            (Curve::Fold(Box::new(fold)), guess)
        }
        other => bail!(
            "{}: point '{label}' is a {other} point; fold2 continues LPC, PD, NS, BPC (of symmetric orbits) and HB points",
            path.display()
        ),
    })
}

/// The curve file with its header (`bifur.curve/1`).
fn curve_file(
    args: &Fold2Args,
    system: &dyn System,
    problem: &bifur::problem::Problem,
    start: &CurveStart,
    symmetric: bool,
) -> Result<ResultFile> {
    let CurveStart {
        kind,
        first,
        second,
        settings,
        ..
    } = *start;
    let (path, label) = (&args.from, &args.point);
    let mut header = Map::new();
    header.insert("type".into(), json!(kind.label()));
    header.insert("parameters".into(), json!([args.par, args.par2]));
    header.insert("states".into(), json!(system.state_names()));
    header.insert(
        "fixed".into(),
        super::common::fixed_parameters(system, &problem.parameters, &[first, second]),
    );
    header.insert(
        "start".into(),
        json!({"from": path.display().to_string(), "point": label}),
    );
    if kind != SpecialKind::Hopf {
        header.insert(
            "shooting".into(),
            json!({"segments": settings.segments, "symmetric_half_period": symmetric,
                   "rtol": settings.integrator.rtol, "atol": settings.integrator.atol}),
        );
    }
    ResultFile::create(
        &args.output,
        "bifur.curve/1",
        &problem.name,
        &command_line(),
        header,
        "points",
    )
    .with_context(|| format!("cannot write {}", args.output.display()))
}

impl Fold2Args {
    /// The shooting settings from the options, checked.
    fn shooting_settings(&self, system: &dyn System) -> Result<ShootingSettings> {
        let mut settings = ShootingSettings::for_system(system);
        settings.segments = self.segments.max(1);
        settings.integrator = IntegratorParams {
            rtol: self.rtol,
            atol: self.atol,
            sensitivity_tolerance: self.sensitivity_tol,
            ..settings.integrator
        };
        settings.integrator.validate()?;
        Ok(settings)
    }

    /// The continuation settings over the second parameter's range.
    fn continuation_params(&self, low: f64, high: f64) -> Result<ContinuationParams> {
        let params = ContinuationParams {
            ds: self.ds,
            ds_max: self.ds_max,
            max_points: self.max_points,
            parameter_min: low,
            parameter_max: high,
            newton_tolerance: self.newton_tol,
            ..Default::default()
        };
        params.validate()?;
        Ok(params)
    }
}

pub fn run(args: Fold2Args) -> Result<i32> {
    let mut problem = args.problem.load_autonomous("fold2")?;
    let (branch, branch_parameter) =
        load_branch_start(&mut problem, &args.problem, &args.from, &args.point)?;
    if branch_parameter != args.par {
        bail!(
            "--par {}: {} was continued in '{branch_parameter}'; give --par {branch_parameter}",
            args.par,
            args.from.display()
        );
    }
    let special = find_special(&branch, &args.point, &args.from).map_err(|e| anyhow!(e))?;
    let system: &dyn System = problem.system.as_ref();
    let first = parameter_index(system, &args.par, "--par")?;
    let second = parameter_index(system, &args.par2, "--par2")?;
    if first == second {
        bail!("--par and --par2 are both '{}'", args.par);
    }
    let (low2, high2) = parse_range(&args.range2, "--range2")?;
    let first_range = match &args.range {
        Some(r) => parse_range(r, "--range")?,
        None => (f64::NEG_INFINITY, f64::INFINITY),
    };
    let q0 = problem.parameters[second];
    if q0 < low2 || q0 > high2 {
        bail!(
            "the start value {} = {q0} lies outside --range2 {}",
            args.par2,
            args.range2
        );
    }
    let label = &args.point;
    let path = &args.from;
    let n = system.dimension();
    let (kind, state) = super::common::special_kind_and_state(special, n, path, label)?;
    let parameters = problem.parameters.clone();
    let settings = args.shooting_settings(system)?;
    let start = CurveStart {
        kind,
        state: &state,
        first,
        second,
        settings: &settings,
    };
    let (mut curve, guess) = curve_problem(&args, system, parameters, special, &start)?;
    let symmetric =
        matches!(&curve, Curve::Fold(f) if f.inner.orbit_symmetry == OrbitSymmetry::HalfPeriod);
    let params = args.continuation_params(low2, high2)?;
    let mut file = curve_file(&args, system, &problem, &start, symmetric)?;
    file.set_trailer("special", &Vec::<Value>::new())?;
    let m = guess.len();
    let mut constraint = vec![0.0; m];
    constraint[m - 1] = 1.0;
    let started = std::time::Instant::now();
    let log: ExtrasLog = Rc::new(RefCell::new(VecDeque::new()));
    let mut recorder = CurveRecorder {
        file: &mut file,
        n,
        segments: settings.segments,
        symmetric,
        kind,
        run: 0,
        skip_first: false,
        first_range,
        special: Vec::new(),
        counts: HashMap::new(),
        labels: Vec::new(),
        progress: DelayedProgress::new("fold2", 2.0 * args.max_points as f64),
        log: log.clone(),
        error: None,
        left_range: None,
        points: 0,
        p_from_end: if kind == SpecialKind::NeimarkSacker {
            3
        } else {
            2
        },
    };
    let mut stops = Vec::new();
    let mut failed = false;
    // The curve adapts as it goes (borders, phase reference, parameters):
    // each direction starts from the state it had at the start point.
    let start = curve.clone();
    for (run, direction) in [-1.0, 1.0].into_iter().enumerate() {
        if run > 0 {
            curve = start.clone();
        }
        recorder.run = run;
        recorder.skip_first = run > 0;
        recorder.left_range = None;
        let orientation: Vec<f64> = constraint.iter().map(|c| c * direction).collect();
        let mut observed = Observed {
            curve: &mut curve,
            log: log.clone(),
        };
        let summary = trace_branch(
            &mut observed,
            &guess,
            &constraint,
            &orientation,
            &params,
            &mut recorder,
        )
        .map_err(|e| anyhow!("the {kind} point {label} does not converge as a curve start: {e}"))?;
        if let Some(e) = recorder.error.take() {
            return Err(e).context("writing the curve file failed");
        }
        let way = if direction > 0.0 { "up" } else { "down" };
        match recorder.left_range {
            Some(p) => stops.push(format!("{way}: {} left --range at {p}", args.par)),
            None => {
                failed |= summary.stop.is_failure();
                stops.push(format!("{way}: {}", summary.stop));
            }
        }
    }
    recorder.progress.finish();
    let labels = recorder.labels.clone();
    let points = recorder.points;
    let seconds = started.elapsed().as_secs_f64();
    file.finish(
        &stops.join("; "),
        !failed,
        &json!({"points": points, "seconds": seconds}),
    )?;
    println!(
        "{points} {} curve points written to {} ({seconds:.2} s)",
        kind.label(),
        args.output.display()
    );
    for stop in &stops {
        println!("  {stop}");
    }
    for l in &labels {
        println!("  {l}");
    }
    Ok(if failed { EXIT_PARTIAL } else { 0 })
}
