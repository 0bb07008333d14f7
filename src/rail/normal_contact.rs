//! Non-Hertzian normal contact on a grid: the reference that validates Hertz
//! where Hertz applies and gives the patch where it does not (a jump of rail
//! curvature, thesis fig. 5.9).
//!
//! Elastic half-spaces (Boussinesq): a uniform pressure on a rectangle gives
//! the combined surface displacement `u(x) = (1/(π E*)) ∫∫ p/|x − x'| dA`,
//! integrated in closed form (Love 1929) with the antiderivative
//! `G(x, y) = x asinh(y/|x|) + y asinh(x/|y|)`. With element forces `F ≥ 0`,
//! influence matrix `C` and undeformed separation `h`, the contact problem
//! (separation `h + C F − δ ≥ 0`, complementary to `F ≥ 0`, `Σ F = N`) is the
//! convex QP of Kalker's variational principle
//! ```text
//! minimise ½ Fᵀ C F + hᵀ F   subject to  Σ F = N,  F ≥ 0,
//! ```
//! whose multiplier of the load constraint is the approach `δ`. Solved with
//! Clarabel's interior-point method on the nondimensional form.

use super::hertz::Material;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use thiserror::Error;

/// A rectangular grid of `nx × ny` elements over `[x0, x1] × [y0, y1]` [m]
/// (x longitudinal, y lateral).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactGrid {
    /// First longitudinal grid line [m].
    pub x0: f64,
    /// Last longitudinal grid line [m].
    pub x1: f64,
    /// Longitudinal elements.
    pub nx: usize,
    /// First lateral grid line [m].
    pub y0: f64,
    /// Last lateral grid line [m].
    pub y1: f64,
    /// Lateral elements.
    pub ny: usize,
    /// The separation is even in x about x = 0 (a rolling wheel's is): the
    /// grid must then be too (`x0 = −x1`), and the QP is solved for one
    /// half, its unknowns the element pairs (x, −x): half the unknowns, an
    /// eighth of the dense factorisation's work.
    pub mirror_x: bool,
}

impl ContactGrid {
    /// Element centre `(x, y)` of element `k` (row-major in y then x).
    pub fn centre(&self, k: usize) -> (f64, f64) {
        let (i, j) = (k % self.nx, k / self.nx);
        let dx = (self.x1 - self.x0) / self.nx as f64;
        let dy = (self.y1 - self.y0) / self.ny as f64;
        (
            self.x0 + (i as f64 + 0.5) * dx,
            self.y0 + (j as f64 + 0.5) * dy,
        )
    }

    /// Element size `(dx, dy)` [m].
    pub fn element(&self) -> (f64, f64) {
        (
            (self.x1 - self.x0) / self.nx as f64,
            (self.y1 - self.y0) / self.ny as f64,
        )
    }

    /// Number of elements.
    pub fn len(&self) -> usize {
        self.nx * self.ny
    }

    /// True when the grid has no element.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// The solved contact.
#[derive(Clone, Debug)]
pub struct NormalContactSolution {
    /// Pressure per element [Pa] (row-major as [`ContactGrid::centre`]).
    pub pressure: Vec<f64>,
    /// Approach of the bodies δ [m].
    pub approach: f64,
    /// Area of the elements carrying pressure [m²].
    pub contact_area: f64,
    /// Largest element pressure [Pa].
    pub peak_pressure: f64,
}

/// Why the contact could not be solved.
#[derive(Clone, Debug, PartialEq, Error)]
#[error("{0}")]
pub struct NormalContactError(pub String);

fn antiderivative(x: f64, y: f64) -> f64 {
    let term = |a: f64, b: f64| {
        if a == 0.0 {
            0.0
        } else {
            a * (b / a.abs()).asinh()
        }
    };
    term(x, y) + term(y, x)
}

/// `∫∫ dA / r` over the rectangle `[x1, x2] × [y1, y2]` relative to the
/// field point.
fn rectangle_integral(x1: f64, x2: f64, y1: f64, y2: f64) -> f64 {
    antiderivative(x2, y2) - antiderivative(x1, y2) - antiderivative(x2, y1)
        + antiderivative(x1, y1)
}

/// Solve the normal contact for the undeformed separation `separation(x, y)`
/// [m] and the load `normal_force` [N]. An element whose separation is
/// `+∞` cannot touch and is left out of the QP (its pressure is 0): exact
/// for elements whose separation exceeds the approach, since the elastic
/// displacement only closes gaps smaller than the approach; it keeps the
/// dense QP to the elements that matter.
pub fn solve_normal_contact(
    grid: &ContactGrid,
    separation: impl Fn(f64, f64) -> f64,
    normal_force: f64,
    material: &Material,
) -> Result<NormalContactSolution, NormalContactError> {
    if grid.is_empty()
        || normal_force.is_nan()
        || normal_force <= 0.0
        || grid.x1 <= grid.x0
        || grid.y1 <= grid.y0
    {
        return Err(NormalContactError(
            "need a non-empty grid and a positive normal force".into(),
        ));
    }
    let all = separations(grid, &separation)?;
    let groups = unknown_groups(grid, &all)?;
    let influence = Influence {
        grid,
        e_star: material.contact_modulus(),
    };
    let qp = ReducedQp::new(&influence, &groups, &all, normal_force);
    let (forces, multiplier) = qp.solve()?;
    let area = influence.area();
    let mut pressure = vec![0.0; grid.len()];
    for (group, f) in groups.iter().zip(&forces) {
        for &k in group {
            pressure[k] = f.max(0.0) * normal_force / area;
        }
    }
    // δ from the equality multiplier: C F + h − δ = slack ≥ 0, zero where
    // loaded (the reduced problem's multiplier is the same δ: its objective
    // and its load constraint carry the same group weights).
    let approach = -multiplier * qp.length + qp.h_min;
    let peak = pressure.iter().copied().fold(0.0, f64::max);
    let loaded = pressure.iter().filter(|p| **p > 1e-6 * peak).count();
    Ok(NormalContactSolution {
        pressure,
        approach,
        contact_area: loaded as f64 * area,
        peak_pressure: peak,
    })
}

/// The undeformed separation at every element centre, checked (`+∞` is
/// allowed: an element that cannot touch).
fn separations(
    grid: &ContactGrid,
    separation: &impl Fn(f64, f64) -> f64,
) -> Result<Vec<f64>, NormalContactError> {
    let all: Vec<f64> = (0..grid.len())
        .map(|k| {
            let (x, y) = grid.centre(k);
            separation(x, y)
        })
        .collect();
    if let Some(k) = all
        .iter()
        .position(|h| h.is_nan() || *h == f64::NEG_INFINITY)
    {
        let (x, y) = grid.centre(k);
        return Err(NormalContactError(format!(
            "the separation at ({:.4}, {:.4}) mm is {}",
            x * 1e3,
            y * 1e3,
            all[k]
        )));
    }
    Ok(all)
}

/// The unknowns: the elements that can touch, grouped with their mirror
/// images in x when the grid is mirrored (then both carry one force).
fn unknown_groups(grid: &ContactGrid, all: &[f64]) -> Result<Vec<Vec<usize>>, NormalContactError> {
    if grid.mirror_x && (grid.x0 + grid.x1).abs() > 1e-12 * (grid.x1 - grid.x0) {
        return Err(NormalContactError(format!(
            "a grid mirrored in x must be centred on x = 0 (got x0 = {}, x1 = {})",
            grid.x0, grid.x1
        )));
    }
    let mirror = |k: usize| {
        let (i, j) = (k % grid.nx, k / grid.nx);
        j * grid.nx + (grid.nx - 1 - i)
    };
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for k in (0..grid.len()).filter(|&k| all[k].is_finite()) {
        if !grid.mirror_x {
            groups.push(vec![k]);
            continue;
        }
        let m = mirror(k);
        if (all[m] - all[k]).abs() > 1e-9 * all[k].abs().max(1e-12) {
            let (x, y) = grid.centre(k);
            return Err(NormalContactError(format!(
                "the separation is not even in x at ({:.4}, {:.4}) mm: {} against {} m",
                x * 1e3,
                y * 1e3,
                all[k],
                all[m]
            )));
        }
        match m.cmp(&k) {
            std::cmp::Ordering::Greater => groups.push(vec![k, m]),
            std::cmp::Ordering::Equal => groups.push(vec![k]),
            std::cmp::Ordering::Less => {}
        }
    }
    if groups.is_empty() {
        return Err(NormalContactError(
            "no element of the grid can touch (every separation is infinite)".into(),
        ));
    }
    Ok(groups)
}

/// The half-space influence of the grid's elements on each other.
struct Influence<'a> {
    grid: &'a ContactGrid,
    /// Contact modulus E* [Pa].
    e_star: f64,
}

impl Influence<'_> {
    fn area(&self) -> f64 {
        let (dx, dy) = self.grid.element();
        dx * dy
    }

    /// Displacement at element a per unit force on element b [m/N].
    fn element(&self, a: usize, b: usize) -> f64 {
        let (dx, dy) = self.grid.element();
        let (xa, ya) = self.grid.centre(a);
        let (xb, yb) = self.grid.centre(b);
        let integral = rectangle_integral(
            xb - 0.5 * dx - xa,
            xb + 0.5 * dx - xa,
            yb - 0.5 * dy - ya,
            yb + 0.5 * dy - ya,
        );
        integral / (std::f64::consts::PI * self.e_star * self.area())
    }
}

/// The nondimensional QP over the groups of unknowns: F = N f, lengths by
/// `length`, the self-influence of one element under the whole load, so
/// entries are O(1).
struct ReducedQp {
    p: CscMatrix<f64>,
    q: Vec<f64>,
    weight: Vec<f64>,
    length: f64,
    h_min: f64,
}

impl ReducedQp {
    fn new(influence: &Influence, groups: &[Vec<usize>], all: &[f64], normal_force: f64) -> Self {
        let n = groups.len();
        let h: Vec<f64> = groups.iter().map(|g| all[g[0]]).collect();
        let h_min = h.iter().copied().fold(f64::INFINITY, f64::min);
        // Displacement at the first element of group i per unit force on
        // every element of group j; with the weights below, the reduced QP
        // is the full one restricted to mirror-symmetric forces (the
        // objective counts each pair twice, the same factor as the load
        // constraint's weight 2).
        let group_influence = |i: usize, j: usize| -> f64 {
            let sum: f64 = groups[j]
                .iter()
                .map(|&b| influence.element(groups[i][0], b))
                .sum();
            sum * groups[i].len() as f64
        };
        let weight: Vec<f64> = groups.iter().map(|g| g.len() as f64).collect();
        let length = influence.element(groups[0][0], groups[0][0]) * normal_force;
        let mut column_pointers = Vec::with_capacity(n + 1);
        let mut rows = Vec::with_capacity(n * (n + 1) / 2);
        let mut values = Vec::with_capacity(n * (n + 1) / 2);
        column_pointers.push(0);
        for j in 0..n {
            for i in 0..=j {
                rows.push(i);
                values.push(group_influence(i, j) * normal_force / length);
            }
            column_pointers.push(rows.len());
        }
        let p = CscMatrix::new(n, n, column_pointers, rows, values);
        let q: Vec<f64> = h
            .iter()
            .zip(&weight)
            .map(|(v, w)| w * (v - h_min) / length)
            .collect();
        Self {
            p,
            q,
            weight,
            length,
            h_min,
        }
    }

    /// The forces per group (fractions of the load) and the load
    /// constraint's multiplier, by Clarabel.
    fn solve(&self) -> Result<(Vec<f64>, f64), NormalContactError> {
        let n = self.weight.len();
        // Constraints: Σ w f = 1 (zero cone), −f ≤ 0 (non-negative cone).
        let mut a_pointers = Vec::with_capacity(n + 1);
        let mut a_rows = Vec::with_capacity(2 * n);
        let mut a_values = Vec::with_capacity(2 * n);
        a_pointers.push(0);
        for (j, w) in self.weight.iter().enumerate() {
            a_rows.push(0);
            a_values.push(*w);
            a_rows.push(1 + j);
            a_values.push(-1.0);
            a_pointers.push(a_rows.len());
        }
        let a = CscMatrix::new(n + 1, n, a_pointers, a_rows, a_values);
        let mut b = vec![0.0; n + 1];
        b[0] = 1.0;
        let cones = [
            SupportedConeT::ZeroConeT(1),
            SupportedConeT::NonnegativeConeT(n),
        ];
        let settings = DefaultSettings {
            verbose: false,
            tol_gap_abs: 1e-12,
            tol_gap_rel: 1e-12,
            tol_feas: 1e-12,
            ..DefaultSettings::default()
        };
        let mut solver = DefaultSolver::new(&self.p, &self.q, &a, &b, &cones, settings)
            .map_err(|e| NormalContactError(format!("the QP could not be set up: {e:?}")))?;
        solver.solve();
        match solver.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => {}
            status => {
                return Err(NormalContactError(format!(
                    "the QP solver stopped with {status:?}"
                )))
            }
        }
        Ok((solver.solution.x.clone(), solver.solution.z[0]))
    }
}
