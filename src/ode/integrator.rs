//! The integration driver: one loop that takes Runge–Kutta steps, controls the
//! step size, hands each accepted step to an observer, and stops with a clear
//! error when the step size underflows, the state becomes non-finite, or the
//! step budget runs out.
//!
//! Error norm: `‖e‖ = sqrt(mean_i (e_i / (atol + rtol·max(|x_i|, |x_new_i|)))²)`;
//! a step is accepted when `‖e‖ ≤ 1`. Step-size control is the PI controller of
//! Hairer, Nørsett & Wanner (vol. I, §II.4, eq. 4.13 with Gustafsson's
//! stabilisation): `h_new = h · s · ‖e‖^(−α) · ‖e_prev‖^β`, `α = 1/q − 0.75β`.

use super::breakpoints::Landing;
use super::rosenbrock::{self, RosenbrockWork};
use super::tableau::*;
use super::OdeFunction;
use serde::Serialize;
use std::fmt;
use std::str::FromStr;
use thiserror::Error;

/// Which method to use: an explicit Runge–Kutta pair or the stiff
/// Rosenbrock method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Dormand–Prince 5(4), 4th-order dense output: moderate tolerances.
    Dopri5,
    /// Dormand–Prince 8(5,3), 7th-order dense output: tight tolerances
    /// (rtol ≤ 1e-7), the default for shooting.
    Dop853,
    /// RODAS, the L-stable Rosenbrock method of order 4(3) with the
    /// model's Jacobian (Hairer & Wanner II, §IV.7): stiff problems, whose
    /// explicit steps are bounded by stability rather than accuracy.
    /// Dense output by cubic Hermite interpolation.
    Rodas4,
    /// DOP853 until its steps are bounded by stability
    /// ([`STIFF_RUN_TO_SWITCH`] such steps with fewer than
    /// [`CALM_RUN_TO_RESET`] others between them), then RODAS for the rest
    /// of the integration (recorded in [`IntegrationStats::switched_to_stiff_at`]).
    /// Variational equations stay with DOP853.
    Auto,
}

/// Stability-bounded DOP853 steps, with fewer than [`CALM_RUN_TO_RESET`]
/// other steps between them, after which [`Method::Auto`] switches to
/// RODAS. Hairer's DOP853 warns after 15; 50 keeps a short stiff transient
/// (a wheel landing on its flange) on the explicit method.
pub const STIFF_RUN_TO_SWITCH: usize = 50;

/// Consecutive steps not bounded by stability that end a run of stiff ones
/// (Hairer's DOP853: 6).
pub const CALM_RUN_TO_RESET: usize = 6;

impl Method {
    /// Order of the propagated solution.
    pub fn order(self) -> u32 {
        match self {
            Method::Dopri5 => 5,
            Method::Dop853 | Method::Auto => 8,
            Method::Rodas4 => 4,
        }
    }

    /// True for the implicit (stiff) method, which needs the Jacobian.
    pub fn is_implicit(self) -> bool {
        self == Method::Rodas4
    }

    /// Name as used on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Method::Dopri5 => "dopri5",
            Method::Dop853 => "dop853",
            Method::Rodas4 => "rodas4",
            Method::Auto => "auto",
        }
    }

    /// Number of stages computed per step, including the last-stage
    /// evaluation `f(t+h, x_new)` reused as the next step's first stage
    /// (RODAS: `f(t, x)`, the six stage increments `U_i`, `f(t+h, x_new)`).
    fn stages(self) -> usize {
        match self {
            Method::Dopri5 => 7,
            Method::Dop853 | Method::Auto => 13,
            Method::Rodas4 => rosenbrock::STAGES + 2,
        }
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "dopri5" => Ok(Method::Dopri5),
            "dop853" => Ok(Method::Dop853),
            "rodas4" => Ok(Method::Rodas4),
            "auto" => Ok(Method::Auto),
            _ => Err(format!(
                "unknown method '{s}' (use auto, dopri5, dop853, or rodas4 for stiff problems)"
            )),
        }
    }
}

/// How step sizes are chosen.
#[derive(Clone, Debug, PartialEq)]
pub enum StepControl {
    /// Error-controlled steps (the normal mode).
    Adaptive,
    /// Constant step `h` (the last step shortened to land on `t_end`); for
    /// convergence-order studies.
    Fixed(f64),
    /// Exactly these step sizes, in order, ending at `t_end`; used to replay a
    /// nominal trajectory's step sequence on perturbed initial states
    /// (internal numerical differentiation).
    Sequence(Vec<f64>),
}

/// Settings of one integration. Every default is documented on its field.
#[derive(Clone, Debug, PartialEq)]
pub struct IntegratorParams {
    /// Runge–Kutta pair. Default: DOP853.
    pub method: Method,
    /// Relative tolerance. Default: 1e-8.
    pub rtol: f64,
    /// Absolute tolerance (in the units of each state). Default: 1e-10.
    pub atol: f64,
    /// First step size; `None` lets the Hairer–Wanner starting-step algorithm
    /// choose. Default: `None`.
    pub initial_step: Option<f64>,
    /// Largest step size magnitude. Default: unbounded.
    pub max_step: f64,
    /// Most accepted steps before giving up. Default: 1 000 000.
    pub max_steps: usize,
    /// Step-size selection. Default: adaptive.
    pub step_control: StepControl,
    /// Error control over the first `k` components only (`None`: all).
    /// Variational equations use it: with steps chosen by the state alone,
    /// the sensitivities are the exact derivatives of the discrete flow
    /// (Bock's internal numerical differentiation), which is what Newton's
    /// method needs. Default: `None`.
    pub controlled_components: Option<usize>,
    /// Relative and absolute tolerance of the components after
    /// `controlled_components` (`None`: they are not controlled). Default:
    /// `None`.
    pub sensitivity_tolerance: Option<f64>,
}

impl Default for IntegratorParams {
    fn default() -> Self {
        Self {
            method: Method::Dop853,
            rtol: 1e-8,
            atol: 1e-10,
            initial_step: None,
            max_step: f64::INFINITY,
            max_steps: 1_000_000,
            step_control: StepControl::Adaptive,
            controlled_components: None,
            sensitivity_tolerance: None,
        }
    }
}

impl IntegratorParams {
    /// Check the settings; the message says what to change.
    pub fn validate(&self) -> Result<(), OdeError> {
        let bad = |message: String| Err(OdeError::InvalidParams(message));
        if !(self.rtol > 0.0 && self.rtol < 1.0) {
            return bad(format!(
                "rtol = {} must lie in (0, 1), e.g. 1e-8",
                self.rtol
            ));
        }
        if self.rtol < 10.0 * f64::EPSILON {
            return bad(format!(
                "rtol = {:e} is below what double precision can deliver; use rtol >= 1e-14",
                self.rtol
            ));
        }
        if !(self.atol > 0.0 && self.atol.is_finite()) {
            return bad(format!("atol = {} must be positive, e.g. 1e-10", self.atol));
        }
        if let Some(t) = self.sensitivity_tolerance {
            if !(t > 0.0 && t < 1.0) {
                return bad(format!(
                    "the sensitivity tolerance {t} must lie in (0, 1), e.g. 1e-4"
                ));
            }
        }
        if self.max_step.is_nan() || self.max_step <= 0.0 {
            return bad(format!("max_step = {} must be positive", self.max_step));
        }
        if let Some(h) = self.initial_step {
            if !(h > 0.0 && h.is_finite()) {
                return bad(format!("initial_step = {h} must be positive and finite"));
            }
        }
        match &self.step_control {
            StepControl::Fixed(h) if !(*h > 0.0 && h.is_finite()) => {
                bad(format!("fixed step = {h} must be positive and finite"))
            }
            StepControl::Sequence(steps) if steps.iter().any(|h| !h.is_finite() || *h == 0.0) => {
                bad("a step sequence holds a zero or non-finite step".into())
            }
            _ => Ok(()),
        }
    }
}

/// A step just attempted, as [`Integrator::onto_kink`] needs it.
#[derive(Clone, Copy)]
struct Tried {
    /// The signed step [s].
    h: f64,
    /// Adaptive steps, finite result: landing applies.
    adaptive: bool,
    rejected: bool,
    /// Index of the rates at the step's end.
    fsal: usize,
    /// The smallest step the time resolves [s].
    minimum: f64,
}

/// What an integration cost.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct IntegrationStats {
    /// Accepted steps.
    pub steps: usize,
    /// Rejected step attempts.
    pub rejected_steps: usize,
    /// Right-hand-side evaluations.
    pub rhs_evaluations: usize,
    /// Accepted steps whose size sat near the explicit method's stability
    /// boundary (after Hairer's test: h·ρ at least three quarters of the
    /// real stability boundary, 3.3 for Dopri5 and 6.0 for DOP853, with ρ
    /// the local Lipschitz estimate from the two evaluations at t + h):
    /// steps bounded by stiffness, not by the tolerance.
    #[serde(default)]
    pub stiff_steps: usize,
    /// Jacobian evaluations (the stiff method: one per accepted step).
    #[serde(default)]
    pub jacobian_evaluations: usize,
    /// Where [`Method::Auto`] went over to the stiff method [s] (`None`:
    /// it did not).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub switched_to_stiff_at: Option<f64>,
    /// Rejected steps retried as a step onto a kink of the right-hand side
    /// ([`crate::system::Breakpoints`]); counted in `rejected_steps` too.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub breakpoint_landings: usize,
}

fn is_zero(count: &usize) -> bool {
    *count == 0
}

impl IntegrationStats {
    /// Add another run's counts to these.
    pub fn add(&mut self, other: &IntegrationStats) {
        self.steps += other.steps;
        self.rejected_steps += other.rejected_steps;
        self.rhs_evaluations += other.rhs_evaluations;
        self.stiff_steps += other.stiff_steps;
        self.jacobian_evaluations += other.jacobian_evaluations;
        self.breakpoint_landings += other.breakpoint_landings;
        self.switched_to_stiff_at = self.switched_to_stiff_at.or(other.switched_to_stiff_at);
    }

    /// True when most steps (and at least 100) were bounded by stability:
    /// the problem is stiff for the explicit methods.
    pub fn looks_stiff(&self) -> bool {
        self.stiff_steps >= 100 && 2 * self.stiff_steps > self.steps
    }
}

/// What to do about a stiff problem, for messages.
pub const STIFF_ADVICE: &str = "integrate with the stiff method, --method rodas4 (a Rosenbrock method with the model's Jacobian), or make the model less stiff (a stiff spring on a small mass sets ρ)";

/// Why an integration failed. Each variant carries the time and the state, so a
/// caller can name the states in its message.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum OdeError {
    /// The step size fell below what the time's precision resolves.
    #[error("step size underflow at t = {time}: step {step:e} is too small to make progress")]
    StepSizeTooSmall {
        /// Time reached [s].
        time: f64,
        /// The rejected step [s].
        step: f64,
        /// The state at that time.
        state: Vec<f64>,
    },
    /// The state became NaN or infinite.
    #[error("the state became non-finite (NaN or infinite) after t = {time}")]
    NonFinite {
        /// Time of the last good state [s].
        time: f64,
        /// The last good state.
        state: Vec<f64>,
        /// The components whose new value or rate was not finite in the
        /// last step tried: the equations that produced it.
        culprits: Vec<usize>,
        /// What the model says produced it
        /// ([`crate::system::System::explain_non_finite`]).
        cause: Option<String>,
    },
    /// The allowed number of steps was used up.
    #[error("step budget exhausted: {steps} steps taken, stopped at t = {time}")]
    StepBudgetExhausted {
        /// Time reached [s].
        time: f64,
        /// Steps taken.
        steps: usize,
        /// The state at that time.
        state: Vec<f64>,
        /// Of those, the steps bounded by stability.
        stiff_steps: usize,
        /// The last stiffness estimate ρ [1/s]: the size of the fastest
        /// decaying rate the explicit method had to keep stable.
        stiffness: f64,
    },
    /// An inconsistent setting, with what is wrong.
    #[error("invalid integrator settings: {0}")]
    InvalidParams(String),
}

impl OdeError {
    /// The message with the state written out against `names`.
    pub fn describe(&self, names: &[String]) -> String {
        let state = match self {
            OdeError::StepSizeTooSmall { state, .. }
            | OdeError::NonFinite { state, .. }
            | OdeError::StepBudgetExhausted { state, .. } => state,
            OdeError::InvalidParams(_) => return self.to_string(),
        };
        let listed: Vec<String> = names
            .iter()
            .zip(state)
            .map(|(name, value)| format!("{name} = {value:e}"))
            .collect();
        let culprits = match self {
            // Every equation at once says nothing the model's cause does not.
            OdeError::NonFinite {
                culprits,
                cause: Some(_),
                ..
            } if culprits.len() == names.len() => String::new(),
            OdeError::NonFinite { culprits, .. } if !culprits.is_empty() => {
                let named: Vec<&str> = culprits
                    .iter()
                    .filter_map(|&i| names.get(i).map(String::as_str))
                    .collect();
                format!(" in the equation(s) for {}", named.join(", "))
            }
            _ => String::new(),
        };
        let cause = match self {
            OdeError::NonFinite {
                cause: Some(cause), ..
            } => format!(": {cause}"),
            _ => String::new(),
        };
        let stiff = match self {
            OdeError::StepBudgetExhausted {
                steps,
                stiff_steps,
                stiffness,
                ..
            } if *stiff_steps >= 100 && 2 * stiff_steps > *steps => format!(
                "; the problem looks stiff: {:.0} % of the steps were bounded by the explicit \
                 method's stability (rates to about {stiffness:.3e} 1/s), not by the tolerance: \
                 {STIFF_ADVICE}",
                100.0 * *stiff_steps as f64 / *steps as f64
            ),
            _ => String::new(),
        };
        format!(
            "{self}{culprits}{cause}{stiff}; last state: {}",
            listed.join(", ")
        )
    }
}

/// The components where `x` or its rate `f` is not finite.
fn non_finite(x: &[f64], f: &[f64]) -> Vec<usize> {
    (0..x.len())
        .filter(|&i| !x[i].is_finite() || !f.get(i).is_none_or(|v| v.is_finite()))
        .collect()
}

/// An observer's answer after each accepted step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Control {
    /// Go on integrating.
    Continue,
    /// Stop after this step.
    Stop,
}

/// The dense-output polynomial of one step.
#[derive(Clone, Debug, Default)]
struct DenseStep {
    /// `Some` when the coefficients of the method's own continuous extension
    /// were computed for this step.
    coefficients: Vec<Vec<f64>>,
    valid: bool,
}

/// One accepted step, as observers see it.
pub struct Step<'a> {
    /// Time at the start of the step [s].
    pub t_old: f64,
    /// Time at the end of the step [s].
    pub t_new: f64,
    /// State at the start of the step.
    pub x_old: &'a [f64],
    /// State at the end of the step.
    pub x_new: &'a [f64],
    /// `f(t_old, x_old)` and `f(t_new, x_new)`.
    pub f_old: &'a [f64],
    /// `f(t_new, x_new)`.
    pub f_new: &'a [f64],
    method: Method,
    dense: &'a DenseStep,
}

impl Step<'_> {
    /// The state at `t` in `[t_old, t_new]` from the method's continuous
    /// extension (order 4 for Dopri5, 7 for DOP853) when the observer asked for
    /// dense output, otherwise from cubic Hermite interpolation.
    pub fn interpolate(&self, t: f64, out: &mut [f64]) {
        let h = self.t_new - self.t_old;
        let theta = if h == 0.0 { 1.0 } else { (t - self.t_old) / h };
        let q = &self.dense.coefficients;
        if !self.dense.valid || self.method.is_implicit() {
            // Cubic Hermite from the end values and slopes.
            let (t2, t3) = (theta * theta, theta * theta * theta);
            let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
            let h10 = t3 - 2.0 * t2 + theta;
            let h01 = -2.0 * t3 + 3.0 * t2;
            let h11 = t3 - t2;
            for i in 0..out.len() {
                out[i] = h00 * self.x_old[i]
                    + h10 * h * self.f_old[i]
                    + h01 * self.x_new[i]
                    + h11 * h * self.f_new[i];
            }
            return;
        }
        match self.method {
            Method::Dopri5 => {
                for i in 0..out.len() {
                    let poly =
                        theta * (q[0][i] + theta * (q[1][i] + theta * (q[2][i] + theta * q[3][i])));
                    out[i] = self.x_old[i] + h * poly;
                }
            }
            Method::Dop853 | Method::Auto | Method::Rodas4 => {
                let s = 1.0 - theta;
                for i in 0..out.len() {
                    let mut y = q[6][i] * theta;
                    y = (q[5][i] + y) * s;
                    y = (q[4][i] + y) * theta;
                    y = (q[3][i] + y) * s;
                    y = (q[2][i] + y) * theta;
                    y = (q[1][i] + y) * s;
                    y = (q[0][i] + y) * theta;
                    out[i] = self.x_old[i] + y;
                }
            }
        }
    }
}

/// Receives every accepted step.
pub trait StepObserver {
    /// Return true to have the method's high-order dense output computed for
    /// every step (costs 3 extra evaluations per step for DOP853).
    fn wants_dense_output(&self) -> bool {
        false
    }
    /// Called after each accepted step; `Control::Stop` ends the integration.
    fn on_step(&mut self, step: &Step<'_>) -> Control;
}

/// An observer that watches nothing.
pub struct NoObserver;

impl StepObserver for NoObserver {
    fn on_step(&mut self, _step: &Step<'_>) -> Control {
        Control::Continue
    }
}

impl<F: FnMut(&Step<'_>) -> Control> StepObserver for F {
    fn on_step(&mut self, step: &Step<'_>) -> Control {
        self(step)
    }
}

/// Where an integration ended.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// Final time (`t_end`, or where an observer stopped).
    pub t: f64,
    /// Final state.
    pub x: Vec<f64>,
    /// True when an observer stopped the run before `t_end`.
    pub stopped_early: bool,
    /// Steps, rejections and function evaluations.
    pub stats: IntegrationStats,
}

/// The PI step-size controller (Hairer, Nørsett & Wanner II, §IV.2 and
/// Gustafsson's stabilisation): the next step from this step's error
/// estimate and the previous one.
struct ErrorControl {
    alpha: f64,
    beta: f64,
    previous_error: f64,
    rejected_last: bool,
}

impl ErrorControl {
    /// Safety factor on the predicted step.
    const SAFETY: f64 = 0.9;
    /// Smallest factor on the step (after a rejection: at most 1/0.2 shrink).
    const MIN_FACTOR: f64 = 0.2;
    /// Largest factor on the step after an accepted one.
    const MAX_FACTOR: f64 = 6.0;

    fn new(order: f64) -> Self {
        let beta = 0.04;
        Self {
            alpha: 1.0 / order - 0.75 * beta,
            beta,
            previous_error: 1e-4,
            rejected_last: false,
        }
    }

    /// The divisor of the step after a rejected one (10 after a non-finite
    /// state).
    fn rejected(&mut self, error: f64, finite: bool) -> f64 {
        self.rejected_last = true;
        if finite {
            (error.powf(self.alpha) / Self::SAFETY).min(1.0 / Self::MIN_FACTOR)
        } else {
            10.0
        }
    }

    /// The next step after the accepted step `h` with error `error`.
    fn accepted(&mut self, h: f64, error: f64) -> f64 {
        let error = error.max(1e-16);
        let factor = (error.powf(self.alpha) / self.previous_error.powf(self.beta) / Self::SAFETY)
            .clamp(1.0 / Self::MAX_FACTOR, 1.0 / Self::MIN_FACTOR);
        let mut h_new = h / factor;
        if self.rejected_last {
            h_new = h_new.min(h);
        }
        self.previous_error = error.max(1e-4);
        self.rejected_last = false;
        h_new
    }
}

/// An integrator with its work buffers, sized once for a dimension and reused.
pub struct Integrator {
    params: IntegratorParams,
    n: usize,
    /// Stage derivatives `k_s` (16 for DOP853 with dense output, 7 for Dopri5).
    k: Vec<Vec<f64>>,
    x: Vec<f64>,
    x_new: Vec<f64>,
    x_stage: Vec<f64>,
    dense: DenseStep,
    stats: IntegrationStats,
    /// The equations whose rates went non-finite in the last rejected step.
    culprits: Vec<usize>,
    /// The model's explanation of that step's non-finite rate.
    cause: Option<String>,
    /// The state of the last internal stage (at t + h), for the stiffness
    /// estimate, and that estimate ρ [1/s] at the last accepted step.
    x_last_stage: Vec<f64>,
    stiffness: f64,
    /// The stiff method's Jacobian and step matrix (RODAS, and
    /// [`Method::Auto`] once it switched).
    rosenbrock: Option<RosenbrockWork>,
    /// The method taking the steps ([`Method::Auto`] resolved).
    method: Method,
    /// Stability-bounded steps in the current run, and the calm steps since
    /// the last of them ([`Method::Auto`]).
    stiff_run: usize,
    calm_run: usize,
}

impl Integrator {
    /// An integrator for dimension `n`.
    pub fn new(params: IntegratorParams, n: usize) -> Result<Self, OdeError> {
        params.validate()?;
        let (stage_count, dense_count) = match params.method {
            Method::Dopri5 => (7, 4),
            Method::Dop853 | Method::Auto => (16, 7),
            Method::Rodas4 => (Method::Rodas4.stages(), 0),
        };
        let method = match params.method {
            Method::Auto => Method::Dop853,
            other => other,
        };
        let rosenbrock = params.method.is_implicit().then(|| RosenbrockWork::new(n));
        Ok(Self {
            params,
            n,
            k: vec![vec![0.0; n]; stage_count],
            x: vec![0.0; n],
            x_new: vec![0.0; n],
            x_stage: vec![0.0; n],
            dense: DenseStep {
                coefficients: vec![vec![0.0; n]; dense_count],
                valid: false,
            },
            stats: IntegrationStats::default(),
            culprits: Vec::new(),
            cause: None,
            x_last_stage: vec![0.0; n],
            stiffness: 0.0,
            rosenbrock,
            method,
            stiff_run: 0,
            calm_run: 0,
        })
    }

    /// The settings in use.
    pub fn params(&self) -> &IntegratorParams {
        &self.params
    }

    /// Integrate `f` from `(t0, x0)` to `t_end` (which may be below `t0`),
    /// calling `observer` after every accepted step.
    pub fn integrate<F: OdeFunction + ?Sized>(
        &mut self,
        f: &F,
        t0: f64,
        x0: &[f64],
        t_end: f64,
        observer: &mut dyn StepObserver,
    ) -> Result<Outcome, OdeError> {
        assert_eq!(x0.len(), self.n, "state length must match the integrator");
        assert_eq!(
            f.dimension(),
            self.n,
            "system dimension must match the integrator"
        );
        self.start(f, t0, x0)?;
        let mut t = t0;
        let direction = if t_end >= t0 { 1.0 } else { -1.0 };
        let mut fsal = self.method.stages() - 1;
        let wants_dense = observer.wants_dense_output();
        if t == t_end {
            return Ok(self.outcome(t, false));
        }

        let step_control = self.params.step_control.clone();
        let mut h = self.first_step(f, &step_control, t0, t_end, direction);
        let mut controller = ErrorControl::new(self.method.order() as f64);
        let mut last_failure_non_finite = false;
        let mut sequence_index = 0;
        // A step being landed on a kink of the right-hand side.
        let mut landing: Option<Landing> = None;

        loop {
            // Choose this step's size and whether it lands on t_end.
            let remaining = (t_end - t).abs();
            let mut last = false;
            match &step_control {
                StepControl::Sequence(steps) => {
                    h = steps.get(sequence_index).map_or(remaining, |s| s.abs());
                    last = sequence_index + 1 >= steps.len();
                }
                _ => {
                    // Land on t_end rather than leave a sliver of a last step
                    // (Hairer's rule: stretch by up to 1 % of h).
                    if 1.01 * h >= remaining {
                        h = remaining;
                        last = true;
                    }
                }
            }
            let signed_h = direction * h;
            let t_new = if last { t_end } else { t + signed_h };
            let minimum = 16.0 * f64::EPSILON * t.abs().max(f64::MIN_POSITIVE);
            if h <= minimum {
                let state = self.x.clone();
                return Err(if last_failure_non_finite {
                    OdeError::NonFinite {
                        time: t,
                        state,
                        culprits: std::mem::take(&mut self.culprits),
                        cause: self.cause.take(),
                    }
                } else {
                    OdeError::StepSizeTooSmall {
                        time: t,
                        step: h,
                        state,
                    }
                });
            }

            let error = self.attempt(f, t, signed_h);
            let adaptive = step_control == StepControl::Adaptive;
            let finite = all_finite(&self.x_new) && all_finite(&self.k[fsal]);
            if !finite && !adaptive {
                let culprits = self.find_culprits(f, t, signed_h);
                return Err(OdeError::NonFinite {
                    time: t,
                    state: self.x.clone(),
                    culprits,
                    cause: self.cause.take(),
                });
            }
            let rejected = adaptive && (!finite || error.is_nan() || error > 1.0);
            let tried = Tried {
                h: signed_h,
                adaptive: adaptive && finite,
                rejected,
                fsal,
                minimum,
            };
            if let Some(step) = self.onto_kink(f, &mut landing, tried) {
                h = step;
                continue;
            }
            if rejected {
                self.stats.rejected_steps += 1;
                landing = None;
                // Reject: shrink and retry.
                last_failure_non_finite = !finite;
                if !finite {
                    self.culprits = self.find_culprits(f, t, signed_h);
                }
                h /= controller.rejected(error, finite);
                continue;
            }
            last_failure_non_finite = false;
            let control = self.accept(f, observer, t, t_new, signed_h, wants_dense);
            t = t_new;
            if control == Control::Stop {
                return Ok(self.outcome(t, !last));
            }
            if last {
                return Ok(self.outcome(t, false));
            }
            if self.stats.steps >= self.params.max_steps {
                return Err(OdeError::StepBudgetExhausted {
                    time: t,
                    steps: self.stats.steps,
                    state: self.x.clone(),
                    stiff_steps: self.stats.stiff_steps,
                    stiffness: self.stiffness,
                });
            }
            if self.switch_to_stiff(t) {
                fsal = self.method.stages() - 1;
                controller = ErrorControl::new(self.method.order() as f64);
            }
            match &step_control {
                StepControl::Adaptive => {
                    h = controller.accepted(h, error).min(self.params.max_step);
                    // After a landing, the step the controller had asked
                    // for: the kink, not the step size, failed it.
                    if let Some(landed) = landing.take() {
                        h = h.max(landed.asked).min(self.params.max_step);
                    }
                }
                StepControl::Fixed(fixed) => h = *fixed,
                StepControl::Sequence(_) => sequence_index += 1,
            }
        }
    }

    /// A new integration from `(t0, x0)`: counts and the stiffness
    /// switch reset, the rates at the start (which must be finite).
    fn start<F: OdeFunction + ?Sized>(
        &mut self,
        f: &F,
        t0: f64,
        x0: &[f64],
    ) -> Result<(), OdeError> {
        self.stats = IntegrationStats::default();
        if let Some(work) = &mut self.rosenbrock {
            work.step_accepted();
        }
        if self.params.method == Method::Auto {
            self.method = Method::Dop853;
        }
        (self.stiff_run, self.calm_run) = (0, 0);
        self.x.copy_from_slice(x0);
        f.eval(t0, &self.x, &mut self.k[0]);
        self.stats.rhs_evaluations += 1;
        if !all_finite(&self.x) || !all_finite(&self.k[0]) {
            return Err(OdeError::NonFinite {
                time: t0,
                state: self.x.clone(),
                culprits: non_finite(&self.x, &self.k[0]),
                cause: f.explain_non_finite(t0, &self.x),
            });
        }
        Ok(())
    }

    /// The first step's size: given, estimated (Hairer's starting step),
    /// fixed, or the sequence's first; within the largest step and the span.
    fn first_step<F: OdeFunction + ?Sized>(
        &mut self,
        f: &F,
        step_control: &StepControl,
        t0: f64,
        t_end: f64,
        direction: f64,
    ) -> f64 {
        match step_control {
            StepControl::Adaptive => self
                .params
                .initial_step
                .unwrap_or_else(|| self.initial_step(f, t0, t_end, direction)),
            StepControl::Fixed(h) => *h,
            StepControl::Sequence(steps) => steps.first().map_or(t_end - t0, |h| h.abs()),
        }
        .min(self.params.max_step)
        .min((t_end - t0).abs())
    }

    /// Accept the attempted step from `t` to `t_new`: count it, build its
    /// dense output if the observer wants it, report it, and move on.
    fn accept<F: OdeFunction + ?Sized>(
        &mut self,
        f: &F,
        observer: &mut dyn StepObserver,
        t: f64,
        t_new: f64,
        signed_h: f64,
        wants_dense: bool,
    ) -> Control {
        let method = self.method;
        let fsal = method.stages() - 1;
        self.stats.steps += 1;
        // Hairer's stiffness test (Solving ODEs I, §IV.2 and dopri5/dop853):
        // ρ = |f(x_new) − f(x_stage)| / |x_new − x_stage| at the same time.
        // Over the controlled components only: the state, not the
        // variational columns that follow it in a monodromy integration.
        // The implicit method is not bounded by stability: no test.
        let controlled = self.controlled();
        let (mut rate, mut distance) = (0.0, 0.0);
        if !method.is_implicit() {
            for i in 0..controlled {
                rate += (self.k[fsal][i] - self.k[fsal - 1][i]).powi(2);
                distance += (self.x_new[i] - self.x_last_stage[i]).powi(2);
            }
        }
        if let Some(work) = &mut self.rosenbrock {
            work.step_accepted();
        }
        if distance > 0.0 {
            self.stiffness = (rate / distance).sqrt();
            // Three quarters of the real stability boundary (3.3, 6.0): the
            // step controller holds a stiff problem's steps just inside it
            // (measured on x' = −1000 (x − cos t): h·ρ ≈ 5.8 with DOP853).
            let bound = match method {
                Method::Dopri5 => 0.75 * 3.3,
                Method::Dop853 | Method::Auto => 0.75 * 6.0,
                Method::Rodas4 => f64::INFINITY,
            };
            if signed_h.abs() * self.stiffness >= bound {
                self.stats.stiff_steps += 1;
                self.stiff_run += 1;
                self.calm_run = 0;
            } else {
                self.calm_run += 1;
                if self.calm_run >= CALM_RUN_TO_RESET {
                    self.stiff_run = 0;
                }
            }
        }
        let dense = wants_dense && !method.is_implicit();
        if dense {
            self.dense_output(f, t, signed_h);
        }
        self.dense.valid = dense;
        let step = Step {
            t_old: t,
            t_new,
            x_old: &self.x,
            x_new: &self.x_new,
            f_old: &self.k[0],
            f_new: &self.k[fsal],
            method,
            dense: &self.dense,
        };
        let control = observer.on_step(&step);
        std::mem::swap(&mut self.x, &mut self.x_new);
        self.k.swap(0, fsal);
        control
    }

    /// [`Method::Auto`]: go over to RODAS at `t` when the explicit steps
    /// have been bounded by stability long enough; true when it switched.
    /// The next step starts from `f(t, x)` in `k[0]` as before.
    fn switch_to_stiff(&mut self, t: f64) -> bool {
        if self.params.method != Method::Auto
            || self.method.is_implicit()
            || self.stiff_run < STIFF_RUN_TO_SWITCH
        {
            return false;
        }
        self.method = Method::Rodas4;
        let n = self.n;
        self.rosenbrock
            .get_or_insert_with(|| RosenbrockWork::new(n))
            .step_accepted();
        self.stats.switched_to_stiff_at = Some(t);
        true
    }

    fn outcome(&self, t: f64, stopped_early: bool) -> Outcome {
        Outcome {
            t,
            x: self.x.clone(),
            stopped_early,
            stats: self.stats,
        }
    }

    /// `x_stage = x + h Σ_j a_j k_j` over the given weights.
    fn combine(&mut self, h: f64, weights: &[f64]) {
        self.x_stage.copy_from_slice(&self.x);
        for (j, &a) in weights.iter().enumerate() {
            if a != 0.0 {
                let ha = h * a;
                for (xs, kj) in self.x_stage.iter_mut().zip(&self.k[j]) {
                    *xs += ha * kj;
                }
            }
        }
    }

    /// One step attempt from `(t, self.x)` with step `h`: fills `x_new`, the
    /// stages (the last being `f(t+h, x_new)`) and returns the error norm.
    /// After a step that came out non-finite: the equations whose rates
    /// were not finite at a finite stage state (the step's stages again,
    /// checked one by one; only on this failure path, to keep the checks
    /// out of every step).
    fn find_culprits<F: OdeFunction + ?Sized>(&mut self, f: &F, t: f64, h: f64) -> Vec<usize> {
        self.cause = None;
        let method = self.method;
        if method.is_implicit() {
            // The stages are increments, not states: name the components
            // of the new state or its rate that are not finite.
            let fsal = method.stages() - 1;
            let bad = non_finite(&self.x_new, &self.k[fsal]);
            if !bad.is_empty() {
                self.cause = f.explain_non_finite(t + h, &self.x_new);
            }
            return bad;
        }
        let stages = method.stages();
        for s in 1..stages {
            self.combine(h, stage_weights(method, s));
            if !all_finite(&self.x_stage) {
                break;
            }
            let node = if s == stages - 1 {
                1.0
            } else {
                stage_node(method, s)
            };
            let mut rates = vec![0.0; self.n];
            f.eval(t + node * h, &self.x_stage, &mut rates);
            let bad: Vec<usize> = (0..self.n).filter(|&i| !rates[i].is_finite()).collect();
            if !bad.is_empty() {
                self.cause = f.explain_non_finite(t + node * h, &self.x_stage);
                return bad;
            }
            if s < stages - 1 {
                self.k[s] = rates;
            }
        }
        Vec::new()
    }

    /// The step size [s] to retry the step just attempted with, to land it
    /// on a kink of `f` ([`crate::system::Breakpoints`]): a landing step that missed
    /// its kink, corrected; or a rejected step that straddles a kink, cut
    /// at it (the controller is not told: the kink failed it, not its
    /// size). `None`: take the attempt as it is. Counts the retry.
    fn onto_kink<F: OdeFunction + ?Sized>(
        &mut self,
        f: &F,
        landing: &mut Option<Landing>,
        tried: Tried,
    ) -> Option<f64> {
        if !tried.adaptive {
            return None;
        }
        let breakpoints = f.breakpoints();
        let step = match landing {
            Some(current) => current.correction(
                breakpoints,
                &self.x,
                &self.x_new,
                &self.k[tried.fsal],
                tried.h,
            ),
            None if tried.rejected => {
                let ends = [self.x.as_slice(), self.x_new.as_slice()];
                let rates = [self.k[0].as_slice(), self.k[tried.fsal].as_slice()];
                Landing::onto_first_kink(breakpoints, ends, rates, tried.h).map(|(onto, step)| {
                    *landing = Some(onto);
                    step
                })
            }
            None => None,
        }
        .filter(|step| *step > tried.minimum)?;
        self.stats.rejected_steps += 1;
        self.stats.breakpoint_landings += 1;
        Some(step)
    }

    /// The components under error control (the state, without the
    /// variational columns of a monodromy integration).
    fn controlled(&self) -> usize {
        self.params
            .controlled_components
            .unwrap_or(self.n)
            .min(self.n)
    }

    fn attempt<F: OdeFunction + ?Sized>(&mut self, f: &F, t: f64, h: f64) -> f64 {
        let method = self.method;
        if method.is_implicit() {
            return self.attempt_rosenbrock(f, t, h);
        }
        let stages = method.stages();
        for s in 1..stages - 1 {
            self.combine(h, stage_weights(method, s));
            f.eval(t + stage_node(method, s) * h, &self.x_stage, &mut self.k[s]);
        }
        // The last internal stage sits at t + h like the solution: their
        // rates differ by about J (x_new − x_stage), the stiffness estimate.
        let controlled = self.controlled();
        self.x_last_stage[..controlled].copy_from_slice(&self.x_stage[..controlled]);
        // The solution: weights are the last row of A.
        self.combine(h, stage_weights(method, stages - 1));
        std::mem::swap(&mut self.x_new, &mut self.x_stage);
        let fsal = stages - 1;
        f.eval(t + h, &self.x_new, &mut self.k[fsal]);
        self.stats.rhs_evaluations += stages - 1;

        let controlled = self.controlled();
        let (rtol, atol) = (self.params.rtol, self.params.atol);
        let state = self.error_norm(0..controlled, rtol, atol, h);
        match self.params.sensitivity_tolerance {
            // The remaining components against their own, looser tolerance:
            // enough to keep stiff modes that the state does not excite
            // inside the method's stability region.
            Some(tolerance) if controlled < self.n => {
                state.max(self.error_norm(controlled..self.n, tolerance, tolerance, h))
            }
            _ => state,
        }
    }

    /// The scaled RMS error estimate of the step just attempted over the
    /// components `range`.
    fn error_norm(&self, range: std::ops::Range<usize>, rtol: f64, atol: f64, h: f64) -> f64 {
        let n = range.len().max(1) as f64;
        match self.method {
            Method::Rodas4 => {
                // The embedded solution differs by the last increment U_6.
                let error = &self.k[rosenbrock::STAGES];
                let mut sum = 0.0;
                for i in range {
                    let scale = atol + rtol * self.x[i].abs().max(self.x_new[i].abs());
                    sum += (error[i] / scale).powi(2);
                }
                (sum / n).sqrt()
            }
            Method::Dopri5 => {
                let mut sum = 0.0;
                for i in range {
                    let mut e = 0.0;
                    for (s, &w) in DOPRI5_E.iter().enumerate() {
                        e += w * self.k[s][i];
                    }
                    let scale = atol + rtol * self.x[i].abs().max(self.x_new[i].abs());
                    sum += (h * e / scale).powi(2);
                }
                (sum / n).sqrt()
            }
            Method::Dop853 | Method::Auto => {
                let (mut sum5, mut sum3) = (0.0, 0.0);
                for i in range {
                    let (mut e5, mut e3) = (0.0, 0.0);
                    for s in 0..13 {
                        let k = self.k[s][i];
                        e5 += DOP853_E5[s] * k;
                        let b = if s < 12 { DOP853_A[12][s] } else { 0.0 };
                        e3 += (b - DOP853_E3_SUBTRACT[s]) * k;
                    }
                    let scale = atol + rtol * self.x[i].abs().max(self.x_new[i].abs());
                    sum5 += (e5 / scale).powi(2);
                    sum3 += (e3 / scale).powi(2);
                }
                if sum5 == 0.0 && sum3 == 0.0 {
                    return 0.0;
                }
                // Hairer's combined estimate: |h| e5² / sqrt(e5² + 0.01 e3²) per RMS.
                h.abs() * sum5 / ((sum5 + 0.01 * sum3) * n).sqrt()
            }
        }
    }

    /// One RODAS attempt: `k[1..=6]` the increments, `x_new`, and
    /// `k[7] = f(t + h, x_new)`; returns the error norm (NaN when a solve
    /// failed, so the step is rejected).
    fn attempt_rosenbrock<F: OdeFunction + ?Sized>(&mut self, f: &F, t: f64, h: f64) -> f64 {
        let Some(work) = self.rosenbrock.as_mut() else {
            return f64::NAN;
        };
        let fsal = Method::Rodas4.stages() - 1;
        let (rate, rest) = self.k.split_at_mut(1);
        let solved = work.attempt(
            f,
            t,
            &self.x,
            &rate[0],
            h,
            &mut rest[..rosenbrock::STAGES],
            &mut self.x_stage,
            &mut self.x_new,
        );
        self.stats.jacobian_evaluations += std::mem::take(&mut work.jacobian_evaluations);
        self.stats.rhs_evaluations +=
            rosenbrock::STAGES - 1 + std::mem::take(&mut work.extra_rhs_evaluations);
        if !solved || !all_finite(&self.x_new) {
            self.k[fsal].fill(f64::NAN);
            return f64::NAN;
        }
        f.eval(t + h, &self.x_new, &mut self.k[fsal]);
        self.stats.rhs_evaluations += 1;
        let controlled = self.controlled();
        let (rtol, atol) = (self.params.rtol, self.params.atol);
        self.error_norm(0..controlled, rtol, atol, h)
    }

    /// Coefficients of the continuous extension of the step just taken.
    fn dense_output<F: OdeFunction + ?Sized>(&mut self, f: &F, t: f64, h: f64) {
        match self.method {
            Method::Rodas4 => {}
            Method::Dopri5 => {
                for (m, q) in self.dense.coefficients.iter_mut().enumerate() {
                    for i in 0..self.n {
                        let mut v = 0.0;
                        for s in 0..7 {
                            v += DOPRI5_P[s][m] * self.k[s][i];
                        }
                        q[i] = v;
                    }
                }
            }
            Method::Dop853 | Method::Auto => {
                for s in 13..16 {
                    self.combine(h, &DOP853_A[s][..s]);
                    f.eval(t + DOP853_C[s] * h, &self.x_stage, &mut self.k[s]);
                }
                self.stats.rhs_evaluations += 3;
                let q = &mut self.dense.coefficients;
                for i in 0..self.n {
                    let delta = self.x_new[i] - self.x[i];
                    let f_old = self.k[0][i];
                    let f_new = self.k[12][i];
                    q[0][i] = delta;
                    q[1][i] = h * f_old - delta;
                    q[2][i] = 2.0 * delta - h * (f_new + f_old);
                    for m in 0..4 {
                        let mut v = 0.0;
                        for s in 0..16 {
                            v += DOP853_D[m][s] * self.k[s][i];
                        }
                        q[3 + m][i] = h * v;
                    }
                }
            }
        }
    }

    /// Starting step (Hairer, Nørsett & Wanner vol. I, §II.4, "starting step size").
    fn initial_step<F: OdeFunction + ?Sized>(
        &mut self,
        f: &F,
        t: f64,
        t_end: f64,
        direction: f64,
    ) -> f64 {
        let (rtol, atol) = (self.params.rtol, self.params.atol);
        let n = self.n as f64;
        let scaled_norm = |v: &[f64], x: &[f64]| -> f64 {
            (v.iter()
                .zip(x)
                .map(|(vi, xi)| (vi / (atol + rtol * xi.abs())).powi(2))
                .sum::<f64>()
                / n)
                .sqrt()
        };
        let d0 = scaled_norm(&self.x, &self.x);
        let d1 = scaled_norm(&self.k[0], &self.x);
        let mut h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        h0 = h0.min((t_end - t).abs());
        for i in 0..self.n {
            self.x_stage[i] = self.x[i] + direction * h0 * self.k[0][i];
        }
        let mut f1 = std::mem::take(&mut self.k[1]);
        f.eval(t + direction * h0, &self.x_stage, &mut f1);
        self.stats.rhs_evaluations += 1;
        let difference: Vec<f64> = f1.iter().zip(&self.k[0]).map(|(a, b)| a - b).collect();
        self.k[1] = f1;
        let d2 = scaled_norm(&difference, &self.x) / h0;
        let order = self.method.order() as f64;
        let h1 = if d1.max(d2) <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d1.max(d2)).powf(1.0 / order)
        };
        let h = (100.0 * h0).min(h1);
        if h.is_finite() && h > 0.0 {
            h
        } else {
            1e-6
        }
    }
}

/// Weights `a_s,0..s` of stage `s` (the last stage's weights are `b`).
fn stage_weights(method: Method, s: usize) -> &'static [f64] {
    match method {
        Method::Dopri5 => &DOPRI5_A[s][..s],
        Method::Dop853 | Method::Auto => &DOP853_A[s][..s],
        Method::Rodas4 => &[],
    }
}

/// Node `c_s` of stage `s`.
fn stage_node(method: Method, s: usize) -> f64 {
    match method {
        Method::Dopri5 => DOPRI5_C[s],
        Method::Dop853 | Method::Auto => DOP853_C[s],
        Method::Rodas4 => rosenbrock::ALPHA[s.min(rosenbrock::STAGES - 1)],
    }
}

fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}
