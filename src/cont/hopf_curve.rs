//! Hopf points followed in two parameters (the linear critical speed
//! against a second parameter): the standard augmented system
//!
//! `f(x; P, Q) = 0`, `J a + ω b = 0`, `J b − ω a = 0`,
//! `â·a + b̂·b = 1`, `â·b − b̂·a = 0`
//!
//! in `(x, a, b, ω, P, Q)`, where `a + ib` is the critical eigenvector
//! (`J(a + ib) = iω(a + ib)`) and `â + ib̂` its value at the previous point
//! (the last two rows fix its length and phase). Along the curve the first
//! Lyapunov coefficient is the test function of Bautin (generalised Hopf,
//! GH) points, where the Hopf point turns from sub- to supercritical.

use super::driver::{
    user_point_tests, ContError, ContinuationProblem, CurveMeasures, PointAnalysis, SpecialKind,
    TestValue,
};
use super::hopf_normal_form::first_lyapunov_coefficient;
use crate::numeric::difference;
use crate::system::{equilibrium_jacobian, System};
use faer::Mat;
use faer::MatMut;

/// The Hopf curve of `system` in parameters `first` (P) and `second` (Q).
/// Unknowns `y = (x, a, b, ω, P, Q)`: `3n + 3` components, Q last.
pub struct HopfCurveProblem<'a, S: System + ?Sized> {
    /// The system whose Hopf points are followed.
    pub system: &'a S,
    /// All parameter values; the two continued ones are unknowns.
    pub parameters: Vec<f64>,
    /// Index of the first continued parameter.
    pub first: usize,
    /// Index of the second continued parameter.
    pub second: usize,
    reference_re: Vec<f64>,
    reference_im: Vec<f64>,
    /// Values of Q at which to report user points (UZ).
    pub marks: Vec<f64>,
    /// First Lyapunov coefficient at the last analysed point.
    pub last_lyapunov: Option<f64>,
}

// By hand: a derive would ask `S: Clone`, and `S` is usually `dyn System`.
impl<S: System + ?Sized> Clone for HopfCurveProblem<'_, S> {
    fn clone(&self) -> Self {
        Self {
            system: self.system,
            parameters: self.parameters.clone(),
            first: self.first,
            second: self.second,
            reference_re: self.reference_re.clone(),
            reference_im: self.reference_im.clone(),
            marks: self.marks.clone(),
            last_lyapunov: self.last_lyapunov,
        }
    }
}

impl<'a, S: System + ?Sized> HopfCurveProblem<'a, S> {
    /// Start from a Hopf point with eigenvector `re + i·im` (`J v = iω v`).
    pub fn new(
        system: &'a S,
        parameters: Vec<f64>,
        first: usize,
        second: usize,
        re: &[f64],
        im: &[f64],
    ) -> Self {
        let length = re.iter().chain(im).map(|v| v * v).sum::<f64>().sqrt();
        Self {
            system,
            parameters,
            first,
            second,
            reference_re: re.iter().map(|v| v / length).collect(),
            reference_im: im.iter().map(|v| v / length).collect(),
            marks: Vec::new(),
            last_lyapunov: None,
        }
    }

    /// The starting unknowns for the Hopf point `x` with frequency `omega`.
    pub fn initial_guess(&self, x: &[f64], omega: f64) -> Vec<f64> {
        let mut y = x.to_vec();
        y.extend_from_slice(&self.reference_re);
        y.extend_from_slice(&self.reference_im);
        y.push(omega);
        y.push(self.parameters[self.first]);
        y.push(self.parameters[self.second]);
        y
    }

    /// All parameter values at `y`.
    pub fn parameters_at(&self, y: &[f64]) -> Vec<f64> {
        let mut p = self.parameters.clone();
        let k = y.len();
        p[self.first] = y[k - 2];
        p[self.second] = y[k - 1];
        p
    }

    /// `∂G/∂p_k` at `y` for any parameter `k` (one of the two continued
    /// ones or a fixed one), by the central difference of the residual: two
    /// evaluations of `f` and `J`. What the sensitivities of a Hopf point
    /// need per parameter.
    pub fn parameter_column(&self, y: &[f64], k: usize) -> Vec<f64> {
        let m = self.equations();
        let slot = if k == self.first {
            Some(y.len() - 2)
        } else if k == self.second {
            Some(y.len() - 1)
        } else {
            None
        };
        let centre = slot.map_or(self.parameters[k], |s| y[s]);
        let mut shifted = self.clone();
        let mut at = y.to_vec();
        let (mut plus, mut minus, mut column) = (vec![0.0; m], vec![0.0; m], vec![0.0; m]);
        difference::central(centre, 1.0, &mut plus, &mut minus, &mut column, |v, out| {
            match slot {
                Some(s) => at[s] = v,
                None => shifted.parameters[k] = v,
            }
            shifted.residual_at(&at, out);
        });
        column
    }

    fn residual_at(&self, y: &[f64], out: &mut [f64]) {
        let n = self.system.dimension();
        let (x, a, b, omega) = (&y[..n], &y[n..2 * n], &y[2 * n..3 * n], y[3 * n]);
        let p = self.parameters_at(y);
        self.system.rhs(0.0, x, &p, &mut out[..n]);
        let mut jac = vec![0.0; n * n];
        let rows = MatMut::from_row_major_slice_mut(&mut jac, n, n);
        equilibrium_jacobian(self.system, 0.0, x, &p, rows);
        for i in 0..n {
            let (mut ja, mut jb) = (0.0, 0.0);
            for j in 0..n {
                ja += jac[i * n + j] * a[j];
                jb += jac[i * n + j] * b[j];
            }
            out[n + i] = ja + omega * b[i];
            out[2 * n + i] = jb - omega * a[i];
        }
        let dot = |u: &[f64], v: &[f64]| u.iter().zip(v).map(|(s, t)| s * t).sum::<f64>();
        out[3 * n] = dot(&self.reference_re, a) + dot(&self.reference_im, b) - 1.0;
        out[3 * n + 1] = dot(&self.reference_re, b) - dot(&self.reference_im, a);
    }
}

impl<S: System + ?Sized> ContinuationProblem for HopfCurveProblem<'_, S> {
    fn equations(&self) -> usize {
        3 * self.system.dimension() + 2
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
        let m = self.equations();
        self.residual_at(y, residual);
        if residual.iter().any(|r| !r.is_finite()) {
            return Err(ContError::Evaluation(format!(
                "the Hopf system is not finite at {:?}",
                &y[m - 1..]
            )));
        }
        // The rows are linear in (a, b, ω): exact columns. x, P, Q: central
        // differences of the residual (it holds f and J, which are exact).
        let p = self.parameters_at(y);
        let mut jac = vec![0.0; n * n];
        let rows = MatMut::from_row_major_slice_mut(&mut jac, n, n);
        equilibrium_jacobian(self.system, 0.0, &y[..n], &p, rows);
        for i in 0..m {
            for j in 0..=m {
                jacobian[(i, j)] = 0.0;
            }
        }
        for i in 0..n {
            for j in 0..n {
                jacobian[(n + i, n + j)] = jac[i * n + j];
                jacobian[(2 * n + i, 2 * n + j)] = jac[i * n + j];
            }
            jacobian[(n + i, 2 * n + i)] += y[3 * n];
            jacobian[(2 * n + i, n + i)] -= y[3 * n];
            jacobian[(n + i, 3 * n)] = y[2 * n + i];
            jacobian[(2 * n + i, 3 * n)] = -y[n + i];
        }
        for j in 0..n {
            jacobian[(3 * n, n + j)] = self.reference_re[j];
            jacobian[(3 * n, 2 * n + j)] = self.reference_im[j];
            jacobian[(3 * n + 1, n + j)] = -self.reference_im[j];
            jacobian[(3 * n + 1, 2 * n + j)] = self.reference_re[j];
        }
        let mut plus = vec![0.0; m];
        let mut minus = vec![0.0; m];
        let columns: Vec<usize> = (0..n).chain([m - 1, m]).collect();
        let mut shifted = y.to_vec();
        let mut column = vec![0.0; m];
        for &j in &columns {
            let centre = y[j];
            difference::central(centre, 1.0, &mut plus, &mut minus, &mut column, |v, out| {
                shifted[j] = v;
                self.residual_at(&shifted, out);
            });
            shifted[j] = centre;
            for i in 0..m {
                jacobian[(i, j)] = column[i];
            }
        }
        Ok(())
    }

    fn analyse(
        &mut self,
        y: &[f64],
        _jacobian: &Mat<f64>,
        _tangent: &[f64],
    ) -> Result<PointAnalysis, ContError> {
        let n = self.system.dimension();
        let p = self.parameters_at(y);
        let omega = y[3 * n];
        let l1 = first_lyapunov_coefficient(self.system, &y[..n], &p, omega);
        self.last_lyapunov = l1;
        let mut tests = vec![TestValue {
            kind: SpecialKind::Bautin,
            value: l1.unwrap_or(f64::NAN),
        }];
        let q = y[y.len() - 1];
        tests.extend(user_point_tests(&self.marks, q));
        Ok(PointAnalysis {
            stable: l1.is_some_and(|l| l < 0.0),
            spectrum: vec![[0.0, omega]],
            accuracy: None,
            tests,
            reliable: l1.is_some() && omega > 0.0,
            measures: CurveMeasures::Hopf { first_lyapunov: l1 },
            spectrum_bound: None,
            unstable_count: None,
        })
    }

    fn parameter_unknowns(&self) -> usize {
        2
    }

    fn accept(&mut self, y: &[f64]) {
        let n = self.system.dimension();
        let (a, b) = (&y[n..2 * n], &y[2 * n..3 * n]);
        let length = a.iter().chain(b).map(|v| v * v).sum::<f64>().sqrt();
        self.reference_re = a.iter().map(|v| v / length).collect();
        self.reference_im = b.iter().map(|v| v / length).collect();
    }
}
