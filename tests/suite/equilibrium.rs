//! Equilibrium continuation against closed-form Hopf points, folds and branch
//! points.

use crate::common;
use common::Collect;

use bifur::cont::equilibrium::EquilibriumProblem;
use bifur::cont::{trace_branch, ContinuationParams, SpecialKind, SpecialPoint};
use bifur::models::{load_problem, problem_from_text};
use bifur::problem::Problem;
use std::path::Path;

/// Trace equilibria of `problem` in parameter `par` from state `x0` at value
/// `p0`, upwards, over `range`.
fn trace(
    problem: &Problem,
    par: &str,
    x0: &[f64],
    p0: f64,
    range: (f64, f64),
    direction: f64,
) -> Collect {
    let system = problem.system.as_ref();
    let index = system.parameter_index(par).unwrap();
    let mut parameters = problem.parameters.clone();
    parameters[index] = p0;
    let mut eq = EquilibriumProblem::new(system, parameters, index);
    let mut guess = x0.to_vec();
    guess.push(p0);
    let mut constraint = vec![0.0; guess.len()];
    *constraint.last_mut().unwrap() = 1.0;
    let orientation: Vec<f64> = constraint.iter().map(|c| c * direction).collect();
    let params = ContinuationParams {
        parameter_min: range.0,
        parameter_max: range.1,
        max_points: 2000,
        ..Default::default()
    };
    let mut collect = Collect::default();
    trace_branch(
        &mut eq,
        &guess,
        &constraint,
        &orientation,
        &params,
        &mut collect,
    )
    .unwrap();
    collect
}

fn bundled(name: &str) -> Problem {
    load_problem(&Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("problems/{name}.json")))
        .unwrap()
}

fn inline(text: &str) -> Problem {
    problem_from_text(text, Path::new("inline.json")).unwrap()
}

fn only(collect: &Collect, kind: SpecialKind) -> &SpecialPoint {
    let found: Vec<_> = collect.special.iter().filter(|s| s.kind == kind).collect();
    assert_eq!(
        found.len(),
        1,
        "{:?}",
        collect
            .special
            .iter()
            .map(|s| (s.kind, s.point.parameter()))
            .collect::<Vec<_>>()
    );
    found[0]
}

#[test]
fn lorenz_hopf_point_of_the_nontrivial_equilibria() {
    // Truth: C± = (±√(b(r−1)), ±√(b(r−1)), r−1) lose stability where the
    // characteristic polynomial λ³ + (σ+b+1)λ² + b(σ+r)λ + 2bσ(r−1) has
    // roots ±iω: r = σ(σ+b+3)/(σ−b−1) = 470/19, ω² = b(σ + r). Issue bound 1e-7.
    let problem = bundled("lorenz");
    let b: f64 = 8.0 / 3.0;
    let c = (b * 27.0).sqrt();
    let collect = trace(&problem, "r", &[c, c, 27.0], 28.0, (20.0, 30.0), -1.0);
    let hopf = only(&collect, SpecialKind::Hopf);
    let r_hopf = 470.0 / 19.0;
    assert!(
        (hopf.point.parameter() - r_hopf).abs() < 1e-7,
        "HB at {}",
        hopf.point.parameter()
    );
    let omega = hopf.data.omega().unwrap();
    assert!(
        (omega - (b * (10.0 + r_hopf)).sqrt()).abs() < 1e-6,
        "omega {omega}"
    );
    // Stable below, unstable above.
    for point in &collect.points {
        if (point.parameter() - r_hopf).abs() > 1e-6 {
            assert_eq!(
                point.analysis.stable,
                point.parameter() < r_hopf,
                "r = {}",
                point.parameter()
            );
        }
    }
}

#[test]
fn brusselator_hopf_point() {
    // Truth: the equilibrium (A, B/A) has trace B − 1 − A² and determinant
    // A², so the Hopf point is B = 1 + A² with ω = A.
    let problem = bundled("brusselator");
    for a in [0.5f64, 1.0, 2.0] {
        let mut problem_a = load_problem(&problem.file).unwrap();
        problem_a.set_parameter("A", a).unwrap();
        let b0 = 0.5 + a * a;
        let collect = trace(&problem_a, "B", &[a, b0 / a], b0, (0.1, 2.0 + a * a), 1.0);
        let hopf = only(&collect, SpecialKind::Hopf);
        assert!(
            (hopf.point.parameter() - (1.0 + a * a)).abs() < 1e-7,
            "A = {a}: HB at {}",
            hopf.point.parameter()
        );
        let omega = hopf.data.omega().unwrap();
        assert!((omega - a).abs() < 1e-6);
    }
}

#[test]
fn fold_of_a_saddle_node() {
    // Truth: x' = μ − x² has equilibria x = ±√μ meeting in a fold at μ = 0.
    let problem = inline(
        r#"{"format": "bifur.problem/1", "name": "saddle-node",
        "model": {"kind": "ode", "states": ["x"], "equations": {"x": "mu - x^2"}},
        "parameters": {"mu": 1.0}}"#,
    );
    let collect = trace(&problem, "mu", &[1.0], 1.0, (-1.0, 2.0), -1.0);
    let fold = only(&collect, SpecialKind::Fold);
    assert!(
        fold.point.parameter().abs() < 1e-8,
        "LP at {}",
        fold.point.parameter()
    );
    assert!(fold.point.y[0].abs() < 1e-4);
    // The branch comes back on x < 0, unstable.
    let last = collect.points.last().unwrap();
    assert!(last.y[0] < 0.0 && !last.analysis.stable);
}

#[test]
fn transcritical_branch_point() {
    // Truth: x' = μx − x² has the branches x = 0 and x = μ crossing at μ = 0,
    // a branch point; stability passes from x = 0 to x = μ.
    let problem = inline(
        r#"{"format": "bifur.problem/1", "name": "transcritical",
        "model": {"kind": "ode", "states": ["x"], "equations": {"x": "mu*x - x^2"}},
        "parameters": {"mu": -1.0}}"#,
    );
    let collect = trace(&problem, "mu", &[0.0], -1.0, (-1.0, 1.0), 1.0);
    let bp = only(&collect, SpecialKind::BranchPoint);
    assert!(
        bp.point.parameter().abs() < 1e-7,
        "BP at {}",
        bp.point.parameter()
    );
}

/// Two Hopf normal forms side by side, losing stability at μ = 1 (ω = 2)
/// and μ = 1.001 (ω = 5): both crossings fall inside one default step.
const NEAR_HOPF_PAIR: &str = r#"{"format": "bifur.problem/1", "name": "near-hopf-pair",
 "model": {"kind": "ode", "states": ["x1", "y1", "x2", "y2"],
           "definitions": {"r1": "x1^2 + y1^2", "r2": "x2^2 + y2^2"},
           "equations": {"x1": "(mu - 1)*x1 - 2*y1 - x1*r1", "y1": "2*x1 + (mu - 1)*y1 - y1*r1",
                         "x2": "(mu - 1.001)*x2 - 5*y2 - x2*r2", "y2": "5*x2 + (mu - 1.001)*y2 - y2*r2"}},
 "parameters": {"mu": 0}, "initial_state": {"x1": 0, "y1": 0, "x2": 0, "y2": 0}}"#;

#[test]
fn two_hopf_points_inside_one_step_are_both_found() {
    // At the default steps (1/400 of the range: 5e-3, growing to 5e-2) both
    // pairs cross between two points, the parity test function does not
    // change sign, and `eq` reported "no Hopf point" (measured before the
    // fix). The driver now retries a step across which more than one
    // eigenvalue crossing happened. Bounds: the Hopf points to 1e-8 (the
    // locator's tolerance), the frequencies to 1e-8 (the eigenvalues of
    // the exact Jacobian).
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("pair.json"), NEAR_HOPF_PAIR).unwrap();
    common::succeed(
        dir.path(),
        &[
            "eq",
            "pair.json",
            "--par",
            "mu",
            "--range",
            "0:2",
            "-o",
            "eq.json",
        ],
    );
    let branch = common::read(dir.path(), "eq.json");
    let hopf: Vec<(f64, f64)> = branch["special"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s["type"] == "HB")
        .map(|s| (s["par"].as_f64().unwrap(), s["omega"].as_f64().unwrap()))
        .collect();
    assert_eq!(hopf.len(), 2, "{hopf:?}");
    for ((mu, omega), (mu_true, omega_true)) in hopf.iter().zip([(1.0, 2.0), (1.001, 5.0)]) {
        assert!((mu - mu_true).abs() < 1e-8, "{hopf:?}");
        assert!((omega - omega_true).abs() < 1e-8, "{hopf:?}");
    }
}

/// The equilibria of `x' = mu - x + z·sqrt((mu - c)² - w²)` (z = 0, a
/// parameter so that the product is not folded away) over mu in [0, 1]
/// from 0 with a fixed step, a user point at `mark`: the right-hand side
/// is NaN for |mu - c| < w and `mu - x` elsewhere.
fn traced_with_window(c: f64, w: f64, mark: f64) -> (Collect, bifur::cont::BranchSummary) {
    let problem = inline(&format!(
        r#"{{"format": "bifur.problem/1", "name": "window",
        "model": {{"kind": "ode", "states": ["x"],
          "equations": {{"x": "mu - x + z * sqrt((mu - {c})^2 - {w}^2)"}}}},
        "parameters": {{"mu": 0.0, "z": 0.0}}}}"#
    ));
    let system = problem.system.as_ref();
    let mut eq = EquilibriumProblem::new(system, problem.parameters.clone(), 0);
    eq.marks = vec![mark];
    let params = ContinuationParams {
        parameter_min: 0.0,
        parameter_max: 1.0,
        ds: 0.05,
        ds_min: 0.05,
        ds_max: 0.05,
        ..Default::default()
    };
    let mut collect = Collect::default();
    let summary = trace_branch(
        &mut eq,
        &[0.0, 0.0],
        &[0.0, 1.0],
        &[0.0, 1.0],
        &params,
        &mut collect,
    )
    .unwrap();
    (collect, summary)
}

#[test]
fn a_special_point_that_cannot_be_located_is_reported_not_dropped() {
    // Truth by construction: with the right-hand side NaN in a window that
    // no regular point falls into, a user point inside the window is
    // bracketed by the points on either side, and its location's first
    // trial (the secant's zero, the mark itself) lands in the window and
    // fails. The branch keeps every point, leaves the UZ out and says so
    // in its summary (kind, bracket, cause), which the commands print as a
    // warning. Without the window the same mark is located to 1e-8 (the
    // locator's tolerance on a branch of slope 1).
    let (clean, summary) = traced_with_window(2.0, 1e-4, 0.5);
    let uz = only(&clean, SpecialKind::UserPoint);
    assert!((uz.point.parameter() - 0.5).abs() < 1e-8);
    assert!(summary.unlocated.is_empty());
    let regular: Vec<f64> = clean.points.iter().map(|p| p.parameter()).collect();
    let nearest = regular
        .iter()
        .map(|p| (p - 0.5).abs())
        .fold(f64::INFINITY, f64::min);
    assert!(nearest > 1e-3, "a regular point at {nearest} from the mark");

    let (window, summary) = traced_with_window(0.5, 1e-4, 0.5);
    let points: Vec<f64> = window.points.iter().map(|p| p.parameter()).collect();
    assert_eq!(
        points, regular,
        "the regular points are the window-free ones"
    );
    assert!(window
        .special
        .iter()
        .all(|s| s.kind != SpecialKind::UserPoint));
    assert_eq!(summary.unlocated.len(), 1, "{:?}", summary.unlocated);
    let missed = &summary.unlocated[0];
    assert_eq!(missed.kind, SpecialKind::UserPoint);
    let (a, b) = missed.between;
    assert!(a < 0.5 && 0.5 < b && b - a < 0.06, "bracket {a}..{b}");
    let text = missed.to_string();
    assert!(
        text.contains("UZ point between") && text.contains("could not be located"),
        "{text}"
    );
}
