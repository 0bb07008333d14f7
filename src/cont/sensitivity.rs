//! How a Hopf point or a fold of cycles moves with every other parameter:
//! `dP/dq_k` of the bifurcation's value of the continued parameter P (the
//! linear or the nonlinear critical speed), from one adjoint vector of the
//! point's defining system and one parameter derivative of that system per
//! parameter — no new continuation.
//!
//! Both follow from a curve of the bifurcation in `(P, q)`: along it
//! `G(u, P, q) = 0`, so `G_u u' + G_P P' + G_q = 0`.
//!
//! - **Hopf point.** `G` is the standard augmented system of
//!   [`HopfCurveProblem`] in `u = (x, a, b, ω)`; `A = [G_u G_P]` is regular
//!   at a regular Hopf point, and with the adjoint `ℓ` of `Aᵀ ℓ = e_P`,
//!   `dP/dq = −ℓᵀ G_q`.
//! - **Fold of cycles.** `G = F` is the shooting system of
//!   [`PeriodicOrbitProblem`] in `u = z` (segment starts and period): at the
//!   fold `F_z` is singular, and its left null vector `v` removes the
//!   unknown `u'`: `dP/dq = −(vᵀ F_q)/(vᵀ F_P)`. `F_q` is each segment's
//!   parameter sensitivity, one integration of `2n` states per parameter.

use super::driver::{ContError, ContinuationProblem};
use super::fold_curve::{CycleCurve, CycleCurveKind};
use super::hopf_curve::HopfCurveProblem;
use super::periodic::PeriodicOrbitProblem;
use crate::linalg::{dot, norm, solve};
use crate::system::System;
use faer::Mat;
use rayon::prelude::*;

/// The sensitivities of one bifurcation point.
#[derive(Clone, Debug)]
pub struct Sensitivities {
    /// The continued parameter's value at the point (after refinement, for
    /// a Hopf point).
    pub parameter: f64,
    /// `dP/dq_k` for each parameter asked for, in the order asked.
    pub derivatives: Vec<f64>,
    /// How well the point satisfies its defining condition: for a Hopf
    /// point the residual of the augmented system after Newton's
    /// refinement, for a fold `|F_zᵀ v| / |F_z|` (0 at an exact fold).
    pub defect: f64,
}

/// Newton iterations that refine a Hopf point before its adjoint is formed.
const HOPF_NEWTON_ITERATIONS: usize = 12;

/// `dP/dq_k` at the Hopf point `x` (parameter `first` = P, frequency
/// `omega`, critical eigenvector `re + i·im`) for every `k` in `asked`.
/// The point is first refined by Newton's method on the augmented system.
pub fn hopf_point_sensitivities<S: System + ?Sized>(
    system: &S,
    parameters: Vec<f64>,
    first: usize,
    point: (&[f64], f64),
    eigenvector: (&[f64], &[f64]),
    asked: &[usize],
) -> Result<Sensitivities, ContError> {
    let (x, omega) = point;
    let Some(second) = (0..parameters.len()).find(|&k| k != first) else {
        return Ok(Sensitivities {
            parameter: parameters[first],
            derivatives: Vec::new(),
            defect: 0.0,
        });
    };
    let mut hopf = HopfCurveProblem::new(
        system,
        parameters,
        first,
        second,
        eigenvector.0,
        eigenvector.1,
    );
    let mut y = hopf.initial_guess(x, omega);
    let m = hopf.equations();
    let mut residual = vec![0.0; m];
    let mut jacobian = Mat::zeros(m, m + 1);
    let mut converged = false;
    for _ in 0..HOPF_NEWTON_ITERATIONS {
        hopf.evaluate(&y, &mut residual, &mut jacobian)?;
        let square = Mat::from_fn(m, m, |i, j| jacobian[(i, j)]);
        let minus: Vec<f64> = residual.iter().map(|r| -r).collect();
        let step = solve(&square, &minus).ok_or_else(|| {
            ContError::Evaluation("the Hopf system is singular at the point".into())
        })?;
        y.iter_mut().zip(&step).for_each(|(v, d)| *v += d);
        if norm(&step) <= 1e-12 * (1.0 + norm(&y)) {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(ContError::Evaluation(format!(
            "the Hopf point does not converge in {HOPF_NEWTON_ITERATIONS} Newton steps"
        )));
    }
    hopf.evaluate(&y, &mut residual, &mut jacobian)?;
    let transposed = Mat::from_fn(m, m, |i, j| jacobian[(j, i)]);
    let mut selector = vec![0.0; m];
    selector[m - 1] = 1.0;
    let adjoint = solve(&transposed, &selector)
        .ok_or_else(|| ContError::Evaluation("the Hopf system is singular at the point".into()))?;
    let derivatives = asked
        .par_iter()
        .map(|&k| -dot(&adjoint, &hopf.parameter_column(&y, k)))
        .collect();
    Ok(Sensitivities {
        parameter: y[m - 1],
        derivatives,
        defect: norm(&residual),
    })
}

/// Inverse iterations for the left null vector of a fold's `F_z`.
const NULL_VECTOR_ITERATIONS: usize = 3;

/// Newton iterations that refine a fold of cycles on the minimally
/// augmented system before its null vector is formed.
const FOLD_NEWTON_ITERATIONS: usize = 8;

/// The fold `y` of `problem` refined by Newton's method on the minimally
/// augmented system of [`CycleCurve`] (`F = 0`, `g = 0`) with the
/// parameter `held` fixed: a located fold is exact in P to the locator's
/// tolerance, but its orbit only to the square root of that (the branch is
/// parabolic there), and the null vector inherits the orbit's error. The
/// iteration stops when its step no longer shrinks.
fn refined_fold<'a, S: System + ?Sized>(
    problem: PeriodicOrbitProblem<'a, S>,
    y: &[f64],
    held: usize,
) -> Result<(PeriodicOrbitProblem<'a, S>, Vec<f64>), ContError> {
    let mut curve = CycleCurve::new(problem, CycleCurveKind::Fold, held, y)?;
    let mut unknowns = curve.initial_guess(y);
    let m = curve.equations();
    let mut residual = vec![0.0; m];
    let mut jacobian = Mat::zeros(m, m + 1);
    let mut last_step = f64::INFINITY;
    for _ in 0..FOLD_NEWTON_ITERATIONS {
        curve.evaluate(&unknowns, &mut residual, &mut jacobian)?;
        let square = Mat::from_fn(m, m, |i, j| jacobian[(i, j)]);
        let minus: Vec<f64> = residual.iter().map(|r| -r).collect();
        let Some(step) = solve(&square, &minus) else {
            break;
        };
        let size = norm(&step);
        if size >= last_step {
            break;
        }
        unknowns.iter_mut().zip(&step).for_each(|(v, d)| *v += d);
        last_step = size;
        if size <= 1e-13 * (1.0 + norm(&unknowns)) {
            break;
        }
    }
    unknowns.pop();
    Ok((curve.inner, unknowns))
}

/// `dP/dq_k` at the fold of cycles `y` of `problem` (dense shooting: its
/// Newton matrix must hold the whole `F_z`) for every `k` in `asked`; the
/// fold is refined first (see [`refined_fold`]) with some parameter other
/// than P held.
pub fn fold_of_cycles_sensitivities<S: System + ?Sized>(
    problem: PeriodicOrbitProblem<S>,
    y: &[f64],
    asked: &[usize],
) -> Result<Sensitivities, ContError> {
    let first = problem.index;
    let Some(held) = (0..problem.parameters.len()).find(|&k| k != first) else {
        return Ok(Sensitivities {
            parameter: y[y.len() - 1],
            derivatives: Vec::new(),
            defect: 0.0,
        });
    };
    let (mut problem, y) = refined_fold(problem, y, held)?;
    let y = &y[..];
    let equations = problem.equations();
    let mut residual = vec![0.0; equations];
    let mut jacobian = Mat::zeros(equations, equations + 1);
    problem.evaluate(y, &mut residual, &mut jacobian)?;
    let transposed = Mat::from_fn(equations, equations, |i, j| jacobian[(j, i)]);
    let parameter_column: Vec<f64> = (0..equations).map(|i| jacobian[(i, equations)]).collect();
    // Inverse iteration on F_zᵀ: the solve amplifies the null direction by
    // 1/σ_min, so a few steps from any start give it to rounding.
    let mut left = vec![1.0 / (equations as f64).sqrt(); equations];
    for _ in 0..NULL_VECTOR_ITERATIONS {
        let next = solve(&transposed, &left).ok_or_else(|| {
            ContError::Evaluation("F_z is singular to working precision at the fold".into())
        })?;
        let length = norm(&next);
        left = next.iter().map(|v| v / length).collect();
    }
    let image: Vec<f64> = (0..equations)
        .map(|j| (0..equations).map(|i| transposed[(j, i)] * left[i]).sum())
        .collect();
    let size = (0..equations)
        .flat_map(|i| (0..equations).map(move |j| (i, j)))
        .map(|(i, j)| transposed[(i, j)].powi(2))
        .sum::<f64>()
        .sqrt();
    let defect = norm(&image) / size;
    let denominator = dot(&left, &parameter_column);
    if denominator.abs() <= 1e-10 * norm(&parameter_column) {
        return Err(ContError::Evaluation(format!(
            "the point is not a regular fold in the continued parameter (vᵀF_P = {denominator:e}: a cusp or a branch point)"
        )));
    }
    let problem: &PeriodicOrbitProblem<S> = &problem;
    let derivatives = asked
        .par_iter()
        .map(|&k| {
            let column = problem.parameter_column(y, k)?;
            Ok(-dot(&left, &column) / denominator)
        })
        .collect::<Result<Vec<f64>, ContError>>()?;
    Ok(Sensitivities {
        parameter: y[y.len() - 1],
        derivatives,
        defect,
    })
}
