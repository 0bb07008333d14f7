//! The one continuation loop: pseudo-arclength predictor–corrector on
//! `F(y) = 0`, `y = (u, p) ∈ R^(N+1)`, with adaptive steps, test functions on
//! every point and location of the special points they reveal.
//!
//! Predictor: `y_pred = y_k + ds τ_k`. Corrector: Newton on the bordered
//! system `[F_y; τ_kᵀ] Δ = −[F(y); τ_k·(y − y_k) − ds]` (Keller 1977). The new
//! tangent solves `[F_y; τ_kᵀ] τ = e_(N+1)`, normalised, so it keeps the
//! orientation of the previous one. A test function whose sign differs
//! between two points brackets a special point, which is then located by a
//! safeguarded regula falsi (Illinois) along the arclength until the parameter
//! varies by less than the requested tolerance across the bracket.

use super::linalg::{dot, solve, Complex};
use faer::Mat;
use std::fmt;
use thiserror::Error;

/// The kinds of special points, in the engine (strings appear only in files).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SpecialKind {
    /// Hopf bifurcation of an equilibrium.
    Hopf,
    /// Fold (limit point) of equilibria.
    Fold,
    /// Branch point of equilibria.
    BranchPoint,
    /// Fold of cycles (saddle-node of periodic orbits).
    FoldOfCycles,
    /// Period doubling (flip).
    PeriodDoubling,
    /// Neimark–Sacker (torus) bifurcation.
    NeimarkSacker,
    /// Branch point of cycles (symmetry-breaking pitchfork).
    BranchPointOfCycles,
    /// Bautin (generalised Hopf) point on a Hopf curve: the first Lyapunov
    /// coefficient vanishes.
    Bautin,
    /// Cusp of cycles on a fold-of-cycles curve: the fold's quadratic
    /// coefficient vanishes, two fold curves meet.
    CuspOfCycles,
    /// A point requested by the user at a given parameter value.
    UserPoint,
}

impl SpecialKind {
    /// The label stem used in files: HB, LP, BP, LPC, PD, NS, BPC.
    pub fn label(self) -> &'static str {
        match self {
            SpecialKind::Hopf => "HB",
            SpecialKind::Fold => "LP",
            SpecialKind::BranchPoint => "BP",
            SpecialKind::FoldOfCycles => "LPC",
            SpecialKind::PeriodDoubling => "PD",
            SpecialKind::NeimarkSacker => "NS",
            SpecialKind::BranchPointOfCycles => "BPC",
            SpecialKind::Bautin => "GH",
            SpecialKind::CuspOfCycles => "CPC",
            SpecialKind::UserPoint => "UZ",
        }
    }

    /// The kind for a label stem.
    pub fn from_label(label: &str) -> Option<SpecialKind> {
        Some(match label {
            "HB" => SpecialKind::Hopf,
            "LP" => SpecialKind::Fold,
            "BP" => SpecialKind::BranchPoint,
            "LPC" => SpecialKind::FoldOfCycles,
            "PD" => SpecialKind::PeriodDoubling,
            "NS" => SpecialKind::NeimarkSacker,
            "BPC" => SpecialKind::BranchPointOfCycles,
            "GH" => SpecialKind::Bautin,
            "CPC" => SpecialKind::CuspOfCycles,
            "UZ" => SpecialKind::UserPoint,
            _ => return None,
        })
    }
}

impl fmt::Display for SpecialKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.label())
    }
}

/// One test function's value at a point; a sign change between two points
/// signals a special point of `kind`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TestValue {
    pub kind: SpecialKind,
    pub value: f64,
}

/// Test functions of user points (UZ): one per requested value `mark` of
/// the continuation parameter, `parameter − mark`.
pub fn user_point_tests(marks: &[f64], parameter: f64) -> impl Iterator<Item = TestValue> + '_ {
    marks.iter().map(move |mark| TestValue {
        kind: SpecialKind::UserPoint,
        value: parameter - mark,
    })
}

/// What a problem reports about a converged point.
#[derive(Clone, Debug, PartialEq)]
pub struct PointAnalysis {
    /// All eigenvalues (equilibria) or Floquet multipliers (cycles) with
    /// negative real part / inside the unit circle, except trivial ones.
    pub stable: bool,
    /// Eigenvalues or multipliers.
    pub spectrum: Vec<Complex>,
    /// Distance of the trivial multiplier from 1 (cycles only).
    pub accuracy: Option<f64>,
    /// Test functions, the same kinds in the same order at every point.
    pub tests: Vec<TestValue>,
    /// False where the spectrum is too inaccurate to trust test functions;
    /// detection is suspended across such points.
    pub reliable: bool,
}

/// Why a continuation step or start failed.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum ContError {
    #[error("Newton's method did not converge at parameter {parameter} (residual {residual:e} after {iterations} iterations)")]
    NewtonFailed {
        parameter: f64,
        residual: f64,
        iterations: usize,
    },
    #[error("the Newton matrix is singular at parameter {parameter}")]
    Singular { parameter: f64 },
    #[error("{0}")]
    Evaluation(String),
    #[error("invalid continuation settings: {0}")]
    InvalidParams(String),
}

/// A problem `F(u, p) = 0` that the driver can continue.
pub trait ContinuationProblem {
    /// Number of equations `N`; `y = (u, p)` has `N + 1` components, the
    /// parameter last.
    fn equations(&self) -> usize;

    /// `F(y)` into `residual` (length N) and `F_y` into `jacobian`
    /// (N × (N+1)).
    fn evaluate(
        &mut self,
        y: &[f64],
        residual: &mut [f64],
        jacobian: &mut Mat<f64>,
    ) -> Result<(), ContError>;

    /// Analyse a converged point from its Jacobian (the one from the last
    /// `evaluate`) and unit tangent.
    fn analyse(
        &mut self,
        y: &[f64],
        jacobian: &Mat<f64>,
        tangent: &[f64],
    ) -> Result<PointAnalysis, ContError>;

    /// Called when a point is accepted onto the branch (e.g. to move a phase
    /// condition's reference to it).
    fn accept(&mut self, _y: &[f64]) {}

    /// How many trailing unknowns of `y` are parameters (1; two-parameter
    /// curves, whose first parameter is an unknown too, say 2). On such
    /// curves Newton's method accepts a point whose residual is within
    /// tolerance and whose parameters have settled even while its steps
    /// still wander along a weakly determined state direction (see `correct`).
    fn parameter_unknowns(&self) -> usize {
        1
    }

    /// Whether a located candidate of `kind` is a true special point (e.g. a
    /// Hopf candidate must have an imaginary pair, not two colliding real
    /// eigenvalues).
    fn confirm(&self, _kind: SpecialKind, _analysis: &PointAnalysis) -> bool {
        true
    }

    /// Extra data to store with a located special point (the Hopf frequency
    /// and eigenvector, a branch-switching direction), as named vectors.
    fn special_data(&mut self, _kind: SpecialKind, _y: &[f64]) -> Vec<(&'static str, Vec<f64>)> {
        Vec::new()
    }
}

/// Settings of one continuation run. Each default is documented.
#[derive(Clone, Debug, PartialEq)]
pub struct ContinuationParams {
    /// First step along the arclength. Default: 0.01.
    pub ds: f64,
    /// Smallest step before giving up. Default: 1e-7.
    pub ds_min: f64,
    /// Largest step. Default: 0.1.
    pub ds_max: f64,
    /// Most points on the branch (the start included). Default: 300.
    pub max_points: usize,
    /// Parameter range; the branch stops where it leaves it. Default: unbounded.
    pub parameter_min: f64,
    pub parameter_max: f64,
    /// Newton stops when `‖Δy‖∞ ≤ tol·(1 + ‖y‖∞)`. Default: 1e-9.
    pub newton_tolerance: f64,
    /// Newton iterations per correction. Default: 10.
    pub max_newton_iterations: usize,
    /// Special points are located until the parameter varies by less than
    /// this across the bracket. Default: 1e-8.
    pub locate_tolerance: f64,
    /// Weight of the unknowns other than the continuation parameter in the
    /// arclength, `ds² = w Σ dy_i² + dp²`. Default: 1. A model whose
    /// states are small in their units against the parameter's (a vehicle:
    /// millimetres in metres against m/s) has sharp folds in the unweighted
    /// arclength, which the step must shrink to round; `w = 1e6` measures
    /// such states in thousandths.
    pub state_weight: f64,
}

impl Default for ContinuationParams {
    fn default() -> Self {
        Self {
            ds: 0.01,
            ds_min: 1e-7,
            ds_max: 0.1,
            max_points: 300,
            parameter_min: f64::NEG_INFINITY,
            parameter_max: f64::INFINITY,
            newton_tolerance: 1e-9,
            max_newton_iterations: 10,
            locate_tolerance: 1e-8,
            state_weight: 1.0,
        }
    }
}

impl ContinuationParams {
    /// Check the settings; the message says what to change.
    pub fn validate(&self) -> Result<(), ContError> {
        let bad = |m: String| Err(ContError::InvalidParams(m));
        if !(self.state_weight > 0.0 && self.state_weight.is_finite()) {
            return bad(format!(
                "the state weight must be positive and finite (got {})",
                self.state_weight
            ));
        }
        if !(self.ds > 0.0 && self.ds_min > 0.0 && self.ds_max > 0.0) {
            return bad("ds, ds_min and ds_max must be positive".into());
        }
        if self.ds_min > self.ds || self.ds > self.ds_max {
            return bad(format!(
                "need ds_min <= ds <= ds_max, got {} <= {} <= {}",
                self.ds_min, self.ds, self.ds_max
            ));
        }
        if self.parameter_min.is_nan()
            || self.parameter_max.is_nan()
            || self.parameter_min >= self.parameter_max
        {
            return bad(format!(
                "the parameter range {}:{} is empty; give MIN:MAX with MIN < MAX",
                self.parameter_min, self.parameter_max
            ));
        }
        if self.max_points < 1 {
            return bad("max_points must be at least 1".into());
        }
        if !(self.newton_tolerance > 0.0 && self.locate_tolerance > 0.0) {
            return bad("tolerances must be positive".into());
        }
        if self.newton_tolerance >= 1e-3 {
            return bad(format!(
                "a Newton tolerance of {} would accept points off the branch; give one below 1e-3",
                self.newton_tolerance
            ));
        }
        Ok(())
    }
}

/// A converged point on the branch.
#[derive(Clone, Debug)]
pub struct BranchPoint {
    pub y: Vec<f64>,
    pub tangent: Vec<f64>,
    pub analysis: PointAnalysis,
    pub newton_iterations: usize,
}

impl BranchPoint {
    /// The parameter value (last component of `y`).
    pub fn parameter(&self) -> f64 {
        self.y[self.y.len() - 1]
    }
}

/// A located special point.
#[derive(Clone, Debug)]
pub struct SpecialPoint {
    pub kind: SpecialKind,
    pub point: BranchPoint,
    /// Index of the branch point after which it lies.
    pub after_index: usize,
    /// Parameter values bracketing it when location stopped.
    pub bracket: (f64, f64),
    /// Named data from [`ContinuationProblem::special_data`].
    pub data: Vec<(&'static str, Vec<f64>)>,
}

/// Receives points and special points as they are found.
pub trait ContinuationObserver {
    /// A new point; return false to stop the run.
    fn on_point(&mut self, index: usize, point: &BranchPoint) -> bool;
    /// A located special point (reported before the point that follows it).
    fn on_special(&mut self, special: &SpecialPoint);
}

/// Why a branch ended.
#[derive(Clone, Debug, PartialEq)]
pub enum StopReason {
    /// The branch reached the end of the parameter range.
    LeftRange { parameter: f64 },
    /// The point budget was used.
    MaxPoints,
    /// Steps shrank below `ds_min` after repeated failures.
    StepTooSmall { parameter: f64, cause: String },
    /// The observer asked to stop.
    Stopped,
}

impl fmt::Display for StopReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StopReason::LeftRange { parameter } => {
                write!(f, "reached the end of the parameter range at {parameter}")
            }
            StopReason::MaxPoints => write!(f, "reached the maximum number of points"),
            StopReason::StepTooSmall { parameter, cause } => write!(
                f,
                "the step size fell below its minimum at parameter {parameter}: {cause}"
            ),
            StopReason::Stopped => write!(f, "stopped by request"),
        }
    }
}

/// How a run ended, and its cost.
#[derive(Clone, Debug)]
pub struct BranchSummary {
    pub points: usize,
    pub special_points: usize,
    pub stop: StopReason,
    pub newton_iterations: usize,
}

impl StopReason {
    /// True when the branch ended by failure rather than by design.
    pub fn is_failure(&self) -> bool {
        matches!(self, StopReason::StepTooSmall { .. })
    }
}

struct Corrected {
    y: Vec<f64>,
    jacobian: Mat<f64>,
    iterations: usize,
}

/// Newton on `F(y) = 0`, `c·(y − y_ref) = target`.
fn correct<P: ContinuationProblem + ?Sized>(
    problem: &mut P,
    mut y: Vec<f64>,
    constraint: &[f64],
    y_ref: &[f64],
    target: f64,
    params: &ContinuationParams,
) -> Result<Corrected, ContError> {
    let n = problem.equations();
    let mut residual = vec![0.0; n];
    let mut jacobian = Mat::zeros(n, n + 1);
    let mut first_residual = None;
    let mut parameters_settled = false;
    for iteration in 1..=params.max_newton_iterations {
        problem.evaluate(&y, &mut residual, &mut jacobian)?;
        let size = residual.iter().fold(0.0f64, |m, r| m.max(r.abs()));
        let initial = *first_residual.get_or_insert(size);
        if !size.is_finite() || size > 1e6 * (1.0 + initial) {
            break;
        }
        // At a nearly degenerate fold of cycles (a small quadratic
        // coefficient: close to a cusp) the fold condition fixes the orbit
        // along its null direction only weakly, and Newton's steps wander
        // along it at the residual's noise floor while the parameters,
        // which depend on that direction only quadratically, have settled.
        // Such a point is as converged as the evaluation allows. Only for
        // two-parameter curves: one-parameter branches iterate on.
        if problem.parameter_unknowns() > 1
            && iteration > 2
            && parameters_settled
            && size <= params.newton_tolerance
        {
            return Ok(Corrected {
                y,
                jacobian,
                iterations: iteration - 1,
            });
        }
        let mut bordered = Mat::zeros(n + 1, n + 1);
        for i in 0..n {
            for j in 0..=n {
                bordered[(i, j)] = jacobian[(i, j)];
            }
        }
        let mut rhs = vec![0.0; n + 1];
        for j in 0..=n {
            bordered[(n, j)] = constraint[j];
        }
        for i in 0..n {
            rhs[i] = -residual[i];
        }
        let offset: Vec<f64> = y.iter().zip(y_ref).map(|(a, b)| a - b).collect();
        rhs[n] = target - dot(constraint, &offset);
        let parameter = y[n];
        let delta = solve(&bordered, &rhs).ok_or(ContError::Singular { parameter })?;
        for (yi, di) in y.iter_mut().zip(&delta) {
            *yi += di;
        }
        let step = delta.iter().fold(0.0f64, |m, d| m.max(d.abs()));
        let scale = 1.0 + y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let parameter_step = delta[n + 1 - problem.parameter_unknowns()..]
            .iter()
            .fold(0.0f64, |m, d| m.max(d.abs()));
        parameters_settled = parameter_step <= params.newton_tolerance * scale;
        if step <= params.newton_tolerance * scale {
            return Ok(Corrected {
                y,
                jacobian,
                iterations: iteration,
            });
        }
    }
    problem.evaluate(&y, &mut residual, &mut jacobian).ok();
    Err(ContError::NewtonFailed {
        parameter: y[n],
        residual: residual.iter().fold(0.0f64, |m, r| m.max(r.abs())),
        iterations: params.max_newton_iterations,
    })
}

/// Newton at a fixed continuation parameter: `F(y) = 0` with the last
/// component of `y` held at `guess`'s. Returns the solution and `F_y` there
/// (for eigenvalues of an equilibrium, or a start before continuing).
pub fn solve_at_fixed_parameter<P: ContinuationProblem + ?Sized>(
    problem: &mut P,
    guess: &[f64],
    params: &ContinuationParams,
) -> Result<(Vec<f64>, Mat<f64>), ContError> {
    let n = problem.equations();
    let mut constraint = vec![0.0; n + 1];
    constraint[n] = 1.0;
    let corrected = correct(problem, guess.to_vec(), &constraint, guess, 0.0, params)?;
    Ok((corrected.y, corrected.jacobian))
}

/// Unit tangent (in the arclength's norm, states weighted by `weight`):
/// the null vector of `F_y`, oriented by `reference` (the solution of
/// `[F_y; referenceᵀ] τ = e_(N+1)`).
fn tangent(jacobian: &Mat<f64>, reference: &[f64], weight: f64) -> Option<Vec<f64>> {
    let n = jacobian.nrows();
    let mut bordered = Mat::zeros(n + 1, n + 1);
    for i in 0..n {
        for j in 0..=n {
            bordered[(i, j)] = jacobian[(i, j)];
        }
    }
    for j in 0..=n {
        bordered[(n, j)] = reference[j];
    }
    let mut rhs = vec![0.0; n + 1];
    rhs[n] = 1.0;
    let mut t = solve(&bordered, &rhs)?;
    let length = weighted_dot(&t, &t, weight).sqrt();
    t.iter_mut().for_each(|v| *v /= length);
    Some(t)
}

/// `v` with every component but the last (the continuation parameter)
/// times `weight`: the arclength constraint's row for the tangent `v`.
fn weighted(v: &[f64], weight: f64) -> Vec<f64> {
    let last = v.len() - 1;
    v.iter()
        .enumerate()
        .map(|(i, x)| if i < last { weight * x } else { *x })
        .collect()
}

/// The arclength's inner product: the states weighted by `weight`.
fn weighted_dot(a: &[f64], b: &[f64], weight: f64) -> f64 {
    let last = a.len() - 1;
    weight * dot(&a[..last], &b[..last]) + a[last] * b[last]
}

fn sign(v: f64) -> i8 {
    if v > 0.0 {
        1
    } else if v < 0.0 {
        -1
    } else {
        0
    }
}

/// Trace a branch. The start is `guess`, corrected under
/// `start_constraint·(y − guess) = 0` (e.g. the parameter fixed, or an
/// amplitude fixed when leaving a Hopf point); the branch then runs in the
/// direction whose tangent has a positive product with `orientation`.
pub fn trace_branch<P: ContinuationProblem + ?Sized>(
    problem: &mut P,
    guess: &[f64],
    start_constraint: &[f64],
    orientation: &[f64],
    params: &ContinuationParams,
    observer: &mut dyn ContinuationObserver,
) -> Result<BranchSummary, ContError> {
    params.validate()?;
    let n = problem.equations();
    assert_eq!(
        guess.len(),
        n + 1,
        "guess must hold the unknowns and the parameter"
    );
    let start = correct(
        problem,
        guess.to_vec(),
        start_constraint,
        guess,
        0.0,
        params,
    )?;
    let mut tau = tangent(&start.jacobian, start_constraint, params.state_weight).ok_or(
        ContError::Singular {
            parameter: start.y[n],
        },
    )?;
    if dot(&tau, orientation) < 0.0 {
        tau.iter_mut().for_each(|v| *v = -*v);
    }
    let analysis = problem.analyse(&start.y, &start.jacobian, &tau)?;
    let mut previous = BranchPoint {
        y: start.y,
        tangent: tau,
        analysis,
        newton_iterations: start.iterations,
    };
    problem.accept(&previous.y);
    let mut summary = BranchSummary {
        points: 1,
        special_points: 0,
        stop: StopReason::MaxPoints,
        newton_iterations: start.iterations,
    };
    if !observer.on_point(0, &previous) {
        summary.stop = StopReason::Stopped;
        return Ok(summary);
    }
    let in_range = |p: f64| p >= params.parameter_min && p <= params.parameter_max;
    if !in_range(previous.parameter()) {
        summary.stop = StopReason::LeftRange {
            parameter: previous.parameter(),
        };
        return Ok(summary);
    }
    let mut ds = params.ds;
    while summary.points < params.max_points {
        // Predict and correct, shrinking the step on failure.
        let attempt = |problem: &mut P, ds: f64| -> Result<(Corrected, Vec<f64>), ContError> {
            let predicted: Vec<f64> = previous
                .y
                .iter()
                .zip(&previous.tangent)
                .map(|(y, t)| y + ds * t)
                .collect();
            let corrected = correct(
                problem,
                predicted,
                &weighted(&previous.tangent, params.state_weight),
                &previous.y,
                ds,
                params,
            )?;
            let new_tangent = tangent(&corrected.jacobian, &previous.tangent, params.state_weight)
                .ok_or(ContError::Singular {
                    parameter: corrected.y[n],
                })?;
            // A sharp turn means the corrector jumped to another branch.
            if weighted_dot(&new_tangent, &previous.tangent, params.state_weight) < 0.8 {
                return Err(ContError::Evaluation(
                    "the tangent turned too sharply (possible branch jump)".into(),
                ));
            }
            Ok((corrected, new_tangent))
        };
        let (mut corrected, mut new_tangent) = match attempt(problem, ds) {
            Ok(result) => result,
            Err(error) => {
                ds *= 0.5;
                if ds < params.ds_min {
                    summary.stop = StopReason::StepTooSmall {
                        parameter: previous.parameter(),
                        cause: error.to_string(),
                    };
                    return Ok(summary);
                }
                continue;
            }
        };
        // Land exactly on the end of the range rather than beyond it.
        let mut last = false;
        let p_new = corrected.y[n];
        if !in_range(p_new) {
            let bound = if p_new > params.parameter_max {
                params.parameter_max
            } else {
                params.parameter_min
            };
            let p_old = previous.parameter();
            let mut step = ds;
            for _ in 0..4 {
                let p_now = corrected.y[n];
                if (p_now - bound).abs() <= 1e-9 * (1.0 + bound.abs()) || p_now == p_old {
                    break;
                }
                step *= (bound - p_old) / (p_now - p_old);
                match attempt(problem, step) {
                    Ok(result) => (corrected, new_tangent) = result,
                    Err(_) => break,
                }
            }
            ds = step;
            last = true;
        }
        let analysis = problem.analyse(&corrected.y, &corrected.jacobian, &new_tangent)?;
        let point = BranchPoint {
            y: corrected.y,
            tangent: new_tangent,
            analysis,
            newton_iterations: corrected.iterations,
        };
        summary.newton_iterations += corrected.iterations;

        // Special points between `previous` and `point`. Turning points and
        // user points come from the tangent and the parameter alone, so they
        // are looked for everywhere; the other tests (multipliers,
        // eigenvalues, normal-form coefficients) only between reliable points.
        let reliable = previous.analysis.reliable && point.analysis.reliable;
        {
            let mut found: Vec<SpecialPoint> = Vec::new();
            for (k, (a, b)) in previous
                .analysis
                .tests
                .iter()
                .zip(&point.analysis.tests)
                .enumerate()
            {
                let geometric = matches!(
                    a.kind,
                    SpecialKind::Fold | SpecialKind::FoldOfCycles | SpecialKind::UserPoint
                );
                if (reliable || geometric) && sign(a.value) != sign(b.value) && sign(a.value) != 0 {
                    if let Some(special) = locate(
                        problem,
                        &previous,
                        &point,
                        k,
                        ds,
                        summary.points - 1,
                        params,
                    ) {
                        if problem.confirm(special.kind, &special.point.analysis) {
                            let mut special = special;
                            special.data = problem.special_data(special.kind, &special.point.y);
                            found.push(special);
                        }
                    }
                }
            }
            found.sort_by(|a, b| {
                let sa = dot(&a.point.y, &previous.tangent);
                let sb = dot(&b.point.y, &previous.tangent);
                sa.total_cmp(&sb)
            });
            for special in &found {
                observer.on_special(special);
                summary.special_points += 1;
            }
        }
        problem.accept(&point.y);
        let index = summary.points;
        summary.points += 1;
        if !observer.on_point(index, &point) {
            summary.stop = StopReason::Stopped;
            return Ok(summary);
        }
        if last {
            summary.stop = StopReason::LeftRange {
                parameter: point.parameter(),
            };
            return Ok(summary);
        }
        if point.newton_iterations <= 3 {
            ds = (ds * 1.3).min(params.ds_max);
        } else if point.newton_iterations >= 6 {
            ds = (ds * 0.7).max(params.ds_min);
        }
        previous = point;
    }
    summary.stop = StopReason::MaxPoints;
    Ok(summary)
}

/// Locate the zero of test function `k` between `a` and `b` (which are `ds`
/// apart along the arclength from `a`).
fn locate<P: ContinuationProblem + ?Sized>(
    problem: &mut P,
    a: &BranchPoint,
    b: &BranchPoint,
    k: usize,
    ds: f64,
    after_index: usize,
    params: &ContinuationParams,
) -> Option<SpecialPoint> {
    let n = problem.equations();
    let kind = a.analysis.tests[k].kind;
    let (mut s_lo, mut s_hi) = (0.0, ds);
    let (mut v_lo, mut v_hi) = (a.analysis.tests[k].value, b.analysis.tests[k].value);
    let mut lo = a.clone();
    let mut hi = b.clone();
    let mut retained_side = 0i8;
    for _ in 0..80 {
        let slope = lo.tangent[n].abs().max(hi.tangent[n].abs());
        if (s_hi - s_lo) * slope <= params.locate_tolerance || (s_hi - s_lo) <= 1e-14 * (1.0 + ds) {
            break;
        }
        // Regula falsi with the Illinois modification, kept inside the
        // middle 90 % of the bracket so that sign-only tests bisect.
        let mut s = if v_hi != v_lo {
            s_lo - v_lo * (s_hi - s_lo) / (v_hi - v_lo)
        } else {
            0.5 * (s_lo + s_hi)
        };
        let width = s_hi - s_lo;
        s = s.clamp(s_lo + 0.05 * width, s_hi - 0.05 * width);
        let predicted: Vec<f64> = a.y.iter().zip(&a.tangent).map(|(y, t)| y + s * t).collect();
        let constraint = weighted(&a.tangent, params.state_weight);
        let corrected = correct(problem, predicted, &constraint, &a.y, s, params).ok()?;
        let t = tangent(&corrected.jacobian, &a.tangent, params.state_weight)?;
        let analysis = problem
            .analyse(&corrected.y, &corrected.jacobian, &t)
            .ok()?;
        let v = analysis.tests[k].value;
        let point = BranchPoint {
            y: corrected.y,
            tangent: t,
            analysis,
            newton_iterations: corrected.iterations,
        };
        if v == 0.0 {
            lo = point.clone();
            hi = point;
            break;
        }
        if sign(v) == sign(v_lo) {
            s_lo = s;
            v_lo = v;
            lo = point;
            if retained_side == 1 {
                v_hi *= 0.5;
            }
            retained_side = 1;
        } else {
            s_hi = s;
            v_hi = v;
            hi = point;
            if retained_side == -1 {
                v_lo *= 0.5;
            }
            retained_side = -1;
        }
    }
    let bracket = (lo.parameter(), hi.parameter());
    // Report the end of the bracket with the smaller |test| (for sign-only
    // tests the two are equally good; take the later one).
    let chosen = if lo.analysis.tests[k].value.abs() < hi.analysis.tests[k].value.abs() {
        lo
    } else {
        hi
    };
    Some(SpecialPoint {
        kind,
        point: chosen,
        after_index,
        bracket,
        data: Vec::new(),
    })
}
