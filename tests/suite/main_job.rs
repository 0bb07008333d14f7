//! The README's main job, run as the README gives it: its first command
//! on the bundled KERF half car, both critical speeds against independent
//! truth. Its own module so that it starts early in the suite (libtest runs
//! the tests in name order on two threads): the longest test, it would
//! otherwise run alone at the end.

use crate::common::{self, bundled, numbers};
use crate::vehicle::{largest_real_part, load};
use faer::Mat;
use std::path::Path;

#[test]
fn the_readme_main_job_finds_both_critical_speeds_of_the_kerf_half_car() {
    // The README's first command, read from README.md (so the two cannot
    // drift apart) and run on the bundled KERF half car: equilibria, HB1,
    // the orbit branch from HB1 and its fold LPC1, and the plot.
    // Truth for HB1: bisection on the largest real part of the Jacobian's
    // eigenvalues at the equilibrium, found at each speed by Newton's
    // method from the centred position (the spin creepage of the coned
    // contact at rest moves the symmetric states z and ϑ a little with V,
    // which shifts HB1 by 2e-4 against x = 0), 1e-6 relative.
    // Truth for LPC1, by brute force: from the LPC1 orbit, 20 s of
    // simulation 0.5 m/s below the fold fall to rest (|ws.y| < 1e-6 m over
    // the last 2 s; measured 1e-10) and 0.5 m/s above they keep hunting
    // (> 0.1 mm; measured 0.30 mm), so the nonlinear critical speed lies
    // within ±0.5 m/s of the printed one.
    let readme =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md")).unwrap();
    let line = readme
        .lines()
        .find(|l| l.starts_with("cargo run --release -- eq kerf-half-car"))
        .expect("the README's main job");
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let problem = bundled("kerf-half-car");
    let mut printed = String::new();
    for part in line.split(" && ") {
        let args: Vec<&str> = part
            .strip_prefix("cargo run --release -- ")
            .expect("each part runs bifur")
            .split_whitespace()
            .map(|a| {
                if a == "kerf-half-car" {
                    problem.as_str()
                } else {
                    a
                }
            })
            .collect();
        printed += &common::succeed(d, &args);
    }
    let value_after = |label: &str| -> f64 {
        let line = printed
            .lines()
            .find(|l| l.starts_with(label))
            .unwrap_or_else(|| panic!("'{label}' in {printed}"));
        line[label.len()..]
            .split_whitespace()
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    let linear = value_after("linear critical value of V (lowest Hopf point, HB1):");
    let nonlinear =
        value_after("nonlinear critical value of V on this branch (lowest V with a stable orbit):");
    assert!(d.join("fig.png").exists());

    let loaded = load("kerf-half-car");
    let system = loaded.system.as_ref();
    let v_index = system.parameter_index("V").unwrap();
    let n = system.dimension();
    let growth = |v: f64| {
        let mut p = loaded.parameters.clone();
        p[v_index] = v;
        let mut x = vec![0.0; n];
        let (mut f, mut jac) = (vec![0.0; n], vec![0.0; n * n]);
        for _ in 0..20 {
            system.rhs(0.0, &x, &p, &mut f);
            system.jacobian(
                0.0,
                &x,
                &p,
                faer::MatMut::from_row_major_slice_mut(&mut jac, n, n),
            );
            let a = Mat::from_fn(n, n, |i, j| jac[i * n + j]);
            let step = bifur::linalg::solve(&a, &f).unwrap();
            x.iter_mut().zip(&step).for_each(|(xi, di)| *xi -= di);
            if step.iter().fold(0.0_f64, |m, d| m.max(d.abs())) < 1e-15 {
                break;
            }
        }
        system.jacobian(
            0.0,
            &x,
            &p,
            faer::MatMut::from_row_major_slice_mut(&mut jac, n, n),
        );
        largest_real_part(&Mat::from_fn(n, n, |i, j| jac[i * n + j]))
    };
    let (mut low, mut high) = (90.0, 100.0);
    assert!(growth(low) < 0.0 && growth(high) > 0.0);
    while high - low > 1e-9 * high {
        let mid = 0.5 * (low + high);
        if growth(mid) > 0.0 {
            high = mid;
        } else {
            low = mid;
        }
    }
    assert!(
        (linear - low).abs() < 1e-6 * low,
        "HB1 {linear} against bisection {low}"
    );

    let branch = common::read(d, "po.json");
    let fold = branch["special"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["label"] == "LPC1")
        .expect("LPC1 on the branch");
    assert!((fold["par"].as_f64().unwrap() - nonlinear).abs() < 1e-9 * nonlinear);
    let x0: Vec<f64> = numbers(&fold["state"]);
    let lateral = system.state_index("ws.y").unwrap();
    let late_amplitude = |v: f64| -> f64 {
        let mut p = loaded.parameters.clone();
        p[v_index] = v;
        let ode = bifur::ode::SystemOde::new(system, &p);
        let mut integrator =
            bifur::ode::Integrator::new(bifur::ode::IntegratorParams::default(), x0.len()).unwrap();
        let mut largest: f64 = 0.0;
        let mut watch = |step: &bifur::ode::Step<'_>| {
            if step.t_new > 18.0 {
                largest = largest.max(step.x_new[lateral].abs());
            }
            bifur::ode::Control::Continue
        };
        integrator
            .integrate(&ode, 0.0, &x0, 20.0, &mut watch)
            .unwrap();
        largest
    };
    let below = late_amplitude(nonlinear - 0.5);
    let above = late_amplitude(nonlinear + 0.5);
    assert!(below < 1e-6, "{below} m at {} m/s", nonlinear - 0.5);
    assert!(above > 1e-4, "{above} m at {} m/s", nonlinear + 0.5);
    eprintln!(
        "HB1 {linear} (bisection {low}), LPC1 {nonlinear}: |ws.y| {below:.1e} m below, {above:.2e} m above"
    );
}
