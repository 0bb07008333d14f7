//! Periodic orbits by shooting against normal forms with known orbits, folds
//! and multipliers.

use crate::common;

use bifur::cont::orbit_start::{
    start_from_hopf, start_from_orbit, start_from_switch, HopfPoint, KnownOrbit,
};
use bifur::cont::periodic::{orbit_profile, OrbitSymmetry, ShootingSettings};
use bifur::cont::{BranchPoint, ContinuationParams, SpecialKind};
use bifur::models::{load_problem, problem_from_text};
use bifur::problem::Problem;
use std::f64::consts::PI;
use std::path::Path;

fn bundled(name: &str) -> Problem {
    load_problem(&Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("problems/{name}.json")))
        .unwrap()
}

/// A start on the known orbit `(x0, period)` at `parameters` (the first
/// one continued), its symmetry classified from the orbit.
fn start_on_orbit(
    problem: &Problem,
    parameters: &[f64],
    x0: &[f64],
    period: f64,
    settings: &ShootingSettings,
) -> bifur::cont::orbit_start::OrbitStart {
    let system = problem.system.as_ref();
    let symmetry = bifur::cont::orbit_start::classify_symmetry(
        system,
        parameters,
        x0,
        period,
        &settings.integrator,
    );
    start_from_orbit(
        system,
        &KnownOrbit {
            parameters,
            index: 0,
            state: x0,
            period,
        },
        symmetry,
        1.0,
        settings,
    )
    .unwrap()
}

/// The largest |z| over the orbit of `point` (its first parameter the
/// continued one), integrated from its start.
fn largest_z(problem: &Problem, point: &BranchPoint, segments: usize) -> f64 {
    let system = problem.system.as_ref();
    let n = system.dimension();
    let mut at = problem.parameters.clone();
    at[0] = point.parameter();
    let profile = orbit_profile(
        system,
        &at,
        &point.y[..n],
        point.y[segments * n],
        &Default::default(),
    )
    .unwrap();
    profile.max[2].max(-profile.min[2])
}

fn amplitude(point: &BranchPoint) -> f64 {
    point.y[0].hypot(point.y[1])
}

#[test]
fn hopf_normal_form_orbits_from_the_hopf_point() {
    // Truth: r' = r(μ − r²), θ' = 1: the cycle has r = √μ, T = 2π and the
    // nontrivial multiplier exp(−4πμ) (radial linearisation −2μ). The issue
    // asks for 1e-6; the shooting tolerances (rtol 1e-11) allow far better.
    let problem = bundled("hopf");
    let settings = ShootingSettings::for_system(problem.system.as_ref());
    // At μ = 0: J = [[0, −1], [1, 0]], eigenvalue i with v = (1, −i)/√2:
    // re = (1, 0), im = (0, −1) after scaling.
    let start = start_from_hopf(
        problem.system.as_ref(),
        &HopfPoint {
            parameter: 0.0,
            state: &[0.0, 0.0],
            omega: 1.0,
            re: &[1.0, 0.0],
            im: &[0.0, -1.0],
        },
        1e-3,
        &settings,
    )
    .unwrap();
    assert_eq!(
        start.symmetry,
        OrbitSymmetry::HalfPeriod,
        "the Hopf orbit is symmetric under (x,y) -> (-x,-y)"
    );
    let params = ContinuationParams {
        parameter_min: -0.1,
        parameter_max: 1.0,
        ds: 0.01,
        ds_max: 0.2,
        ..Default::default()
    };
    let (collect, _) = common::trace_orbits(&problem, 0, &start, settings, &params);
    let last = collect.points.last().unwrap();
    assert!(
        (last.parameter() - 1.0).abs() < 1e-9,
        "the branch ends on the range end"
    );
    assert!(collect.points.len() > 5);
    for point in &collect.points {
        let mu = point.parameter();
        assert!(mu > 0.0, "supercritical: orbits exist for μ > 0 only");
        assert!(
            (amplitude(point) - mu.sqrt()).abs() < 1e-6,
            "amplitude at μ = {mu}"
        );
        assert!((point.y[2] - 2.0 * PI).abs() < 1e-6, "period at μ = {mu}");
        // Half-period map H: multipliers ±exp(−2πμ) ... H's nontrivial
        // eigenvalue is exp(−2πμ), M's is its square exp(−4πμ).
        let h = point
            .analysis
            .spectrum
            .iter()
            .map(|z| z[0])
            .fold(f64::INFINITY, f64::min);
        assert!(
            (h * h - (-4.0 * PI * mu).exp()).abs() < 1e-6,
            "multiplier at μ = {mu}: {h}"
        );
        assert!(point.analysis.stable);
        assert!(point.analysis.accuracy.unwrap() < 1e-8);
    }
}

#[test]
fn hopf_normal_form_at_fixed_parameter_values() {
    // Same truth at exactly μ = 0.1, 0.5, 1: start from the known orbit
    // with the parameter fixed; the start point is then at μ exactly.
    let problem = bundled("hopf");
    for mu in [0.1f64, 0.5, 1.0] {
        let settings = ShootingSettings::for_system(problem.system.as_ref());
        let mut parameters = problem.parameters.clone();
        parameters[0] = mu;
        // A slightly wrong guess, to make Newton work for it.
        let x0 = [1.02 * mu.sqrt(), 0.0];
        let start = start_from_orbit(
            problem.system.as_ref(),
            &KnownOrbit {
                parameters: &parameters,
                index: 0,
                state: &x0,
                period: 6.2,
            },
            OrbitSymmetry::None,
            1.0,
            &settings,
        )
        .unwrap();
        let params = ContinuationParams {
            max_points: 1,
            ..Default::default()
        };
        let (collect, _) = common::trace_orbits(&problem, 0, &start, settings, &params);
        let point = &collect.points[0];
        assert!((point.parameter() - mu).abs() < 1e-14);
        let profile = orbit_profile(
            problem.system.as_ref(),
            &parameters,
            &point.y[..2],
            point.y[2],
            &Default::default(),
        )
        .unwrap();
        assert!(
            (profile.max[0] - mu.sqrt()).abs() < 1e-6,
            "max x at μ = {mu}: {}",
            profile.max[0]
        );
        assert!((point.y[2] - 2.0 * PI).abs() < 1e-6);
        let nontrivial = point
            .analysis
            .spectrum
            .iter()
            .map(|z| z[0])
            .fold(f64::INFINITY, f64::min);
        assert!(
            (nontrivial - (-4.0 * PI * mu).exp()).abs() < 1e-6,
            "μ = {mu}: {nontrivial}"
        );
    }
}

#[test]
fn bautin_branch_folds_at_minus_beta_squared_over_four() {
    // Truth (β = 1): r' = r(μ + βr² − r⁴). Cycles r² = (β ± √(β² + 4μ))/2
    // exist for μ ≥ −β²/4; the small one (born at the subcritical HB μ = 0)
    // is unstable, the branch turns at μ = −β²/4 = −0.25 with r = √(β/2),
    // and the large one is stable. Multipliers exp(2π·2ρ(β − 2ρ)), ρ = r².
    let problem = bundled("bautin");
    let settings = ShootingSettings::for_system(problem.system.as_ref());
    let start = start_from_hopf(
        problem.system.as_ref(),
        &HopfPoint {
            parameter: 0.0,
            state: &[0.0, 0.0],
            omega: 1.0,
            re: &[1.0, 0.0],
            im: &[0.0, -1.0],
        },
        1e-3,
        &settings,
    )
    .unwrap();
    let params = ContinuationParams {
        parameter_min: -0.5,
        parameter_max: 0.5,
        ds: 0.01,
        ds_max: 0.1,
        ..Default::default()
    };
    let (collect, _) = common::trace_orbits(&problem, 0, &start, settings, &params);
    let folds: Vec<_> = collect
        .special
        .iter()
        .filter(|s| s.kind == SpecialKind::FoldOfCycles)
        .collect();
    assert_eq!(
        folds.len(),
        1,
        "one fold: {:?}",
        collect.special.iter().map(|s| s.kind).collect::<Vec<_>>()
    );
    let fold = &folds[0].point;
    assert!(
        (fold.parameter() + 0.25).abs() < 1e-6,
        "fold at {}",
        fold.parameter()
    );
    assert!(
        (amplitude(fold) - 0.5f64.sqrt()).abs() < 1e-4,
        "fold amplitude {}",
        amplitude(fold)
    );
    for point in &collect.points {
        let rho = amplitude(point).powi(2);
        let mu = point.parameter();
        let expected_stable = rho > 0.5 + 1e-6;
        if (rho - 0.5).abs() > 1e-3 {
            assert_eq!(
                point.analysis.stable, expected_stable,
                "μ = {mu}, ρ = {rho}"
            );
        }
    }
    // Multipliers at μ = −0.1 on both branches: ρ = (1 ± √0.6)/2.
    for rho in [(1.0 - 0.6f64.sqrt()) / 2.0, (1.0 + 0.6f64.sqrt()) / 2.0] {
        let mut parameters = problem.parameters.clone();
        parameters[0] = -0.1;
        let settings = ShootingSettings::for_system(problem.system.as_ref());
        let start = start_from_orbit(
            problem.system.as_ref(),
            &KnownOrbit {
                parameters: &parameters,
                index: 0,
                state: &[rho.sqrt() * 1.001, 0.0],
                period: 2.0 * PI,
            },
            OrbitSymmetry::None,
            1.0,
            &settings,
        )
        .unwrap();
        let (collect, _) = common::trace_orbits(
            &problem,
            0,
            &start,
            settings,
            &ContinuationParams {
                max_points: 1,
                ..Default::default()
            },
        );
        let point = &collect.points[0];
        assert!((amplitude(point) - rho.sqrt()).abs() < 1e-8);
        let expected = (2.0 * PI * 2.0 * rho * (1.0 - 2.0 * rho)).exp();
        let nontrivial = point
            .analysis
            .spectrum
            .iter()
            .map(|z| z[0])
            .min_by(|a, b| (a - 1.0).abs().total_cmp(&(b - 1.0).abs()).reverse())
            .unwrap();
        assert!(
            ((nontrivial - expected) / expected).abs() < 1e-5,
            "ρ = {rho}: {nontrivial} vs {expected}"
        );
    }
}

#[test]
fn one_and_eight_segments_give_the_same_branch() {
    // Truth: the discretisation is exact up to integration error, so single
    // and multiple shooting must land on the same orbits: compare the orbit
    // at the range end μ = 0.3 (1e-7).
    let problem = bundled("bautin");
    let mut ends = Vec::new();
    for segments in [1, 8] {
        let mut settings = ShootingSettings::for_system(problem.system.as_ref());
        settings.segments = segments;
        let start = start_from_hopf(
            problem.system.as_ref(),
            &HopfPoint {
                parameter: 0.0,
                state: &[0.0, 0.0],
                omega: 1.0,
                re: &[1.0, 0.0],
                im: &[0.0, -1.0],
            },
            1e-3,
            &settings,
        )
        .unwrap();
        let params = ContinuationParams {
            parameter_min: -0.5,
            parameter_max: 0.3,
            ds: 0.01,
            ds_max: 0.1,
            ..Default::default()
        };
        let (collect, _) = common::trace_orbits(&problem, 0, &start, settings, &params);
        let last = collect.points.last().unwrap().clone();
        assert!((last.parameter() - 0.3).abs() < 1e-9);
        let folds = collect
            .special
            .iter()
            .filter(|s| s.kind == SpecialKind::FoldOfCycles)
            .count();
        assert_eq!(folds, 1, "{segments} segments");
        ends.push((amplitude(&last), last.y[segments * 2], last.analysis.stable));
    }
    assert!((ends[0].0 - ends[1].0).abs() < 1e-7, "{ends:?}");
    assert!((ends[0].1 - ends[1].1).abs() < 1e-7, "{ends:?}");
    assert_eq!(ends[0].2, ends[1].2);
}

#[test]
fn lorenz_hopf_orbits_are_unstable_and_exist_below_the_hopf_point() {
    // Truth: the Hopf bifurcation of C± at r = 470/19 is subcritical
    // (Sparrow 1982): the orbit branch born there is unstable and lies at
    // r < 470/19.
    let problem = bundled("lorenz");
    let system = problem.system.as_ref();
    let r: f64 = 470.0 / 19.0;
    let b: f64 = 8.0 / 3.0;
    let c = (b * (r - 1.0)).sqrt();
    let x_h = [c, c, r - 1.0];
    let mut parameters = problem.parameters.clone();
    parameters[1] = r;
    let (omega, re, im) =
        bifur::cont::equilibrium::hopf_eigenvector(system, &x_h, &parameters).unwrap();
    let settings = ShootingSettings::for_system(system);
    let start = start_from_hopf(
        system,
        &HopfPoint {
            parameter: r,
            state: &x_h,
            omega,
            re: &re,
            im: &im,
        },
        1e-3,
        &settings,
    )
    .unwrap();
    let params = ContinuationParams {
        parameter_min: 20.0,
        parameter_max: 30.0,
        max_points: 12,
        ..Default::default()
    };
    let (collect, _) = common::trace_orbits(&problem, 1, &start, settings, &params);
    assert!(collect.points.len() >= 10);
    for point in &collect.points[1..] {
        assert!(
            point.parameter() < r,
            "orbit at r = {} above the Hopf point",
            point.parameter()
        );
        assert!(!point.analysis.stable);
    }
}

#[test]
fn switching_at_a_located_special_point() {
    // Truth (problems/pitchfork-cycle.json): the symmetric cycle (cos t, sin t, 0)
    // has H-eigenvalue −exp(πλ) in z, so a BPC at λ = 0; the asymmetric
    // orbits born there have z = ±√λ. And (problems/period-doubling.json):
    // the cycle's multipliers are −exp(2πα), −exp(−2π), so a PD at α = 0; the
    // doubled orbit (period 4π) has max z = √α. Both derived in the files.
    for (name, kind, value_at_end) in [
        ("pitchfork-cycle", SpecialKind::BranchPointOfCycles, 0.5),
        ("period-doubling", SpecialKind::PeriodDoubling, 0.5),
    ] {
        let problem = bundled(name);
        let system = problem.system.as_ref();
        let settings = ShootingSettings::for_system(system);
        let mut parameters = problem.parameters.clone();
        parameters[0] = -0.2;
        let start = start_on_orbit(&problem, &parameters, &[1.0, 0.0, 0.0], 2.0 * PI, &settings);
        let params = ContinuationParams {
            parameter_min: -0.2,
            parameter_max: 0.3,
            ds: 0.05,
            ds_max: 0.1,
            ..Default::default()
        };
        let (collect, orbits) =
            common::trace_orbits(&problem, 0, &start, settings.clone(), &params);
        let special: Vec<_> = collect.special.iter().filter(|s| s.kind == kind).collect();
        assert_eq!(
            special.len(),
            1,
            "{name}: {:?}",
            collect.special.iter().map(|s| s.kind).collect::<Vec<_>>()
        );
        let point = &special[0].point;
        assert!(
            point.parameter().abs() < 1e-6,
            "{name}: located at {}",
            point.parameter()
        );
        // Re-evaluate at the special point to get its eigenvector.
        let mut orbits = orbits;
        let n = system.dimension();
        let mut residual = vec![0.0; point.y.len() - 1];
        let mut jacobian = faer::Mat::zeros(point.y.len() - 1, point.y.len());
        bifur::cont::ContinuationProblem::evaluate(
            &mut orbits,
            &point.y,
            &mut residual,
            &mut jacobian,
        )
        .unwrap();
        let direction = orbits.switching_direction(kind).unwrap();
        let period = orbits.period(&point.y);
        let mut at = problem.parameters.clone();
        at[0] = point.parameter();
        let switch = start_from_switch(
            system,
            &KnownOrbit {
                parameters: &at,
                index: 0,
                state: &point.y[..n],
                period,
            },
            kind,
            &direction,
            1e-2,
            &settings,
        )
        .unwrap();
        let params = ContinuationParams {
            parameter_min: -0.1,
            parameter_max: 0.25,
            ds: 0.01,
            ds_max: 0.05,
            ..Default::default()
        };
        let (collect, _) = common::trace_orbits(&problem, 0, &switch, settings.clone(), &params);
        let last = collect.points.last().unwrap();
        assert!(
            (last.parameter() - 0.25).abs() < 1e-9,
            "{name}: ended at {}",
            last.parameter()
        );
        let z = largest_z(&problem, last, settings.segments);
        assert!((z - value_at_end).abs() < 1e-6, "{name}: max |z| = {z}");
        assert!(
            last.analysis.stable,
            "{name}: the bifurcated orbit is stable"
        );
    }
}

#[test]
fn neimark_sacker_of_the_torus_problem() {
    // Truth (problems/torus.json): multipliers exp(2πα)·exp(±2πi·0.3), so a
    // complex pair leaves the unit circle at α = 0 with argument ±0.6π.
    let problem = bundled("torus");
    let system = problem.system.as_ref();
    let settings = ShootingSettings::for_system(system);
    let start = start_from_orbit(
        system,
        &KnownOrbit {
            parameters: &problem.parameters,
            index: 0,
            state: &[1.0, 0.0, 0.0],
            period: 2.0 * PI,
        },
        OrbitSymmetry::None,
        1.0,
        &settings,
    )
    .unwrap();
    let params = ContinuationParams {
        parameter_min: -0.2,
        parameter_max: 0.2,
        ds: 0.05,
        ds_max: 0.1,
        ..Default::default()
    };
    let (collect, _) = common::trace_orbits(&problem, 0, &start, settings, &params);
    let ns: Vec<_> = collect
        .special
        .iter()
        .filter(|s| s.kind == SpecialKind::NeimarkSacker)
        .collect();
    assert_eq!(
        ns.len(),
        1,
        "{:?}",
        collect.special.iter().map(|s| s.kind).collect::<Vec<_>>()
    );
    let point = &ns[0].point;
    assert!(
        point.parameter().abs() < 1e-6,
        "NS at {}",
        point.parameter()
    );
    let pair = point
        .analysis
        .spectrum
        .iter()
        .find(|z| z[1] > 1e-3)
        .unwrap();
    assert!((pair[1].atan2(pair[0]) - 0.6 * PI).abs() < 1e-6, "{pair:?}");
    assert!((pair[0].hypot(pair[1]) - 1.0).abs() < 1e-6);
    assert!(collect.points.last().map(|p| !p.analysis.stable).unwrap());
}

#[test]
fn symmetry_breaking_of_an_orbit_inside_the_symmetry_plane() {
    // Truth: pitchfork-cycle with S = (x, y, −z) only: the cycle lies in
    // Fix(S) (S x(t) = x(t)); its antisymmetric multiplier exp(2πλ) crosses
    // +1 at λ = 0 (BPC), and the bifurcated orbits have z = ±√λ.
    let base = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/pitchfork-cycle.json"),
    )
    .unwrap();
    let text = base.replace(
        r#""symmetry": {"x": "-x", "y": "-y", "z": "-z"}"#,
        r#""symmetry": {"z": "-z"}"#,
    );
    assert_ne!(text, base);
    let problem = problem_from_text(&text, Path::new("pitchfork-plane.json")).unwrap();
    let system = problem.system.as_ref();
    let settings = ShootingSettings::for_system(system);
    let start = start_on_orbit(
        &problem,
        &problem.parameters,
        &[1.0, 0.0, 0.0],
        2.0 * PI,
        &settings,
    );
    assert_eq!(start.symmetry, OrbitSymmetry::Spatial);
    let params = ContinuationParams {
        parameter_min: -0.2,
        parameter_max: 0.3,
        ds: 0.05,
        ds_max: 0.1,
        ..Default::default()
    };
    let (collect, mut orbits) =
        common::trace_orbits(&problem, 0, &start, settings.clone(), &params);
    let bpc: Vec<_> = collect
        .special
        .iter()
        .filter(|s| s.kind == SpecialKind::BranchPointOfCycles)
        .collect();
    assert_eq!(
        bpc.len(),
        1,
        "{:?}",
        collect.special.iter().map(|s| s.kind).collect::<Vec<_>>()
    );
    let point = &bpc[0].point;
    assert!(
        point.parameter().abs() < 1e-6,
        "BPC at {}",
        point.parameter()
    );
    let direction = bpc[0].data.direction().unwrap().to_vec();
    assert!(
        direction[2].abs() > 0.99,
        "the direction breaks the symmetry: {direction:?}"
    );
    let _ = &mut orbits;
    let mut at = problem.parameters.clone();
    at[0] = point.parameter();
    let switch = start_from_switch(
        system,
        &KnownOrbit {
            parameters: &at,
            index: 0,
            state: &point.y[..3],
            period: point.y[3],
        },
        SpecialKind::BranchPointOfCycles,
        &direction,
        1e-2,
        &settings,
    )
    .unwrap();
    let params = ContinuationParams {
        parameter_min: -0.1,
        parameter_max: 0.25,
        ds: 0.01,
        ds_max: 0.05,
        ..Default::default()
    };
    let (collect, _) = common::trace_orbits(&problem, 0, &switch, settings, &params);
    let last = collect.points.last().unwrap();
    assert!((last.parameter() - 0.25).abs() < 1e-9);
    assert!((last.y[2].abs() - 0.5).abs() < 1e-6, "z = {}", last.y[2]);
}

/// Orbits of radius sqrt(1 − μ²) between two Hopf points at μ = ∓1
/// (r' = r (1 − μ² − r²), θ' = 1 in Cartesian form).
const TWO_HOPF: &str = r#"{"format": "bifur.problem/1", "name": "two-hopf",
 "model": {"kind": "ode", "states": ["x", "y"],
           "definitions": {"a": "1 - mu^2", "r2": "x^2 + y^2"},
           "equations": {"x": "(a - r2)*x - y", "y": "(a - r2)*y + x"}},
 "parameters": {"mu": -2}, "initial_state": {"x": 0, "y": 0}}"#;

#[test]
fn a_periodic_branch_ends_at_the_hopf_point_it_shrinks_onto() {
    // From HB1 (μ = −1) the orbits grow, then shrink onto the equilibrium
    // at μ = 1. Before the end test the branch ran through zero amplitude
    // there and back along the same orbits with the phase mirrored, to
    // HB1 and back again, until it ran out of points (300, measured). Now
    // it ends there, labelled HB, at the Hopf point as the equilibria
    // place it: the located orbit alone is only good to about the last
    // step's size² (zero-size orbits at nearby μ solve the shooting
    // equations too: 1.8e-5, then 2.4e-4 measured), the secant on the
    // equilibria's critical real part to 1e-12 (1e-9 allowed: the
    // equilibrium is solved to Newton's 1e-9). Every orbit on its circle
    // r = sqrt(1 − μ²) to 1e-3.
    let points = branch_between_hopf_points(TWO_HOPF, 1e-3);
    assert!(points.len() < 100, "{} points", points.len());
    let last = points.last().unwrap();
    let size = last["max"]["x"].as_f64().unwrap();
    assert!(size < 1e-9, "the last orbit's size {size}");
    let period = last["period"].as_f64().unwrap();
    assert!(
        (period - std::f64::consts::TAU).abs() < 1e-9,
        "period {period}"
    );
}

/// The orbits of `problem` (x ∈ ±sqrt(1 − μ²) between Hopf points at
/// μ = ∓1) continued from HB1 over μ ∈ [−2, 2] at default settings: the
/// branch must end at the Hopf point μ = 1 (to 1e-9) with every orbit's
/// largest x within `tolerance` of sqrt(1 − μ²). Its points.
fn branch_between_hopf_points(problem: &str, tolerance: f64) -> Vec<serde_json::Value> {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("problem.json"), problem).unwrap();
    let range = ["--par", "mu", "--range", "-2:2"];
    let mut eq = vec!["eq", "problem.json", "-o", "eq.json"];
    eq.extend(range);
    common::succeed(dir.path(), &eq);
    let mut run = vec![
        "continue",
        "problem.json",
        "--from",
        "eq.json",
        "--point",
        "HB1",
        "-o",
        "po.json",
    ];
    run.extend(range);
    let out = common::succeed(dir.path(), &run);
    let branch = common::read(dir.path(), "po.json");
    let stop = branch["stop_reason"].as_str().unwrap();
    assert!(stop.contains("ended at a HB point"), "{stop}\n{out}");
    let points = branch["points"].as_array().unwrap().clone();
    let end = points.last().unwrap()["par"].as_f64().unwrap();
    assert!((end - 1.0).abs() < 1e-9, "ends at μ = {end}");
    for point in &points {
        let mu = point["par"].as_f64().unwrap();
        let half_width = point["max"]["x"].as_f64().unwrap();
        let expected = (1.0 - mu * mu).max(0.0).sqrt();
        assert!(
            (half_width - expected).abs() < tolerance,
            "μ = {mu}: {half_width} against {expected}"
        );
    }
    points
}

/// TWO_HOPF with its second state scaled by 30: the same orbits as
/// ellipses, x ∈ ±sqrt(1 − μ²) and Y 30 times wider.
const TWO_HOPF_ELLIPSES: &str = r#"{"format": "bifur.problem/1", "name": "two-hopf-ellipses",
 "model": {"kind": "ode", "states": ["x", "Y"],
           "definitions": {"a": "1 - mu^2", "r2": "x^2 + (Y/30)^2"},
           "equations": {"x": "(a - r2)*x - Y/30", "Y": "30*((a - r2)*Y/30 + x)"}},
 "parameters": {"mu": -2}, "initial_state": {"x": 0, "Y": 0}}"#;

#[test]
fn eccentric_orbits_run_from_one_hopf_point_to_the_other() {
    // The phase plane goes through the orbit's start, normal to its
    // velocity. Started at the far end of these ellipses the start slid
    // round them and the branch stopped after five orbits at μ = −0.999998
    // ("the tangent turned too sharply", measured); started nearest the
    // equilibrium it stays there. Tolerances: every orbit on x = sqrt(1 −
    // μ²) to 1e-5 (1.1e-6 measured; the shooting's integration tolerance
    // is 1e-9), the end at μ = 1 to 1e-9 as in the circular case.
    branch_between_hopf_points(TWO_HOPF_ELLIPSES, 1e-5);
}

#[test]
fn two_coexisting_cycle_families_and_the_fold_below_a_supercritical_hopf_point() {
    // Truth (problems/two-cycles.json): r' = r (μ − q(r²)), θ' = 1,
    // q(s) = s³ − 3s² + 2s. Cycles where μ = q(s), period 2π; multiplier
    // exp(−4π s q'(s)); folds at μ = ±2/(3√3) (q'(s) = 0 at s = 1 ∓ 1/√3).
    // From the supercritical HB at μ = 0 the branch runs up to LPC1 =
    // +0.3849, back down unstable to LPC2 = −0.3849 and up stable again, so
    // the lowest μ with a stable cycle lies below the Hopf point, at the fold
    // of the large cycles (thesis §4.2's warning), and `continue` must report
    // it. Tolerances: the folds to 1e-8 (the locator's 1e-8 in μ), the
    // period to 1e-7 relative (shooting at rtol 1e-9), the nontrivial
    // multiplier to 1e-4 relative of exp(−4π s q'(s)) with s from the orbit
    // (r = max x on a circle), away from the folds where it crosses 1: the
    // multipliers reach 1e5 on the unstable middle, where the variational
    // equations' error grows with them (measured at most 1.4e-5).
    let dir = tempfile::tempdir().unwrap();
    let problem = common::bundled("two-cycles");
    common::succeed(
        dir.path(),
        &[
            "eq", &problem, "--par", "mu", "--range", "-0.6:0.6", "-o", "eq.json",
        ],
    );
    let report = common::succeed(
        dir.path(),
        &[
            "continue", &problem, "--par", "mu", "--range", "-0.6:0.6", "--from", "eq.json",
            "--point", "HB1", "-o", "po.json",
        ],
    );
    let fold = 2.0 / (3.0 * 3.0f64.sqrt());
    let branch = common::read(dir.path(), "po.json");
    let folds: Vec<f64> = common::fold_parameters(&branch);
    assert_eq!(folds.len(), 2, "{folds:?}");
    assert!((folds[0] - fold).abs() < 1e-8, "{folds:?}");
    assert!((folds[1] + fold).abs() < 1e-8, "{folds:?}");
    assert!(
        report.contains("nonlinear critical value of mu on this branch (lowest mu with a stable orbit): -0.3849001795 (LPC2)"),
        "{report}"
    );
    let q_slope = |s: f64| 3.0 * s * s - 6.0 * s + 2.0;
    let mut checked = 0;
    for point in branch["points"].as_array().unwrap() {
        let period = point["period"].as_f64().unwrap();
        assert!((period / (2.0 * PI) - 1.0).abs() < 1e-7, "{point}");
        let r = point["max"]["x"].as_f64().unwrap();
        let s = r * r;
        let slope = q_slope(s);
        if slope.abs() < 0.05 {
            continue;
        }
        let expected = (-4.0 * PI * s * slope).exp();
        let multipliers = point["multipliers"].as_array().unwrap();
        let nontrivial = multipliers
            .iter()
            .map(|z| z[0].as_f64().unwrap())
            .min_by(|a, b| (a - 1.0).abs().total_cmp(&(b - 1.0).abs()).reverse())
            .unwrap();
        assert!(
            (nontrivial / expected - 1.0).abs() < 1e-4,
            "μ = {}: {nontrivial} against {expected}",
            point["par"]
        );
        assert_eq!(point["stable"].as_bool().unwrap(), slope > 0.0, "{point}");
        checked += 1;
    }
    assert!(checked > 20, "{checked} orbits checked");
}

#[test]
fn a_branch_switch_steps_back_to_the_bifurcation_when_the_first_orbit_has_left_it() {
    // problems/period-doubling.json with the transverse rate beta made
    // beta + gamma a² (a' = alpha a − a³, b' = (beta + gamma a²) b in the
    // frame turning at half the orbit's angle). The doubled orbit a = √α,
    // period 4π, then has the b-multiplier exp(4π(β + γα)): with β = −0.05
    // and γ = 1 it leaves the unit circle at α = 0.05. A first orbit at
    // amplitude 0.5 (α = 0.25) is past that; at 0.05 (α = 0.0025) it is
    // not. The parent at its PD (α = 0) has multipliers 1, −1 and
    // −exp(2πβ).
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/period-doubling.json"),
    )
    .unwrap()
    .replace("beta*", "(beta + gamma*a2)*")
    .replace("\"beta\": -1.0", "\"beta\": -0.05, \"gamma\": 1.0");
    let problem = problem_from_text(&text, Path::new("period-doubling-window.json")).unwrap();
    let system = problem.system.as_ref();
    let settings = ShootingSettings::for_system(system);
    let mut parameters = problem.parameters.clone();
    parameters[0] = 0.0;
    let beta: f64 = -0.05;
    let parent = [[1.0, 0.0], [-1.0, 0.0], [-(2.0 * PI * beta).exp(), 0.0]];
    let point = bifur::cont::branch_switch::SwitchPoint {
        orbit: KnownOrbit {
            parameters: &parameters,
            index: 0,
            state: &[1.0, 0.0, 0.0],
            period: 2.0 * PI,
        },
        kind: SpecialKind::PeriodDoubling,
        direction: &[1.0, 0.0, 0.0],
        multipliers: Some(&parent),
    };
    let params = ContinuationParams {
        parameter_min: -0.1,
        parameter_max: 0.04,
        ds: 0.2,
        ds_max: 0.2,
        max_points: 30,
        ..Default::default()
    };
    let switched =
        bifur::cont::branch_switch::switch_start(system, &point, 0.5, &settings, &params).unwrap();
    // The parent cycle run twice is no new orbit: its half-period defect
    // is zero where the doubled orbit's is 2a (here 2 · 0.05 along x at
    // the start), so a first orbit that Newton took back to the parent is
    // refused like one past the window.
    let doubled = &switched.start.guess;
    let defect =
        bifur::cont::branch_switch::distance_from_parent(system, &point, doubled, &settings)
            .unwrap();
    assert!(
        (defect - 0.1).abs() < 1e-3,
        "doubled orbit's defect {defect}"
    );
    let mut parent_twice = doubled.clone();
    parent_twice[..3].copy_from_slice(&[1.0, 0.0, 0.0]);
    parent_twice[settings.segments * 3] = 4.0 * PI;
    let defect =
        bifur::cont::branch_switch::distance_from_parent(system, &point, &parent_twice, &settings)
            .unwrap();
    assert!(defect < 1e-6, "the parent run twice: defect {defect}");
    assert_eq!(switched.rejected, vec![0.5]);
    assert_eq!(switched.amplitude, 0.05);
    let alpha = *switched.start.guess.last().unwrap();
    // a = 0.05 on the doubled orbit a = √α: α = 0.0025 (the phase
    // condition holds the start near θ = 0, where the displacement is a).
    assert!((alpha - 0.0025).abs() < 1e-6, "first orbit at α = {alpha}");
    // From there, with a first step bounded by the distance to the parent
    // (0.05, not the 0.2 asked), every orbit is a doubled one: max z = √α
    // (the parent has z = 0), to 1e-6.
    let bounded = switched.start.bounded(&params);
    assert_eq!(bounded.ds, 0.05);
    let (collect, _) =
        common::trace_orbits(&problem, 0, &switched.start, settings.clone(), &bounded);
    assert!(collect.points.len() >= 4);
    for point in &collect.points {
        let alpha = point.parameter();
        let z = largest_z(&problem, point, settings.segments);
        assert!(
            alpha > 0.0 && (z - alpha.sqrt()).abs() < 1e-6,
            "α = {alpha}: max z = {z}, the doubled orbit has {}",
            alpha.max(0.0).sqrt()
        );
    }
}

#[test]
fn an_accepted_orbits_tangent_belongs_to_the_phase_condition_moved_to_it() {
    // Accepting an orbit moves the phase condition's plane to its start, and
    // with it the curve of (start, period, parameter) the branch follows.
    // The tangent kept for the next step must be that curve's: the null
    // vector of the Jacobian under the new condition, which is computed here
    // afresh (a bordered solve) at the branch's last point. Van der Pol from
    // mu = 1 to 2.5 changes the cycle's shape enough that the starts slide
    // along their cycles; the tangent under the previous point's plane
    // differs from the fresh one by more than 5e-5 in angle there, the
    // realigned one by rounding. Measured: 1.7e-4 rad and 0 at mu = 2.5.
    let problem = bundled("vanderpol");
    let system = problem.system.as_ref();
    let settings = ShootingSettings::for_system(system);
    let parameters = problem.parameters.clone();
    let period = 6.66328685932313;
    // A start an eighth of a period past the maximum of x, where the flow
    // is oblique to both axes (at the maximum itself the plane is v = 0 for
    // every cycle and nothing slides).
    let samples = bifur::cont::periodic::sample_trajectory(
        system,
        &parameters,
        &[2.008619860874843, 0.0],
        period / 8.0,
        2,
        &settings.integrator,
    )
    .unwrap();
    let x0 = [samples[2], samples[3]];
    let start = start_on_orbit(&problem, &parameters, &x0, period, &settings);
    let params = ContinuationParams {
        parameter_min: 0.5,
        parameter_max: 2.5,
        ds: 0.2,
        ds_max: 0.3,
        max_points: 12,
        ..Default::default()
    };
    let (collect, mut orbits) = common::trace_orbits(&problem, 0, &start, settings, &params);
    let last = collect.points.last().unwrap();
    assert!(last.parameter() > 2.0, "ended at {}", last.parameter());
    let unknowns = last.y.len();
    let mut residual = vec![0.0; unknowns - 1];
    let mut jacobian = faer::Mat::zeros(unknowns - 1, unknowns);
    bifur::cont::ContinuationProblem::evaluate(&mut orbits, &last.y, &mut residual, &mut jacobian)
        .unwrap();
    let mut bordered = faer::Mat::<f64>::zeros(unknowns, unknowns);
    for r in 0..unknowns - 1 {
        for c in 0..unknowns {
            bordered[(r, c)] = jacobian[(r, c)];
        }
    }
    for c in 0..unknowns {
        bordered[(unknowns - 1, c)] = last.tangent[c];
    }
    let mut rhs = vec![0.0; unknowns];
    rhs[unknowns - 1] = 1.0;
    let fresh = bifur::linalg::solve(&bordered, &rhs).unwrap();
    let cosine = |a: &[f64], b: &[f64]| {
        let dot: f64 = a.iter().zip(b).map(|(x, y)| x * y).sum();
        let na: f64 = a.iter().map(|x| x * x).sum::<f64>().sqrt();
        let nb: f64 = b.iter().map(|x| x * x).sum::<f64>().sqrt();
        dot / (na * nb)
    };
    // The same null vector with the plane back at the previous point's start:
    // the tangent the branch would have kept without realignment.
    let previous = &collect.points[collect.points.len() - 2];
    bifur::cont::ContinuationProblem::accept(&mut orbits, &previous.y);
    bifur::cont::ContinuationProblem::evaluate(&mut orbits, &last.y, &mut residual, &mut jacobian)
        .unwrap();
    for r in 0..unknowns - 1 {
        for c in 0..unknowns {
            bordered[(r, c)] = jacobian[(r, c)];
        }
    }
    let old = bifur::linalg::solve(&bordered, &rhs).unwrap();
    let old_angle = (2.0 * (1.0 - cosine(&fresh, &old))).sqrt();
    assert!(
        old_angle > 1e-4,
        "the frames differ by only {old_angle:e} rad"
    );
    let realigned = cosine(&fresh, &last.tangent);
    assert!(
        1.0 - realigned < 1e-9,
        "the kept tangent is {:e} rad from the branch's under the moved phase condition",
        (2.0 * (1.0 - realigned)).sqrt()
    );
}
