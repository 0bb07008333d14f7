//! Equilibria `f(x; p) = 0` as a continuation problem, with eigenvalues at
//! every point and the test functions for folds (LP), branch points (BP) and
//! Hopf points (HB).
//!
//! Test functions:
//! - LP: the parameter component of the unit tangent, `τ_p` (changes sign at a
//!   turning point of the branch);
//! - BP: the sign of `det [F_y; τᵀ]` (changes sign at a simple branch point,
//!   not at a fold);
//! - HB: the parity of the number of complex-conjugate pairs with positive real
//!   part, times the distance of the nearest pair from the axis; a candidate is confirmed only if the located point has a pair on the
//!   imaginary axis (two real eigenvalues colliding off the axis also change
//!   the parity);
//! - UZ: `p − mark` for each requested value of the parameter (a user point,
//!   a start for a branch in another parameter).

use super::driver::{
    user_point_tests, ContError, ContinuationProblem, CurveMeasures, PointAnalysis, SpecialData,
    SpecialKind, TestValue,
};
use crate::linalg::{determinant_sign, eigenpairs, eigenvalues, Complex};
use crate::numeric::difference;
use crate::system::{equilibrium_jacobian, System};
use faer::Mat;

/// `f(x; p) = 0` with `p` = parameter `index` of `parameters`.
pub struct EquilibriumProblem<'a, S: System + ?Sized> {
    /// The system whose equilibria are followed.
    pub system: &'a S,
    /// All parameter values; the continued one is overwritten from `y`.
    pub parameters: Vec<f64>,
    /// Index of the continued parameter.
    pub index: usize,
    /// Values of the continued parameter at which to report user points
    /// (UZ), in its units.
    pub marks: Vec<f64>,
    f_plus: Vec<f64>,
    f_minus: Vec<f64>,
}

impl<'a, S: System + ?Sized> EquilibriumProblem<'a, S> {
    /// Equilibria of `system` with parameters `parameters`, continued in parameter `index`.
    pub fn new(system: &'a S, parameters: Vec<f64>, index: usize) -> Self {
        let n = system.dimension();
        Self {
            system,
            parameters,
            index,
            marks: Vec::new(),
            f_plus: vec![0.0; n],
            f_minus: vec![0.0; n],
        }
    }

    /// The parameter vector at `y`.
    pub fn parameters_at(&self, y: &[f64]) -> Vec<f64> {
        let mut p = self.parameters.clone();
        p[self.index] = y[y.len() - 1];
        p
    }
}

/// Imaginary parts below this (relative to |λ|) count as a real eigenvalue.
const REAL_TOLERANCE: f64 = 1e-9;

fn is_complex(z: Complex) -> bool {
    z[1].abs() > REAL_TOLERANCE * (1.0 + z[0].hypot(z[1]))
}

impl<S: System + ?Sized> ContinuationProblem for EquilibriumProblem<'_, S> {
    fn equations(&self) -> usize {
        self.system.dimension()
    }

    fn admissible(&self, y: &[f64]) -> Result<(), String> {
        self.system.check_parameters(&self.parameters_at(y))
    }

    fn evaluate(
        &mut self,
        y: &[f64],
        residual: &mut [f64],
        jacobian: &mut Mat<f64>,
    ) -> Result<(), ContError> {
        let n = self.system.dimension();
        let x = &y[..n];
        let mut p = self.parameters_at(y);
        self.system.rhs(0.0, x, &p, residual);
        equilibrium_jacobian(
            self.system,
            0.0,
            x,
            &p,
            jacobian.as_mut().submatrix_mut(0, 0, n, n),
        );
        // ∂f/∂p by the central difference of the step rule (truncation
        // and rounding balance at about 1e-11 relative).
        let p0 = p[self.index];
        let mut column = vec![0.0; n];
        let (system, index) = (self.system, self.index);
        difference::central(
            p0,
            1.0,
            &mut self.f_plus,
            &mut self.f_minus,
            &mut column,
            |v, out| {
                p[index] = v;
                system.rhs(0.0, x, &p, out);
            },
        );
        for i in 0..n {
            jacobian[(i, n)] = column[i];
        }
        if residual.iter().any(|r| !r.is_finite()) {
            let cause = self
                .system
                .explain_non_finite(0.0, x, &self.parameters_at(y))
                .map(|c| format!(": {c}"))
                .unwrap_or_default();
            return Err(ContError::Evaluation(format!(
                "the right-hand side is not finite at parameter {}{cause}",
                y[n]
            )));
        }
        Ok(())
    }

    fn analyse(
        &mut self,
        y: &[f64],
        _last_iterate_jacobian: &Mat<f64>,
        tangent: &[f64],
    ) -> Result<PointAnalysis, ContError> {
        let n = self.system.dimension();
        // The eigenvalues and the Hopf data ([`Self::special_data`]) both
        // come from the Jacobian at the point itself, not at Newton's last
        // iterate: a vehicle's Jacobian jumps at its geometry tables' knots
        // (it holds second derivatives of C1 interpolants), and a record
        // whose eigenvalues came from one side of a knot and ω from the
        // other named a pair on the axis that was not the one crossing.
        let mut residual = vec![0.0; n];
        let mut jacobian = Mat::zeros(n, n + 1);
        self.evaluate(y, &mut residual, &mut jacobian)?;
        let jx = Mat::from_fn(n, n, |i, j| jacobian[(i, j)]);
        let spectrum = eigenvalues(&jx)
            .ok_or_else(|| ContError::Evaluation("the eigenvalue solver failed".into()))?;
        let stable = spectrum.iter().all(|z| z[0] < 0.0);
        let mut bordered = Mat::zeros(n + 1, n + 1);
        for i in 0..n {
            for j in 0..=n {
                bordered[(i, j)] = jacobian[(i, j)];
            }
        }
        for j in 0..=n {
            bordered[(n, j)] = tangent[j];
        }
        let unstable_pairs = spectrum
            .iter()
            .filter(|z| is_complex(**z) && z[1] > 0.0 && z[0] > 0.0)
            .count();
        let unstable_reals = spectrum
            .iter()
            .filter(|z| !is_complex(**z) && z[0] > 0.0)
            .count();
        // Parity times the distance of the nearest pair from the axis: its
        // sign flips when a pair crosses, and it passes through zero there,
        // so the locator converges superlinearly.
        let nearest_pair = spectrum
            .iter()
            .filter(|z| is_complex(**z))
            .map(|z| z[0].abs())
            .fold(f64::INFINITY, f64::min)
            .min(1.0);
        let mut tests = vec![
            TestValue {
                kind: SpecialKind::Fold,
                value: tangent[n],
            },
            TestValue {
                kind: SpecialKind::BranchPoint,
                value: determinant_sign(&bordered),
            },
            TestValue {
                kind: SpecialKind::Hopf,
                value: if unstable_pairs.is_multiple_of(2) {
                    nearest_pair
                } else {
                    -nearest_pair
                },
            },
        ];
        tests.extend(user_point_tests(&self.marks, y[n]));
        Ok(PointAnalysis {
            stable,
            spectrum,
            accuracy: None,
            tests,
            reliable: true,
            measures: CurveMeasures::None,
            spectrum_bound: None,
            unstable_count: Some((unstable_reals, unstable_pairs)),
        })
    }

    fn special_data(&mut self, kind: SpecialKind, y: &[f64]) -> SpecialData {
        if kind != SpecialKind::Hopf {
            return SpecialData::None;
        }
        let n = self.system.dimension();
        let p = self.parameters_at(y);
        match hopf_eigenvector(self.system, &y[..n], &p) {
            Some((omega, re, im)) => SpecialData::Hopf {
                omega,
                eigenvector_re: re,
                eigenvector_im: im,
            },
            None => SpecialData::None,
        }
    }

    fn confirm(&self, kind: SpecialKind, analysis: &PointAnalysis) -> bool {
        match kind {
            SpecialKind::Hopf => analysis
                .spectrum
                .iter()
                .any(|z| is_complex(*z) && z[0].abs() <= 1e-5 * z[1].abs().max(1.0)),
            _ => true,
        }
    }
}

/// The Hopf data at an equilibrium: the angular frequency `ω` of the pair
/// nearest the imaginary axis and its eigenvector `v = re + i·im`
/// (`J v = iω v`), rotated so that `re` is as long as possible and scaled so
/// that `|re| = 1`.
pub fn hopf_eigenvector<S: System + ?Sized>(
    system: &S,
    x: &[f64],
    p: &[f64],
) -> Option<(f64, Vec<f64>, Vec<f64>)> {
    let n = system.dimension();
    let mut jac = Mat::zeros(n, n);
    equilibrium_jacobian(system, 0.0, x, p, jac.as_mut());
    let pairs = eigenpairs(&jac)?;
    let (value, re, im) = pairs
        .into_iter()
        .filter(|(z, _, _)| is_complex(*z) && z[1] > 0.0)
        .min_by(|a, b| a.0[0].abs().total_cmp(&b.0[0].abs()))?;
    let (a, b, c) = (
        re.iter().map(|v| v * v).sum::<f64>(),
        im.iter().map(|v| v * v).sum::<f64>(),
        re.iter().zip(&im).map(|(u, v)| u * v).sum::<f64>(),
    );
    // Multiply by e^{iθ}: Re(e^{iθ} v) = cos θ re − sin θ im; its squared
    // length a cos²θ + b sin²θ − 2c sinθ cosθ is largest at this θ.
    let theta = 0.5 * (-2.0 * c).atan2(a - b);
    let (s, co) = theta.sin_cos();
    let mut new_re: Vec<f64> = re.iter().zip(&im).map(|(u, v)| co * u - s * v).collect();
    let mut new_im: Vec<f64> = re.iter().zip(&im).map(|(u, v)| s * u + co * v).collect();
    let length = new_re.iter().map(|v| v * v).sum::<f64>().sqrt();
    new_re.iter_mut().for_each(|v| *v /= length);
    new_im.iter_mut().for_each(|v| *v /= length);
    Some((value[1], new_re, new_im))
}
