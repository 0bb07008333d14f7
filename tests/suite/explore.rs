//! `bifur explore` against a problem with two coexisting stable cycle
//! families and known folds (problems/two-cycles.json), and its classes of
//! motions that do not close: chaos (Lorenz) and a torus (problems/torus.json).

use crate::common;
use common::{bifur, bundled, read, succeed, two_cycles_explore};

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
    let mut args = two_cycles_explore("7");
    args.extend(["-o".to_string(), "ex.json".to_string()]);
    let report = succeed(d, &args.iter().map(String::as_str).collect::<Vec<_>>());
    let summary = read(d, "ex.json");
    assert_eq!(summary["format"], "bifur.explore/2");
    let cells = summary["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 14);
    // The start with x = `start` (an index into `starts`).
    let start_index = |start: f64| {
        summary["starts"]
            .as_array()
            .unwrap()
            .iter()
            .position(|s| s["x"].as_f64() == Some(start))
            .unwrap()
    };
    let cell = |mu: f64, start: f64| {
        cells
            .iter()
            .find(|c| {
                (c["par"].as_f64().unwrap() - mu).abs() < 1e-9
                    && c["start"].as_u64() == Some(start_index(start) as u64)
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

/// The cells of an explore summary as `(parameter, attractor, largest
/// exponent, mean return)`.
fn cells(summary: &serde_json::Value) -> Vec<(f64, String, Option<f64>, Option<f64>)> {
    summary["cells"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            (
                c["par"].as_f64().unwrap(),
                c["attractor"].as_str().unwrap().to_string(),
                c["largest_exponent"].as_f64(),
                c["mean_return"].as_f64(),
            )
        })
        .collect()
}

#[test]
fn explore_classes_motions_that_do_not_close_by_their_largest_lyapunov_exponent() {
    // Lorenz (σ = 10, b = 8/3): at r = 10 the motion settles on C±; at
    // r = 28 it is chaotic with largest exponent 0.9056 (Viswanath 2004).
    // Over the default 500 returns (about 980 time units) the finite-time
    // estimate is within 0.03 of it (measured 0.9087). The torus problem at
    // α = 0.1 with ω = 0.3√2 (irrational): a quasi-periodic motion on
    // ρ² + z² = α whose largest exponent is zero; a regular motion's
    // finite-time exponent over N returns is below ln(N)/N per return, so
    // |λ|·t_return < 0.012 must hold (measured 1e-4 · 6.26). At α = −0.1
    // the cycle of period 2π is periodic, found as such.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // No periodic attractor, so no nonlinear critical value: exit 3.
    let out = bifur(
        d,
        &[
            "explore",
            &bundled("lorenz"),
            "--par",
            "r",
            "--range",
            "10:28",
            "--values",
            "2",
            "--perturb",
            "x=1",
            "-o",
            "lorenz.json",
        ],
    );
    let report = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(3), "{report}");
    assert!(report.contains("chaotic at r = 28"), "{report}");
    let lorenz = cells(&read(d, "lorenz.json"));
    assert_eq!(lorenz[0].1, "equilibrium", "{lorenz:?}");
    assert_eq!(lorenz[1].1, "chaotic", "{lorenz:?}");
    let exponent = lorenz[1].2.unwrap();
    assert!((exponent - 0.9056).abs() < 0.03, "{exponent}");
    let torus_problem = bundled("torus");
    let torus_run = |extra: &[&str], output: &str| {
        let mut args = vec![
            "explore",
            &torus_problem,
            "--par",
            "alpha",
            "--range",
            "-0.1:0.1",
            "--values",
            "2",
            "--perturb",
            "z=0.01",
            "--set",
            "omega=0.42426406871192851",
            "-o",
            output,
        ];
        args.extend_from_slice(extra);
        succeed(d, &args);
        read(d, output)
    };
    let summary = torus_run(&[], "torus.json");
    let torus = cells(&summary);
    assert_eq!(torus[0].1, "periodic", "{torus:?}");
    let period = summary["cells"][0]["period"].as_f64().unwrap();
    assert!((period - std::f64::consts::TAU).abs() < 1e-6, "{period}");
    assert_eq!(torus[1].1, "quasi-periodic", "{torus:?}");
    let (exponent, mean_return) = (torus[1].2.unwrap(), torus[1].3.unwrap());
    assert!(
        exponent.abs() * mean_return < 0.012,
        "{exponent} {mean_return}"
    );
    // The cycle at α = −0.1 lies on the range's lower end: its branch down
    // ends there, with no orbit outside the range (before: one at −0.11),
    // and that end is the lowest stable value.
    let branch = &summary["branches"][0];
    let stop = branch["stop_reason"].as_str().unwrap();
    assert!(stop.ends_with("range at -0.1"), "{stop}");
    assert_eq!(summary["nonlinear_critical"][0].as_f64(), Some(-0.1));
    // `--lyapunov-returns 0` leaves such a motion "not closed".
    let plain = cells(&torus_run(&["--lyapunov-returns", "0"], "plain.json"));
    assert_eq!(plain[1].1, "not closed", "{plain:?}");
    assert!(plain[1].2.is_none());
}

/// Starts from two perturbed states and seeded random ones: each listed
/// amplitude alone, then `--random` starts with every perturbed state
/// within ± its largest listed |amplitude|; the same seed gives the same
/// file, another seed other random starts.
#[test]
fn explore_takes_starts_of_several_states_and_seeded_random_ones() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let problem = bundled("two-cycles");
    let run = |seed: &str, output: &str| {
        succeed(
            d,
            &[
                "explore",
                &problem,
                "--par",
                "mu",
                "--range",
                "0.1:0.2",
                "--values",
                "2",
                "--perturb",
                "x=0.3,1.3",
                "--perturb",
                "y=1.4",
                "--random",
                "4",
                "--seed",
                seed,
                "--t-transient",
                "50",
                "-o",
                output,
            ],
        );
        read(d, output)
    };
    let first = run("7", "a.json");
    let starts = first["starts"].as_array().unwrap();
    assert_eq!(starts.len(), 3 + 4, "{starts:?}");
    assert_eq!(starts[2], serde_json::json!({"y": 1.4}));
    for random in &starts[3..] {
        let (x, y) = (random["x"].as_f64().unwrap(), random["y"].as_f64().unwrap());
        assert!(x.abs() <= 1.3 && y.abs() <= 1.4, "{random}");
    }
    assert_eq!(first["cells"].as_array().unwrap().len(), 2 * 7);
    assert_eq!(first["perturbed"], serde_json::json!(["x", "y"]));
    let again = run("7", "b.json");
    assert_eq!(first["starts"], again["starts"]);
    // The same cells, but for the branch files' names (a-…, b-…).
    let renamed = |summary: &serde_json::Value, stem: &str| {
        summary["cells"]
            .to_string()
            .replace(&format!("\"{stem}-branch"), "\"branch")
    };
    assert_eq!(renamed(&first, "a"), renamed(&again, "b"));
    // Both families are found: the listed starts x = 0.3 and 1.3 reach the
    // small and the large cycle, and so do random ones.
    let sizes: Vec<f64> = first["cells"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["par"] == 0.2)
        .map(|c| c["size"].as_f64().unwrap())
        .collect();
    assert!(
        (sizes[0] / cycle_radius(0.2, 0.1) - 1.0).abs() < 1e-6,
        "{sizes:?}"
    );
    assert!(
        (sizes[1] / cycle_radius(0.2, 2.0) - 1.0).abs() < 1e-6,
        "{sizes:?}"
    );
    let other = run("8", "c.json");
    assert_ne!(first["starts"][3], other["starts"][3]);
}

/// Branches both ways from each attractor (the default): on `two-cycles`
/// over μ ∈ [−0.3, 0.6] the large cycle at 0.6 is continued first; the
/// small cycle at 0.3 lies on no branch yet, so it gets its own, down to
/// the Hopf point at 0 and up over the small family's fold μ = 2/(3√3)
/// (1e-8) onto the unstable middle family, which leaves the range at −0.3.
/// With `--direction down` that fold is not seen.
#[test]
fn explore_continues_each_attractor_both_ways() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let problem = bundled("two-cycles");
    let args = [
        "explore",
        problem.as_str(),
        "--par",
        "mu",
        "--range",
        "-0.3:0.6",
        "--values",
        "4",
        "--perturb",
        "x=0.3,1.3",
        "--t-transient",
        "50",
    ];
    let run = |extra: &[&str], output: &str| {
        let mut line = args.to_vec();
        line.extend_from_slice(extra);
        line.extend(["-o", output]);
        succeed(d, &line);
        read(d, output)
    };
    let fold = 2.0 / (3.0 * 3.0f64.sqrt());
    let both = run(&[], "both.json");
    let branches = both["branches"].as_array().unwrap();
    let up: Vec<&serde_json::Value> = branches.iter().filter(|b| b["direction"] == "up").collect();
    assert_eq!(up.len(), 2, "{branches:?}");
    assert!(up[1]["file"]
        .as_str()
        .unwrap()
        .ends_with("both-branch2-up.json"));
    let upper_fold = up[1]["folds"][0][1].as_f64().unwrap();
    assert!((upper_fold - fold).abs() < 1e-8, "{upper_fold}");
    let down = run(&["--direction", "down"], "down.json");
    let folds: Vec<&serde_json::Value> = down["branches"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|b| b["folds"].as_array().unwrap())
        .collect();
    assert!(folds.is_empty(), "{folds:?}");
}

/// SIGTERM during the cells' simulations: the cells not yet simulated are
/// left out with the reason, no branch is started, the summary says
/// `complete: false`, `stop_reason: "interrupted"`, and the exit is 3.
/// 200 Lorenz cells of 5000 returns each take about 20 s on two cores;
/// the signal comes after 0.5 s.
#[cfg(unix)]
#[test]
fn an_interrupted_explore_writes_what_it_has_and_exits_3() {
    let dir = tempfile::tempdir().unwrap();
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_bifur"))
        .current_dir(dir.path())
        .args([
            "explore",
            &bundled("lorenz"),
            "--par",
            "r",
            "--range",
            "20:30",
            "--values",
            "200",
            "--perturb",
            "x=1",
            "--lyapunov-returns",
            "5000",
            "-o",
            "lz.json",
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(500));
    common::terminate(&child);
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(3));
    let summary = read(dir.path(), "lz.json");
    assert_eq!(summary["complete"], false);
    assert_eq!(summary["stop_reason"], "interrupted");
    let cells = summary["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 200);
    let left_out = cells
        .iter()
        .filter(|c| {
            c["message"]
                .as_str()
                .is_some_and(|m| m.contains("interrupted"))
        })
        .count();
    assert!(left_out > 100, "{left_out} cells left out");
    assert!(summary["branches"].as_array().unwrap().is_empty());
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
