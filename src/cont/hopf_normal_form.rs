//! The first Lyapunov coefficient `l1` of a Hopf point: its sign says
//! whether the orbits born there are stable (supercritical, `l1 < 0`) or
//! unstable (subcritical, `l1 > 0`) — whether the nonlinear critical speed
//! can lie below the linear one (thesis §7.1.2.3).
//!
//! Kuznetsov, Elements of Applied Bifurcation Theory (3rd ed., 2004),
//! eq. (3.20) in the invariant form:
//!
//! `l1 = Re[⟨p, C(q,q,q̄)⟩ − 2⟨p, B(q, A⁻¹B(q,q̄))⟩ + ⟨p, B(q̄, (2iωI − A)⁻¹B(q,q))⟩] / (2ω)`
//!
//! with `A q = iω q`, `Aᵀ p = −iω p`, `⟨q, q⟩ = 1`, `⟨p, q⟩ = 1`
//! (`⟨u, v⟩ = ū·v`). `B` and `C` are the second and third derivatives of
//! the right-hand side, taken here by central differences of the system's
//! Jacobian (first and second differences: errors about 1e-10 and 1e-8
//! relative for smooth systems, far below what the sign needs).

use crate::linalg::{eigenpairs, solve};
use crate::system::{equilibrium_jacobian, System};
use faer::Mat;
use faer::MatMut;

type ComplexVector = (Vec<f64>, Vec<f64>);

struct Derivatives<'a, S: System + ?Sized> {
    system: &'a S,
    x: &'a [f64],
    parameters: &'a [f64],
    n: usize,
    /// Multiplies every difference step (1: the rounding-optimal steps).
    widening: f64,
}

impl<S: System + ?Sized> Derivatives<'_, S> {
    fn jacobian_at(&self, direction: &[f64], h: f64) -> Vec<f64> {
        let shifted: Vec<f64> = self
            .x
            .iter()
            .zip(direction)
            .map(|(x, d)| x + h * d)
            .collect();
        let mut jac = vec![0.0; self.n * self.n];
        let rows = MatMut::from_row_major_slice_mut(&mut jac, self.n, self.n);
        self.system.jacobian(0.0, &shifted, self.parameters, rows);
        jac
    }

    fn apply(&self, matrix: &[f64], v: &[f64]) -> Vec<f64> {
        (0..self.n)
            .map(|i| (0..self.n).map(|j| matrix[i * self.n + j] * v[j]).sum())
            .collect()
    }

    fn step(&self, direction: &[f64], power: f64) -> f64 {
        let scale = 1.0 + self.x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let length = direction
            .iter()
            .map(|v| v * v)
            .sum::<f64>()
            .sqrt()
            .max(1e-300);
        self.widening * f64::EPSILON.powf(power) * scale / length
    }

    /// `B(u, v)` for real `u`, `v`.
    fn second(&self, u: &[f64], v: &[f64]) -> Vec<f64> {
        let h = self.step(u, 1.0 / 3.0);
        let plus = self.apply(&self.jacobian_at(u, h), v);
        let minus = self.apply(&self.jacobian_at(u, -h), v);
        plus.iter()
            .zip(&minus)
            .map(|(a, b)| (a - b) / (2.0 * h))
            .collect()
    }

    /// `C(u, u, v)` for real `u`, `v`.
    fn third(&self, u: &[f64], v: &[f64]) -> Vec<f64> {
        let h = self.step(u, 0.25);
        let zero = vec![0.0; self.n];
        let plus = self.apply(&self.jacobian_at(u, h), v);
        let centre = self.apply(&self.jacobian_at(&zero, 0.0), v);
        let minus = self.apply(&self.jacobian_at(u, -h), v);
        (0..self.n)
            .map(|i| (plus[i] - 2.0 * centre[i] + minus[i]) / (h * h))
            .collect()
    }

    /// `B(a + ib, c + id)`.
    fn second_complex(&self, (a, b): (&[f64], &[f64]), (c, d): (&[f64], &[f64])) -> ComplexVector {
        let (ac, bd, ad, bc) = (
            self.second(a, c),
            self.second(b, d),
            self.second(a, d),
            self.second(b, c),
        );
        (
            (0..self.n).map(|i| ac[i] - bd[i]).collect(),
            (0..self.n).map(|i| ad[i] + bc[i]).collect(),
        )
    }
}

/// `⟨p, v⟩ = p̄·v` for complex vectors.
fn inner((pr, pi): (&[f64], &[f64]), (vr, vi): (&[f64], &[f64])) -> (f64, f64) {
    let mut re = 0.0;
    let mut im = 0.0;
    for k in 0..pr.len() {
        re += pr[k] * vr[k] + pi[k] * vi[k];
        im += pr[k] * vi[k] - pi[k] * vr[k];
    }
    (re, im)
}

/// The eigenvector of `matrix` for the eigenvalue nearest `target`.
fn eigenvector_near(matrix: &Mat<f64>, target: (f64, f64)) -> Option<ComplexVector> {
    let (_, re, im) = eigenpairs(matrix)?.into_iter().min_by(|a, b| {
        let da = (a.0[0] - target.0).hypot(a.0[1] - target.1);
        let db = (b.0[0] - target.0).hypot(b.0[1] - target.1);
        da.total_cmp(&db)
    })?;
    Some((re, im))
}

/// First Lyapunov coefficient at the Hopf point `x` (an equilibrium with a
/// pair `±iω` of `J`), normalised by `⟨q, q⟩ = 1` (its sign is what
/// matters; its size depends on that normalisation). `None` when `x` has
/// no such pair or a linear solve fails.
///
/// The coefficient needs third derivatives of the right-hand side at `x`,
/// which exist only where it is smooth. A railway vehicle at its centred
/// equilibrium is not: creep saturation (eq. 3.20) has a term T|T| at zero
/// creep, whose second derivative jumps, and a tabulated geometry has knots.
/// The coefficient is therefore computed twice, with the difference steps
/// and with steps ten times wider; where the two disagree by more than 5 %
/// (beyond an absolute floor of 1e-5 / s², s the states' typical size) it
/// is not a property of the system but of the step, and `None` is returned
/// (the orbit branch itself then tells sub- from supercritical).
pub fn first_lyapunov_coefficient<S: System + ?Sized>(
    system: &S,
    x: &[f64],
    parameters: &[f64],
    omega: f64,
) -> Option<f64> {
    let (fine, size) = lyapunov_with_steps(system, x, parameters, omega, 1.0)?;
    let (wide, _) = lyapunov_with_steps(system, x, parameters, omega, 10.0)?;
    // Near a Bautin point l1 is a small difference of larger terms, or all
    // of them vanish (the normal form's β = 0): there the agreement is
    // judged against the terms' size and an absolute floor, 1e-5 in units
    // of the states' typical size (l1 scales as 1/size²).
    let typical = (0..system.dimension())
        .map(|i| system.typical_size(i))
        .fold(0.0f64, f64::max);
    let floor = 1e-5 / (typical * typical);
    let agree = (fine - wide).abs() <= 0.05 * fine.abs().max(wide.abs()) + 1e-4 * size + floor;
    agree.then_some(fine)
}

/// [`first_lyapunov_coefficient`] with every difference step multiplied by
/// `widening`, and the size of the three terms it sums (same scaling).
fn lyapunov_with_steps<S: System + ?Sized>(
    system: &S,
    x: &[f64],
    parameters: &[f64],
    omega: f64,
    widening: f64,
) -> Option<(f64, f64)> {
    let n = system.dimension();
    let d = Derivatives {
        system,
        x,
        parameters,
        n,
        widening,
    };
    let mut a = Mat::zeros(n, n);
    equilibrium_jacobian(system, 0.0, x, parameters, a.as_mut());
    let omega = omega.abs();
    let (mut qr, mut qi) = eigenvector_near(&a, (0.0, omega))?;
    let length = (qr.iter().chain(&qi).map(|v| v * v).sum::<f64>()).sqrt();
    qr.iter_mut()
        .chain(qi.iter_mut())
        .for_each(|v| *v /= length);
    let (pr, pi) = eigenvector_near(&a.transpose().to_owned(), (0.0, -omega))?;
    // Scale p by 1/conj(⟨p, q⟩) so that ⟨p, q⟩ = 1.
    let (sr, si) = inner((&pr, &pi), (&qr, &qi));
    let s2 = sr * sr + si * si;
    if s2 == 0.0 || !s2.is_finite() {
        return None;
    }
    // c = 1/conj(s) = s/|s|²
    let (cr, ci) = (sr / s2, si / s2);
    let p_re: Vec<f64> = (0..n).map(|k| cr * pr[k] - ci * pi[k]).collect();
    let p_im: Vec<f64> = (0..n).map(|k| cr * pi[k] + ci * pr[k]).collect();
    let p = (p_re.as_slice(), p_im.as_slice());
    let q = (qr.as_slice(), qi.as_slice());
    let neg_qi: Vec<f64> = qi.iter().map(|v| -v).collect();
    let q_bar = (qr.as_slice(), neg_qi.as_slice());

    // C(q, q, q̄) = C(a,a,a) + C(a,b,b) + i (C(a,a,b) + C(b,b,b)), q = a + ib.
    let (caaa, cbba, caab, cbbb) = (
        d.third(&qr, &qr),
        d.third(&qi, &qr),
        d.third(&qr, &qi),
        d.third(&qi, &qi),
    );
    let c_re: Vec<f64> = (0..n).map(|k| caaa[k] + cbba[k]).collect();
    let c_im: Vec<f64> = (0..n).map(|k| caab[k] + cbbb[k]).collect();
    let term_c = inner(p, (&c_re, &c_im)).0;

    // B(q, q̄) is real: B(a,a) + B(b,b); A⁻¹ of it.
    let (baa, bbb) = (d.second(&qr, &qr), d.second(&qi, &qi));
    let b_q_qbar: Vec<f64> = (0..n).map(|k| baa[k] + bbb[k]).collect();
    let r = solve(&a, &b_q_qbar)?;
    let zero = vec![0.0; n];
    let (b1r, b1i) = d.second_complex(q, (&r, &zero));
    let term_1 = inner(p, (&b1r, &b1i)).0;

    // (2iωI − A) s = B(q, q): the real 2n system [[−A, −2ω], [2ω, −A]].
    let (bqqr, bqqi) = d.second_complex(q, q);
    let big = Mat::from_fn(2 * n, 2 * n, |i, j| {
        let (bi, bj) = (i / n, j / n);
        let (ii, jj) = (i % n, j % n);
        let identity = if ii == jj { 2.0 * omega } else { 0.0 };
        match (bi, bj) {
            (0, 0) | (1, 1) => -a[(ii, jj)],
            (0, 1) => -identity,
            _ => identity,
        }
    });
    let mut rhs = bqqr.clone();
    rhs.extend_from_slice(&bqqi);
    let s = solve(&big, &rhs)?;
    let (b2r, b2i) = d.second_complex(q_bar, (&s[..n], &s[n..]));
    let term_2 = inner(p, (&b2r, &b2i)).0;

    let l1 = (term_c - 2.0 * term_1 + term_2) / (2.0 * omega);
    let size = (term_c.abs() + 2.0 * term_1.abs() + term_2.abs()) / (2.0 * omega);
    l1.is_finite().then_some((l1, size))
}
