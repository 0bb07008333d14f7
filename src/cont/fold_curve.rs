//! Folds of cycles (LPC) followed in two parameters — the nonlinear
//! critical speed against a second parameter — by a minimally augmented
//! system on the shooting equations; with the flip matrix instead of `A`,
//! period doublings (PD, multiplier −1 of `M`) and symmetry-breaking
//! pitchforks of symmetric orbits (BPC, multiplier −1 of `H`) the same way.
//!
//! With `F(z; P) = 0` the shooting system of [`PeriodicOrbitProblem`]
//! (`z` = segment starts and period; for symmetric orbits the half-period
//! map `H`, otherwise `M`) and `A = F_z`, the scalar `g` from the bordered
//! system
//!
//! `[A b; cᵀ 0] [w; g] = [0; 1]`
//!
//! vanishes exactly where `A` is singular, i.e. at a fold. The curve is
//! `F(z; P, Q) = 0, g(z; P, Q) = 0` in `(z, P, Q)`. The borders `b`, `c` are
//! the left and right null vectors at the previous point. The gradient of
//! `g` is `−vᵀ A_y w` with `v` from the transposed system; by the symmetry
//! of second derivatives it equals `−(∂/∂ε) F_y(y + ε w)ᵀ v`, one central
//! difference along `w` (two extra shootings) instead of one per unknown.
//! The same two shootings give the fold's quadratic coefficient
//! `a = vᵀ F_zz(w, w)`, whose sign change marks a cusp of cycles (CPC) and
//! which, with `vᵀ F_P`, says on which side of the fold the two orbits
//! exist.
//!
//! Flip curves (single shooting): the defining matrix is `Φ + I` (`M + I`,
//! or `H + I` for a half-period orbit), i.e. the state block of `A` plus
//! `2I`; the gradient follows from the same difference along `w`.

use super::driver::{
    user_point_tests, ContError, ContinuationProblem, PointAnalysis, SpecialKind, TestValue,
};
use super::floquet::product_eigenvalues;
use super::linalg::{dot, norm, solve};
use super::periodic::PeriodicOrbitProblem;
use crate::system::System;
use faer::Mat;

/// Which singularity a cycle curve follows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CycleCurveKind {
    /// Fold of cycles: `A` singular.
    Fold,
    /// Multiplier −1 of the shooting map (PD of `M`, BPC of `H`).
    Flip,
}

/// A curve of cycle bifurcations in parameters P (the inner problem's) and
/// Q. Unknowns `y = (z, P, Q)`, Q last.
pub struct CycleCurve<'a, S: System + ?Sized> {
    pub inner: PeriodicOrbitProblem<'a, S>,
    pub kind: CycleCurveKind,
    /// Index of Q in the parameter vector.
    pub second: usize,
    /// Values of Q at which to report user points (UZ).
    pub marks: Vec<f64>,
    border_left: Vec<f64>,
    border_right: Vec<f64>,
    last: Option<Evaluation>,
}

/// What one evaluation leaves for the analysis and the border update.
#[derive(Clone)]
struct Evaluation {
    left: Vec<f64>,
    right: Vec<f64>,
    quadratic: f64,
    parameter_sensitivity: f64,
    factors: Vec<Mat<f64>>,
}

/// `g` and the right null vector `w` of the bordered system; with
/// `transpose`, the left null vector `v`.
fn bordered(a: &Mat<f64>, b: &[f64], c: &[f64], transpose: bool) -> Option<(Vec<f64>, f64)> {
    let n = a.nrows();
    let m = Mat::from_fn(n + 1, n + 1, |i, j| {
        let (i, j) = if transpose { (j, i) } else { (i, j) };
        match (i < n, j < n) {
            (true, true) => a[(i, j)],
            (true, false) => b[i],
            (false, true) => c[j],
            (false, false) => 0.0,
        }
    });
    let mut rhs = vec![0.0; n + 1];
    rhs[n] = 1.0;
    let mut solution = solve(&m, &rhs)?;
    let g = solution.pop()?;
    Some((solution, g))
}

/// The matrix that is singular on the curve: `A` (fold), or the state
/// block of `A` plus `2I`, i.e. `Φ + I` (flip).
fn defining_matrix(kind: CycleCurveKind, n: usize, jacobian: &Mat<f64>) -> Mat<f64> {
    match kind {
        CycleCurveKind::Fold => {
            let size = jacobian.nrows();
            Mat::from_fn(size, size, |i, j| jacobian[(i, j)])
        }
        CycleCurveKind::Flip => Mat::from_fn(n, n, |i, j| {
            jacobian[(i, j)] + if i == j { 2.0 } else { 0.0 }
        }),
    }
}

impl<'a, S: System + ?Sized> CycleCurve<'a, S> {
    /// Set up at a located point `(z, P)` of `inner` (Q taken from
    /// `inner.parameters[second]`): the borders are the null vectors there.
    /// Flip curves need single shooting.
    pub fn new(
        mut inner: PeriodicOrbitProblem<'a, S>,
        kind: CycleCurveKind,
        second: usize,
        fold: &[f64],
    ) -> Result<Self, ContError> {
        if kind == CycleCurveKind::Flip && inner.settings.segments != 1 {
            return Err(ContError::InvalidParams(
                "PD and BPC curves use single shooting (segments = 1)".into(),
            ));
        }
        let size = inner.equations();
        let mut residual = vec![0.0; size];
        let mut jacobian = Mat::zeros(size, size + 1);
        inner.evaluate(fold, &mut residual, &mut jacobian)?;
        let a = defining_matrix(kind, inner.dimension(), &jacobian);
        let size = a.nrows();
        // Two rounds of inverse iteration from a generic border converge
        // to the null vectors of a singular (or nearly singular) A.
        let mut b: Vec<f64> = (0..size).map(|k| 1.0 / (1.0 + k as f64)).collect();
        let mut c = b.clone();
        for _ in 0..3 {
            let parameter = fold[size];
            let (w, _) = bordered(&a, &b, &c, false).ok_or(ContError::Singular { parameter })?;
            let (v, _) = bordered(&a, &b, &c, true).ok_or(ContError::Singular { parameter })?;
            c = w.iter().map(|x| x / norm(&w)).collect();
            b = v.iter().map(|x| x / norm(&v)).collect();
        }
        Ok(Self {
            inner,
            kind,
            second,
            marks: Vec::new(),
            border_left: b,
            border_right: c,
            last: None,
        })
    }

    /// The unknowns at the start: the fold's `(z, P)` and Q.
    pub fn initial_guess(&self, fold: &[f64]) -> Vec<f64> {
        let mut y = fold.to_vec();
        y.push(self.inner.parameters[self.second]);
        y
    }

    /// Orbits exist above (+1) or below (−1) the fold in P at the last
    /// evaluated point; 0 when undecided.
    pub fn orbit_side(&self) -> f64 {
        match &self.last {
            Some(e) => {
                let side = -(e.quadratic * e.parameter_sensitivity).signum();
                if side.is_finite() && self.kind == CycleCurveKind::Fold {
                    side
                } else {
                    0.0
                }
            }
            None => 0.0,
        }
    }

    /// The fold's quadratic coefficient `vᵀ F_zz(w, w)` at the last point.
    pub fn quadratic_coefficient(&self) -> Option<f64> {
        self.last
            .as_ref()
            .map(|e| e.quadratic)
            .filter(|a| a.is_finite())
    }

    fn inner_at(
        &mut self,
        y_inner: &[f64],
        q: f64,
        residual: &mut [f64],
        jacobian: &mut Mat<f64>,
    ) -> Result<(), ContError> {
        self.inner.parameters[self.second] = q;
        self.inner.evaluate(y_inner, residual, jacobian)
    }
}

impl<S: System + ?Sized> ContinuationProblem for CycleCurve<'_, S> {
    fn equations(&self) -> usize {
        self.inner.equations() + 1
    }

    fn evaluate(
        &mut self,
        y: &[f64],
        residual: &mut [f64],
        jacobian: &mut Mat<f64>,
    ) -> Result<(), ContError> {
        let size = self.inner.equations();
        let n = self.inner.dimension();
        let q = y[size + 1];
        let y_inner = &y[..size + 1];
        let parameter = y[size];
        let singular = ContError::Singular { parameter };
        let mut r = vec![0.0; size];
        let mut ji = Mat::zeros(size, size + 1);

        // Along Q (before the centre, so the centre's segment maps remain).
        let hq = f64::EPSILON.cbrt() * (1.0 + q.abs());
        let mut r_q = [vec![0.0; size], vec![0.0; size]];
        let mut g_q = [0.0; 2];
        for (k, sign) in [1.0, -1.0].into_iter().enumerate() {
            self.inner_at(y_inner, q + sign * hq, &mut r, &mut ji)?;
            let a = defining_matrix(self.kind, n, &ji);
            g_q[k] = bordered(&a, &self.border_left, &self.border_right, false)
                .ok_or(singular.clone())?
                .1;
            r_q[k].copy_from_slice(&r);
        }

        // The centre.
        self.inner_at(y_inner, q, &mut r, &mut ji)?;
        let factors = self.inner.factors().to_vec();
        let a = defining_matrix(self.kind, n, &ji);
        let rows = a.nrows();
        let (w, g) =
            bordered(&a, &self.border_left, &self.border_right, false).ok_or(singular.clone())?;
        let (v, _) =
            bordered(&a, &self.border_left, &self.border_right, true).ok_or(singular.clone())?;

        // Along w: the gradient of g and the quadratic coefficient.
        // The step along w in the units of the defining matrix's unknowns
        // (states, and the period for folds): a fixed fraction of their
        // size, never of the parameter's.
        let scale = (0..rows)
            .map(|i| y_inner[i].abs().max(self.inner.system.typical_size(i % n)))
            .fold(0.0f64, f64::max);
        let h = 2e-4 * scale / norm(&w).max(1e-300);
        let mut r_w = [vec![0.0; size], vec![0.0; size]];
        let mut ji_w = [Mat::zeros(size, size + 1), Mat::zeros(size, size + 1)];
        for (k, sign) in [1.0, -1.0].into_iter().enumerate() {
            let shifted: Vec<f64> = (0..=size)
                .map(|i| y_inner[i] + if i < rows { sign * h * w[i] } else { 0.0 })
                .collect();
            let (rk, jk) = (&mut r_w[k], &mut ji_w[k]);
            self.inner.parameters[self.second] = q;
            self.inner.evaluate(&shifted, rk, jk)?;
        }
        let quadratic = match self.kind {
            CycleCurveKind::Fold => dot(
                &v,
                &(0..size)
                    .map(|i| (r_w[0][i] + r_w[1][i] - 2.0 * r[i]) / (h * h))
                    .collect::<Vec<_>>(),
            ),
            CycleCurveKind::Flip => f64::NAN,
        };

        residual[..size].copy_from_slice(&r);
        residual[size] = g;
        jacobian.fill(0.0);
        for i in 0..size {
            for j in 0..=size {
                jacobian[(i, j)] = ji[(i, j)];
            }
            jacobian[(i, size + 1)] = (r_q[0][i] - r_q[1][i]) / (2.0 * hq);
        }
        for j in 0..=size {
            let derivative: f64 = (0..rows)
                .map(|i| v[i] * (ji_w[0][(i, j)] - ji_w[1][(i, j)]))
                .sum::<f64>()
                / (2.0 * h);
            jacobian[(size, j)] = -derivative;
        }
        jacobian[(size, size + 1)] = (g_q[0] - g_q[1]) / (2.0 * hq);
        let parameter_sensitivity = (0..rows).map(|i| v[i] * ji[(i, size)]).sum();
        self.last = Some(Evaluation {
            left: v,
            right: w,
            quadratic,
            parameter_sensitivity,
            factors,
        });
        if residual.iter().any(|x| !x.is_finite()) {
            return Err(ContError::Evaluation(format!(
                "the fold system is not finite at P = {parameter}, Q = {q}"
            )));
        }
        Ok(())
    }

    fn analyse(
        &mut self,
        y: &[f64],
        _jacobian: &Mat<f64>,
        _tangent: &[f64],
    ) -> Result<PointAnalysis, ContError> {
        let last = self
            .last
            .as_ref()
            .ok_or_else(|| ContError::Evaluation("analysis before evaluation".into()))?;
        let spectrum = product_eigenvalues(&last.factors).unwrap_or_default();
        let q = y[y.len() - 1];
        let mut tests = Vec::new();
        if self.kind == CycleCurveKind::Fold {
            tests.push(TestValue {
                kind: SpecialKind::CuspOfCycles,
                value: last.quadratic,
            });
        }
        tests.extend(user_point_tests(&self.marks, q));
        Ok(PointAnalysis {
            stable: false,
            spectrum,
            accuracy: None,
            tests,
            reliable: self.kind == CycleCurveKind::Flip || last.quadratic.is_finite(),
        })
    }

    fn accept(&mut self, y: &[f64]) {
        let size = self.inner.equations();
        self.inner.parameters[self.second] = y[size + 1];
        self.inner.accept(&y[..size + 1]);
        if let Some(last) = &self.last {
            self.border_left = last.left.iter().map(|x| x / norm(&last.left)).collect();
            self.border_right = last.right.iter().map(|x| x / norm(&last.right)).collect();
        }
    }
}
