//! Problem files: every bundled problem loads and has an exact Jacobian that
//! matches central differences; every malformed file is refused with a message
//! that names the file, the field and what is wrong.

use bifur::models::{load_problem, problem_from_text};
use bifur::problem::ode_model::jacobian_discrepancy;
use bifur::util::SplitMix64;
use std::path::{Path, PathBuf};

fn problems_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("problems")
}

#[test]
fn every_bundled_problem_has_a_jacobian_matching_central_differences() {
    // Truth: central differences with h = ε^(1/3)·max(|x|,1) are accurate to
    // about 1e-10 relative on these smooth polynomials; the issue's bound for
    // the symbolic Jacobian is 1e-6 relative.
    let mut count = 0;
    for entry in std::fs::read_dir(problems_dir()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "json") {
            continue;
        }
        // Railway vehicles (exact Jacobians too) have their own test on
        // states inside their geometry tables (tests/suite/vehicle.rs).
        let spec: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        if spec["model"]["kind"] == "railway" {
            continue;
        }
        let problem = load_problem(&path).unwrap_or_else(|e| panic!("{e}"));
        let system = problem.system.as_ref();
        if !system.has_exact_jacobian() {
            continue;
        }
        let mut random = SplitMix64::new(7);
        for _ in 0..20 {
            let x: Vec<f64> = problem
                .initial_state
                .iter()
                .map(|v| v + random.uniform(-2.0, 2.0))
                .collect();
            let discrepancy = jacobian_discrepancy(system, 0.3, &x, &problem.parameters);
            assert!(discrepancy < 1e-6, "{}: {discrepancy:e}", path.display());
        }
        count += 1;
    }
    assert!(
        count >= 5,
        "expected the five bundled ODE problems, found {count}"
    );
}

/// Load `text` as a problem and return the error message.
fn error_of(text: &str) -> String {
    match problem_from_text(text, Path::new("problems/broken.json")) {
        Ok(_) => panic!("the file must be refused:\n{text}"),
        Err(e) => e.to_string(),
    }
}

/// A valid base file with one part replaced.
fn bautin_with(replace: &str, with: &str) -> String {
    let base = std::fs::read_to_string(problems_dir().join("bautin.json")).unwrap();
    assert!(
        base.contains(replace),
        "fixture text '{replace}' not in bautin.json"
    );
    base.replacen(replace, with, 1)
}

fn assert_mentions(message: &str, fragments: &[&str]) {
    assert!(
        message.starts_with("problems/broken.json"),
        "file not named: {message}"
    );
    for fragment in fragments {
        assert!(
            message.contains(fragment),
            "'{fragment}' missing from: {message}"
        );
    }
}

#[test]
fn json_syntax_error_gives_line_and_column() {
    let message =
        error_of("{\n  \"format\": \"bifur.problem/1\",\n  \"name\": \"x\"\n  \"model\": {}\n}");
    assert_mentions(&message, &["line 4", "column"]);
}

#[test]
fn unknown_symbol_names_equation_and_symbol() {
    let message = error_of(&bautin_with("radial*x - y", "radial*x - y + gamma*x"));
    assert_mentions(
        &message,
        &["model.equations.x", "unknown symbol 'gamma'", "column 16"],
    );
}

#[test]
fn state_without_equation() {
    let message = error_of(&bautin_with(",\n      \"y\": \"x + radial*y\"", ""));
    assert_mentions(&message, &["model.equations", "state 'y' has no equation"]);
}

#[test]
fn equation_for_something_that_is_not_a_state() {
    let message = error_of(&bautin_with(
        "\"y\": \"x + radial*y\"",
        "\"y\": \"x + radial*y\", \"w\": \"1\"",
    ));
    assert_mentions(&message, &["model.equations.w", "'w' is not a state"]);
}

#[test]
fn duplicate_state_name() {
    let message = error_of(&bautin_with(
        "\"states\": [\"x\", \"y\"]",
        "\"states\": [\"x\", \"y\", \"x\"]",
    ));
    assert_mentions(&message, &["model.states[2]", "duplicate state 'x'"]);
}

#[test]
fn duplicate_json_key() {
    let message = error_of(&bautin_with("\"mu\": -0.1,", "\"mu\": -0.1, \"mu\": 0.2,"));
    assert_mentions(&message, &["parameters", "duplicate key 'mu'"]);
}

#[test]
fn parameter_colliding_with_a_state() {
    let message = error_of(&bautin_with("\"mu\": -0.1,", "\"mu\": -0.1, \"x\": 1.0,"));
    assert_mentions(&message, &["parameters.x", "same name as a state"]);
}

#[test]
fn definition_colliding_with_a_parameter() {
    let message = error_of(&bautin_with(
        "\"r2\": \"x^2 + y^2\"",
        "\"r2\": \"x^2 + y^2\", \"mu\": \"1\"",
    ));
    assert_mentions(
        &message,
        &["model.definitions.mu", "same name as a parameter"],
    );
}

#[test]
fn definitions_in_a_cycle() {
    let message = error_of(&bautin_with(
        "\"r2\": \"x^2 + y^2\"",
        "\"r2\": \"radial + x^2\"",
    ));
    assert_mentions(
        &message,
        &["model.definitions", "cycle", "r2 -> radial -> r2"],
    );
}

#[test]
fn symmetry_that_is_not_an_involution() {
    let message = error_of(&bautin_with(
        "\"symmetry\": {\"x\": \"-x\", \"y\": \"-y\"}",
        "\"symmetry\": {\"x\": \"y\", \"y\": \"-x\"}",
    ));
    assert_mentions(&message, &["model.symmetry", "not an involution"]);
}

#[test]
fn symmetry_that_does_not_leave_the_equations_invariant() {
    // (x, y) -> (x, -y) is an involution but reverses the rotation of the
    // Bautin flow, so f(Sx) != S f(x).
    let message = error_of(&bautin_with(
        "\"symmetry\": {\"x\": \"-x\", \"y\": \"-y\"}",
        "\"symmetry\": {\"x\": \"x\", \"y\": \"-y\"}",
    ));
    assert_mentions(&message, &["model.symmetry", "not invariant"]);
}

#[test]
fn symmetry_entry_that_is_not_a_signed_state() {
    let message = error_of(&bautin_with(
        "\"x\": \"-x\", \"y\": \"-y\"",
        "\"x\": \"-2*x\", \"y\": \"-y\"",
    ));
    assert_mentions(&message, &["model.symmetry.x", "a state or its negative"]);
}

#[test]
fn wrong_format_string() {
    let message = error_of(&bautin_with("bifur.problem/1", "bifur.problem/9"));
    assert_mentions(
        &message,
        &[
            "field 'format'",
            "bifur.problem/9",
            "expected 'bifur.problem/1'",
        ],
    );
}

#[test]
fn misspelt_field() {
    let message = error_of(&bautin_with("\"initial_state\"", "\"initial_stat\""));
    assert_mentions(&message, &["unknown field `initial_stat`"]);
}

#[test]
fn parameter_of_the_wrong_type() {
    let message = error_of(&bautin_with("\"mu\": -0.1", "\"mu\": \"fast\""));
    assert_mentions(&message, &["parameters.mu", "invalid type"]);
}

#[test]
fn initial_state_for_an_unknown_state() {
    let message = error_of(&bautin_with(
        "\"initial_state\": {\"x\": 0.1",
        "\"initial_state\": {\"q\": 0.1",
    ));
    assert_mentions(&message, &["initial_state.q", "'q' is not a state"]);
}

#[test]
fn syntax_error_inside_an_equation() {
    let message = error_of(&bautin_with("x + radial*y", "x + radial*(y"));
    assert_mentions(
        &message,
        &["model.equations.y", "column 14", "expected ')'"],
    );
}

#[test]
fn unknown_model_kind() {
    let message = error_of(&bautin_with("\"kind\": \"ode\"", "\"kind\": \"pde\""));
    assert_mentions(&message, &["unknown variant `pde`"]);
}

#[test]
fn reserved_and_invalid_names() {
    let message = error_of(&bautin_with("\"mu\": -0.1,", "\"mu\": -0.1, \"t\": 1.0,"));
    assert_mentions(&message, &["parameters.t", "reserved"]);
    let message = error_of(&bautin_with(
        "\"states\": [\"x\", \"y\"]",
        "\"states\": [\"x\", \"y\", \"2z\"]",
    ));
    assert_mentions(&message, &["model.states[2]", "not a valid name"]);
}

#[test]
fn overrides_are_checked() {
    let mut problem = load_problem(&problems_dir().join("lorenz.json")).unwrap();
    assert!(problem.set_parameter("r", 470.0 / 19.0).is_ok());
    let error = problem.set_parameter("rho", 1.0).unwrap_err().to_string();
    assert!(
        error.contains("'rho' is not a parameter") && error.contains("sigma, r, b"),
        "{error}"
    );
    let error = problem.set_initial_state("w", 1.0).unwrap_err().to_string();
    assert!(
        error.contains("'w' is not a state") && error.contains("x, y, z"),
        "{error}"
    );
    assert!(problem.set_parameter("r", f64::NAN).is_err());
}

#[test]
fn a_symmetry_that_cannot_be_verified_is_refused() {
    // 1e-300 sqrt(x^2 - 4) (no effect where defined) is not finite for any state drawn from [-1, 1] (the
    // test points), so f(Sx) = S f(x) cannot be checked: it used to be
    // accepted unverified.
    let text = r#"{"format": "bifur.problem/1", "name": "broken",
        "model": {"kind": "ode", "states": ["x", "y"],
                  "equations": {"x": "y", "y": "-x + 1e-300*sqrt(x^2 - 4)"},
                  "symmetry": {"x": "-x", "y": "-y"}},
        "parameters": {}, "initial_state": {"x": 3.0, "y": 0.0}}"#;
    let message = error_of(text);
    assert_mentions(
        &message,
        &["model.symmetry", "cannot be verified", "equation for 'y'"],
    );
    // Finite on one side only is an asymmetry: sqrt(x) under x -> -x.
    let text = text.replace(
        "1e-300*sqrt(x^2 - 4)",
        "1e-300*sqrt(x + 1.5) + 1e-300*sqrt(1.5 - x)",
    );
    assert!(problem_from_text(&text, Path::new("problems/broken.json")).is_ok());
    let text = r#"{"format": "bifur.problem/1", "name": "broken",
        "model": {"kind": "ode", "states": ["x", "y"],
                  "equations": {"x": "y", "y": "-x + 1e-300*sqrt(x)"},
                  "symmetry": {"x": "-x", "y": "-y"}},
        "parameters": {}, "initial_state": {"x": 0.5, "y": 0.0}}"#;
    assert_mentions(&error_of(text), &["model.symmetry", "not invariant"]);
}
