//! The dominant Floquet subspace of Newton–Picard shooting (Lust, Roose,
//! Spence & Champneys, SIAM J. Sci. Comput. 19 (1998) 1188).
//!
//! Strongly damped systems (railway vehicles) have a handful of Floquet
//! multipliers of any size and all the others near zero. Newton–Picard
//! shooting keeps an orthonormal basis `V` (`n × p`) of the invariant
//! subspace of the monodromy `M` that belongs to the multipliers of modulus
//! above a bound `ρ` (plus a few guard vectors), by subspace iteration:
//! each shooting evaluation integrates the variational equations for the
//! `p` columns of `V` only (`W = M V`), and Rayleigh–Ritz on `Vᵀ W` gives
//! the dominant multipliers. The Newton matrix uses `M ≈ W Vᵀ`, exact on
//! the subspace; the driver makes each linear solve exact by refinement
//! with exact products `M v` (one more column), which on the complement is
//! the Picard iteration of the method's name and converges at the rate of
//! the largest multiplier left out.

use crate::linalg::{eigenpairs, Complex};
use faer::Mat;

/// Guard vectors kept beyond the multipliers above the bound, at least:
/// they speed the subspace iteration (its rate is the ratio of the first
/// multiplier left out to the smallest one wanted) and the refinement.
const MIN_GUARD: usize = 4;

/// Basis vectors a fresh subspace starts with (before the Ritz values say
/// how many multipliers lie above the bound).
const INITIAL_SIZE: usize = 8;

/// A shrink of the basis waits until this many vectors would go, so the
/// size does not flicker as a multiplier hovers near the bound.
const SHRINK_HYSTERESIS: usize = 3;

/// Ritz residual below which the subspace has settled enough to shrink.
const SETTLED: f64 = 1e-3;

/// An orthonormal basis of the dominant invariant subspace of a map,
/// improved by one step of subspace iteration per image `M V` it is given.
#[derive(Clone, Debug)]
pub struct DominantSubspace {
    basis: Mat<f64>,
    bound: f64,
    ritz: Vec<Complex>,
    seed: u64,
}

/// What one Rayleigh–Ritz step found.
#[derive(Clone, Debug)]
pub struct RitzStep {
    /// Ritz values (multiplier estimates), largest modulus first.
    pub values: Vec<Complex>,
    /// How many of them lie above the bound.
    pub wanted: usize,
    /// The largest relative residual `‖W y − θ V y‖ / (|θ| ‖y‖)` of the
    /// Ritz pairs above the bound: zero when `V` spans their invariant
    /// subspace exactly.
    pub residual: f64,
}

impl DominantSubspace {
    /// A subspace of `R^n` for the multipliers above `bound` (0 < bound < 1),
    /// started from fixed pseudo-random vectors (the same run gives the
    /// same numbers).
    pub fn new(n: usize, bound: f64) -> Self {
        let mut subspace = Self {
            basis: Mat::zeros(n, 0),
            bound,
            ritz: Vec::new(),
            seed: 0x9e37_79b9_7f4a_7c15,
        };
        subspace.basis = subspace.orthonormal_with_fill(Vec::new(), INITIAL_SIZE.min(n));
        subspace
    }

    /// The current basis `V` (`n × p`, orthonormal columns).
    pub fn basis(&self) -> &Mat<f64> {
        &self.basis
    }

    /// The bound `ρ`: multipliers above it are in the subspace.
    pub fn bound(&self) -> f64 {
        self.bound
    }

    /// The Ritz values of the last step, largest modulus first.
    pub fn ritz_values(&self) -> &[Complex] {
        &self.ritz
    }

    /// One step: Rayleigh–Ritz on `image = M V` for the current basis `V`,
    /// then the next basis, which spans `M V` restricted to the Ritz vectors
    /// kept, resized to the multipliers above the bound plus guards.
    pub fn iterate(&mut self, image: &Mat<f64>) -> RitzStep {
        let n = self.basis.nrows();
        let p = self.basis.ncols();
        let reduced = self.basis.transpose() * image;
        let mut pairs = eigenpairs(&reduced).unwrap_or_default();
        let modulus = |z: &Complex| z[0].hypot(z[1]);
        pairs.sort_by(|a, b| modulus(&b.0).total_cmp(&modulus(&a.0)));
        let values: Vec<Complex> = pairs.iter().map(|pair| pair.0).collect();
        let wanted = values.iter().filter(|z| modulus(z) > self.bound).count();
        let mut residual: f64 = if pairs.len() < p { f64::INFINITY } else { 0.0 };
        for (theta, re, im) in pairs.iter().take(wanted) {
            residual = residual.max(ritz_residual(&self.basis, image, *theta, re, im));
        }
        // Every Ritz value above the bound: the subspace is too small to
        // say how many there are, so it doubles (a vehicle with many
        // near-critical modes reaches its size in a few iterations).
        let guard = MIN_GUARD.max(wanted / 2);
        let target = if wanted == p { 2 * p } else { wanted + guard }.min(n);
        // Shrink only a converged subspace: a fresh one's Ritz values do
        // not yet say how many multipliers lie above the bound.
        let keep = if target < p && (p - target < SHRINK_HYSTERESIS || residual > SETTLED) {
            p
        } else {
            target
        };
        // The next basis: M V itself (the plain subspace iteration) unless
        // it shrinks, when only the images of the dominant Ritz vectors stay.
        let mut columns: Vec<Vec<f64>> = Vec::new();
        if keep >= p || pairs.len() < p {
            for j in 0..p {
                columns.push((0..n).map(|i| image[(i, j)]).collect());
            }
        } else {
            let mut k = 0;
            while columns.len() < keep && k < pairs.len() {
                let (theta, re, im) = &pairs[k];
                columns.push(image_of(image, re));
                if theta[1] != 0.0 && columns.len() < keep + 1 {
                    columns.push(image_of(image, im));
                    k += 1; // the conjugate gives the same real span
                }
                k += 1;
            }
        }
        self.basis = self.orthonormal_with_fill(columns, keep);
        self.ritz = values.clone();
        RitzStep {
            values,
            wanted,
            residual,
        }
    }

    /// Orthonormalise `columns` (modified Gram–Schmidt, twice), dropping
    /// dependent ones, and fill up to `size` columns with pseudo-random
    /// vectors.
    fn orthonormal_with_fill(&mut self, columns: Vec<Vec<f64>>, size: usize) -> Mat<f64> {
        let n = self.basis.nrows();
        let mut kept: Vec<Vec<f64>> = Vec::with_capacity(size);
        let mut candidates = columns.into_iter();
        let mut attempts = 0;
        while kept.len() < size && attempts < 4 * size + 8 {
            let v = match candidates.next() {
                Some(v) => v,
                None => {
                    attempts += 1;
                    self.random_vector(n)
                }
            };
            if let Some(q) = orthogonalised(&kept, v) {
                kept.push(q);
            }
        }
        Mat::from_fn(n, kept.len(), |i, j| kept[j][i])
    }

    /// A pseudo-random vector of uniform entries in [−1, 1] (SplitMix64).
    fn random_vector(&mut self, n: usize) -> Vec<f64> {
        (0..n)
            .map(|_| {
                self.seed = self.seed.wrapping_add(0x9e37_79b9_7f4a_7c15);
                let mut z = self.seed;
                z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
                z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
                z ^= z >> 31;
                (z >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
            })
            .collect()
    }
}

/// `image · y` for a coefficient vector `y` (the image of `V y`).
fn image_of(image: &Mat<f64>, y: &[f64]) -> Vec<f64> {
    (0..image.nrows())
        .map(|i| (0..y.len()).map(|j| image[(i, j)] * y[j]).sum())
        .collect()
}

/// `v` made orthogonal to the orthonormal `basis` (twice, for rounding) and
/// normalised, or `None` when nothing of it is left.
fn orthogonalised(basis: &[Vec<f64>], mut v: Vec<f64>) -> Option<Vec<f64>> {
    let original: f64 = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    if !(original > 0.0 && original.is_finite()) {
        return None;
    }
    for _ in 0..2 {
        for q in basis {
            let c: f64 = q.iter().zip(&v).map(|(a, b)| a * b).sum();
            v.iter_mut().zip(q).for_each(|(x, a)| *x -= c * a);
        }
    }
    let length: f64 = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    if length <= 1e-10 * original {
        return None;
    }
    v.iter_mut().for_each(|x| *x /= length);
    Some(v)
}

/// `‖W y − θ V y‖ / (|θ| ‖V y‖)` for the complex Ritz pair `(θ, re + i im)`.
fn ritz_residual(
    basis: &Mat<f64>,
    image: &Mat<f64>,
    theta: Complex,
    re: &[f64],
    im: &[f64],
) -> f64 {
    let (vr, vi) = (image_of(basis, re), image_of(basis, im));
    let (wr, wi) = (image_of(image, re), image_of(image, im));
    let [a, b] = theta;
    let mut top = 0.0;
    let mut size = 0.0;
    for i in 0..vr.len() {
        let dr = wr[i] - (a * vr[i] - b * vi[i]);
        let di = wi[i] - (a * vi[i] + b * vr[i]);
        top += dr * dr + di * di;
        size += vr[i] * vr[i] + vi[i] * vi[i];
    }
    let theta_size = a.hypot(b);
    if size == 0.0 || theta_size == 0.0 {
        return f64::INFINITY;
    }
    (top / size).sqrt() / theta_size
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A map with known multipliers in a rotated basis: `Q D Qᵀ` with
    /// `D = diag(0.95, 0.8, −0.7, 0.3, 0.1, …)`.
    fn known_map(n: usize) -> (Mat<f64>, Vec<f64>) {
        let mut values = vec![0.95, 0.8, -0.7, 0.3];
        values.extend((4..n).map(|k| 0.2 / k as f64));
        // An orthogonal Q from Householder reflections of a fixed vector.
        let u: Vec<f64> = (0..n).map(|i| ((i * 7 + 3) % 11) as f64 - 5.0).collect();
        let uu: f64 = u.iter().map(|x| x * x).sum();
        let q = Mat::from_fn(n, n, |i, j| f64::from(i == j) - 2.0 * u[i] * u[j] / uu);
        let d = Mat::from_fn(n, n, |i, j| if i == j { values[i] } else { 0.0 });
        (&q * &d * q.transpose(), values)
    }

    #[test]
    fn subspace_iteration_finds_the_multipliers_above_the_bound() {
        let n = 30;
        let (map, values) = known_map(n);
        let mut subspace = DominantSubspace::new(n, 0.5);
        let mut step = None;
        for _ in 0..60 {
            let image = &map * subspace.basis();
            step = Some(subspace.iterate(&image));
        }
        let step = step.unwrap();
        // Three multipliers above 0.5: 0.95, 0.8, −0.7.
        assert_eq!(step.wanted, 3);
        for (found, exact) in step.values.iter().zip(&values[..3]) {
            // Symmetric map: Ritz values converge to rounding; 1e-12 leaves
            // room for the eigen-solver's.
            assert!((found[0] - exact).abs() < 1e-12 && found[1].abs() < 1e-12);
        }
        assert!(step.residual < 1e-10, "residual {}", step.residual);
        // The basis shrank to the wanted ones plus the guards.
        assert_eq!(subspace.basis().ncols(), 3 + MIN_GUARD);
    }
}
