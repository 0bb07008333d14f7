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
//!
//! Symmetry-breaking of a spatially symmetric orbit (S x(t) = x(t)): the
//! defining matrix is `Qᵀ (M − I) Q` with Q an orthonormal basis of the
//! antisymmetric subspace; its null vectors lift to the state space by Q, and
//! the gradient is the same difference along the lifted `w`.
//!
//! Neimark–Sacker curves (single shooting): with κ = cos θ of the pair
//! e^{±iθ} as one more unknown, `A(κ) = Φ² − 2κΦ + I` has a two-dimensional
//! null space at the NS point. Bordered by two vectors on each side,
//! `[A B; Cᵀ 0] [W; G] = [0; I₂]`, the 2×2 block `G` vanishes there; the
//! curve imposes `g₁₁ = g₂₁ = 0` (two conditions, one more unknown κ; g₁₁
//! and g₂₂ would be one condition twice, as A acts on the pair as a scaled
//! rotation). Their gradients `−v_kᵀ A_y w₁` need `∂Φ` along `w₁` and
//! `Φ w₁`, each one central difference of the shooting Jacobian (four extra
//! shootings); `∂g/∂κ = 2 v_kᵀ Φ w₁` is exact.

use super::driver::{
    user_point_tests, ContError, ContinuationProblem, CurveMeasures, PointAnalysis, SpecialKind,
    TestValue,
};
use super::floquet::product_eigenvalues;
use super::periodic::{PeriodicOrbitProblem, COLLAPSED_ORBIT};
use crate::linalg::{dot, norm, solve};
use crate::numeric::difference;
use crate::system::System;
use faer::Mat;

/// Which singularity a cycle curve follows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CycleCurveKind {
    /// Fold of cycles: `A` singular.
    Fold,
    /// Multiplier −1 of the shooting map (PD of `M`, BPC of `H`).
    Flip,
    /// A complex pair e^{±iθ} of the shooting map (NS); unknowns gain κ = cos θ.
    NeimarkSacker,
    /// Multiplier +1 of `M` on the antisymmetric subspace of an orbit that
    /// a spatial symmetry fixes (BPC of a spatially symmetric orbit).
    AntisymmetricBranch,
}

/// A curve of cycle bifurcations in parameters P (the inner problem's) and
/// Q. Unknowns `y = (z, P, Q)`, Q last.
pub struct CycleCurve<'a, S: System + ?Sized> {
    /// The periodic-orbit problem extended by the second parameter.
    pub inner: PeriodicOrbitProblem<'a, S>,
    /// Which bifurcation of cycles the curve follows.
    pub kind: CycleCurveKind,
    /// Index of Q in the parameter vector.
    pub second: usize,
    /// Values of Q at which to report user points (UZ).
    pub marks: Vec<f64>,
    border_left: Vec<f64>,
    border_right: Vec<f64>,
    last: Option<Evaluation>,
    /// NS curves: two left and two right borders, and the last evaluation's
    /// null vectors.
    pair_left: [Vec<f64>; 2],
    pair_right: [Vec<f64>; 2],
    last_pair: Option<PairEvaluation>,
    /// NS curves: κ = cos θ at the start.
    kappa: f64,
    /// Fold curves: the orbit size at the last accepted point (the scale
    /// of the Bautin test).
    accepted_size: f64,
}

// By hand: a derive would ask `S: Clone`, and `S` is usually `dyn System`.
impl<S: System + ?Sized> Clone for CycleCurve<'_, S> {
    fn clone(&self) -> Self {
        Self {
            inner: self.inner.clone(),
            kind: self.kind,
            second: self.second,
            marks: self.marks.clone(),
            border_left: self.border_left.clone(),
            border_right: self.border_right.clone(),
            last: self.last.clone(),
            pair_left: self.pair_left.clone(),
            pair_right: self.pair_right.clone(),
            last_pair: self.last_pair.clone(),
            kappa: self.kappa,
            accepted_size: self.accepted_size,
        }
    }
}

/// What one NS evaluation leaves: the left and right null-vector pairs
/// (the next borders) and the centre's segment maps.
#[derive(Clone)]
struct PairEvaluation {
    left: VectorPair,
    right: VectorPair,
    factors: Vec<Mat<f64>>,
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

/// The matrix that is singular on the curve: `A` (fold), the state block of
/// `A` plus `2I`, i.e. `Φ + I` (flip), or `Qᵀ (Φ − I) Q` on the
/// antisymmetric subspace with basis `basis`. NS curves use [`pair_matrix`]
/// instead, which needs κ.
fn defining_matrix(
    kind: CycleCurveKind,
    n: usize,
    jacobian: &Mat<f64>,
    basis: Option<&Mat<f64>>,
) -> Mat<f64> {
    if let (CycleCurveKind::AntisymmetricBranch, Some(q)) = (kind, basis) {
        let block = Mat::from_fn(n, n, |i, j| jacobian[(i, j)]);
        return q.transpose() * &block * q;
    }
    match kind {
        CycleCurveKind::Fold => {
            let size = jacobian.nrows();
            Mat::from_fn(size, size, |i, j| jacobian[(i, j)])
        }
        CycleCurveKind::Flip
        | CycleCurveKind::NeimarkSacker
        | CycleCurveKind::AntisymmetricBranch => Mat::from_fn(n, n, |i, j| {
            jacobian[(i, j)] + if i == j { 2.0 } else { 0.0 }
        }),
    }
}

/// Two vectors: a pair of null vectors or borders.
type VectorPair = [Vec<f64>; 2];

/// `Φ` (the shooting map's state Jacobian) from the shooting Jacobian's
/// state block `Φ − I`.
fn state_map(n: usize, jacobian: &Mat<f64>) -> Mat<f64> {
    Mat::from_fn(n, n, |i, j| {
        jacobian[(i, j)] + if i == j { 1.0 } else { 0.0 }
    })
}

/// `Φ² − 2κΦ + I`: singular with a two-dimensional null space where Φ has
/// the pair e^{±iθ}, κ = cos θ.
fn pair_matrix(phi: &Mat<f64>, kappa: f64) -> Mat<f64> {
    let n = phi.nrows();
    let square = phi * phi;
    Mat::from_fn(n, n, |i, j| {
        square[(i, j)] - 2.0 * kappa * phi[(i, j)] + if i == j { 1.0 } else { 0.0 }
    })
}

/// The doubly bordered system `[A B; Cᵀ 0] [W; G] = [0; I₂]` (with
/// `transpose`, `[Aᵀ C; Bᵀ 0]`): the two columns of `W` and `G`.
fn bordered_pair(
    a: &Mat<f64>,
    b: &[Vec<f64>; 2],
    c: &[Vec<f64>; 2],
    transpose: bool,
) -> Option<(VectorPair, [[f64; 2]; 2])> {
    let n = a.nrows();
    let (b, c) = if transpose { (c, b) } else { (b, c) };
    let m = Mat::from_fn(n + 2, n + 2, |i, j| match (i < n, j < n) {
        (true, true) => {
            if transpose {
                a[(j, i)]
            } else {
                a[(i, j)]
            }
        }
        (true, false) => b[j - n][i],
        (false, true) => c[i - n][j],
        (false, false) => 0.0,
    });
    let mut columns: [Vec<f64>; 2] = Default::default();
    let mut g = [[0.0; 2]; 2];
    for k in 0..2 {
        let mut rhs = vec![0.0; n + 2];
        rhs[n + k] = 1.0;
        let solution = solve(&m, &rhs)?;
        g[0][k] = solution[n];
        g[1][k] = solution[n + 1];
        columns[k] = solution[..n].to_vec();
    }
    Some((columns, g))
}

/// Two vectors made orthonormal (Gram–Schmidt).
fn orthonormal(pair: &[Vec<f64>; 2]) -> [Vec<f64>; 2] {
    let first: Vec<f64> = pair[0].iter().map(|x| x / norm(&pair[0])).collect();
    let projection = dot(&pair[1], &first);
    let second: Vec<f64> = pair[1]
        .iter()
        .zip(&first)
        .map(|(x, f)| x - projection * f)
        .collect();
    let length = norm(&second);
    [first, second.iter().map(|x| x / length).collect()]
}

fn multiply(a: &Mat<f64>, x: &[f64], transpose: bool) -> Vec<f64> {
    let n = a.nrows();
    (0..n)
        .map(|i| {
            (0..n)
                .map(|j| if transpose { a[(j, i)] } else { a[(i, j)] } * x[j])
                .sum()
        })
        .collect()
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
        if kind != CycleCurveKind::Fold && inner.settings.segments != 1 {
            return Err(ContError::InvalidParams(
                "PD, BPC and NS curves use single shooting (segments = 1)".into(),
            ));
        }
        let size = inner.equations();
        let mut residual = vec![0.0; size];
        let mut jacobian = Mat::zeros(size, size + 1);
        inner.evaluate(fold, &mut residual, &mut jacobian)?;
        if kind == CycleCurveKind::NeimarkSacker {
            return Self::new_pair(inner, second, fold, &jacobian);
        }
        if kind == CycleCurveKind::AntisymmetricBranch && inner.antisymmetric_subspace().is_none() {
            return Err(ContError::InvalidParams(
                "a BPC curve of a spatially symmetric orbit needs the orbit in the fixed space of the symmetry".into(),
            ));
        }
        let a = defining_matrix(
            kind,
            inner.dimension(),
            &jacobian,
            inner.antisymmetric_subspace(),
        );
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
            pair_left: Default::default(),
            pair_right: Default::default(),
            last_pair: None,
            kappa: f64::NAN,
            accepted_size: f64::NAN,
        })
    }

    /// The NS start: κ from the multiplier pair nearest the unit circle,
    /// the borders from inverse iteration on `A(κ)`.
    fn new_pair(
        inner: PeriodicOrbitProblem<'a, S>,
        second: usize,
        start: &[f64],
        jacobian: &Mat<f64>,
    ) -> Result<Self, ContError> {
        let n = inner.dimension();
        let parameter = start[inner.equations()];
        let spectrum = product_eigenvalues(inner.factors()).unwrap_or_default();
        let pair = spectrum
            .iter()
            .filter(|z| z[1] > 1e-8)
            .min_by(|a, b| {
                let distance = |z: &&[f64; 2]| (z[0].hypot(z[1]) - 1.0).abs();
                distance(a).total_cmp(&distance(b))
            })
            .ok_or_else(|| {
                ContError::InvalidParams(format!(
                    "the orbit at {parameter} has no complex multiplier pair, so it is not an NS point"
                ))
            })?;
        let kappa = pair[0] / pair[0].hypot(pair[1]);
        let a = pair_matrix(&state_map(n, jacobian), kappa);
        let mut b: [Vec<f64>; 2] = [
            (0..n).map(|k| 1.0 / (1.0 + k as f64)).collect(),
            (0..n)
                .map(|k| if k % 2 == 0 { 1.0 } else { -1.0 } / (2.0 + k as f64))
                .collect(),
        ];
        let mut c = b.clone();
        for _ in 0..3 {
            let (w, _) =
                bordered_pair(&a, &b, &c, false).ok_or(ContError::Singular { parameter })?;
            let (v, _) =
                bordered_pair(&a, &b, &c, true).ok_or(ContError::Singular { parameter })?;
            c = orthonormal(&w);
            b = orthonormal(&v);
        }
        Ok(Self {
            inner,
            kind: CycleCurveKind::NeimarkSacker,
            second,
            marks: Vec::new(),
            border_left: Vec::new(),
            border_right: Vec::new(),
            last: None,
            pair_left: b,
            pair_right: c,
            last_pair: None,
            kappa,
            accepted_size: f64::NAN,
        })
    }

    /// The unknowns at the start: the fold's `(z, P)`, κ for NS curves, and Q.
    pub fn initial_guess(&self, fold: &[f64]) -> Vec<f64> {
        let mut y = fold.to_vec();
        if self.kind == CycleCurveKind::NeimarkSacker {
            y.push(self.kappa);
        }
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

    /// What the curve file records at the last evaluated point.
    fn measures(&self) -> CurveMeasures {
        CurveMeasures::Cycle {
            quadratic_coefficient: self.quadratic_coefficient(),
            orbit_side: self.orbit_side(),
        }
    }

    /// The fold's quadratic coefficient `vᵀ F_zz(w, w)` at the last point.
    pub fn quadratic_coefficient(&self) -> Option<f64> {
        self.last
            .as_ref()
            .map(|e| e.quadratic)
            .filter(|a| a.is_finite())
    }

    /// The NS system: shooting equations, `g₁₁ = g₂₁ = 0`; unknowns
    /// `(z, P, κ, Q)`.
    fn evaluate_pair(
        &mut self,
        y: &[f64],
        residual: &mut [f64],
        jacobian: &mut Mat<f64>,
    ) -> Result<(), ContError> {
        let size = self.inner.equations();
        let n = self.inner.dimension();
        let (kappa, q) = (y[size + 1], y[size + 2]);
        let y_inner = &y[..size + 1];
        let parameter = y[size];
        let singular = ContError::Singular { parameter };
        let mut r = vec![0.0; size];
        let mut ji = Mat::zeros(size, size + 1);
        // In the null space's own basis A acts on the pair as a rotation
        // scaled, [[a, −b], [b, a]] (or its reflection), and so does G with
        // orthonormal borders: g₁₁ and g₂₂ are the same condition. g₁₁ and
        // g₂₁ are a and b, independent.
        let conditions = |g: [[f64; 2]; 2]| [g[0][0], g[1][0]];

        // Along Q first (the centre's segment maps must remain).
        let (q_plus, q_minus, q_width) = difference::points(q, 1.0);
        let mut g_q = [[0.0; 2]; 2];
        let mut r_q = [vec![0.0; size], vec![0.0; size]];
        for (k, at) in [q_plus, q_minus].into_iter().enumerate() {
            self.inner_at(y_inner, at, &mut r, &mut ji)?;
            let a = pair_matrix(&state_map(n, &ji), kappa);
            let (_, g) = bordered_pair(&a, &self.pair_left, &self.pair_right, false)
                .ok_or(singular.clone())?;
            g_q[k] = conditions(g);
            r_q[k].copy_from_slice(&r);
        }

        // The centre.
        self.inner_at(y_inner, q, &mut r, &mut ji)?;
        let phi = state_map(n, &ji);
        let a = pair_matrix(&phi, kappa);
        let (w, g) =
            bordered_pair(&a, &self.pair_left, &self.pair_right, false).ok_or(singular.clone())?;
        let (v, _) =
            bordered_pair(&a, &self.pair_left, &self.pair_right, true).ok_or(singular.clone())?;
        let factors = self.inner.factors().to_vec();

        // a · ∂_j(Φ) u for the directions u: one central difference of the
        // shooting Jacobian along u per direction.
        let scale = (0..n)
            .map(|i| y_inner[i].abs().max(self.inner.system.typical_size(i)))
            .fold(0.0f64, f64::max);
        let mut along = |u: &[f64], lefts: &[&[f64]]| -> Result<Vec<Vec<f64>>, ContError> {
            let h = 2e-4 * scale / norm(u).max(1e-300);
            let mut shifted_jacobians = [Mat::zeros(size, size + 1), Mat::zeros(size, size + 1)];
            let mut scratch = vec![0.0; size];
            for (k, sign) in [1.0, -1.0].into_iter().enumerate() {
                let shifted: Vec<f64> = (0..=size)
                    .map(|i| y_inner[i] + if i < n { sign * h * u[i] } else { 0.0 })
                    .collect();
                self.inner.parameters[self.second] = q;
                self.inner
                    .evaluate(&shifted, &mut scratch, &mut shifted_jacobians[k])?;
            }
            Ok(lefts
                .iter()
                .map(|left| {
                    (0..=size)
                        .map(|j| {
                            (0..n)
                                .map(|i| {
                                    left[i]
                                        * (shifted_jacobians[0][(i, j)]
                                            - shifted_jacobians[1][(i, j)])
                                })
                                .sum::<f64>()
                                / (2.0 * h)
                        })
                        .collect()
                })
                .collect())
        };
        // ∂g_k1 = −v_kᵀ A_y w₁ = −[v_k ∂Φ (Φw₁) + (Φᵀv_k) ∂Φ w₁ − 2κ v_k ∂Φ w₁]
        // for k = 1, 2: differences along w₁ and Φw₁ only.
        let phi_w = multiply(&phi, &w[0], false);
        let phi_t_v = [multiply(&phi, &v[0], true), multiply(&phi, &v[1], true)];
        let on_w = along(&w[0], &[&phi_t_v[0], &phi_t_v[1], &v[0], &v[1]])?;
        let on_phi_w = along(&phi_w, &[&v[0], &v[1]])?;
        let mut gradients = [vec![0.0; size + 1], vec![0.0; size + 1]];
        let mut kappa_derivative = [0.0; 2];
        for k in 0..2 {
            for j in 0..=size {
                gradients[k][j] = -(on_phi_w[k][j] + on_w[k][j] - 2.0 * kappa * on_w[2 + k][j]);
            }
            kappa_derivative[k] = 2.0 * dot(&v[k], &phi_w);
        }

        residual[..size].copy_from_slice(&r);
        let g = conditions(g);
        residual[size] = g[0];
        residual[size + 1] = g[1];
        jacobian.fill(0.0);
        for i in 0..size {
            for j in 0..=size {
                jacobian[(i, j)] = ji[(i, j)];
            }
            jacobian[(i, size + 2)] = (r_q[0][i] - r_q[1][i]) / q_width;
        }
        for k in 0..2 {
            for j in 0..=size {
                jacobian[(size + k, j)] = gradients[k][j];
            }
            jacobian[(size + k, size + 1)] = kappa_derivative[k];
            jacobian[(size + k, size + 2)] = (g_q[0][k] - g_q[1][k]) / q_width;
        }
        self.last_pair = Some(PairEvaluation {
            left: v,
            right: w,
            factors,
        });
        if residual.iter().any(|x| !x.is_finite()) {
            return Err(ContError::Evaluation(format!(
                "the NS system is not finite at P = {parameter}, Q = {q}"
            )));
        }
        Ok(())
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
        self.inner.equations()
            + if self.kind == CycleCurveKind::NeimarkSacker {
                2
            } else {
                1
            }
    }

    /// `y` is the fold's `(z, P)`, κ on NS curves, then Q.
    fn admissible(&self, y: &[f64]) -> Result<(), String> {
        let mut p = self.inner.parameters.clone();
        p[self.inner.index] = y[self.inner.equations()];
        p[self.second] = y[y.len() - 1];
        self.inner.system.check_parameters(&p)
    }

    fn evaluate(
        &mut self,
        y: &[f64],
        residual: &mut [f64],
        jacobian: &mut Mat<f64>,
    ) -> Result<(), ContError> {
        if self.kind == CycleCurveKind::NeimarkSacker {
            return self.evaluate_pair(y, residual, jacobian);
        }
        let size = self.inner.equations();
        let n = self.inner.dimension();
        let q = y[size + 1];
        let y_inner = &y[..size + 1];
        let parameter = y[size];
        let singular = ContError::Singular { parameter };
        let mut r = vec![0.0; size];
        let mut ji = Mat::zeros(size, size + 1);

        // Along Q (before the centre, so the centre's segment maps remain).
        let (q_plus, q_minus, q_width) = difference::points(q, 1.0);
        let mut r_q = [vec![0.0; size], vec![0.0; size]];
        let mut g_q = [0.0; 2];
        for (k, at) in [q_plus, q_minus].into_iter().enumerate() {
            self.inner_at(y_inner, at, &mut r, &mut ji)?;
            let a = defining_matrix(self.kind, n, &ji, self.inner.antisymmetric_subspace());
            g_q[k] = bordered(&a, &self.border_left, &self.border_right, false)
                .ok_or(singular.clone())?
                .1;
            r_q[k].copy_from_slice(&r);
        }

        // The centre.
        self.inner_at(y_inner, q, &mut r, &mut ji)?;
        let factors = self.inner.factors().to_vec();
        let a = defining_matrix(self.kind, n, &ji, self.inner.antisymmetric_subspace());
        let (w_sub, g) =
            bordered(&a, &self.border_left, &self.border_right, false).ok_or(singular.clone())?;
        let (v_sub, _) =
            bordered(&a, &self.border_left, &self.border_right, true).ok_or(singular.clone())?;
        // Null vectors in the unknowns' coordinates (lifted from the
        // antisymmetric subspace by Q where the curve lives there).
        let (w, v) = match (self.kind, self.inner.antisymmetric_subspace()) {
            (CycleCurveKind::AntisymmetricBranch, Some(q)) => {
                let lift = |x: &[f64]| -> Vec<f64> {
                    (0..n)
                        .map(|i| (0..q.ncols()).map(|k| q[(i, k)] * x[k]).sum())
                        .collect()
                };
                (lift(&w_sub), lift(&v_sub))
            }
            _ => (w_sub.clone(), v_sub.clone()),
        };
        let rows = w.len();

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
            _ => f64::NAN,
        };

        residual[..size].copy_from_slice(&r);
        residual[size] = g;
        jacobian.fill(0.0);
        for i in 0..size {
            for j in 0..=size {
                jacobian[(i, j)] = ji[(i, j)];
            }
            jacobian[(i, size + 1)] = (r_q[0][i] - r_q[1][i]) / q_width;
        }
        for j in 0..=size {
            let derivative: f64 = (0..rows)
                .map(|i| v[i] * (ji_w[0][(i, j)] - ji_w[1][(i, j)]))
                .sum::<f64>()
                / (2.0 * h);
            jacobian[(size, j)] = -derivative;
        }
        jacobian[(size, size + 1)] = (g_q[0] - g_q[1]) / q_width;
        let parameter_sensitivity = (0..rows).map(|i| v[i] * ji[(i, size)]).sum();
        self.last = Some(Evaluation {
            left: v_sub,
            right: w_sub,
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
        let q = y[y.len() - 1];
        if let Some(last) = self.last_pair.as_ref() {
            return Ok(PointAnalysis {
                stable: false,
                spectrum: product_eigenvalues(&last.factors).unwrap_or_default(),
                accuracy: None,
                tests: user_point_tests(&self.marks, q).collect(),
                reliable: true,
                measures: self.measures(),
                spectrum_bound: None,
                unstable_count: None,
            });
        }
        let last = self
            .last
            .as_ref()
            .ok_or_else(|| ContError::Evaluation("analysis before evaluation".into()))?;
        let spectrum = product_eigenvalues(&last.factors).unwrap_or_default();
        let mut tests = Vec::new();
        if self.kind == CycleCurveKind::Fold {
            tests.push(TestValue {
                kind: SpecialKind::CuspOfCycles,
                value: last.quadratic,
            });
            // Bautin (GH): the orbits shrink to zero amplitude on the Hopf
            // curve; the signed size changes sign as the curve runs through
            // it with the phase mirrored.
            tests.push(TestValue {
                kind: SpecialKind::Bautin,
                value: self.inner.signed_orbit_size(&y[..y.len() - 1]),
            });
        }
        tests.extend(user_point_tests(&self.marks, q));
        Ok(PointAnalysis {
            stable: false,
            spectrum,
            accuracy: None,
            tests,
            reliable: self.kind != CycleCurveKind::Fold || last.quadratic.is_finite(),
            measures: self.measures(),
            spectrum_bound: None,
            unstable_count: None,
        })
    }

    fn parameter_unknowns(&self) -> usize {
        2
    }

    /// A Bautin candidate is one where the orbit has collapsed: far smaller
    /// than at the last accepted point (not a sign flip from the orbit's
    /// start sliding round it in one step).
    fn confirm(&self, kind: SpecialKind, analysis: &PointAnalysis) -> bool {
        if kind != SpecialKind::Bautin {
            return true;
        }
        let size = analysis
            .tests
            .iter()
            .find(|t| t.kind == SpecialKind::Bautin)
            .map_or(f64::INFINITY, |t| t.value.abs());
        size < COLLAPSED_ORBIT * self.accepted_size.abs()
    }

    /// Beyond a Bautin point the fold curve retraces itself with the
    /// orbit's phase mirrored.
    fn ends_at(&self, kind: SpecialKind) -> bool {
        kind == SpecialKind::Bautin
    }

    /// The inner problem moves its phase condition to the accepted orbit:
    /// bring the orbit's part of the tangent into that frame, as a branch
    /// of orbits does ([`PeriodicOrbitProblem`]'s realignment).
    fn realign_tangent(&self, y: &[f64], tangent: &mut [f64]) -> bool {
        let size = self.inner.equations();
        self.inner
            .realign_tangent(&y[..size + 1], &mut tangent[..size + 1])
    }

    fn accept(&mut self, y: &[f64]) {
        let size = self.inner.equations();
        self.inner.parameters[self.second] = y[y.len() - 1];
        self.inner.accept(&y[..size + 1]);
        if self.kind == CycleCurveKind::Fold {
            self.accepted_size = self.inner.signed_orbit_size(&y[..size + 1]);
        }
        if let Some(last) = &self.last_pair {
            self.pair_left = orthonormal(&last.left);
            self.pair_right = orthonormal(&last.right);
        }
        if let Some(last) = &self.last {
            self.border_left = last.left.iter().map(|x| x / norm(&last.left)).collect();
            self.border_right = last.right.iter().map(|x| x / norm(&last.right)).collect();
        }
    }
}
