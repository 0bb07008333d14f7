//! The brute-force subcommands end to end (real binary): sweep against
//! continuation, Poincaré sections, Lyapunov exponents from a problem and
//! from a series, the grid maps, and their bad-input errors.

use crate::common;
use common::{bautin_branches, bifur, bundled, numbers, read, succeed};

#[test]
fn sweep_maxima_lie_on_the_stable_continued_branch() {
    // The cross-check: a downward ramp over the Bautin normal form
    // (β = 1) against `bifur continue` from HB1. Every sweep maximum
    // (μ_s, x_max) must lie within 1e-4 of the stable part of the branch. On
    // that part μ is a smooth function of the amplitude (μ = r⁴ − r²), so
    // we interpolate the branch's μ at the sweep's x_max (quadratic through
    // the three nearest branch points) and bound the parameter distance,
    // which bounds the distance to the curve from above.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let problem = bundled("bautin");
    bautin_branches(d, &["--ds-max", "0.02"]);
    succeed(
        d,
        &[
            "sweep",
            &problem,
            "--par",
            "mu",
            "--from",
            "0.3",
            "--to",
            "-0.4",
            "--step",
            "0.01",
            "--x0",
            "x=1",
            "--transient",
            "150",
            "--record",
            "20",
            "--rtol",
            "1e-10",
            "--atol",
            "1e-12",
            "-o",
            "sweep.json",
        ],
    );
    let branch = read(d, "po.json");
    let stable: Vec<(f64, f64)> = branch["points"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| p["stable"] == true)
        .map(|p| (p["par"].as_f64().unwrap(), p["max"]["x"].as_f64().unwrap()))
        .collect();
    assert!(stable.len() > 10);
    let sweep = read(d, "sweep.json");
    assert_eq!(sweep["format"], "bifur.sweep/1");
    assert_eq!(sweep["complete"], true);
    let points = sweep["points"].as_array().unwrap();
    assert_eq!(points.len(), 71);
    let mut checked = 0;
    let mut last_oscillating = f64::INFINITY;
    for point in points {
        let mu = point["par"].as_f64().unwrap();
        let maxima = numbers(&point["maxima"]["x"]);
        if maxima.iter().all(|m| *m < 0.1) {
            continue;
        }
        last_oscillating = last_oscillating.min(mu);
        for m in maxima {
            let mut nearest = stable.clone();
            nearest.sort_by(|a, b| (a.1 - m).abs().total_cmp(&(b.1 - m).abs()));
            let [(p0, r0), (p1, r1), (p2, r2)] = [nearest[0], nearest[1], nearest[2]];
            let mu_branch = p0 * (m - r1) * (m - r2) / ((r0 - r1) * (r0 - r2))
                + p1 * (m - r0) * (m - r2) / ((r1 - r0) * (r1 - r2))
                + p2 * (m - r0) * (m - r1) / ((r2 - r0) * (r2 - r1));
            assert!(
                (mu_branch - mu).abs() < 1e-4,
                "sweep maximum {m} at μ = {mu} is {} from the branch",
                (mu_branch - mu).abs()
            );
            checked += 1;
        }
    }
    assert!(checked > 100, "{checked}");
    // The ramp loses the cycle at the fold μ = −0.25 (within the step).
    assert!(
        (last_oscillating + 0.25).abs() <= 0.01 + 1e-9,
        "{last_oscillating}"
    );
}

#[test]
fn parallel_ramps_both_ways_show_the_hysteresis() {
    // --both runs the reverse ramp from the same start in parallel. From
    // x = 1 the down ramp keeps the large cycle to μ = −0.25; the up ramp
    // from −0.4 starts at rest (the disturbance of 1e-3 per value decays
    // while μ < 0) and reaches the large cycle only above the Hopf point.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    succeed(
        d,
        &[
            "sweep",
            &bundled("bautin"),
            "--par",
            "mu",
            "--from",
            "0.3",
            "--to",
            "-0.4",
            "--step",
            "0.05",
            "--start",
            "x=1",
            "--both",
            "--disturb",
            "x=1e-3",
            "--transient",
            "150",
            "--record",
            "20",
            "-o",
            "s.json",
        ],
    );
    let sweep = read(d, "s.json");
    assert_eq!(sweep["ramps"].as_array().unwrap().len(), 2);
    let mut down_lowest = f64::INFINITY;
    let mut up_first = f64::INFINITY;
    for point in sweep["points"].as_array().unwrap() {
        let mu = point["par"].as_f64().unwrap();
        let big = numbers(&point["maxima"]["x"]).iter().any(|m| *m > 0.5);
        match (point["ramp"].as_u64().unwrap(), big) {
            (0, true) => down_lowest = down_lowest.min(mu),
            (1, true) => up_first = up_first.min(mu),
            _ => {}
        }
    }
    assert!((down_lowest + 0.25).abs() < 1e-9, "{down_lowest}");
    assert!(up_first > 0.0 && up_first <= 0.1 + 1e-9, "{up_first}");
}

#[test]
fn poincare_section_of_the_hopf_cycle_on_the_command_line() {
    // The Hopf cycle at μ = 0.5 is the circle r = √μ turning
    // counter-clockwise (y' = x on it), so y falls through 0 where x = −√μ.
    // Bound 1e-8 (tolerances 1e-11).
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    succeed(
        d,
        &[
            "poincare",
            &bundled("hopf"),
            "--set",
            "mu=0.5",
            "--x0",
            "x=0.7",
            "--section",
            "y=0,down",
            "--points",
            "4",
            "--transient",
            "30",
            "--rtol",
            "1e-11",
            "--atol",
            "1e-13",
            "-o",
            "p.json",
        ],
    );
    let section = read(d, "p.json");
    assert_eq!(section["format"], "bifur.poincare/1");
    assert_eq!(section["complete"], true);
    let points = section["points"].as_array().unwrap();
    assert_eq!(points.len(), 4);
    for p in points {
        let x = numbers(&p["state"]);
        assert!(
            (x[0] + 0.5f64.sqrt()).abs() < 1e-8 && x[1].abs() < 1e-12,
            "{x:?}"
        );
    }
}

#[test]
fn lyapunov_exponents_from_the_problem_and_from_its_series() {
    // Lorenz at r = 28: λ1 = 0.905 ± 0.02 and the sum −13.667 (1e-3) by the
    // variational method; the time-delay estimate from x(t) alone within
    // 25 % (issue bounds; see tests/suite/analysis.rs for the sources).
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let problem = bundled("lorenz");
    succeed(
        d,
        &[
            "lyapunov",
            &problem,
            "--exponents",
            "3",
            "--t",
            "1500",
            "--transient",
            "20",
            "--interval",
            "0.5",
            "-o",
            "l.json",
        ],
    );
    let result = read(d, "l.json");
    assert_eq!(result["format"], "bifur.lyapunov/1");
    let exponents = numbers(&result["exponents"]);
    assert!((exponents[0] - 0.905).abs() < 0.02, "{exponents:?}");
    assert!((exponents.iter().sum::<f64>() + 13.0 + 2.0 / 3.0).abs() < 1e-3);
    let trace = result["trace"].as_array().unwrap();
    assert_eq!(trace.len(), 3000);
    assert_eq!(numbers(&trace[0]).len(), 4);

    succeed(
        d,
        &[
            "simulate", &problem, "--t-end", "450", "--dt", "0.01", "-o", "x.csv",
        ],
    );
    let out = succeed(
        d,
        &[
            "lyapunov",
            "--series",
            "x.csv",
            "--column",
            "x",
            "--embedding",
            "3",
            "--delay",
            "0.1",
            "-o",
            "w.json",
        ],
    );
    let estimate = numbers(&read(d, "w.json")["exponents"])[0];
    assert!((estimate - 0.905).abs() < 0.25 * 0.905, "{estimate}: {out}");
}

#[test]
fn eigenvalue_and_transient_maps_over_the_bautin_plane() {
    // Eigen map: the origin's eigenvalues are μ ± i, so the largest real
    // part equals μ at every cell (1e-9). Transient map (β = 1, disturbance
    // x = 0.3, examined over [100, 110]): for μ < −0.25 the disturbance dies
    // out (below 1e-3); for μ > 0 the motion is on the large cycle, whose
    // radius √((1 + √(1 + 4μ))/2) bounds |x| (1e-6).
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let problem = bundled("bautin");
    succeed(
        d,
        &[
            "eigmap", &problem, "--par", "mu", "--range", "-0.5:0.5", "--steps", "10", "--par2",
            "beta", "--range2", "-1:1", "--steps2", "4", "-o", "e.json",
        ],
    );
    let map = read(d, "e.json");
    assert_eq!(map["format"], "bifur.map/1");
    let cells = map["points"].as_array().unwrap();
    assert_eq!(cells.len(), 55);
    for c in cells {
        let mu = c["par"][0].as_f64().unwrap();
        assert!((c["max_real"].as_f64().unwrap() - mu).abs() < 1e-9);
        assert!((c["imag"].as_f64().unwrap() - 1.0).abs() < 1e-9);
    }
    succeed(
        d,
        &[
            "transient",
            &problem,
            "--par",
            "mu",
            "--range",
            "-0.4:0.3",
            "--steps",
            "14",
            "--par2",
            "beta",
            "--range2",
            "0.9:1.1",
            "--steps2",
            "2",
            "--disturb",
            "x=0.3",
            "--t",
            "100",
            "--window",
            "10",
            "--rtol",
            "1e-10",
            "--atol",
            "1e-12",
            "-o",
            "t.json",
        ],
    );
    let map = read(d, "t.json");
    assert_eq!(map["complete"], true);
    let cells = map["points"].as_array().unwrap();
    assert_eq!(cells.len(), 45);
    for c in cells {
        let (mu, beta) = (c["par"][0].as_f64().unwrap(), c["par"][1].as_f64().unwrap());
        let largest = c["max"]["x"].as_f64().unwrap();
        if mu < -beta * beta / 4.0 - 0.01 {
            assert!(largest < 1e-3, "μ = {mu}, β = {beta}: {largest}");
        }
        if mu > 0.0 {
            let r = ((beta + (beta * beta + 4.0 * mu).sqrt()) / 2.0).sqrt();
            assert!(
                (largest - r).abs() < 1e-6,
                "μ = {mu}, β = {beta}: {largest} vs {r}"
            );
        }
    }
}

#[test]
fn bad_analysis_input_is_refused_with_a_reason() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let problem = bundled("bautin");
    let cases: &[(&[&str], &str)] = &[
        (
            &[
                "sweep", &problem, "--par", "nu", "--from", "0", "--to", "1", "--step", "0.1",
            ],
            "--par nu: not a parameter",
        ),
        (
            &[
                "sweep", &problem, "--par", "mu", "--from", "0", "--to", "1", "--step", "-0.1",
            ],
            "--step -0.1: must be a positive number",
        ),
        (
            &[
                "sweep",
                &problem,
                "--par",
                "mu",
                "--from",
                "0",
                "--to",
                "1",
                "--step",
                "0.1",
                "--observe",
                "q",
            ],
            "--observe q: not a state",
        ),
        (
            &["poincare", &problem, "--section", "x=0,sideways"],
            "direction 'sideways'",
        ),
        (&["poincare", &problem], "give the section"),
        (
            &["lyapunov", &problem, "--exponents", "5"],
            "must lie in 1..=2",
        ),
        (
            &["lyapunov", "--series", "missing.csv", "--delay", "0.1"],
            "missing.csv",
        ),
        (
            &[
                "eigmap", &problem, "--par", "mu", "--range", "0:1", "--par2", "mu", "--range2",
                "0:1",
            ],
            "both 'mu'",
        ),
        (
            &[
                "sweep", &problem, "--par", "mu", "--from", "0", "--to", "1", "--step", "1e-12",
            ],
            "a ramp takes at most 1e7",
        ),
        (
            &[
                "critical", &problem, "--par", "mu", "--range", "-1:1", "--par2", "beta",
                "--range2", "0:1", "--steps", "0",
            ],
            "must lie in 1..=100000",
        ),
    ];
    for (args, expected) in cases {
        let out = bifur(d, args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
    }
    std::fs::write(d.join("bad.csv"), "t,x\n0,1\n0.1,oops\n").unwrap();
    let out = bifur(d, &["lyapunov", "--series", "bad.csv", "--delay", "0.1"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("bad.csv line 3"), "{stderr}");
}

#[test]
fn a_log_axis_spaces_the_grid_geometrically_and_plots_as_log10() {
    // `--log2` over β ∈ [0.001, 10] in 4 steps: exactly 0.001, 0.01, 0.1,
    // 1, 10 (ratios 10 to 1e-12, the ends as typed); the map records
    // `log_axes` and still has max Re λ = μ in every cell (the Bautin
    // origin's eigenvalues μ ± i do not depend on β); the plot draws it.
    // A log axis over a range through zero is refused naming the option.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let problem = bundled("bautin");
    succeed(
        d,
        &[
            "eigmap", &problem, "--par", "mu", "--range", "-0.5:0.5", "--steps", "2", "--par2",
            "beta", "--range2", "0.001:10", "--steps2", "4", "--log2", "-o", "e.json",
        ],
    );
    let map = read(d, "e.json");
    assert_eq!(map["log_axes"], serde_json::json!([false, true]));
    let betas = numbers(&map["values"][1]);
    assert_eq!(betas.first(), Some(&0.001));
    assert_eq!(betas.last(), Some(&10.0));
    for (k, pair) in betas.windows(2).enumerate() {
        assert!(
            (pair[1] / pair[0] - 10.0).abs() < 1e-12,
            "step {k}: {pair:?}"
        );
    }
    for c in map["points"].as_array().unwrap() {
        let mu = c["par"][0].as_f64().unwrap();
        assert!((c["max_real"].as_f64().unwrap() - mu).abs() < 1e-9);
    }
    succeed(d, &["plot", "e.json", "-o", "e.svg"]);
    let svg = std::fs::read_to_string(d.join("e.svg")).unwrap();
    assert!(
        svg.contains("log10 beta"),
        "the axis is not labelled as log10"
    );
    let out = bifur(
        d,
        &[
            "eigmap", &problem, "--par", "mu", "--range", "-0.5:0.5", "--log", "--par2", "beta",
            "--range2", "0.1:1", "-o", "f.json",
        ],
    );
    let message = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && message.contains("--range") && message.contains("MIN > 0"),
        "{message}"
    );
}
