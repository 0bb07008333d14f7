//! Vehicles in curves (thesis §2.5): the steady curving of a linear
//! wheelset against its equations solved by hand, the frame kinematics of
//! a bogie against the chord geometry, the mirror between right- and
//! left-hand curves, a steady curve against the same curve as a layout,
//! the lateral balance of the KERF half car on the moving track, and
//! malformed curve descriptions.

use crate::common;
use common::{bundled_spec, write_problem};

use bifur::linalg::solve;
use bifur::models::load_problem;
use bifur::problem::Problem;
use faer::Mat;
use serde_json::json;

/// Gravity as the model uses it [m/s²].
const G: f64 = 9.81;

fn rates(problem: &Problem, x: &[f64], p: &[f64]) -> Vec<f64> {
    let mut f = vec![0.0; x.len()];
    problem.system.rhs(0.0, x, p, &mut f);
    f
}

/// Newton's method on f(x) = 0 from `x` with the system's Jacobian, to
/// rates below `tolerance`.
fn equilibrium(problem: &Problem, p: &[f64], mut x: Vec<f64>, tolerance: f64) -> Vec<f64> {
    let system = problem.system.as_ref();
    let n = system.dimension();
    for _ in 0..100 {
        let f = rates(problem, &x, p);
        assert!(f.iter().all(|v| v.is_finite()), "rates {f:?} at {x:?}");
        if f.iter().all(|v| v.abs() < tolerance) {
            return x;
        }
        let mut jac = vec![0.0; n * n];
        system.jacobian(
            0.0,
            &x,
            p,
            faer::MatMut::from_row_major_slice_mut(&mut jac, n, n),
        );
        let a = Mat::from_fn(n, n, |i, j| jac[i * n + j]);
        let step = solve(&a, &f).expect("regular Jacobian");
        // Damped: no displacement or rotation moves more than 5 mm (mrad)
        // per step, so the first steps from rest do not leave the table.
        let largest = (0..n)
            .filter(|&i| {
                let name = &system.state_names()[i];
                [".y", ".z", ".phi", ".psi"]
                    .iter()
                    .any(|end| name.ends_with(end))
            })
            .fold(0.0_f64, |m, i| m.max(step[i].abs()));
        let scale = (5e-3 / largest).min(1.0);
        for i in 0..n {
            x[i] -= scale * step[i];
        }
    }
    panic!("Newton did not converge");
}

/// `problems/wheelset-conical.json` made linear (no saturation, no flange)
/// in a steady curve.
fn linear_wheelset_in_curve(dir: &std::path::Path, radius: f64, cant: f64) -> Problem {
    let mut spec = bundled_spec("wheelset-conical");
    let contact = spec["model"]["contact"].as_object_mut().unwrap();
    contact.remove("saturation");
    contact.remove("flange");
    spec["model"]["curve"] = json!({"radius": radius, "cant": cant});
    write_problem(dir, "curving.json", &spec)
}

#[test]
fn steady_curving_of_a_linear_wheelset_matches_the_hand_solution() {
    // Truth: at rest in a steady curve (κ = 1/R, cant angle β) the
    // creepages of eqs. 3.14–3.15 are ξx,r = −λy/r0 − a0κ = −ξx,l and
    // ξy = −ψ(1 ∓ a0κ), so the linear wheelset's balance is two linear
    // equations, written out here from the problem's numbers:
    //   −2 k_y y + 2 f22 ψ + m (g sin β − V²κ cos β) = 0,
    //   −2 k_x b² ψ − 2 a0 f11 (λ y / r0 + a0 κ) = 0.
    // The model is linear, so Newton's method on its finite-difference
    // Jacobian converges to the exact equilibrium (each step cuts the
    // residual by the Jacobian's relative error), and the two agree to
    // rounding: 1e-9 relative.
    let dir = tempfile::tempdir().unwrap();
    let (m, r0, a0, b, f11, f22) = (1500.0, 0.46, 0.75, 1.0, 9.31e6, 8.68e6);
    for (radius, cant, v) in [
        (600.0, 0.1, 30.0),
        (-300.0, -0.05, 15.0),
        (2000.0, 0.0, 50.0),
    ] {
        let problem = linear_wheelset_in_curve(dir.path(), radius, cant);
        let system = problem.system.as_ref();
        assert!(system.symmetry().is_none(), "a curve has no mirror");
        assert!(system.is_autonomous());
        let mut p = problem.parameters.clone();
        p[system.parameter_index("V").unwrap()] = v;
        let value = |name: &str| p[system.parameter_index(name).unwrap()];
        let (k_x, k_y, lambda) = (value("k_x"), value("k_y"), value("lambda"));
        let kappa = 1.0 / radius;
        let beta = (cant / 1.5_f64).asin();
        let lateral = m * (G * beta.sin() - v * v * kappa * beta.cos());
        let hand = Mat::from_fn(2, 2, |i, j| {
            [
                [-2.0 * k_y, 2.0 * f22],
                [-2.0 * a0 * f11 * lambda / r0, -2.0 * k_x * b * b],
            ][i][j]
        });
        let expected = solve(&hand, &[-lateral, 2.0 * a0 * a0 * f11 * kappa]).unwrap();

        let n = system.dimension();
        let x = equilibrium(&problem, &p, vec![0.0; n], 1e-10);
        let (y, psi) = (
            x[system.state_index("ws.y").unwrap()],
            x[system.state_index("ws.psi").unwrap()],
        );
        assert!(
            (y - expected[0]).abs() < 1e-9 * expected[0].abs(),
            "R = {radius}: y {y} vs {}",
            expected[0]
        );
        assert!(
            (psi - expected[1]).abs() < 1e-9 * expected[1].abs(),
            "R = {radius}: psi {psi} vs {}",
            expected[1]
        );
        // The wheelset moves outwards (left in a right-hand curve).
        assert!(y * radius < 0.0, "R = {radius}: y = {y}");
    }
}

/// A bogie frame with two wheelsets at x = ±1.25 m, each held by a
/// lateral spring at its centre and two longitudinal springs at y = ±1 m;
/// no creep (f11 = f22 = 0), so only the suspension and the curve act.
fn bogie_in_curve(dir: &std::path::Path, curve: serde_json::Value) -> Problem {
    let spec = json!({
        "format": "bifur.problem/1",
        "name": "bogie-curve",
        "model": {
            "kind": "railway",
            "speed": "V",
            "bodies": [
                {"name": "ws1", "kind": "wheelset", "x": 1.25, "mass": 1500, "inertia": {"z": 800}},
                {"name": "ws2", "kind": "wheelset", "x": -1.25, "mass": 1500, "inertia": {"z": 800}},
                {"name": "frame", "kind": "frame", "mass": 2000, "inertia": {"z": 1500}}
            ],
            "suspension": [
                {"name": "lateral1", "between": ["frame", "ws1"], "at": [1.25, 0.0, 0.0], "at2": [0.0, 0.0, 0.0], "stiffness": {"y": 3e6}},
                {"name": "lateral2", "between": ["frame", "ws2"], "at": [-1.25, 0.0, 0.0], "at2": [0.0, 0.0, 0.0], "stiffness": {"y": 3e6}},
                {"name": "long1", "between": ["frame", "ws1"], "at": [1.25, 1.0, 0.0], "at2": [0.0, 1.0, 0.0], "stiffness": {"x": 5e6}, "mirror": true},
                {"name": "long2", "between": ["frame", "ws2"], "at": [-1.25, 1.0, 0.0], "at2": [0.0, 1.0, 0.0], "stiffness": {"x": 5e6}, "mirror": true},
                {"name": "secondary", "between": ["frame", "track"], "at": [0.0, 1.0, 0.0], "stiffness": {"y": 2e5}, "mirror": true}
            ],
            "contact": {"kind": "conical", "conicity": 0.1, "rolling_radius": 0.46, "half_gauge": 0.75, "f11": 0.0, "f22": 0.0},
            "curve": curve
        },
        "parameters": {"V": 20.0}
    });
    write_problem(dir, "bogie-curve.json", &spec)
}

#[test]
fn bogie_frames_in_a_curve_follow_the_chord_geometry() {
    // Truth, from the geometry of a circle of curvature κ: at rest, a
    // wheelset a distance s ahead of the frame's centre sits κ s²/2 to the
    // inside of the frame's centre line and is turned by κ s. So each lateral
    // spring pulls the frame inwards by k_y κ s²/2 and the wheelset
    // outwards; each pair of longitudinal springs (k_x at ±1 m) turns its
    // wheelset back by −2 k_x κ s and the frame by +2 k_x κ s (cancelling
    // between s = ±1.25 m); the curve adds −m V²κ to every body. Every
    // term is a product of the problem's numbers: 1e-12 relative is rounding.
    let dir = tempfile::tempdir().unwrap();
    let (radius, v, s) = (400.0, 20.0, 1.25);
    let kappa = 1.0 / radius;
    let problem = bogie_in_curve(dir.path(), json!({"radius": radius}));
    let system = problem.system.as_ref();
    let n = system.dimension();
    let f = rates(&problem, &vec![0.0; n], &problem.parameters);
    let rate = |name: &str| f[system.state_index(name).unwrap()];
    let (k_y, k_x) = (3e6, 5e6);
    let close = |got: f64, want: f64, what: &str| {
        assert!(
            (got - want).abs() <= 1e-12 * want.abs().max(1.0),
            "{what}: {got} vs {want}"
        );
    };
    close(
        rate("frame.y_dot"),
        (2.0 * k_y * kappa * s * s / 2.0 - 2000.0 * v * v * kappa) / 2000.0,
        "frame lateral",
    );
    close(rate("frame.psi_dot"), 0.0, "frame yaw");
    for ws in ["ws1", "ws2"] {
        let sign = if ws == "ws1" { 1.0 } else { -1.0 };
        close(
            rate(&format!("{ws}.y_dot")),
            (-k_y * kappa * s * s / 2.0 - 1500.0 * v * v * kappa) / 1500.0,
            &format!("{ws} lateral"),
        );
        close(
            rate(&format!("{ws}.psi_dot")),
            -2.0 * k_x * kappa * sign * s / 800.0,
            &format!("{ws} yaw"),
        );
    }
    // Without body positions the same bogie is refused in a curve, naming
    // the element and the field to give.
    let mut spec: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("bogie-curve.json")).unwrap(),
    )
    .unwrap();
    spec["model"]["bodies"][0]
        .as_object_mut()
        .unwrap()
        .remove("x");
    let path = dir.path().join("no-x.json");
    std::fs::write(&path, spec.to_string()).unwrap();
    let error = load_problem(&path).unwrap_err().to_string();
    assert!(
        error.contains("lateral1") && error.contains("model.bodies[].x"),
        "{error}"
    );
}

#[test]
fn a_left_hand_curve_is_the_mirror_of_the_right_hand_one() {
    // Truth: mirroring y turns a right-hand curve with the left rail raised
    // into a left-hand curve with the right rail raised, so with S the
    // straight track's mirror, f_left(S x) = S f_right(x) — on the KERF half
    // car's real profiles, elastic contact, spin and series dampers. The
    // two sides' evaluations differ only in rounding: 1e-9 of the rate plus
    // 1e-9 of the largest rate.
    let dir = tempfile::tempdir().unwrap();
    let mut spec = bundled_spec("kerf-half-car");
    let straight = write_problem(dir.path(), "straight.json", &spec);
    let mirror = straight
        .system
        .symmetry()
        .expect("straight KERF is symmetric")
        .clone();
    spec["model"]["curve"] = json!({"radius": 500.0, "cant": 0.15});
    let right = write_problem(dir.path(), "right.json", &spec);
    spec["model"]["curve"] = json!({"radius": -500.0, "cant": -0.15});
    let left = write_problem(dir.path(), "left.json", &spec);
    let n = right.system.dimension();
    let mut rng = bifur::util::SplitMix64::new(7);
    let mut p = right.parameters.clone();
    p[right.system.parameter_index("V").unwrap()] = 30.0;
    for _ in 0..20 {
        let x: Vec<f64> = (0..n).map(|_| rng.uniform(-1e-3, 1e-3)).collect();
        let f = rates(&right, &x, &p);
        let g = rates(&left, &mirror.applied(&x), &p);
        let expected = mirror.applied(&f);
        let scale = f.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        for i in 0..n {
            assert!(
                (g[i] - expected[i]).abs() <= 1e-9 * (expected[i].abs() + scale),
                "state {i}: {} vs {}",
                g[i],
                expected[i]
            );
        }
    }
}

#[test]
fn a_steady_curve_is_a_long_circle_of_a_layout() {
    // Truth: deep inside a long circular section of a layout, every body
    // sees what the steady curve gives (same curvature and cant, no rates).
    // Same formulas but different routes (the layout integrates the heading
    // section by section), so 1e-9 of the rates' scale. The layout makes the
    // system time-dependent, the steady curve does not.
    let dir = tempfile::tempdir().unwrap();
    let steady = bogie_in_curve(dir.path(), json!({"radius": 350.0, "cant": 0.08}));
    let layout = bogie_in_curve(
        dir.path(),
        json!({"sections": [{"length": 100.0}, {"length": 40.0, "transition": true},
                            {"length": 500.0, "radius": 350.0, "cant": 0.08}],
               "start": 300.0}),
    );
    assert!(steady.system.is_autonomous() && !layout.system.is_autonomous());
    let n = steady.system.dimension();
    let mut rng = bifur::util::SplitMix64::new(11);
    for _ in 0..10 {
        let x: Vec<f64> = (0..n).map(|_| rng.uniform(-2e-3, 2e-3)).collect();
        let f = rates(&steady, &x, &steady.parameters);
        let mut g = vec![0.0; n];
        layout.system.rhs(2.0, &x, &layout.parameters, &mut g);
        let scale = f.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        for i in 0..n {
            assert!(
                (f[i] - g[i]).abs() <= 1e-9 * scale,
                "state {i}: {} vs {}",
                f[i],
                g[i]
            );
        }
    }
}

#[test]
fn the_track_carries_the_kerf_half_cars_curving_load() {
    // Truth: conservation of momentum. At the steady-curving equilibrium of
    // the KERF half car on the moving track, the suspension and contact
    // forces are internal (all bodies sit at x = 0, in one frame), so the
    // ground's springs under the track bodies carry the whole curve load:
    //   Σ k_y y_track = Σ m (g sin β − V²κ cos β),
    //   Σ k_z z_track = Σ m (g cos β + V²κ sin β − g).
    // Newton converges to rates below 1e-10, whose forces are below 1e-6 N
    // against loads of kN: 1e-8 relative.
    let dir = tempfile::tempdir().unwrap();
    let mut spec = bundled_spec("kerf-half-car-track");
    let (radius, cant, v) = (500.0, 0.15, 30.0);
    spec["model"]["curve"] = json!({"radius": radius, "cant": cant});
    spec["parameters"]["V"] = json!(v);
    let problem = write_problem(dir.path(), "curve.json", &spec);
    let system = problem.system.as_ref();
    let x = equilibrium(
        &problem,
        &problem.parameters,
        vec![0.0; system.dimension()],
        1e-10,
    );
    let track = &spec["model"]["track"];
    let (k_y, k_z) = (
        track["stiffness"]["y"].as_f64().unwrap(),
        track["stiffness"]["z"].as_f64().unwrap(),
    );
    let masses: f64 = spec["model"]["bodies"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b["mass"].as_f64().unwrap())
        .sum();
    let beta = (cant / 1.5_f64).asin();
    let kappa = 1.0 / radius;
    let lateral = masses * (G * beta.sin() - v * v * kappa * beta.cos());
    let vertical = masses * (G * beta.cos() + v * v * kappa * beta.sin() - G);
    let at = |name: &str| x[system.state_index(name).unwrap()];
    let carried_y = k_y * at("ws_track.y");
    let carried_z = k_z * at("ws_track.z");
    assert!(
        (carried_y - lateral).abs() < 1e-8 * lateral.abs(),
        "lateral: {carried_y} N vs {lateral} N"
    );
    assert!(
        (carried_z - vertical).abs() < 1e-8 * vertical.abs(),
        "vertical: {carried_z} N vs {vertical} N"
    );
    // Cant deficiency (V²/R above g sin β): the wheelset moves outwards
    // (left, y < 0) towards its outer flange.
    assert!(at("ws.y") < 0.0, "ws.y = {}", at("ws.y"));
}

#[test]
fn malformed_curves_are_refused_naming_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (json!({"radius": 0.0}), "model.curve.radius"),
        (json!({"radius": 500.0, "cant": 2.0}), "model.curve.cant"),
        (
            json!({"radius": 500.0, "sections": [{"length": 10.0}]}),
            "not both",
        ),
        (json!({}), "model.curve"),
        (json!({"radius": 500.0, "start": 10.0}), "model.curve.start"),
        (
            json!({"sections": [{"length": 10.0}, {"length": 20.0, "transition": true}]}),
            "model.curve.sections[1]",
        ),
        (
            json!({"sections": [{"length": -5.0}]}),
            "model.curve.sections",
        ),
        (
            json!({"sections": [{"length": 5.0, "radius": 0.0}]}),
            "model.curve.sections[0].radius",
        ),
        (
            json!({"sections": [{"length": 5.0, "transition": true, "radius": 300.0}]}),
            "model.curve.sections[0]",
        ),
        (
            json!({"radius": 500.0, "cant_base": 0.0}),
            "model.curve.cant_base",
        ),
    ];
    for (curve, field) in cases {
        let mut spec = bundled_spec("wheelset-conical");
        spec["model"]["curve"] = curve.clone();
        let path = dir.path().join("bad.json");
        std::fs::write(&path, spec.to_string()).unwrap();
        let error = load_problem(&path).unwrap_err().to_string();
        assert!(error.contains(field), "{curve}: {error}");
    }
}

#[test]
fn eq_starts_from_the_settled_quasi_static_position_in_a_curve() {
    // `bifur eq --t-transient` integrates to the quasi-static curving
    // position and starts there; its first point must be the equilibrium
    // that damped Newton's method finds from rest (a different route to
    // the same root: 1e-9 m, against positions of millimetres). Without a
    // positive time the option is refused.
    let dir = tempfile::tempdir().unwrap();
    let problem_file = common::bundled("kerf-half-car-curve");
    let eq = |extra: &[&str]| -> std::process::Output {
        let mut args = vec![
            "eq",
            problem_file.as_str(),
            "--par",
            "R",
            "--range",
            "400:600",
        ];
        args.extend_from_slice(extra);
        common::bifur(dir.path(), &args)
    };
    let settled = eq(&["--max-points", "3", "--t-transient", "5", "-o", "eq.json"]);
    let out = String::from_utf8_lossy(&settled.stdout);
    assert!(
        settled.status.success(),
        "{}",
        String::from_utf8_lossy(&settled.stderr)
    );
    assert!(out.contains("equilibria written"), "{out}");
    let branch = common::read(dir.path(), "eq.json");
    let first = &branch["points"][0];
    assert_eq!(first["par"].as_f64().unwrap(), 500.0);
    let problem = load_problem(std::path::Path::new(&common::bundled(
        "kerf-half-car-curve",
    )))
    .unwrap();
    let n = problem.system.dimension();
    let newton = equilibrium(&problem, &problem.parameters, vec![0.0; n], 1e-10);
    for (i, name) in problem.system.state_names().iter().enumerate() {
        let from_eq = first["state"][i].as_f64().unwrap();
        assert!(
            (from_eq - newton[i]).abs() < 1e-9,
            "{name}: {from_eq} vs {}",
            newton[i]
        );
    }
    let refused = eq(&["--t-transient", "0"]);
    let text = String::from_utf8_lossy(&refused.stderr);
    assert!(
        !refused.status.success() && text.contains("--t-transient"),
        "{text}"
    );
}

/// A frame with a wheelset 1 m ahead and a rod linked to the frame at
/// (1.0, 0.5, 0.1) m; the spring `between` joins the wheelset to `other`
/// at `at2`, in a steady curve of 300 m.
fn linked_in_curve(dir: &std::path::Path, other: &str, at2: [f64; 3]) -> Problem {
    let spec = json!({
        "format": "bifur.problem/1",
        "name": "linked-curve",
        "model": {
            "kind": "railway",
            "speed": "V",
            "bodies": [
                {"name": "ws", "kind": "wheelset", "x": 1.0, "mass": 1500, "inertia": {"z": 800}},
                {"name": "frame", "kind": "frame", "mass": 2000, "inertia": {"x": 900, "z": 1500},
                 "dofs": ["y", "phi", "psi"]},
                {"name": "rod", "kind": "frame", "mass": 80, "inertia": {"x": 2, "z": 3},
                 "link": {"to": "frame", "at": [1.0, 0.5, 0.1]}}
            ],
            "suspension": [
                {"name": "guide", "between": ["ws", other], "at": [0.0, 0.5, 0.1], "at2": at2,
                 "stiffness": {"x": 4e6, "y": 2e6, "z": 1e6}, "damping": {"x": 3e4, "y": 2e4}},
                {"name": "secondary", "between": ["frame", "track"], "at": [0.0, 1.0, -0.3],
                 "stiffness": {"x": 1e5, "y": 2e5}, "mirror": true}
            ],
            "contact": {"kind": "conical", "conicity": 0.1, "rolling_radius": 0.46,
                        "half_gauge": 0.75, "f11": 9.31e6, "f22": 8.68e6},
            "curve": {"radius": 300.0, "cant": 0.05}
        },
        "parameters": {"V": 20.0}
    });
    write_problem(dir, &format!("linked-{other}.json"), &spec)
}

#[test]
fn a_spring_on_a_linked_body_in_a_curve_acts_as_on_its_host() {
    // Truth: a rod without rotations of its own is carried rigidly by its
    // host's link point, so a spring attached at the rod's centre acts as
    // the same spring attached to the host at the link point — also in a
    // curve, where the spring spans two track frames (the wheelset's 1 m
    // ahead of the frame's). Same arithmetic up to the order of sums: 1e-12
    // of the largest rate, at random states.
    let dir = tempfile::tempdir().unwrap();
    let on_rod = linked_in_curve(dir.path(), "rod", [0.0, 0.0, 0.0]);
    let on_frame = linked_in_curve(dir.path(), "frame", [1.0, 0.5, 0.1]);
    let n = on_rod.system.dimension();
    assert_eq!(on_rod.system.state_names(), on_frame.system.state_names());
    let mut rng = bifur::util::SplitMix64::new(3);
    for _ in 0..10 {
        let x: Vec<f64> = (0..n).map(|_| rng.uniform(-2e-3, 2e-3)).collect();
        let f = rates(&on_rod, &x, &on_rod.parameters);
        let g = rates(&on_frame, &x, &on_frame.parameters);
        let scale = f.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        for i in 0..n {
            assert!(
                (f[i] - g[i]).abs() <= 1e-12 * scale,
                "state {i}: {} vs {}",
                f[i],
                g[i]
            );
        }
    }
}
