//! The flow `φ(T, x0)` together with its derivative `Φ = ∂φ/∂x0` (the
//! monodromy matrix when `T` is a period), by two methods:
//!
//! - **Variational equations**: integrate `x' = f(x)`, `Φ' = J(x) Φ`,
//!   `Φ(0) = I` together (dimension `n + n²`), with the system's Jacobian.
//! - **Internal numerical differentiation** (Bock 1981): integrate the nominal
//!   trajectory adaptively, then replay its exact step sequence from
//!   `x0 ± δ_j e_j`; central differences of these discrete flows give `Φ`
//!   column by column. Replaying the steps makes the flow a smooth function of
//!   `x0`, so differences are accurate to `O(δ²)` instead of being swamped by
//!   changing step-size choices. Columns run in parallel (rayon). Needs no
//!   Jacobian.

use super::integrator::{
    Control, IntegrationStats, Integrator, IntegratorParams, Method, NoObserver, OdeError, Step,
    StepControl,
};
use super::{OdeFunction, SystemOde};
use crate::numeric::difference;
use crate::system::{BoundSystem, System};
use faer::Mat;
use rayon::prelude::*;

/// How the derivative of the flow is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MonodromyMethod {
    /// Integrate the variational equations beside the flow.
    Variational,
    /// Differentiate the integrator's own steps (internal differentiation).
    InternalDifferentiation,
}

/// End point of a trajectory and the derivative of the flow.
#[derive(Clone, Debug)]
pub struct Flow {
    /// `φ(T, x0)`.
    pub x_end: Vec<f64>,
    /// `∂φ(T, x0)/∂x0`, row-major `n × n`.
    pub monodromy: Vec<f64>,
    /// `∂φ(T, x0)/∂p` for the parameter asked for, if one was.
    pub parameter_sensitivity: Option<Vec<f64>>,
    /// Cost, summed over every integration made.
    pub stats: IntegrationStats,
}

/// `x' = f(x)`, `Φ' = J Φ` for an `n × m` matrix Φ (m = n for a
/// monodromy matrix, m = k tangent vectors for Lyapunov exponents), and
/// optionally `φ_p' = J φ_p + ∂f/∂p`, with `z = [x, Φ row-major, φ_p]`.
pub(crate) struct Variational<'a> {
    /// The system at its parameters.
    pub system: Box<dyn BoundSystem + 'a>,
    /// States `n`.
    pub n: usize,
    /// Columns `m` of Φ.
    pub columns: usize,
    /// The system at `p ± h e_k` and the distance `2h` between them, for
    /// `∂f/∂p` by central differences.
    pub perturbed: Option<PerturbedSystems<'a>>,
    /// The system's kinks (in its own states, the first `n` of `z`).
    pub breakpoints: &'a [crate::system::Breakpoints],
}

/// The system bound at two parameter vectors `p ± h e_k` `width` apart.
pub(crate) struct PerturbedSystems<'a> {
    pub plus: Box<dyn BoundSystem + 'a>,
    pub minus: Box<dyn BoundSystem + 'a>,
    pub width: f64,
}

impl<'a> Variational<'a> {
    /// The variational equations of `system` at `parameters` for `columns`
    /// tangent vectors, with the parameter sensitivity of `perturbed`
    /// (`p ± h e_k` and their distance) if given.
    pub fn new<S: System + ?Sized>(
        system: &'a S,
        parameters: &[f64],
        columns: usize,
        perturbed: Option<(Vec<f64>, Vec<f64>, f64)>,
    ) -> Self {
        Self {
            system: system.bind(parameters),
            n: system.dimension(),
            columns,
            perturbed: perturbed.map(|(plus, minus, width)| PerturbedSystems {
                plus: system.bind(&plus),
                minus: system.bind(&minus),
                width,
            }),
            breakpoints: system.breakpoints(),
        }
    }
}

impl OdeFunction for Variational<'_> {
    fn breakpoints(&self) -> &[crate::system::Breakpoints] {
        self.breakpoints
    }

    fn explain_non_finite(&self, t: f64, z: &[f64]) -> Option<String> {
        self.system.explain_non_finite(t, &z[..self.n])
    }

    fn dimension(&self) -> usize {
        let n = self.n;
        n + n * self.columns + if self.perturbed.is_some() { n } else { 0 }
    }

    fn eval(&self, t: f64, z: &[f64], dz: &mut [f64]) {
        let n = self.n;
        let m = self.columns;
        let (x, rest) = z.split_at(n);
        let (phi, phi_p) = rest.split_at(n * m);
        let (dx, drest) = dz.split_at_mut(n);
        let (dphi, dphi_p) = drest.split_at_mut(n * m);
        self.system.rhs(t, x, dx);
        self.system.jacobian_times(t, x, phi, m, dphi);
        let Some(PerturbedSystems { plus, minus, width }) = &self.perturbed else {
            return;
        };
        // φ_p' = J φ_p + ∂f/∂p; dphi_p first holds J φ_p.
        self.system.jacobian_times(t, x, phi_p, 1, dphi_p);
        let mut rates = vec![0.0; 2 * n];
        let (f_plus, f_minus) = rates.split_at_mut(n);
        plus.rhs(t, x, f_plus);
        minus.rhs(t, x, f_minus);
        for i in 0..n {
            dphi_p[i] += (f_plus[i] - f_minus[i]) / width;
        }
    }
}

/// `φ(t0 + duration, x0)` and its derivative with respect to `x0`.
pub fn flow_with_monodromy<S: System + ?Sized>(
    system: &S,
    parameters: &[f64],
    t0: f64,
    x0: &[f64],
    duration: f64,
    params: &IntegratorParams,
    method: MonodromyMethod,
) -> Result<Flow, OdeError> {
    let span = FlowSpan { t0, x0, duration };
    flow_with_sensitivities(system, parameters, None, &span, params, method)
}

/// Where a flow starts and how long it runs: from `x0` at time `t0` [s]
/// for `duration` [s].
#[derive(Clone, Copy, Debug)]
pub struct FlowSpan<'a> {
    /// Start time [s].
    pub t0: f64,
    /// Start state.
    pub x0: &'a [f64],
    /// Duration [s].
    pub duration: f64,
}

/// Parameter vectors `p ± h e_k` by the step rule of
/// [`difference`] (typical size 1), and the distance between them.
fn perturbed_parameters(parameters: &[f64], k: usize) -> (Vec<f64>, Vec<f64>, f64) {
    let (at_plus, at_minus, width) = difference::points(parameters[k], 1.0);
    let mut plus = parameters.to_vec();
    let mut minus = parameters.to_vec();
    plus[k] = at_plus;
    minus[k] = at_minus;
    (plus, minus, width)
}

/// `φ(t0 + duration, x0)`, its derivative with respect to `x0` and, when
/// `parameter` names one, its derivative with respect to that parameter.
pub fn flow_with_sensitivities<S: System + ?Sized>(
    system: &S,
    parameters: &[f64],
    parameter: Option<usize>,
    span: &FlowSpan,
    params: &IntegratorParams,
    method: MonodromyMethod,
) -> Result<Flow, OdeError> {
    let FlowSpan { t0, x0, duration } = *span;
    let n = system.dimension();
    match method {
        MonodromyMethod::Variational => {
            let flow = flow_along_directions(
                system,
                parameters,
                parameter,
                span,
                params,
                &Mat::identity(n, n),
            )?;
            Ok(Flow {
                x_end: flow.x_end,
                monodromy: (0..n * n).map(|k| flow.image[(k / n, k % n)]).collect(),
                parameter_sensitivity: flow.parameter_sensitivity,
                stats: flow.stats,
            })
        }
        MonodromyMethod::InternalDifferentiation => {
            let perturbed = parameter.map(|k| perturbed_parameters(parameters, k));
            let ode = SystemOde::new(system, parameters);
            let mut steps = Vec::new();
            let mut record = |step: &Step<'_>| {
                steps.push(step.t_new - step.t_old);
                Control::Continue
            };
            // One method for the nominal run and its replays.
            let params = &explicit_unless_stiff_asked(params);
            let mut integrator = Integrator::new(params.clone(), n)?;
            let nominal = integrator.integrate(&ode, t0, x0, t0 + duration, &mut record)?;
            let mut replay = params.clone();
            replay.step_control = StepControl::Sequence(steps);
            // Columns 0..n perturb x0; column n (if asked) perturbs the parameter.
            let columns = n + usize::from(perturbed.is_some());
            let results: Vec<Result<(Vec<f64>, IntegrationStats), OdeError>> = (0..columns)
                .into_par_iter()
                .map(|j| {
                    let mut integrator = Integrator::new(replay.clone(), n)?;
                    let (plus, minus, width) = if j < n {
                        let (at_plus, at_minus, width) =
                            difference::points(x0[j], system.typical_size(j));
                        let mut x = x0.to_vec();
                        x[j] = at_plus;
                        let plus =
                            integrator.integrate(&ode, t0, &x, t0 + duration, &mut NoObserver)?;
                        x[j] = at_minus;
                        let minus =
                            integrator.integrate(&ode, t0, &x, t0 + duration, &mut NoObserver)?;
                        (plus, minus, width)
                    } else {
                        let (p_plus, p_minus, width) =
                            perturbed.as_ref().expect("parameter column");
                        let ode_plus = SystemOde::new(system, p_plus);
                        let ode_minus = SystemOde::new(system, p_minus);
                        let plus = integrator.integrate(
                            &ode_plus,
                            t0,
                            x0,
                            t0 + duration,
                            &mut NoObserver,
                        )?;
                        let minus = integrator.integrate(
                            &ode_minus,
                            t0,
                            x0,
                            t0 + duration,
                            &mut NoObserver,
                        )?;
                        (plus, minus, *width)
                    };
                    let column = plus
                        .x
                        .iter()
                        .zip(&minus.x)
                        .map(|(a, b)| (a - b) / width)
                        .collect();
                    let mut stats = plus.stats;
                    stats.add(&minus.stats);
                    Ok((column, stats))
                })
                .collect();
            let mut monodromy = vec![0.0; n * n];
            let mut parameter_sensitivity = None;
            let mut stats = nominal.stats;
            for (j, result) in results.into_iter().enumerate() {
                let (column, column_stats) = result?;
                stats.add(&column_stats);
                if j < n {
                    for i in 0..n {
                        monodromy[i * n + j] = column[i];
                    }
                } else {
                    parameter_sensitivity = Some(column);
                }
            }
            Ok(Flow {
                x_end: nominal.x,
                monodromy,
                parameter_sensitivity,
                stats,
            })
        }
    }
}

/// End point of a trajectory and the derivative of the flow along a few
/// directions only (`Φ V` for an `n × k` matrix `V`): what Newton–Picard
/// shooting needs instead of the whole monodromy matrix.
#[derive(Clone, Debug)]
pub struct DirectionalFlow {
    /// `φ(T, x0)`.
    pub x_end: Vec<f64>,
    /// `Φ V`, `n × k`.
    pub image: Mat<f64>,
    /// `∂φ(T, x0)/∂p` for the parameter asked for, if one was.
    pub parameter_sensitivity: Option<Vec<f64>>,
    /// Cost of the integration.
    pub stats: IntegrationStats,
}

/// `φ(t0 + duration, x0)`, `Φ V` for the columns of `directions` (`n × k`)
/// and, when `parameter` names one, `∂φ/∂p`: the variational equations for
/// `k` columns (`n (k + 1)` states, or `n (k + 2)` with the parameter)
/// instead of the monodromy's `n (n + 1)`.
pub fn flow_along_directions<S: System + ?Sized>(
    system: &S,
    parameters: &[f64],
    parameter: Option<usize>,
    span: &FlowSpan,
    params: &IntegratorParams,
    directions: &Mat<f64>,
) -> Result<DirectionalFlow, OdeError> {
    let perturbed = parameter.map(|index| perturbed_parameters(parameters, index));
    integrate_variational(system, parameters, perturbed, span, params, directions)
}

/// `φ(t0 + duration, x0)` and `∂φ/∂p_k` alone (no direction columns). The
/// variational equation is integrated for `max(|p_k|, 1)·∂φ/∂p_k`, the
/// derivative for a relative change of a large parameter, so that the
/// absolute tolerance bears on a sensitivity of the states' own size
/// whatever the parameter's unit: a stiffness of 3e5 N/m moves a
/// millimetre orbit by about 1e-9 m per N/m, the size of the default
/// absolute tolerance (measured: 0.65 % off on the two-car train's fold
/// before). Returns the unscaled `∂φ/∂p_k` in `parameter_sensitivity`.
pub fn flow_parameter_sensitivity<S: System + ?Sized>(
    system: &S,
    parameters: &[f64],
    k: usize,
    span: &FlowSpan,
    params: &IntegratorParams,
) -> Result<DirectionalFlow, OdeError> {
    let scale = parameters[k].abs().max(1.0);
    let (plus, minus, width) = perturbed_parameters(parameters, k);
    let none = Mat::zeros(system.dimension(), 0);
    let mut flow = integrate_variational(
        system,
        parameters,
        Some((plus, minus, width / scale)),
        span,
        params,
        &none,
    )?;
    if let Some(sensitivity) = flow.parameter_sensitivity.as_mut() {
        sensitivity.iter_mut().for_each(|v| *v /= scale);
    }
    Ok(flow)
}

/// The variational equations along `directions` and, with `perturbed`
/// (`p ± h e_k` and the width the difference divides by), the parameter
/// sensitivity.
fn integrate_variational<S: System + ?Sized>(
    system: &S,
    parameters: &[f64],
    perturbed: Option<(Vec<f64>, Vec<f64>, f64)>,
    span: &FlowSpan,
    params: &IntegratorParams,
    directions: &Mat<f64>,
) -> Result<DirectionalFlow, OdeError> {
    if params.method.is_implicit() {
        return Err(OdeError::InvalidParams(format!(
            "the variational equations are integrated by an explicit method (dop853 or \
             dopri5), not by {}: the stiff method would need the Jacobian of the variational \
             equations themselves",
            params.method
        )));
    }
    let n = system.dimension();
    let k = directions.ncols();
    let extra = if perturbed.is_some() { n } else { 0 };
    let mut z0 = vec![0.0; n + n * k + extra];
    z0[..n].copy_from_slice(span.x0);
    for i in 0..n {
        for j in 0..k {
            z0[n + i * k + j] = directions[(i, j)];
        }
    }
    let ode = Variational::new(system, parameters, k, perturbed);
    let mut integrator = Integrator::new(variational_settings(system, params), z0.len())?;
    let outcome =
        integrator.integrate(&ode, span.t0, &z0, span.t0 + span.duration, &mut NoObserver)?;
    let image = Mat::from_fn(n, k, |i, j| outcome.x[n + i * k + j]);
    Ok(DirectionalFlow {
        x_end: outcome.x[..n].to_vec(),
        image,
        parameter_sensitivity: (extra > 0).then(|| outcome.x[n + n * k..].to_vec()),
        stats: outcome.stats,
    })
}

/// The integrator settings of variational equations. A finite-difference
/// Jacobian carries rounding noise into the sensitivities, so they are
/// held to a looser tolerance than the state — but held: a stiff mode the
/// state does not excite (an elastic wheel/rail contact under a small
/// orbit) would otherwise get steps outside the stability region and blow
/// the sensitivities up.
fn variational_settings<S: System + ?Sized>(
    system: &S,
    params: &IntegratorParams,
) -> IntegratorParams {
    let n = system.dimension();
    let mut settings = explicit_unless_stiff_asked(params);
    if !system.has_exact_jacobian() {
        settings.controlled_components = Some(n);
        settings.sensitivity_tolerance = Some(
            params
                .sensitivity_tolerance
                .unwrap_or(SENSITIVITY_TOLERANCE)
                .max(params.rtol),
        );
    }
    settings
}

/// `params` with [`Method::Auto`] resolved to DOP853: derivatives of a flow
/// need one method along the whole trajectory (and the variational
/// equations an explicit one).
fn explicit_unless_stiff_asked(params: &IntegratorParams) -> IntegratorParams {
    let mut settings = params.clone();
    if settings.method == Method::Auto {
        settings.method = Method::Dop853;
    }
    settings
}

/// Default tolerance of the sensitivities when the Jacobian is a
/// finite-difference one (`IntegratorParams::sensitivity_tolerance`
/// overrides it): loose enough that the Jacobian's rounding noise does not shrink the
/// steps, tight enough that the error estimate sees an unstable step.
const SENSITIVITY_TOLERANCE: f64 = 1e-4;
