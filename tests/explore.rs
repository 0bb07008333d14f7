//! `bifur explore` against a problem with two coexisting stable cycle
//! families and known folds (problems/two-cycles.json).

mod common;
use common::{bifur, bundled, read, succeed};

/// The cycle of `problems/two-cycles.json` at `mu` on the family with
/// r² near `guess`: q(s) = s³ − 3s² + 2s = μ by Newton, r = √s.
fn cycle_radius(mu: f64, guess: f64) -> f64 {
    let mut s = guess;
    for _ in 0..50 {
        let q = s * s * s - 3.0 * s * s + 2.0 * s - mu;
        let slope = 3.0 * s * s - 6.0 * s + 2.0;
        s -= q / slope;
    }
    s.sqrt()
}

#[test]
fn explore_finds_both_cycle_families_and_the_lower_fold() {
    // Truth: cycles where μ = q(r²); for 0 < μ < 2/(3√3) a small and a large
    // stable cycle coexist, for −2/(3√3) < μ < 0 the large one beside the
    // stable equilibrium, below −2/(3√3) only the equilibrium. The lowest
    // μ with a stable cycle is the large family's fold, −2/(3√3), below the
    // supercritical Hopf point μ = 0. Starts r = 0.3 and 1.3 over seven
    // values of μ in [−0.6, 0.6]. Tolerances: the sizes 1e-6 relative (the
    // simulation settles to rtol 1e-10, the return closes to 1e-6 of the
    // size), the fold 1e-8 (the locator's).
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let problem = bundled("two-cycles");
    let report = succeed(
        d,
        &[
            "explore",
            &problem,
            "--par",
            "mu",
            "--range",
            "-0.6:0.6",
            "--values",
            "7",
            "--perturb",
            "x=0.3,1.3",
            "--t-transient",
            "50",
            "-o",
            "ex.json",
        ],
    );
    let summary = read(d, "ex.json");
    assert_eq!(summary["format"], "bifur.explore/1");
    let cells = summary["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 14);
    let cell = |mu: f64, start: f64| {
        cells
            .iter()
            .find(|c| {
                (c["par"].as_f64().unwrap() - mu).abs() < 1e-9
                    && (c["start"].as_f64().unwrap() - start).abs() < 1e-12
            })
            .unwrap()
    };
    for start in [0.3, 1.3] {
        assert_eq!(cell(-0.6, start)["attractor"], "equilibrium");
        assert_eq!(cell(-0.4, start)["attractor"], "equilibrium");
    }
    assert_eq!(cell(-0.2, 0.3)["attractor"], "equilibrium");
    let large = cell(-0.2, 1.3);
    assert_eq!(large["attractor"], "periodic");
    let size = |c: &serde_json::Value| c["size"].as_f64().unwrap();
    assert!(
        (size(large) / cycle_radius(-0.2, 2.0) - 1.0).abs() < 1e-6,
        "{large}"
    );
    // Both families at μ = 0.2.
    let (small, large) = (cell(0.2, 0.3), cell(0.2, 1.3));
    assert!(
        (size(small) / cycle_radius(0.2, 0.1) - 1.0).abs() < 1e-6,
        "{small}"
    );
    assert!(
        (size(large) / cycle_radius(0.2, 2.0) - 1.0).abs() < 1e-6,
        "{large}"
    );
    // Every periodic cell lies on a continued branch.
    for c in cells.iter().filter(|c| c["attractor"] == "periodic") {
        assert!(c["branch"].is_string(), "{c}");
    }
    let fold = 2.0 / (3.0 * 3.0f64.sqrt());
    let critical = &summary["nonlinear_critical"];
    assert!(
        (critical[0].as_f64().unwrap() + fold).abs() < 1e-8,
        "{critical}"
    );
    assert!(
        critical[1].as_str().unwrap().starts_with("LPC"),
        "{critical}"
    );
    let branch = read(d, critical[2].as_str().unwrap());
    let folds: Vec<f64> = common::fold_parameters(&branch);
    assert!(folds.iter().any(|f| (f - fold).abs() < 1e-8), "{folds:?}");
    assert!(report.contains("nonlinear critical value of mu (lowest mu with a stable orbit over every branch): -0.3849001795"), "{report}");
}

#[test]
fn explore_refuses_bad_starts_naming_the_option() {
    let dir = tempfile::tempdir().unwrap();
    let problem = bundled("two-cycles");
    for (perturb, message) in [
        ("x", "--perturb x: give STATE=A1,A2,..."),
        ("x=0.3,a", "the amplitudes must be numbers"),
        ("z=0.3", "--perturb: 'z' is not a state of two-cycles"),
    ] {
        let out = bifur(
            dir.path(),
            &[
                "explore",
                &problem,
                "--par",
                "mu",
                "--range",
                "-0.6:0.6",
                "--perturb",
                perturb,
                "-o",
                "ex.json",
            ],
        );
        assert_eq!(out.status.code(), Some(2), "{perturb}");
        let text = String::from_utf8_lossy(&out.stderr);
        assert!(text.contains(message), "{text}");
        assert!(!dir.path().join("ex.json").exists());
    }
}
