//! `bifur fold2`: continue a fold of cycles (LPC) or a Hopf point (HB) of
//! a branch file in two parameters, writing a `bifur.curve/1` file point by
//! point: the nonlinear or linear critical speed against a second parameter.

use super::common::{
    fixed_parameters, load_branch_start, needed, parameter_index, print_unlocated,
    set_start_parameters, special_kind, ShootingTolerances, StepArgs, StepDefaults, STEPS,
};
use super::curve_resume::ResumedCurve;
use super::progress::DelayedProgress;
use super::ranges::parse_range;
use super::{command_line, ProblemArgs, EXIT_PARTIAL};
use anyhow::{bail, Context, Result};
use bifur::cont::fold_curve::{CycleCurve, CycleCurveKind};
use bifur::cont::hopf_curve::HopfCurveProblem;
use bifur::cont::orbit_start::{classify_symmetry, start_from_orbit, KnownOrbit};
use bifur::cont::periodic::{OrbitSymmetry, PeriodicOrbitProblem, ShootingSettings};
use bifur::cont::{
    BranchEvent, BranchPoint, BranchTracer, ContError, ContinuationProblem, CurveMeasures,
    PointAnalysis, ResumeState, RunEnd, SpecialData, SpecialKind, SpecialPoint, StopReason,
};
use bifur::io::branch::{SpecialRead, StartRecord};
use bifur::io::curve::{CurveFile, CurveHeader, CurvePoint, CurveShooting, CurveStats};
use bifur::io::results::ResultFile;
use bifur::problem::Problem;
use bifur::system::System;
use clap::Args;
use faer::Mat;
use serde_json::Value;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

#[derive(Args, Debug)]
pub struct Fold2Args {
    #[command(flatten)]
    pub problem: ProblemArgs,
    /// Branch file holding the start point.
    #[arg(long, required_unless_present = "resume", requires = "point")]
    pub from: Option<PathBuf>,
    /// Label of the start point: an LPC (fold of cycles) or HB (Hopf) point.
    #[arg(long, required_unless_present = "resume")]
    pub point: Option<String>,
    /// Take up the curve in this file (an interrupted run's, a killed
    /// one's, or one that ran out of points) after the last point of each
    /// run that had not reached its end, with the same options; the output
    /// holds the file's points and the new ones.
    #[arg(long, conflicts_with_all = ["from", "point"])]
    pub resume: Option<PathBuf>,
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
    #[command(flatten)]
    pub steps: StepArgs,
    /// Shooting segments for fold-of-cycles curves (1: single shooting).
    #[arg(long, default_value_t = 1)]
    pub segments: usize,
    #[command(flatten)]
    pub tolerances: ShootingTolerances,
    /// Output curve file (bifur.curve/1).
    #[arg(short, long, default_value = "curve.json")]
    pub output: PathBuf,
}

impl Fold2Args {
    /// The start's file (`--from`, or the resumed curve's start).
    fn start_file(&self) -> &Path {
        self.from.as_deref().unwrap_or(Path::new(""))
    }

    /// The start's label (`--point`, or the resumed curve's start).
    fn point_label(&self) -> &str {
        self.point.as_deref().unwrap_or("")
    }
}

/// fold2's step defaults.
const FOLD2_STEPS: StepDefaults = StepDefaults {
    ds_max: 0.05,
    ..STEPS
};

/// The curve being continued.
#[derive(Clone)]
enum Curve<'a> {
    Hopf(HopfCurveProblem<'a, dyn System + 'a>),
    Fold(Box<CycleCurve<'a, dyn System + 'a>>),
}

impl ContinuationProblem for Curve<'_> {
    fn equations(&self) -> usize {
        match self {
            Curve::Hopf(c) => c.equations(),
            Curve::Fold(c) => c.equations(),
        }
    }
    fn evaluate(
        &mut self,
        y: &[f64],
        residual: &mut [f64],
        jacobian: &mut Mat<f64>,
    ) -> Result<(), ContError> {
        match self {
            Curve::Hopf(c) => c.evaluate(y, residual, jacobian),
            Curve::Fold(c) => c.evaluate(y, residual, jacobian),
        }
    }
    fn analyse(
        &mut self,
        y: &[f64],
        jacobian: &Mat<f64>,
        tangent: &[f64],
    ) -> Result<PointAnalysis, ContError> {
        match self {
            Curve::Hopf(c) => c.analyse(y, jacobian, tangent),
            Curve::Fold(c) => c.analyse(y, jacobian, tangent),
        }
    }
    fn accept(&mut self, y: &[f64]) {
        match self {
            Curve::Hopf(c) => c.accept(y),
            Curve::Fold(c) => c.accept(y),
        }
    }
    fn realign_tangent(&self, y: &[f64], tangent: &mut [f64]) -> bool {
        match self {
            Curve::Hopf(c) => c.realign_tangent(y, tangent),
            Curve::Fold(c) => c.realign_tangent(y, tangent),
        }
    }
    fn parameter_unknowns(&self) -> usize {
        match self {
            Curve::Hopf(c) => c.parameter_unknowns(),
            Curve::Fold(c) => c.parameter_unknowns(),
        }
    }
    fn admissible(&self, y: &[f64]) -> Result<(), String> {
        match self {
            Curve::Hopf(c) => c.admissible(y),
            Curve::Fold(c) => c.admissible(y),
        }
    }
    fn confirm(&self, kind: SpecialKind, analysis: &PointAnalysis) -> bool {
        match self {
            Curve::Hopf(c) => c.confirm(kind, analysis),
            Curve::Fold(c) => c.confirm(kind, analysis),
        }
    }
    fn ends_at(&self, kind: SpecialKind) -> bool {
        match self {
            Curve::Hopf(c) => c.ends_at(kind),
            Curve::Fold(c) => c.ends_at(kind),
        }
    }
    fn special_data(&mut self, kind: SpecialKind, y: &[f64]) -> SpecialData {
        match self {
            Curve::Hopf(c) => c.special_data(kind, y),
            Curve::Fold(c) => c.special_data(kind, y),
        }
    }
}

/// How the curve's unknowns are laid out, for its records.
struct CurveLayout {
    /// States per orbit.
    n: usize,
    segments: usize,
    symmetric: bool,
    kind: SpecialKind,
    /// Where P sits in the unknowns, counted from the end (Q is last; NS
    /// curves have κ between).
    p_from_end: usize,
}

impl CurveLayout {
    fn new(n: usize, segments: usize, symmetric: bool, kind: SpecialKind) -> Self {
        // NS curves have κ between P and Q.
        let p_from_end = if kind == SpecialKind::NeimarkSacker {
            3
        } else {
            2
        };
        Self {
            n,
            segments,
            symmetric,
            kind,
            p_from_end,
        }
    }

    /// The first parameter at `point`.
    fn first(&self, point: &BranchPoint) -> f64 {
        point.y[point.y.len() - self.p_from_end]
    }

    /// The record of `point` in run `run`, numbered `index`.
    fn record(&self, index: usize, run: usize, point: &BranchPoint) -> CurvePoint {
        let y = &point.y;
        let k = y.len();
        let spectrum = &point.analysis.spectrum;
        let mut record = CurvePoint {
            index,
            run,
            par: [y[k - self.p_from_end], y[k - 1]],
            state: y[..self.n].to_vec(),
            kappa: None,
            angle: None,
            omega: None,
            period: y[self.segments * self.n],
            multipliers: None,
            half_period_multipliers: None,
            first_lyapunov_coefficient: None,
            criticality: None,
            quadratic_coefficient: None,
            orbits_exist: None,
            newton_iterations: point.newton_iterations,
        };
        if self.kind == SpecialKind::NeimarkSacker {
            // κ = cos θ of the multiplier pair e^{±iθ}.
            let kappa = y[k - 2];
            record.kappa = Some(kappa);
            record.angle = Some(kappa.clamp(-1.0, 1.0).acos());
        }
        if self.kind == SpecialKind::Hopf {
            let omega = y[3 * self.n];
            record.omega = Some(omega);
            record.period = 2.0 * std::f64::consts::PI / omega;
        } else if self.symmetric {
            // The spectrum is that of the half-period map H; M = H².
            let squared = spectrum
                .iter()
                .map(|z| [z[0] * z[0] - z[1] * z[1], 2.0 * z[0] * z[1]])
                .collect();
            record.multipliers = Some(squared);
            record.half_period_multipliers = Some(spectrum.clone());
        } else {
            record.multipliers = Some(spectrum.clone());
        }
        match &point.analysis.measures {
            CurveMeasures::Hopf { first_lyapunov } => {
                record.first_lyapunov_coefficient = *first_lyapunov;
                // Without l1 the equilibrium is not smooth enough for a
                // normal form (see first_lyapunov_coefficient).
                record.criticality = Some(match first_lyapunov {
                    Some(l1) if *l1 < 0.0 => "supercritical".into(),
                    Some(_) => "subcritical".into(),
                    None => "not defined".into(),
                });
            }
            CurveMeasures::Cycle {
                quadratic_coefficient,
                orbit_side,
            } => {
                record.quadratic_coefficient = *quadratic_coefficient;
                if *orbit_side != 0.0 {
                    let side = if *orbit_side > 0.0 { "above" } else { "below" };
                    record.orbits_exist = Some(side.into());
                }
            }
            CurveMeasures::None => {}
        }
        record
    }
}

/// Writes the curve's points and special points as they come, and the
/// tracer's state after each point (`resume`, by run).
struct CurveWriter<'a> {
    file: &'a mut ResultFile,
    layout: CurveLayout,
    special: Vec<Value>,
    counts: HashMap<String, usize>,
    labels: Vec<String>,
    points: usize,
    states: Vec<Option<ResumeState>>,
    /// Special points bracketed but not located, in words, as they come.
    unlocated: Vec<String>,
}

impl CurveWriter<'_> {
    /// Warn of a special point bracketed but not located, and keep it in
    /// the file (`unlocated`), so that a killed run still tells.
    fn unlocated(&mut self, run: usize, point: &bifur::cont::Unlocated) -> std::io::Result<()> {
        print_unlocated(std::slice::from_ref(point));
        let way = if run == 0 { "down" } else { "up" };
        self.unlocated.push(format!("{way}: {point}"));
        self.file.set_trailer("unlocated", &self.unlocated)
    }

    /// Keep run `run`'s tracer state.
    fn keep(&mut self, run: usize, state: ResumeState) -> std::io::Result<()> {
        self.set_state(run, Some(state));
        self.file.set_trailer("resume", &self.states)
    }

    /// Run `run`'s tracer state, the list grown to hold it.
    fn set_state(&mut self, run: usize, state: Option<ResumeState>) {
        if self.states.len() <= run {
            self.states.resize(run + 1, None);
        }
        self.states[run] = state;
    }

    /// Mark run `run` as ended (`stop` in words); `resumable` when
    /// `--resume` should take it up.
    fn end_run(
        &mut self,
        run: usize,
        stop: &str,
        resumable: bool,
        failed: bool,
    ) -> std::io::Result<()> {
        if let Some(Some(state)) = self.states.get_mut(run) {
            state.ended = Some(RunEnd {
                stop: stop.to_string(),
                resumable,
                failed,
            });
        }
        self.file.set_trailer("resume", &self.states)
    }

    /// Write run `run`'s points and special points of the resumed file
    /// again, as they were.
    fn replay(&mut self, run: usize, resumed: &ResumedCurve) -> std::io::Result<()> {
        for point in resumed.points_of(run) {
            self.file.push(point)?;
            self.points += 1;
        }
        for special in resumed.special_of(run) {
            let stem = special["type"].as_str().unwrap_or("?").to_string();
            *self.counts.entry(stem).or_insert(0) += 1;
            let par = |k: usize| special["par"][k].as_f64().unwrap_or(f64::NAN);
            self.labels.push(format!(
                "{} at ({:.8}, {:.8})",
                special["label"].as_str().unwrap_or("?"),
                par(0),
                par(1)
            ));
            self.special.push(special.clone());
        }
        self.unlocated.extend(resumed.unlocated_of(run).cloned());
        self.set_state(run, resumed.states.get(run).cloned().flatten());
        self.file.set_trailer("unlocated", &self.unlocated)?;
        self.file.set_trailer("special", &self.special)?;
        self.file.set_trailer("resume", &self.states)
    }

    fn point(&mut self, run: usize, point: &BranchPoint) -> std::io::Result<()> {
        self.file
            .push(&self.layout.record(self.points, run, point))?;
        self.points += 1;
        Ok(())
    }

    fn special(&mut self, run: usize, special: &SpecialPoint) -> std::io::Result<()> {
        let stem = special.kind.label();
        let count = self.counts.entry(stem.to_string()).or_insert(0);
        *count += 1;
        let label = format!("{stem}{count}");
        let record = self.layout.record(self.points, run, &special.point);
        let mut object = serde_json::Map::new();
        object.insert("label".into(), label.clone().into());
        object.insert("type".into(), stem.into());
        if let Value::Object(mut fields) = serde_json::to_value(&record)? {
            object.append(&mut fields);
        }
        self.special.push(Value::Object(object));
        self.labels.push(format!(
            "{label} at ({:.8}, {:.8})",
            self.layout.first(&special.point),
            special.point.parameter()
        ));
        self.file.set_trailer("special", &self.special)
    }
}

/// How a run of the curve begins.
enum RunStart<'s> {
    /// From the start point's unknowns, corrected with Q fixed.
    Fresh(&'s [f64]),
    /// After the last point of an earlier file's run (`--resume`).
    Resume(&'s ResumeState),
}

/// Trace run `run` of the curve (0 down in Q, 1 up) from `start`, writing
/// it and the tracer's state after each point; returns how the run ended,
/// in words, and whether it failed.
#[allow(clippy::too_many_arguments)]
fn trace_run(
    args: &Fold2Args,
    curve: &mut Curve,
    start: RunStart,
    params: &bifur::cont::ContinuationParams,
    run: usize,
    writer: &mut CurveWriter,
    progress: &mut DelayedProgress,
) -> Result<(String, bool)> {
    let first_range = match &args.range {
        Some(r) => parse_range(r, "--range")?,
        None => (f64::NEG_INFINITY, f64::INFINITY),
    };
    let direction = if run == 0 { -1.0 } else { 1.0 };
    let kind = writer.layout.kind;
    let point = args.point_label();
    let not_a_start = |e: ContError| {
        anyhow::anyhow!("the {kind} point {point} does not converge as a curve start: {e}")
    };
    let mut tracer = match start {
        RunStart::Fresh(guess) => {
            let m = guess.len();
            let mut constraint = vec![0.0; m];
            constraint[m - 1] = 1.0;
            let orientation: Vec<f64> = constraint.iter().map(|c| c * direction).collect();
            BranchTracer::start(curve, guess, &constraint, &orientation, params)
                .map_err(not_a_start)?
        }
        RunStart::Resume(state) => {
            // The borders and the phase reference move with the curve: set
            // them at the resumed point, as the run had them there.
            let y = &state.y;
            let size = curve.equations();
            if y.len() != size + 1 || state.tangent.len() != size + 1 {
                bail!(
                    "{}: field 'resume[{run}]': y and tangent need {} values each (the curve's unknowns), found {} and {}",
                    args.resume.as_deref().unwrap_or(Path::new("")).display(),
                    size + 1,
                    y.len(),
                    state.tangent.len()
                );
            }
            let (mut residual, mut jacobian) = (vec![0.0; size], Mat::zeros(size, size + 1));
            let unresumable = |e: ContError| {
                anyhow::anyhow!(
                    "the curve's last point (at {:?}) cannot be taken up: {e}",
                    &y[y.len() - 2..]
                )
            };
            curve
                .evaluate(y, &mut residual, &mut jacobian)
                .map_err(unresumable)?;
            curve.accept(y);
            BranchTracer::resume(curve, state, params).map_err(unresumable)?
        }
    };
    let mut left_range = None;
    let io = |e: std::io::Error| anyhow::Error::from(e).context("writing the curve file failed");
    let mut reported = 0;
    while let Some(event) = tracer.next() {
        for point in &tracer.summary().unlocated[reported..] {
            writer.unlocated(run, point).map_err(io)?;
        }
        reported = tracer.summary().unlocated.len();
        match event.map_err(not_a_start)? {
            BranchEvent::Special(special) => writer.special(run, &special).map_err(io)?,
            BranchEvent::Point { index, point } => {
                let p = writer.layout.first(&point);
                if p < first_range.0 || p > first_range.1 {
                    left_range = Some(p);
                    tracer.end(StopReason::Stopped);
                    break;
                }
                let state = ResumeState {
                    y: point.y.clone(),
                    tangent: point.tangent.clone(),
                    ds: tracer.step_size(),
                    points: index + 1,
                    run: Some(run),
                    ended: None,
                };
                writer.keep(run, state).map_err(io)?;
                if run > 0 && index == 0 {
                    continue;
                }
                writer.point(run, &point).map_err(io)?;
                let q = point.parameter();
                progress.update((run * params.max_points + index) as f64, || {
                    format!("{} points, ({p:.6}, {q:.6})", index + 1)
                });
            }
        }
    }
    for point in &tracer.summary().unlocated[reported..] {
        writer.unlocated(run, point).map_err(io)?;
    }
    let way = if direction > 0.0 { "up" } else { "down" };
    let stop = &tracer.summary().stop;
    let (words, resumable, failed) = match left_range {
        Some(p) => (format!("{} left --range at {p}", args.par), false, false),
        None => (
            stop.to_string(),
            matches!(stop, StopReason::MaxPoints | StopReason::Interrupted),
            stop.is_failure(),
        ),
    };
    writer.end_run(run, &words, resumable, failed).map_err(io)?;
    Ok((format!("{way}: {words}"), failed))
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
    special: &SpecialRead,
    start_point: &CurveStart,
) -> Result<(Curve<'a>, Vec<f64>)> {
    let CurveStart {
        kind,
        state,
        first,
        second,
        settings,
    } = *start_point;
    let (path, label) = (args.start_file(), args.point_label());
    Ok(match kind {
        SpecialKind::Hopf => {
            let data = &special.data;
            let omega = needed(&data.omega, "omega", path, label)?;
            let re = needed(&data.eigenvector_re, "eigenvector_re", path, label)?;
            let im = needed(&data.eigenvector_im, "eigenvector_im", path, label)?;
            let mut hopf = HopfCurveProblem::new(system, parameters, first, second, &re, &im);
            hopf.marks = args.mark.clone();
            let guess = hopf.initial_guess(state, omega);
            (Curve::Hopf(hopf), guess)
        }
        SpecialKind::FoldOfCycles
        | SpecialKind::PeriodDoubling
        | SpecialKind::BranchPointOfCycles
        | SpecialKind::NeimarkSacker => {
            let period = needed(&special.period, "period", path, label)?;
            let symmetry = classify_symmetry(system, &parameters, state, period, &settings.integrator);
            let start = start_from_orbit(system, &KnownOrbit { parameters: &parameters, index: first, state, period }, symmetry, 1.0, settings)?;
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

/// The curve file with its header (`bifur.curve/1`), checked against the
/// resumed file's.
fn curve_file(
    args: &Fold2Args,
    problem: &Problem,
    start: &CurveStart,
    symmetric: bool,
    resumed: Option<&ResumedCurve>,
) -> Result<ResultFile> {
    let system = problem.system.as_ref();
    let mut header = CurveHeader::new(
        &problem.name,
        command_line(),
        start.kind.label(),
        [args.par.clone(), args.par2.clone()],
        system.state_names(),
        fixed_parameters(system, &problem.parameters, &[start.first, start.second]),
    );
    header.units = problem.unit_map();
    header.problem_hash = Some(problem.content_hash.clone());
    header.start = Some(StartRecord {
        from: Some(args.start_file().display().to_string()),
        point: Some(args.point_label().to_string()),
        ..Default::default()
    });
    if start.kind != SpecialKind::Hopf {
        header.shooting = Some(CurveShooting {
            segments: start.settings.segments,
            symmetric_half_period: symmetric,
            rtol: start.settings.integrator.rtol,
            atol: start.settings.integrator.atol,
        });
    }
    if let Some(resumed) = resumed {
        resumed.check(&header)?;
    }
    let mut file = ResultFile::create(&args.output, &header, "points")
        .with_context(|| format!("cannot write {}", args.output.display()))?;
    file.set_trailer("special", &Vec::<Value>::new())?;
    Ok(file)
}

/// The start point `--point` of `--from` with the problem's parameters set
/// to it: from a branch file, or from a point of a curve of cycles (an LPC,
/// PD, BPC or NS curve of fold2, e.g. its user point UZ2), so that a fold
/// found at another value of one parameter is followed in a third (AUTO's
/// restart with other continuation parameters). Returns the first
/// parameter's name and the point.
fn start_point(problem: &mut Problem, args: &Fold2Args) -> Result<(String, SpecialRead)> {
    let text = bifur::io::input::read_text(args.start_file(), bifur::io::input::DATA_LIMIT)
        .with_context(|| format!("cannot read {}", args.start_file().display()))?;
    let format = serde_json::from_str::<Value>(&text)
        .ok()
        .and_then(|v| v["format"].as_str().map(str::to_string));
    if format.as_deref() != Some(bifur::io::formats::CURVE) {
        let branch = load_branch_start(
            problem,
            &args.problem,
            args.start_file(),
            args.point_label(),
        )?;
        let special = branch
            .special(args.point_label(), args.start_file())?
            .clone();
        return Ok((branch.parameter, special));
    }
    let path = args.start_file().display();
    let curve: CurveFile = serde_json::from_str(&text)
        .with_context(|| format!("{path}: not a readable bifur.curve/1 file"))?;
    let header = &curve.header;
    if header.problem != problem.name {
        bail!(
            "{path}: the curve is of problem '{}', not of '{}'",
            header.problem,
            problem.name
        );
    }
    if !["LPC", "PD", "BPC", "NS"].contains(&header.kind.as_str()) {
        bail!(
            "{path}: a {} curve; fold2 starts from points of curves of cycles (LPC, PD, BPC, NS), or from a branch file",
            header.kind
        );
    }
    let point = curve
        .special
        .iter()
        .find(|s| s.label == args.point_label())
        .ok_or_else(|| {
            let labels: Vec<&str> = curve.special.iter().map(|s| s.label.as_str()).collect();
            anyhow::anyhow!(
                "{path}: no special point '{}' (the curve has: {})",
                args.point_label(),
                labels.join(", ")
            )
        })?;
    set_start_parameters(
        problem,
        args.start_file(),
        header.fixed.iter().map(|(name, v)| (name, *v)),
        &[
            (&header.parameters[0], point.par[0]),
            (&header.parameters[1], point.par[1]),
        ],
        &args.problem.set,
    )?;
    let special = SpecialRead {
        label: point.label.clone(),
        index: None,
        kind: header.kind.clone(),
        par: point.par[0],
        state: needed(&point.state, "state", args.start_file(), args.point_label())?,
        period: point.period,
        stable: None,
        max: None,
        multipliers: None,
        data: Default::default(),
    };
    Ok((header.parameters[0].clone(), special))
}

/// The two parameters' indices and the second one's range, checked
/// against the start.
fn parameters(args: &Fold2Args, problem: &Problem) -> Result<(usize, usize, (f64, f64))> {
    let system: &dyn System = problem.system.as_ref();
    let first = parameter_index(system, &args.par, "--par")?;
    let second = parameter_index(system, &args.par2, "--par2")?;
    if first == second {
        bail!("--par and --par2 are both '{}'", args.par);
    }
    let range2 = parse_range(&args.range2, "--range2")?;
    if let Some(r) = &args.range {
        parse_range(r, "--range")?;
    }
    let q0 = problem.parameters[second];
    if q0 < range2.0 || q0 > range2.1 {
        bail!(
            "the start value {} = {q0} lies outside --range2 {}",
            args.par2,
            args.range2
        );
    }
    Ok((first, second, range2))
}

pub fn run(mut args: Fold2Args) -> Result<i32> {
    let resumed = match &args.resume {
        Some(path) => {
            let resumed = ResumedCurve::read(path)?;
            let (from, point) = resumed.start()?;
            (args.from, args.point) = (Some(from), Some(point));
            Some(resumed)
        }
        None => None,
    };
    let mut problem = args.problem.load_autonomous("fold2")?;
    let (parameter, special) = start_point(&mut problem, &args)?;
    if parameter != args.par {
        bail!(
            "--par {}: {} was continued in '{parameter}'; give --par {parameter}",
            args.par,
            args.start_file().display(),
        );
    }
    let special = &special;
    let system: &dyn System = problem.system.as_ref();
    let (first, second, range2) = parameters(&args, &problem)?;
    let n = system.dimension();
    let kind = special_kind(special, n, args.start_file(), args.point_label())?;
    let mut settings = ShootingSettings::for_system(system);
    settings.segments = args.segments.max(1);
    settings.integrator = args.tolerances.integrator(settings.integrator)?;
    let start = CurveStart {
        kind,
        state: &special.state,
        first,
        second,
        settings: &settings,
    };
    let (curve, guess) = curve_problem(&args, system, problem.parameters.clone(), special, &start)?;
    let symmetric =
        matches!(&curve, Curve::Fold(f) if f.inner.orbit_symmetry == OrbitSymmetry::HalfPeriod);
    let mut params = args
        .steps
        .params(FOLD2_STEPS, range2, args.tolerances.newton_tol, 1.0)?;
    // The steps scale with --range2; the first parameter and the states
    // count in the arclength relative to --range, so a step is about the
    // same fraction of either range (V over 5:200 against a factor over
    // 0.1:2) and the critical eigenvector or orbit does not hold the steps
    // short: the two-car train's Hopf curve over yaw damping 0.1:2 took 360
    // points (cut off at the limit) with both weights 1, 50 with both
    // (1.9/195)². Ranges alike leave both weights at about 1.
    if let Some(range) = &args.range {
        let first = parse_range(range, "--range")?;
        let (width, width2) = ((first.1 - first.0).abs(), (range2.1 - range2.0).abs());
        if width.is_finite() && width > 0.0 && width2.is_finite() && width2 > 0.0 {
            params.parameter_weight = (width2 / width).powi(2);
            params.state_weight = params.parameter_weight;
        }
    }
    let mut file = curve_file(&args, &problem, &start, symmetric, resumed.as_ref())?;
    let layout = CurveLayout::new(n, settings.segments, symmetric, kind);
    let mut writer = CurveWriter {
        file: &mut file,
        layout,
        special: Vec::new(),
        counts: HashMap::new(),
        labels: Vec::new(),
        points: 0,
        states: Vec::new(),
        unlocated: Vec::new(),
    };
    let mut progress = DelayedProgress::new("fold2", 2.0 * params.max_points as f64);
    let started = std::time::Instant::now();
    let (mut stops, mut failed) = (Vec::new(), false);
    // The curve adapts as it goes (borders, phase reference, parameters):
    // each direction starts from the state it had at the start point, or
    // is taken up where the resumed file's run stopped.
    for run in 0..2 {
        let way = if run == 0 { "down" } else { "up" };
        let before = match &resumed {
            Some(resumed) => {
                writer
                    .replay(run, resumed)
                    .context("writing the curve file failed")?;
                resumed.states.get(run).cloned().flatten()
            }
            None => None,
        };
        if let Some(end) = before.as_ref().and_then(|b| b.ended.as_ref()) {
            if !end.resumable {
                stops.push(format!("{way}: {}", end.stop));
                failed |= end.failed;
                continue;
            }
        }
        if bifur::util::interrupted() {
            stops.push(format!("{way}: not begun (interrupted)"));
            failed = true;
            continue;
        }
        let start = match &before {
            Some(state) => RunStart::Resume(state),
            None => RunStart::Fresh(&guess),
        };
        let (stop, failure) = trace_run(
            &args,
            &mut curve.clone(),
            start,
            &params,
            run,
            &mut writer,
            &mut progress,
        )?;
        stops.push(stop);
        failed |= failure;
    }
    progress.finish();
    let (labels, points) = (writer.labels, writer.points);
    let seconds = started.elapsed().as_secs_f64();
    file.finish(&stops.join("; "), !failed, &CurveStats { points, seconds })?;
    println!(
        "{points} {} curve points written to {} ({seconds:.2} s)",
        kind.label(),
        args.output.display()
    );
    for line in stops.iter().chain(&labels) {
        println!("  {line}");
    }
    Ok(if failed { EXIT_PARTIAL } else { 0 })
}
