//! The one continuation loop: pseudo-arclength predictor–corrector on
//! `F(y) = 0`, `y = (u, p) ∈ R^(N+1)`, with adaptive steps, test functions on
//! every point and location of the special points they reveal.
//!
//! Predictor: `y_pred = y_k + ds τ_k`. Corrector: Newton on the bordered
//! system `[F_y; τ_kᵀ] Δ = −[F(y); τ_k·(y − y_k) − ds]` (Keller 1977). The new
//! tangent solves `[F_y; τ_kᵀ] τ = e_(N+1)`, normalised, so it keeps the
//! orientation of the previous one. A test function whose sign differs
//! between two points brackets a special point, which is then located by a
//! safeguarded regula falsi ([`Illinois`]) along the arclength until the
//! parameter varies by less than the requested tolerance across the bracket.

use crate::linalg::{dot, norm, Complex, LuWorkspace};
use crate::numeric::roots::{BracketEnd, Illinois};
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
    /// Which special point a sign change of `value` signals.
    pub kind: SpecialKind,
    /// The test function's value (a sign change brackets the special point).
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

/// Data that a located special point carries for a start from it (branch
/// switching, a curve, a branch of orbits), by kind.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum SpecialData {
    /// Nothing beyond the point itself.
    #[default]
    None,
    /// A Hopf point: the frequency ω [rad/s] and the critical eigenvector
    /// `re + i im` (normalised).
    Hopf {
        /// The Hopf frequency [rad/s].
        omega: f64,
        /// Real part of the critical eigenvector.
        eigenvector_re: Vec<f64>,
        /// Imaginary part of the critical eigenvector.
        eigenvector_im: Vec<f64>,
    },
    /// A period doubling or branch point of cycles: the direction of the
    /// new branch in the shooting unknowns.
    Switch {
        /// The direction of the other branch in the problem's unknowns.
        direction: Vec<f64>,
    },
}

impl SpecialData {
    /// The Hopf frequency ω [rad/s], for Hopf data.
    pub fn omega(&self) -> Option<f64> {
        match self {
            SpecialData::Hopf { omega, .. } => Some(*omega),
            _ => None,
        }
    }

    /// The branch-switching direction, for PD and BPC data.
    pub fn direction(&self) -> Option<&[f64]> {
        match self {
            SpecialData::Switch { direction } => Some(direction),
            _ => None,
        }
    }
}

/// What a two-parameter curve measures at a point besides its test
/// functions, for its file.
#[derive(Clone, Debug, Default, PartialEq)]
pub enum CurveMeasures {
    /// Nothing (one-parameter branches).
    #[default]
    None,
    /// A Hopf curve: the first Lyapunov coefficient l1 (`None` where the
    /// normal form is not defined).
    Hopf {
        /// The first Lyapunov coefficient l1 (`None` where the normal form is not defined).
        first_lyapunov: Option<f64>,
    },
    /// A curve of cycles: the fold's quadratic coefficient (where it is
    /// defined) and the side on which the orbits exist in the first
    /// parameter (+1 above, −1 below, 0 undecided).
    Cycle {
        /// The fold's quadratic coefficient, where defined.
        quadratic_coefficient: Option<f64>,
        /// Side of the orbits in the first parameter: +1 above, -1 below, 0 undecided.
        orbit_side: f64,
    },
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
    /// What a two-parameter curve measures here.
    pub measures: CurveMeasures,
    /// When the spectrum holds only the dominant multipliers (Newton–Picard
    /// shooting): every one left out is smaller than this in modulus.
    pub spectrum_bound: Option<f64>,
    /// Equilibria: how many real eigenvalues and how many complex pairs
    /// have a positive real part. Where they change by more than one
    /// between two points, two crossings (two Hopf points, or a Hopf point
    /// and a fold) fell in one step and a test function's sign sees only
    /// their parity: the driver retries the step shorter.
    pub unstable_count: Option<(usize, usize)>,
}

/// Why a continuation step or start failed.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum ContError {
    /// Newton's method did not converge.
    #[error("Newton's method did not converge at parameter {parameter} (residual {residual:e} after {iterations} iterations)")]
    NewtonFailed {
        /// The parameter value where it was tried.
        parameter: f64,
        /// The last residual norm.
        residual: f64,
        /// Iterations done.
        iterations: usize,
    },
    /// The Jacobian is singular.
    #[error("the Newton matrix is singular at parameter {parameter}")]
    Singular {
        /// The parameter value where it is.
        parameter: f64,
    },
    /// The problem could not be evaluated (an integration failed, say).
    #[error("{0}")]
    Evaluation(String),
    /// An inconsistent setting, with what is wrong.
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

    /// After [`Self::accept`], bring the accepted point's `tangent` into the
    /// problem's new frame: where accepting moves a phase condition to the
    /// point, the branch it defines from there is another curve through the
    /// same point (the orbits the same, their starts shifted along them),
    /// whose tangent differs from the old one by a phase-shift direction.
    /// Returns whether the tangent changed (the driver then normalises it).
    /// Default: unchanged.
    fn realign_tangent(&self, _y: &[f64], _tangent: &mut [f64]) -> bool {
        false
    }

    /// Why the parameters of `y` lie outside the model's domain (see
    /// [`crate::system::System::check_parameters`]), or `Ok`: the branch
    /// stops at the boundary instead of stepping across it.
    fn admissible(&self, _y: &[f64]) -> Result<(), String> {
        Ok(())
    }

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

    /// Whether the branch ends at a located special point of `kind` (a
    /// fold-of-cycles curve at a Bautin point, where its orbits shrink to
    /// zero amplitude: beyond it the curve retraces itself).
    fn ends_at(&self, _kind: SpecialKind) -> bool {
        false
    }

    /// Move the located end point `y` of a branch that ends there (see
    /// [`Self::ends_at`]) onto the end itself where the problem can place
    /// it more exactly than the location along the branch (a periodic
    /// branch's Hopf point, on the equilibria). Default: as located.
    fn refine_end(&mut self, _kind: SpecialKind, _y: &mut [f64]) {}

    /// `F_y(y) v`, exactly, for a problem whose `evaluate` gives only an
    /// approximate Jacobian (Newton–Picard shooting: the monodromy exact
    /// on its dominant subspace only); `None` when the Jacobian is exact.
    /// The driver solves with these products by GMRES until the residual
    /// is small ([`TANGENT_REFINEMENT`] for tangents, [`NEWTON_REFINEMENT`]
    /// for Newton steps unless [`Self::approximate_newton_suffices`]), so
    /// the tangents are those of the exact matrix.
    fn exact_product(&mut self, _y: &[f64], _v: &[f64]) -> Option<Result<Vec<f64>, ContError>> {
        None
    }

    /// Relative error of [`Self::exact_product`] against `|F_y| |z|` (its
    /// integration's tolerance, with a margin): the floor below which the
    /// driver does not refine a residual.
    fn product_noise(&self) -> f64 {
        DEFAULT_PRODUCT_NOISE
    }

    /// Whether Newton's corrections may use the approximate Jacobian of
    /// `evaluate` as it is, without exact solves: where the approximation
    /// leaves out only a part of the map that contracts strongly, Newton
    /// converges nearly as fast, and the root is the same (only the
    /// tangents, and so the fold test, need the exact matrix).
    fn approximate_newton_suffices(&self) -> bool {
        false
    }

    /// Extra data to store with a located special point (the Hopf frequency
    /// and eigenvector, a branch-switching direction).
    fn special_data(&mut self, _kind: SpecialKind, _y: &[f64]) -> SpecialData {
        SpecialData::None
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
    /// Stop when the parameter exceeds this value.
    pub parameter_max: f64,
    /// Newton stops when the step in the states is at most
    /// `tol·(1 + ‖x‖∞)` and the step in the parameters at most
    /// `tol·(1 + ‖p‖∞)`, each measured on its own (a stiffness of 3e5 N/m
    /// must not loosen the test on displacements of millimetres).
    /// Default: 1e-9.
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
    /// Weight of the parameter unknowns other than the continued one (a
    /// two-parameter curve's first parameter) in the same sum. Default: 1.
    /// A curve over two parameters of unlike ranges (V over 5–200 m/s
    /// against a damping factor over 0.1–2) steps evenly in both with the
    /// squared ratio of their ranges.
    pub parameter_weight: f64,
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
            parameter_weight: 1.0,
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
        if !(self.parameter_weight > 0.0 && self.parameter_weight.is_finite()) {
            return bad(format!(
                "the parameter weight must be positive and finite (got {})",
                self.parameter_weight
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
    /// The unknowns: the problem's state followed by the parameter.
    pub y: Vec<f64>,
    /// The unit tangent of the branch at this point.
    pub tangent: Vec<f64>,
    /// Stability, test functions and measures at the point.
    pub analysis: PointAnalysis,
    /// Newton iterations the corrector took.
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
    /// Which bifurcation was found.
    pub kind: SpecialKind,
    /// The located point.
    pub point: BranchPoint,
    /// Index of the branch point after which it lies.
    pub after_index: usize,
    /// Parameter values bracketing it when location stopped.
    pub bracket: (f64, f64),
    /// Data from [`ContinuationProblem::special_data`].
    pub data: SpecialData,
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
    LeftRange {
        /// The parameter value where it did.
        parameter: f64,
    },
    /// The point budget was used.
    MaxPoints,
    /// Steps shrank below `ds_min` after repeated failures.
    StepTooSmall {
        /// The parameter value where it did.
        parameter: f64,
        /// Why the last step failed.
        cause: String,
    },
    /// The observer asked to stop.
    Stopped,
    /// The next step would leave the model's domain (a speed through zero,
    /// say): the branch ends at its last point inside.
    LeftDomain {
        /// The parameter value of the last point.
        parameter: f64,
        /// What the model refuses beyond it.
        reason: String,
    },
    /// The process was asked to stop (SIGINT, SIGTERM; see
    /// [`crate::util::interrupted`]); the last point is complete.
    Interrupted,
    /// The branch ends at a special point beyond which it has no meaning
    /// ([`ContinuationProblem::ends_at`]); that point is its last.
    EndPoint {
        /// The special point's kind.
        kind: SpecialKind,
        /// Its parameter value.
        parameter: f64,
    },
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
            StopReason::LeftDomain { parameter, reason } => write!(
                f,
                "stopped at parameter {parameter}, the boundary of the model's domain: beyond it {reason}"
            ),
            StopReason::Interrupted => write!(f, "interrupted"),
            StopReason::EndPoint { kind, parameter } => {
                write!(f, "ended at a {kind} point at parameter {parameter}")
            }
        }
    }
}

/// What a branch file keeps of the tracer after each point, so that the
/// branch can be taken up there ([`BranchTracer::resume`]).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ResumeState {
    /// The last point's unknowns (state, then the parameter).
    pub y: Vec<f64>,
    /// Its unit tangent.
    pub tangent: Vec<f64>,
    /// The arclength step the next point is tried with.
    pub ds: f64,
    /// Points on the branch so far.
    pub points: usize,
    /// Equilibrium branches (traced in two directions): which run this
    /// state belongs to.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub run: Option<usize>,
    /// Equilibrium branches: how the run ended, once it did (a run that
    /// ran out of points or was interrupted is taken up; one that reached
    /// its end is not).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ended: Option<RunEnd>,
}

/// How one run of a branch ended, as a resume state keeps it.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RunEnd {
    /// The stop reason, as printed.
    pub stop: String,
    /// Whether `--resume` takes the run up (it ran out of points or was
    /// interrupted) or keeps it as it is.
    pub resumable: bool,
    /// Whether it ended by failure.
    pub failed: bool,
}

/// How a run ended, and its cost.
#[derive(Clone, Debug)]
pub struct BranchSummary {
    /// Regular points computed.
    pub points: usize,
    /// Special points located.
    pub special_points: usize,
    /// Why the branch stopped.
    pub stop: StopReason,
    /// Newton iterations over the whole branch.
    pub newton_iterations: usize,
    /// Special points whose test changed sign between two points but which
    /// could not be located (a corrector inside the bracket failed): not in
    /// the branch, so said here rather than dropped.
    pub unlocated: Vec<Unlocated>,
}

/// A special point bracketed by a sign change of its test between two
/// branch points, whose location failed.
#[derive(Clone, Debug, PartialEq)]
pub struct Unlocated {
    /// The kind the test signals.
    pub kind: SpecialKind,
    /// The continuation parameter at the bracket's two ends.
    pub between: (f64, f64),
    /// Why the location failed.
    pub cause: String,
}

impl fmt::Display for Unlocated {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "a {} point between {} and {} of the continuation parameter was bracketed but could not be located ({}); it is not in the branch: a smaller --ds-max there may locate it",
            self.kind.label(),
            self.between.0,
            self.between.1,
            self.cause
        )
    }
}

impl StopReason {
    /// True when the branch ended before its end by design: by failure,
    /// or interrupted (the result is incomplete).
    pub fn is_failure(&self) -> bool {
        matches!(
            self,
            StopReason::StepTooSmall { .. } | StopReason::Interrupted
        )
    }
}

struct Corrected {
    y: Vec<f64>,
    jacobian: Mat<f64>,
    /// Where `jacobian` was evaluated (the last iterate before `y`).
    evaluated_at: Vec<f64>,
    iterations: usize,
}

/// Relative residual to which a Newton step's linear solve is refined when
/// the problem's Jacobian is approximate: the steps then converge as
/// Newton's to within this factor per iteration.
pub const NEWTON_REFINEMENT: f64 = 1e-6;

/// Relative residual to which a tangent's linear solve is refined: the
/// tangent's parameter component is the fold test, located to 1e-8.
pub const TANGENT_REFINEMENT: f64 = 1e-11;

/// Relative error of an exact product `F_y z` against `‖F_y‖ ‖z‖` for a
/// problem that does not say ([`ContinuationProblem::product_noise`]).
const DEFAULT_PRODUCT_NOISE: f64 = 1e-10;

/// Trials a special point's search may back off from when the branch's end
/// degenerates its system ([`BranchTracer::locate`]): each halves the
/// distance to the converged end, so 12 reach 2.4e-4 of the bracket.
const MAX_END_BACK_OFFS: usize = 12;

/// GMRES iterations before a solve that does not converge is an error.
const MAX_REFINEMENTS: usize = 60;

/// The work arrays of the corrector and the tangent, sized once for a
/// problem of `n` equations: the residual, `F_y`, the bordered matrix
/// `[F_y; cᵀ]`, its right-hand side and its LU factorisation. Newton's
/// iterations allocate nothing.
struct Workspace {
    residual: Vec<f64>,
    jacobian: Mat<f64>,
    bordered: Mat<f64>,
    rhs: Mat<f64>,
    lu: LuWorkspace,
}

impl Workspace {
    fn new(n: usize) -> Self {
        Self {
            residual: vec![0.0; n],
            jacobian: Mat::zeros(n, n + 1),
            bordered: Mat::zeros(n + 1, n + 1),
            rhs: Mat::zeros(n + 1, 1),
            lu: LuWorkspace::new(n + 1),
        }
    }

    /// Solve `[J; rowᵀ] x = rhs` (the right-hand side already in
    /// `self.rhs`, `J` in `jacobian`, or in `self.jacobian` when `None`)
    /// into `self.rhs`; false when singular.
    fn solve_bordered(&mut self, jacobian: Option<&Mat<f64>>, row: &[f64]) -> bool {
        let jacobian = jacobian.unwrap_or(&self.jacobian);
        let n = jacobian.nrows();
        for j in 0..=n {
            for i in 0..n {
                self.bordered[(i, j)] = jacobian[(i, j)];
            }
            self.bordered[(n, j)] = row[j];
        }
        self.lu.factor(self.bordered.as_ref());
        self.lu.solve_in_place(self.rhs.as_mut())
    }

    /// [`Self::solve_bordered`], then, for a problem with an approximate
    /// Jacobian, GMRES on the exact bordered matrix with its exact products
    /// at `at`, preconditioned (on the right) by the approximate matrix's LU
    /// factors and started from their solution, until the residual is below
    /// `tolerance` times the right-hand side's (Euclidean norms). Where the
    /// approximation misses only small multipliers the preconditioned
    /// matrix is the identity plus a few outlying eigenvalues, and GMRES
    /// needs a few products. Ok(false) when singular.
    fn solve_exact<P: ContinuationProblem + ?Sized>(
        &mut self,
        problem: &mut P,
        at: &[f64],
        jacobian: Option<&Mat<f64>>,
        row: &[f64],
        tolerance: f64,
    ) -> Result<bool, ContError> {
        let n = self.rhs.nrows() - 1;
        let b: Vec<f64> = (0..=n).map(|k| self.rhs[(k, 0)]).collect();
        if !self.solve_bordered(jacobian, row) {
            return Ok(false);
        }
        let mut z: Vec<f64> = (0..=n).map(|k| self.rhs[(k, 0)]).collect();
        let Some(product) = problem.exact_product(at, &z) else {
            return Ok(true);
        };
        let exact = |problem: &mut P, v: &[f64]| -> Result<Vec<f64>, ContError> {
            let mut out = match problem.exact_product(at, v) {
                Some(product) => product?,
                None => unreachable!("the problem gave an exact product before"),
            };
            out.push(dot(row, v));
            Ok(out)
        };
        let mut first = product?;
        first.push(dot(row, &z));
        let r0: Vec<f64> = b.iter().zip(&first).map(|(a, c)| a - c).collect();
        // The exact products carry the integration's error, relative to the
        // size of what is integrated, |F_y| |z| component by component (each
        // column's part of the product is integrated to the tolerance of its
        // own size): below that floor a residual is as small as it gets.
        // Not ‖F_y‖ ‖z‖: a period or parameter column with large entries
        // (a vehicle's contact accelerations) would set the floor of every
        // solve, above the right-hand side itself on the two-car train, and
        // Newton's steps would be the subspace's approximate ones
        // (converging at the rate of the largest left-out multiplier).
        let sizes: Vec<f64> = (0..=n)
            .map(|i| {
                (0..=n)
                    .map(|j| (self.bordered[(i, j)] * z[j]).abs())
                    .sum::<f64>()
            })
            .collect();
        let floor = problem.product_noise() * norm(&sizes);
        let target = (tolerance * norm(&b)).max(floor);
        let beta = norm(&r0);
        if beta <= target {
            return Ok(true);
        }
        // Arnoldi with modified Gram–Schmidt; Givens rotations keep the
        // least-squares residual `|g_(j+1)|` at hand.
        let mut basis: Vec<Vec<f64>> = vec![r0.iter().map(|v| v / beta).collect()];
        let mut preconditioned: Vec<Vec<f64>> = Vec::new();
        let mut hessenberg: Vec<Vec<f64>> = Vec::new();
        let mut rotations: Vec<(f64, f64)> = Vec::new();
        let mut g = vec![beta];
        for j in 0..MAX_REFINEMENTS {
            for (k, v) in basis[j].iter().enumerate() {
                self.rhs[(k, 0)] = *v;
            }
            if !self.lu.solve_in_place(self.rhs.as_mut()) {
                return Ok(false);
            }
            let zj: Vec<f64> = (0..=n).map(|k| self.rhs[(k, 0)]).collect();
            let mut w = exact(problem, &zj)?;
            preconditioned.push(zj);
            let mut column = vec![0.0; j + 2];
            for (i, v) in basis.iter().enumerate() {
                let h = dot(&w, v);
                column[i] = h;
                w.iter_mut().zip(v).for_each(|(a, c)| *a -= h * c);
            }
            let length = norm(&w);
            column[j + 1] = length;
            for (i, &(c, s)) in rotations.iter().enumerate() {
                let (a, d) = (column[i], column[i + 1]);
                column[i] = c * a + s * d;
                column[i + 1] = -s * a + c * d;
            }
            let (a, d) = (column[j], column[j + 1]);
            let radius = a.hypot(d);
            let (c, s) = if radius == 0.0 {
                (1.0, 0.0)
            } else {
                (a / radius, d / radius)
            };
            column[j] = radius;
            column[j + 1] = 0.0;
            rotations.push((c, s));
            g.push(-s * g[j]);
            g[j] *= c;
            hessenberg.push(column);
            let residual = g[j + 1].abs();
            if residual <= target || length == 0.0 {
                // Back substitution of the triangular least-squares system.
                let k = j + 1;
                let mut coefficients = vec![0.0; k];
                for i in (0..k).rev() {
                    let mut v = g[i];
                    for l in i + 1..k {
                        v -= hessenberg[l][i] * coefficients[l];
                    }
                    coefficients[i] = v / hessenberg[i][i];
                }
                for (y, zi) in coefficients.iter().zip(&preconditioned) {
                    z.iter_mut().zip(zi).for_each(|(a, c)| *a += y * c);
                }
                for (k, zk) in z.iter().enumerate() {
                    self.rhs[(k, 0)] = *zk;
                }
                return Ok(z.iter().all(|v| v.is_finite()));
            }
            basis.push(w.iter().map(|v| v / length).collect());
        }
        Err(ContError::Evaluation(format!(
            "the Newton–Picard linear solve did not converge in {MAX_REFINEMENTS} GMRES \
             iterations (relative residual {:.1e}): the dominant subspace misses \
             multipliers near the unit circle (use --method dense)",
            g[MAX_REFINEMENTS].abs() / norm(&b)
        )))
    }

    /// Newton on `F(y) = 0`, `c·(y − y_ref) = target`.
    fn correct<P: ContinuationProblem + ?Sized>(
        &mut self,
        problem: &mut P,
        mut y: Vec<f64>,
        constraint: &[f64],
        y_ref: &[f64],
        target: f64,
        params: &ContinuationParams,
    ) -> Result<Corrected, ContError> {
        let n = problem.equations();
        let mut first_residual = None;
        let mut parameters_settled = false;
        // Newton with an approximate matrix, while its steps contract; exact
        // solves from the first step that shrinks by less than half.
        let mut approximate = problem.approximate_newton_suffices();
        let mut last_step = f64::INFINITY;
        // The residuals of the iterations so far and the last step of the
        // parameters relative to their size (for the noise floor below).
        let mut residuals: Vec<f64> = Vec::with_capacity(params.max_newton_iterations);
        let mut relative_parameter_step = f64::INFINITY;
        for iteration in 1..=params.max_newton_iterations {
            problem.evaluate(&y, &mut self.residual, &mut self.jacobian)?;
            let size = self.residual.iter().fold(0.0f64, |m, r| m.max(r.abs()));
            let initial = *first_residual.get_or_insert(size);
            if !size.is_finite() || size > 1e6 * (1.0 + initial) {
                break;
            }
            residuals.push(size);
            // Two-parameter curves only (one-parameter branches iterate on):
            // a point is as converged as its evaluation allows when
            // - the fold is nearly degenerate (a small quadratic
            //   coefficient: close to a cusp): the fold condition fixes the
            //   orbit along its null direction only weakly, and Newton's
            //   steps wander along it at the residual's noise floor while
            //   the parameters, which depend on that direction only
            //   quadratically, have settled; or
            // - the residual has stalled at the shooting's integration
            //   error near the tolerance (the train's fold curve: 1.6e-9
            //   against 1e-9 for ten iterations): not halved in two
            //   iterations, within STALL_MARGIN of the tolerance, and the
            //   parameters' steps too.
            let settled_at_degenerate_fold =
                iteration > 2 && parameters_settled && size <= params.newton_tolerance;
            let stalled_at_noise = at_noise_floor(&residuals, params.newton_tolerance)
                && relative_parameter_step <= STALL_MARGIN * params.newton_tolerance;
            if problem.parameter_unknowns() > 1 && (settled_at_degenerate_fold || stalled_at_noise)
            {
                return Ok(Corrected {
                    evaluated_at: y.clone(),
                    y,
                    jacobian: self.jacobian.clone(),
                    iterations: iteration - 1,
                });
            }
            for i in 0..n {
                self.rhs[(i, 0)] = -self.residual[i];
            }
            let offset: f64 = constraint
                .iter()
                .zip(y.iter().zip(y_ref))
                .map(|(c, (a, b))| c * (a - b))
                .sum();
            self.rhs[(n, 0)] = target - offset;
            let parameter = y[n];
            let at = y.clone();
            let solved = if approximate {
                self.solve_bordered(None, constraint)
            } else {
                self.solve_exact(problem, &at, None, constraint, NEWTON_REFINEMENT)?
            };
            if !solved {
                return Err(ContError::Singular { parameter });
            }
            for (k, yi) in y.iter_mut().enumerate() {
                *yi += self.rhs[(k, 0)];
            }
            let first_parameter = n + 1 - problem.parameter_unknowns();
            let largest_step = |range: std::ops::Range<usize>| {
                range.fold(0.0f64, |m, k| m.max(self.rhs[(k, 0)].abs()))
            };
            let largest = |values: &[f64]| values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let state_step = largest_step(0..first_parameter);
            let parameter_step = largest_step(first_parameter..n + 1);
            let step = state_step.max(parameter_step);
            let state_scale = 1.0 + largest(&y[..first_parameter]);
            let parameter_scale = 1.0 + largest(&y[first_parameter..]);
            parameters_settled = parameter_step <= params.newton_tolerance * parameter_scale;
            relative_parameter_step = parameter_step / parameter_scale;
            if approximate && step > 0.5 * last_step {
                approximate = false;
            }
            last_step = step;
            if parameters_settled && state_step <= params.newton_tolerance * state_scale {
                return Ok(Corrected {
                    y,
                    jacobian: self.jacobian.clone(),
                    evaluated_at: at,
                    iterations: iteration,
                });
            }
        }
        problem
            .evaluate(&y, &mut self.residual, &mut self.jacobian)
            .ok();
        Err(ContError::NewtonFailed {
            parameter: y[n],
            residual: self.residual.iter().fold(0.0f64, |m, r| m.max(r.abs())),
            iterations: params.max_newton_iterations,
        })
    }

    /// Unit tangent (in the arclength's norm, states weighted by `weight`):
    /// the null vector of `F_y`, oriented by `reference` (the solution of
    /// `[F_y; referenceᵀ] τ = e_(N+1)`).
    fn tangent<P: ContinuationProblem + ?Sized>(
        &mut self,
        problem: &mut P,
        corrected: &Corrected,
        reference: &[f64],
        weights: ArcWeights,
    ) -> Result<Vec<f64>, ContError> {
        let jacobian = &corrected.jacobian;
        let n = jacobian.nrows();
        self.rhs.fill(0.0);
        self.rhs[(n, 0)] = 1.0;
        let singular = ContError::Singular {
            parameter: corrected.y[n],
        };
        if !self.solve_exact(
            problem,
            &corrected.evaluated_at,
            Some(jacobian),
            reference,
            TANGENT_REFINEMENT,
        )? {
            return Err(singular);
        }
        let mut t: Vec<f64> = (0..=n).map(|k| self.rhs[(k, 0)]).collect();
        let length = weights.dot(&t, &t).sqrt();
        t.iter_mut().for_each(|v| *v /= length);
        Ok(t)
    }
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
    let mut workspace = Workspace::new(n);
    let corrected = workspace.correct(problem, guess.to_vec(), &constraint, guess, 0.0, params)?;
    Ok((corrected.y, corrected.jacobian))
}

/// The arclength's weights: the states by `state`, the parameter unknowns
/// before the continued one (from index `first_parameter`) by `parameter`,
/// the continued parameter (the last unknown) by 1.
#[derive(Clone, Copy, Debug)]
struct ArcWeights {
    state: f64,
    parameter: f64,
    first_parameter: usize,
}

impl ArcWeights {
    /// The weights of `params` for `problem`'s unknowns (`unknowns` of them).
    fn new<P: ContinuationProblem + ?Sized>(
        params: &ContinuationParams,
        problem: &P,
        unknowns: usize,
    ) -> Self {
        Self {
            state: params.state_weight,
            parameter: params.parameter_weight,
            first_parameter: unknowns.saturating_sub(problem.parameter_unknowns()),
        }
    }

    fn of(&self, i: usize, unknowns: usize) -> f64 {
        if i + 1 == unknowns {
            1.0
        } else if i >= self.first_parameter {
            self.parameter
        } else {
            self.state
        }
    }

    /// `v` weighted: the arclength constraint's row for the tangent `v`.
    fn row(&self, v: &[f64]) -> Vec<f64> {
        v.iter()
            .enumerate()
            .map(|(i, x)| self.of(i, v.len()) * x)
            .collect()
    }

    /// The arclength's inner product, summed by group (states, the other
    /// parameters, the continued one), so a one-parameter branch sums as
    /// `w Σ states + dp²` to the last bit.
    fn dot(&self, a: &[f64], b: &[f64]) -> f64 {
        let last = a.len() - 1;
        let first = self.first_parameter.min(last);
        self.state * dot(&a[..first], &b[..first])
            + self.parameter * dot(&a[first..last], &b[first..last])
            + a[last] * b[last]
    }
}

/// Accept the point `y` onto the branch ([`ContinuationProblem::accept`])
/// and realign its `tangent` to the problem's new frame
/// ([`ContinuationProblem::realign_tangent`]): normalised in the
/// arclength's norm and facing the way it faced before.
fn accept_point<P: ContinuationProblem + ?Sized>(
    problem: &mut P,
    params: &ContinuationParams,
    y: &[f64],
    tangent: &mut [f64],
) {
    problem.accept(y);
    let weights = ArcWeights::new(params, &*problem, y.len());
    let before = tangent.to_vec();
    if !problem.realign_tangent(y, tangent) {
        return;
    }
    let length = weights.dot(tangent, tangent).sqrt();
    if !(length.is_finite() && length > 0.0) {
        tangent.copy_from_slice(&before);
        return;
    }
    let facing = weights.dot(tangent, &before).signum();
    tangent.iter_mut().for_each(|v| *v *= facing / length);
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

/// The arclength step: its first value, bounds and how it adapts to the
/// corrector's effort.
#[derive(Clone, Copy, Debug)]
struct StepControl {
    ds: f64,
    ds_min: f64,
    ds_max: f64,
}

impl StepControl {
    /// Factor on the step after a failed correction.
    const FAILURE: f64 = 0.5;
    /// Factor on the step after an easy correction.
    const GROWTH: f64 = 1.3;
    /// Factor on the step after a laborious correction.
    const SHRINK: f64 = 0.7;
    /// At most this many Newton iterations is an easy correction.
    const EASY: usize = 3;
    /// At least this many is a laborious one.
    const LABORIOUS: usize = 6;

    fn new(params: &ContinuationParams) -> Self {
        Self {
            ds: params.ds,
            ds_min: params.ds_min,
            ds_max: params.ds_max,
        }
    }

    /// Shrink after a failure; false when the step fell below its minimum.
    fn failed(&mut self) -> bool {
        self.ds *= Self::FAILURE;
        self.ds >= self.ds_min
    }

    /// Adapt to the Newton iterations a point took.
    fn adapt(&mut self, iterations: usize) {
        if iterations <= Self::EASY {
            self.ds = (self.ds * Self::GROWTH).min(self.ds_max);
        } else if iterations >= Self::LABORIOUS {
            self.ds = (self.ds * Self::SHRINK).max(self.ds_min);
        }
    }
}

/// What the tracer reports, in branch order: each point, preceded by the
/// special points located between it and the one before.
#[derive(Clone, Debug)]
pub enum BranchEvent {
    /// A converged point and its index on the branch.
    Point {
        /// Number of the point from 0.
        index: usize,
        /// The point.
        point: BranchPoint,
    },
    /// A located special point (reported before the point that follows it).
    Special(SpecialPoint),
}

/// A branch traced point by point: [`BranchTracer::start`] corrects the
/// start, then every [`Iterator::next`] gives the next event, computing the
/// next point when none is pending. [`BranchTracer::summary`] says how the
/// branch ended once the iterator is exhausted.
pub struct BranchTracer<'a, P: ContinuationProblem + ?Sized> {
    problem: &'a mut P,
    params: &'a ContinuationParams,
    workspace: Workspace,
    step: StepControl,
    previous: BranchPoint,
    pending: std::collections::VecDeque<BranchEvent>,
    summary: BranchSummary,
    /// Set when the branch ended (the events already pending still come).
    ended: bool,
}

impl<'a, P: ContinuationProblem + ?Sized> BranchTracer<'a, P> {
    /// Correct the start `guess` under `start_constraint·(y − guess) = 0`
    /// (e.g. the parameter fixed, or an amplitude fixed when leaving a Hopf
    /// point); the branch then runs in the direction whose tangent has a
    /// positive product with `orientation`. The start is the first event.
    pub fn start(
        problem: &'a mut P,
        guess: &[f64],
        start_constraint: &[f64],
        orientation: &[f64],
        params: &'a ContinuationParams,
    ) -> Result<Self, ContError> {
        params.validate()?;
        let n = problem.equations();
        assert_eq!(
            guess.len(),
            n + 1,
            "guess must hold the unknowns and the parameter"
        );
        let mut workspace = Workspace::new(n);
        let start = workspace.correct(
            problem,
            guess.to_vec(),
            start_constraint,
            guess,
            0.0,
            params,
        )?;
        let weights = ArcWeights::new(params, problem, guess.len());
        let mut tau = workspace.tangent(problem, &start, start_constraint, weights)?;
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
        accept_point(problem, params, &previous.y, &mut previous.tangent);
        let mut tracer = Self {
            problem,
            params,
            workspace,
            step: StepControl::new(params),
            pending: std::collections::VecDeque::new(),
            summary: BranchSummary {
                points: 1,
                special_points: 0,
                stop: StopReason::MaxPoints,
                newton_iterations: start.iterations,
                unlocated: Vec::new(),
            },
            ended: false,
            previous: previous.clone(),
        };
        tracer.pending.push_back(BranchEvent::Point {
            index: 0,
            point: previous,
        });
        if !tracer.in_range(tracer.previous.parameter()) {
            tracer.end(StopReason::LeftRange {
                parameter: tracer.previous.parameter(),
            });
        }
        Ok(tracer)
    }

    /// How the branch ended (final once the iterator returned `None`), and
    /// its cost.
    pub fn summary(&self) -> &BranchSummary {
        &self.summary
    }

    /// The latest point of the branch (the corrected first point, before
    /// any step).
    pub fn current_point(&self) -> &BranchPoint {
        &self.previous
    }

    /// The arclength step the next point will be tried with.
    pub fn step_size(&self) -> f64 {
        self.step.ds
    }

    /// Take up a branch at a point computed before (`y` with its unit
    /// `tangent`, the step `ds` the tracer then had, and the `points`
    /// already on the branch): the next point is the one an uninterrupted
    /// run would have computed, since the predictor and the corrector see
    /// the same numbers. The point is analysed again (for the test
    /// functions) but not reported.
    pub fn resume(
        problem: &'a mut P,
        resume: &ResumeState,
        params: &'a ContinuationParams,
    ) -> Result<Self, ContError> {
        params.validate()?;
        let n = problem.equations();
        if resume.y.len() != n + 1 || resume.tangent.len() != n + 1 {
            return Err(ContError::InvalidParams(format!(
                "a resumed point needs {} unknowns and tangent components, found {} and {}",
                n + 1,
                resume.y.len(),
                resume.tangent.len()
            )));
        }
        let workspace = Workspace::new(n);
        let mut residual = vec![0.0; n];
        let mut jacobian = Mat::zeros(n, n + 1);
        problem.evaluate(&resume.y, &mut residual, &mut jacobian)?;
        let analysis = problem.analyse(&resume.y, &jacobian, &resume.tangent)?;
        let mut tangent = resume.tangent.clone();
        accept_point(problem, params, &resume.y, &mut tangent);
        let mut step = StepControl::new(params);
        step.ds = resume.ds.clamp(params.ds_min, params.ds_max);
        Ok(Self {
            problem,
            params,
            workspace,
            step,
            previous: BranchPoint {
                y: resume.y.clone(),
                tangent,
                analysis,
                newton_iterations: 0,
            },
            pending: std::collections::VecDeque::new(),
            summary: BranchSummary {
                points: resume.points,
                special_points: 0,
                stop: StopReason::MaxPoints,
                newton_iterations: 0,
                unlocated: Vec::new(),
            },
            ended: false,
        })
    }

    /// End the branch for `reason`; events already pending still come.
    pub fn end(&mut self, reason: StopReason) {
        self.summary.stop = reason;
        self.ended = true;
    }

    fn in_range(&self, p: f64) -> bool {
        p >= self.params.parameter_min && p <= self.params.parameter_max
    }

    /// Predict by `ds` along the previous tangent and correct.
    /// The tangent predictor: the last point moved `ds` along its tangent.
    fn predict(&self, ds: f64) -> Vec<f64> {
        self.previous
            .y
            .iter()
            .zip(&self.previous.tangent)
            .map(|(y, t)| y + ds * t)
            .collect()
    }

    /// Shrink the step until its prediction lies inside the model's
    /// domain; the reason when even the smallest step leaves it.
    fn step_inside_domain(&mut self) -> Result<(), String> {
        loop {
            match self.problem.admissible(&self.predict(self.step.ds)) {
                Ok(()) => return Ok(()),
                Err(reason) if self.step.ds <= self.params.ds_min => return Err(reason),
                Err(_) => self.step.ds = (self.step.ds / 2.0).max(self.params.ds_min),
            }
        }
    }

    fn attempt(&mut self, ds: f64) -> Result<(Corrected, Vec<f64>), ContError> {
        let predicted = self.predict(ds);
        let previous = &self.previous;
        let weights = ArcWeights::new(self.params, &*self.problem, previous.y.len());
        let corrected = self.workspace.correct(
            self.problem,
            predicted.clone(),
            &weights.row(&previous.tangent),
            &previous.y,
            ds,
            self.params,
        )?;
        let new_tangent =
            self.workspace
                .tangent(self.problem, &corrected, &previous.tangent, weights)?;
        // A sharp turn means the corrector jumped to another branch.
        if weights.dot(&new_tangent, &previous.tangent) < 0.8 {
            return Err(ContError::Evaluation(
                "the tangent turned too sharply (possible branch jump)".into(),
            ));
        }
        // So does a corrector that travelled farther from the prediction
        // than the step itself: on a branch it moves by about κ ds²/2
        // (κ the curvature), so a move beyond 0.75 ds is a step too long for
        // the curve, or a landing on a neighbouring branch with a tangent
        // much like this one's (measured on KERF: from the unstable leg
        // after LPC2 onto the stable one, 1 mm away, at ds_max).
        let moved: Vec<f64> = corrected
            .y
            .iter()
            .zip(&predicted)
            .map(|(a, b)| a - b)
            .collect();
        if weights.dot(&moved, &moved).sqrt() > 0.75 * ds.abs() {
            return Err(ContError::Evaluation(
                "the corrector moved farther than the step (possible branch jump)".into(),
            ));
        }
        Ok((corrected, new_tangent))
    }

    /// Land exactly on the end of the range rather than beyond it: redo the
    /// step with the secant's length to the bound (at most four times).
    fn land_on_bound(&mut self, corrected: &mut Corrected, tangent: &mut Vec<f64>) {
        let n = self.problem.equations();
        let p_new = corrected.y[n];
        let bound = if p_new > self.params.parameter_max {
            self.params.parameter_max
        } else {
            self.params.parameter_min
        };
        let p_old = self.previous.parameter();
        let mut step = self.step.ds;
        for _ in 0..4 {
            let p_now = corrected.y[n];
            if (p_now - bound).abs() <= 1e-9 * (1.0 + bound.abs()) || p_now == p_old {
                break;
            }
            step *= (bound - p_old) / (p_now - p_old);
            match self.attempt(step) {
                Ok(result) => (*corrected, *tangent) = result,
                Err(_) => break,
            }
        }
        self.step.ds = step;
    }

    /// Compute the next point (and the special points before it) into the
    /// pending events, or end the branch.
    fn advance(&mut self) -> Result<(), ContError> {
        if self.summary.points >= self.params.max_points {
            self.end(StopReason::MaxPoints);
            return Ok(());
        }
        if crate::util::interrupted() {
            self.end(StopReason::Interrupted);
            return Ok(());
        }
        if let Err(reason) = self.step_inside_domain() {
            self.end(StopReason::LeftDomain {
                parameter: self.previous.parameter(),
                reason,
            });
            return Ok(());
        }
        // Predict and correct, shrinking the step on failure.
        let (mut corrected, mut new_tangent) = match self.attempt(self.step.ds) {
            Ok(result) => result,
            Err(error) => {
                if !self.step.failed() {
                    self.end(StopReason::StepTooSmall {
                        parameter: self.previous.parameter(),
                        cause: error.to_string(),
                    });
                }
                return Ok(());
            }
        };
        if let Err(reason) = self.problem.admissible(&corrected.y) {
            self.end(StopReason::LeftDomain {
                parameter: self.previous.parameter(),
                reason,
            });
            return Ok(());
        }
        let n = self.problem.equations();
        let last = !self.in_range(corrected.y[n]);
        if last {
            // A branch that starts on the bound and steps out of the range
            // has nothing inside it to add: it ends where it is.
            let p_old = self.previous.parameter();
            let on_bound = |bound: f64| (p_old - bound).abs() <= 1e-9 * (1.0 + bound.abs());
            if on_bound(self.params.parameter_min) || on_bound(self.params.parameter_max) {
                self.end(StopReason::LeftRange { parameter: p_old });
                return Ok(());
            }
            self.land_on_bound(&mut corrected, &mut new_tangent);
        }
        let analysis = self
            .problem
            .analyse(&corrected.y, &corrected.jacobian, &new_tangent)?;
        if let (Some(before), Some(after)) = (
            self.previous.analysis.unstable_count,
            analysis.unstable_count,
        ) {
            let crossings = before.0.abs_diff(after.0) + before.1.abs_diff(after.1);
            let ds = self.step.ds;
            if crossings > 1 {
                if self.step.failed() {
                    return Ok(());
                }
                // At the shortest step already: take the point as it is.
                self.step.ds = ds;
            }
        }
        let point = BranchPoint {
            y: corrected.y,
            tangent: new_tangent,
            analysis,
            newton_iterations: corrected.iterations,
        };
        self.summary.newton_iterations += corrected.iterations;
        for mut special in self.specials_before(&point) {
            self.summary.special_points += 1;
            let end = self.problem.ends_at(special.kind);
            if end {
                self.problem.refine_end(special.kind, &mut special.point.y);
            }
            let (kind, located) = (special.kind, special.point.clone());
            self.pending.push_back(BranchEvent::Special(special));
            if end {
                // The located point is the branch's last.
                let mut located = located;
                accept_point(self.problem, self.params, &located.y, &mut located.tangent);
                let index = self.summary.points;
                self.summary.points += 1;
                let parameter = located.parameter();
                self.pending.push_back(BranchEvent::Point {
                    index,
                    point: located,
                });
                self.end(StopReason::EndPoint { kind, parameter });
                return Ok(());
            }
        }
        let mut point = point;
        accept_point(self.problem, self.params, &point.y, &mut point.tangent);
        let index = self.summary.points;
        self.summary.points += 1;
        self.pending.push_back(BranchEvent::Point {
            index,
            point: point.clone(),
        });
        if last {
            self.end(StopReason::LeftRange {
                parameter: point.parameter(),
            });
            return Ok(());
        }
        self.step.adapt(point.newton_iterations);
        self.previous = point;
        Ok(())
    }

    /// The special points between the previous point and `point`, located
    /// and confirmed, in branch order. Turning points and user points come
    /// from the tangent and the parameter alone, so they are looked for
    /// everywhere; the other tests (multipliers, eigenvalues, normal-form
    /// coefficients) only between reliable points.
    fn specials_before(&mut self, point: &BranchPoint) -> Vec<SpecialPoint> {
        let previous = self.previous.clone();
        let reliable = previous.analysis.reliable && point.analysis.reliable;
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
            if !((reliable || geometric) && sign(a.value) != sign(b.value) && sign(a.value) != 0) {
                continue;
            }
            let after_index = self.summary.points - 1;
            if let Some(mut special) = self.locate(&previous, point, k, after_index) {
                if self.problem.confirm(special.kind, &special.point.analysis) {
                    special.data = self.problem.special_data(special.kind, &special.point.y);
                    found.push(special);
                }
            }
        }
        found.sort_by(|a, b| {
            let sa = dot(&a.point.y, &previous.tangent);
            let sb = dot(&b.point.y, &previous.tangent);
            sa.total_cmp(&sb)
        });
        found
    }

    /// The branch point at arclength `s` from `a` along its tangent:
    /// predicted, corrected, with its tangent and analysis.
    fn point_at(&mut self, a: &BranchPoint, s: f64) -> Result<BranchPoint, ContError> {
        let params = self.params;
        let predicted: Vec<f64> = a.y.iter().zip(&a.tangent).map(|(y, t)| y + s * t).collect();
        let weights = ArcWeights::new(params, &*self.problem, a.y.len());
        let constraint = weights.row(&a.tangent);
        let corrected =
            self.workspace
                .correct(self.problem, predicted, &constraint, &a.y, s, params)?;
        let tangent = self
            .workspace
            .tangent(self.problem, &corrected, &a.tangent, weights)?;
        let analysis = self
            .problem
            .analyse(&corrected.y, &corrected.jacobian, &tangent)?;
        Ok(BranchPoint {
            y: corrected.y,
            tangent,
            analysis,
            newton_iterations: corrected.iterations,
        })
    }

    /// Locate the zero of test function `k` between `a` and `b` (the
    /// current step apart along the arclength from `a`).
    fn locate(
        &mut self,
        a: &BranchPoint,
        b: &BranchPoint,
        k: usize,
        after_index: usize,
    ) -> Option<SpecialPoint> {
        let n = self.problem.equations();
        let params = self.params;
        let ds = self.step.ds;
        let kind = a.analysis.tests[k].kind;
        let mut bracket = Illinois::new(
            0.0,
            a.analysis.tests[k].value,
            ds,
            b.analysis.tests[k].value,
        );
        let mut lo = a.clone();
        let mut hi = b.clone();
        // A branch's end point may be where its system degenerates (a fold
        // curve's Bautin point, where the orbit vanishes): Newton, the
        // tangent or the analysis fail in a neighbourhood of it. The
        // search then backs off from a failed trial towards the bracket's
        // end nearer the zero, halving the distance, and goes on from
        // what converged: the end is the bracket's end nearest the zero
        // that still solves.
        let tries_end = self.problem.ends_at(kind);
        let mut failures = 0;
        for _ in 0..80 {
            let slope = lo.tangent[n].abs().max(hi.tangent[n].abs());
            if bracket.width() * slope <= params.locate_tolerance
                || bracket.width() <= 1e-14 * (1.0 + ds)
            {
                break;
            }
            let mut s = bracket.next();
            let mut attempt = self.point_at(a, s);
            if tries_end {
                let s_near = if lo.analysis.tests[k].value.abs() <= hi.analysis.tests[k].value.abs()
                {
                    bracket.s_lo
                } else {
                    bracket.s_hi
                };
                while attempt.is_err() && failures < MAX_END_BACK_OFFS {
                    failures += 1;
                    s = 0.5 * (s + s_near);
                    attempt = self.point_at(a, s);
                }
                // Backed off all the way: the converged end is as close as
                // the system solves.
                if attempt.is_err() || (s - s_near).abs() <= 1e-14 * (1.0 + ds) {
                    break;
                }
            }
            let point = match attempt {
                Ok(point) => point,
                Err(error) => {
                    self.summary.unlocated.push(Unlocated {
                        kind,
                        between: (lo.parameter(), hi.parameter()),
                        cause: error.to_string(),
                    });
                    return None;
                }
            };
            let v = point.analysis.tests[k].value;
            if v == 0.0 {
                lo = point.clone();
                hi = point;
                break;
            }
            match bracket.update(s, v) {
                BracketEnd::Low => lo = point,
                BracketEnd::High => hi = point,
            }
        }
        let bracket = (lo.parameter(), hi.parameter());
        // Report the end of the bracket with the smaller |test| (for
        // sign-only tests the two are equally good; take the later one).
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
            data: SpecialData::None,
        })
    }
}

/// How far above Newton's tolerance a residual stalled at its evaluation's
/// noise is still accepted (see [`at_noise_floor`]): a factor of ten keeps
/// the point within an order of magnitude of the asked accuracy, while a
/// residual that stalls higher is reported as not converged.
const STALL_MARGIN: f64 = 10.0;

/// Whether Newton's residuals (`residuals`, one per iteration, the last the
/// current) have stopped converging at a floor near `tolerance`: at least
/// four iterations, the last residual within [`STALL_MARGIN`] of the
/// tolerance and not below half the one two iterations before (converging
/// Newton halves it every iteration; noise does not).
fn at_noise_floor(residuals: &[f64], tolerance: f64) -> bool {
    let k = residuals.len();
    k >= 4 && {
        let last = residuals[k - 1];
        last <= STALL_MARGIN * tolerance && last > 0.5 * residuals[k - 3]
    }
}

impl<P: ContinuationProblem + ?Sized> Iterator for BranchTracer<'_, P> {
    type Item = Result<BranchEvent, ContError>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            if let Some(event) = self.pending.pop_front() {
                return Some(Ok(event));
            }
            if self.ended {
                return None;
            }
            if let Err(error) = self.advance() {
                self.ended = true;
                return Some(Err(error));
            }
        }
    }
}

/// Trace a branch with [`BranchTracer`], handing each event to `observer`
/// (which may stop the run). The start is `guess`, corrected under
/// `start_constraint·(y − guess) = 0`; the branch runs in the direction
/// whose tangent has a positive product with `orientation`.
pub fn trace_branch<P: ContinuationProblem + ?Sized>(
    problem: &mut P,
    guess: &[f64],
    start_constraint: &[f64],
    orientation: &[f64],
    params: &ContinuationParams,
    observer: &mut dyn ContinuationObserver,
) -> Result<BranchSummary, ContError> {
    let mut tracer = BranchTracer::start(problem, guess, start_constraint, orientation, params)?;
    while let Some(event) = tracer.next() {
        match event? {
            BranchEvent::Special(special) => observer.on_special(&special),
            BranchEvent::Point { index, point } => {
                if !observer.on_point(index, &point) {
                    tracer.end(StopReason::Stopped);
                    break;
                }
            }
        }
    }
    Ok(tracer.summary().clone())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `u − p1 = 0`, `p1 + p2 − 1 = 0` with an evaluation noise of
    /// `noise` whose sign alternates between evaluations: Newton lands on
    /// the root in one step and then jumps by `2·noise` for ever, as at a
    /// shooting residual's integration floor.
    struct NoisyLine {
        noise: f64,
        evaluations: usize,
        parameter_unknowns: usize,
    }

    impl ContinuationProblem for NoisyLine {
        fn equations(&self) -> usize {
            2
        }

        fn evaluate(
            &mut self,
            y: &[f64],
            residual: &mut [f64],
            jacobian: &mut Mat<f64>,
        ) -> Result<(), ContError> {
            self.evaluations += 1;
            let sign = if self.evaluations.is_multiple_of(2) {
                1.0
            } else {
                -1.0
            };
            residual[0] = y[0] - y[1] + sign * self.noise;
            residual[1] = y[1] + y[2] - 1.0 - sign * self.noise;
            jacobian.fill(0.0);
            jacobian[(0, 0)] = 1.0;
            jacobian[(0, 1)] = -1.0;
            jacobian[(1, 1)] = 1.0;
            jacobian[(1, 2)] = 1.0;
            Ok(())
        }

        fn analyse(
            &mut self,
            _y: &[f64],
            _jacobian: &Mat<f64>,
            _tangent: &[f64],
        ) -> Result<PointAnalysis, ContError> {
            unreachable!("only Newton's correction is tested")
        }

        fn parameter_unknowns(&self) -> usize {
            self.parameter_unknowns
        }
    }

    /// Correct from (0.3, 0.2, 0.5) with p2 held at 0.5 (root u = p1 = 0.5).
    fn correct(noise: f64, parameter_unknowns: usize) -> Result<Corrected, ContError> {
        let mut problem = NoisyLine {
            noise,
            evaluations: 0,
            parameter_unknowns,
        };
        let start = vec![0.3, 0.2, 0.5];
        Workspace::new(2).correct(
            &mut problem,
            start.clone(),
            &[0.0, 0.0, 1.0],
            &start,
            0.0,
            &ContinuationParams::default(),
        )
    }

    #[test]
    fn newton_accepts_a_residual_stalled_at_its_noise_floor_near_the_tolerance() {
        // Noise 4e-9 against the tolerance 1e-9: every step is 8e-9, so
        // the step test never passes; the residual stays at 4e-9 (within
        // STALL_MARGIN) without halving, and the point is accepted at the
        // fourth evaluation, within the noise of the root.
        let point = correct(4e-9, 2).expect("accepted at the noise floor");
        assert_eq!(point.iterations, 3);
        for (value, truth) in point.y.iter().zip([0.5, 0.5, 0.5]) {
            assert!((value - truth).abs() < 2e-8, "{value} against {truth}");
        }
        // A floor 100 times the tolerance is reported as not converged.
        assert!(matches!(
            correct(1e-7, 2),
            Err(ContError::NewtonFailed { .. })
        ));
        // One-parameter branches iterate on (their residual has no floor
        // from a second parameter's weak determination: they must meet the
        // step test).
        assert!(matches!(
            correct(4e-9, 1),
            Err(ContError::NewtonFailed { .. })
        ));
        // Without noise Newton converges by its step test.
        assert!(correct(0.0, 2).unwrap().iterations <= 2);
    }

    #[test]
    fn the_noise_floor_needs_a_residual_that_stopped_halving() {
        let tolerance = 1e-9;
        // Converging: halves each iteration.
        assert!(!at_noise_floor(&[1e-3, 1e-6, 4e-9, 1e-9], tolerance));
        // Stalled within the margin.
        assert!(at_noise_floor(&[1e-3, 3e-9, 2e-9, 1.6e-9], tolerance));
        // Stalled above the margin.
        assert!(!at_noise_floor(&[1e-3, 3e-8, 2e-8, 1.6e-8], tolerance));
        // Too few iterations to tell.
        assert!(!at_noise_floor(&[3e-9, 2e-9, 1.6e-9], tolerance));
    }
}
