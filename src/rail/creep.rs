//! Creep forces (thesis §3.3.2): Kalker's linear theory (eq. 3.17),
//! Shen–Hedrick–Elkins saturation (eqs. 3.19–3.21), Polach's method and
//! Kalker's simplified theory FASTSIM, plus the wear index `W = Tx ξx + Ty ξy + Mz ξsp` (§4.2.1).
//!
//! Sign convention (eq. 3.17): forces act on the wheel and oppose the
//! creepages, `T = −G c² C ξ` in the linear range, `c = √(ab)`.
//! Creepages are dimensionless (`ξx`, `ξy`) and the spin `ξsp` is in 1/m.

use super::hertz::Material;
use crate::dual::Scalar;
use thiserror::Error;

/// The creep law.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CreepLaw {
    /// Kalker's linear theory, unbounded.
    Linear,
    /// Linear theory saturated by the Johnson–Vermeulen cubic (SHE).
    ShenHedrickElkins,
    /// Kalker's simplified theory on a grid over the ellipse.
    Fastsim {
        /// Strips across the ellipse.
        strips: usize,
        /// Elements along each strip.
        elements: usize,
    },
    /// Polach's closed form (Polach 1999), spin included.
    Polach,
}

/// The contact patch and load a creep law needs (`T`: `f64`, or a
/// [`crate::dual::Dual`] carrying derivatives).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CreepContact<T = f64> {
    /// Longitudinal semi-axis [m].
    pub a: T,
    /// Lateral semi-axis [m].
    pub b: T,
    /// Normal force [N].
    pub normal_force: T,
    /// Coefficient of friction [-].
    pub friction: f64,
    /// Factors on Kalker's coefficients: C11 (longitudinal), C22 (lateral),
    /// C23 and C33 (spin) [-]; [`KALKER`] for Kalker's theory. Vehicle codes
    /// reduce them for real rails (contamination, roughness); every law
    /// here uses the scaled coefficients (FASTSIM through its
    /// flexibilities).
    pub coefficient_factors: [f64; 3],
}

/// Kalker's coefficients as tabulated: no factor.
pub const KALKER: [f64; 3] = [1.0, 1.0, 1.0];

/// Creepages of one contact.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Creepages<T = f64> {
    /// Longitudinal creepage ξx [-].
    pub longitudinal: T,
    /// Lateral creepage ξy [-].
    pub lateral: T,
    /// Spin creepage ξsp [1/m].
    pub spin: T,
}

/// Creep forces on the wheel in the contact plane.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CreepForces<T = f64> {
    /// Longitudinal force Tx [N].
    pub longitudinal: T,
    /// Lateral force Ty [N].
    pub lateral: T,
    /// Spin moment Mz [N m].
    pub spin_moment: T,
}

impl CreepForces {
    /// Frictional power per unit speed, the wear index `Tx ξx + Ty ξy + Mz ξsp`
    /// [N] (thesis §4.2.1; non-positive: the forces oppose the creepages).
    pub fn wear_index(&self, creepages: &Creepages) -> f64 {
        self.longitudinal * creepages.longitudinal
            + self.lateral * creepages.lateral
            + self.spin_moment * creepages.spin
    }
}

/// Kalker's creep coefficients for ν = 0.25 against the semi-axis ratio:
/// `(a/b, C11, C22, C23, C33)` (Kalker, *Three-dimensional elastic bodies in
/// rolling contact*, 1990, table E3; the rows for a/b > 1 are tabulated
/// there against b/a).
#[allow(clippy::approx_constant)] // 3.14 is Kalker's C22 at a/b = 0.6, not π
const KALKER_NU_025: [(f64, f64, f64, f64, f64); 19] = [
    (0.1, 3.31, 2.52, 0.473, 8.28),
    (0.2, 3.37, 2.63, 0.603, 4.27),
    (0.3, 3.44, 2.75, 0.715, 2.96),
    (0.4, 3.53, 2.88, 0.823, 2.32),
    (0.5, 3.62, 3.01, 0.929, 1.93),
    (0.6, 3.72, 3.14, 1.03, 1.68),
    (0.7, 3.81, 3.28, 1.14, 1.50),
    (0.8, 3.91, 3.41, 1.25, 1.37),
    (0.9, 4.01, 3.54, 1.36, 1.27),
    (1.0, 4.12, 3.67, 1.47, 1.19),
    (1.0 / 0.9, 4.22, 3.81, 1.59, 1.11),
    (1.0 / 0.8, 4.36, 3.99, 1.75, 1.04),
    (1.0 / 0.7, 4.54, 4.21, 1.95, 0.965),
    (1.0 / 0.6, 4.78, 4.50, 2.23, 0.892),
    (1.0 / 0.5, 5.10, 4.90, 2.62, 0.819),
    (1.0 / 0.4, 5.57, 5.48, 3.24, 0.747),
    (1.0 / 0.3, 6.34, 6.40, 4.32, 0.674),
    (1.0 / 0.2, 7.78, 8.14, 6.63, 0.601),
    (1.0 / 0.1, 11.7, 12.8, 14.6, 0.526),
];

/// Kalker's coefficients `[C11, C22, C23, C33]` for the ratio `a/b`,
/// interpolated linearly in the tabulated variable (a/b up to 1, b/a above);
/// `None` outside the table (0.1 ≤ a/b ≤ 10): no extrapolation.
pub fn kalker_coefficients<S: Scalar>(a_over_b: S) -> Option<[S; 4]> {
    let table = &KALKER_NU_025;
    let ratio = a_over_b.value();
    if !(ratio >= table[0].0 * (1.0 - 1e-12) && ratio <= table[18].0 * (1.0 + 1e-12)) {
        return None;
    }
    let k = table
        .iter()
        .position(|row| row.0 >= ratio)
        .unwrap_or(18)
        .max(1);
    let (lo, hi) = (table[k - 1], table[k]);
    // Interpolation variable: a/b below 1, b/a above (as tabulated).
    let t = if hi.0 <= 1.0 {
        (a_over_b - lo.0) / (hi.0 - lo.0)
    } else {
        (S::constant(1.0) / a_over_b - 1.0 / lo.0) / (1.0 / hi.0 - 1.0 / lo.0)
    };
    let t = t.clamp(0.0, 1.0);
    let mix = |x: f64, y: f64| t * (y - x) + x;
    Some([
        mix(lo.1, hi.1),
        mix(lo.2, hi.2),
        mix(lo.3, hi.3),
        mix(lo.4, hi.4),
    ])
}

/// The semi-axis ratios a/b of the interior rows of Kalker's table, where
/// the linearly interpolated coefficients have kinks.
pub(crate) fn kalker_row_ratios() -> impl Iterator<Item = f64> {
    let table = &KALKER_NU_025;
    table[1..table.len() - 1].iter().map(|row| row.0)
}

/// Why creep forces could not be computed.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum CreepError {
    /// The semi-axis ratio lies outside Kalker's table.
    #[error("semi-axis ratio a/b = {a_over_b:.4} lies outside Kalker's table (0.1 to 10)")]
    RatioOutOfTable {
        /// The ratio a/b [-].
        a_over_b: f64,
    },
    /// A non-positive or non-finite input.
    #[error("{0}")]
    BadInput(String),
}

/// The creep forces of `contact` over the grid `xi_x` × `xi_y` of
/// longitudinal and lateral creepage at `spin` [1/m]: `[ξx, ξy, Tx, Ty, Mz]`
/// per point, ξy varying fastest.
pub fn creep_surface(
    law: CreepLaw,
    contact: &CreepContact,
    material: &Material,
    (xi_x, xi_y): (&[f64], &[f64]),
    spin: f64,
) -> Result<Vec<[f64; 5]>, CreepError> {
    let mut points = Vec::with_capacity(xi_x.len() * xi_y.len());
    for &x in xi_x {
        for &y in xi_y {
            let creepages = Creepages {
                longitudinal: x,
                lateral: y,
                spin,
            };
            let f = creep_forces(law, contact, &creepages, material)?;
            points.push([x, y, f.longitudinal, f.lateral, f.spin_moment]);
        }
    }
    Ok(points)
}

/// Creep forces by `law`.
pub fn creep_forces(
    law: CreepLaw,
    contact: &CreepContact,
    creepages: &Creepages,
    material: &Material,
) -> Result<CreepForces, CreepError> {
    match law {
        CreepLaw::Linear => closed_form_creep_forces(false, contact, creepages, material),
        CreepLaw::ShenHedrickElkins => closed_form_creep_forces(true, contact, creepages, material),
        CreepLaw::Polach => polach(contact, creepages, material),
        CreepLaw::Fastsim { strips, elements } => {
            let [c11, c22, c23, _] = checked_coefficients(contact)?;
            if strips < 1 || elements < 1 {
                return Err(CreepError::BadInput(
                    "FASTSIM needs at least one strip and one element".into(),
                ));
            }
            let grid = FastsimGrid { strips, elements };
            let coefficients = [c11, c22, c23];
            Ok(fastsim(
                contact,
                coefficients,
                material.shear_modulus(),
                creepages,
                grid,
            ))
        }
    }
}

/// The inputs checked, and Kalker's coefficients for the contact's a/b.
fn checked_coefficients<S: Scalar>(contact: &CreepContact<S>) -> Result<[S; 4], CreepError> {
    let (a, b, normal_force, friction) = (
        contact.a.value(),
        contact.b.value(),
        contact.normal_force.value(),
        contact.friction,
    );
    let valid = a > 0.0
        && b > 0.0
        && a.is_finite()
        && b.is_finite()
        && normal_force >= 0.0
        && friction >= 0.0;
    if !valid {
        return Err(CreepError::BadInput(format!(
            "need a > 0, b > 0, N >= 0, mu >= 0 (got a = {a}, b = {b}, N = {normal_force}, mu = {friction})"
        )));
    }
    let [longitudinal, lateral, spin] = contact.coefficient_factors;
    if !contact
        .coefficient_factors
        .iter()
        .all(|f| *f > 0.0 && f.is_finite())
    {
        return Err(CreepError::BadInput(format!(
            "the creep coefficient factors must be positive (got {longitudinal}, {lateral}, {spin})"
        )));
    }
    let [c11, c22, c23, c33] = kalker_coefficients(contact.a / contact.b)
        .ok_or(CreepError::RatioOutOfTable { a_over_b: a / b })?;
    Ok([c11 * longitudinal, c22 * lateral, c23 * spin, c33 * spin])
}

/// Kalker's linear theory (eq. 3.17) and, when `saturate`, its
/// Shen–Hedrick–Elkins saturation (eqs. 3.19–3.21), written over
/// [`Scalar`] so the vehicles' Jacobian gets their exact derivatives.
pub(crate) fn closed_form_creep_forces<S: Scalar>(
    saturate: bool,
    contact: &CreepContact<S>,
    creepages: &Creepages<S>,
    material: &Material,
) -> Result<CreepForces<S>, CreepError> {
    let [c11, c22, c23, c33] = checked_coefficients(contact)?;
    let g = material.shear_modulus();
    let c = (contact.a * contact.b).sqrt();
    let Creepages {
        longitudinal: xi_x,
        lateral: xi_y,
        spin,
    } = *creepages;
    // Eq. 3.17.
    let area = c * c * g;
    let linear = CreepForces {
        longitudinal: -(area * c11 * xi_x),
        lateral: -(area * (c22 * xi_y + c * c23 * spin)),
        spin_moment: -(area * (-(c * c23 * xi_y) + c * c * c33 * spin)),
    };
    if !saturate {
        return Ok(linear);
    }
    // Eqs. 3.19–3.21; the spin moment is scaled like the forces.
    let limit = contact.normal_force * contact.friction;
    let resultant = linear.longitudinal.hypot(linear.lateral);
    if resultant.value() == 0.0 || limit.value() == 0.0 {
        // At zero creep the cubic's slope is 1: the forces are the linear ones.
        let factor = if limit.value() == 0.0 { 0.0 } else { 1.0 };
        return Ok(CreepForces {
            longitudinal: linear.longitudinal * factor,
            lateral: linear.lateral * factor,
            spin_moment: linear.spin_moment * factor,
        });
    }
    let factor = saturation_factor(resultant, limit);
    Ok(CreepForces {
        longitudinal: linear.longitudinal * factor,
        lateral: linear.lateral * factor,
        spin_moment: linear.spin_moment * factor,
    })
}

/// Eq. 3.20: the resultant `T'` [N] of the linear forces reduced to
/// `T_R` within the limit `μN` [N], returned as the factor `T_R / T'`:
/// `1 − x/3 + x²/27` below `x = T'/μN = 3`, `1/x` above, 1 at zero creep.
pub(crate) fn saturation_factor<S: Scalar>(resultant: S, limit: S) -> S {
    if resultant.value() == 0.0 {
        return S::constant(1.0);
    }
    let x = resultant / limit;
    if x.value() < 3.0 {
        -(x / 3.0) + x * x / 27.0 + 1.0
    } else {
        S::constant(1.0) / x
    }
}

/// Polach's method (O. Polach, *A fast wheel–rail forces calculation
/// computer code*, Vehicle System Dynamics 33 suppl., 1999, pp. 728–739),
/// in this module's sign convention (forces oppose the creepages):
///
/// - resultant creepage `s_C = √(ξx² + ξyC²)`, where `ξyC = ξy + ξsp a`
///   if that is larger in size than `ξy`, else `ξy`;
/// - gradient of tangential stress `ε = π G a b c_jj s_C / (4 μN)`, with
///   `c_jj = √((C11 ξx)² + (C22 ξy)²)/√(ξx² + ξy²)`;
/// - force `F = (2μN/π) (ε/(1 + ε²) + arctan ε)`, along `(ξx, ξy)/s_C`;
/// - the spin's lateral force `F_yS = (9/16) a μN K_M K_S ξsp/s_C`,
///   `K_S = 1 + 6.3 (1 − e^(−a/b))`, `ε_M = 8 G b √(ab) C23 s_C /
///   (3 K_S μN)`, `δ = (ε_M² − 1)/(ε_M² + 1)`, `K_M = ε_M (−δ³/3 + δ²/2 −
///   1/6) + (1 − δ²)^(3/2)/3`. With `1 − δ = 2/(1 + ε_M²)` the bracket is
///   exactly `K_M = (2/3) ε_M/(1 + ε_M²)²`, so `F_yS = G (ab)^(3/2) C23
///   ξsp/(1 + ε_M²)²`: Kalker's linear spin force (eq. 3.17) reduced,
///   with no division by `s_C`.
///
/// Small creepage gives Kalker's linear theory for each pure creepage; with
/// both ξx and ξy the slope is `c_jj`, a mixture of C11 and C22 that depends
/// on the direction, so the law is not differentiable at zero creepage
/// unless C11 = C22 (why the vehicles do not offer it: their Hopf points
/// come from that linearisation). Polach gives no spin moment: `Mz` is
/// Kalker's linear one reduced by the SHE factor of eq. 3.20.
fn polach(
    contact: &CreepContact,
    creepages: &Creepages,
    material: &Material,
) -> Result<CreepForces, CreepError> {
    let [c11, c22, c23, _] = checked_coefficients(contact)?;
    let linear = closed_form_creep_forces(false, contact, creepages, material)?;
    let limit = contact.normal_force * contact.friction;
    if limit == 0.0 {
        return Ok(CreepForces::default());
    }
    let (a, b) = (contact.a, contact.b);
    let g = material.shear_modulus();
    let Creepages {
        longitudinal: xi_x,
        lateral: xi_y,
        spin,
    } = *creepages;
    let combined = xi_y + spin * a;
    let xi_y_c = if combined.abs() > xi_y.abs() {
        combined
    } else {
        xi_y
    };
    let s_c = xi_x.hypot(xi_y_c);
    let s = xi_x.hypot(xi_y);
    // Translational part, along (ξx, ξy)/s_C; s > 0 implies s_C ≥ s > 0.
    let (mut tx, mut ty) = (0.0, 0.0);
    if s > 0.0 {
        let epsilon = std::f64::consts::PI * g * a * b * (c11 * xi_x).hypot(c22 * xi_y) / s * s_c
            / (4.0 * limit);
        let force = 2.0 * limit / std::f64::consts::PI
            * (epsilon / (1.0 + epsilon * epsilon) + epsilon.atan());
        let force_per_creepage = force / s_c;
        tx = -force_per_creepage * xi_x;
        ty = -force_per_creepage * xi_y;
    }
    let shape = 1.0 + 6.3 * (1.0 - (-a / b).exp());
    let epsilon_spin = 8.0 * g * b * (a * b).sqrt() * c23 * s_c / (3.0 * shape * limit);
    let spin_lateral =
        g * (a * b).powf(1.5) * c23 * spin / (1.0 + epsilon_spin * epsilon_spin).powi(2);
    let moment_factor = saturation_factor(linear.longitudinal.hypot(linear.lateral), limit);
    Ok(CreepForces {
        longitudinal: tx,
        lateral: ty - spin_lateral,
        spin_moment: linear.spin_moment * moment_factor,
    })
}

/// Kalker's FASTSIM (Kalker 1982): strips across the ellipse, each swept
/// from the leading edge; the surface traction grows by the rigid slip over
/// the flexibilities `L1 = 8a/(3 G C11)`, `L2 = 8a/(3 G C22)`,
/// `L3 = π a √(a/b)/(4 G C23)` and is capped by `μ p_z` with the parabolic
/// pressure of the simplified theory. Tractions are taken at element centres
/// (exact for the linear growth of the adhesion zone); the pressure is
/// normalised on the grid so that full sliding gives exactly `μN`.
/// FASTSIM's grid: strips across the ellipse, elements along each.
#[derive(Clone, Copy, Debug)]
struct FastsimGrid {
    strips: usize,
    elements: usize,
}

/// Kalker's FASTSIM on `contact` with Kalker's coefficients `[C11, C22,
/// C23]`, shear modulus `g` [Pa] and the grid.
fn fastsim(
    contact: &CreepContact,
    [c11, c22, c23]: [f64; 3],
    g: f64,
    creepages: &Creepages,
    grid: FastsimGrid,
) -> CreepForces {
    let (a, b, normal_force, friction) =
        (contact.a, contact.b, contact.normal_force, contact.friction);
    let FastsimGrid { strips, elements } = grid;
    let l1 = 8.0 * a / (3.0 * g * c11);
    let l2 = 8.0 * a / (3.0 * g * c22);
    let l3 = std::f64::consts::PI * a * (a / b).sqrt() / (4.0 * g * c23);
    let Creepages {
        longitudinal: xi_x,
        lateral: xi_y,
        spin,
    } = *creepages;
    let dy = 2.0 * b / strips as f64;
    // Normalisation of the parabolic pressure on this grid, in closed form:
    // along a strip of half length a c (c = √(1 − η²)) the midpoint sum of
    // (c² − ξ²) over E elements is 2 a c³ (2E² + 1)/(3E²), since the
    // midpoints u of [−1, 1] have Σ u² = (E² − 1)/(3E).
    let e = elements as f64;
    let along_strip = (2.0 * e * e + 1.0) / (3.0 * e * e);
    let pressure_sum: f64 = (0..strips)
        .map(|j| {
            let eta = -1.0 + (j as f64 + 0.5) * 2.0 / strips as f64;
            let c = (1.0 - eta * eta).max(0.0).sqrt();
            2.0 * a * c * c * c * along_strip * dy
        })
        .sum();
    let pressure_scale = if pressure_sum > 0.0 {
        normal_force / pressure_sum
    } else {
        0.0
    };
    let (mut fx, mut fy, mut mz) = (0.0, 0.0, 0.0);
    for j in 0..strips {
        let y = -b + (j as f64 + 0.5) * dy;
        let half = a * (1.0 - (y / b).powi(2)).max(0.0).sqrt();
        let dx = 2.0 * half / elements as f64;
        let (mut px, mut py) = (0.0, 0.0);
        for i in 0..elements {
            let x = half - (i as f64 + 0.5) * dx;
            // Growth over this step (half a step for the first centre).
            let step = if i == 0 { 0.5 * dx } else { dx };
            let x_mid = x + 0.5 * step;
            px += step * (xi_x / l1 - spin * y / l3);
            py += step * (xi_y / l2 + spin * x_mid / l3);
            let bound =
                friction * pressure_scale * (1.0 - (x / a).powi(2) - (y / b).powi(2)).max(0.0);
            let size = px.hypot(py);
            if size > bound {
                let factor = if size > 0.0 { bound / size } else { 0.0 };
                px *= factor;
                py *= factor;
            }
            let area = dx * dy;
            fx += px * area;
            fy += py * area;
            mz += (x * py - y * px) * area;
        }
    }
    CreepForces {
        longitudinal: -fx,
        lateral: -fy,
        spin_moment: -mz,
    }
}
