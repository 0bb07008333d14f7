//! Two-parameter continuation against analytic curves, the first Lyapunov
//! coefficient against normal forms and the orbit amplitude, and the fold
//! curve against one-parameter continuations at fixed second parameter.

use crate::common;
use common::{bautin_branches, bifur, bundled, numbers, read, succeed, wheelset_branches};

use bifur::cont::hopf_normal_form::first_lyapunov_coefficient;
use bifur::cont::periodic::sample_trajectory;
use bifur::models::load_problem;
use bifur::ode::IntegratorParams;
use serde_json::Value;
use std::path::Path;

fn par(point: &Value) -> (f64, f64) {
    (
        point["par"][0].as_f64().unwrap(),
        point["par"][1].as_f64().unwrap(),
    )
}

/// In `dir`: the Bautin branches and the fold curve from their LPC1 in
/// (mu, beta) with `extra` options, read back.
fn bautin_fold_curve(dir: &Path, extra: &[&str]) -> Value {
    let problem = bundled("bautin");
    bautin_branches(dir, &[]);
    let mut args = vec![
        "fold2", &problem, "--from", "po.json", "--point", "LPC1", "--par", "mu", "--par2", "beta",
        "-o", "lpc.json",
    ];
    args.extend_from_slice(extra);
    succeed(dir, &args);
    read(dir, "lpc.json")
}

#[test]
fn first_lyapunov_coefficient_of_normal_forms() {
    // Bautin normal form at μ = 0: in u = x + iy, u' = iu + β u|u|². With
    // ⟨q, q⟩ = 1 the normal-form coordinate is z = u/√2, so
    // z' = iz + 2β z|z|² and l1 = Re(c1)/ω = 2β (Kuznetsov 2004, §3.5).
    // Hopf normal form x' = μx − y − x(x² + y²): β = −1, l1 = −2. Bound
    // 1e-6: central differences of the exact Jacobian.
    let bautin = load_problem(Path::new(&bundled("bautin"))).unwrap();
    for beta in [-1.0, 0.3, 1.0, 2.0] {
        let l1 = first_lyapunov_coefficient(bautin.system.as_ref(), &[0.0, 0.0], &[0.0, beta], 1.0)
            .unwrap();
        assert!((l1 - 2.0 * beta).abs() < 1e-6, "β = {beta}: {l1}");
    }
    let hopf = load_problem(Path::new(&bundled("hopf"))).unwrap();
    let l1 = first_lyapunov_coefficient(hopf.system.as_ref(), &[0.0, 0.0], &[0.0], 1.0).unwrap();
    assert!((l1 + 2.0).abs() < 1e-6, "{l1}");
}

#[test]
fn first_lyapunov_coefficient_predicts_the_brusselator_orbit_size() {
    // An independent check with quadratic terms (the B-terms of the
    // formula): near a Hopf point the orbit is x0 + 2 Re(z q e^{iωt}) with
    // |z|² = −σ/(ω l1), σ the real part of the critical eigenvalues, so the
    // mean of |x − x0|² over a period is −2σ/(ω l1) + O(σ²). Brusselator
    // A = 1 (HB at B = 2, ω = 1, σ = (B − 2)/2): at B = 2.002 the orbit
    // found by simulation must match l1 to 1 % (the O(σ) remainder is
    // about 0.1 %).
    let problem = load_problem(Path::new(&bundled("brusselator"))).unwrap();
    let system = problem.system.as_ref();
    let l1 = first_lyapunov_coefficient(system, &[1.0, 2.0], &[1.0, 2.0], 1.0).unwrap();
    assert!(l1 < 0.0, "supercritical");
    let b = 2.002;
    let sigma = (b - 2.0) / 2.0;
    let params = IntegratorParams {
        rtol: 1e-11,
        atol: 1e-13,
        ..Default::default()
    };
    let settled = sample_trajectory(system, &[1.0, b], &[1.05, b], 30_000.0, 2, &params).unwrap();
    let count = 2000;
    let omega = (1.0f64 - sigma * sigma).sqrt();
    let samples = sample_trajectory(
        system,
        &[1.0, b],
        &settled[2..],
        2.0 * std::f64::consts::PI / omega / count as f64,
        count,
        &params,
    )
    .unwrap();
    let equilibrium = [1.0, b];
    let mean_square: f64 = samples
        .chunks(2)
        .map(|x| (x[0] - equilibrium[0]).powi(2) + (x[1] - equilibrium[1]).powi(2))
        .sum::<f64>()
        / count as f64;
    let predicted = -2.0 * sigma / (omega * l1);
    eprintln!("Brusselator: l1 = {l1}, mean square {mean_square}, predicted {predicted}");
    assert!(
        (mean_square / predicted - 1.0).abs() < 0.01,
        "mean |x − x0|² = {mean_square}, predicted {predicted} (l1 = {l1})"
    );
}

#[test]
fn bautin_fold_of_cycles_curve_and_agreement_with_the_slow_way() {
    // LPC curve μ = −β²/4 for β in [0.2, 2] (1e-6 on every point, issue
    // bound; the residual is exact, so the points sit on the curve to the
    // integration accuracy). Then at β = 0.5, 1.5 (UZ points, located to
    // 1e-8 in β) a one-parameter `bifur continue` at fixed β must find its
    // LPC at the same μ (1e-6).
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let problem = bundled("bautin");
    let curve = bautin_fold_curve(d, &["--range2", "0.2:2", "--mark", "0.5,1.5"]);
    assert_eq!(curve["format"], "bifur.curve/1");
    assert_eq!(curve["type"], "LPC");
    assert_eq!(curve["complete"], true);
    let points = curve["points"].as_array().unwrap();
    assert!(points.len() > 20);
    let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in points {
        let (mu, beta) = par(p);
        low = low.min(beta);
        high = high.max(beta);
        assert!(
            (mu + beta * beta / 4.0).abs() < 1e-6,
            "μ = {mu} at β = {beta}"
        );
        // The orbits of the fold pair exist for μ above the fold.
        assert_eq!(p["orbits_exist"], "above");
        // At a fold of cycles a second multiplier is 1 (besides the trivial one).
        let ones = p["multipliers"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|z| (z[0].as_f64().unwrap() - 1.0).abs() < 1e-5)
            .count();
        assert_eq!(ones, 2, "{p}");
    }
    assert!(low < 0.2 + 1e-6 && high > 2.0 - 1e-6, "{low}..{high}");
    let marks: Vec<&Value> = curve["special"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s["type"] == "UZ")
        .collect();
    assert_eq!(marks.len(), 2);
    for mark in marks {
        let (mu_curve, beta) = par(mark);
        let set = format!("beta={beta}");
        succeed(
            d,
            &[
                "eq", &problem, "--par", "mu", "--range", "-1:0.5", "--set", &set, "-o", "e.json",
            ],
        );
        succeed(
            d,
            &[
                "continue", &problem, "--par", "mu", "--range", "-1:0.5", "--from", "e.json",
                "--point", "HB1", "--set", &set, "-o", "p.json",
            ],
        );
        let branch = read(d, "p.json");
        let lpc = branch["special"]
            .as_array()
            .unwrap()
            .iter()
            .find(|s| s["type"] == "LPC")
            .expect("an LPC at fixed β");
        let mu_slow = lpc["par"].as_f64().unwrap();
        assert!(
            (mu_slow - mu_curve).abs() < 1e-6,
            "β = {beta}: slow way {mu_slow}, fold2 {mu_curve}"
        );
    }
}

#[test]
fn fold_of_cycles_curve_ends_at_the_bautin_point() {
    // The LPC curve μ = −β²/4 of the Bautin normal form ends at (0, 0),
    // where its orbit (radius √(β/2)) shrinks to zero on the Hopf line.
    // Followed with β down to −1 it must stop there as GH, not run through
    // zero amplitude and retrace itself with the phase mirrored (before
    // this test: 84 points, half of them the mirrored copy). At the GH point
    // the fold system is singular (M = I), so the last point it solves is
    // at a small radius r: β = 2r² < 1e-4 is r < 7e-3, and μ = −β²/4 is
    // then below 2.5e-9 in size.
    let dir = tempfile::tempdir().unwrap();
    let curve = bautin_fold_curve(dir.path(), &["--range2", "-1:2"]);
    assert_eq!(curve["complete"], true);
    let stop = curve["stop_reason"].as_str().unwrap();
    assert!(stop.contains("ended at a GH point"), "{stop}");
    let specials = curve["special"].as_array().unwrap();
    let gh: Vec<&Value> = specials.iter().filter(|s| s["type"] == "GH").collect();
    assert_eq!(gh.len(), 1, "{specials:?}");
    let (mu, beta) = par(gh[0]);
    assert!(
        beta.abs() < 1e-4 && mu.abs() < 2.5e-9,
        "GH at ({mu}, {beta})"
    );
    let radius = gh[0]["state"][0]
        .as_f64()
        .unwrap()
        .hypot(gh[0]["state"][1].as_f64().unwrap());
    assert!(radius < 7e-3, "radius {radius}");
    // No mirrored copy: every orbit starts on the same side of the
    // equilibrium, and every point lies on the curve with β ≥ 0 — the GH
    // end itself to its location's accuracy above (measured: β = −2.0e-5
    // since Hopf orbits start a quarter period later; before, above
    // −1e-9). (The side of the start's larger component: orbits from a
    // Hopf point start a quarter period after their largest excursion in
    // the first state, where that state is zero.)
    let points = curve["points"].as_array().unwrap();
    let first = numbers(&points[0]["state"]);
    let k = if first[0].abs() > first[1].abs() {
        0
    } else {
        1
    };
    let side = first[k].signum();
    for p in points {
        let (mu, beta) = par(p);
        assert!(p["state"][k].as_f64().unwrap() * side > 0.0, "{p}");
        let floor = if p["index"] == gh[0]["index"] {
            -1e-4
        } else {
            -1e-9
        };
        assert!(beta > floor && (mu + beta * beta / 4.0).abs() < 1e-6, "{p}");
    }
}

#[test]
fn hopf_curves_of_bautin_and_brusselator() {
    // Bautin: the HB curve is μ = 0 for every β; the first Lyapunov
    // coefficient 2β changes sign at the Bautin point β = 0 (GH, located to
    // 1e-6: l1 carries finite-difference error of about 5e-8).
    // Brusselator: B = 1 + A² for A in [0.5, 3] (1e-7, issue bound).
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let bautin = bundled("bautin");
    succeed(
        d,
        &[
            "eq", &bautin, "--par", "mu", "--range", "-0.5:0.5", "-o", "eq.json",
        ],
    );
    succeed(
        d,
        &[
            "fold2", &bautin, "--from", "eq.json", "--point", "HB1", "--par", "mu", "--par2",
            "beta", "--range2", "-1:1.5", "-o", "hb.json",
        ],
    );
    let curve = read(d, "hb.json");
    assert_eq!(curve["type"], "HB");
    for p in curve["points"].as_array().unwrap() {
        let (mu, beta) = par(p);
        assert!(mu.abs() < 1e-9, "{mu}");
        let l1 = p["first_lyapunov_coefficient"].as_f64().unwrap();
        assert!((l1 - 2.0 * beta).abs() < 1e-6, "{l1} at β = {beta}");
        let expected = if beta < 0.0 {
            "supercritical"
        } else {
            "subcritical"
        };
        if beta.abs() > 1e-6 {
            assert_eq!(p["criticality"], expected);
        }
    }
    let special = curve["special"].as_array().unwrap();
    assert_eq!(special.len(), 1, "{special:?}");
    assert_eq!(special[0]["label"], "GH1");
    assert!(par(&special[0]).1.abs() < 1e-6);

    let brusselator = bundled("brusselator");
    succeed(
        d,
        &[
            "eq",
            &brusselator,
            "--par",
            "B",
            "--range",
            "1:3",
            "-o",
            "beq.json",
        ],
    );
    succeed(
        d,
        &[
            "fold2",
            &brusselator,
            "--from",
            "beq.json",
            "--point",
            "HB1",
            "--par",
            "B",
            "--par2",
            "A",
            "--range2",
            "0.5:3",
            "-o",
            "bhb.json",
        ],
    );
    let curve = read(d, "bhb.json");
    let points = curve["points"].as_array().unwrap();
    let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in points {
        let (b, a) = par(p);
        low = low.min(a);
        high = high.max(a);
        assert!((b - 1.0 - a * a).abs() < 1e-7, "B = {b} at A = {a}");
        assert!(
            (p["omega"].as_f64().unwrap() - a).abs() < 1e-7,
            "ω = A on the curve"
        );
    }
    assert!(low < 0.5 + 1e-6 && high > 3.0 - 1e-6);
}

#[test]
fn fold2_steps_evenly_in_parameters_of_unlike_ranges() {
    // The Brusselator's Hopf curve B = 1 + A² with B written in thousandths
    // (Bk = 1000 B, over 1000:12000 against A over 0.5:3): with --range the
    // arclength counts Bk and the states relative to their ranges, so the
    // curve takes about as many points as in B's own units (measured 62
    // against 65; with weights 1 the run in thousandths stopped at 300
    // points each way with A within 0.99–1.01) and stays on B = 1 + A²
    // (1e-7, as above).
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut spec: Value =
        serde_json::from_str(&std::fs::read_to_string(bundled("brusselator")).unwrap()).unwrap();
    spec["model"]["equations"] = serde_json::json!({
        "x": "A - (Bk/1000 + 1)*x + x^2*y",
        "y": "Bk/1000*x - x^2*y"
    });
    spec["parameters"] = serde_json::json!({"A": 1.0, "Bk": 1500.0});
    std::fs::write(d.join("kilo.json"), spec.to_string()).unwrap();
    let curve = |problem: &str, first: &str, range: &str, name: &str| -> Vec<(f64, f64)> {
        let eq = format!("{name}-eq.json");
        let out = format!("{name}-hb.json");
        succeed(
            d,
            &["eq", problem, "--par", first, "--range", range, "-o", &eq],
        );
        succeed(
            d,
            &[
                "fold2", problem, "--from", &eq, "--point", "HB1", "--par", first, "--range",
                range, "--par2", "A", "--range2", "0.5:3", "-o", &out,
            ],
        );
        read(d, &out)["points"]
            .as_array()
            .unwrap()
            .iter()
            .map(par)
            .collect()
    };
    let plain = curve(&bundled("brusselator"), "B", "1:12", "plain");
    let kilo_problem = d.join("kilo.json");
    let kilo = curve(kilo_problem.to_str().unwrap(), "Bk", "1000:12000", "kilo");
    assert!(
        kilo.len() <= plain.len() + plain.len() / 2 + 2,
        "{} points in thousandths against {}",
        kilo.len(),
        plain.len()
    );
    let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
    for (bk, a) in &kilo {
        low = low.min(*a);
        high = high.max(*a);
        assert!(
            (bk / 1000.0 - 1.0 - a * a).abs() < 1e-7,
            "Bk = {bk} at A = {a}"
        );
    }
    assert!(
        low < 0.5 + 1e-6 && high > 3.0 - 1e-6,
        "A over [{low}, {high}]"
    );
    eprintln!("points: {} in B, {} in Bk", plain.len(), kilo.len());
}

#[test]
fn fold2_refuses_bad_starts_with_reasons() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let bautin = bundled("bautin");
    succeed(
        d,
        &[
            "eq", &bautin, "--par", "mu", "--range", "-0.5:0.5", "-o", "eq.json",
        ],
    );
    let cases: &[(&[&str], &str)] = &[
        (
            &[
                "fold2", &bautin, "--from", "eq.json", "--point", "HB1", "--par", "beta", "--par2",
                "mu", "--range2", "0:1",
            ],
            "was continued in 'mu'",
        ),
        (
            &[
                "fold2", &bautin, "--from", "eq.json", "--point", "HB7", "--par", "mu", "--par2",
                "beta", "--range2", "0:2",
            ],
            "HB7",
        ),
        (
            &[
                "fold2", &bautin, "--from", "eq.json", "--point", "HB1", "--par", "mu", "--par2",
                "beta", "--range2", "2:3",
            ],
            "lies outside --range2",
        ),
    ];
    for (args, expected) in cases {
        let out = bifur(d, args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
    }
}

#[test]
fn period_doubling_and_symmetry_breaking_curves() {
    // The analytic problems of the engine tests (derivations in their
    // files): the PD of `period-doubling` is at α = 0 for every β < 0, and
    // the BPC of `pitchfork-cycle` at λ = 0 for every rotation speed ω > 0.
    // Both curves must hold that value on every point (1e-8: the defining
    // matrices Φ + I and H + I are exact derivatives of the discrete flow)
    // and cover the requested range of the second parameter.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (problem, first_par, par2, range2, at, label) in [
        (
            "period-doubling",
            "alpha",
            "beta",
            "-2:-0.2",
            "alpha=-0.2",
            "PD1",
        ),
        (
            "pitchfork-cycle",
            "lambda",
            "omega",
            "0.5:2",
            "lambda=-0.2",
            "BPC1",
        ),
    ] {
        let file = bundled(problem);
        let range = "-0.5:0.5";
        succeed(
            d,
            &[
                "continue",
                &file,
                "--par",
                first_par,
                "--range",
                range,
                "--from-simulation",
                "--at",
                at,
                "-o",
                "b.json",
            ],
        );
        succeed(
            d,
            &[
                "fold2", &file, "--from", "b.json", "--point", label, "--par", first_par, "--par2",
                par2, "--range2", range2, "-o", "c.json",
            ],
        );
        let curve = read(d, "c.json");
        assert_eq!(curve["type"], &label[..label.len() - 1]);
        let (low, high) = {
            let (a, b) = range2.split_once(':').unwrap();
            (a.parse::<f64>().unwrap(), b.parse::<f64>().unwrap())
        };
        let points = curve["points"].as_array().unwrap();
        let (mut seen_low, mut seen_high) = (f64::INFINITY, f64::NEG_INFINITY);
        for p in points {
            let (first, second) = par(p);
            assert!(
                first.abs() < 1e-8,
                "{problem}: {first_par} = {first} at {par2} = {second}"
            );
            seen_low = seen_low.min(second);
            seen_high = seen_high.max(second);
        }
        assert!(
            seen_low < low + 1e-6 && seen_high > high - 1e-6,
            "{problem}"
        );
    }
}

#[test]
fn critical_values_of_the_bautin_family() {
    // `bifur critical` over β: the linear value (HB) is μ = 0 for every β;
    // the nonlinear value (lowest μ with a stable orbit) is the Hopf point
    // itself where the Hopf bifurcation is supercritical (β ≤ 0) and the
    // fold μ = −β²/4 where it is subcritical (β > 0). Bounds 1e-8 (located
    // special points). Where the fold lies below the range (β = 1.5: −0.5625
    // < −0.5) no stable orbit is in range, and the record says why.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    succeed(
        d,
        &[
            "critical",
            &bundled("bautin"),
            "--par",
            "mu",
            "--range",
            "-0.5:0.5",
            "--par2",
            "beta",
            "--range2",
            "-1:1.5",
            "--steps",
            "10",
            "-o",
            "c.json",
        ],
    );
    let file = read(d, "c.json");
    assert_eq!(file["format"], "bifur.curve/1");
    assert_eq!(file["type"], "critical");
    let points = file["points"].as_array().unwrap();
    assert_eq!(points.len(), 11);
    for p in points {
        let beta = p["par2"].as_f64().unwrap();
        let linear = p["linear"].as_f64().unwrap();
        assert!(linear.abs() < 1e-8, "β = {beta}: linear {linear}");
        if beta > 1.3 {
            assert!(p["nonlinear"].is_null());
            let warning = p["warnings"][0].as_str().unwrap();
            assert!(warning.contains("left the range"), "{warning}");
            continue;
        }
        let nonlinear = p["nonlinear"].as_f64().unwrap();
        let (expected, source) = if beta > 1e-9 {
            (-beta * beta / 4.0, "LPC")
        } else {
            (0.0, "HB")
        };
        assert!(
            (nonlinear - expected).abs() < 1e-8,
            "β = {beta}: {nonlinear} vs {expected}"
        );
        assert_eq!(p["set_by"], source, "β = {beta}");
    }
    let changes = file["changes"].as_array().unwrap();
    assert_eq!(changes[0]["from"], "HB");
    assert_eq!(changes[0]["to"], "LPC");
    assert_eq!(changes[0]["between"], serde_json::json!([0.0, 0.25]));
}

/// `critical` with the steps of `eq` and `continue`: a budget of points
/// that ends the equilibria before the range's end is reported with each
/// value (a linear value of "none" holds only up to where they stopped),
/// and the default budget covers the Bautin family's range.
#[test]
fn critical_says_where_its_equilibria_stopped_short_of_the_range() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let args = [
        "critical",
        &bundled("bautin"),
        "--par",
        "mu",
        "--range",
        "-0.5:0.5",
        "--par2",
        "beta",
        "--range2",
        "0.5:1",
        "--steps",
        "1",
    ];
    let mut short = args.to_vec();
    short.extend(["--max-points", "5", "-o", "short.json"]);
    succeed(d, &short);
    for p in read(d, "short.json")["points"].as_array().unwrap() {
        assert!(p["linear"].is_null(), "{p}");
        let warning = p["warnings"][0].as_str().unwrap();
        assert!(
            warning.contains("the equilibria stopped at") && warning.contains("maximum number"),
            "{warning}"
        );
    }
    let mut whole = args.to_vec();
    whole.extend(["-o", "whole.json"]);
    succeed(d, &whole);
    for p in read(d, "whole.json")["points"].as_array().unwrap() {
        assert!(p["linear"].as_f64().unwrap().abs() < 1e-8, "{p}");
        assert!(p["warnings"].as_array().unwrap().is_empty(), "{p}");
    }
}

#[test]
fn neimark_sacker_curve_of_the_torus_problem() {
    // Truth (problems/torus.json): the cycle's multipliers are
    // exp(2πα) exp(±2πiω), so the NS curve in (α, ω) is α = 0 with
    // κ = cos θ = cos 2πω. Bound 1e-8 on every point over ω in [0.1, 0.45]
    // (measured 5e-15 and 8e-14: the defining matrix Φ² − 2κΦ + I uses the
    // exact derivatives of the discrete flow); the range passes the 1:4 and
    // 1:3 resonances (κ = 0, −1/2), which are codimension-two points of the
    // normal form but regular for the defining system.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let file = bundled("torus");
    succeed(
        d,
        &[
            "continue",
            &file,
            "--par",
            "alpha",
            "--range",
            "-0.2:0.2",
            "--from-simulation",
            "--at",
            "alpha=-0.2",
            "--t-transient",
            "50",
            "--ds",
            "0.05",
            "--ds-max",
            "0.1",
            "-o",
            "b.json",
        ],
    );
    succeed(
        d,
        &[
            "fold2",
            &file,
            "--from",
            "b.json",
            "--point",
            "NS1",
            "--par",
            "alpha",
            "--par2",
            "omega",
            "--range2",
            "0.1:0.45",
            "--max-points",
            "80",
            "-o",
            "c.json",
        ],
    );
    let curve = read(d, "c.json");
    assert_eq!(curve["type"], "NS");
    let points = curve["points"].as_array().unwrap();
    let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in points {
        let (alpha, omega) = par(p);
        let kappa = p["kappa"].as_f64().unwrap();
        let expected = (2.0 * std::f64::consts::PI * omega).cos();
        assert!(alpha.abs() < 1e-8, "alpha = {alpha} at omega = {omega}");
        assert!(
            (kappa - expected).abs() < 1e-8,
            "kappa {kappa} vs {expected}"
        );
        low = low.min(omega);
        high = high.max(omega);
    }
    assert!(
        low < 0.1 + 1e-6 && high > 0.45 - 1e-6,
        "covered {low}..{high}"
    );
}

#[test]
fn symmetry_breaking_curve_of_a_spatially_symmetric_orbit() {
    // pitchfork-cycle with the symmetry z → −z only (as in tests/suite/periodic.rs):
    // the cycle lies in the plane z = 0, which the symmetry fixes, and its
    // antisymmetric multiplier exp(2πλ) crosses +1 at λ = 0 for every
    // rotation speed ω. The BPC curve must hold λ = 0 on every point (1e-8;
    // measured 6e-13) over ω in [0.5, 2].
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let base = std::fs::read_to_string(bundled("pitchfork-cycle")).unwrap();
    let text = base.replace(
        r#""symmetry": {"x": "-x", "y": "-y", "z": "-z"}"#,
        r#""symmetry": {"z": "-z"}"#,
    );
    assert_ne!(text, base);
    let file = d.join("pitchfork-plane.json");
    std::fs::write(&file, text).unwrap();
    let file = file.to_str().unwrap();
    succeed(
        d,
        &[
            "continue",
            file,
            "--par",
            "lambda",
            "--range",
            "-0.2:0.3",
            "--from-simulation",
            "--at",
            "lambda=-0.2",
            "--ds",
            "0.05",
            "--ds-max",
            "0.1",
            "-o",
            "b.json",
        ],
    );
    succeed(
        d,
        &[
            "fold2", file, "--from", "b.json", "--point", "BPC1", "--par", "lambda", "--par2",
            "omega", "--range2", "0.5:2", "-o", "c.json",
        ],
    );
    let curve = read(d, "c.json");
    assert_eq!(curve["type"], "BPC");
    let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in curve["points"].as_array().unwrap() {
        let (lambda, omega) = par(p);
        assert!(lambda.abs() < 1e-8, "lambda = {lambda} at omega = {omega}");
        low = low.min(omega);
        high = high.max(omega);
    }
    assert!(
        low < 0.5 + 1e-6 && high > 2.0 - 1e-6,
        "covered {low}..{high}"
    );
}

#[test]
fn wheelset_fold_curve_against_adhesion_runs_end_to_end_and_agrees_with_the_slow_way() {
    // The conical wheelset's nonlinear critical speed (its LPC) followed
    // against μ over the whole [0.1, 0.4] the issue asks for, then checked
    // the slow way: `bifur critical` redoes equilibria, HB1 and the orbit
    // branch at fixed μ = 0.15, 0.25, 0.35, and its nonlinear speed (the
    // LPC there) must equal the curve's UZ point at that μ to 1e-6
    // relative (issue bound). Below μ ≈ 0.19 the fold speed is flat (the
    // model without flange contact is homogeneous in state and μ), so
    // 0.15 checks that branch and 0.25, 0.35 the rising part.
    fold_curve_runs_end_to_end_and_agrees_with_the_slow_way("mu", (0.1, 0.4), [0.15, 0.25, 0.35]);
}

#[test]
fn wheelset_fold_curve_against_yaw_damping_runs_end_to_end_and_agrees_with_the_slow_way() {
    // The same against the yaw damping over the issue's [10 %, 200 %] of
    // nominal. Near 200 % the fold orbit shrinks towards the Bautin point
    // (about 207 %) and the fold flattens (quadratic coefficient -7e-6 at
    // 200 %); with finite-difference Jacobians the curve stalled at 166 %
    // (174 % with tight sensitivities), with the exact vehicle Jacobian it
    // runs through. Checked at 50 %, 120 % and 190 % against `bifur
    // critical` (1e-6 relative).
    fold_curve_runs_end_to_end_and_agrees_with_the_slow_way(
        "yaw_damping",
        (0.1, 2.0),
        [0.5, 1.2, 1.9],
    );
}

/// fold2 of the conical wheelset's LPC1 against `par2` over `range`, with
/// UZ marks at `marks` (evenly spaced: `bifur critical --steps 2` takes
/// the ends and the middle), against `bifur critical` at those values.
fn fold_curve_runs_end_to_end_and_agrees_with_the_slow_way(
    par2: &str,
    range: (f64, f64),
    marks: [f64; 3],
) {
    let range2 = format!("{}:{}", range.0, range.1);
    let mark_list = format!("{},{},{}", marks[0], marks[1], marks[2]);
    // critical's three values are the ends and the middle of its range.
    let slow_range = format!("{}:{}", marks[0], marks[2]);
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let problem = bundled("wheelset-conical");
    wheelset_branches(d);
    succeed(
        d,
        &[
            "fold2", &problem, "--from", "po.json", "--point", "LPC1", "--par", "V", "--par2",
            par2, "--range2", &range2, "--range", "20:200", "--mark", &mark_list, "-o", "lpc.json",
        ],
    );
    let curve = read(d, "lpc.json");
    assert_eq!(curve["complete"], true);
    let (low, high) = curve["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| par(p).1)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), q| {
            (l.min(q), h.max(q))
        });
    assert!(
        low < range.0 + 1e-6 && high > range.1 - 1e-6,
        "{low}..{high}"
    );
    let args = vec![
        "critical",
        &problem,
        "--par",
        "V",
        "--range",
        "20:120",
        "--par2",
        par2,
        "--range2",
        &slow_range,
        "--steps",
        "2",
        "-o",
        "c.json",
    ];
    succeed(d, &args);
    let slow = read(d, "c.json");
    let marks: Vec<(f64, f64)> = curve["special"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s["type"] == "UZ")
        .map(par)
        .collect();
    assert_eq!(marks.len(), 3, "{marks:?}");
    for p in slow["points"].as_array().unwrap() {
        let q = p["par2"].as_f64().unwrap();
        assert_eq!(p["set_by"], "LPC", "{par2} = {q}");
        let v_slow = p["nonlinear"].as_f64().unwrap();
        let (v_curve, _) = *marks
            .iter()
            .find(|(_, mark)| (mark - q).abs() < 1e-6)
            .expect("a UZ point at this value");
        assert!(
            (v_slow - v_curve).abs() < 1e-6 * v_slow,
            "{par2} = {q}: slow way {v_slow}, fold2 {v_curve}"
        );
    }
}

#[test]
fn a_fold_curve_restarts_from_its_user_point_in_another_parameter() {
    // The conical wheelset's LPC1 followed over yaw damping to its user
    // point UZ at 1.2, then from that point of the curve file over the
    // primary stiffness k_x, marked at its own value 1e6, and from there
    // over yaw damping again, marked at 1.0. Truth: the start is the same
    // fold, so the restarted curves pass through the first curve's points:
    // V at (1.2, 1e6) as UZ1, and V at yaw damping 1.0 as the branch's
    // LPC1 (73.90148 m/s), each to 1e-8 (the folds' Newton tolerance).
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let problem = bundled("wheelset-conical");
    wheelset_branches(d);
    let lpc1 = common::fold_parameters(&read(d, "po.json"))[0];
    succeed(
        d,
        &[
            "fold2",
            &problem,
            "--from",
            "po.json",
            "--point",
            "LPC1",
            "--par",
            "V",
            "--par2",
            "yaw_damping",
            "--range2",
            "0.9:1.3",
            "--mark",
            "1.2",
            "-o",
            "yaw.json",
        ],
    );
    let first = read(d, "yaw.json");
    let uz = first["special"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["type"] == "UZ")
        .expect("a user point at 1.2")
        .clone();
    assert_eq!(uz["label"], "UZ1");
    succeed(
        d,
        &[
            "fold2",
            &problem,
            "--from",
            "yaw.json",
            "--point",
            "UZ1",
            "--par",
            "V",
            "--par2",
            "k_x",
            "--range2",
            "9e5:1.1e6",
            "-o",
            "kx.json",
        ],
    );
    let restarted = read(d, "kx.json");
    let start = par(&restarted["points"][0]);
    assert!((start.1 - 1e6).abs() < 1e-6, "{start:?}");
    assert!(
        (start.0 - uz["par"][0].as_f64().unwrap()).abs() < 1e-8,
        "{start:?} against {}",
        uz["par"]
    );
    // Back over yaw damping from the user point: through LPC1 at 1.0.
    succeed(
        d,
        &[
            "fold2",
            &problem,
            "--from",
            "yaw.json",
            "--point",
            "UZ1",
            "--par",
            "V",
            "--par2",
            "yaw_damping",
            "--range2",
            "0.9:1.3",
            "--mark",
            "1.0",
            "-o",
            "back.json",
        ],
    );
    let back = read(d, "back.json");
    let at_one = back["special"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["type"] == "UZ")
        .expect("a user point at 1.0");
    let v = at_one["par"][0].as_f64().unwrap();
    assert!((v - lpc1).abs() < 1e-8, "{v} against LPC1 {lpc1}");
    // A Hopf curve's points carry no eigenvector: refused, with the reason.
    succeed(
        d,
        &[
            "fold2",
            &problem,
            "--from",
            "eq.json",
            "--point",
            "HB1",
            "--par",
            "V",
            "--par2",
            "yaw_damping",
            "--range2",
            "0.9:1.1",
            "--mark",
            "1.05",
            "-o",
            "hb.json",
        ],
    );
    let out = bifur(
        d,
        &[
            "fold2",
            &problem,
            "--from",
            "hb.json",
            "--point",
            "UZ1",
            "--par",
            "V",
            "--par2",
            "k_x",
            "--range2",
            "9e5:1.1e6",
        ],
    );
    let message = String::from_utf8_lossy(&out.stderr);
    assert!(message.contains("curves of cycles"), "{message}");
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn a_fold_curve_taken_up_after_its_last_point_continues_as_an_uninterrupted_run() {
    // The Bautin fold curve μ = −β²/4 in (μ, β): cut after 8 points per
    // run, then taken up with --resume, it must give the uninterrupted
    // run's points and user points. Bound 1e-8: the resumed run sets the
    // fold system's borders at its last point instead of carrying them
    // from the point before, so each later point is the same solution
    // converged again, to the corrector's tolerance (1e-9); measured 9e-11.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let whole = bautin_fold_curve(d, &["--range2", "0.2:2", "--mark", "0.5,1.5"]);
    let problem = bundled("bautin");
    let options = [
        "--par", "mu", "--par2", "beta", "--range2", "0.2:2", "--mark", "0.5,1.5",
    ];
    let mut cut = vec!["fold2", &problem, "--from", "po.json", "--point", "LPC1"];
    cut.extend_from_slice(&options);
    cut.extend_from_slice(&["--max-points", "8", "-o", "cut.json"]);
    succeed(d, &cut);
    assert!(read(d, "cut.json")["points"].as_array().unwrap().len() < 16);
    let mut resume = vec!["fold2", &problem, "--resume", "cut.json"];
    resume.extend_from_slice(&options);
    let mut taken = resume.clone();
    taken.extend_from_slice(&["-o", "taken-up.json"]);
    succeed(d, &taken);
    let taken_up = read(d, "taken-up.json");
    assert_eq!(taken_up["complete"], true);
    assert_eq!(taken_up["start"], whole["start"]);
    let (a, b) = (
        whole["points"].as_array().unwrap(),
        taken_up["points"].as_array().unwrap(),
    );
    assert_eq!(a.len(), b.len());
    let values = |p: &Value| numbers(&p["state"]).into_iter().chain(numbers(&p["par"]));
    for (p, q) in a.iter().zip(b) {
        assert_eq!(p["run"], q["run"]);
        for (x, y) in values(p).zip(values(q)) {
            assert!(
                (x - y).abs() < 1e-8,
                "point {}: {x} against {y}",
                p["index"]
            );
        }
        // And on the analytic curve.
        let (mu, beta) = par(q);
        assert!((mu + beta * beta / 4.0).abs() < 1e-8, "{mu} {beta}");
    }
    let labels = |c: &Value| -> Vec<String> {
        c["special"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s["label"].to_string())
            .collect()
    };
    assert_eq!(labels(&whole), labels(&taken_up));
    // Other options are refused, naming the field that differs; a run that
    // reached its end is not taken up again.
    let mut other = resume.clone();
    other.extend_from_slice(&["--rtol", "1e-7", "-o", "other.json"]);
    let out = bifur(d, &other);
    assert_eq!(out.status.code(), Some(2));
    let error = String::from_utf8_lossy(&out.stderr);
    assert!(error.contains("cut.json: field 'shooting'"), "{error}");
    let mut again = vec!["fold2", &problem, "--resume", "taken-up.json"];
    again.extend_from_slice(&options);
    again.extend_from_slice(&["-o", "again.json"]);
    succeed(d, &again);
    assert_eq!(read(d, "again.json")["points"], taken_up["points"]);
    // Edited or foreign files are refused with exit code 2, naming the
    // file and the field.
    let refusal = |file: &str| {
        let mut args = vec!["fold2", problem.as_str(), "--resume", file];
        args.extend_from_slice(&options);
        let out = bifur(d, &args);
        assert_eq!(out.status.code(), Some(2));
        String::from_utf8_lossy(&out.stderr).to_string()
    };
    // A resume state of the wrong length.
    let mut short = read(d, "cut.json");
    short["resume"][0]["y"].as_array_mut().unwrap().pop();
    std::fs::write(d.join("short.json"), short.to_string()).unwrap();
    assert!(refusal("short.json").contains("short.json: field 'resume[0]'"));
    // A file without tracer states says so.
    let mut old = taken_up.clone();
    old.as_object_mut().unwrap().remove("resume");
    std::fs::write(d.join("old.json"), old.to_string()).unwrap();
    assert!(refusal("old.json").contains("no 'resume' field"));
    // A curve whose problem was edited since, and a file that is no curve
    // (the orbit branch it began from).
    let mut edited = read(d, "cut.json");
    edited["problem_hash"] = Value::from("0000000000000000");
    std::fs::write(d.join("edited.json"), edited.to_string()).unwrap();
    let error = refusal("edited.json");
    assert!(
        error.contains("edited.json: field 'problem_hash'") && error.contains("was edited"),
        "{error}"
    );
    let error = refusal("po.json");
    assert!(
        error.contains("po.json: field 'format'") && error.contains("fold2 curve file"),
        "{error}"
    );
}
