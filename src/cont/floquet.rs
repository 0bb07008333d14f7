//! Floquet multipliers from the segment maps of (multiple) shooting, without
//! forming their product.
//!
//! With segment maps `Φ_0, …, Φ_(m−1)` the monodromy matrix is
//! `M = Φ_(m−1) ⋯ Φ_0`. Forming `M` in floating point loses the multipliers
//! near the unit circle when others are very large: an absolute error
//! `ε ‖M‖` swamps them, which is how a peer code gives opposite stability
//! for 3 and 5 segments of the same orbit. Instead we take the eigenvalues
//! `ν` of the block-cyclic matrix `C` with `C[(i+1) mod m, i] = Φ_i`: they are
//! exactly the m-th roots of the multipliers (`C^m` is block diagonal with
//! cyclic products of the `Φ_i`). A backward-stable eigensolver perturbs `C`
//! by `ε ‖C‖ = ε max ‖Φ_i‖`, so a multiplier `μ = ν^m` near the circle is
//! found with relative error about `m ε max‖Φ_i‖` instead of `ε ‖M‖` —
//! the accuracy of a periodic Schur decomposition for these eigenvalues, at
//! the cost of an `(mn)`-dimensional eigenproblem. One root of each
//! multiplier is kept: the one in an angular sector of width `2π/m`.

use crate::linalg::{eigenpairs, eigenvalues, Complex};
use faer::Mat;
use std::f64::consts::PI;

/// Eigenvalues of `Φ_(m−1) ⋯ Φ_0` (each `n × n`), from the factors.
pub fn product_eigenvalues(factors: &[Mat<f64>]) -> Option<Vec<Complex>> {
    let m = factors.len();
    let n = factors.first()?.nrows();
    if m == 1 {
        return eigenvalues(&factors[0]);
    }
    let mut cyclic = Mat::zeros(m * n, m * n);
    for (i, phi) in factors.iter().enumerate() {
        let row = ((i + 1) % m) * n;
        for r in 0..n {
            for c in 0..n {
                cyclic[(row + r, i * n + c)] = phi[(r, c)];
            }
        }
    }
    let mut roots = eigenvalues(&cyclic)?;
    // Smallest first: the fallback below sets aside the smallest roots.
    roots.sort_by(|a, b| modulus(*a).total_cmp(&modulus(*b)));
    // A multiplier at (or below rounding of) zero, as strongly damped modes
    // give over a long segment (e^(−2400 T/2) underflows), has its m roots
    // in a cloud about 0 at arbitrary angles, which the sectors cannot
    // split. If the sectors fail, set aside the smallest m, 2m, … roots as
    // that many zero multipliers and pick the rest by sector.
    for zeros in 0..=n {
        if zeros * m > roots.len() {
            break;
        }
        let rest = &roots[zeros * m..];
        if let Some(mut chosen) = one_root_per_multiplier(rest, m, n - zeros) {
            chosen.extend(std::iter::repeat_n([0.0, 0.0], zeros));
            chosen.sort_by(|a, b| modulus(*b).total_cmp(&modulus(*a)));
            return Some(chosen);
        }
    }
    None
}

/// The multipliers `ν^m` of the roots `ν` in one sector of width `2π/m`,
/// if exactly `count` lie there. A few sector offsets are tried: a root
/// on a sector edge to rounding could be counted twice or not at all.
fn one_root_per_multiplier(roots: &[Complex], m: usize, count: usize) -> Option<Vec<Complex>> {
    let sector = 2.0 * PI / m as f64;
    for offset in [0.37, 0.61, 0.19, 0.83] {
        let start = -PI / m as f64 + offset * sector;
        let chosen: Vec<Complex> = roots
            .iter()
            .filter(|z| {
                let angle = (z[1].atan2(z[0]) - start).rem_euclid(2.0 * PI);
                angle < sector && !(z[0] == 0.0 && z[1] == 0.0)
            })
            .map(|z| power(*z, m))
            .collect();
        if chosen.len() == count {
            return Some(chosen);
        }
    }
    None
}

fn modulus(z: Complex) -> f64 {
    z[0].hypot(z[1])
}

/// `z^m` by repeated multiplication.
fn power(z: Complex, m: usize) -> Complex {
    let mut out = [1.0, 0.0];
    for _ in 0..m {
        out = [out[0] * z[0] - out[1] * z[1], out[0] * z[1] + out[1] * z[0]];
    }
    out
}

/// The product `Φ_(m−1) ⋯ Φ_0` (used only where an eigenvector is needed,
/// for branch switching, where its accuracy is ample).
pub fn product(factors: &[Mat<f64>]) -> Mat<f64> {
    let mut out = factors[0].clone();
    for phi in &factors[1..] {
        out = phi * &out;
    }
    out
}

/// The real eigenvector of `matrix` for the real eigenvalue nearest
/// `target`, scaled to unit length.
pub fn real_eigenvector(matrix: &Mat<f64>, target: f64) -> Option<(f64, Vec<f64>)> {
    let pairs = eigenpairs(matrix)?;
    let (value, re, im) = pairs
        .into_iter()
        .filter(|(z, _, _)| z[1].abs() <= 1e-8 * (1.0 + z[0].abs()))
        .min_by(|a, b| (a.0[0] - target).abs().total_cmp(&(b.0[0] - target).abs()))?;
    // A real eigenvalue's eigenvector may carry a complex phase: take the
    // larger of its real and imaginary parts.
    let length = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let mut v = if length(&re) >= length(&im) { re } else { im };
    let l = length(&v);
    v.iter_mut().for_each(|x| *x /= l);
    Some((value[0], v))
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::linalg::solvers::DenseSolveCore;

    fn rotation(angle: f64) -> Mat<f64> {
        let (s, c) = angle.sin_cos();
        Mat::from_fn(4, 4, |i, j| match (i, j) {
            (0, 0) | (1, 1) => c,
            (0, 1) => -s,
            (1, 0) => s,
            (2, 2) | (3, 3) => 1.0,
            _ => 0.0,
        })
    }

    #[test]
    fn widely_spread_multipliers_keep_their_stability() {
        // Truth: M = Q D Q⁻¹ split into m equal factors Φ = Q D^(1/m) Q⁻¹ with
        // D = diag(1e14, 1 + 1e-6, 1 − 1e-6, 1e-14) in a rotated basis. The
        // two multipliers next to the circle differ from 1 by 1e-6; forming
        // M gives them absolute errors ~ε·1e14 ≈ 0.02 and loses their side of
        // the circle, the cyclic method keeps them to ~1e-12.
        let d = [1e14f64, 1.0 + 1e-6, 1.0 - 1e-6, 1e-14];
        let q = rotation(0.7)
            * Mat::from_fn(4, 4, |i, j| {
                if i == j {
                    1.0
                } else if j == i + 1 {
                    0.3
                } else {
                    0.0
                }
            });
        let q_inverse = q.partial_piv_lu().inverse();
        for m in [3usize, 5, 8] {
            let root = Mat::from_fn(4, 4, |i, j| {
                if i == j {
                    d[i].powf(1.0 / m as f64)
                } else {
                    0.0
                }
            });
            let phi = &q * &root * &q_inverse;
            let factors = vec![phi; m];
            let mut values = product_eigenvalues(&factors).unwrap();
            values.sort_by(|a, b| b[0].total_cmp(&a[0]));
            assert!(
                (values[1][0] - d[1]).abs() < 1e-9,
                "m = {m}: {:?}",
                values[1]
            );
            assert!(
                (values[2][0] - d[2]).abs() < 1e-9,
                "m = {m}: {:?}",
                values[2]
            );
            assert!(((values[0][0] - d[0]) / d[0]).abs() < 1e-8);
        }
    }

    #[test]
    fn negative_and_complex_multipliers_are_counted_once() {
        // Φ = diag(-0.9^(1/4)... ) style: a rotation by 3π/4 per segment gives
        // after 4 segments the angle 3π (≡ π): multipliers −1, −1 (pair), 1, 1.
        let factors = vec![rotation(3.0 * PI / 4.0); 4];
        let values = product_eigenvalues(&factors).unwrap();
        assert_eq!(values.len(), 4);
        let negative = values
            .iter()
            .filter(|z| (z[0] + 1.0).abs() < 1e-12 && z[1].abs() < 1e-12)
            .count();
        let positive = values
            .iter()
            .filter(|z| (z[0] - 1.0).abs() < 1e-12 && z[1].abs() < 1e-12)
            .count();
        assert_eq!((negative, positive), (2, 2), "{values:?}");
    }

    #[test]
    fn zero_and_underflowing_multipliers_are_set_aside() {
        // Truth: M = Φ^m with Φ = Q diag(1.2, −0.5, 1e-200, 0) Q⁻¹: the
        // multipliers 1.2^m, (−0.5)^m and two at zero. The last two's roots
        // lie in a rounding cloud about 0 (or at 0 exactly) that no sector
        // splits; they must come back as zeros and the others to 1e-12.
        let q = rotation(0.4)
            * Mat::from_fn(4, 4, |i, j| {
                if i == j {
                    1.0
                } else if j == i + 1 {
                    0.25
                } else {
                    0.0
                }
            });
        let q_inverse = q.partial_piv_lu().inverse();
        let d = [1.2f64, -0.5, 1e-200, 0.0];
        let phi = &q * Mat::from_fn(4, 4, |i, j| if i == j { d[i] } else { 0.0 }) * &q_inverse;
        for m in [2usize, 3, 4] {
            let values = product_eigenvalues(&vec![phi.clone(); m]).unwrap();
            assert_eq!(values.len(), 4, "m = {m}");
            assert!(
                (values[0][0] - 1.2f64.powi(m as i32)).abs() < 1e-12,
                "{values:?}"
            );
            assert!(
                (values[1][0] - (-0.5f64).powi(m as i32)).abs() < 1e-12,
                "{values:?}"
            );
            assert!(
                values[2..].iter().all(|z| modulus(*z) < 1e-12),
                "{values:?}"
            );
        }
    }
}
