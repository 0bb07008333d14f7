//! Railway vehicles assembled from problem files: against the linearised
//! equations written out by hand (wheelset, Cooperrider bogie), Klingel's
//! kinematic wavelength, the mirror symmetry, the nonlinear critical speed,
//! the elastic contact's rigid limit, the moving track against thesis §7,
//! the spin perturbation, and malformed files.

use crate::common;
use common::{bundled, bundled_spec, wheelset_branches, write_problem};

use bifur::linalg::eigenvalues;
use bifur::models::{load_problem, problem_from_text};
use bifur::problem::Problem;
use faer::Mat;
use std::path::Path;
use std::process::Command;

pub(crate) fn load(name: &str) -> Problem {
    load_problem(Path::new(&bundled(name))).unwrap()
}

fn jacobian_at_rest(problem: &Problem, parameters: &[f64]) -> Mat<f64> {
    let system = problem.system.as_ref();
    let n = system.dimension();
    let mut jac = vec![0.0; n * n];
    system.jacobian(
        0.0,
        &vec![0.0; n],
        parameters,
        faer::MatMut::from_row_major_slice_mut(&mut jac, n, n),
    );
    Mat::from_fn(n, n, |i, j| jac[i * n + j])
}

/// The wheelset's linearised equations, written out by hand from the
/// problem's numbers (states y, ẏ, ψ, ψ̇):
/// m ÿ = −(2 f22/V) ẏ + 2 f22 ψ − 2 k_y y,
/// I_z ψ̈ = −(2 f11 a0²/V + 2 c_x b²) ψ̇ − (2 f11 a0 λ/r0) y − 2 k_x b² ψ,
/// with the longitudinal dampers c_x = 2e3 N s/m at b = 1 m.
fn hand_matrix(v: f64, k_x: f64, k_y: f64, lambda: f64) -> Mat<f64> {
    let c_x = 2.0e3;
    let (m, iz, r0, a0, b, f11, f22) = (1500.0, 800.0, 0.46, 0.75, 1.0, 9.31e6, 8.68e6);
    let rows = [
        [0.0, 1.0, 0.0, 0.0],
        [-2.0 * k_y / m, -2.0 * f22 / (m * v), 2.0 * f22 / m, 0.0],
        [0.0, 0.0, 0.0, 1.0],
        [
            -2.0 * f11 * a0 * lambda / (r0 * iz),
            0.0,
            -2.0 * k_x * b * b / iz,
            -(2.0 * f11 * a0 * a0 / v + 2.0 * c_x * b * b) / iz,
        ],
    ];
    Mat::from_fn(4, 4, |i, j| rows[i][j])
}

pub(crate) fn largest_real_part(a: &Mat<f64>) -> f64 {
    eigenvalues(a).unwrap()[0][0]
}

/// Check f(S x) = S f(x) for `samples` random states with components in
/// ±`amplitude`; `bound(expected_i, f)` is the allowed deviation of
/// component i given the unmirrored rates `f`.
fn assert_mirror_symmetric(
    problem: &Problem,
    label: &str,
    seed: u64,
    samples: usize,
    amplitude: f64,
    bound: impl Fn(f64, &[f64]) -> f64,
) {
    let system = problem.system.as_ref();
    let s = system.symmetry().expect("a symmetric vehicle");
    let n = system.dimension();
    let mut rng = bifur::util::SplitMix64::new(seed);
    for _ in 0..samples {
        let x: Vec<f64> = (0..n).map(|_| rng.uniform(-amplitude, amplitude)).collect();
        let (mut f, mut g) = (vec![0.0; n], vec![0.0; n]);
        system.rhs(0.0, &x, &problem.parameters, &mut f);
        system.rhs(0.0, &s.applied(&x), &problem.parameters, &mut g);
        let expected = s.applied(&f);
        for i in 0..n {
            assert!(
                (g[i] - expected[i]).abs() <= bound(expected[i], &f),
                "{label} state {i}: {} vs {}",
                g[i],
                expected[i]
            );
        }
    }
}

#[test]
fn wheelset_linearisation_and_linear_critical_speed_match_the_hand_calculation() {
    // Eigenvalues of the assembled Jacobian at rest against the hand matrix
    // at V = 30 m/s (1e-6 relative: the Jacobian is a central difference
    // with steps of 6e-9 in the states, whose error is far below that; the
    // creep saturation and the flange do not act at rest). Then the linear
    // critical speed: `bifur eq` HB1 against bisection on the hand matrix's
    // largest real part (1e-6 relative).
    let problem = load("wheelset-conical");
    let system = problem.system.as_ref();
    assert_eq!(
        system.state_names(),
        ["ws.y", "ws.y_dot", "ws.psi", "ws.psi_dot"]
    );
    let mut p = problem.parameters.clone();
    let v_index = system.parameter_index("V").unwrap();
    p[v_index] = 30.0;
    let assembled = eigenvalues(&jacobian_at_rest(&problem, &p)).unwrap();
    let hand = eigenvalues(&hand_matrix(30.0, 1.0e6, 5.0e5, 0.1)).unwrap();
    for (a, h) in assembled.iter().zip(&hand) {
        let scale = h[0].hypot(h[1]);
        assert!(
            (a[0] - h[0]).hypot(a[1] - h[1]) < 1e-6 * scale,
            "{a:?} vs {h:?}"
        );
    }
    let (mut low, mut high) = (10.0, 200.0);
    for _ in 0..100 {
        let mid = 0.5 * (low + high);
        if largest_real_part(&hand_matrix(mid, 1.0e6, 5.0e5, 0.1)) > 0.0 {
            high = mid;
        } else {
            low = mid;
        }
    }
    let critical = 0.5 * (low + high);
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_bifur"))
        .args([
            "eq",
            &bundled("wheelset-conical"),
            "--par",
            "V",
            "--range",
            "1:150",
            "--ds",
            "0.5",
            "--ds-max",
            "5",
            "-o",
            "eq.json",
        ])
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let branch: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("eq.json")).unwrap())
            .unwrap();
    let hopf = branch["special"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["label"] == "HB1")
        .expect("a Hopf point")["par"]
        .as_f64()
        .unwrap();
    assert!(
        (hopf - critical).abs() < 1e-6 * critical,
        "bifur eq {hopf}, by hand {critical}"
    );
}

#[test]
fn free_conical_wheelset_runs_at_klingels_wavelength() {
    // Without suspension a conical wheelset at low speed oscillates with
    // Klingel's kinematic wavelength L = 2π √(r0 a0 / λ) (thesis eq. 8.2),
    // i.e. at the angular frequency ω = 2π V / L. At V = 1 m/s the inertial
    // correction is of order (V/V_c)², far below the 1 % bound.
    let text = std::fs::read_to_string(bundled("wheelset-conical")).unwrap();
    let mut file: serde_json::Value = serde_json::from_str(&text).unwrap();
    file["model"]["suspension"] = serde_json::json!([]);
    let problem = problem_from_text(&file.to_string(), Path::new("free.json")).unwrap();
    let mut p = problem.parameters.clone();
    p[problem.system.parameter_index("V").unwrap()] = 1.0;
    let spectrum = eigenvalues(&jacobian_at_rest(&problem, &p)).unwrap();
    let kinematic = spectrum
        .iter()
        .filter(|z| z[1] > 0.0)
        .min_by(|a, b| a[0].abs().total_cmp(&b[0].abs()))
        .expect("an oscillating mode");
    let wavelength = 2.0 * std::f64::consts::PI * (0.46f64 * 0.75 / 0.1).sqrt();
    let expected = 2.0 * std::f64::consts::PI * 1.0 / wavelength;
    assert!(
        (kinematic[1] / expected - 1.0).abs() < 0.01,
        "ω = {} vs kinematic {expected}",
        kinematic[1]
    );
}

#[test]
fn the_mirror_symmetry_holds_to_rounding() {
    // f(S x) = S f(x) for random states of every bundled vehicle on
    // conical wheels, with the flange and the saturation active
    // (displacements up to 2 cm reach the flange at 9.1 mm); the bogie's
    // mirror also swaps its two yaw dampers' node states.
    for name in ["wheelset-conical", "bogie-conical", "cooperrider"] {
        assert_mirror_symmetric(&load(name), name, 7, 100, 0.02, |e, _| {
            1e-12 * (1.0 + e.abs())
        });
    }
}

#[test]
fn the_nonlinear_critical_speed_lies_below_the_linear_one() {
    // Orbits from HB1 with the defaults of the problem: the Hopf point is
    // subcritical (the branch leaves it unstable towards lower speed), turns
    // at a fold LPC1 below HB1 — the nonlinear critical speed — where the
    // amplitude has reached the flange clearance (9.1 mm, within 10 %), and
    // continues stable with flange contact up to 150 m/s.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    wheelset_branches(d);
    let read = |name: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(d.join(name)).unwrap()).unwrap()
    };
    let hopf = read("eq.json")["special"][0]["par"].as_f64().unwrap();
    let branch = read("po.json");
    let points = branch["points"].as_array().unwrap();
    assert_eq!(points[0]["stable"], false, "subcritical");
    let folds: Vec<&serde_json::Value> = branch["special"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s["type"] == "LPC")
        .collect();
    assert_eq!(folds.len(), 1);
    let fold = folds[0]["par"].as_f64().unwrap();
    assert!(fold < hopf, "LPC {fold} below HB {hopf}");
    let amplitude = folds[0]["max"]["ws.y"].as_f64().unwrap();
    assert!((amplitude / 0.0091 - 1.0).abs() < 0.1, "{amplitude}");
    let last = points.last().unwrap();
    assert_eq!(last["stable"], true);
    assert!((last["par"].as_f64().unwrap() - 150.0).abs() < 1e-6);
}

#[test]
fn malformed_vehicles_are_refused_naming_the_field() {
    let text = std::fs::read_to_string(bundled("wheelset-conical")).unwrap();
    let base: serde_json::Value = serde_json::from_str(&text).unwrap();
    type Edit = Box<dyn Fn(&mut serde_json::Value)>;
    let cases: Vec<(Edit, &str, &str)> = vec![
        (
            Box::new(|f| f["model"]["suspension"][0]["between"][0] = "frame9".into()),
            "model.suspension[0].between[0]",
            "unknown body 'frame9'",
        ),
        (
            Box::new(|f| f["model"]["bodies"][0]["mass"] = (-3.0).into()),
            "model.bodies[0].mass",
            "must be positive",
        ),
        (
            Box::new(|f| f["parameters"]["V"] = 0.0.into()),
            "model.speed",
            "must be positive",
        ),
        (
            Box::new(|f| f["model"]["bodies"][0]["dofs"] = serde_json::json!(["y", "psi", "z"])),
            "model.bodies[0].dofs",
            "conical contact holds z and phi",
        ),
        (
            Box::new(|f| f["model"]["bodies"][0]["dofs"] = serde_json::json!(["y", "yaw"])),
            "model.bodies[0].dofs",
            "'yaw' is not a degree of freedom",
        ),
        (
            Box::new(|f| f["model"]["bodies"][0]["inertia"] = serde_json::json!({"x": 1.0})),
            "model.bodies[0].inertia.z",
            "needed for the psi degree of freedom",
        ),
        (
            Box::new(|f| f["model"]["suspension"][0]["stiffness"]["x"] = "k_q".into()),
            "model.suspension[0].stiffness.x",
            "unknown name 'k_q'",
        ),
        (
            Box::new(|f| {
                f["model"]["track"] =
                    serde_json::json!({"kind": "moving", "mass": 500, "stiffness": {"z": 1e8}})
            }),
            "model.track.stiffness.y",
            "needs a stiffness to the ground",
        ),
        (
            Box::new(|f| {
                f["model"]["track"] = serde_json::json!({"kind": "moving", "mass": 500,
                    "stiffness": {"y": 2.5e7, "z": 1e8}})
            }),
            "model.track.stiffness.z",
            "moves laterally only",
        ),
        (
            Box::new(|f| {
                f["model"]["track"] =
                    serde_json::json!({"kind": "moving", "mass": -1, "stiffness": {"y": 2.5e7}})
            }),
            "model.track.mass",
            "must be positive",
        ),
    ];
    let table = |f: &mut serde_json::Value| {
        f["model"]["contact"] = serde_json::json!({"kind": "table", "wheel": "no-such-wheel.prw",
            "rail": "no-such-rail.prr", "wheel_load": 5.0e4, "friction": 0.3});
    };
    // Elastic normal contact: checked before the profiles are read.
    let elastic = move |normal: serde_json::Value, dofs: serde_json::Value| {
        move |f: &mut serde_json::Value| {
            table(f);
            f["model"]["contact"]["normal"] = normal.clone();
            f["model"]["bodies"][0]["dofs"] = dofs.clone();
        }
    };
    let lateral = serde_json::json!(["y", "psi"]);
    let vertical = serde_json::json!(["y", "z", "phi", "psi"]);
    let cases: Vec<(Edit, &str, &str)> = cases
        .into_iter()
        .chain([
            (
                Box::new(table) as Edit,
                "model.contact.wheel",
                "no-such-wheel.prw",
            ),
            (
                Box::new(move |f: &mut serde_json::Value| {
                    table(f);
                    f["model"]["contact"]["law"] = "polach".into();
                }),
                "model.contact.law",
                "not differentiable at zero creepage",
            ),
            (
                Box::new(move |f: &mut serde_json::Value| {
                    table(f);
                    f["model"]["contact"]["law"] = "fastsm".into();
                }),
                "model.contact.law",
                "'fastsm' is not she, linear or fastsim",
            ),
            (
                Box::new(move |f: &mut serde_json::Value| {
                    table(f);
                    f["model"]["contact"]["law"] = "fastsim".into();
                    f["model"]["contact"]["fastsim_grid"] = 1.into();
                }),
                "model.contact.fastsim_grid",
                "1 strips and elements: use 2 to 100",
            ),
            (
                Box::new(move |f: &mut serde_json::Value| {
                    // Real profiles: the factors are checked with the
                    // other quantities, after the table is built.
                    table(f);
                    let (wheel, rail) = common::benchmark_profiles();
                    f["model"]["contact"]["wheel"] = wheel.into();
                    f["model"]["contact"]["rail"] = rail.into();
                    f["model"]["contact"]["inclination"] = 0.0.into();
                    f["model"]["contact"]["creep_factors"] = serde_json::json!({"spin": -0.5});
                }),
                "model.contact.creep_factors.spin",
                "must be positive",
            ),
            (
                Box::new(move |f: &mut serde_json::Value| {
                    table(f);
                    f["model"]["contact"]["creep_factors"] = serde_json::json!({"c11": 0.5});
                }),
                "model.contact",
                "unknown field `c11`",
            ),
            (
                Box::new(elastic(serde_json::json!({"law": "constant"}), lateral)),
                "model.bodies[0].dofs",
                "needs z and phi",
            ),
            (
                Box::new(elastic(
                    serde_json::json!({"law": "soft"}),
                    vertical.clone(),
                )),
                "model.contact.normal.law",
                "'soft' is not constant or hertz",
            ),
            (
                Box::new(elastic(
                    serde_json::json!({"law": "hertz", "stiffness": 1e9}),
                    vertical,
                )),
                "model.contact.normal.stiffness",
                "only with",
            ),
        ])
        .collect();
    for (edit, field, message) in cases {
        let mut file = base.clone();
        edit(&mut file);
        let error = problem_from_text(&file.to_string(), Path::new("bad.json")).unwrap_err();
        let text = error.to_string();
        assert!(text.contains(field) && text.contains(message), "{text}");
    }
}

#[test]
fn a_damper_with_series_stiffness_matches_its_hand_equations() {
    // Thesis §2.4.2.1: a damper c in series with a spring k_s. A wheelset
    // without creep (f11 = f22 = 0) held laterally by a spring k and such
    // a damper on the centre plane: states (y, ẏ, w) with
    // m ÿ = −k y − k_s (y − w), c ẇ = k_s (y − w).
    // The assembled Jacobian must have the hand matrix's eigenvalues (1e-6),
    // and with a very stiff series spring the element must act as the plain
    // damper (eigenvalues of m ÿ + c ẏ + k y = 0 within 1e-3 relative for
    // k_s = 1e6 k: the node lags by c/k_s).
    let (m, k, c) = (1500.0, 1.0e6, 2.0e4);
    let build = |k_s: f64| {
        let text = format!(
            r#"{{"format": "bifur.problem/1", "name": "series",
            "model": {{"kind": "railway", "speed": 10.0,
              "bodies": [{{"name": "ws", "kind": "wheelset", "mass": {m}, "inertia": {{"z": 800}}, "dofs": ["y"]}}],
              "suspension": [{{"name": "spring", "between": ["ws", "track"], "stiffness": {{"y": {k}}}}},
                             {{"name": "damper", "between": ["ws", "track"], "damping": {{"y": {c}}},
                               "series_stiffness": {{"y": {k_s}}}}}],
              "contact": {{"kind": "conical", "conicity": 0.1, "rolling_radius": 0.46,
                           "half_gauge": 0.75, "f11": 0.0, "f22": 0.0}}}}}}"#
        );
        problem_from_text(&text, Path::new("series.json")).unwrap()
    };
    let k_s = 4.0e6;
    let problem = build(k_s);
    assert_eq!(
        problem.system.state_names(),
        ["ws.y", "ws.y_dot", "damper.w_y"]
    );
    let assembled = eigenvalues(&jacobian_at_rest(&problem, &problem.parameters)).unwrap();
    let rows = [
        [0.0, 1.0, 0.0],
        [-(k + k_s) / m, 0.0, k_s / m],
        [k_s / c, 0.0, -k_s / c],
    ];
    let hand = eigenvalues(&Mat::from_fn(3, 3, |i, j| rows[i][j])).unwrap();
    for (a, h) in assembled.iter().zip(&hand) {
        let scale = h[0].hypot(h[1]);
        assert!(
            (a[0] - h[0]).hypot(a[1] - h[1]) < 1e-6 * scale,
            "{a:?} vs {h:?}"
        );
    }
    let stiff = build(1e6 * k);
    let spectrum = eigenvalues(&jacobian_at_rest(&stiff, &stiff.parameters)).unwrap();
    let oscillation = spectrum.iter().find(|z| z[1] > 0.0).unwrap();
    let (re, im) = (-c / (2.0 * m), (k / m - (c / (2.0 * m)).powi(2)).sqrt());
    assert!(
        (oscillation[0] / re - 1.0).abs() < 1e-3 && (oscillation[1] / im - 1.0).abs() < 1e-3,
        "{oscillation:?} vs ({re}, {im})"
    );
}

#[test]
fn mirrored_series_dampers_swap_under_the_symmetry() {
    // Yaw dampers with series stiffness on both sides of the wheelset: the
    // mirror swaps their node states (longitudinal: same sign) and the
    // equations stay symmetric, f(S x) = S f(x) to rounding.
    let text = std::fs::read_to_string(bundled("wheelset-conical")).unwrap();
    let mut file: serde_json::Value = serde_json::from_str(&text).unwrap();
    file["model"]["suspension"][0]["damping"]["x"] = 2.0e4.into();
    file["model"]["suspension"][0]["series_stiffness"] = serde_json::json!({"x": 3.0e6});
    let problem = problem_from_text(&file.to_string(), Path::new("yaw.json")).unwrap();
    let system = problem.system.as_ref();
    let names = system.state_names();
    assert_eq!(&names[4..], ["primary_r.w_x", "primary_l.w_x"]);
    let s = system.symmetry().expect("symmetric");
    assert_eq!((s.target[4], s.target[5]), (5, 4));
    assert_mirror_symmetric(&problem, "yaw dampers", 11, 50, 0.02, |e, _| {
        1e-12 * (1.0 + e.abs())
    });
}

#[test]
fn wheelset_on_real_profiles_is_symmetric_and_balanced() {
    // The S1002/UIC60 wheelset (geometry table from the profiles): at rest
    // in the centre every rate vanishes (no lateral force, no yaw moment:
    // the normal forces' lateral components cancel and the creepages are
    // zero); the mirror symmetry holds on random states within the table to
    // 1e-9 relative (the left wheel uses the right wheel's geometry at −y,
    // so this holds to rounding; the bound leaves room for the order of
    // summation); and a state outside the table gives non-finite rates, which
    // stop an integration with the state named.
    let problem = load("wheelset");
    let system = problem.system.as_ref();
    let n = system.dimension();
    let mut f = vec![0.0; n];
    system.rhs(0.0, &vec![0.0; n], &problem.parameters, &mut f);
    assert!(f.iter().all(|v| v.abs() < 1e-6), "{f:?}");
    assert_mirror_symmetric(&problem, "wheelset", 3, 50, 0.008, |e, f| {
        1e-9 * (1.0 + e.abs()).max(f.iter().fold(0.0f64, |m, v| m.max(v.abs())))
    });
    let mut outside = vec![0.0; n];
    outside[0] = 0.02;
    system.rhs(0.0, &outside, &problem.parameters, &mut f);
    assert!(f.iter().all(|v| v.is_nan()));
}

/// `problems/wheelset.json` with elastic normal contact: the wheelset gets z
/// and φ, vertical primary springs and dampers (1e6 N/m, 2e4 N s/m per
/// side, so the bounce and roll modes on the contact spring are damped), and
/// `"normal"` as given; written to `dir` with absolute profile paths.
fn elastic_wheelset(dir: &Path, normal: serde_json::Value) -> Problem {
    let mut spec = bundled_spec("wheelset");
    spec["model"]["bodies"][0]["dofs"] = serde_json::json!(["y", "z", "phi", "psi"]);
    spec["model"]["suspension"][0]["stiffness"]["z"] = serde_json::json!(1.0e6);
    spec["model"]["suspension"][0]["damping"]["z"] = serde_json::json!(2.0e4);
    spec["model"]["contact"]["normal"] = normal;
    write_problem(dir, "elastic.json", &spec)
}

/// The lowest V in [10, 150] m/s at which the Jacobian at rest has an
/// eigenvalue with positive real part (bisection to 1e-9 m/s).
fn critical_speed_at_rest(problem: &Problem) -> f64 {
    critical_speed_between(problem, 10.0, 150.0)
}

/// As [`critical_speed_at_rest`] on [low, high] m/s.
fn critical_speed_between(problem: &Problem, low: f64, high: f64) -> f64 {
    let v_index = problem.system.parameter_index("V").unwrap();
    let unstable = |v: f64| {
        let mut p = problem.parameters.clone();
        p[v_index] = v;
        largest_real_part(&jacobian_at_rest(problem, &p)) > 0.0
    };
    let (mut low, mut high) = (low, high);
    assert!(!unstable(low) && unstable(high));
    while high - low > 1e-9 {
        let mid = 0.5 * (low + high);
        if unstable(mid) {
            high = mid;
        } else {
            low = mid;
        }
    }
    0.5 * (low + high)
}

#[test]
fn elastic_contact_tends_to_the_quasi_static_one_as_the_hertzian_spring_stiffens() {
    // Truth: the quasi-static normal forces are the rigid limit of the
    // elastic contact (eq. 3.13 about the rigid contact position), so the
    // linear critical speed with a constant Hertzian spring c must approach
    // the quasi-static one as c grows. Measured: 70.7371 m/s quasi-static;
    // 70.7209 (c = 1e9 N/m), 70.7374 (1e10). Bounds: 1e-4 relative at 1e10
    // (what remains is the wheelset's roll inertia and vertical springs,
    // which the quasi-static model leaves out: 2e-5 relative at 1e11), and the
    // error must shrink from 1e9 to 1e10. The Hertz law (eq. 3.10, q(1) from
    // the profiles' curvatures) is softer than 1e9 N/m here but must stay
    // within 1 % of the rigid value.
    let dir = tempfile::tempdir().unwrap();
    let rigid = critical_speed_at_rest(&load("wheelset"));
    let at =
        |normal: serde_json::Value| critical_speed_at_rest(&elastic_wheelset(dir.path(), normal));
    let soft = at(serde_json::json!({"law": "constant", "stiffness": 1e9}));
    let stiff = at(serde_json::json!({"law": "constant", "stiffness": 1e10}));
    let hertz = at(serde_json::json!({"law": "hertz"}));
    assert!((stiff - rigid).abs() < 1e-4 * rigid, "{stiff} vs {rigid}");
    assert!(
        (stiff - rigid).abs() < (soft - rigid).abs(),
        "{soft}, {stiff}, {rigid}"
    );
    assert!((hertz - rigid).abs() < 1e-2 * rigid, "{hertz} vs {rigid}");
}

/// The elastic wheelset (1500 kg, axle load 1e5 N) at the state 0 without
/// friction (μ → 0): m z'' below 1e-9 of the axle load, lateral, roll and
/// yaw rates below 1e-9.
fn assert_at_rest_without_friction(problem: &Problem, label: &str) {
    let system = problem.system.as_ref();
    let n = system.dimension();
    let mut p = problem.parameters.clone();
    p[system.parameter_index("mu").unwrap()] = 1e-300;
    let mut f = vec![0.0; n];
    system.rhs(0.0, &vec![0.0; n], &p, &mut f);
    let z_acceleration = f[system.state_index("ws.z_dot").unwrap()];
    assert!(
        (z_acceleration * 1500.0).abs() < 1e-9 * 1.0e5,
        "{label}: m z'' = {} N",
        z_acceleration * 1500.0
    );
    for name in ["ws.y_dot", "ws.phi_dot", "ws.psi_dot"] {
        let rate = f[system.state_index(name).unwrap()];
        assert!(rate.abs() < 1e-9, "{label}: {name} rate {rate}");
    }
}

#[test]
fn elastic_contact_carries_the_axle_load_at_the_static_position() {
    // At rest in the centre the penetration of eq. 3.13 is the static one,
    // whose normal forces' vertical components carry the axle load exactly:
    // the wheelset's vertical rate vanishes up to the spin creep forces'
    // vertical components (opposite lateral spin forces on the two wheels
    // tilted by ±δ0), which are small (measured 3e-8 m below at the
    // equilibrium of kerf-half-car). Checked here without creep (μ → 0
    // saturates the creep forces to nothing, so the check is on the normal
    // forces alone):
    // z̈ · m must be below 1e-9 of the axle load for both normal laws;
    // lateral, roll and yaw rates vanish to rounding by symmetry.
    let dir = tempfile::tempdir().unwrap();
    for normal in [
        serde_json::json!({"law": "constant", "stiffness": 1e9}),
        serde_json::json!({"law": "hertz"}),
    ] {
        let problem = elastic_wheelset(dir.path(), normal.clone());
        assert_at_rest_without_friction(&problem, &normal.to_string());
    }
}

#[test]
fn kerf_half_car_has_table_5_1_and_its_mirror_symmetry() {
    // Table 5.1: 25 first-order equations, ϑ among them; f(S x) = S f(x) on
    // random states within the table (1e-9 relative, as for the wheelset on
    // real profiles); the spin perturbation is not driven at rest (ϑ' = 0:
    // no longitudinal creep with the wheelset centred, §5.2.1).
    let problem = load("kerf-half-car");
    let system = problem.system.as_ref();
    assert_eq!(system.dimension(), 25);
    // Units of every state, for `bifur info` and result files.
    for (name, unit) in [
        ("ws.z", "m"),
        ("ws.phi_dot", "rad/s"),
        ("ws.theta", "rad/s"),
        ("car.y_dot", "m/s"),
        ("yaw_damper_l.w_x", "m"),
    ] {
        assert_eq!(problem.unit(name), Some(unit), "{name}");
    }
    let theta = system.state_index("ws.theta").unwrap();
    let mut f = vec![0.0; 25];
    system.rhs(0.0, &[0.0; 25], &problem.parameters, &mut f);
    assert!(f[theta].abs() < 1e-9, "theta rate {}", f[theta]);
    assert_mirror_symmetric(&problem, "kerf-half-car", 5, 30, 0.004, |e, f| {
        1e-9 * (1.0 + e.abs()).max(f.iter().fold(0.0f64, |m, v| m.max(v.abs())))
    });
}

/// The Cooperrider bogie's linearised equations, written out by hand from
/// the numbers of problems/cooperrider.json (states y1, ẏ1, ψ1, ψ̇1, y2, …,
/// y_f, ẏ_f, φ_f, φ̇_f, ψ_f, ψ̇_f; wheelset i at x_i = ±b from the frame
/// centre; z down, so the secondary lateral springs sit s2 above it):
/// Δ_i = y_i − y_f − x_i ψ_f + h1 φ_f (primary lateral spring stretch),
/// m_w ÿ_i = −2 f22 (ẏ_i/V − ψ_i) − 2 k1 Δ_i,
/// I_w ψ̈_i = −2 a0 f11 (λ y_i/r0 + a0 ψ̇_i/V) − 2 k2 s1² (ψ_i − ψ_f),
/// m_f ÿ_f = Σ 2 k1 Δ_i − 2 k4 (y_f + s2 φ_f) − 2 D2 (ẏ_f + s2 φ̇_f),
/// I_fx φ̈_f = −h1 Σ 2 k1 Δ_i − 4 k3 s1² φ_f + s2 (−2 k4 (y_f + s2 φ_f)
///             − 2 D2 (ẏ_f + s2 φ̇_f)) − 2 s3² (k5 φ_f + D1 φ̇_f),
/// I_fz ψ̈_f = Σ (2 k1 x_i Δ_i + 2 k2 s1² (ψ_i − ψ_f)) − 2 d² (k6 ψ_f + D6 ψ̇_f).
fn cooperrider_hand_matrix(v: f64, lambda: f64) -> Mat<f64> {
    let (m_w, i_w, m_f, i_fx, i_fz) = (1022.0, 678.0, 2918.9, 6780.0, 6780.0);
    let (r0, a0, b, h1, s1, s2, s3, d) = (0.425, 0.75, 1.074, 0.0762, 0.62, 0.6584, 0.68, 1.5);
    let (k1, k2, k3, k4, k5, k6) = (1.823e6, 3.646e6, 3.646e6, 1.823e5, 3.333e5, 9.0335e5);
    let (d1, d2, d6) = (2.0e4, 2.92e4, 1.66669e5);
    let (f11, f22) = (1.35022e7, 1.16642e7);
    let mut a = Mat::<f64>::zeros(14, 14);
    let (yf, yf_dot, phi, phi_dot, psif, psif_dot) = (8, 9, 10, 11, 12, 13);
    for k in 0..7 {
        a[(2 * k, 2 * k + 1)] = 1.0;
    }
    for (i, x_i) in [(0usize, b), (4usize, -b)] {
        let (y, y_dot, psi, psi_dot) = (i, i + 1, i + 2, i + 3);
        // Δ_i as coefficients on (y_i, y_f, ψ_f, φ_f).
        let stretch = [(y, 1.0), (yf, -1.0), (psif, -x_i), (phi, h1)];
        a[(y_dot, y_dot)] += -2.0 * f22 / (v * m_w);
        a[(y_dot, psi)] += 2.0 * f22 / m_w;
        a[(psi_dot, y)] += -2.0 * a0 * f11 * lambda / (r0 * i_w);
        a[(psi_dot, psi_dot)] += -2.0 * a0 * a0 * f11 / (v * i_w);
        a[(psi_dot, psi)] += -2.0 * k2 * s1 * s1 / i_w;
        a[(psi_dot, psif)] += 2.0 * k2 * s1 * s1 / i_w;
        a[(psif_dot, psi)] += 2.0 * k2 * s1 * s1 / i_fz;
        a[(psif_dot, psif)] += -2.0 * k2 * s1 * s1 / i_fz;
        for (j, c) in stretch {
            a[(y_dot, j)] += -2.0 * k1 * c / m_w;
            a[(yf_dot, j)] += 2.0 * k1 * c / m_f;
            a[(phi_dot, j)] += -h1 * 2.0 * k1 * c / i_fx;
            a[(psif_dot, j)] += x_i * 2.0 * k1 * c / i_fz;
        }
    }
    a[(yf_dot, yf)] += -2.0 * k4 / m_f;
    a[(yf_dot, phi)] += -2.0 * k4 * s2 / m_f;
    a[(yf_dot, yf_dot)] += -2.0 * d2 / m_f;
    a[(yf_dot, phi_dot)] += -2.0 * d2 * s2 / m_f;
    a[(phi_dot, phi)] += (-4.0 * k3 * s1 * s1 - 2.0 * k4 * s2 * s2 - 2.0 * k5 * s3 * s3) / i_fx;
    a[(phi_dot, yf)] += -2.0 * k4 * s2 / i_fx;
    a[(phi_dot, yf_dot)] += -2.0 * d2 * s2 / i_fx;
    a[(phi_dot, phi_dot)] += (-2.0 * d2 * s2 * s2 - 2.0 * d1 * s3 * s3) / i_fx;
    a[(psif_dot, psif)] += -2.0 * d * d * k6 / i_fz;
    a[(psif_dot, psif_dot)] += -2.0 * d * d * d6 / i_fz;
    a
}

#[test]
fn cooperrider_linearisation_and_linear_critical_speed_match_the_hand_calculation() {
    // The assembled model's Jacobian at rest against the hand matrix at
    // V = 60 m/s (eigenvalues to 1e-7 relative; the flange does not act at
    // rest and the saturation only through its kink), then the linear critical
    // speed: `bifur eq` HB1 against bisection on the hand matrix (1e-6
    // relative). Measured: 129.504 m/s. Published, for comparison only: the
    // Kaas-Petersen (1986) parameter set of the same model loses stability at
    // about 68.7 m/s (B. Hassard's worksheet, bifurcation.de, exd10); that set
    // has other creep coefficients and conicity than DYTSI's geometry table
    // used here (λ = 0.0297, and creep coefficients with the corrected shear
    // modulus), so the numbers are not expected to agree.
    let problem = load("cooperrider");
    let system = problem.system.as_ref();
    assert_eq!(system.dimension(), 14);
    assert_eq!(
        &system.state_names()[8..],
        [
            "frame.y",
            "frame.y_dot",
            "frame.phi",
            "frame.phi_dot",
            "frame.psi",
            "frame.psi_dot"
        ]
    );
    let lambda = 0.0297;
    let mut p = problem.parameters.clone();
    p[system.parameter_index("V").unwrap()] = 60.0;
    // The saturation (eq. 3.20, T(1 − |T|/3μN)) has a kink at rest, so a
    // central difference with step h is off by |T(h)|/3μN, linear in h (2e-6
    // relative at the library's 6e-9 step). Richardson's extrapolation from
    // h = 1e-7 and h/2 removes that term exactly; what remains is O(h²) and
    // the rounding of 1 − r/r0 in the creepage (ε r0/(λ h) ≈ 3e-8).
    let n = 14;
    let difference = |i: usize, j: usize, h: f64| {
        let mut x = vec![0.0; n];
        let (mut plus, mut minus) = (vec![0.0; n], vec![0.0; n]);
        x[j] = h;
        system.rhs(0.0, &x, &p, &mut plus);
        x[j] = -h;
        system.rhs(0.0, &x, &p, &mut minus);
        (plus[i] - minus[i]) / (2.0 * h)
    };
    let jacobian = Mat::from_fn(n, n, |i, j| {
        2.0 * difference(i, j, 0.5e-7) - difference(i, j, 1e-7)
    });
    let assembled = eigenvalues(&jacobian).unwrap();
    let hand = eigenvalues(&cooperrider_hand_matrix(60.0, lambda)).unwrap();
    for (a, h) in assembled.iter().zip(&hand) {
        let scale = h[0].hypot(h[1]).max(1.0);
        assert!(
            (a[0] - h[0]).hypot(a[1] - h[1]) < 1e-7 * scale,
            "{a:?} vs {h:?}"
        );
    }
    let (mut low, mut high) = (10.0, 300.0);
    for _ in 0..100 {
        let mid = 0.5 * (low + high);
        if largest_real_part(&cooperrider_hand_matrix(mid, lambda)) > 0.0 {
            high = mid;
        } else {
            low = mid;
        }
    }
    let critical = 0.5 * (low + high);
    let dir = tempfile::tempdir().unwrap();
    let branch = dir.path().join("eq.json");
    let out = Command::new(env!("CARGO_BIN_EXE_bifur"))
        .args([
            "eq",
            &bundled("cooperrider"),
            "--par",
            "V",
            "--range",
            "5:300",
        ])
        .args(["--ds", "0.5", "--ds-max", "5", "-o"])
        .arg(&branch)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&branch).unwrap()).unwrap();
    let hopf = file["special"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["label"] == "HB1")
        .expect("HB1")["par"]
        .as_f64()
        .unwrap();
    assert!(
        (hopf - critical).abs() < 1e-6 * critical,
        "bifur eq {hopf}, by hand {critical}"
    );
}

/// A bundled problem with its `"model"."track"` replaced, written to `dir`
/// (profile paths made absolute).
fn on_track(dir: &Path, name: &str, track: serde_json::Value) -> Problem {
    let mut spec = bundled_spec(name);
    spec["model"]["track"] = track;
    write_problem(dir, &format!("{name}-track.json"), &spec)
}

#[test]
fn a_stiff_moving_track_is_the_rigid_one() {
    // Truth: eq. 7.1 with the track springs stiffened to 1e12 N/m leaves the
    // wheelset on rigid rails: the linear critical speed of the conical
    // wheelset must equal the rigid track's to 1e-5 relative (measured
    // 2e-7; the track mode's own frequency is far above the hunting one).
    // The lateral track mass then moves with the contact force only, and the
    // mirror symmetry flips it with the wheelset (1e-12).
    let dir = tempfile::tempdir().unwrap();
    let rigid = critical_speed_between(&load("wheelset-conical"), 10.0, 150.0);
    let stiff = on_track(
        dir.path(),
        "wheelset-conical",
        serde_json::json!({"kind": "moving", "mass": 500, "stiffness": {"y": 1e12}, "damping": {"y": 1e4}}),
    );
    assert_eq!(stiff.system.dimension(), 6);
    let moving = critical_speed_between(&stiff, 10.0, 150.0);
    assert!((moving - rigid).abs() < 1e-5 * rigid, "{moving} vs {rigid}");
    assert_mirror_symmetric(&stiff, "stiff track", 13, 50, 0.02, |e, _| {
        1e-12 * (1.0 + e.abs())
    });
}

#[test]
fn track_elasticity_acts_on_the_kerf_half_car_as_thesis_section_7_finds() {
    // Slivsgaard (1995) §7.1.1–7.1.2 (figs 7.3–7.5): the vertical track
    // stiffness has no influence; at 20–40 MN/m lateral the critical speed
    // moves from 62.8 to 62.6 m/s, "a small but unimportant difference". On
    // our KERF half car (docs/thesis.md, issue 19 item 1):
    // - a vertical-only elastic track (100 MN/m) moves the linear critical
    //   speed by less than 1e-4 relative (measured 2e-5);
    // - the hunting mode of the wheelset (rigid track: its Hopf point at
    //   151.43 m/s, found above 144 m/s) moves by less than 1 % on the
    //   bundled 25 MN/m track (measured 151.37): the thesis's finding;
    // - but the rigid track's HB1 (97.24 m/s) is the onset of a weak
    //   instability of the frame mode (growth at most 0.46 1/s, a damping
    //   ratio of −1.1 %, unstable from 97.24 to 143.06 m/s), and a lateral
    //   track flexibility closes it: at 100 MN/m it starts at 98–110 m/s
    //   (measured 100.32), at 25 MN/m it is gone and the wheelset mode is
    //   the first (so HB1 rises 56 %). The rail's lateral velocity enters
    //   the lateral creepage (f22 ω/(k_y V) ≈ 0.14 at the frame mode), more
    //   than the mode's damping margin; the thesis's vehicle had no such
    //   marginal mode;
    // - at 10 GN/m the rigid track's HB1 comes back to 0.1 % (97.255).
    // Also the mirror symmetry of the 29-state model (1e-9 relative).
    let dir = tempfile::tempdir().unwrap();
    let rigid_problem = load("kerf-half-car");
    let rigid = critical_speed_between(&rigid_problem, 10.0, 200.0);
    let rigid_wheelset_mode = critical_speed_between(&rigid_problem, 144.0, 200.0);
    let lateral = |stiffness: f64| {
        let damping = 0.4 * (stiffness * 500.0f64).sqrt();
        on_track(
            dir.path(),
            "kerf-half-car",
            serde_json::json!({"kind": "moving", "mass": 500,
                "stiffness": {"y": stiffness, "z": 1.0e8},
                "damping": {"y": damping, "z": 9.0e4}}),
        )
    };
    let vertical_only = on_track(
        dir.path(),
        "kerf-half-car",
        serde_json::json!({"kind": "moving", "mass": 500,
            "stiffness": {"y": 1e11, "z": 1.0e8}, "damping": {"y": 4.5e4, "z": 9.0e4}}),
    );
    let vertical = critical_speed_between(&vertical_only, 10.0, 200.0);
    assert!(
        (vertical - rigid).abs() < 1e-4 * rigid,
        "{vertical} vs {rigid}"
    );
    let track = load("kerf-half-car-track");
    assert_eq!(track.system.dimension(), 29);
    let both = critical_speed_between(&track, 10.0, 200.0);
    assert!(
        (both / rigid_wheelset_mode - 1.0).abs() < 0.01,
        "{both} vs the rigid track's wheelset mode {rigid_wheelset_mode}"
    );
    let stiff = critical_speed_between(&lateral(1e8), 10.0, 200.0);
    assert!(stiff > 98.0 && stiff < 110.0, "100 MN/m: {stiff}");
    let very_stiff = critical_speed_between(&lateral(1e10), 10.0, 200.0);
    assert!(
        (very_stiff / rigid - 1.0).abs() < 1e-3,
        "{very_stiff} vs {rigid}"
    );
    eprintln!(
        "rigid {rigid} (wheelset mode {rigid_wheelset_mode}), 25 MN/m {both}, 100 MN/m {stiff}, 10 GN/m {very_stiff}"
    );
    assert_mirror_symmetric(&track, "kerf-half-car-track", 17, 20, 0.004, |e, f| {
        1e-9 * (1.0 + e.abs()).max(f.iter().fold(0.0f64, |m, v| m.max(v.abs())))
    });
}

#[test]
fn the_spin_perturbation_changes_the_kerf_half_cars_large_orbits() {
    // Thesis §5.2.1: ϑ barely moves the linear stability (its longitudinal
    // creep forces are small without flange contact) but changes the branches
    // of large orbits. Checked: the linear critical speeds with and without ϑ
    // agree to 1e-6 relative (measured 5e-9), while 30 s simulations at
    // V = 110 m/s from ws.y = 3 mm settle on different motions — the largest
    // |ws.y| over the last 5 s differs by more than 10 % (measured 2.47 mm
    // with ϑ, a periodic orbit, against 1.97 mm without).
    let with = critical_speed_between(&load("kerf-half-car"), 10.0, 200.0);
    let without = critical_speed_between(&load("kerf-half-car-no-spin"), 10.0, 200.0);
    assert!((with - without).abs() < 1e-6 * with, "{with} vs {without}");
    let dir = tempfile::tempdir().unwrap();
    let mut largest = Vec::new();
    for name in ["kerf-half-car", "kerf-half-car-no-spin"] {
        let out = dir.path().join(format!("{name}.csv"));
        let status = Command::new(env!("CARGO_BIN_EXE_bifur"))
            .args([
                "simulate",
                &bundled(name),
                "--set",
                "V=110",
                "--x0",
                "ws.y=0.003",
            ])
            .args(["--t-end", "30", "--dt", "0.001", "-o"])
            .arg(&out)
            .output()
            .unwrap();
        assert!(
            status.status.success(),
            "{}",
            String::from_utf8_lossy(&status.stderr)
        );
        let text = std::fs::read_to_string(&out).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let (t, y) = (
            header.iter().position(|h| *h == "t").unwrap(),
            header.iter().position(|h| *h == "ws.y").unwrap(),
        );
        let peak = lines
            .map(|l| {
                l.split(',')
                    .map(|v| v.parse::<f64>().unwrap())
                    .collect::<Vec<_>>()
            })
            .filter(|row| row[t] > 25.0)
            .fold(0.0f64, |m, row| m.max(row[y].abs()));
        largest.push(peak);
    }
    assert!(
        (largest[0] - largest[1]).abs() > 0.1 * largest[0],
        "largest |ws.y|: {largest:?}"
    );
}

/// problems/wheelset.json (table contact) without lateral suspension and,
/// for `elastic`, with z and φ and the constant Hertzian spring; with the
/// irregularity file `irregularities` (None: perfect track). Written to `dir`.
fn free_table_wheelset(dir: &Path, elastic: bool, irregularities: Option<&str>) -> Problem {
    let mut spec = bundled_spec("wheelset");
    // Yaw springs only: the suspension does not see y (nor z).
    spec["model"]["suspension"][0]["stiffness"] = serde_json::json!({"x": "k_x"});
    if elastic {
        spec["model"]["bodies"][0]["dofs"] = serde_json::json!(["y", "z", "phi", "psi"]);
        spec["model"]["contact"]["normal"] = serde_json::json!({"law": "constant"});
    }
    let name = match irregularities {
        Some(file) => {
            spec["model"]["irregularities"] = serde_json::json!({"file": file, "start": 5.0});
            "irregular.json"
        }
        None => "perfect.json",
    };
    write_problem(dir, name, &spec)
}

#[test]
fn irregularities_move_the_contact_as_the_rails_move() {
    // Eqs. 3.6, 3.13, 3.15: the contact sees the wheelset relative to its
    // rails. Truths, for a wheelset whose suspension does not act laterally or
    // vertically (so only the contact sees y and z): (a) both rails shifted by
    // d = 1.5 mm and the wheelset by d give the rates of the perfect track
    // (1e-12 relative: the same arithmetic up to the shift); (b) rails
    // drifting as y = 5e-4 x, felt at V = 10 m/s as a rail velocity of
    // 5 mm/s, with the wheelset moving along with them give the perfect
    // track's accelerations (1e-9: the monotone cubic reproduces linear data
    // and its slope exactly, up to rounding); (c) both rails lowered by 0.02
    // mm and the elastic wheelset with them: the same (1e-9). The vehicle is
    // then not autonomous and declares no mirror symmetry.
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, rows: &dyn Fn(f64) -> String, header: &str| {
        let mut text = format!("x,{header}\n");
        for k in 0..=200 {
            let x = -100.0 + k as f64;
            text.push_str(&format!("{x},{}\n", rows(x)));
        }
        std::fs::write(dir.path().join(name), text).unwrap();
    };
    let d = 1.5e-3;
    write("shift.csv", &|_| format!("{d},{d}"), "y_right,y_left");
    write(
        "drift.csv",
        &|x| format!("{},{}", 5e-4 * x, 5e-4 * x),
        "y_right,y_left",
    );
    write(
        "lowered.csv",
        &|_| "2e-5,2e-5".to_string(),
        "z_right,z_left",
    );
    let compare =
        |elastic: bool, file: &str, shift: &dyn Fn(&mut [f64], f64), rows: &[usize], bound: f64| {
            let perfect = free_table_wheelset(dir.path(), elastic, None);
            let irregular = free_table_wheelset(dir.path(), elastic, Some(file));
            assert!(!irregular.system.is_autonomous() && irregular.system.symmetry().is_none());
            let n = perfect.system.dimension();
            let mut p = perfect.parameters.clone();
            p[perfect.system.parameter_index("V").unwrap()] = 10.0;
            let mut seed = 99u64;
            for _ in 0..20 {
                let mut x: Vec<f64> = (0..n)
                    .map(|_| {
                        seed = seed
                            .wrapping_mul(6364136223846793005)
                            .wrapping_add(1442695040888963407);
                        ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 2e-3
                    })
                    .collect();
                if elastic {
                    x[perfect.system.state_index("ws.z").unwrap()] *= 1e-3;
                }
                let t = 0.37;
                let (mut f, mut g) = (vec![0.0; n], vec![0.0; n]);
                perfect.system.rhs(t, &x, &p, &mut f);
                let mut moved = x.clone();
                shift(&mut moved, 5.0 + 10.0 * t);
                irregular.system.rhs(t, &moved, &p, &mut g);
                let scale = f.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                for &i in rows {
                    assert!(
                        (f[i] - g[i]).abs() <= bound * scale,
                        "{file}: rate {i}: {} vs {}",
                        f[i],
                        g[i]
                    );
                }
            }
        };
    let all: Vec<usize> = (0..4).collect();
    compare(false, "shift.csv", &|x, _| x[0] += d, &all, 1e-12);
    compare(
        false,
        "drift.csv",
        &|x, position| {
            x[0] += 5e-4 * position;
            x[1] += 5e-4 * 10.0;
        },
        &[1, 3],
        1e-9,
    );
    compare(
        true,
        "lowered.csv",
        &|x, _| x[2] += 2e-5,
        &[1, 3, 5, 7],
        1e-9,
    );
}

#[test]
fn equilibrium_commands_refuse_a_time_dependent_vehicle() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("bump.csv"),
        "x,y_right,y_left\n0,0,0\n1,0.001,0.001\n2,0,0\n",
    )
    .unwrap();
    free_table_wheelset(dir.path(), false, Some("bump.csv"));
    let problem = dir.path().join("irregular.json");
    for command in ["eq", "continue"] {
        let out = Command::new(env!("CARGO_BIN_EXE_bifur"))
            .arg(command)
            .arg(&problem)
            .args(["--par", "V", "--range", "5:50"])
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && text.contains("depends on time"),
            "{command}: {text}"
        );
    }
    std::fs::write(dir.path().join("bad.csv"), "x,y_right\n0,0\n0,0.001\n").unwrap();
    let text = std::fs::read_to_string(&problem)
        .unwrap()
        .replace("bump.csv", "bad.csv");
    let error = problem_from_text(&text, &problem).unwrap_err().to_string();
    assert!(
        error.contains("model.irregularities.file") && error.contains("x must increase"),
        "{error}"
    );
}

/// The elastic wheelset of [`elastic_wheelset`] (constant Hertzian spring
/// 1e9 N/m) with a table of step `step` [m] over ±`range` [m] and, with
/// `gap`, second contact patches within that gap.
fn two_point_wheelset(dir: &Path, step: f64, range: f64, gap: Option<f64>) -> Problem {
    let mut spec = bundled_spec("wheelset");
    spec["model"]["bodies"][0]["dofs"] = serde_json::json!(["y", "z", "phi", "psi"]);
    spec["model"]["suspension"][0]["stiffness"]["z"] = serde_json::json!(1.0e6);
    spec["model"]["suspension"][0]["damping"]["z"] = serde_json::json!(2.0e4);
    let contact = &mut spec["model"]["contact"];
    contact["normal"] = serde_json::json!({"law": "constant", "stiffness": 1e9});
    contact["step"] = serde_json::json!(step);
    contact["range"] = serde_json::json!(range);
    if let Some(gap) = gap {
        contact["two_point_gap"] = serde_json::json!(gap);
    }
    let file = format!("two-point-{step}-{}.json", gap.is_some());
    write_problem(dir, &file, &spec)
}

/// The lateral contact force [N] on the wheelset of [`two_point_wheelset`]
/// at rest at lateral position `y` [m] without friction (μ → 0), at the
/// height and roll where it carries its axle load without a roll moment
/// (Newton on the vertical and roll rates, differences of 1e-9 m, rad).
fn lateral_contact_force_at(problem: &Problem, y: f64) -> f64 {
    let system = problem.system.as_ref();
    let n = system.dimension();
    let mut p = problem.parameters.clone();
    p[system.parameter_index("mu").unwrap()] = 1e-300;
    let index = |name: &str| system.state_index(name).unwrap();
    let (iz, iphi) = (index("ws.z"), index("ws.phi"));
    let (rz, rphi) = (index("ws.z_dot"), index("ws.phi_dot"));
    let mut x = vec![0.0; n];
    x[index("ws.y")] = y;
    let rates = |x: &[f64]| {
        let mut f = vec![0.0; n];
        system.rhs(0.0, x, &p, &mut f);
        f
    };
    for _ in 0..30 {
        let f = rates(&x);
        let mut jac = [[0.0; 2]; 2];
        for (column, i) in [iz, iphi].into_iter().enumerate() {
            let mut shifted = x.clone();
            shifted[i] += 1e-9;
            let g = rates(&shifted);
            jac[0][column] = (g[rz] - f[rz]) / 1e-9;
            jac[1][column] = (g[rphi] - f[rphi]) / 1e-9;
        }
        let det = jac[0][0] * jac[1][1] - jac[0][1] * jac[1][0];
        let dz = (f[rz] * jac[1][1] - f[rphi] * jac[0][1]) / det;
        let dphi = (jac[0][0] * f[rphi] - jac[1][0] * f[rz]) / det;
        x[iz] -= dz;
        x[iphi] -= dphi;
        if dz.abs() < 1e-13 && dphi.abs() < 1e-13 {
            break;
        }
    }
    let f = rates(&x);
    assert!(
        f[rz].abs() < 1e-6 && f[rphi].abs() < 1e-6,
        "no rest at y = {y}"
    );
    // Remove the lateral suspension springs (2 k_y y).
    1500.0 * f[index("ws.y_dot")] + 2.0 * 5.0e5 * y
}

#[test]
fn second_contact_patches_share_the_load_at_rest_and_keep_the_symmetry() {
    // The centred S1002/UIC60 wheelset has a second tread contact 8 µm from
    // touching (the geometry table at y = 0), less than the static
    // penetration on 1e9 N/m (50 µm): at rest both patches carry load, and
    // the static sink (Newton on the vertical balance) must make the state
    // 0 a rest state again: m z'' below 1e-9 of the axle load, lateral,
    // roll and yaw rates zero to rounding (symmetry). That the second patch
    // is loaded shows in the vertical stiffness at rest: two loaded patches
    // per wheel on 1e9 N/m against one, so the ratio of the two models'
    // ∂(m z'')/∂z is 2 less the suspension's share and the cos² δ of the
    // patches: within [1.9, 2.0]. And f(Sx) = S f(x) on random states
    // within the table, to 1e-9 relative as for one patch.
    let dir = tempfile::tempdir().unwrap();
    let problem = two_point_wheelset(dir.path(), 1e-4, 0.012, Some(1e-3));
    assert_at_rest_without_friction(&problem, "two patches");
    let system = problem.system.as_ref();
    let n = system.dimension();
    let mut p = problem.parameters.clone();
    p[system.parameter_index("mu").unwrap()] = 1e-300;
    let vertical_stiffness = |problem: &Problem| {
        let system = problem.system.as_ref();
        let mut x = vec![0.0; n];
        x[system.state_index("ws.z").unwrap()] = 1e-7;
        let mut g = vec![0.0; n];
        system.rhs(0.0, &x, &p, &mut g);
        let mut f = vec![0.0; n];
        system.rhs(0.0, &vec![0.0; n], &p, &mut f);
        let i = system.state_index("ws.z_dot").unwrap();
        -1500.0 * (g[i] - f[i]) / 1e-7
    };
    let one_patch = two_point_wheelset(dir.path(), 1e-4, 0.012, None);
    let ratio = vertical_stiffness(&problem) / vertical_stiffness(&one_patch);
    eprintln!("vertical stiffness at rest, two patches over one: {ratio:.4}");
    assert!((1.9..=2.0).contains(&ratio), "stiffness ratio {ratio}");
    assert_mirror_symmetric(&problem, "two-point wheelset", 5, 50, 0.008, |e, f| {
        1e-9 * (1.0 + e.abs()).max(f.iter().fold(0.0f64, |m, v| m.max(v.abs())))
    });
}

#[test]
fn second_contact_patches_converge_under_table_refinement() {
    // Thesis §3.2.2: in a two-point zone the second contact is a patch of
    // its own. Truth: convergence under refinement. Across the contact jump
    // of S1002/UIC60 at y = 4.8–4.9 mm (tread to flange root) the lateral
    // contact force of a wheelset carrying its axle load (1e5 N) must not
    // depend on the table step: with the second patch the load passes from
    // one patch to the other and the coarse table (0.1 mm) must agree with
    // a fine one (0.01 mm) to 0.1 % of the axle load — linear interpolation
    // of smooth patch data, O(h²). With one patch the jump is smeared over a
    // table step, and the two tables disagree by more than 2 % of the axle
    // load there (so the comparison can fail). Measured: 10 N with the
    // second patch, 4377 N without.
    let dir = tempfile::tempdir().unwrap();
    let mut worst = [0.0f64; 2];
    for (case, gap) in [None, Some(1e-3)].into_iter().enumerate() {
        let coarse = two_point_wheelset(dir.path(), 1e-4, 0.0056, gap);
        let fine = two_point_wheelset(dir.path(), 1e-5, 0.0056, gap);
        for i in 0..=40 {
            let y = 4.6e-3 + i as f64 * 0.0113e-3;
            let (c, f) = (
                lateral_contact_force_at(&coarse, y),
                lateral_contact_force_at(&fine, y),
            );
            worst[case] = worst[case].max((c - f).abs());
        }
    }
    eprintln!(
        "coarse against fine table: one patch {:.0} N, two patches {:.0} N",
        worst[0], worst[1]
    );
    assert!(worst[1] < 1e2, "{worst:?}");
    assert!(worst[0] > 2e3, "{worst:?}");
}

/// A frame (y, ψ) on a lateral spring k_y at its centre and two
/// longitudinal springs k_x at y = ±1 m to the track, carrying a body of
/// mass `m` linked at `at`; `spring_on` names the body holding an extra
/// longitudinal spring to the track at the link point ("frame" or "rod").
/// On a conical wheelset far away so the file is a valid vehicle.
fn linked_vehicle(
    dir: &Path,
    at: [f64; 3],
    rod_dofs: serde_json::Value,
    spring_on: &str,
) -> Problem {
    let spec = linked_spec(at, rod_dofs, spring_on);
    write_problem(dir, &format!("linked-{spring_on}.json"), &spec)
}

/// The problem of [`linked_vehicle`] as JSON.
fn linked_spec(at: [f64; 3], rod_dofs: serde_json::Value, spring_on: &str) -> serde_json::Value {
    let extra_at = if spring_on == "frame" { at } else { [0.0; 3] };
    serde_json::json!({
        "format": "bifur.problem/1",
        "name": "linked",
        "model": {
            "kind": "railway",
            "speed": "V",
            "bodies": [
                {"name": "ws", "kind": "wheelset", "mass": 1500,
                 "inertia": {"x": 800, "y": 100, "z": 800}},
                {"name": "frame", "kind": "frame", "mass": 1000,
                 "inertia": {"x": 400, "z": 500}, "dofs": ["y", "psi"]},
                {"name": "rod", "kind": "frame", "mass": 200,
                 "inertia": {"x": 10, "z": 20}, "dofs": rod_dofs,
                 "link": {"to": "frame", "at": at}}
            ],
            "suspension": [
                {"name": "ws_spring", "between": ["ws", "track"], "at": [0.0, 1.0, 0.0],
                 "stiffness": {"x": 1e6, "y": 5e5}, "mirror": true},
                {"name": "lateral", "between": ["frame", "track"], "stiffness": {"y": 1e5}},
                {"name": "yaw", "between": ["frame", "track"], "at": [0.0, 1.0, 0.0],
                 "stiffness": {"x": 2e5}, "mirror": true},
                {"name": "extra", "between": [spring_on, "track"], "at": extra_at,
                 "stiffness": {"x": 3e5, "y": 7e4}},
                {"name": "rod_yaw", "between": ["rod", "track"], "at": [0.3, 0.0, 0.0],
                 "stiffness": {"y": 4e3}}
            ],
            "contact": {"kind": "conical", "conicity": 0.1, "rolling_radius": 0.45,
                        "half_gauge": 0.75, "f11": 9.31e6, "f22": 8.68e6}
        },
        "parameters": {"V": 10.0}
    })
}

#[test]
fn malformed_links_are_refused_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, serde_json::Value, &str); 4] = [
        (
            "/model/bodies/2/link/to",
            serde_json::json!("nobody"),
            "unknown body 'nobody'",
        ),
        (
            "/model/bodies/2/link/to",
            serde_json::json!("rod"),
            "cannot be linked to itself",
        ),
        (
            "/model/bodies/2/dofs",
            serde_json::json!(["y"]),
            "keeps only its rotations",
        ),
        (
            "/model/bodies/0/link",
            serde_json::json!({"to": "frame"}),
            "a wheelset cannot be linked",
        ),
    ];
    for (pointer, value, fragment) in cases {
        let mut spec = linked_spec([1.0, 0.0, 0.0], serde_json::json!([]), "frame");
        match spec.pointer_mut(pointer) {
            Some(slot) => *slot = value,
            None => {
                let (parent, key) = pointer.rsplit_once('/').unwrap();
                spec.pointer_mut(parent).unwrap()[key] = value;
            }
        }
        let path = dir.path().join("bad-link.json");
        std::fs::write(&path, spec.to_string()).unwrap();
        let message = match load_problem(&path) {
            Ok(_) => panic!("{pointer}: accepted"),
            Err(e) => e.to_string(),
        };
        assert!(
            message.contains(fragment) && message.contains("model.bodies"),
            "{pointer}: {message}"
        );
    }
}

#[test]
fn a_linked_body_moves_its_host_like_a_rigidly_attached_mass() {
    // Thesis §2.4.2.2, eq. 2.12: a body linked at the point r of its host
    // moves with that point and passes its forces, less m p̈, to the host.
    // Truth 1: a point mass m at r = (dx, 0, 0) on a frame (mass M, yaw
    // inertia Iz) is the 2-DOF system with mass matrix M = [[M + m, m dx],
    // [m dx, Iz + m dx²]] and stiffness K from the springs (frame: lateral
    // k_y, yaw 2 k_x 1²; the extra and the rod's lateral springs act at the
    // link point, k [[1, dx], [dx, dx²]]): the frame's eigenfrequencies
    // from det(K − ω² M) = 0 must be among the Jacobian's to 1e-8 relative
    // (the vehicle's Jacobian is a finite difference of exact linear
    // forces: rounding).
    // Truth 2: a spring on the linked body at its centre acts as the same
    // spring on the host at the link point: rates equal to 1e-12 relative
    // on random states, with the link off the centre line (r = (0.5, 0.8,
    // 0.2)) so the longitudinal force gives the host a yaw moment (eq. 8.1)
    // and the linked body has its own yaw.
    let dir = tempfile::tempdir().unwrap();
    let dx = 1.5;
    let problem = linked_vehicle(dir.path(), [dx, 0.0, 0.0], serde_json::json!([]), "frame");
    let (big_m, iz, m) = (1000.0, 500.0, 200.0);
    let at_link = 7e4 + 4e3;
    let (k11, k12, k22) = (1e5 + at_link, at_link * dx, 2.0 * 2e5 + at_link * dx * dx);
    let (m11, m12, m22) = (big_m + m, m * dx, iz + m * dx * dx);
    // det(K − w M) = a w² + b w + c, w = ω².
    let a = m11 * m22 - m12 * m12;
    let b = -(k11 * m22 + k22 * m11 - 2.0 * k12 * m12);
    let c = k11 * k22 - k12 * k12;
    let root = (b * b - 4.0 * a * c).sqrt();
    let expected = [
        ((-b - root) / (2.0 * a)).sqrt(),
        ((-b + root) / (2.0 * a)).sqrt(),
    ];
    let spectrum = eigenvalues(&jacobian_at_rest(&problem, &problem.parameters)).unwrap();
    for omega in expected {
        let nearest = spectrum
            .iter()
            .map(|z| (z[1].abs() - omega).abs() + z[0].abs())
            .fold(f64::INFINITY, f64::min);
        assert!(nearest < 1e-8 * omega, "ω = {omega}: {spectrum:?}");
    }
    let at = [0.5, 0.8, 0.2];
    let on_rod = linked_vehicle(dir.path(), at, serde_json::json!(["psi"]), "rod");
    let on_frame = linked_vehicle(dir.path(), at, serde_json::json!(["psi"]), "frame");
    let (s1, s2) = (on_rod.system.as_ref(), on_frame.system.as_ref());
    assert_eq!(s1.state_names(), s2.state_names());
    let n = s1.dimension();
    let mut rng = bifur::util::SplitMix64::new(11);
    for _ in 0..20 {
        let x: Vec<f64> = (0..n).map(|_| rng.uniform(-0.01, 0.01)).collect();
        let (mut f, mut g) = (vec![0.0; n], vec![0.0; n]);
        s1.rhs(0.0, &x, &on_rod.parameters, &mut f);
        s2.rhs(0.0, &x, &on_frame.parameters, &mut g);
        let scale = f.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for i in 0..n {
            assert!(
                (f[i] - g[i]).abs() <= 1e-12 * scale,
                "{}: {} vs {}",
                s1.state_names()[i],
                f[i],
                g[i]
            );
        }
    }
}

/// A bogie frame carrying two boxes linked at (1.0, ±0.8, 0.2) m, each
/// with roll and yaw and springs to the track; `mirrored` writes the pair
/// once with `"mirror": true`, otherwise both are written out.
fn boxes_spec(mirrored: bool) -> serde_json::Value {
    let box_body = |name: &str, y: f64| {
        serde_json::json!({"name": name, "kind": "frame", "mass": 150,
            "inertia": {"x": 8, "z": 12}, "dofs": ["phi", "psi"],
            "link": {"to": "frame", "at": [1.0, y, 0.2]}})
    };
    let box_spring = |name: &str, body: &str, y: f64| {
        serde_json::json!({"name": name, "between": [body, "track"], "at": [0.1, y, 0.1],
            "stiffness": {"x": 2e5, "y": 1e5, "z": 4e5}, "damping": {"z": 3e3}})
    };
    let (bodies, springs) = if mirrored {
        let mut b = box_body("box", 0.8);
        b["mirror"] = serde_json::json!(true);
        let mut s = box_spring("box_spring", "box", 0.05);
        s["mirror"] = serde_json::json!(true);
        (vec![b], vec![s])
    } else {
        (
            vec![box_body("box_r", 0.8), box_body("box_l", -0.8)],
            vec![
                box_spring("box_spring_r", "box_r", 0.05),
                box_spring("box_spring_l", "box_l", -0.05),
            ],
        )
    };
    let mut all_bodies = vec![
        serde_json::json!({"name": "ws", "kind": "wheelset", "mass": 1500,
            "inertia": {"z": 800}, "dofs": ["y", "psi"]}),
        serde_json::json!({"name": "frame", "kind": "frame", "mass": 2000,
            "inertia": {"x": 900, "z": 1500}, "dofs": ["y", "z", "phi", "psi"]}),
    ];
    all_bodies.extend(bodies);
    let mut suspension = vec![
        serde_json::json!({"name": "primary", "between": ["ws", "frame"], "at": [0.0, 1.0, 0.0],
            "stiffness": {"x": 1e6, "y": 5e5}, "mirror": true}),
        serde_json::json!({"name": "secondary", "between": ["frame", "track"], "at": [0.0, 1.0, -0.2],
            "stiffness": {"x": 1e5, "y": 2e5, "z": 6e5}, "damping": {"y": 1e4, "z": 1e4}, "mirror": true}),
    ];
    suspension.extend(springs);
    serde_json::json!({
        "format": "bifur.problem/1",
        "name": "boxes",
        "model": {
            "kind": "railway",
            "speed": "V",
            "bodies": all_bodies,
            "suspension": suspension,
            "contact": {"kind": "conical", "conicity": 0.1, "rolling_radius": 0.45,
                        "half_gauge": 0.75, "f11": 9.31e6, "f22": 8.68e6}
        },
        "parameters": {"V": 20.0}
    })
}

#[test]
fn a_mirrored_pair_of_linked_bodies_is_the_pair_written_out_and_keeps_the_symmetry() {
    // Truth: `"mirror": true` on a body linked off the centre line must make
    // exactly the pair a user would write by hand (same states, same rates:
    // identical arithmetic, so equal to the last bit), and with it the
    // left/right symmetry is declared and holds: f(S x) = S f(x) to
    // rounding (1e-9 of the rate plus 1e-12) on random states, S swapping the
    // two boxes' roll and yaw with a sign flip. Written out without the
    // mirror flag the pair has no automatic symmetry (each box alone has no
    // partner), as before.
    let dir = tempfile::tempdir().unwrap();
    let mirrored = write_problem(dir.path(), "mirrored.json", &boxes_spec(true));
    let written = write_problem(dir.path(), "written.json", &boxes_spec(false));
    let (a, b) = (mirrored.system.as_ref(), written.system.as_ref());
    assert_eq!(a.state_names(), b.state_names());
    assert!(a.state_index("box_l.psi").is_some() && a.state_index("box_r.phi_dot").is_some());
    assert!(b.symmetry().is_none());
    let n = a.dimension();
    let mut rng = bifur::util::SplitMix64::new(5);
    for _ in 0..10 {
        let x: Vec<f64> = (0..n).map(|_| rng.uniform(-1e-3, 1e-3)).collect();
        let (mut f, mut g) = (vec![0.0; n], vec![0.0; n]);
        a.rhs(0.0, &x, &mirrored.parameters, &mut f);
        b.rhs(0.0, &x, &written.parameters, &mut g);
        assert_eq!(f, g);
    }
    let s = a.symmetry().expect("the mirrored pair keeps the symmetry");
    assert!(s.is_involution());
    let roll_r = a.state_index("box_r.phi").unwrap();
    assert_eq!(s.target[roll_r], a.state_index("box_l.phi").unwrap());
    assert_eq!(s.sign[roll_r], -1.0);
    assert_mirror_symmetric(&mirrored, "boxes", 9, 20, 1e-3, |e, _| {
        1e-9 * e.abs() + 1e-12
    });
    // A mirror flag where there is nothing to mirror is refused.
    let mut spec = boxes_spec(true);
    spec["model"]["bodies"][2]["link"]["at"] = serde_json::json!([1.0, 0.0, 0.2]);
    let path = dir.path().join("centred.json");
    std::fs::write(&path, spec.to_string()).unwrap();
    let error = load_problem(&path).unwrap_err().to_string();
    assert!(error.contains("model.bodies[2].mirror"), "{error}");
    // An unmirrored element naming the pair is ambiguous.
    let mut spec = boxes_spec(true);
    spec["model"]["suspension"][2]["mirror"] = serde_json::json!(false);
    let path = dir.path().join("ambiguous.json");
    std::fs::write(&path, spec.to_string()).unwrap();
    let error = load_problem(&path).unwrap_err().to_string();
    assert!(
        error.contains("model.suspension[2].between[0]") && error.contains("box_r or box_l"),
        "{error}"
    );
}

#[test]
fn the_vehicle_jacobian_equals_extrapolated_differences_of_the_whole_right_hand_side() {
    // Truth: Richardson-extrapolated central differences of the whole
    // right-hand side (below). The vehicles' own Jacobian takes the affine
    // part (suspension, links, curve loads) from unit steps and the contact
    // forces' part exactly, by forward-mode differentiation (dual numbers),
    // so the two differ by the reference's own error: bound 1e-7 of the
    // row's largest entry (measured 1e-9 to 1.2e-8, 3.3e-8 for the
    // differenced second-patch contact; a wrong or missing
    // derivative, e.g. a track body's state left out of the contact's
    // dependencies, is of the order of the entry itself). Random states:
    // displacements within ±2 mm (inside the tables), vertical ones within
    // ±20 µm (the elastic contact stays loaded), velocities within ±2 cm/s.
    // The elastic S1002/UIC60 wheelset with second contact patches takes
    // the differenced path for its contact (not written over dual numbers).
    let dir = tempfile::tempdir().unwrap();
    let mut problems: Vec<(String, Problem)> = [
        "wheelset-conical",
        "wheelset",
        "bogie-conical",
        "cooperrider",
        "kerf-half-car",
        "kerf-half-car-track",
        "kerf-half-car-curve",
    ]
    .iter()
    .map(|name| (name.to_string(), load(name)))
    .collect();
    problems.push((
        "wheelset with second patches".into(),
        two_point_wheelset(dir.path(), 1e-4, 0.012, Some(1e-4)),
    ));
    assert!(!problems.last().unwrap().1.system.has_exact_jacobian());
    for (name, problem) in &problems {
        let system = problem.system.as_ref();
        let n = system.dimension();
        let mut rng = bifur::util::SplitMix64::new(11);
        let mut worst: f64 = 0.0;
        for _ in 0..5 {
            let x: Vec<f64> = (0..n)
                .map(|i| {
                    let name = &system.state_names()[i];
                    let size = if name.ends_with(".z") {
                        2e-5
                    } else if name.ends_with("_dot") || name.ends_with(".theta") {
                        2e-2
                    } else {
                        2e-3
                    };
                    rng.uniform(-size, size)
                })
                .collect();
            let (mut own, mut whole) = (vec![0.0; n * n], vec![0.0; n * n]);
            system.jacobian(
                0.0,
                &x,
                &problem.parameters,
                faer::MatMut::from_row_major_slice_mut(&mut own, n, n),
            );
            // Richardson's extrapolation of central differences with steps
            // of 1e-4 and 5e-5 of the typical size (1e-7 m, rad, m/s): the
            // default ε^(1/3) step leaves rounding noise of 1e-8..1e-7 of
            // the entries in these right-hand sides, and the extrapolation
            // removes the h² error, exactly so inside a knot interval of
            // the tables' piecewise cubics.
            let mut shifted = x.clone();
            let (mut plus, mut minus) = (vec![0.0; n], vec![0.0; n]);
            let mut difference = |j: usize, h: f64, out: &mut Vec<f64>| {
                shifted[j] = x[j] + h;
                system.rhs(0.0, &shifted, &problem.parameters, &mut plus);
                shifted[j] = x[j] - h;
                system.rhs(0.0, &shifted, &problem.parameters, &mut minus);
                shifted[j] = x[j];
                out.clear();
                out.extend((0..n).map(|i| (plus[i] - minus[i]) / (2.0 * h)));
            };
            let (mut coarse, mut fine) = (Vec::new(), Vec::new());
            for j in 0..n {
                let h = 1e-4 * x[j].abs().max(1e-3);
                difference(j, h, &mut coarse);
                difference(j, 0.5 * h, &mut fine);
                for i in 0..n {
                    whole[i * n + j] = (4.0 * fine[i] - coarse[i]) / 3.0;
                }
            }
            for i in 0..n {
                let row = &whole[i * n..(i + 1) * n];
                let scale = row.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
                for j in 0..n {
                    let error = (own[i * n + j] - row[j]).abs() / scale.max(1e-300);
                    assert!(
                        error <= 1e-7,
                        "{name}: J[{i}][{j}] = {} against {}",
                        own[i * n + j],
                        row[j]
                    );
                    worst = worst.max(error);
                }
            }
        }
        eprintln!("{name}: largest difference {worst:.1e} of the row's scale");
    }
}

#[test]
fn fastsim_creep_raises_the_critical_speed_slightly_as_in_thesis_5_2_2() {
    // Truth (published, qualitative): thesis §5.2.2.1 finds that FASTSIM
    // instead of Shen–Hedrick–Elkins gives "slightly bigger critical
    // speeds" and frequencies "a little higher", by at most 0.1 Hz. For the
    // bundled S1002/UIC60 wheelset: HB1 by bisection on the Jacobian at
    // rest (the FASTSIM contact is differenced) must rise by less than 3 %
    // and the Hopf frequency by less than 0.1 Hz. Measured: 70.987 →
    // 71.747 m/s (+1.1 %), 6.180 → 6.240 Hz.
    let dir = tempfile::tempdir().unwrap();
    let mut spec = bundled_spec("wheelset");
    let she = write_problem(dir.path(), "she.json", &spec);
    spec["model"]["contact"]["law"] = "fastsim".into();
    let fastsim = write_problem(dir.path(), "fastsim.json", &spec);
    assert!(!fastsim.system.has_exact_jacobian());
    let at_hopf = |problem: &Problem| {
        let v = critical_speed_at_rest(problem);
        let mut p = problem.parameters.clone();
        p[problem.system.parameter_index("V").unwrap()] = v;
        let frequency = eigenvalues(&jacobian_at_rest(problem, &p)).unwrap()[0][1].abs()
            / (2.0 * std::f64::consts::PI);
        (v, frequency)
    };
    let (v_she, f_she) = at_hopf(&she);
    let (v_fast, f_fast) = at_hopf(&fastsim);
    eprintln!("HB1 SHE {v_she:.3} m/s at {f_she:.3} Hz, FASTSIM {v_fast:.3} m/s at {f_fast:.3} Hz");
    assert!(v_fast > v_she && v_fast < 1.03 * v_she);
    assert!(f_fast > f_she && f_fast < f_she + 0.1);
}

/// Slopes of (Tx, Ty) against (ξx, ξy, ξsp) at `rest` creepages, by
/// central differences of `law`.
fn creep_slopes(
    law: bifur::rail::creep::CreepLaw,
    contact: &bifur::rail::creep::CreepContact,
    rest: bifur::rail::creep::Creepages,
) -> [f64; 3] {
    use bifur::rail::creep::{creep_forces, Creepages};
    let material = bifur::rail::hertz::Material::default();
    let force = |c: Creepages| creep_forces(law, contact, &c, &material).unwrap();
    let (h, h_spin) = (1e-7, 1e-4);
    let along = |dx: f64, dy: f64, ds: f64| Creepages {
        longitudinal: rest.longitudinal + dx,
        lateral: rest.lateral + dy,
        spin: rest.spin + ds,
    };
    [
        (force(along(h, 0.0, 0.0)).longitudinal - force(along(-h, 0.0, 0.0)).longitudinal)
            / (2.0 * h),
        (force(along(0.0, h, 0.0)).lateral - force(along(0.0, -h, 0.0)).lateral) / (2.0 * h),
        (force(along(0.0, 0.0, h_spin)).lateral - force(along(0.0, 0.0, -h_spin)).lateral)
            / (2.0 * h_spin),
    ]
}

#[test]
fn fastsim_raises_the_kerf_critical_speed_through_the_spin_creepage_at_rest() {
    // Issue 19 item 3. The thesis (§5.2.2) finds FASTSIM's critical speeds
    // "slightly bigger" than Shen–Hedrick–Elkins'; the KERF half car's HB1
    // rises 14 %. The term responsible: the spin creepage at rest,
    // ξsp = sin δ0 / r0 at each wheel's static contact angle. FASTSIM's
    // flexibilities reproduce Kalker's slopes without spin (to 1 %, as in
    // tests/suite/contact.rs), but with the rest spin the spin's traction slips
    // at the patch's trailing edge and FASTSIM's slope ∂Tx/∂ξx falls by
    // more than 8 % (measured 11.6 % on the vehicle's 20 × 20 grid), where
    // SHE's, which saturates only the resultant, falls by less than 3 %
    // (2.3 %). Put FASTSIM's slopes at rest into SHE as creep coefficient
    // factors and HB1 moves as FASTSIM moves it: within 3 % of FASTSIM's
    // HB1 (measured: SHE 97.216, FASTSIM 110.912, SHE with FASTSIM's slopes
    // 111.903 m/s, 0.9 % apart; what is left is how the slopes change with
    // y and the spin moment's slopes, which SHE's factors do not match).
    use bifur::rail::creep::{CreepContact, CreepLaw, Creepages, KALKER};
    let dir = tempfile::tempdir().unwrap();
    let (wheel, rail) = common::benchmark_profiles();
    let spec = bundled_spec("kerf-half-car");
    // The bundled KERF wheel load (half of 1300 + 1500 + 10000 kg).
    assert_eq!(
        spec["model"]["contact"]["wheel_load"],
        "9.81 * (1300 + 1500 + 10000) / 2"
    );
    let load = 9.81 * (1300.0 + 1500.0 + 10000.0) / 2.0;
    let load_text = load.to_string();
    let command = common::patch_command(&wheel, &rail, "0", &load_text, "6", "rest.json");
    common::succeed(dir.path(), &command);
    let rest = common::read(dir.path(), "rest.json");
    let contact = CreepContact {
        a: rest["hertz"]["a"].as_f64().unwrap(),
        b: rest["hertz"]["b"].as_f64().unwrap(),
        normal_force: load,
        friction: 0.3,
        coefficient_factors: KALKER,
    };
    let delta = rest["contact"]["contact_angle"].as_f64().unwrap();
    let radius = rest["contact"]["rolling_radius"].as_f64().unwrap();
    let at_rest = Creepages {
        spin: delta.sin() / radius,
        ..Default::default()
    };
    let fastsim = CreepLaw::Fastsim {
        strips: 20,
        elements: 20,
    };
    let kalker = creep_slopes(CreepLaw::Linear, &contact, at_rest);
    let without_spin = creep_slopes(fastsim, &contact, Creepages::default());
    let she = creep_slopes(CreepLaw::ShenHedrickElkins, &contact, at_rest);
    let fast = creep_slopes(fastsim, &contact, at_rest);
    assert!(
        (without_spin[0] / kalker[0] - 1.0).abs() < 0.01,
        "{without_spin:?} {kalker:?}"
    );
    assert!(
        fast[0] / kalker[0] < 0.92,
        "FASTSIM {fast:?} against Kalker {kalker:?}"
    );
    assert!(
        she[0] / kalker[0] > 0.97,
        "SHE {she:?} against Kalker {kalker:?}"
    );
    // The vehicle: SHE, FASTSIM, and SHE with FASTSIM's slopes at rest.
    let she_problem = write_problem(dir.path(), "she.json", &spec);
    let mut fast_spec = spec.clone();
    fast_spec["model"]["contact"]["law"] = "fastsim".into();
    let fast_problem = write_problem(dir.path(), "fastsim.json", &fast_spec);
    let mut matched = spec.clone();
    matched["model"]["contact"]["creep_factors"] = serde_json::json!({
        "longitudinal": fast[0] / she[0],
        "lateral": fast[1] / she[1],
        "spin": fast[2] / she[2],
    });
    let matched_problem = write_problem(dir.path(), "matched.json", &matched);
    let v_she = critical_speed_between(&she_problem, 50.0, 190.0);
    let v_fast = critical_speed_between(&fast_problem, 50.0, 190.0);
    let v_matched = critical_speed_between(&matched_problem, 50.0, 190.0);
    eprintln!(
        "slopes at rest (Tx/ξx, Ty/ξy, Ty/ξsp): Kalker {kalker:?}, SHE {she:?}, FASTSIM {fast:?}; \
         HB1 SHE {v_she:.3}, FASTSIM {v_fast:.3}, SHE with FASTSIM's slopes {v_matched:.3} m/s"
    );
    assert!(v_fast > 1.05 * v_she, "{v_fast} against {v_she}");
    assert!(
        (v_matched / v_fast - 1.0).abs() < 0.03,
        "{v_matched} against {v_fast}"
    );
}

/// A lateral beam track of 40 m (60 modes, sleepers every 0.6 m) whose pads
/// and ballast have stiffness `s` [N/m] and whose rails E I_z = s × 1.14e-3
/// m² (UIC60's at s = 1e9 N/m).
fn stiffened_beam_track(s: f64) -> serde_json::Value {
    serde_json::json!({
        "kind": "beam", "length": 40.0, "modes": 60,
        "bending_stiffness": s * 1.14e-3, "mass_per_length": 60.0,
        "sleeper_spacing": 0.6, "sleeper_mass": 150.0,
        "pad": {"stiffness": s, "damping": 1e4},
        "ballast": {"stiffness": s, "damping": 1e4},
        "start": 10.0
    })
}

/// A lateral beam track with UIC60 rails, 1e8 N/m pads and 4e7 N/m ballast.
fn typical_beam_track() -> serde_json::Value {
    serde_json::json!({
        "kind": "beam", "length": 40.0, "modes": 60, "bending_stiffness": 1.14e6,
        "mass_per_length": 60.0, "sleeper_spacing": 0.6, "sleeper_mass": 150.0,
        "pad": {"stiffness": 1e8}, "ballast": {"stiffness": 4e7}, "start": 10.0
    })
}

/// The wheelset's lateral displacement every 5 ms over `t_end` [s] from
/// ws.y = 3 mm at 40 m/s (integrated from sample to sample, so the samples
/// sit at the same times whatever the steps).
fn wheelset_trace(problem: &Problem, t_end: f64) -> Vec<f64> {
    state_trace(problem, t_end, "ws.y")
}

/// As [`wheelset_trace`], recording `state`.
fn state_trace(problem: &Problem, t_end: f64, state: &str) -> Vec<f64> {
    let system = problem.system.as_ref();
    let mut p = problem.parameters.clone();
    p[system.parameter_index("V").unwrap()] = 40.0;
    let mut x = vec![0.0; system.dimension()];
    x[system.state_index("ws.y").unwrap()] = 3e-3;
    let lateral = system.state_index(state).unwrap();
    let ode = bifur::ode::SystemOde::new(system, &p);
    let params = bifur::ode::IntegratorParams {
        rtol: 1e-9,
        atol: 1e-12,
        ..Default::default()
    };
    let mut integrator = bifur::ode::Integrator::new(params, x.len()).unwrap();
    let samples = (t_end / 5e-3).round() as usize;
    let mut trace = vec![x[lateral]];
    for k in 0..samples {
        let (from, to) = (k as f64 * 5e-3, (k + 1) as f64 * 5e-3);
        x = integrator
            .integrate(&ode, from, &x, to, &mut bifur::ode::NoObserver)
            .unwrap()
            .x;
        trace.push(x[lateral]);
    }
    trace
}

#[test]
fn a_wheelset_on_stiff_beam_rails_runs_as_on_rigid_rails() {
    // Truth: as the rails and their supports stiffen together, the rails
    // stop moving and the wheelset's motion must tend to its motion on
    // rigid rails. The bundled S1002/UIC60 wheelset from ws.y = 3 mm at
    // 40 m/s for 0.3 s on 40 m of rails (60 modes, sleepers every 0.6 m);
    // pads and ballast of stiffness s, rail bending stiffness s × 1.14e-3
    // m² (UIC60's lateral E I_z at s = 1e9 N/m): the rail's displacement
    // under the wheel scales as 1/s, so the largest difference from rigid
    // rails must shrink about tenfold from s = 1e9 to 1e10 (bound: fivefold)
    // and be under 1 % of the 3 mm start at 1e10.
    let dir = tempfile::tempdir().unwrap();
    let spec = bundled_spec("wheelset");
    let rigid = wheelset_trace(&write_problem(dir.path(), "rigid.json", &spec), 0.3);
    let difference = |stiffness: f64| {
        let mut spec = spec.clone();
        spec["model"]["track"] = stiffened_beam_track(stiffness);
        let problem = write_problem(dir.path(), "beam.json", &spec);
        assert!(!problem.system.is_autonomous());
        let trace = wheelset_trace(&problem, 0.3);
        trace
            .iter()
            .zip(&rigid)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    };
    // Bad numbers are refused naming the field.
    for (key, value, field, message) in [
        (
            "modes",
            serde_json::json!(0),
            "model.track.modes",
            "must lie in 1..=2000 (got 0)",
        ),
        (
            "mass_per_length",
            serde_json::json!(-60.0),
            "model.track.mass_per_length",
            "must be positive",
        ),
        (
            "sleeper_spacing",
            serde_json::json!(100.0),
            "model.track.sleeper_spacing",
            "gives 0 sleepers",
        ),
    ] {
        let mut spec = spec.clone();
        spec["model"]["track"] = typical_beam_track();
        spec["model"]["track"][key] = value;
        let path = dir.path().join("bad.json");
        std::fs::write(&path, spec.to_string()).unwrap();
        let text = load_problem(&path).unwrap_err().to_string();
        assert!(text.contains(field) && text.contains(message), "{text}");
    }
    let mut conical = bundled_spec("wheelset-conical");
    conical["model"]["track"] = typical_beam_track();
    let path = dir.path().join("conical.json");
    std::fs::write(&path, conical.to_string()).unwrap();
    let text = load_problem(&path).unwrap_err().to_string();
    assert!(text.contains("needs the table contact"), "{text}");
    let (soft, stiff) = (difference(1e9), difference(1e10));
    eprintln!(
        "largest difference from rigid rails: {soft:.3e} m at 1e9 N/m, {stiff:.3e} m at 1e10 N/m"
    );
    assert!(stiff < 0.2 * soft, "{soft} then {stiff}");
    assert!(stiff < 0.01 * 3e-3, "{stiff}");
}

#[test]
fn the_kerf_half_car_on_stiff_vertical_and_lateral_beam_rails_runs_as_on_rigid_rails() {
    // Truth: as for the lateral beams, stiffening the rails and their
    // supports (pads and ballast s, E I_z = s × 1.14e-3 m², E I_y = s ×
    // 6.4e-3 m²: UIC60's at s = 1e9 N/m) must bring the elastic KERF half
    // car's motion closer to its motion on rigid rails, vertically (ws.z:
    // the rails carry the whole moving wheel load, suddenly applied at
    // t = 0, so the wheelset sinks and bounces with them) and laterally.
    // 0.3 s at 40 m/s from ws.y = 3 mm. The rate tends to tenfold per
    // decade of s only once the track is much stiffer than the 1e9 N/m
    // contact spring in series with it: measured 2× and 4× from 1e9 to
    // 1e10, 5.6× and 6.3× from 1e10 to 1e11, so the bound is fourfold
    // from 1e10 to 1e11.
    let dir = tempfile::tempdir().unwrap();
    let spec = bundled_spec("kerf-half-car");
    let rigid_problem = write_problem(dir.path(), "rigid.json", &spec);
    let rigid = [
        state_trace(&rigid_problem, 0.3, "ws.y"),
        state_trace(&rigid_problem, 0.3, "ws.z"),
    ];
    let difference = |stiffness: f64| {
        let mut spec = spec.clone();
        let mut track = stiffened_beam_track(stiffness);
        track["vertical"] = serde_json::json!({"bending_stiffness": stiffness * 6.4e-3,
            "pad": {"stiffness": stiffness, "damping": 1e4},
            "ballast": {"stiffness": stiffness, "damping": 1e4}});
        spec["model"]["track"] = track;
        let problem = write_problem(dir.path(), "beam.json", &spec);
        let names = problem.system.output_names();
        assert_eq!(
            names,
            [
                "ws.rail_r_y",
                "ws.rail_l_y",
                "ws.rail_r_z",
                "ws.rail_l_z",
                "ws.Y_r",
                "ws.Y_l",
                "ws.Q_r",
                "ws.Q_l"
            ]
        );
        ["ws.y", "ws.z"].map(|state| {
            state_trace(&problem, 0.3, state)
                .iter()
                .zip(&rigid[if state == "ws.y" { 0 } else { 1 }])
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        })
    };
    let (soft, stiff) = (difference(1e10), difference(1e11));
    eprintln!(
        "largest differences from rigid rails (ws.y, ws.z): {soft:?} m at 1e10 N/m, {stiff:?} m at 1e11 N/m"
    );
    for k in 0..2 {
        assert!(stiff[k] < 0.25 * soft[k], "{soft:?} then {stiff:?}");
    }
    // Vertical beams need the elastic normal contact.
    let mut quasi_static = bundled_spec("wheelset");
    let mut track = typical_beam_track();
    track["vertical"] = serde_json::json!({"bending_stiffness": 6.4e6, "pad": {"stiffness": 1e8}, "ballast": {"stiffness": 4e7}});
    quasi_static["model"]["track"] = track;
    let path = dir.path().join("quasi.json");
    std::fs::write(&path, quasi_static.to_string()).unwrap();
    let text = load_problem(&path).unwrap_err().to_string();
    assert!(
        text.contains("model.track.vertical") && text.contains("elastic normal contact"),
        "{text}"
    );
}

/// The exact Jacobian is filled through `jac`'s contiguous rows, columns or
/// elements, whichever its layout allows; the three paths must give the same
/// matrix to the last bit (the same sums in the same order).
#[test]
fn the_vehicle_jacobian_does_not_depend_on_the_matrix_layout() {
    for name in ["kerf-half-car-track", "bogie-conical"] {
        let problem = load(name);
        let system = problem.system.as_ref();
        let n = system.dimension();
        let mut parameters = problem.parameters.clone();
        parameters[system.parameter_index("V").unwrap()] = 50.0;
        let x: Vec<f64> = (0..n).map(|i| 1e-4 * (i as f64 + 1.0)).collect();
        let mut rows = vec![0.0; n * n];
        system.jacobian(
            0.0,
            &x,
            &parameters,
            faer::MatMut::from_row_major_slice_mut(&mut rows, n, n),
        );
        let mut columns = Mat::<f64>::zeros(n, n);
        system.jacobian(0.0, &x, &parameters, columns.as_mut());
        // Rows reversed (row stride -1): neither layout is contiguous.
        let mut reversed = Mat::<f64>::zeros(n, n);
        system.jacobian(0.0, &x, &parameters, reversed.as_mut().reverse_rows_mut());
        let mut nonzero = 0;
        for i in 0..n {
            for j in 0..n {
                let value = rows[i * n + j];
                assert!(value.is_finite(), "{name}: J[{i}][{j}] = {value}");
                nonzero += usize::from(value != 0.0);
                assert_eq!(
                    columns[(i, j)].to_bits(),
                    value.to_bits(),
                    "{name} column-major ({i}, {j})"
                );
                assert_eq!(
                    reversed[(n - 1 - i, j)].to_bits(),
                    value.to_bits(),
                    "{name} strided ({i}, {j})"
                );
            }
        }
        assert!(nonzero > 2 * n, "{name}: only {nonzero} non-zero entries");
    }
}

/// The vehicles' directional derivatives (the affine part's non-zeros and
/// the contact columns times the directions, without assembling `J`)
/// against the assembled Jacobian times the same directions, on every
/// vehicle with a structured Jacobian, at its initial state displaced
/// into the contact's non-linear range: equal to rounding (1e-12 of the
/// product's size), both being the same exact derivatives summed in
/// another order.
#[test]
fn vehicle_directional_derivatives_equal_the_jacobian_times_the_directions() {
    for name in [
        "wheelset",
        "wheelset-conical",
        "bogie-conical",
        "kerf-half-car",
        "kerf-half-car-no-spin",
    ] {
        let problem = load_problem(Path::new(&bundled(name))).unwrap();
        let system = problem.system.as_ref();
        let n = system.dimension();
        let bound = system.bind(&problem.parameters);
        let mut x = problem.initial_state.clone();
        for (i, name) in system.state_names().iter().enumerate() {
            if name.ends_with(".y") {
                x[i] += 2e-3;
            }
            if name.ends_with(".psi") {
                x[i] += 1e-3;
            }
        }
        let k = 3;
        let directions: Vec<f64> = (0..n * k)
            .map(|i| ((i * 7 + 3) % 13) as f64 / 6.0 - 1.0)
            .collect();
        let mut direct = vec![0.0; n * k];
        bound.jacobian_times(0.0, &x, &directions, k, &mut direct);
        let mut assembled = vec![0.0; n * k];
        bifur::system::jacobian_times_by_matrix(
            |jac| bound.jacobian(0.0, &x, jac),
            n,
            &directions,
            k,
            &mut assembled,
        );
        let size = assembled.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(size > 0.0);
        for (a, b) in direct.iter().zip(&assembled) {
            assert!(
                (a - b).abs() <= 1e-12 * size,
                "{name}: {a} against {b} (size {size})"
            );
        }
    }
}

#[test]
fn an_attachment_point_may_be_a_parameter_and_acts_as_the_number_would() {
    // Truth: an element's attachment point given by an expression of a
    // parameter is the same vehicle as the number written in: equal rates
    // and Jacobians to the last bit at random states (the same arithmetic),
    // on both sides of a mirrored element (the mirror negates y); and the
    // arm enters the yaw moment of the KERF frame's two steering springs as
    // 2 k b² ψ (hand calculation, eqs. 2.6–2.8 for longitudinal springs at
    // y = ±b; k = c_steering plus the series spring of the yaw damper,
    // eqs. 2.10–2.11, at rest): from b = 1.25 m to 1.0 m and ψ = 1 mrad the
    // frame's yaw acceleration changes by 2 k (1.25² − 1²) ψ / I_z, to 1e-9
    // relative (the elements are linear in the displacements).
    let dir = tempfile::tempdir().unwrap();
    let written = |b: f64| {
        let mut spec = bundled_spec("kerf-half-car");
        let steering = &mut spec["model"]["suspension"][8];
        assert_eq!(steering["name"], "yaw_damper");
        steering["at"][1] = serde_json::json!(b);
        steering["at2"][1] = serde_json::json!(b);
        spec
    };
    let mut spec = written(1.25);
    spec["parameters"]["arm"] = serde_json::json!(1.25);
    spec["model"]["suspension"][8]["at"][1] = serde_json::json!("arm");
    spec["model"]["suspension"][8]["at2"][1] = serde_json::json!("arm");
    let by_parameter = write_problem(dir.path(), "arm.json", &spec);
    let system = by_parameter.system.as_ref();
    let n = system.dimension();
    assert!(
        system.symmetry().is_some(),
        "the mirrored arm keeps the symmetry"
    );
    let arm = system.parameter_index("arm").unwrap();
    let mut rng = bifur::util::SplitMix64::new(11);
    for b in [1.25, 1.0] {
        let by_number = write_problem(dir.path(), "number.json", &written(b));
        let mut parameters = by_parameter.parameters.clone();
        parameters[arm] = b;
        for _ in 0..5 {
            let x: Vec<f64> = (0..n).map(|_| rng.uniform(-1e-3, 1e-3)).collect();
            let (mut f, mut g) = (vec![0.0; n], vec![0.0; n]);
            system.rhs(0.0, &x, &parameters, &mut f);
            by_number.system.rhs(0.0, &x, &by_number.parameters, &mut g);
            assert_eq!(f, g, "rates at b = {b}");
        }
        let (a, c) = (
            jacobian_at_rest(&by_parameter, &parameters),
            jacobian_at_rest(&by_number, &by_number.parameters),
        );
        assert_eq!(a, c, "Jacobians at b = {b}");
    }
    let mut x = vec![0.0; n];
    x[system.state_index("frame.psi").unwrap()] = 1e-3;
    let yaw = system.state_index("frame.psi_dot").unwrap();
    let acceleration = |b: f64| {
        let mut parameters = by_parameter.parameters.clone();
        parameters[arm] = b;
        let mut f = vec![0.0; n];
        system.rhs(0.0, &x, &parameters, &mut f);
        f[yaw]
    };
    // With the damper's node states at 0 its series spring (5 MN/m) acts
    // beside c_steering.
    let c = by_parameter.parameters[system.parameter_index("c_steering").unwrap()];
    let series = spec["model"]["suspension"][8]["series_stiffness"]["x"]
        .as_f64()
        .unwrap();
    let expected = 2.0 * (c + series) * (1.25f64.powi(2) - 1.0) * 1e-3 / 1100.0;
    let change = acceleration(1.0) - acceleration(1.25);
    assert!(
        (change / expected - 1.0).abs() < 1e-9,
        "yaw acceleration changes by {change} rad/s², by hand {expected}"
    );
    // An unknown name in a coordinate is refused naming it; a y given by an
    // expression on an unmirrored element could leave the centre plane at
    // other parameter values, so the symmetry is not declared.
    spec["model"]["suspension"][8]["at"][1] = serde_json::json!("arm_length");
    let path = dir.path().join("unknown.json");
    std::fs::write(&path, spec.to_string()).unwrap();
    let error = load_problem(&path).unwrap_err().to_string();
    assert!(
        error.contains("model.suspension[8].at[1]") && error.contains("unknown name 'arm_length'"),
        "{error}"
    );
    let mut spec = written(1.25);
    spec["parameters"]["arm"] = serde_json::json!(0.0);
    spec["model"]["suspension"][6]["at"][1] = serde_json::json!("arm");
    assert_eq!(spec["model"]["suspension"][6]["name"], "lateral_damper");
    let off_centre = write_problem(dir.path(), "off-centre.json", &spec);
    assert!(off_centre.system.symmetry().is_none());
}

#[test]
fn a_curvature_smoothing_that_is_not_a_positive_width_is_refused_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    for width in [-1e-3, 0.0] {
        let mut spec = bundled_spec("kerf-half-car");
        spec["model"]["contact"]["curvature_smoothing"] = serde_json::json!(width);
        let path = dir.path().join("smoothing.json");
        std::fs::write(&path, spec.to_string()).unwrap();
        let error = load_problem(&path).unwrap_err().to_string();
        assert!(
            error.contains("model.contact.curvature_smoothing") && error.contains("positive width"),
            "{error}"
        );
    }
}

/// The wheelset-conical problem with a car body of mass `mass` and pitch
/// inertia `pitch_inertia` (dofs z and chi) beside it on its own springs
/// to the track: four vertical springs `k_z` at x = ±a, y = ±1 m and two
/// longitudinal springs `k_x` at height h = −0.8 m (above the centre of
/// gravity, z down); with `linked`, a point mass linked to the body at
/// `[l, 0, 0]`.
fn pitching_car(linked: Option<(f64, f64)>) -> Problem {
    let text = std::fs::read_to_string(bundled("wheelset-conical")).unwrap();
    let mut file: serde_json::Value = serde_json::from_str(&text).unwrap();
    let model = &mut file["model"];
    model["bodies"]
        .as_array_mut()
        .unwrap()
        .push(serde_json::json!({
            "name": "car", "kind": "car_body", "mass": 1.2e4,
            "inertia": {"y": 9.0e4}, "dofs": ["z", "chi"]
        }));
    let springs = model["suspension"].as_array_mut().unwrap();
    for x in [4.0, -4.0] {
        springs.push(serde_json::json!({
            "name": format!("vertical_{}", if x > 0.0 { "front" } else { "rear" }),
            "between": ["car", "track"], "at": [x, 1.0, 0.0],
            "stiffness": {"z": 3.0e5}, "mirror": true
        }));
    }
    springs.push(serde_json::json!({
        "name": "traction", "between": ["car", "track"], "at": [0.0, 1.0, -0.8],
        "stiffness": {"x": 2.0e6}, "mirror": true
    }));
    if let Some((mass, l)) = linked {
        model["bodies"]
            .as_array_mut()
            .unwrap()
            .push(serde_json::json!({
                "name": "cab", "kind": "frame", "mass": mass, "inertia": {},
                "link": {"to": "car", "at": [l, 0.0, 0.0]}
            }));
    }
    problem_from_text(&file.to_string(), Path::new("pitch.json")).unwrap()
}

/// The car's two circular frequencies [rad/s], ascending: the eigenvalues
/// of the Jacobian at rest whose eigenvectors are not the wheelset's.
fn car_frequencies(problem: &Problem) -> Vec<f64> {
    let spectrum = eigenvalues(&jacobian_at_rest(problem, &problem.parameters)).unwrap();
    // The car is undamped: its eigenvalues are ±iω exactly; the wheelset's
    // have real parts of the creep damping.
    let mut omegas: Vec<f64> = spectrum
        .iter()
        .filter(|z| z[1] > 0.0 && z[0].abs() < 1e-9 * z[1])
        .map(|z| z[1])
        .collect();
    omegas.sort_by(f64::total_cmp);
    omegas
}

#[test]
fn a_pitching_car_body_has_the_bounce_and_pitch_frequencies_of_its_springs() {
    // Truth: for small angles a point r of the body moves by
    // (χ r_z, 0, −χ r_x), so the four vertical springs k_z at x = ±a give
    // bounce ω² = 4 k_z / m and pitch stiffness 4 k_z a², and the two
    // longitudinal springs k_x at height h add 2 k_x h²:
    // ω² = (4 k_z a² + 2 k_x h²) / I_y. The assembled Jacobian's
    // eigenvalues agree to rounding (1e-9 relative).
    let (m, iy, kz, kx, a, h): (f64, f64, f64, f64, f64, f64) =
        (1.2e4, 9.0e4, 3.0e5, 2.0e6, 4.0, 0.8);
    let problem = pitching_car(None);
    let names = problem.system.state_names();
    assert!(names.iter().any(|s| s == "car.chi") && names.iter().any(|s| s == "car.chi_dot"));
    let omegas = car_frequencies(&problem);
    let bounce = (4.0 * kz / m).sqrt();
    let pitch = ((4.0 * kz * a * a + 2.0 * kx * h * h) / iy).sqrt();
    let mut expected = [bounce, pitch];
    expected.sort_by(f64::total_cmp);
    assert_eq!(omegas.len(), 2, "{omegas:?}");
    for (got, want) in omegas.iter().zip(expected) {
        assert!((got / want - 1.0).abs() < 1e-9, "{got} against {want}");
    }
}

#[test]
fn a_body_linked_ahead_of_the_centre_loads_the_hosts_pitch() {
    // Truth: a point mass m_l linked at x = l moves vertically by z − χ l,
    // so the host's mass matrix over (z, χ) is
    // [[m + m_l, −m_l l], [−m_l l, I_y + m_l l²]] against the stiffness
    // diag(4 k_z, 4 k_z a² + 2 k_x h²): the frequencies solve
    // det(K − ω² M) = 0, a quadratic in ω² (1e-9 relative).
    let (m, iy, kz, kx, a, h): (f64, f64, f64, f64, f64, f64) =
        (1.2e4, 9.0e4, 3.0e5, 2.0e6, 4.0, 0.8);
    let (ml, l) = (800.0, 6.0);
    let problem = pitching_car(Some((ml, l)));
    let (m11, m12, m22) = (m + ml, -ml * l, iy + ml * l * l);
    let (k11, k22) = (4.0 * kz, 4.0 * kz * a * a + 2.0 * kx * h * h);
    // det = (k11 − w m11)(k22 − w m22) − w² m12² = 0.
    let (qa, qb, qc) = (m11 * m22 - m12 * m12, -(k11 * m22 + k22 * m11), k11 * k22);
    let root = (qb * qb - 4.0 * qa * qc).sqrt();
    let expected = [
        ((-qb - root) / (2.0 * qa)).sqrt(),
        ((-qb + root) / (2.0 * qa)).sqrt(),
    ];
    let omegas = car_frequencies(&problem);
    assert_eq!(omegas.len(), 2, "{omegas:?}");
    for (got, want) in omegas.iter().zip(expected) {
        assert!((got / want - 1.0).abs() < 1e-9, "{got} against {want}");
    }
}

#[test]
fn pitch_is_refused_for_a_wheelset_with_the_reason() {
    let text = std::fs::read_to_string(bundled("wheelset-conical")).unwrap();
    let mut file: serde_json::Value = serde_json::from_str(&text).unwrap();
    file["model"]["bodies"][0]["dofs"] = serde_json::json!(["y", "psi", "chi"]);
    let error = problem_from_text(&file.to_string(), Path::new("bad.json"))
        .expect_err("refused")
        .to_string();
    assert!(
        error.contains("model.bodies[0].dofs") && error.contains("spin perturbation theta"),
        "{error}"
    );
}

/// KERF's start with ws.y = `y` (and `extra` states given too) completed
/// by the problem's `complete_start`; the notes it printed.
fn seated_kerf(y: f64, extra: &[(&str, f64)]) -> (Problem, Vec<f64>, Vec<String>) {
    let problem = load("kerf-half-car");
    let system = problem.system.as_ref();
    let mut x = problem.initial_state.clone();
    let mut given = vec![false; x.len()];
    for (name, value) in [("ws.y", y)].iter().chain(extra) {
        let i = system.state_index(name).unwrap();
        x[i] = *value;
        given[i] = true;
    }
    let notes = system.complete_start(&problem.parameters, &mut x, &given);
    (problem, x, notes)
}

/// The wheel forces Q_r, Q_l [N] at state `x`.
fn wheel_loads(problem: &Problem, x: &[f64]) -> [f64; 2] {
    let system = problem.system.as_ref();
    let names = system.output_names();
    let mut out = vec![0.0; names.len()];
    system.outputs(0.0, x, &problem.parameters, &mut out);
    ["ws.Q_r", "ws.Q_l"].map(|n| out[names.iter().position(|s| s == n).unwrap()])
}

#[test]
fn a_start_displaced_on_the_tread_is_seated_with_its_load_balanced() {
    // Truth: seated, the wheelset's vertical and roll accelerations vanish
    // (Newton to 1e-7 m/s²), so its wheels carry its static axle load
    // 2 × 62.78 kN and the primary springs' force (the creep forces'
    // vertical parts aside: 1e-4),
    // and the mirror start at −y is the mirror image (z equal, φ opposite,
    // to 1e-12 m). Unseated (z = φ = 0 given) the same start is off by
    // the rigid contact position's rise (0.14 mm at 4 mm).
    let (problem, x, notes) = seated_kerf(0.004, &[]);
    let system = problem.system.as_ref();
    let [iz, iphi] = ["ws.z", "ws.phi"].map(|n| system.state_index(n).unwrap());
    assert!(
        notes.len() == 1 && notes[0].contains("balanced"),
        "{notes:?}"
    );
    let mut rates = vec![0.0; x.len()];
    system.rhs(0.0, &x, &problem.parameters, &mut rates);
    assert!(rates[iz + 1].abs() < 1e-6 && rates[iphi + 1].abs() < 1e-6);
    let [right, left] = wheel_loads(&problem, &x);
    // The wheelset rose against the primary springs (4 × 600 kN/m to the
    // frame, still at rest), which add their share.
    let carried = 9.81 * (1300.0 + 1500.0 + 10000.0) - 4.0 * 6.0e5 * x[iz];
    assert!(
        ((right + left) / carried - 1.0).abs() < 1e-4,
        "{right} + {left}"
    );
    assert!((x[iz] + 1.387e-4).abs() < 1e-6, "z = {}", x[iz]);
    let (_, mirror, _) = seated_kerf(-0.004, &[]);
    assert!((mirror[iz] - x[iz]).abs() < 1e-12 && (mirror[iphi] + x[iphi]).abs() < 1e-12);
}

#[test]
fn a_start_on_the_flange_is_put_on_the_rails_instead_of_into_them() {
    // At 7 mm the rigid contact position has risen 4.8 mm and rolled 6.4
    // mrad: a start with z = φ = 0 presses the flange 1 MN into the rail
    // (measured 1.08 MN). Seated it starts with both wheels touching and
    // no wheel above twice the static load; there is no balance (the
    // flange pushes the wheelset back), so it stays at the rigid position.
    let (problem, x, notes) = seated_kerf(0.007, &[]);
    assert!(notes[0].contains("rigid contact position"), "{notes:?}");
    let [right, left] = wheel_loads(&problem, &x);
    assert!(right > 0.0 && left > 0.0, "{right} {left}");
    assert!(right.max(left) < 2.0 * 62.78e3, "{right} {left}");
    let (problem, unseated, notes) = seated_kerf(0.007, &[("ws.z", 0.0), ("ws.phi", 0.0)]);
    assert!(notes.is_empty(), "{notes:?}");
    let [right, _] = wheel_loads(&problem, &unseated);
    assert!(right > 1e6, "{right}");
}

#[test]
fn simulate_seats_a_flange_start_given_by_x0_and_says_so() {
    // The command line's --x0 goes through the seating: the note names
    // the wheelset and its seat, and the first row of the series has the
    // rigid contact position's z (−4.80 mm at 7 mm, the table's rise)
    // rather than 0.
    let dir = tempfile::tempdir().unwrap();
    let out = common::bifur(
        dir.path(),
        &[
            "simulate",
            "kerf-half-car",
            "--set",
            "V=60",
            "--x0",
            "ws.y=0.007",
            "--t-end",
            "0.01",
            "--dt",
            "0.005",
            "--columns",
            "ws.z",
            "-o",
            "seat.json",
        ],
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("ws: seated on the rails at y = 7.000 mm"),
        "{stderr}"
    );
    let series = common::read(dir.path(), "seat.json");
    let z = series["rows"][0][1].as_f64().unwrap();
    assert!((z + 4.8019e-3).abs() < 1e-6, "{z}");
}

/// The KERF half car on rigid track, as an ODE without its declared kinks.
struct WithoutKinks<'a>(bifur::ode::SystemOde<'a>);
impl bifur::ode::OdeFunction for WithoutKinks<'_> {
    fn dimension(&self) -> usize {
        self.0.dimension()
    }
    fn eval(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        self.0.eval(t, x, dx)
    }
}

/// The largest |x_i| over the accepted steps of an integration.
struct Amplitudes(Vec<f64>);
impl bifur::ode::StepObserver for Amplitudes {
    fn on_step(&mut self, step: &bifur::ode::Step<'_>) -> bifur::ode::Control {
        for (a, x) in self.0.iter_mut().zip(step.x_new) {
            *a = a.max(x.abs());
        }
        bifur::ode::Control::Continue
    }
}

/// The KERF half car declares the kinks of its contact (the table's rows
/// and where the ellipse's a/b passes a row of Kalker's table), mirrored
/// for the left wheel, in ws.y; landing steps on them leaves the motion as
/// it was at fewer evaluations. One second at 50 m/s from ws.y = 1 mm at
/// rtol 1e-10, with and without the declaration, against a run at rtol
/// 1e-13: every state within 1e-7 of its amplitude over the run (the
/// global error of a one-second run at this tolerance: measured up to
/// 2.9e-8 without landing, 1.9e-8 with it), with at least a quarter
/// fewer evaluations (1.4–1.9× fewer measured on KERF runs,
/// docs/performance.md).
#[test]
fn landing_steps_on_the_contacts_kinks_keeps_the_motion_at_fewer_evaluations() {
    use bifur::ode::{Integrator, IntegratorParams, OdeFunction, SystemOde};
    let problem = load("kerf-half-car");
    let system = problem.system.as_ref();
    let n = system.dimension();
    let y = system.state_index("ws.y").unwrap();
    let sets = system.breakpoints();
    assert_eq!(sets.len(), 1);
    assert_eq!(sets[0].coordinate, vec![(y, 1.0)]);
    let values = &sets[0].values;
    // The 1200 rows (±12 mm in 0.02 mm, half a step off the centre: they
    // mirror onto each other) and the Kalker crossings off the rows.
    let off_rows = values
        .iter()
        .filter(|v| ((*v / 2e-5 - 0.5).round() - (*v / 2e-5 - 0.5)).abs() > 1e-6)
        .count();
    assert!(
        values.len() >= 1200 && off_rows >= 2,
        "{} kinks, {off_rows} off the rows",
        values.len()
    );
    for v in values {
        let mirrored = values.partition_point(|w| *w < -v - 1e-15);
        assert!((values[mirrored] + v).abs() <= 1e-15, "no mirror of {v}");
    }
    let mut parameters = problem.parameters.clone();
    parameters[system.parameter_index("V").unwrap()] = 50.0;
    let mut x0 = vec![0.0; n];
    x0[y] = 1e-3;
    let run = |ode: &dyn OdeFunction, rtol: f64| {
        let params = IntegratorParams {
            rtol,
            atol: rtol * 1e-2,
            ..Default::default()
        };
        let mut integrator = Integrator::new(params, n).unwrap();
        let mut amplitudes = Amplitudes(vec![0.0; n]);
        let outcome = integrator
            .integrate(ode, 0.0, &x0, 1.0, &mut amplitudes)
            .unwrap();
        (outcome, amplitudes.0)
    };
    let (reference, amplitudes) = run(&WithoutKinks(SystemOde::new(system, &parameters)), 1e-13);
    let (landed, _) = run(&SystemOde::new(system, &parameters), 1e-10);
    let (plain, _) = run(&WithoutKinks(SystemOde::new(system, &parameters)), 1e-10);
    for (i, name) in system.state_names().iter().enumerate() {
        for (label, run) in [("landed", &landed), ("plain", &plain)] {
            let error = (run.x[i] - reference.x[i]).abs() / amplitudes[i];
            assert!(error <= 1e-7, "{label} {name}: {error:e} of its amplitude");
        }
    }
    assert!(landed.stats.breakpoint_landings > 0);
    assert!(
        4 * landed.stats.rhs_evaluations < 3 * plain.stats.rhs_evaluations,
        "plain {:?} against landed {:?}",
        plain.stats,
        landed.stats
    );
}
