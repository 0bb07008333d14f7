//! `"kind": "ode"` models: equations written as expressions, compiled into a
//! [`System`] with an exact symbolic Jacobian.

use super::file::OdeModelSpec;
use super::FieldError;
use crate::expr::parse::{parse, Ast, Function};
use crate::expr::{compile_model, signed_name, CompiledModel, RESERVED_NAMES};
use crate::system::{central_difference_jacobian, Symmetry, System};
use faer::MatMut;

/// A system whose right-hand side was compiled from text.
#[derive(Clone, Debug)]
pub struct ExpressionSystem {
    states: Vec<String>,
    parameters: Vec<String>,
    defaults: Vec<f64>,
    model: CompiledModel,
    symmetry: Option<Symmetry>,
}

impl ExpressionSystem {
    /// Values of the named definitions at `(t, x, p)`, in the order of
    /// [`ExpressionSystem::definition_names`].
    pub fn definitions(&self, t: f64, x: &[f64], p: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; self.model.definition_names.len()];
        self.model.definitions.evaluate(t, x, p, &mut out);
        out
    }

    /// Names of the definitions, in evaluation order.
    pub fn definition_names(&self) -> &[String] {
        &self.model.definition_names
    }

    /// Number of instructions in the right-hand-side and Jacobian tapes.
    pub fn tape_lengths(&self) -> (usize, usize) {
        (self.model.rhs.len(), self.model.jacobian.len())
    }
}

impl System for ExpressionSystem {
    fn dimension(&self) -> usize {
        self.states.len()
    }
    fn is_autonomous(&self) -> bool {
        !self.model.rhs.reads_time()
    }
    fn state_names(&self) -> &[String] {
        &self.states
    }
    fn parameter_names(&self) -> &[String] {
        &self.parameters
    }
    fn default_parameters(&self) -> Vec<f64> {
        self.defaults.clone()
    }
    fn rhs(&self, t: f64, x: &[f64], p: &[f64], dx: &mut [f64]) {
        self.model.rhs.evaluate(t, x, p, dx);
    }
    fn jacobian(&self, t: f64, x: &[f64], p: &[f64], mut jac: MatMut<'_, f64>) {
        jac.fill(0.0);
        let entries = &self.model.jacobian_entries;
        self.model.jacobian.evaluate_with(t, x, p, |regs, outputs| {
            for (&(i, j), &r) in entries.iter().zip(outputs) {
                jac[(i, j)] = regs[r as usize];
            }
        });
    }
    /// Forward mode over the right-hand side's tape when that is cheaper
    /// than the symbolic Jacobian's tape and the product (few directions,
    /// many non-zero entries: Newton–Picard's columns, a mean-field
    /// coupling), else the Jacobian times the directions.
    fn jacobian_times(
        &self,
        t: f64,
        x: &[f64],
        p: &[f64],
        directions: &[f64],
        k: usize,
        out: &mut [f64],
    ) {
        let forward = self.model.rhs.len() * (k + 1);
        let by_matrix = self.model.jacobian.len() + self.model.jacobian_entries.len() * k;
        if forward < by_matrix {
            self.model
                .rhs
                .derivatives_along(t, x, p, directions, k, out);
        } else {
            crate::system::jacobian_times_by_matrix(
                |jac| self.jacobian(t, x, p, jac),
                self.dimension(),
                directions,
                k,
                out,
            );
        }
    }
    fn has_exact_jacobian(&self) -> bool {
        true
    }
    fn symmetry(&self) -> Option<&Symmetry> {
        self.symmetry.as_ref()
    }
}

/// True for names the expression language accepts as symbols.
pub fn is_identifier(name: &str) -> bool {
    let mut chars = name.chars();
    matches!(chars.next(), Some(c) if c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '.')
}

/// Why `name` cannot name a state, parameter or definition, if it cannot.
fn name_problem(name: &str) -> Option<String> {
    if !is_identifier(name) {
        return Some(format!(
            "'{name}' is not a valid name (letters, digits, '_' and '.', starting with a letter or '_')"
        ));
    }
    if RESERVED_NAMES.contains(&name) || name == "min" || name == "max" {
        return Some(format!("'{name}' is reserved by the expression language"));
    }
    if Function::from_name(name).is_some() {
        return Some(format!("'{name}' is the name of a function"));
    }
    None
}

/// Build and check an expression system. `parameters` are the names and
/// default values from the file, in file order.
pub fn build_ode_system(
    spec: &OdeModelSpec,
    parameters: &[(String, f64)],
) -> Result<ExpressionSystem, FieldError> {
    let states = spec.states.clone();
    if states.is_empty() {
        return Err(FieldError::new(
            "model.states",
            "a model needs at least one state",
        ));
    }
    for (i, s) in states.iter().enumerate() {
        if let Some(message) = name_problem(s) {
            return Err(FieldError::new(format!("model.states[{i}]"), message));
        }
        if states[..i].contains(s) {
            return Err(FieldError::new(
                format!("model.states[{i}]"),
                format!("duplicate state '{s}'"),
            ));
        }
    }
    for (name, value) in parameters {
        let field = format!("parameters.{name}");
        if let Some(message) = name_problem(name) {
            return Err(FieldError::new(field, message));
        }
        if states.contains(name) {
            return Err(FieldError::new(
                field,
                format!("parameter '{name}' has the same name as a state"),
            ));
        }
        if !value.is_finite() {
            return Err(FieldError::new(field, "the value must be a finite number"));
        }
    }
    let parameter_names: Vec<String> = parameters.iter().map(|(n, _)| n.clone()).collect();
    let mut definitions: Vec<(String, Ast)> = Vec::new();
    for (name, text) in spec.definitions.iter() {
        let field = format!("model.definitions.{name}");
        if let Some(message) = name_problem(name) {
            return Err(FieldError::new(field, message));
        }
        if states.iter().any(|s| s == name) {
            return Err(FieldError::new(
                field,
                format!("definition '{name}' has the same name as a state"),
            ));
        }
        if parameter_names.iter().any(|p| p == name) {
            return Err(FieldError::new(
                field,
                format!("definition '{name}' has the same name as a parameter"),
            ));
        }
        let ast = parse(text).map_err(|e| FieldError::new(&field, e.to_string()))?;
        definitions.push((name.to_string(), ast));
    }
    for name in spec.equations.keys() {
        if !states.iter().any(|s| s == name) {
            return Err(FieldError::new(
                format!("model.equations.{name}"),
                format!("'{name}' is not a state (states: {})", states.join(", ")),
            ));
        }
    }
    let mut equations = Vec::with_capacity(states.len());
    for state in &states {
        let field = format!("model.equations.{state}");
        let text = spec.equations.get(state).ok_or_else(|| {
            FieldError::new(
                "model.equations",
                format!("state '{state}' has no equation"),
            )
        })?;
        equations.push(parse(text).map_err(|e| FieldError::new(&field, e.to_string()))?);
    }
    let model = compile_model(&states, &parameter_names, &definitions, &equations)
        .map_err(|e| FieldError::new(e.field, e.message))?;
    let mut system = ExpressionSystem {
        states,
        parameters: parameter_names,
        defaults: parameters.iter().map(|(_, v)| *v).collect(),
        model,
        symmetry: None,
    };
    if let Some(map) = &spec.symmetry {
        let symmetry = parse_symmetry(&system.states, map.iter())?;
        check_invariance(&system, &symmetry)?;
        system.symmetry = Some(symmetry);
    }
    Ok(system)
}

/// Read `"x": "-x"` style entries into a signed permutation.
fn parse_symmetry<'a>(
    states: &[String],
    entries: impl Iterator<Item = (&'a str, &'a String)>,
) -> Result<Symmetry, FieldError> {
    let n = states.len();
    let mut target: Vec<usize> = (0..n).collect();
    let mut sign = vec![1.0; n];
    for (key, value) in entries {
        let field = format!("model.symmetry.{key}");
        let i = states
            .iter()
            .position(|s| s == key)
            .ok_or_else(|| FieldError::new(&field, format!("'{key}' is not a state")))?;
        let ast = parse(value).map_err(|e| FieldError::new(&field, e.to_string()))?;
        let (name, s) = signed_name(&ast).ok_or_else(|| {
            FieldError::new(
                &field,
                format!("'{value}' must be a state or its negative, like \"x\" or \"-x\""),
            )
        })?;
        let j = states
            .iter()
            .position(|st| st == name)
            .ok_or_else(|| FieldError::new(&field, format!("'{name}' is not a state")))?;
        target[i] = j;
        sign[i] = s;
    }
    let symmetry = Symmetry { target, sign };
    if !symmetry.is_involution() {
        // Name the first state where S(S x) differs from x.
        let culprit = (0..n)
            .find(|&i| {
                let j = symmetry.target[i];
                symmetry.target[j] != i || symmetry.sign[i] * symmetry.sign[j] != 1.0
            })
            .unwrap_or(0);
        return Err(FieldError::new(
            "model.symmetry",
            format!(
                "the map is not an involution (applying it twice must give the identity): \
                 '{}' maps to {}'{}', which does not map back to '{}'",
                states[culprit],
                if symmetry.sign[culprit] < 0.0 {
                    "-"
                } else {
                    ""
                },
                states[symmetry.target[culprit]],
                states[culprit]
            ),
        ));
    }
    Ok(symmetry)
}

/// Check `f(S x) = S f(x)` at pseudo-random states (fixed seed) and the
/// file's parameter values. The tolerance `1e-9 (1 + |f|)` allows for
/// rounding in long expressions while catching any real asymmetry. Points
/// where an equation is not finite on both sides are not evidence, so
/// more points are tried (up to 64); a symmetry that cannot be compared at
/// [`SYMMETRY_EVIDENCE`] points for every equation is refused, since
/// half-period shooting relies on it. Finite on one side only is an
/// asymmetry.
fn check_invariance(system: &ExpressionSystem, symmetry: &Symmetry) -> Result<(), FieldError> {
    let n = system.dimension();
    let p = system.default_parameters();
    let mut random = crate::util::SplitMix64::new(0x5eed_b1f0);
    let (mut fx, mut fsx, mut sx) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let mut compared = vec![0usize; n];
    let name = |i: usize| system.state_names()[i].clone();
    for _ in 0..64 {
        if compared.iter().all(|&c| c >= SYMMETRY_EVIDENCE) {
            return Ok(());
        }
        let x: Vec<f64> = (0..n).map(|_| random.uniform(-1.0, 1.0)).collect();
        symmetry.apply(&x, &mut sx);
        system.rhs(0.0, &x, &p, &mut fx);
        system.rhs(0.0, &sx, &p, &mut fsx);
        for i in 0..n {
            let expected = symmetry.sign[i] * fx[symmetry.target[i]];
            match (expected.is_finite(), fsx[i].is_finite()) {
                (false, false) => continue,
                (true, true) => {}
                _ => return Err(asymmetry(fsx[i], expected, &name(i))),
            }
            compared[i] += 1;
            if (fsx[i] - expected).abs() > 1e-9 * (1.0 + expected.abs()) {
                return Err(asymmetry(fsx[i], expected, &name(i)));
            }
        }
    }
    match compared.iter().position(|&c| c < SYMMETRY_EVIDENCE) {
        Some(i) => Err(FieldError::new(
            "model.symmetry",
            format!(
                "the symmetry cannot be verified: the equation for '{}' is not finite at the \
                 test points (states drawn from [-1, 1]), so f(Sx) = S f(x) could be checked at \
                 only {} of 64; half-period shooting relies on the symmetry, remove it or make \
                 the equation defined there",
                name(i),
                compared[i]
            ),
        )),
        None => Ok(()),
    }
}

/// The error of a test point where `f(Sx)` differs from `S f(x)`.
fn asymmetry(image: f64, expected: f64, state: &str) -> FieldError {
    FieldError::new(
        "model.symmetry",
        format!(
            "the equations are not invariant under this symmetry: at a test point f(Sx) = \
             {image:e} but S f(x) = {expected:e} in the equation for '{state}'"
        ),
    )
}

/// Test points at which every equation must be compared before a declared
/// symmetry is accepted.
const SYMMETRY_EVIDENCE: usize = 4;

/// Largest relative difference between the system's Jacobian and central
/// differences at `(t, x, p)`, `max |J - J_fd| / (1 + |J_fd|)`.
pub fn jacobian_discrepancy<S: System + ?Sized>(system: &S, t: f64, x: &[f64], p: &[f64]) -> f64 {
    let n = system.dimension();
    let mut exact = vec![0.0; n * n];
    let mut differences = vec![0.0; n * n];
    system.jacobian(t, x, p, MatMut::from_row_major_slice_mut(&mut exact, n, n));
    central_difference_jacobian(
        system,
        t,
        x,
        p,
        MatMut::from_row_major_slice_mut(&mut differences, n, n),
    );
    exact
        .iter()
        .zip(&differences)
        .map(|(a, b)| (a - b).abs() / (1.0 + b.abs()))
        .fold(0.0, f64::max)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Forward mode over the tape against the symbolic Jacobian times the
    /// same directions, on a model that uses every function and operation
    /// (with a negative base under a constant power, and min/max on both
    /// sides): equal to rounding (1e-12 relative), both being exact.
    #[test]
    fn derivatives_along_directions_equal_the_jacobian_times_them() {
        let spec: OdeModelSpec = serde_json::from_str(
            r#"{"states": ["x", "y", "z", "w"],
                "definitions": {"m": "(x + y + z + w)/4", "q": "x^2 + y^2"},
                "equations": {
                    "x": "sqrt(q + 1) - exp(-z) + ln(2 + w^2) + a*sin(y)*cos(x) + tan(0.3*z)",
                    "y": "tanh(x*w) + sinh(0.2*y) - cosh(0.1*z) + atan(m) + abs(x - y) + sign(w)",
                    "z": "x^a + y^(-2) * 0 + (z - 3)^3 + (q + 1)^(0.5*w) + (-2)^2 * x / (1 + y^2)",
                    "w": "min(x, y) - max(z, 2*w) + m*(x - m) - a^2*w"}}"#,
        )
        .unwrap();
        let system = build_ode_system(&spec, &[("a".to_string(), 1.5)]).unwrap();
        let n = 4;
        let p = [1.5];
        for (s, x) in [
            [0.7, -0.4, 0.3, 1.1],
            [1.3, 0.9, -0.8, -0.5],
            [0.2, 2.0, 1.7, 0.05],
        ]
        .iter()
        .enumerate()
        {
            let k = 3;
            let directions: Vec<f64> = (0..n * k)
                .map(|i| ((i * 7 + s * 3) % 11) as f64 / 5.0 - 1.0)
                .collect();
            let mut forward = vec![0.0; n * k];
            system
                .model
                .rhs
                .derivatives_along(0.0, x, &p, &directions, k, &mut forward);
            let mut by_matrix = vec![0.0; n * k];
            crate::system::jacobian_times_by_matrix(
                |jac| system.jacobian(0.0, x, &p, jac),
                n,
                &directions,
                k,
                &mut by_matrix,
            );
            for (a, b) in forward.iter().zip(&by_matrix) {
                assert!(
                    (a - b).abs() <= 1e-12 * (1.0 + b.abs()),
                    "{forward:?} against {by_matrix:?}"
                );
            }
        }
    }
}
