//! The real `bifur` binary, run in a temporary directory.

use crate::common;
use common::{benchmark_profiles, bifur, bundled, numbers, patch_command, read, succeed};
use serde_json::Value;

use std::process::Command;

#[test]
fn simulate_writes_json_and_csv_series() {
    let dir = tempfile::tempdir().unwrap();
    let problem = bundled("lorenz");
    let out = bifur(
        dir.path(),
        &[
            "simulate", &problem, "--t-end", "2", "--dt", "0.01", "--set", "r=10", "-o", "s.json",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(dir.path().join("s.json")).unwrap();
    let series: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(series["format"], "bifur.series/1");
    assert_eq!(series["parameters"]["r"], 10.0);
    assert_eq!(series["complete"], true);
    assert_eq!(series["columns"], serde_json::json!(["t", "x", "y", "z"]));
    let rows = series["rows"].as_array().unwrap();
    // Rows at t = 0, 0.01, ..., 2.00: 201 rows, evenly spaced to rounding.
    assert_eq!(rows.len(), 201);
    assert!((rows[100][0].as_f64().unwrap() - 1.0).abs() < 1e-12);

    let out = bifur(
        dir.path(),
        &[
            "simulate", &problem, "--t-end", "1", "--method", "dopri5", "--x0", "x=2", "-o",
            "s.csv",
        ],
    );
    assert!(out.status.success());
    let csv = std::fs::read_to_string(dir.path().join("s.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("t,x,y,z"));
    let first: Vec<f64> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(first, vec![0.0, 2.0, 1.0, 1.0]);
}

#[test]
fn bundled_problem_by_name_from_the_project_root() {
    let out = Command::new(env!("CARGO_BIN_EXE_bifur"))
        .args(["info", "vanderpol"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("mu = 1") && text.contains("x -> -x"),
        "{text}"
    );
}

#[test]
fn bad_input_exits_2_with_a_message() {
    let dir = tempfile::tempdir().unwrap();
    let problem = bundled("lorenz");
    let cases: [(&[&str], &str); 8] = [
        (
            &["simulate", "no-such-problem", "--t-end", "1"],
            "no problem file 'no-such-problem': looked for no-such-problem, problems/no-such-problem.json",
        ),
        (
            &["simulate", &problem, "--t-end", "1", "--set", "rho=2"],
            "'rho' is not a parameter",
        ),
        (
            &["simulate", &problem, "--t-end", "1", "--set", "r"],
            "expected NAME=VALUE",
        ),
        (
            &["simulate", &problem, "--t-end", "1", "--x0", "x=abc"],
            "'abc' is not a number",
        ),
        (
            &["simulate", &problem, "--t-end", "1", "--rtol", "2"],
            "rtol = 2 must lie in (0, 1)",
        ),
        (
            &[
                "continue",
                &problem,
                "--par",
                "r",
                "--range",
                "20:30",
                "--from-simulation",
                "--at",
                "r=25",
                "--sensitivity-tol",
                "0",
            ],
            "sensitivity tolerance 0 must lie in (0, 1)",
        ),
        (
            &[
                "continue",
                &problem,
                "--par",
                "r",
                "--range",
                "20:30",
                "--from-simulation",
                "--at",
                "r=25",
                "--newton-tol",
                "0.01",
            ],
            "a Newton tolerance of 0.01 would accept points off the branch",
        ),
        (
            &[
                "continue",
                &problem,
                "--par",
                "r",
                "--range",
                "20:30",
                "--from-simulation",
                "--at",
                "r=25",
                "--state-weight",
                "0",
            ],
            "the state weight must be positive and finite (got 0)",
        ),
    ];
    for (args, fragment) in cases {
        let out = bifur(dir.path(), args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(fragment), "{args:?}: {stderr}");
    }
}

#[test]
fn failure_mid_run_keeps_a_valid_partial_file_and_exits_3() {
    // x' = x² from x = 1 blows up at t = 1.
    let dir = tempfile::tempdir().unwrap();
    let problem = r#"{"format": "bifur.problem/1", "name": "blowup",
        "model": {"kind": "ode", "states": ["x"], "equations": {"x": "x^2"}},
        "initial_state": {"x": 1.0}}"#;
    std::fs::write(dir.path().join("blowup.json"), problem).unwrap();
    let out = bifur(
        dir.path(),
        &["simulate", "blowup.json", "--t-end", "2", "-o", "s.json"],
    );
    assert_eq!(out.status.code(), Some(3));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("x = ") && stderr.contains("t = 1.0000000"),
        "{stderr}"
    );
    let series: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("s.json")).unwrap()).unwrap();
    assert_eq!(series["complete"], false);
    assert!(series["stop_reason"]
        .as_str()
        .unwrap()
        .contains("t = 1.0000000"));
    assert!(series["rows"].as_array().unwrap().len() > 10);
}

#[test]
fn eq_then_continue_on_bautin() {
    // Truth: HB at μ = 0 and the fold of cycles at μ = −β²/4 = −0.25.
    let dir = tempfile::tempdir().unwrap();
    let problem = bundled("bautin");
    let out = bifur(
        dir.path(),
        &[
            "eq", &problem, "--par", "mu", "--range", "-0.5:0.5", "-o", "eq.json",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("linear critical value of mu (lowest Hopf point, HB1)"),
        "{stdout}"
    );
    let out = bifur(
        dir.path(),
        &[
            "continue", &problem, "--par", "mu", "--range", "-0.5:0.5", "--from", "eq.json",
            "--point", "HB1", "-o", "po.json",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The subcritical branch turns stable at the fold μ = −β²/4 = −0.25:
    // that is the lowest μ with a stable orbit, printed as the nonlinear
    // critical value.
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains(
            "nonlinear critical value of mu on this branch (lowest mu with a stable orbit): -0.2500000000 (LPC1)"
        ),
        "{stdout}"
    );
    let branch: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("po.json")).unwrap())
            .unwrap();
    assert_eq!(branch["format"], "bifur.branch/1");
    assert_eq!(branch["kind"], "periodic");
    assert_eq!(branch["complete"], true);
    let special = branch["special"].as_array().unwrap();
    assert_eq!(special.len(), 1);
    assert_eq!(special[0]["label"], "LPC1");
    assert!((special[0]["par"].as_f64().unwrap() + 0.25).abs() < 1e-6);
    let points = branch["points"].as_array().unwrap();
    assert!(points
        .iter()
        .all(|p| p["symmetric"] == true && p["multipliers"].as_array().unwrap().len() == 2));
    // The branch starts unstable (subcritical) and ends stable.
    assert_eq!(points[0]["stable"], false);
    assert_eq!(points.last().unwrap()["stable"], true);

    // Wrong labels and files are named in the error.
    let out = bifur(
        dir.path(),
        &[
            "continue", &problem, "--par", "mu", "--range", "-0.5:0.5", "--from", "eq.json",
            "--point", "HB7",
        ],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr)
        .contains("no special point 'HB7' (the branch has: HB1)"));
    let out = bifur(
        dir.path(),
        &["eq", &problem, "--par", "nu", "--range", "-0.5:0.5"],
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("--par nu: not a parameter"));
    let out = bifur(
        dir.path(),
        &["eq", &problem, "--par", "mu", "--range", "0.5:-0.5"],
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("MIN < MAX"));
    // eq starts only from equilibrium branches.
    let out = bifur(
        dir.path(),
        &[
            "eq", &problem, "--par", "mu", "--range", "-0.5:0.5", "--from", "po.json", "--point",
            "LPC1",
        ],
    );
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("po.json: a branch of periodic orbits"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn continue_from_simulation_finds_the_stable_cycle() {
    // Truth: van der Pol μ = 1 has the stable cycle of period 6.663286859323130.
    let dir = tempfile::tempdir().unwrap();
    let problem = bundled("vanderpol");
    let out = bifur(
        dir.path(),
        &[
            "continue",
            &problem,
            "--par",
            "mu",
            "--range",
            "0.5:1.5",
            "--from-simulation",
            "--at",
            "mu=1",
            "--t-transient",
            "50",
            "--max-points",
            "3",
            "-o",
            "po.json",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let branch: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("po.json")).unwrap())
            .unwrap();
    let first = &branch["points"][0];
    assert!(
        (first["period"].as_f64().unwrap() - 6.663_286_859_323_13).abs() < 1e-8,
        "{first}"
    );
    assert_eq!(first["stable"], true);
    assert_eq!(first["symmetric"], true);
}

#[test]
fn a_start_from_simulation_finds_a_period_doubled_orbit() {
    // problems/period-doubling.json at alpha = 0.2: the stable attractor is
    // the doubled cycle, period 4 pi, max z = sqrt(alpha) (its description).
    // It crosses a section through one of its points twice per period, on
    // either side, so a search that compares only neighbouring returns
    // never closes (it said "does not close within 50 returns"). Period to
    // 1e-8 (the shooting tolerance), z to 1e-8.
    let dir = tempfile::tempdir().unwrap();
    succeed(
        dir.path(),
        &[
            "continue",
            &bundled("period-doubling"),
            "--par",
            "alpha",
            "--range",
            "0:0.5",
            "--from-simulation",
            "--at",
            "alpha=0.2",
            "--max-points",
            "2",
            "-o",
            "po.json",
        ],
    );
    let branch = read(dir.path(), "po.json");
    let first = &branch["points"][0];
    let period = first["period"].as_f64().unwrap();
    assert!(
        (period - 4.0 * std::f64::consts::PI).abs() < 1e-8,
        "{period}"
    );
    let z = first["max"]["z"].as_f64().unwrap();
    assert!((z - 0.2f64.sqrt()).abs() < 1e-8, "{z}");
    assert_eq!(first["stable"], true);
}

#[test]
fn failing_continuation_keeps_its_points_and_exits_3() {
    // The right-hand side is NaN beyond μ = 0.5 (sqrt of a negative number),
    // so the branch cannot pass there: steps shrink to the minimum and the
    // run ends with a message and the points computed so far.
    let dir = tempfile::tempdir().unwrap();
    let problem = r#"{"format": "bifur.problem/1", "name": "wall",
        "model": {"kind": "ode", "states": ["x", "y"],
                  "equations": {"x": "mu*x - y - x*(x^2 + y^2) + 0.01*sqrt(0.5 - mu)*x",
                                "y": "x + mu*y - y*(x^2 + y^2)"}},
        "parameters": {"mu": 0.2}, "initial_state": {"x": 0.45, "y": 0.0}}"#;
    std::fs::write(dir.path().join("wall.json"), problem).unwrap();
    let out = bifur(
        dir.path(),
        &[
            "continue",
            "wall.json",
            "--par",
            "mu",
            "--range",
            "0:2",
            "--from-simulation",
            "--at",
            "mu=0.2",
            "-o",
            "po.json",
        ],
    );
    assert_eq!(
        out.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("step size fell below its minimum"),
        "{stdout}"
    );
    let branch: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("po.json")).unwrap())
            .unwrap();
    assert_eq!(branch["complete"], false);
    assert!(
        branch["stop_reason"]
            .as_str()
            .unwrap()
            .contains("non-finite"),
        "{}",
        branch["stop_reason"]
    );
    let points = branch["points"].as_array().unwrap();
    assert!(points.len() > 3);
    assert!(points.iter().all(|p| p["par"].as_f64().unwrap() <= 0.5));
}

#[test]
fn a_branch_through_its_hopf_point_reports_no_false_fold() {
    // From the large Bautin orbit at μ = 0.3 down: the fold at −0.25, the
    // unstable orbits shrink to the Hopf point at μ = 0 where the branch
    // turns in μ while its amplitude passes through zero (it then retraces
    // the mirrored orbits and the mirrored fold). That turn is not a fold
    // of cycles: every LPC reported must be at −0.25 (1e-8).
    let dir = tempfile::tempdir().unwrap();
    let out = bifur(
        dir.path(),
        &[
            "continue",
            &bundled("bautin"),
            "--par",
            "mu",
            "--range",
            "-0.5:0.5",
            "--from-simulation",
            "--at",
            "mu=0.3",
            "--direction",
            "down",
            "--max-points",
            "80",
            "-o",
            "down.json",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let branch: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("down.json")).unwrap())
            .unwrap();
    let folds: Vec<f64> = common::fold_parameters(&branch);
    assert!(!folds.is_empty());
    for mu in folds {
        assert!((mu + 0.25).abs() < 1e-8, "LPC at {mu}");
    }
}

#[test]
fn the_state_weight_sets_the_arclength_norm_of_orbit_branches() {
    // Truth: the pseudo-arclength constraint τ·Δy = ds in the weighted norm
    // ds² = w Σ Δy² + Δp² (states and period weighted, the parameter not).
    // With w = 10 and --ds-max 0.05 every step's weighted chord is at most
    // ds/cos of the tangent's turn (the corrector refuses turns with
    // cos < 0.8): bound 1.25 ds-max. The unweighted branch, measured in the
    // same norm, takes longer steps (the option has an effect), and both
    // locate the Bautin fold at μ = −β²/4 = −0.25 (locate tolerance 1e-8).
    let chords = |dir: &std::path::Path| -> (Vec<f64>, f64) {
        let branch = common::read(dir, "po.json");
        let points = branch["points"].as_array().unwrap().clone();
        let unknowns = |p: &serde_json::Value| -> Vec<f64> {
            let mut y: Vec<f64> = numbers(&p["state"]);
            y.push(p["period"].as_f64().unwrap());
            y
        };
        let lengths = points
            .windows(2)
            .map(|w| {
                let (a, b) = (unknowns(&w[0]), unknowns(&w[1]));
                let states: f64 = a.iter().zip(&b).map(|(x, y)| (x - y).powi(2)).sum();
                let dp = w[1]["par"].as_f64().unwrap() - w[0]["par"].as_f64().unwrap();
                (10.0 * states + dp * dp).sqrt()
            })
            .collect();
        let fold = branch["special"]
            .as_array()
            .unwrap()
            .iter()
            .find(|s| s["type"] == "LPC")
            .expect("the fold of cycles")["par"]
            .as_f64()
            .unwrap();
        (lengths, fold)
    };
    let weighted = tempfile::tempdir().unwrap();
    common::bautin_branches(
        weighted.path(),
        &[
            "--ds-max",
            "0.05",
            "--state-weight",
            "10",
            "--max-points",
            "150",
        ],
    );
    let plain = tempfile::tempdir().unwrap();
    common::bautin_branches(plain.path(), &["--ds-max", "0.05", "--max-points", "150"]);
    let (steps, fold) = chords(weighted.path());
    assert!((fold + 0.25).abs() < 1e-8, "weighted: LPC at {fold}");
    let longest = steps.iter().fold(0.0_f64, |m, s| m.max(*s));
    assert!(longest <= 1.25 * 0.05, "weighted chord {longest}");
    let (plain_steps, plain_fold) = chords(plain.path());
    assert!(
        (plain_fold + 0.25).abs() < 1e-8,
        "plain: LPC at {plain_fold}"
    );
    let plain_longest = plain_steps.iter().fold(0.0_f64, |m, s| m.max(*s));
    assert!(
        plain_longest > 2.0 * 0.05,
        "unweighted chord {plain_longest}"
    );
    eprintln!("longest weighted chord: {longest:.4} (w = 10), {plain_longest:.4} (w = 1)");
}

#[test]
fn creep_prints_the_library_forces_and_takes_exponent_negatives() {
    // Truth: the library's Polach forces for the same contact; negative
    // creepages written with exponents (-3e-3) are values, not flags.
    use bifur::rail::creep::{creep_forces, CreepLaw, Creepages};
    use bifur::rail::hertz::Material;
    let dir = tempfile::tempdir().unwrap();
    let out = bifur(
        dir.path(),
        &[
            "creep", "--a", "6e-3", "--b", "4e-3", "--N", "7e4", "--xi-x", "-1e-3", "--xi-y",
            "-3e-3", "--spin", "-3e-1", "--law", "polach",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let printed = |name: &str| -> f64 {
        let line = text.lines().find(|l| l.starts_with(name)).unwrap();
        line.split_whitespace().nth(2).unwrap().parse().unwrap()
    };
    let f = creep_forces(
        CreepLaw::Polach,
        &test_contact(),
        &Creepages {
            longitudinal: -1e-3,
            lateral: -3e-3,
            spin: -0.3,
        },
        &Material::default(),
    )
    .unwrap();
    // Printed with 7 significant digits.
    assert!((printed("Tx") / f.longitudinal - 1.0).abs() < 1e-6);
    assert!((printed("Ty") / f.lateral - 1.0).abs() < 1e-6);
}

#[test]
fn patch_on_the_flange_matches_hertz_and_writes_every_element() {
    // Truth: in flange contact (S1002 on UIC60, y = 6.5 mm) both profiles
    // keep their curvature across the narrow patch, so Hertz applies: the
    // printed peak pressure and approach agree to 1 % (measured 0.1 %).
    // The CSV holds every grid element and its pressures carry the load
    // (1e-6, the QP's tolerance).
    let dir = tempfile::tempdir().unwrap();
    let (wheel, rail) = benchmark_profiles();
    let patch = |force: &str, elements: &str| {
        bifur(
            dir.path(),
            &patch_command(&wheel, &rail, "6.5", force, elements, "patch.csv"),
        )
    };
    let out = patch("6e4", "20");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    let number_after = |line: &str, key: &str| -> f64 {
        let rest = &line[line.find(key).unwrap() + key.len()..];
        rest.split_whitespace()
            .next()
            .unwrap()
            .trim_end_matches(',')
            .parse()
            .unwrap()
    };
    let hertz = text.lines().find(|l| l.contains("Hertz:")).unwrap();
    let solved = text.lines().find(|l| l.contains("non-Hertzian:")).unwrap();
    for key in ["peak ", "approach "] {
        let (h, s) = (number_after(hertz, key), number_after(solved, key));
        assert!(
            (s / h - 1.0).abs() < 0.01,
            "{key}: {s} against Hertz {h}\n{text}"
        );
    }
    let csv = std::fs::read_to_string(dir.path().join("patch.csv")).unwrap();
    let rows: Vec<Vec<String>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect();
    assert_eq!(rows.len(), 21 * 21);
    let value = |r: &Vec<String>, k: usize| r[k].parse::<f64>().unwrap();
    let xs: Vec<f64> = rows.iter().map(|r| value(r, 0)).collect();
    let ts: Vec<f64> = rows.iter().map(|r| value(r, 1)).collect();
    let dx = (xs[1] - xs[0]).abs();
    let dt = (ts[21] - ts[0]).abs();
    let load: f64 = rows.iter().map(|r| value(r, 3)).sum::<f64>() * dx * dt;
    assert!((load / 6e4 - 1.0).abs() < 1e-6, "{load}");
    // Elements left out carry nothing.
    assert!(rows.iter().all(|r| !r[2].is_empty() || value(r, 3) == 0.0));
    // Bad input: a clear message and exit code 2.
    for (elements, force, fragment) in [
        ("2", "6e4", "2 elements across the patch: use 4 to 100"),
        ("20", "0", "the normal force must be positive (got 0 N)"),
    ] {
        let out = patch(force, elements);
        assert_eq!(out.status.code(), Some(2));
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(fragment), "{stderr}");
    }
}

#[test]
fn creep_surface_writes_json_and_csv_that_match_the_library() {
    // Truth: the library's forces at the same creepages; the grid holds
    // every (ξx, ξy) pair once; the plot draws one cell per point with
    // value Ty/μN.
    use bifur::plot::{layers_of_file, Axes, Layer};
    use bifur::rail::creep::{creep_forces, CreepLaw, Creepages};
    use bifur::rail::hertz::Material;
    let dir = tempfile::tempdir().unwrap();
    for file in ["surface.json", "surface.csv"] {
        let out = bifur(
            dir.path(),
            &[
                "creep",
                "--a",
                "6e-3",
                "--b",
                "4e-3",
                "--N",
                "7e4",
                "--spin",
                "0.3",
                "--law",
                "she",
                "--xi-x-range",
                "-0.01:0.01",
                "--xi-y-range",
                "-0.005:0.005",
                "--steps",
                "5",
                "-o",
                file,
            ],
        );
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let expected = |xi_x: f64, xi_y: f64| {
        creep_forces(
            CreepLaw::ShenHedrickElkins,
            &test_contact(),
            &Creepages {
                longitudinal: xi_x,
                lateral: xi_y,
                spin: 0.3,
            },
            &Material::default(),
        )
        .unwrap()
    };
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("surface.json")).unwrap())
            .unwrap();
    assert_eq!(json["format"], "bifur.creep-surface/1");
    let points = json["points"].as_array().unwrap();
    assert_eq!(points.len(), 25);
    for p in points {
        let v: Vec<f64> = p
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let f = expected(v[0], v[1]);
        assert!(
            (v[3] - f.lateral).abs() <= 1e-9 * f.lateral.abs().max(1.0),
            "{v:?}"
        );
        assert!((v[2] - f.longitudinal).abs() <= 1e-9 * f.longitudinal.abs().max(1.0));
    }
    let csv = std::fs::read_to_string(dir.path().join("surface.csv")).unwrap();
    assert_eq!(csv.lines().count(), 26);
    let row: Vec<f64> = csv
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    let f = expected(row[0], row[1]);
    assert!((row[5] - f.lateral / (0.3 * 7e4)).abs() < 1e-9);
    let layers = layers_of_file(&dir.path().join("surface.json"), &Axes::default(), 0).unwrap();
    let Layer::Cells { cells, .. } = &layers.layers[0] else {
        panic!("cells")
    };
    assert_eq!(cells.len(), 25);
    assert!(cells.iter().all(|c| c.2.abs() <= 1.0 + 1e-12));
}

/// The contact of the creep tests: a = 6 mm, b = 4 mm, 70 kN, μ = 0.3.
fn test_contact() -> bifur::rail::creep::CreepContact {
    bifur::rail::creep::CreepContact {
        a: 6e-3,
        b: 4e-3,
        normal_force: 7e4,
        friction: 0.3,
        coefficient_factors: bifur::rail::creep::KALKER,
    }
}

#[test]
fn simulate_on_the_beam_track_writes_the_rails_under_the_wheelset() {
    // Truth: the rails start undeformed (0 at t = 0) and the hunting
    // wheelset pushes them (non-zero, finite, well under a millimetre after
    // 0.1 s at 50 m/s); --columns keeps exactly the columns asked for, and
    // an unknown name is refused with the problem's name.
    let dir = tempfile::tempdir().unwrap();
    let problem = bundled("kerf-half-car-beam");
    let out = bifur(
        dir.path(),
        &[
            "simulate",
            &problem,
            "--set",
            "V=50",
            "--x0",
            "ws.y=0.005",
            "--t-end",
            "0.1",
            "--dt",
            "0.01",
            "--columns",
            "ws.y,ws.rail_r_y,ws.rail_l_y",
            "-o",
            "beam.json",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let series: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("beam.json")).unwrap())
            .unwrap();
    assert_eq!(
        series["columns"],
        serde_json::json!(["t", "ws.y", "ws.rail_r_y", "ws.rail_l_y"])
    );
    let rows = series["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 11);
    assert_eq!(rows[0][2].as_f64().unwrap(), 0.0);
    let last = rows[10].as_array().unwrap();
    for k in [2, 3] {
        let u = last[k].as_f64().unwrap();
        assert!(u != 0.0 && u.abs() < 1e-3, "{u}");
    }
    let out = bifur(
        dir.path(),
        &[
            "simulate",
            &problem,
            "--t-end",
            "0.01",
            "--columns",
            "ws.y,rail_x",
            "-o",
            "bad.json",
        ],
    );
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("'rail_x' is not a state or output of kerf-half-car-beam"),
        "{stderr}"
    );
}

/// The cubic x' = a + b x − x³, y' = −y: its equilibria satisfy
/// a + b x − x³ = 0 exactly, in either parameter.
const CUBIC: &str = r#"{
  "format": "bifur.problem/1",
  "name": "cubic",
  "model": {"kind": "ode", "states": ["x", "y"],
            "equations": {"x": "a + b*x - x^3", "y": "-y"}},
  "parameters": {"a": 0.0, "b": 1.0},
  "initial_state": {"x": 1.1, "y": 0.0}
}"#;

#[test]
fn eq_marks_user_points_and_starts_a_branch_in_another_parameter_from_one() {
    // Truth: on the branch through x = 1 at a = 0, b = 1, the user point
    // at a = 0.1 is the root of x³ − x − 0.1 near 1, and every equilibrium
    // of the branch in b from it satisfies 0.1 + b x − x³ = 0. Tolerances:
    // the user point is located by the secant on a − mark to Newton's
    // 1e-9 (1e-8 asked); each point is converged to 1e-9 (1e-8 asked).
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("cubic.json"), CUBIC).unwrap();
    let out = succeed(
        dir.path(),
        &[
            "eq",
            "cubic.json",
            "--par",
            "a",
            "--range",
            "-0.3:0.3",
            "--mark",
            "-0.2,0,0.1",
            "-o",
            "a.json",
        ],
    );
    assert!(out.contains("UZ3"), "{out}");
    let branch = read(dir.path(), "a.json");
    let marked: Vec<&Value> = branch["special"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s["type"] == "UZ")
        .collect();
    // The mark at the start value (a = 0, where x = 1) is reported at the
    // start itself, which no step crosses.
    assert_eq!(marked.len(), 3, "{marked:?}");
    let start = marked
        .iter()
        .find(|s| s["par"].as_f64() == Some(0.0))
        .expect("a user point at the start, a = 0");
    assert!(
        (start["state"][0].as_f64().unwrap() - 1.0).abs() < 1e-9,
        "{start}"
    );
    let at = marked
        .iter()
        .find(|s| (s["par"].as_f64().unwrap() - 0.1).abs() < 1e-8)
        .expect("a user point at a = 0.1");
    let x = at["state"][0].as_f64().unwrap();
    assert!((x * x * x - x - 0.1).abs() < 1e-8, "x = {x}");
    let label = at["label"].as_str().unwrap();
    succeed(
        dir.path(),
        &[
            "eq",
            "cubic.json",
            "--from",
            "a.json",
            "--point",
            label,
            "--par",
            "b",
            "--range",
            "0.5:2",
            "-o",
            "b.json",
        ],
    );
    let branch = read(dir.path(), "b.json");
    let a = branch["fixed"]["a"].as_f64().unwrap();
    assert!((a - 0.1).abs() < 1e-8, "{}", branch["fixed"]);
    let points = branch["points"].as_array().unwrap();
    assert!(points.len() > 10, "{} points", points.len());
    let bs: Vec<f64> = points.iter().map(|p| p["par"].as_f64().unwrap()).collect();
    assert!(
        bs.iter().any(|b| *b < 0.51) && bs.iter().any(|b| *b > 1.99),
        "{bs:?}"
    );
    for p in points {
        let (b, x) = (p["par"].as_f64().unwrap(), p["state"][0].as_f64().unwrap());
        assert!((a + b * x - x * x * x).abs() < 1e-8, "b = {b}, x = {x}");
    }
    // A start outside the new range is named with its file and point.
    let out = bifur(
        dir.path(),
        &[
            "eq",
            "cubic.json",
            "--from",
            "a.json",
            "--point",
            label,
            "--par",
            "b",
            "--range",
            "2:3",
        ],
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success()
            && stderr.contains("a.json: at point")
            && stderr.contains("outside --range 2:3"),
        "{stderr}"
    );
}

#[test]
fn vehicle_wheel_forces_balance_the_axle_load_and_mirror_on_a_centred_wheelset() {
    // Truth: the centred KERF wheelset on straight track carries its
    // static wheel load 9.81·(1300 + 1500 + 10000)/2 = 62784 N per wheel,
    // and the two wheels mirror each other (Q_r = Q_l, Y_r = −Y_l). The
    // start is 3e-8 m from the vertical balance on the 1e9 N/m contact
    // (30 N), whose oscillation decays to about 1 N by 0.5 s: the sum is
    // asked to 1e-4 of 2Q (12 N); the mirror, exact by construction (the
    // left wheel is the right one's table mirrored), to 1e-9.
    let dir = tempfile::tempdir().unwrap();
    let out = succeed(
        dir.path(),
        &[
            "simulate",
            &bundled("kerf-half-car"),
            "--t-end",
            "0.5",
            "--dt",
            "0.1",
            "--columns",
            "ws.Q_r,ws.Q_l,ws.Y_r,ws.Y_l",
            "-o",
            "forces.json",
        ],
    );
    assert!(out.contains("wrote"), "{out}");
    let series = read(dir.path(), "forces.json");
    assert_eq!(series["units"]["ws.Q_r"], "N", "{}", series["units"]);
    let last = series["rows"].as_array().unwrap().last().unwrap();
    let [q_r, q_l, y_r, y_l] = [1, 2, 3, 4].map(|k| last[k].as_f64().unwrap());
    let load = 9.81 * (1300.0 + 1500.0 + 10000.0) / 2.0;
    assert!(
        ((q_r + q_l) / (2.0 * load) - 1.0).abs() < 1e-4,
        "{q_r} + {q_l} against 2 x {load}"
    );
    assert!((q_r - q_l).abs() < 1e-9 * load, "{q_r} against {q_l}");
    assert!(
        (y_r + y_l).abs() < 1e-9 * load && y_r.abs() > 0.0,
        "{y_r} against {y_l}"
    );
}
