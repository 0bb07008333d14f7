//! The one trait the engine knows: a parameterised system of first-order ODEs
//! `dx/dt = f(t, x; p)` with named states and parameters.
//!
//! Nothing railway-specific lives at or above this level: the integrators (`ode`),
//! the continuation engine (`cont`) and the brute-force tools only ever see a
//! [`System`].

use crate::numeric::difference;
use faer::MatMut;

/// A Z2 symmetry given as a signed permutation of the states:
/// `(S x)[i] = sign[i] * x[target[i]]`, with `f(S x) = S f(x)` for every `x`.
///
/// For railway vehicles on straight track `S` flips lateral, roll and yaw
/// coordinates and swaps left/right element states.
#[derive(Clone, Debug, PartialEq)]
pub struct Symmetry {
    /// `target[i]` is the state whose value (times `sign[i]`) becomes state `i`.
    pub target: Vec<usize>,
    /// `+1.0` or `-1.0` for each state.
    pub sign: Vec<f64>,
}

impl Symmetry {
    /// Apply the symmetry: `out = S x`.
    pub fn apply(&self, x: &[f64], out: &mut [f64]) {
        for i in 0..self.target.len() {
            out[i] = self.sign[i] * x[self.target[i]];
        }
    }

    /// `S x` as a new vector.
    pub fn applied(&self, x: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; x.len()];
        self.apply(x, &mut out);
        out
    }

    /// `S A` for a matrix `A` with one row per state (a monodromy, a
    /// block of its columns).
    pub fn applied_to_rows(&self, a: &faer::Mat<f64>) -> faer::Mat<f64> {
        faer::Mat::from_fn(a.nrows(), a.ncols(), |r, c| {
            self.sign[r] * a[(self.target[r], c)]
        })
    }

    /// True when `S` is a signed permutation with `S S = I`.
    pub fn is_involution(&self) -> bool {
        let n = self.target.len();
        if self.sign.len() != n {
            return false;
        }
        (0..n).all(|i| {
            let j = self.target[i];
            j < n && self.target[j] == i && self.sign[i] * self.sign[j] == 1.0
        })
    }
}

/// A parameterised ODE system `dx/dt = f(t, x; p)`.
///
/// Implementations must be `Sync`: shooting segments and numerical
/// differentiation columns run on several threads at once.
pub trait System: Sync {
    /// Number of states `n`.
    fn dimension(&self) -> usize;

    /// Names of the states, in the order of the state vector (length `n`).
    fn state_names(&self) -> &[String];

    /// Names of the parameters, in the order of the parameter vector.
    fn parameter_names(&self) -> &[String];

    /// Default parameter values, in the order of [`System::parameter_names`].
    fn default_parameters(&self) -> Vec<f64>;

    /// Right-hand side: `dx = f(t, x; p)`.
    fn rhs(&self, t: f64, x: &[f64], p: &[f64], dx: &mut [f64]);

    /// Jacobian `J[(i, j)] = ∂f_i/∂x_j` into the `n × n` matrix `jac`
    /// (the caller chooses its storage; every entry is written).
    ///
    /// The default uses scaled central differences,
    /// `h_j = ε^(1/3) max(|x_j|, s_j)` with `s_j` the state's typical size
    /// ([`System::typical_size`]), whose truncation and rounding errors
    /// balance at about `ε^(2/3) ≈ 4e-11` relative.
    fn jacobian(&self, t: f64, x: &[f64], p: &[f64], jac: MatMut<'_, f64>) {
        central_difference_jacobian(self, t, x, p, jac);
    }

    /// `J(t, x; p) V` for the `n × k` matrix `directions` (row-major, one
    /// row per state) into `out` (`n × k`, row-major): the directional
    /// derivatives that variational equations for `k` columns need. The
    /// default forms the Jacobian and multiplies ([`jacobian_times_by_matrix`]);
    /// a model that differentiates along directions directly overrides it.
    fn jacobian_times(
        &self,
        t: f64,
        x: &[f64],
        p: &[f64],
        directions: &[f64],
        k: usize,
        out: &mut [f64],
    ) {
        jacobian_times_by_matrix(
            |jac| self.jacobian(t, x, p, jac),
            self.dimension(),
            directions,
            k,
            out,
        );
    }

    /// The system at the fixed parameters `p`, for the many evaluations of
    /// an integration or a Newton step: what depends on the parameters
    /// alone (a vehicle's numbers from their expressions, the constant part
    /// of its Jacobian) is computed once here, not on every call. The
    /// default binds `p` to [`System::rhs`] and [`System::jacobian`].
    fn bind(&self, p: &[f64]) -> Box<dyn BoundSystem + '_> {
        Box::new(PlainBound {
            system: self,
            parameters: p.to_vec(),
        })
    }

    /// True when [`System::jacobian`] is exact (analytic or symbolic), not a
    /// finite-difference approximation.
    fn has_exact_jacobian(&self) -> bool {
        false
    }

    /// A typical size of state `i` in its units (default 1): finite
    /// differences step by `ε^(1/3) max(|x_i|, size)`, so states that are
    /// naturally small (railway displacements in metres, ~1e-3) are not
    /// perturbed by a large fraction of their motion.
    fn typical_size(&self, _i: usize) -> f64 {
        1.0
    }

    /// Why the parameter values `p` lie outside the model's domain (a
    /// speed it divides by, a mass that must be positive), or `Ok`. Runs
    /// check it at every value they use: `--set`, each cell of a map and
    /// each step of a continuation, which stops at the boundary. Default:
    /// every value finite.
    fn check_parameters(&self, p: &[f64]) -> Result<(), String> {
        check_finite_parameters(self.parameter_names(), p)
    }

    /// The SI unit of state `i`, where the system fixes it (a vehicle's
    /// displacements are in m, its angles in rad); default none, the
    /// problem file may give units instead.
    fn state_unit(&self, _i: usize) -> Option<&'static str> {
        None
    }

    /// The scale of the states' changes along a branch, in their units
    /// (default 1): `continue` counts the states in this unit in the
    /// arclength (state weight 1/scale²), so that a fold of cycles whose
    /// amplitude grows by millimetres while the speed hardly moves is
    /// rounded with steps of useful size. Vehicles: 1e-2 (their lateral
    /// motions reach flange contact at about 10 mm).
    fn arclength_scale(&self) -> f64 {
        1.0
    }

    /// Complete a start of which only the states flagged in `given` were
    /// chosen (by `--x0`, or an exploration's start): a system whose other
    /// states must follow them for the start to be meaningful sets those
    /// (a railway wheelset displaced onto its flange is seated on the
    /// rails, rather than started metres into them). Returns one line per
    /// change, for the user. Default: nothing to complete.
    fn complete_start(&self, _p: &[f64], _x: &mut [f64], _given: &[bool]) -> Vec<String> {
        Vec::new()
    }

    /// Why the right-hand side is not finite at `(t, x; p)`, in the model's
    /// terms (which term of which equation: a wheelset outside its
    /// geometry table with the table's range, a wheel off the beam track),
    /// or `None` when the model cannot tell. Integrations ask it only
    /// after they failed, so it may be slow.
    fn explain_non_finite(&self, _t: f64, _x: &[f64], _p: &[f64]) -> Option<String> {
        None
    }

    /// Names of quantities computed from the state that time series carry
    /// after the states (a rail's displacement under a wheel, say); default
    /// none.
    fn output_names(&self) -> Vec<String> {
        Vec::new()
    }

    /// The values of [`System::output_names`] at `(t, x)` with parameters
    /// `p`, into `out`.
    fn outputs(&self, _t: f64, _x: &[f64], _p: &[f64], _out: &mut [f64]) {}

    /// The SI unit of output `i` of [`System::output_names`], where the
    /// system fixes it; default none.
    fn output_unit(&self, _i: usize) -> Option<&'static str> {
        None
    }

    /// Coordinates of the state at which the right-hand side has kinks (a
    /// table's knots), for the integrators ([`Breakpoints`]).
    /// Default: none.
    fn breakpoints(&self) -> &[Breakpoints] {
        &[]
    }

    /// False when the right-hand side depends on time (a vehicle on track
    /// irregularities): equilibria and periodic orbits of the engine assume
    /// it does not.
    fn is_autonomous(&self) -> bool {
        true
    }

    /// The Z2 symmetry of the system, if it has one.
    fn symmetry(&self) -> Option<&Symmetry> {
        None
    }

    /// Index of a state by name.
    fn state_index(&self, name: &str) -> Option<usize> {
        self.state_names().iter().position(|s| s == name)
    }

    /// Index of a parameter by name.
    fn parameter_index(&self, name: &str) -> Option<usize> {
        self.parameter_names().iter().position(|s| s == name)
    }
}

/// A [`System`] with its parameters bound ([`System::bind`]).
pub trait BoundSystem: Sync {
    /// The parameters bound.
    fn parameters(&self) -> &[f64];
    /// `dx = f(t, x; p)`.
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]);
    /// `J = ∂f/∂x` at `(t, x; p)` into the `n × n` matrix `jac`.
    fn jacobian(&self, t: f64, x: &[f64], jac: MatMut<'_, f64>);
    /// [`System::explain_non_finite`] at the bound parameters.
    fn explain_non_finite(&self, t: f64, x: &[f64]) -> Option<String>;
    /// [`System::jacobian_times`] at the bound parameters. Default: the
    /// Jacobian times `directions`.
    fn jacobian_times(&self, t: f64, x: &[f64], directions: &[f64], k: usize, out: &mut [f64]) {
        let n = x.len();
        jacobian_times_by_matrix(|jac| self.jacobian(t, x, jac), n, directions, k, out);
    }
}

thread_local! {
    static JACOBIAN: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// `J V` with `J` written by `fill_jacobian` into an `n × n` buffer:
/// row by row over the non-zeros of `J` when it is sparse (railway models),
/// by faer's blocked product when it is dense. `directions` and `out` are
/// `n × k`, row-major.
pub fn jacobian_times_by_matrix(
    fill_jacobian: impl FnOnce(MatMut<'_, f64>),
    n: usize,
    directions: &[f64],
    k: usize,
    out: &mut [f64],
) {
    JACOBIAN.with(|cell| {
        let mut jac = cell.borrow_mut();
        jac.resize(n * n, 0.0);
        fill_jacobian(MatMut::from_row_major_slice_mut(&mut jac[..], n, n));
        let nonzeros = jac.iter().filter(|v| **v != 0.0).count();
        if 4 * nonzeros < n * n {
            out.fill(0.0);
            for i in 0..n {
                let row = &mut out[i * k..(i + 1) * k];
                for j in 0..n {
                    let a = jac[i * n + j];
                    if a != 0.0 {
                        for (o, v) in row.iter_mut().zip(&directions[j * k..(j + 1) * k]) {
                            *o += a * v;
                        }
                    }
                }
            }
        } else {
            faer::linalg::matmul::matmul(
                MatMut::from_row_major_slice_mut(out, n, k),
                faer::Accum::Replace,
                faer::MatRef::from_row_major_slice(&jac[..], n, n),
                faer::MatRef::from_row_major_slice(directions, n, k),
                1.0,
                faer::Par::Seq,
            );
        }
    });
}

/// The default binding: the parameters kept beside the system.
struct PlainBound<'a, S: System + ?Sized> {
    system: &'a S,
    parameters: Vec<f64>,
}

impl<S: System + ?Sized> BoundSystem for PlainBound<'_, S> {
    fn parameters(&self) -> &[f64] {
        &self.parameters
    }
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        self.system.rhs(t, x, &self.parameters, dx);
    }
    fn jacobian(&self, t: f64, x: &[f64], jac: MatMut<'_, f64>) {
        self.system.jacobian(t, x, &self.parameters, jac);
    }
    fn explain_non_finite(&self, t: f64, x: &[f64]) -> Option<String> {
        self.system.explain_non_finite(t, x, &self.parameters)
    }
    fn jacobian_times(&self, t: f64, x: &[f64], directions: &[f64], k: usize, out: &mut [f64]) {
        self.system
            .jacobian_times(t, x, &self.parameters, directions, k, out);
    }
}

/// Jacobian of `system` by scaled central differences into the `n × n`
/// matrix `jac`, step `ε^(1/3) max(|x_j|, typical size of j)`.
pub fn central_difference_jacobian<S: System + ?Sized>(
    system: &S,
    t: f64,
    x: &[f64],
    p: &[f64],
    mut jac: MatMut<'_, f64>,
) {
    let n = system.dimension();
    let bound = system.bind(p);
    let mut columns = ColumnDifference::new(x, n);
    for j in 0..n {
        let h = columns.step(system, j);
        columns.difference(bound.as_ref(), t, j, h);
        for i in 0..n {
            jac[(i, j)] = columns.column[i];
        }
    }
}

/// The equilibrium Jacobian: the system's own when exact, otherwise
/// [`extrapolated_difference_jacobian`] — an equilibrium is where a kink in
/// a right-hand side (creep saturation at zero creep) biases a plain central
/// difference, and equilibria are cheap enough for twice the evaluations.
/// Orbits keep [`System::jacobian`]: their states cross such kinks only at
/// isolated instants. Used for eigenvalues, Hopf points and curves.
pub fn equilibrium_jacobian<S: System + ?Sized>(
    system: &S,
    t: f64,
    x: &[f64],
    p: &[f64],
    jac: MatMut<'_, f64>,
) {
    if system.has_exact_jacobian() {
        system.jacobian(t, x, p, jac);
    } else {
        extrapolated_difference_jacobian(system, t, x, p, jac);
    }
}

/// Jacobian of `system` by Richardson's extrapolation of two scaled central
/// differences (steps h and h/2, `2 J(h/2) − J(h)`): for a right-hand side
/// with a kink in its second derivative — a creep force `T (1 − |T|/3μN)`
/// at zero creep, which is a railway vehicle's equilibrium — the central
/// difference is off by a term linear in h, which this removes; for smooth
/// ones the error stays O(h²). Twice the cost of
/// [`central_difference_jacobian`].
pub fn extrapolated_difference_jacobian<S: System + ?Sized>(
    system: &S,
    t: f64,
    x: &[f64],
    p: &[f64],
    mut jac: MatMut<'_, f64>,
) {
    let n = system.dimension();
    let bound = system.bind(p);
    let mut columns = ColumnDifference::new(x, n);
    let mut coarse = vec![0.0; n];
    for j in 0..n {
        let h = columns.step(system, j);
        columns.difference(bound.as_ref(), t, j, h);
        coarse.copy_from_slice(&columns.column);
        columns.difference(bound.as_ref(), t, j, 0.5 * h);
        for i in 0..n {
            jac[(i, j)] = 2.0 * columns.column[i] - coarse[i];
        }
    }
}

/// One column of a central-difference Jacobian at a time, with its work
/// arrays.
struct ColumnDifference {
    x: Vec<f64>,
    shifted: Vec<f64>,
    plus: Vec<f64>,
    minus: Vec<f64>,
    column: Vec<f64>,
}

impl ColumnDifference {
    fn new(x: &[f64], n: usize) -> Self {
        Self {
            x: x.to_vec(),
            shifted: x.to_vec(),
            plus: vec![0.0; n],
            minus: vec![0.0; n],
            column: vec![0.0; n],
        }
    }

    /// The rule's step for state `j` ([`difference::step`] with the
    /// state's typical size).
    fn step<S: System + ?Sized>(&self, system: &S, j: usize) -> f64 {
        difference::step(self.x[j], system.typical_size(j))
    }

    /// `∂f/∂x_j` by a central difference with step `h` into `column`.
    fn difference(&mut self, system: &dyn BoundSystem, t: f64, j: usize, h: f64) {
        let x = self.x[j];
        let shifted = &mut self.shifted;
        difference::central_with_step(
            x,
            h,
            &mut self.plus,
            &mut self.minus,
            &mut self.column,
            |v, out| {
                shifted[j] = v;
                system.rhs(t, shifted, out);
            },
        );
        self.shifted[j] = x;
    }
}

/// The default of [`System::check_parameters`]: every value finite, else
/// the first that is not, by `names`.
pub fn check_finite_parameters(names: &[String], p: &[f64]) -> Result<(), String> {
    match p.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(format!("parameter '{}' = {} is not finite", names[i], p[i])),
        None => Ok(()),
    }
}

/// Values of the coordinate `g(x) = Σ c_i x_i` at which the right-hand side
/// has a kink.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Breakpoints {
    /// `(state index, coefficient)` pairs of the coordinate.
    pub coordinate: Vec<(usize, f64)>,
    /// The coordinate's kinks, ascending, in the coordinate's units.
    pub values: Vec<f64>,
}

impl Breakpoints {
    /// `values` sorted, with duplicates (closer than 1e-15 of their size) removed.
    pub fn new(coordinate: Vec<(usize, f64)>, mut values: Vec<f64>) -> Self {
        values.retain(|v| v.is_finite());
        values.sort_by(f64::total_cmp);
        values.dedup_by(|a, b| (*a - *b).abs() <= 1e-15 * a.abs().max(b.abs()));
        Self { coordinate, values }
    }

    /// The coordinate at the state or rate vector `x`.
    pub fn value(&self, x: &[f64]) -> f64 {
        self.coordinate.iter().map(|&(i, c)| c * x[i]).sum()
    }

    /// The kink nearest `from` strictly between `from` and `to` (further
    /// than `margin` from both), if any.
    pub fn first_between(&self, from: f64, to: f64, margin: f64) -> Option<f64> {
        let (low, high) = (from.min(to) + margin, from.max(to) - margin);
        if low >= high {
            return None;
        }
        let start = self.values.partition_point(|&v| v <= low);
        let end = self.values.partition_point(|&v| v < high);
        if start >= end {
            return None;
        }
        Some(if to > from {
            self.values[start]
        } else {
            self.values[end - 1]
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_kink_between_two_values_in_either_direction() {
        let points = Breakpoints::new(vec![(0, 1.0)], vec![0.3, -0.1, 0.1, 0.1, 0.5]);
        assert_eq!(points.values, vec![-0.1, 0.1, 0.3, 0.5]);
        assert_eq!(points.first_between(0.0, 0.4, 1e-12), Some(0.1));
        assert_eq!(points.first_between(0.4, 0.0, 1e-12), Some(0.3));
        assert_eq!(points.first_between(0.1, 0.2, 1e-12), None);
        // A start on a kink does not count it again.
        assert_eq!(points.first_between(0.1, 0.4, 1e-12), Some(0.3));
        assert_eq!(points.first_between(0.6, 0.7, 1e-12), None);
    }

    #[test]
    fn involution_check() {
        let flip = Symmetry {
            target: vec![1, 0, 2],
            sign: vec![-1.0, -1.0, 1.0],
        };
        assert!(flip.is_involution());
        assert_eq!(flip.applied(&[1.0, 2.0, 3.0]), vec![-2.0, -1.0, 3.0]);
        let not_involution = Symmetry {
            target: vec![1, 2, 0],
            sign: vec![1.0; 3],
        };
        assert!(!not_involution.is_involution());
        let odd_sign = Symmetry {
            target: vec![1, 0],
            sign: vec![1.0, -1.0],
        };
        assert!(!odd_sign.is_involution());
    }
}
