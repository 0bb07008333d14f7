//! Hertz normal contact (thesis §3.2, eqs. 3.7–3.11): the contact ellipse,
//! peak pressure and approach from the principal relative curvatures, with the
//! coefficients m, n from complete elliptic integrals rather than a table.
//!
//! With principal relative curvatures `A` (lateral) and `B` (longitudinal)
//! (eq. 3.9: `A + B = ½(1/r + 1/R_wheel + 1/R_rail)`), the ellipse is longer
//! in the direction of the smaller curvature. Its eccentricity `e` solves
//! (Johnson, *Contact Mechanics*, §4.2)
//! ```text
//! B_max / B_min = [E(e)/(1 − e²) − K(e)] / [K(e) − E(e)],
//! ```
//! and, with `1/E* = 2(1 − ν²)/E` for equal materials,
//! ```text
//! semi-major = m (3N / (4(A+B)E*))^(1/3),  m³ = 2E(e) / (π(1 − e²)),
//! semi-minor = n (3N / (4(A+B)E*))^(1/3),  n³ = 2E(e)√(1 − e²) / π,
//! p0 = 3N / (2π a b),  approach δ = p0 b_minor K(e) / E*.
//! ```
//! `δ ∝ N^(2/3)`, which is the load–penetration law `N = (q/q(1))^(3/2)` of
//! eq. 3.10.

use crate::numeric::roots;
use std::f64::consts::PI;

/// Elastic constants of wheel and rail (taken equal).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Young's modulus [Pa]. Thesis value: 2.1e11.
    pub young_modulus: f64,
    /// Poisson's ratio [-]. Thesis value: 0.25.
    pub poisson_ratio: f64,
}

impl Default for Material {
    fn default() -> Self {
        Self {
            young_modulus: 2.1e11,
            poisson_ratio: 0.25,
        }
    }
}

impl Material {
    /// Shear modulus `G = E / (2(1 + ν))` [Pa]. (Thesis eq. 3.18 prints
    /// `2(1 − σ)`, a misprint.)
    pub fn shear_modulus(&self) -> f64 {
        self.young_modulus / (2.0 * (1.0 + self.poisson_ratio))
    }

    /// Contact modulus `E* = E / (2(1 − ν²))` [Pa] for two equal bodies.
    pub fn contact_modulus(&self) -> f64 {
        self.young_modulus / (2.0 * (1.0 - self.poisson_ratio * self.poisson_ratio))
    }
}

/// Complete elliptic integrals `(K(k), E(k))` of modulus `k` (`0 ≤ k < 1`),
/// by the arithmetic–geometric mean (accurate to rounding).
pub fn elliptic_integrals(k: f64) -> (f64, f64) {
    let (mut a, mut b) = (1.0f64, (1.0 - k * k).sqrt());
    let mut sum = 0.5 * k * k;
    let mut power = 0.5;
    for _ in 0..60 {
        let c = 0.5 * (a - b);
        let next_a = 0.5 * (a + b);
        b = (a * b).sqrt();
        a = next_a;
        power *= 2.0;
        sum += power * c * c;
        if c.abs() < 1e-17 * a {
            break;
        }
    }
    let big_k = PI / (2.0 * a);
    (big_k, big_k * (1.0 - sum))
}

/// A Hertzian contact patch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HertzContact {
    /// Longitudinal semi-axis `a` [m].
    pub a: f64,
    /// Lateral semi-axis `b` [m].
    pub b: f64,
    /// Peak pressure `p0` [Pa].
    pub peak_pressure: f64,
    /// Approach of the two bodies `δ` [m] (the penetration `q(N)`).
    pub approach: f64,
    /// Hertz coefficients `m` (of the longitudinal axis) and `n` (lateral).
    pub m: f64,
    /// Hertz coefficient n (of the lateral axis) [-].
    pub n: f64,
}

/// The ratio `B_max/B_min` as a function of `b/a = √(1 − e²)` of the ellipse.
fn curvature_ratio(minor_over_major: f64) -> f64 {
    let k2 = 1.0 - minor_over_major * minor_over_major;
    let (big_k, big_e) = elliptic_integrals(k2.sqrt());
    if k2 < 1e-12 {
        return 1.0 + 1.5 * k2; // series limit as e → 0
    }
    (big_e / (1.0 - k2) - big_k) / (big_k - big_e)
}

/// Hertz coefficients `(m, n)` of the major and minor semi-axes for the
/// curvature ratio `ratio = B_max/B_min ≥ 1`, and `K(e)`, `b/a`.
fn coefficients(ratio: f64) -> (f64, f64, f64, f64) {
    // Bisection on log(b/a): the ratio falls monotonically as b/a grows.
    let log_shape = roots::bisection(-30.0, 0.0, 1e-13, usize::MAX, |mid| {
        curvature_ratio(mid.exp()) > ratio
    });
    let shape = log_shape.exp();
    let e2 = 1.0 - shape * shape;
    let (big_k, big_e) = elliptic_integrals(e2.sqrt());
    let m = (2.0 * big_e / (PI * (1.0 - e2))).cbrt();
    let n = (2.0 * big_e * shape / PI).cbrt();
    (m, n, big_k, shape)
}

/// Hertz coefficients `(m, n)` against the angle θ of eq. 3.8,
/// `cos θ = |A − B|/(A + B)`, with `m ≥ n`.
pub fn hertz_coefficients(theta: f64) -> (f64, f64) {
    let c = theta.cos().abs();
    // |A−B|/(A+B) = c  ⇒  B_max/B_min = (1 + c)/(1 − c).
    let ratio = if c >= 1.0 {
        f64::INFINITY
    } else {
        (1.0 + c) / (1.0 - c)
    };
    let (m, n, _, _) = coefficients(ratio);
    (m, n)
}

/// The contact of two bodies with principal relative curvatures
/// `lateral` (A) and `longitudinal` (B) [1/m], pressed with `normal_force` [N].
pub fn hertz_contact(
    longitudinal: f64,
    lateral: f64,
    normal_force: f64,
    material: &Material,
) -> Option<HertzContact> {
    if !(longitudinal > 0.0 && lateral > 0.0 && normal_force > 0.0) {
        return None;
    }
    let e_star = material.contact_modulus();
    let (major_m, minor_n, big_k, _) =
        coefficients(longitudinal.max(lateral) / longitudinal.min(lateral));
    let scale = (3.0 * normal_force / (4.0 * (longitudinal + lateral) * e_star)).cbrt();
    let (major, minor) = (major_m * scale, minor_n * scale);
    // The longer axis lies along the direction of smaller curvature.
    let (a, b, m, n) = if longitudinal <= lateral {
        (major, minor, major_m, minor_n)
    } else {
        (minor, major, minor_n, major_m)
    };
    let peak_pressure = 3.0 * normal_force / (2.0 * PI * a * b);
    let approach = peak_pressure * minor * big_k / e_star;
    Some(HertzContact {
        a,
        b,
        peak_pressure,
        approach,
        m,
        n,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elliptic_integrals_known_values() {
        // K(0) = E(0) = π/2; K(1/√2) = 1.854074677301372, E(1/√2) = 1.350643881047675.
        let (k, e) = elliptic_integrals(0.0);
        assert!((k - PI / 2.0).abs() < 1e-15 && (e - PI / 2.0).abs() < 1e-15);
        let (k, e) = elliptic_integrals(0.5f64.sqrt());
        assert!((k - 1.854_074_677_301_372).abs() < 1e-14);
        assert!((e - 1.350_643_881_047_675).abs() < 1e-14);
    }
}
