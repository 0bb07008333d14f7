//! Dense linear algebra used by the continuation engine: thin wrappers over
//! faer (LU solves, eigenvalues and eigenvectors) in the plain `Vec<f64>` and
//! row-major terms the rest of the engine uses.

use faer::linalg::solvers::Solve;
use faer::Mat;

/// A complex number `(re, im)` as stored in result files.
pub type Complex = [f64; 2];

/// `n × m` matrix from row-major data.
pub fn from_row_major(rows: usize, cols: usize, data: &[f64]) -> Mat<f64> {
    Mat::from_fn(rows, cols, |i, j| data[i * cols + j])
}

/// Solve `A x = b` by LU with partial pivoting; `None` when `A` is singular to
/// working precision (the solution is not finite).
pub fn solve(a: &Mat<f64>, b: &[f64]) -> Option<Vec<f64>> {
    let lu = a.partial_piv_lu();
    let mut rhs = Mat::from_fn(b.len(), 1, |i, _| b[i]);
    lu.solve_in_place(rhs.as_mut());
    let x: Vec<f64> = (0..b.len()).map(|i| rhs[(i, 0)]).collect();
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// Eigenvalues of a real square matrix, sorted by decreasing real part.
pub fn eigenvalues(a: &Mat<f64>) -> Option<Vec<Complex>> {
    let values = a.eigenvalues().ok()?;
    let mut out: Vec<Complex> = values.iter().map(|z| [z.re, z.im]).collect();
    if out.iter().any(|z| !z[0].is_finite() || !z[1].is_finite()) {
        return None;
    }
    out.sort_by(|a, b| b[0].total_cmp(&a[0]).then(b[1].total_cmp(&a[1])));
    Some(out)
}

/// An eigenvalue with its eigenvector `re + i·im`.
pub type EigenPair = (Complex, Vec<f64>, Vec<f64>);

/// Eigenvalues with their (complex) eigenvectors.
pub fn eigenpairs(a: &Mat<f64>) -> Option<Vec<EigenPair>> {
    let eigen = a.eigen().ok()?;
    let n = a.nrows();
    let values = eigen.S();
    let vectors = eigen.U();
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        let z = values.column_vector()[k];
        let re: Vec<f64> = (0..n).map(|i| vectors[(i, k)].re).collect();
        let im: Vec<f64> = (0..n).map(|i| vectors[(i, k)].im).collect();
        out.push(([z.re, z.im], re, im));
    }
    Some(out)
}

/// Sign of the determinant (+1, −1, or 0 when singular or not finite).
pub fn determinant_sign(a: &Mat<f64>) -> f64 {
    let d = a.determinant();
    if d.is_nan() {
        0.0
    } else if d > 0.0 {
        1.0
    } else if d < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// Euclidean norm.
pub fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// Dot product.
pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Modulus of a complex number.
pub fn modulus(z: Complex) -> f64 {
    z[0].hypot(z[1])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solve_and_eigen_on_small_cases() {
        // [[2, 1], [1, 3]] x = [3, 5] → x = [0.8, 1.4]
        let a = from_row_major(2, 2, &[2.0, 1.0, 1.0, 3.0]);
        let x = solve(&a, &[3.0, 5.0]).unwrap();
        assert!((x[0] - 0.8).abs() < 1e-14 && (x[1] - 1.4).abs() < 1e-14);
        // Rotation generator: eigenvalues ±i.
        let r = from_row_major(2, 2, &[0.0, -1.0, 1.0, 0.0]);
        let values = eigenvalues(&r).unwrap();
        assert!(values
            .iter()
            .all(|z| z[0].abs() < 1e-14 && (z[1].abs() - 1.0).abs() < 1e-14));
        assert_eq!(determinant_sign(&a), 1.0);
        let singular = from_row_major(2, 2, &[1.0, 2.0, 2.0, 4.0]);
        assert!(solve(&singular, &[1.0, 1.0]).is_none());
    }
}
