//! Brute-force tools against known exponents, orbits and hysteresis.

use bifur::analysis::lyapunov::{lyapunov_exponents, LyapunovSettings};
use bifur::analysis::poincare::{poincare_section, Section, SectionLimits};
use bifur::analysis::sweep::{ramp_values, sweep, SweepSettings};
use bifur::models::load_problem;
use bifur::ode::{Direction, IntegratorParams};
use bifur::problem::Problem;
use std::path::Path;

fn bundled(name: &str) -> Problem {
    load_problem(&Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("problems/{name}.json")))
        .unwrap()
}

#[test]
fn lorenz_lyapunov_exponents() {
    // Truth: for the Lorenz attractor at r = 28 the largest exponent is 0.905
    // (Sprott, Chaos and Time-Series Analysis, 2003; issue bound ±0.02), and
    // the sum of all three equals the constant trace −(σ + 1 + b) = −13.667
    // (issue bound 1e-3: the QR method's sum is the time-averaged trace up
    // to integration error).
    let problem = bundled("lorenz");
    let settings = LyapunovSettings {
        exponents: 3,
        duration: 2000.0,
        transient: 50.0,
        interval: 0.5,
        integrator: IntegratorParams {
            rtol: 1e-9,
            atol: 1e-11,
            ..Default::default()
        },
    };
    let result = lyapunov_exponents(
        problem.system.as_ref(),
        &problem.parameters,
        &problem.initial_state,
        &settings,
        &mut |_| {},
    )
    .unwrap();
    let [l1, l2, l3] = [
        result.exponents[0],
        result.exponents[1],
        result.exponents[2],
    ];
    eprintln!("Lorenz exponents: {l1:.4} {l2:.4} {l3:.4}");
    assert!((l1 - 0.905).abs() < 0.02, "{l1}");
    assert!(l2.abs() < 0.02, "{l2}");
    assert!(
        (l1 + l2 + l3 + (10.0 + 1.0 + 8.0 / 3.0)).abs() < 1e-3,
        "sum {}",
        l1 + l2 + l3
    );
    assert_eq!(result.trace.len(), 4000);
}

fn bautin_sweep(from: f64, to: f64, disturbance: f64) -> Vec<(f64, Vec<f64>)> {
    let problem = bundled("bautin");
    let settings = SweepSettings {
        transient: 150.0,
        record: 30.0,
        observed: vec![0],
        disturbance: vec![(0, disturbance)],
        integrator: IntegratorParams {
            rtol: 1e-9,
            atol: 1e-12,
            ..Default::default()
        },
    };
    let mut x0 = problem.initial_state.clone();
    x0[0] = if from > 0.0 { 1.0 } else { 0.0 };
    let mut points = Vec::new();
    sweep(
        problem.system.as_ref(),
        &problem.parameters,
        0,
        &ramp_values(from, to, 0.01),
        &x0,
        &settings,
        &mut |p| {
            points.push((p.parameter, p.maxima[0].clone()));
            true
        },
    )
    .unwrap();
    points
}

#[test]
fn bautin_sweep_shows_the_hysteresis_of_a_subcritical_hopf() {
    // Truth (β = 1): the stable large cycle has r² = (1 + √(1 + 4μ))/2 for
    // μ ≥ −0.25 (the fold) and the origin is stable for μ < 0. Ramping down
    // from μ = 0.3 stays on the large cycle until the fold (within a step)
    // and finds no oscillation below; ramping up from −0.4 stays at rest
    // until the Hopf point μ = 0 and then jumps to the large cycle (a
    // disturbance of 0.01 per step stands for the noise of a real run; the
    // growth from it needs a few steps of μ > 0, bound 0.05). Every sweep
    // maximum lies on the stable branch (1e-4).
    let down = bautin_sweep(0.3, -0.4, 0.0);
    for (mu, maxima) in &down {
        let oscillating = maxima.iter().any(|m| *m > 0.1);
        if *mu >= -0.25 + 1e-9 {
            assert!(oscillating, "lost the cycle at μ = {mu}");
            let r = ((1.0 + (1.0 + 4.0 * mu).sqrt()) / 2.0).sqrt();
            for m in maxima {
                assert!((m - r).abs() < 1e-4, "μ = {mu}: maximum {m} vs {r}");
            }
        } else if *mu < -0.26 - 1e-9 {
            assert!(!oscillating, "an oscillation at μ = {mu}");
        }
    }
    let up = bautin_sweep(-0.4, 0.3, 0.01);
    let jump = up
        .iter()
        .find(|(_, m)| m.iter().any(|v| *v > 0.5))
        .map(|(mu, _)| *mu)
        .expect("a jump");
    assert!(jump > 0.0 && jump <= 0.05, "jump at μ = {jump}");
    for (mu, maxima) in &up {
        if *mu < 0.0 {
            assert!(maxima.iter().all(|m| *m < 0.1), "oscillation at μ = {mu}");
        }
    }
}

#[test]
fn poincare_points_of_the_hopf_cycle() {
    // Truth: the Hopf normal-form cycle at μ = 0.5 is the circle r = √μ
    // turning counter-clockwise with period 2π: upward crossings of x = 0 are
    // at y = −√μ, 2π apart; maxima of x are at x = √μ, y = 0.
    let problem = bundled("hopf");
    let params = IntegratorParams {
        rtol: 1e-11,
        atol: 1e-13,
        ..Default::default()
    };
    let x0 = [0.5f64.sqrt(), 0.0];
    let plane = Section::Plane {
        state: 0,
        value: 0.0,
        direction: Direction::Rising,
    };
    let mut points = Vec::new();
    poincare_section(
        problem.system.as_ref(),
        &[0.5],
        &x0,
        plane,
        SectionLimits {
            count: 5,
            transient: 0.0,
            max_time: 100.0,
        },
        &params,
        &mut |t, x| {
            points.push((t, x.to_vec()));
            true
        },
    )
    .unwrap();
    assert_eq!(points.len(), 5);
    for w in points.windows(2) {
        assert!((w[1].0 - w[0].0 - 2.0 * std::f64::consts::PI).abs() < 1e-8);
    }
    for (_, x) in &points {
        assert!(
            x[0].abs() < 1e-9 && (x[1] + 0.5f64.sqrt()).abs() < 1e-8,
            "{x:?}"
        );
    }
    let mut maxima = Vec::new();
    poincare_section(
        problem.system.as_ref(),
        &[0.5],
        &x0,
        Section::Maximum { state: 0 },
        SectionLimits {
            count: 3,
            transient: 1.0,
            max_time: 100.0,
        },
        &params,
        &mut |t, x| {
            maxima.push((t, x.to_vec()));
            true
        },
    )
    .unwrap();
    assert_eq!(maxima.len(), 3);
    for (_, x) in &maxima {
        assert!(
            (x[0] - 0.5f64.sqrt()).abs() < 1e-9 && x[1].abs() < 1e-4,
            "{x:?}"
        );
    }
}

#[test]
fn time_delay_lyapunov_estimate_of_a_lorenz_series() {
    // Truth: λ1 = 0.905 for Lorenz at r = 28 (see above); the issue asks a
    // time-delay (Wolf 1985) estimate from x(t) alone within 25 %, the
    // accuracy Wolf et al. report for short series. Series: x sampled every
    // 0.01 over 400 time units after a transient; embedding 3, delay 0.1
    // (the first minimum of the mutual information is near 0.16, Abarbanel
    // 1996; shorter delays are the usual choice for Lorenz).
    use bifur::analysis::lyapunov_series::{largest_exponent_from_series, SeriesSettings};
    use bifur::cont::periodic::sample_trajectory;
    let problem = bundled("lorenz");
    let params = IntegratorParams {
        rtol: 1e-10,
        atol: 1e-12,
        ..Default::default()
    };
    let dt = 0.01;
    let settled = sample_trajectory(
        problem.system.as_ref(),
        &problem.parameters,
        &problem.initial_state,
        50.0,
        2,
        &params,
    )
    .unwrap();
    let states = sample_trajectory(
        problem.system.as_ref(),
        &problem.parameters,
        &settled[3..],
        dt,
        40_000,
        &params,
    )
    .unwrap();
    let x: Vec<f64> = states.chunks(3).map(|s| s[0]).collect();
    let settings = SeriesSettings::for_series(&x, 3, 10);
    let estimate = largest_exponent_from_series(&x, &settings).unwrap();
    let lambda = estimate.exponent / dt;
    eprintln!(
        "Wolf estimate {lambda:.4} per time unit ({} replacements)",
        estimate.replacements
    );
    assert!((lambda - 0.905).abs() < 0.25 * 0.905, "{lambda}");
}
