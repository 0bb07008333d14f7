//! `bifur sensitivity` against analytic Hopf points and folds of cycles,
//! and on a vehicle against the folds that `fold2` finds at neighbouring
//! parameter values (a declared parameter and a number of the vehicle).

use crate::common;
use common::{bifur, bundled, bundled_spec, read, succeed, wheelset_branches};
use serde_json::Value;
use std::path::Path;

/// The entry named `name` of a sensitivity file.
fn entry<'a>(file: &'a Value, name: &str) -> &'a Value {
    file["entries"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["name"] == name)
        .unwrap_or_else(|| panic!("no entry '{name}' in {}", file["entries"]))
}

fn number(value: &Value, key: &str) -> f64 {
    value[key]
        .as_f64()
        .unwrap_or_else(|| panic!("no number '{key}' in {value}"))
}

#[test]
fn a_hopf_point_and_a_fold_of_cycles_move_as_their_normal_forms_say() {
    // Truth: the Brusselator's equilibrium (A, B/A) has its Hopf point at
    // B = 1 + A², so dB/dA = 2A = 2 at A = 1; the Bautin normal form
    // r' = r(μ + βr² − r⁴) has its fold of cycles at μ = −β²/4, so
    // dμ/dβ = −β/2 = −0.5 at β = 1. Tolerance 1e-8: the Hopf system's
    // parameter column is a central difference (error ε^(2/3) ≈ 4e-11
    // relative), the refined fold is exact to the shooting's 1e-9 rtol
    // squared out by Newton (measured 1.2e-11).
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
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
            "eq.json",
        ],
    );
    let out = succeed(
        d,
        &[
            "sensitivity",
            &brusselator,
            "--from",
            "eq.json",
            "--point",
            "HB1",
            "-o",
            "hb.json",
        ],
    );
    assert!(out.contains("HB HB1 at B = 2.00000000"), "{out}");
    let hb = read(d, "hb.json");
    assert_eq!(hb["format"], "bifur.sensitivity/1");
    assert_eq!(hb["point_type"], "HB");
    let a = entry(&hb, "A");
    assert!((number(a, "derivative") - 2.0).abs() < 1e-8, "{a}");
    // (A/B) dB/dA = 2A²/(1 + A²) = 1.
    assert!((number(a, "elasticity") - 1.0).abs() < 1e-8, "{a}");
    assert!(
        d.join("hb.svg").exists(),
        "the chart is drawn beside the file"
    );

    let bautin = bundled("bautin");
    succeed(
        d,
        &[
            "eq", &bautin, "--par", "mu", "--range", "-0.5:0.5", "-o", "beq.json",
        ],
    );
    succeed(
        d,
        &[
            "continue", &bautin, "--par", "mu", "--range", "-0.5:0.5", "--from", "beq.json",
            "--point", "HB1", "-o", "bpo.json",
        ],
    );
    succeed(
        d,
        &[
            "sensitivity",
            &bautin,
            "--from",
            "bpo.json",
            "--point",
            "LPC1",
            "-o",
            "lpc.json",
            "--chart",
            "lpc.png",
        ],
    );
    let lpc = read(d, "lpc.json");
    assert_eq!(lpc["point_type"], "LPC");
    assert!(
        (number(&lpc, "value") + 0.25).abs() < 1e-9,
        "{}",
        lpc["value"]
    );
    assert!(
        number(&lpc, "defect") < 1e-9,
        "the refined fold: {}",
        lpc["defect"]
    );
    let beta = entry(&lpc, "beta");
    assert!((number(beta, "derivative") + 0.5).abs() < 1e-8, "{beta}");
    assert!(d.join("lpc.png").exists());
    // `bifur plot` draws a sensitivity file as the same bar chart, alone.
    succeed(d, &["plot", "lpc.json", "-o", "again.svg"]);
    assert!(d.join("again.svg").exists());
    let out = bifur(d, &["plot", "lpc.json", "bpo.json", "-o", "mixed.svg"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("plots alone"));
}

/// V of the fold curve `file`'s user points, in the order of their Q.
fn marked_speeds(d: &Path, file: &str) -> Vec<(f64, f64)> {
    let curve = read(d, file);
    let mut marks: Vec<(f64, f64)> = curve["special"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s["type"] == "UZ")
        .map(|s| (s["par"][1].as_f64().unwrap(), s["par"][0].as_f64().unwrap()))
        .collect();
    marks.sort_by(|a, b| a.0.total_cmp(&b.0));
    marks
}

/// dV/dq at q0 from fold2's user points at q0(1 ± 1 %) of the conical
/// wheelset's LPC1 (branches `po.json` of `problem` in `d`).
fn fold2_slope(d: &Path, problem: &str, par2: &str, q0: f64) -> f64 {
    let (low, high) = (0.99 * q0, 1.01 * q0);
    let range2 = format!("{}:{}", 0.98 * q0, 1.02 * q0);
    let marks = format!("{low},{high}");
    let out = format!("{par2}.json");
    succeed(
        d,
        &[
            "fold2", problem, "--from", "po.json", "--point", "LPC1", "--par", "V", "--par2", par2,
            "--range2", &range2, "--mark", &marks, "-o", &out,
        ],
    );
    let speeds = marked_speeds(d, &out);
    assert_eq!(speeds.len(), 2, "{speeds:?}");
    assert!((speeds[0].0 - low).abs() < 1e-9 && (speeds[1].0 - high).abs() < 1e-9);
    (speeds[1].1 - speeds[0].1) / (high - low)
}

#[test]
fn the_conical_wheelsets_nonlinear_critical_speed_moves_as_fold2_finds() {
    // Truth: fold2's folds of cycles at q0(1 ± 1 %), by central difference:
    // its truncation error is (δ²/6)·q0² V‴/V′, below 1e-5 for a smooth
    // V(q), and the folds are located to Newton's 1e-9, 1e-7 of the
    // difference. Tolerance 1e-4 relative (the issue's).
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let problem = bundled("wheelset-conical");
    wheelset_branches(d);
    succeed(
        d,
        &[
            "sensitivity",
            &problem,
            "--from",
            "po.json",
            "--point",
            "LPC1",
            "-o",
            "s.json",
        ],
    );
    let file = read(d, "s.json");
    let yaw = entry(&file, "yaw_damping");
    assert_eq!(yaw["kind"], "parameter");
    let slope = fold2_slope(d, &problem, "yaw_damping", 1.0);
    let derivative = number(yaw, "derivative");
    assert!(
        (derivative - slope).abs() < 1e-4 * slope.abs(),
        "yaw damping: {derivative} against fold2's {slope}"
    );

    // A parameter of large magnitude: the longitudinal primary stiffness,
    // 1e6 N/m (measured 1.4e-5 from fold2).
    let stiffness = entry(&file, "k_x");
    let slope = fold2_slope(d, &problem, "k_x", 1e6);
    let derivative = number(stiffness, "derivative");
    assert!(
        (derivative - slope).abs() < 1e-4 * slope.abs(),
        "k_x: {derivative} against fold2's {slope}"
    );

    // A number of the vehicle: the wheelset's mass. fold2 needs it as a
    // parameter, so a copy of the problem writes it as 1500·m_ws.
    let mass = entry(&file, "bodies.ws.mass");
    assert_eq!(mass["kind"], "number");
    assert_eq!(number(mass, "value"), 1500.0);
    let mut spec = bundled_spec("wheelset-conical");
    spec["model"]["bodies"][0]["mass"] = "1500 * m_ws".into();
    spec["parameters"]["m_ws"] = 1.0.into();
    let copy = d.join("scaled");
    std::fs::create_dir(&copy).unwrap();
    let scaled = copy.join("scaled.json");
    std::fs::write(&scaled, spec.to_string()).unwrap();
    let scaled = scaled.display().to_string();
    for args in [
        vec![
            "eq", &scaled, "--par", "V", "--range", "1:150", "-o", "eq.json",
        ],
        vec![
            "continue", &scaled, "--par", "V", "--range", "1:150", "--from", "eq.json", "--point",
            "HB1", "-o", "po.json",
        ],
    ] {
        succeed(&copy, &args);
    }
    let slope = fold2_slope(&copy, &scaled, "m_ws", 1.0) / 1500.0;
    let derivative = number(mass, "derivative");
    assert!(
        (derivative - slope).abs() < 1e-4 * slope.abs(),
        "wheelset mass: {derivative} against fold2's {slope} (m/s per kg)"
    );

    // Without the spin degree of freedom the conical contact sees the
    // conicity and the rolling radius only as λ/r0 (the longitudinal
    // creepage −λy/r0, eq. 3.14): scaling both together changes nothing,
    // so their elasticities are opposite. Measured sum 7e-9; bound 1e-6
    // (the shooting's rtol 1e-9 through the fold's null vector).
    let conicity = number(entry(&file, "lambda"), "elasticity");
    let radius = number(entry(&file, "contact.rolling_radius"), "elasticity");
    assert!(conicity < -0.1, "{conicity}");
    assert!((conicity + radius).abs() < 1e-6, "{conicity} + {radius}");

    // The ranking is by |elasticity|, largest first, ranks from 1.
    let entries = file["entries"].as_array().unwrap();
    let sizes: Vec<f64> = entries
        .iter()
        .map(|e| number(e, "elasticity").abs())
        .collect();
    assert!(sizes.windows(2).all(|w| w[0] >= w[1]), "{sizes:?}");
    assert_eq!(entries[0]["rank"], 1);

    // Attachment points are differentiated too. The primary element's
    // lateral arm b enters this wheelset (y and ψ only, the element to the
    // track) only through the yaw stiffness k_x b² and the yaw damping
    // c_x b² of its longitudinal spring and damper (c_x = 2e3 ·
    // yaw_damping), so by scaling the arm's elasticity is twice the sum of
    // theirs. Bound 1e-6 as for the conicity above.
    let arm = number(entry(&file, "suspension.primary.at.1"), "elasticity");
    let yaw_stiffness = number(entry(&file, "k_x"), "elasticity");
    let yaw_damping = number(entry(&file, "yaw_damping"), "elasticity");
    assert!(
        (arm - 2.0 * (yaw_stiffness + yaw_damping)).abs() < 1e-6,
        "arm {arm} against 2 ({yaw_stiffness} + {yaw_damping})"
    );
}

#[test]
fn the_kerf_half_cars_linear_critical_speed_moves_as_its_hopf_curve() {
    // Truth: fold2's Hopf curve of KERF's HB1 over yaw damping, at 1 ±
    // 0.1 %: central difference with truncation (δ²/6)·V‴/V′ — measured
    // 8e-5 relative at ±1 %, 8e-7 at ±0.1 % and 8e-9 at ±0.01 %, so the
    // difference converges on the adjoint's value as δ². Bound 1e-5 at
    // ±0.1 %. Also the equilibrium's table contact, monotone cubic: J is
    // continuous, so the Hopf curve is smooth at this scale.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let problem = bundled("kerf-half-car");
    succeed(
        d,
        &[
            "eq", &problem, "--par", "V", "--range", "5:200", "-o", "eq.json",
        ],
    );
    succeed(
        d,
        &[
            "sensitivity",
            &problem,
            "--from",
            "eq.json",
            "--point",
            "HB1",
            "-o",
            "s.json",
        ],
    );
    let file = read(d, "s.json");
    assert!(
        (number(&file, "value") - 97.2352).abs() < 1e-3,
        "{}",
        file["value"]
    );
    let derivative = number(entry(&file, "yaw_damping"), "derivative");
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
            "0.998:1.002",
            "--mark",
            "0.999,1.001",
            "-o",
            "hb.json",
        ],
    );
    let speeds = marked_speeds(d, "hb.json");
    assert_eq!(speeds.len(), 2, "{speeds:?}");
    let slope = (speeds[1].1 - speeds[0].1) / (speeds[1].0 - speeds[0].0);
    assert!(
        (derivative - slope).abs() < 1e-5 * slope.abs(),
        "{derivative} against the Hopf curve's {slope} m/s"
    );
    // Every non-zero vehicle number that may be an expression is there,
    // each mirrored element once: KERF has 63 (9 masses and inertias, 15
    // stiffnesses and dampings of the suspension entries, the contact's
    // normal stiffness, 38 non-zero coordinates of the attachment points)
    // beside its three other parameters.
    let entries = file["entries"].as_array().unwrap();
    let numbers = entries.iter().filter(|e| e["kind"] == "number").count();
    assert_eq!(numbers, 63, "{}", file["entries"]);
    assert_eq!(entries.len(), 66);
    // Scaling both lateral coordinates of the front primary spring by s
    // scales its longitudinal (yaw) and vertical (roll) contributions by
    // s², as k_x and k_z would: the two ends' elasticities sum to twice
    // those of k_x and k_z (its lateral stiffness acts at its x and z
    // arms only). Measured 1.5654 − 0.6116 against 2 (0.4779 − 0.0010);
    // bound 1e-6 (the Hopf system's central differences are good to
    // about 1e-8).
    let elasticity = |name: &str| number(entry(&file, name), "elasticity");
    let ends =
        elasticity("suspension.primary_front.at.1") + elasticity("suspension.primary_front.at2.1");
    let springs = 2.0
        * (elasticity("suspension.primary_front.stiffness.x")
            + elasticity("suspension.primary_front.stiffness.z"));
    assert!((ends - springs).abs() < 1e-6, "{ends} against {springs}");
}

#[test]
fn the_kerf_half_cars_nonlinear_critical_speed_moves_with_the_steering_as_fold2_finds() {
    // Truth: fold2's folds at c_steering = 300 kN/m ± 0.1 % from the
    // committed LPC1 (results/kerf-explore-branch2.json, 28.99218 m/s).
    // c_steering is large in its unit: the orbit moves by about 1e-9 m
    // per N/m, at the shooting's absolute tolerance, so an absolute
    // parameter sensitivity came out 1.7e-4 off; integrated for a relative
    // change it agrees to 6e-6. Bound 3e-5. (The steps are set only to
    // keep the test short: two points each way instead of twenty.)
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let problem = bundled("kerf-half-car");
    let branch = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("results/kerf-explore-branch2.json")
        .display()
        .to_string();
    succeed(
        d,
        &[
            "sensitivity",
            &problem,
            "--from",
            &branch,
            "--point",
            "LPC1",
            "-o",
            "s.json",
        ],
    );
    let file = read(d, "s.json");
    let derivative = number(entry(&file, "c_steering"), "derivative");
    succeed(
        d,
        &[
            "fold2",
            &problem,
            "--from",
            &branch,
            "--point",
            "LPC1",
            "--par",
            "V",
            "--par2",
            "c_steering",
            "--range2",
            "299400:300600",
            "--mark",
            "299700,300300",
            "--ds",
            "200",
            "--ds-max",
            "200",
            "--max-points",
            "3",
            "-o",
            "f.json",
        ],
    );
    let speeds = marked_speeds(d, "f.json");
    assert_eq!(speeds.len(), 2, "{speeds:?}");
    let slope = (speeds[1].1 - speeds[0].1) / (speeds[1].0 - speeds[0].0);
    assert!(
        (derivative - slope).abs() < 3e-5 * slope.abs(),
        "{derivative} against fold2's {slope} m/s per N/m"
    );
}

#[test]
fn sensitivity_refuses_points_it_cannot_differentiate() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let hopf = bundled("hopf");
    succeed(
        d,
        &[
            "eq", &hopf, "--par", "mu", "--range", "-1:1", "-o", "eq.json",
        ],
    );
    let out = bifur(
        d,
        &[
            "sensitivity",
            &hopf,
            "--from",
            "eq.json",
            "--point",
            "LP7",
            "-o",
            "s.json",
        ],
    );
    assert_eq!(out.status.code(), Some(2));
    let message = String::from_utf8_lossy(&out.stderr);
    assert!(message.contains("no special point 'LP7'"), "{message}");
    assert!(!d.join("s.json").exists());
}
