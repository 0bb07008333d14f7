//! The two-car test train of thesis chapter 8 (problems/two-car-test-vehicle*.json):
//! its 121 equations and symmetry, the mechanical steering's gear and its
//! moments worked out by hand (eq. 8.1), the variants, and the
//! per-wheelset wheel load it needs.

use crate::common;
use common::{bundled, bundled_spec, numbers, succeed, write_problem};

use bifur::models::load_problem;
use bifur::problem::Problem;
use std::path::Path;

fn load(name: &str) -> Problem {
    load_problem(Path::new(&bundled(name))).unwrap()
}

fn rates(problem: &Problem, x: &[f64], parameters: &[f64]) -> Vec<f64> {
    let system = problem.system.as_ref();
    let mut f = vec![0.0; system.dimension()];
    system.rhs(0.0, x, parameters, &mut f);
    f
}

#[test]
fn the_train_has_the_thesis_121_equations_rests_in_its_static_equilibrium_and_is_symmetric() {
    // Thesis §8.1: "a system of 121 first order nonlinear differential
    // equations" on rigid track. Ours: 7 wheelsets × 9 (y, z, φ, ψ with
    // rates, ϑ), 4 frames × 8, 2 cars × 8, the coupling rod 4, the angle
    // rods 2 × 2, the KERF yaw dampers' series nodes 2.
    let problem = load("two-car-test-vehicle");
    let system = problem.system.as_ref();
    let n = system.dimension();
    assert_eq!(n, 121);
    let names = system.state_names();
    let count = |prefix: &str| names.iter().filter(|s| s.starts_with(prefix)).count();
    for ws in 1..=7 {
        assert_eq!(count(&format!("ws{ws}.")), 9, "ws{ws}");
    }
    for body in ["kerf.", "bogie2.", "bogie3.", "bogie4.", "car1.", "car2."] {
        assert_eq!(count(body), 8, "{body}");
    }
    assert_eq!(count("steering_rod."), 4);
    assert_eq!(count("angle_rod_"), 4);
    assert_eq!(count("kerf_yaw_damper_"), 2);
    // At rest on straight track every rate vanishes without creep (μ → 0):
    // displacements are from the static equilibrium, each wheelset carrying
    // its own static load. With creep the spin creep forces' vertical
    // components (opposite lateral spin forces on wheels tilted by ±δ0) push
    // each wheelset down by tens of newtons (75 N on ws1, 0.058 m/s²; the
    // half car's equilibrium sits 3e-8 m below rest for that reason), and
    // nothing else moves.
    let mut frictionless = problem.parameters.clone();
    frictionless[system.parameter_index("mu").unwrap()] = 1e-300;
    let f = rates(&problem, &vec![0.0; n], &frictionless);
    for (name, rate) in names.iter().zip(&f) {
        assert!(rate.abs() < 1e-9, "{name} without creep: {rate}");
    }
    let f = rates(&problem, &vec![0.0; n], &problem.parameters);
    for (name, rate) in names.iter().zip(&f) {
        let bound = if name.ends_with(".z_dot") { 0.1 } else { 1e-9 };
        assert!(rate.abs() < bound, "{name}: {rate}");
    }
    // f(S x) = S f(x) on random states of ±2 mm and ±2 mrad (1e-9 relative
    // to the largest rate, as for the half car).
    let s = system.symmetry().expect("a symmetric train");
    let mut rng = bifur::util::SplitMix64::new(11);
    for _ in 0..10 {
        let x: Vec<f64> = (0..n).map(|_| rng.uniform(-0.002, 0.002)).collect();
        let f = rates(&problem, &x, &problem.parameters);
        let g = rates(&problem, &s.applied(&x), &problem.parameters);
        let expected = s.applied(&f);
        let scale = f.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        for i in 0..n {
            assert!(
                (g[i] - expected[i]).abs() <= 1e-9 * scale,
                "{}: {} vs {}",
                names[i],
                g[i],
                expected[i]
            );
        }
    }
}

/// The state of the train kinked at the coupler as in a right-hand curve:
/// car1 straight, car2 turned by −ε (so car1 is turned right by ε against
/// it) and shifted so that the coupler points meet; the coupling rod and the
/// angle rods where the gear puts them with every rod spring unstretched,
/// worked out by hand from the positions in scripts/two_car_problem.py;
/// the KERF frame turned by `kerf_yaw`.
fn kinked_train(problem: &Problem, epsilon: f64, kerf_yaw: f64) -> Vec<f64> {
    let system = problem.system.as_ref();
    let mut x = vec![0.0; system.dimension()];
    let mut set = |name: &str, value: f64| x[system.state_index(name).unwrap()] = value;
    // Coupler 10.5 m behind car1's centre and 10.5 m ahead of car2's.
    set("car2.psi", -epsilon);
    set("car2.y", 10.5 * epsilon);
    // The rod is held at x = 0 by car1 (at rest) and at x = −11 m by car2,
    // whose point there is 10 m ahead of its centre: 10.5 ε − 10 ε.
    let rod_yaw = (0.0 - 0.5 * epsilon) / (0.0 - (-11.0));
    set("steering_rod.psi", rod_yaw);
    set("steering_rod.y", -1.5 * rod_yaw); // its centre at x = −1.5 m
                                           // The angle rods' input arm (0.3 m behind their pivots at x = 8.5 m)
                                           // follows the rod's lateral motion at x = 8.2 m.
    let angle_yaw = 8.2 * rod_yaw / -0.3;
    set("angle_rod_r.psi", angle_yaw);
    set("angle_rod_l.psi", angle_yaw);
    set("kerf.psi", kerf_yaw);
    x
}

/// The KERF frame's yaw at which the steering springs are unstretched, per
/// radian of the cars' relative yaw: the angle rods' output arm (0.35 m)
/// moves its end 0.35 ψ_a along x, which the frame's point 1.25 m off the
/// centre line matches by turning.
fn steered_yaw_per_relative_yaw() -> f64 {
    let rod_yaw = -0.5 / 11.0;
    let angle_yaw = 8.2 * rod_yaw / -0.3;
    0.35 * angle_yaw / 1.25
}

#[test]
fn the_steering_turns_the_kerf_bogie_radially_with_the_cars_relative_yaw() {
    // Thesis §8.1 (fig. 8.2): the cars' relative yaw turns the coupling rod,
    // which turns the angle rods, which push the bogie through c_steering.
    // Radial steering of a bogie 7 m ahead of a car whose neighbour's centre
    // is 21 m behind would turn it by 7/21 = 1/3 of the relative yaw; our
    // gear gives 0.348. At that bogie yaw every steering and rod spring is
    // unstretched, so no rate depends on c_steering (to rounding); with the
    // bogie straight the springs turn it to the right (positive ψ) with the
    // moment 2 c (0.35 ψ_a)(1.25) of the two springs, to 1e-9 relative (the
    // elements are linear in the displacements).
    let problem = load("two-car-test-vehicle");
    let system = problem.system.as_ref();
    let c = system.parameter_index("c_steering").unwrap();
    let (mut soft, mut stiff) = (problem.parameters.clone(), problem.parameters.clone());
    soft[c] = 3.0e5;
    stiff[c] = 1.0e6;
    let epsilon = 1e-3;
    let gear = steered_yaw_per_relative_yaw();
    assert!((gear - 0.348).abs() < 1e-3, "gear {gear}");
    let steered = kinked_train(&problem, epsilon, gear * epsilon);
    let (f_soft, f_stiff) = (
        rates(&problem, &steered, &soft),
        rates(&problem, &steered, &stiff),
    );
    let names = system.state_names();
    for i in 0..names.len() {
        // Rounding of the unstretched springs' forces: 1e-11 absolute.
        assert!(
            (f_soft[i] - f_stiff[i]).abs() <= 1e-9 * f_soft[i].abs() + 1e-11,
            "{}: {} vs {}",
            names[i],
            f_soft[i],
            f_stiff[i]
        );
    }
    for rod in ["steering_rod.y_dot", "steering_rod.psi_dot"] {
        let i = system.state_index(rod).unwrap();
        assert!(f_soft[i].abs() < 1e-9, "{rod}: {}", f_soft[i]);
    }
    let straight = kinked_train(&problem, epsilon, 0.0);
    let yaw = system.state_index("kerf.psi_dot").unwrap();
    let change = rates(&problem, &straight, &stiff)[yaw] - rates(&problem, &straight, &soft)[yaw];
    let expected = 2.0 * (1.0e6 - 3.0e5) * (gear * 1.25 * epsilon) * 1.25 / 1100.0;
    assert!(
        (change / expected - 1.0).abs() < 1e-9,
        "steering moment {change} rad/s² against {expected}"
    );
}

/// The train with only `state` displaced by `value`, its rates at
/// c_steering `c` [N/m].
fn rates_displaced(problem: &Problem, state: &str, value: f64, c: f64) -> Vec<f64> {
    let system = problem.system.as_ref();
    let mut x = vec![0.0; system.dimension()];
    x[system.state_index(state).unwrap()] = value;
    let mut parameters = problem.parameters.clone();
    parameters[system.parameter_index("c_steering").unwrap()] = c;
    rates(problem, &x, &parameters)
}

#[test]
fn the_angle_rod_springs_pass_their_moment_to_the_front_car_as_eq_8_1() {
    // Thesis eq. 8.1: the longitudinal spring between an angle rod and the
    // bogie gives the car body, through the angle rod's link, the yaw
    // moment c_steering Δr_x d_y, d_y the link's lateral position on the
    // car (0.9 m), Δr_x the spring's stretch (angle rod point minus bogie
    // point). With the KERF frame alone yawed by ψ, each spring is
    // stretched by ±1.25 ψ (its point on the frame 1.25 m off the centre
    // line) and both moments turn car1 the same way: 2 c (1.25 ψ)(0.9).
    // Measured as the change of car1's generalised forces between two
    // values of c_steering, rebuilt from its accelerations with the mass
    // matrix written out here (car1's mass and inertias plus each linked
    // angle rod's m JᵀJ at its link point, eq. 2.12); the lateral, vertical
    // and roll forces do not change (a longitudinal force has no lateral
    // part, and at z = 1.0 m it has no roll arm). Tolerance 1e-9 relative:
    // rounding through the 4×4 solve and back.
    let problem = load("two-car-test-vehicle");
    let system = problem.system.as_ref();
    let spec = bundled_spec("two-car-test-vehicle");
    let bodies = spec["model"]["bodies"].as_array().unwrap();
    let body = |name: &str| bodies.iter().find(|b| b["name"] == name).unwrap();
    let car = body("car1");
    let (m, i_x, i_z) = (
        car["mass"].as_f64().unwrap(),
        car["inertia"]["x"].as_f64().unwrap(),
        car["inertia"]["z"].as_f64().unwrap(),
    );
    let mut mass = [[0.0; 4]; 4];
    for (k, v) in [m, m, i_x, i_z].into_iter().enumerate() {
        mass[k][k] = v;
    }
    let rod = body("angle_rod");
    assert_eq!(rod["link"]["to"], "car1");
    assert!(bodies.iter().filter(|b| b["link"]["to"] == "car1").count() == 1);
    let link = numbers(&rod["link"]["at"]);
    let rod_mass = rod["mass"].as_f64().unwrap();
    for side in [1.0, -1.0] {
        let r = [link[0], side * link[1], link[2]];
        // Rows x, y, z of the link point's motion over (y, z, φ, ψ).
        let j = [
            [0.0, 0.0, 0.0, -r[1]],
            [1.0, 0.0, -r[2], r[0]],
            [0.0, 1.0, r[1], 0.0],
        ];
        for a in 0..4 {
            for b in 0..4 {
                mass[a][b] += rod_mass * (0..3).map(|d| j[d][a] * j[d][b]).sum::<f64>();
            }
        }
    }
    let psi = 1e-3;
    let (soft, stiff) = (3.0e5, 1.0e6);
    let (f_soft, f_stiff) = (
        rates_displaced(&problem, "kerf.psi", psi, soft),
        rates_displaced(&problem, "kerf.psi", psi, stiff),
    );
    let slots = ["car1.y_dot", "car1.z_dot", "car1.phi_dot", "car1.psi_dot"];
    let change: Vec<f64> = slots
        .iter()
        .map(|s| {
            let i = system.state_index(s).unwrap();
            f_stiff[i] - f_soft[i]
        })
        .collect();
    let force: Vec<f64> = (0..4)
        .map(|a| (0..4).map(|b| mass[a][b] * change[b]).sum())
        .collect();
    let d_y = link[1];
    let moment = 2.0 * (stiff - soft) * (1.25 * psi) * d_y;
    assert!(
        (force[3] / moment - 1.0).abs() < 1e-9,
        "car1's yaw moment changes by {} N m, eq. 8.1 gives {moment}",
        force[3]
    );
    for (k, f) in force[..3].iter().enumerate() {
        assert!(f.abs() < 1e-9 * moment, "{}: {f}", slots[k]);
    }
}

#[test]
fn without_steering_stiffness_the_angle_rods_do_not_turn_the_kerf_bogie() {
    // c_steering → 0 leaves the KERF bogie without a yaw moment from the
    // rods: with an angle rod turned by ψ_a and nothing else displaced, the
    // frame's rates are exactly those at rest. With c_steering = 300 kN/m
    // the rod's output arm (0.35 m) stretches its spring by 0.35 ψ_a, which
    // pushes the frame at 1.25 m off its centre line: a yaw acceleration
    // c (0.35 ψ_a)(1.25) / I_z (1100 kg m², the frame is no host), to 1e-9
    // relative, and no lateral force on it.
    let problem = load("two-car-test-vehicle");
    let system = problem.system.as_ref();
    let psi_a = 1e-3;
    let at_rest = rates_displaced(&problem, "angle_rod_r.psi", 0.0, 0.0);
    let free = rates_displaced(&problem, "angle_rod_r.psi", psi_a, 0.0);
    let frame: Vec<usize> = (0..system.dimension())
        .filter(|&i| system.state_names()[i].starts_with("kerf."))
        .collect();
    assert_eq!(frame.len(), 8);
    for &i in &frame {
        assert_eq!(free[i], at_rest[i], "{}", system.state_names()[i]);
    }
    let c = 3.0e5;
    let steered = rates_displaced(&problem, "angle_rod_r.psi", psi_a, c);
    let yaw = system.state_index("kerf.psi_dot").unwrap();
    let expected = c * (0.35 * psi_a) * 1.25 / 1100.0;
    assert!(
        (steered[yaw] / expected - 1.0).abs() < 1e-9,
        "kerf yaw acceleration {} rad/s², by hand {expected}",
        steered[yaw]
    );
    let lateral = system.state_index("kerf.y_dot").unwrap();
    assert_eq!(steered[lateral], at_rest[lateral]);
}

#[test]
fn the_variants_load_and_the_trailing_train_is_the_leading_one_turned_round() {
    // The curve variant checks that every element's two ends meet along the
    // vehicle (curves need it); the trailing variant mirrors every
    // longitudinal position, so at rest its Jacobian equals the leading
    // train's after the map x → −x: lateral states and rolls keep their
    // sign, yaws and the yaw dampers' longitudinal nodes change it (ψ → −ψ
    // and w_x → −w_x with x → −x, y unchanged). The
    // creepages' dependence on V is not symmetric under x → −x (the train
    // still runs forward), so the check is on the suspension alone: μ → 0
    // and the rows of the bodies without contact.
    let curve = load("two-car-test-vehicle-curve");
    assert_eq!(curve.system.dimension(), 121);
    let leading = load("two-car-test-vehicle");
    let trailing = load("two-car-test-vehicle-trailing");
    let system = leading.system.as_ref();
    let n = system.dimension();
    let names = system.state_names();
    assert_eq!(trailing.system.state_names(), names);
    let mut p = leading.parameters.clone();
    p[system.parameter_index("mu").unwrap()] = 1e-300;
    let sign: Vec<f64> = names
        .iter()
        .map(|s| {
            if s.contains(".psi") || s.ends_with(".w_x") {
                -1.0
            } else {
                1.0
            }
        })
        .collect();
    let mut rng = bifur::util::SplitMix64::new(3);
    let x: Vec<f64> = (0..n).map(|_| rng.uniform(-0.002, 0.002)).collect();
    let turned: Vec<f64> = x.iter().zip(&sign).map(|(v, s)| v * s).collect();
    let f = rates(&leading, &x, &p);
    let g = rates(&trailing, &turned, &p);
    for i in 0..n {
        let free_body = !names[i].starts_with("ws");
        if free_body {
            assert!(
                (g[i] - sign[i] * f[i]).abs() <= 1e-9 * f[i].abs().max(1e-3),
                "{}: {} vs {}",
                names[i],
                g[i],
                sign[i] * f[i]
            );
        }
    }
}

/// The mass [kg] in a wheel load written as `9.81 * (a + b + c) / 2`,
/// per axle.
#[test]
fn the_wheel_forces_at_rest_carry_the_weight_with_no_lateral_force() {
    // Truth: at the straight-track equilibrium (settled for 0.5 s at
    // 20 m/s from rest) the fourteen wheels' vertical forces on the rails
    // (the new outputs WS.Q_r, WS.Q_l) add up to the train's weight, 9.81
    // times every body's mass (1e-4: the start is 3e-8 m from each wheel's
    // vertical balance on the 1e9 N/m contact, an oscillation of 30 N of
    // 78 kN decaying since), and each wheelset's two lateral forces cancel
    // (the mirror; 1e-9 of the wheel load).
    let problem = load("two-car-test-vehicle");
    let system = problem.system.as_ref();
    let spec: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(bundled("two-car-test-vehicle")).unwrap())
            .unwrap();
    let weight: f64 = spec["model"]["bodies"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| if b["mirror"] == true { 2.0 } else { 1.0 } * b["mass"].as_f64().unwrap())
        .sum::<f64>()
        * 9.81;
    let rest = state_after(&problem, 20.0, &vec![0.0; system.dimension()], 0.5);
    let names = system.output_names();
    let mut outputs = vec![0.0; names.len()];
    let mut parameters = problem.parameters.clone();
    parameters[system.parameter_index("V").unwrap()] = 20.0;
    system.outputs(0.5, &rest, &parameters, &mut outputs);
    let of = |suffix: &str| -> Vec<f64> {
        names
            .iter()
            .zip(&outputs)
            .filter(|(n, _)| n.ends_with(suffix))
            .map(|(_, v)| *v)
            .collect()
    };
    let (q_r, q_l, y_r, y_l) = (of(".Q_r"), of(".Q_l"), of(".Y_r"), of(".Y_l"));
    assert_eq!(q_r.len(), 7);
    let carried: f64 = q_r.iter().chain(&q_l).sum();
    assert!(
        (carried / weight - 1.0).abs() < 1e-4,
        "{carried} N of {weight} N"
    );
    for k in 0..7 {
        assert!(
            (y_r[k] + y_l[k]).abs() < 1e-9 * q_r[k],
            "wheelset {k}: {} and {}",
            y_r[k],
            y_l[k]
        );
    }
}

fn axle_mass(load: &str) -> f64 {
    let inner = load
        .strip_prefix("9.81 * (")
        .and_then(|rest| rest.strip_suffix(") / 2"))
        .unwrap_or_else(|| panic!("unexpected wheel load '{load}'"));
    inner
        .split('+')
        .map(|t| t.trim().parse::<f64>().unwrap())
        .sum()
}

#[test]
fn the_static_wheel_loads_carry_the_trains_weight() {
    // The seven axle loads (each car on its bogie centres, the steering
    // parts shared by what holds them) add up to the mass of every body,
    // the mirrored angle rods counted twice (1e-9 relative: the shares are
    // written to 1e-6 kg).
    for name in ["two-car-test-vehicle", "two-car-test-vehicle-trailing"] {
        let spec: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(bundled(name)).unwrap()).unwrap();
        let bodies = spec["model"]["bodies"].as_array().unwrap();
        let total: f64 = bodies
            .iter()
            .map(|b| {
                let copies = if b["mirror"] == true { 2.0 } else { 1.0 };
                copies * b["mass"].as_f64().unwrap()
            })
            .sum();
        let carried: f64 = bodies
            .iter()
            .filter(|b| b["kind"] == "wheelset")
            .map(|b| axle_mass(b["wheel_load"].as_str().unwrap()))
            .sum();
        assert!(
            (carried / total - 1.0).abs() < 1e-9,
            "{name}: axles carry {carried} kg of {total} kg"
        );
    }
}

#[test]
fn a_wheelsets_own_wheel_load_acts_as_the_contact_wheel_load() {
    // bodies[].wheel_load replaces the contact's wheel_load for that
    // wheelset: with quasi-static (wheelset) and elastic (kerf-half-car)
    // normal contact, moving the load from the contact to the wheelset gives
    // the same rates bit for bit; a load on another body, or on a conical
    // contact that does not use one, is refused naming the field.
    let dir = tempfile::tempdir().unwrap();
    for (name, wheelset) in [("wheelset", "ws"), ("kerf-half-car", "ws")] {
        let spec = bundled_spec(name);
        let mut moved = spec.clone();
        let load = spec["model"]["contact"]["wheel_load"].clone();
        moved["model"]["contact"]["wheel_load"] = serde_json::json!(1.0);
        for body in moved["model"]["bodies"].as_array_mut().unwrap() {
            if body["name"] == wheelset {
                body["wheel_load"] = load.clone();
            }
        }
        let original = write_problem(dir.path(), &format!("{name}.json"), &spec);
        let moved = write_problem(dir.path(), &format!("{name}-moved.json"), &moved);
        let n = original.system.dimension();
        let mut rng = bifur::util::SplitMix64::new(7);
        for _ in 0..5 {
            let x: Vec<f64> = (0..n).map(|_| rng.uniform(-0.002, 0.002)).collect();
            assert_eq!(
                rates(&original, &x, &original.parameters),
                rates(&moved, &x, &moved.parameters),
                "{name}"
            );
        }
    }
    let mut on_frame = bundled_spec("kerf-half-car");
    on_frame["model"]["bodies"][1]["wheel_load"] = serde_json::json!(1000.0);
    let path = dir.path().join("on-frame.json");
    std::fs::write(&path, on_frame.to_string()).unwrap();
    let message = load_problem(&path).err().unwrap().to_string();
    assert!(
        message.contains("model.bodies[1].wheel_load") && message.contains("only a wheelset"),
        "{message}"
    );
    let mut conical = bundled_spec("wheelset-conical");
    conical["model"]["contact"]
        .as_object_mut()
        .unwrap()
        .remove("saturation");
    conical["model"]["bodies"][0]["wheel_load"] = serde_json::json!(1000.0);
    let path = dir.path().join("conical.json");
    std::fs::write(&path, conical.to_string()).unwrap();
    let message = load_problem(&path).err().unwrap().to_string();
    assert!(message.contains("wheel_load"), "{message}");
}

#[test]
fn the_linear_critical_speed_names_the_bogie_that_hunts() {
    // `bifur eq` over 5–150 m/s at the defaults finds Hopf points whose
    // critical modes are named by body: the lowest one a two-axle bogie
    // (our two-axle bogies have no yaw dampers), and among the others the
    // KERF bogie's own mode (frame and ws1 together well over half of it).
    let dir = tempfile::tempdir().unwrap();
    let out = succeed(
        dir.path(),
        &[
            "eq",
            &bundled("two-car-test-vehicle"),
            "--par",
            "V",
            "--range",
            "5:150",
            "-o",
            "eq.json",
        ],
    );
    let hopf: Vec<&str> = out
        .lines()
        .filter(|l| l.trim_start().starts_with("HB"))
        .collect();
    assert!(hopf.len() >= 2, "{out}");
    assert!(
        hopf[0].contains("mode: ws") && hopf[0].contains("bogie"),
        "{out}"
    );
    assert!(
        hopf.iter().any(|l| l.contains("mode: kerf")),
        "no KERF mode among the Hopf points: {out}"
    );
    let branch = common::read(dir.path(), "eq.json");
    let special = branch["special"].as_array().unwrap();
    let shares = special[0]["mode_shares"].as_object().unwrap();
    let total: f64 = shares.values().map(|v| v.as_f64().unwrap()).sum();
    assert!((total - 1.0).abs() < 1e-12, "shares sum to {total}");
    // Truth: bisection on the largest real part of the eigenvalues at the
    // equilibrium, independent of the continuation's test function and
    // locator; to 1e-6 relative (the bound; the bisection goes to
    // 1e-9 m/s). The equilibrium is the centred train sunk 3e-8 m into its
    // 1e9 N/m contacts (30 N of each wheel's 78 kN), the same at every
    // speed; at the unsunk rest state the Hopf point lies 4.6e-5 relative
    // higher (the creep coefficients follow the normal force).
    let first = special
        .iter()
        .min_by(|a, b| {
            a["par"]
                .as_f64()
                .unwrap()
                .total_cmp(&b["par"].as_f64().unwrap())
        })
        .unwrap();
    let hopf = first["par"].as_f64().unwrap();
    let equilibrium: Vec<f64> = numbers(&first["state"]);
    let by_bisection = first_hopf_by_bisection(
        &load("two-car-test-vehicle"),
        &equilibrium,
        hopf - 1.0,
        hopf + 1.0,
    );
    eprintln!("HB1 {hopf} m/s, by bisection {by_bisection} m/s");
    assert!(
        ((by_bisection - hopf) / hopf).abs() < 1e-6,
        "HB1 {hopf} against bisection {by_bisection}"
    );
}

/// The speed in `(low, high)` [m/s] at which the largest real part of the
/// train's eigenvalues at state `rest` crosses zero, by bisection.
fn first_hopf_by_bisection(problem: &Problem, rest: &[f64], mut low: f64, mut high: f64) -> f64 {
    let system = problem.system.as_ref();
    let n = system.dimension();
    let largest_real_part = |speed: f64| {
        let mut parameters = problem.parameters.clone();
        parameters[system.parameter_index("V").unwrap()] = speed;
        let mut jacobian = faer::Mat::zeros(n, n);
        system.jacobian(0.0, rest, &parameters, jacobian.as_mut());
        bifur::linalg::eigenvalues(&jacobian)
            .unwrap()
            .iter()
            .map(|z| z[0])
            .fold(f64::NEG_INFINITY, f64::max)
    };
    assert!(largest_real_part(low) < 0.0 && largest_real_part(high) > 0.0);
    while high - low > 1e-9 {
        let middle = 0.5 * (low + high);
        if largest_real_part(middle) < 0.0 {
            low = middle;
        } else {
            high = middle;
        }
    }
    0.5 * (low + high)
}

/// `eq` on the train in its curve at default settings (issue 16's
/// defaults): at the problem's 30 m/s, above the straight-track nonlinear
/// critical speed (29.54 m/s), the simulation from rest hunts and climbs
/// the flange, so no equilibrium is found there; the branch starts at the
/// nearest quarter point of the range where one is, 18.75 m/s. Truth: the
/// first point is an equilibrium (every rate below 1e-6 in SI units, where
/// rest in the curve has rates of g·sin(cant) ≈ 1 m/s²).
#[test]
fn the_curve_variant_starts_its_equilibria_at_default_settings() {
    let dir = tempfile::tempdir().unwrap();
    let problem_file = bundled("two-car-test-vehicle-curve");
    let out = succeed(
        dir.path(),
        &[
            "eq",
            &problem_file,
            "--par",
            "V",
            "--range",
            "5:60",
            "--max-points",
            "5",
            "-o",
            "eq.json",
        ],
    );
    assert!(out.contains("the branch starts at V = 18.75"), "{out}");
    let branch = common::read(dir.path(), "eq.json");
    let first = &branch["points"][0];
    assert_eq!(first["par"].as_f64(), Some(18.75));
    let problem = load("two-car-test-vehicle-curve");
    let x: Vec<f64> = numbers(&first["state"]);
    let mut parameters = problem.parameters.clone();
    let v = problem
        .system
        .parameter_names()
        .iter()
        .position(|p| p == "V")
        .unwrap();
    parameters[v] = 18.75;
    let worst = rates(&problem, &x, &parameters)
        .iter()
        .fold(0.0f64, |m, r| m.max(r.abs()));
    assert!(worst < 1e-6, "largest rate {worst}");
}

/// The amplitude of ws1's lateral motion after simulating `duration` [s]
/// at speed `speed` [m/s] from `x0`: √(y² + (ẏ/ω)²) with ω the fold
/// orbit's angular frequency, an estimate that does not depend on the
/// phase at which the simulation stops [m].
fn ws1_amplitude_after(
    problem: &Problem,
    speed: f64,
    x0: &[f64],
    omega: f64,
    duration: f64,
) -> f64 {
    let x = state_after(problem, speed, x0, duration);
    let names = problem.system.state_names();
    let at = |name: &str| x[names.iter().position(|s| s == name).unwrap()];
    (at("ws1.y").powi(2) + (at("ws1.y_dot") / omega).powi(2)).sqrt()
}

/// The train's state after `duration` [s] at `speed` [m/s] from `x0`.
fn state_after(problem: &Problem, speed: f64, x0: &[f64], duration: f64) -> Vec<f64> {
    use bifur::ode::integrator::{Integrator, NoObserver};
    use bifur::ode::{IntegratorParams, SystemOde};
    let system = problem.system.as_ref();
    let mut parameters = problem.parameters.clone();
    parameters[system.parameter_index("V").unwrap()] = speed;
    let ode = SystemOde::new(system, &parameters);
    let mut integrator = Integrator::new(IntegratorParams::default(), x0.len()).unwrap();
    integrator
        .integrate(&ode, 0.0, x0, duration, &mut NoObserver)
        .unwrap()
        .x
}

#[test]
fn the_trains_nonlinear_critical_speed_is_bracketed_by_brute_force() {
    // Truth by simulation (issue 18): 0.5 m/s below the fold of cycles
    // LPC1 of the committed branch (results/two-car-hb3-po.json, 29.538
    // m/s, a 0.27 mm orbit of ws1) no orbit exists and a simulation from
    // the fold orbit decays to the equilibrium (measured: 3e-4 mm after
    // 5 s); 0.5 m/s above it the train keeps hunting on the stable branch
    // (0.305 mm). Bounds: below, a hundredth of the fold orbit's
    // amplitude after 8 s; above, more than 0.2 mm.
    let problem = load("two-car-test-vehicle");
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("results/two-car-hb3-po.json"),
    )
    .unwrap();
    let branch: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(
        branch["problem_hash"].as_str(),
        Some(problem.content_hash.as_str()),
        "results/two-car-hb3-po.json is of another version of the problem: regenerate it (docs/thesis-chapter8.md)"
    );
    for (name, value) in branch["fixed"].as_object().unwrap() {
        assert_eq!(
            problem.parameters[problem.system.parameter_index(name).unwrap()],
            value.as_f64().unwrap(),
            "{name}"
        );
    }
    let fold = branch["special"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["label"] == "LPC1")
        .expect("the branch's LPC1");
    let speed = fold["par"].as_f64().unwrap();
    let omega = 2.0 * std::f64::consts::PI / fold["period"].as_f64().unwrap();
    let x0: Vec<f64> = numbers(&fold["state"]);
    let size = ws1_amplitude_after(&problem, speed, &x0, omega, 0.0);
    assert!(size > 0.2e-3, "the fold orbit's ws1 amplitude {size} m");
    let below = ws1_amplitude_after(&problem, speed - 0.5, &x0, omega, 8.0);
    let above = ws1_amplitude_after(&problem, speed + 0.5, &x0, omega, 8.0);
    assert!(
        below < 0.01 * size,
        "0.5 m/s below LPC1: {below} m after 8 s"
    );
    assert!(above > 0.2e-3, "0.5 m/s above LPC1: {above} m after 8 s");
}

#[test]
fn the_ballast_variant_has_pitching_cars_on_vertical_rail_beams_only() {
    // Thesis §8.5: the train on rails modelled as vertical beams (rigid
    // laterally), the car bodies with pitch. 125 vehicle states (the 121
    // of the rigid-track train plus z-pitch pairs of the two cars) and the
    // track's 4 N + 2 S = 4·256 + 2·256; outputs for the rails under each
    // wheelset and at the two probes, none lateral.
    let problem = load("two-car-test-vehicle-ballast");
    let system = problem.system.as_ref();
    let names = system.state_names();
    assert_eq!(system.dimension(), 125 + 4 * 256 + 2 * 256);
    for name in [
        "car1.chi",
        "car1.chi_dot",
        "car2.chi",
        "rail_r.w1",
        "sleeper256.z",
    ] {
        assert!(names.iter().any(|s| s == name), "{name} missing");
    }
    assert!(!names.iter().any(|s| s.starts_with("rail_r.q")));
    let outputs = system.output_names();
    for name in [
        "ws1.rail_r_z",
        "ws7.rail_l_z",
        "soft_point.rail_r_z",
        "hard_point.rail_l_z",
    ] {
        assert!(outputs.iter().any(|s| s == name), "{name} missing");
    }
    assert!(!outputs.iter().any(|s| s.ends_with("rail_r_y")));
}

#[test]
fn a_beam_track_with_half_its_lateral_numbers_is_refused_naming_the_missing_one() {
    let path = bundled("two-car-test-vehicle-ballast");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut file: serde_json::Value = serde_json::from_str(&text).unwrap();
    let refusal = |file: &serde_json::Value| {
        bifur::models::problem_from_text(&file.to_string(), Path::new(&path))
            .expect_err("refused")
            .to_string()
    };
    file["model"]["track"]["pad"] = serde_json::json!({"stiffness": 1e8});
    let error = refusal(&file);
    assert!(
        error.contains("model.track.bending_stiffness") && error.contains("rigid laterally"),
        "{error}"
    );
    file["model"]["track"]["pad"] = serde_json::Value::Null;
    file["model"]["track"]["probes"][0]["x"] = serde_json::json!(170.0);
    let error = refusal(&file);
    assert!(error.contains("model.track.probes[0].x"), "{error}");
}
