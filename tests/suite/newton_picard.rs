//! Newton–Picard shooting against dense shooting and the analytic truth.
//!
//! Each normal form gets twelve slaved, damped states `d_j' = a_j (x² − d_j)`
//! (driven by the oscillator, feeding nothing back): its orbits, their
//! bifurcations and the normal form's multipliers are unchanged, and the
//! extra multipliers `exp(−a_j T)` lie on both sides of the bound ρ = 0.5,
//! so the dominant subspace is a proper one (p < n) and the complement
//! is not trivially zero.

use bifur::cont::orbit_start::{
    start_from_hopf, start_from_orbit, HopfPoint, KnownOrbit, OrbitStart,
};
use bifur::cont::periodic::{OrbitSymmetry, ShootingMethod, ShootingSettings, NEWTON_PICARD_BOUND};
use bifur::cont::{ContinuationParams, SpecialKind, SpecialPoint};
use bifur::linalg::Complex;
use bifur::models::problem_from_text;
use bifur::problem::Problem;
use bifur::system::System;
use common::Collect;
use std::f64::consts::PI;
use std::path::Path;

/// Damping rates [1/s] of the slaved states: multipliers over T = 2π from
/// 0.88 down to 1e-22.
const RATES: [f64; 12] = [0.02, 0.05, 0.3, 0.6, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0];

/// The bundled problem `name` with slaved states of damping `rates`
/// (expressions, so they may depend on parameters), driven by its first state.
fn augmented(name: &str, rates: &[String]) -> Problem {
    problem_from_text(
        &augmented_spec(name, rates).to_string(),
        Path::new(&format!("{name}-augmented.json")),
    )
    .unwrap()
}

/// The problem file of [`augmented`].
fn augmented_spec(name: &str, rates: &[String]) -> serde_json::Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("problems/{name}.json"));
    let mut spec: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let model = spec["model"].as_object_mut().unwrap();
    let first = model["states"][0].as_str().unwrap().to_string();
    for (j, rate) in rates.iter().enumerate() {
        let state = format!("d{j}");
        model["states"]
            .as_array_mut()
            .unwrap()
            .push(state.clone().into());
        model["equations"][&state] = format!("({rate})*({first}^2 - {state})").into();
        if let Some(symmetry) = model.get_mut("symmetry") {
            symmetry[&state] = state.clone().into();
        }
    }
    spec
}

/// Three slaved states whose damping grows with μ (crossing ρ = 0.5 along
/// the Bautin branch) and nine fast ones.
fn crossing_rates() -> Vec<String> {
    let mut rates: Vec<String> = (0..3)
        .map(|j| format!("{} + 0.2*mu", 0.20 + 0.01 * f64::from(j)))
        .collect();
    rates.extend([2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 14.0, 16.0, 18.0].map(|a| a.to_string()));
    rates
}

fn fixed_rates() -> Vec<String> {
    RATES.iter().map(|a| a.to_string()).collect()
}

fn settings(system: &dyn System, newton_picard: bool) -> ShootingSettings {
    let mut settings = ShootingSettings::for_system(system);
    if newton_picard {
        settings.method = ShootingMethod::NewtonPicard {
            bound: NEWTON_PICARD_BOUND,
            dense_beyond: None,
        };
    }
    settings
}

/// The branch from `start` with the dense or the Newton–Picard matrix.
fn branch(
    problem: &Problem,
    start: impl Fn(&ShootingSettings) -> OrbitStart,
    newton_picard: bool,
    params: &ContinuationParams,
) -> Collect {
    let settings = settings(problem.system.as_ref(), newton_picard);
    let start = start(&settings);
    common::trace_orbits(problem, 0, &start, settings, params).0
}

fn only(collect: &Collect, kind: SpecialKind) -> &SpecialPoint {
    let found: Vec<_> = collect.special.iter().filter(|s| s.kind == kind).collect();
    assert_eq!(
        found.len(),
        1,
        "{:?}",
        collect.special.iter().map(|s| s.kind).collect::<Vec<_>>()
    );
    found[0]
}

fn modulus(z: &Complex) -> f64 {
    z[0].hypot(z[1])
}

/// Newton–Picard's spectrum against the dense one at the same special
/// point: each dominant multiplier (above the bound) within 1e-6 of a
/// dense one (the Ritz values are iterated to a residual of 1e-8), and
/// every dense multiplier left out below the bound. Multipliers within
/// 1e-3 of 1 are not compared: at a fold the trivial one is double (a
/// Jordan block), and a double eigenvalue moves by the square root of a
/// perturbation — 1e-5 for the 1e-10 by which two located folds differ.
fn same_dominant_multipliers(dense: &[Complex], reduced: &[Complex], bound: f64) {
    assert!(
        reduced.len() < dense.len(),
        "a proper subspace: {} of {}",
        reduced.len(),
        dense.len()
    );
    let near_one = |z: &Complex| (z[0] - 1.0).hypot(z[1]) < 1e-3;
    let mut unmatched: Vec<Complex> = dense.iter().filter(|z| !near_one(z)).copied().collect();
    for z in reduced
        .iter()
        .filter(|z| modulus(z) > bound && !near_one(z))
    {
        let (k, distance) = unmatched
            .iter()
            .enumerate()
            .map(|(k, w)| (k, (z[0] - w[0]).hypot(z[1] - w[1])))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        assert!(distance < 1e-6, "{z:?} against dense {dense:?}");
        unmatched.remove(k);
    }
    let left_out = unmatched.iter().filter(|w| modulus(w) > bound).count();
    assert_eq!(left_out, 0, "dense {dense:?}, reduced {reduced:?}");
}

fn params(min: f64, max: f64, ds: f64) -> ContinuationParams {
    ContinuationParams {
        parameter_min: min,
        parameter_max: max,
        ds,
        ds_max: 0.1,
        ..Default::default()
    }
}

fn bautin_start(problem: &Problem) -> impl Fn(&ShootingSettings) -> OrbitStart + '_ {
    let n = problem.system.dimension();
    move |settings: &ShootingSettings| {
        let mut re = vec![0.0; n];
        let mut im = vec![0.0; n];
        re[0] = 1.0;
        im[1] = -1.0;
        start_from_hopf(
            problem.system.as_ref(),
            &HopfPoint {
                parameter: 0.0,
                state: &vec![0.0; n],
                omega: 1.0,
                re: &re,
                im: &im,
            },
            1e-3,
            settings,
        )
        .unwrap()
    }
}

/// A start on the cycle (cos t, sin t, 0) of `problem`, shot as `symmetry`
/// says (the guess is not yet an orbit, so it cannot be classified).
fn cycle_start(
    problem: &Problem,
    symmetry: OrbitSymmetry,
) -> impl Fn(&ShootingSettings) -> OrbitStart + '_ {
    let n = problem.system.dimension();
    move |settings: &ShootingSettings| {
        // The cycle (cos t, sin t, 0) with the slaved states near their
        // mean, x² averaged: 1/2.
        let mut state = vec![0.5; n];
        state[0] = 1.0;
        state[1] = 0.0;
        state[2] = 0.0;
        start_from_orbit(
            problem.system.as_ref(),
            &KnownOrbit {
                parameters: &problem.parameters,
                index: 0,
                state: &state,
                period: 2.0 * PI,
            },
            symmetry,
            1.0,
            settings,
        )
        .unwrap()
    }
}

#[test]
fn newton_picard_locates_the_bautin_fold_where_dense_shooting_does() {
    // Truth: the fold of cycles at μ = −β²/4 = −0.25 (problems/bautin.json).
    let problem = augmented("bautin", &fixed_rates());
    let params = params(-0.5, 0.5, 0.01);
    let dense = branch(&problem, bautin_start(&problem), false, &params);
    let reduced = branch(&problem, bautin_start(&problem), true, &params);
    let (a, b) = (
        only(&dense, SpecialKind::FoldOfCycles),
        only(&reduced, SpecialKind::FoldOfCycles),
    );
    // 1e-8: both locate the zero of the same tangent component, solved
    // exactly (GMRES to 1e-11), to the locator's tolerance.
    assert!(
        (a.point.parameter() - b.point.parameter()).abs() < 1e-8,
        "dense {} against Newton–Picard {}",
        a.point.parameter(),
        b.point.parameter()
    );
    assert!((b.point.parameter() + 0.25).abs() < 1e-6);
    same_dominant_multipliers(
        &a.point.analysis.spectrum,
        &b.point.analysis.spectrum,
        NEWTON_PICARD_BOUND,
    );
    assert_eq!(b.point.analysis.spectrum_bound, Some(NEWTON_PICARD_BOUND));
    assert_eq!(a.point.analysis.spectrum_bound, None);
    // The same stability along the branch's end.
    assert_eq!(
        dense.points.last().unwrap().analysis.stable,
        reduced.points.last().unwrap().analysis.stable
    );
}

#[test]
fn newton_picard_locates_period_doubling_torus_and_symmetry_breaking() {
    // Truth (the problems' descriptions): PD at α = 0 (period-doubling),
    // NS at α = 0 (torus), BPC at λ = 0 of the half-period symmetric cycle
    // (pitchfork-cycle).
    for (name, kind, symmetry) in [
        (
            "period-doubling",
            SpecialKind::PeriodDoubling,
            OrbitSymmetry::None,
        ),
        ("torus", SpecialKind::NeimarkSacker, OrbitSymmetry::None),
        (
            "pitchfork-cycle",
            SpecialKind::BranchPointOfCycles,
            OrbitSymmetry::HalfPeriod,
        ),
    ] {
        let problem = augmented(name, &fixed_rates());
        let params = params(-0.2, 0.3, 0.05);
        let dense = branch(&problem, cycle_start(&problem, symmetry), false, &params);
        let reduced = branch(&problem, cycle_start(&problem, symmetry), true, &params);
        let (a, b) = (only(&dense, kind), only(&reduced, kind));
        // 1e-8: the multipliers behind the test are Ritz values iterated
        // to residual 1e-8 against the dense eigenvalues; the locator
        // converges superlinearly on both.
        assert!(
            (a.point.parameter() - b.point.parameter()).abs() < 1e-8,
            "{name}: dense {} against Newton–Picard {}",
            a.point.parameter(),
            b.point.parameter()
        );
        assert!(
            b.point.parameter().abs() < 1e-6,
            "{name}: {}",
            b.point.parameter()
        );
        // For the half-period orbit the bound is on H's eigenvalues.
        same_dominant_multipliers(
            &a.point.analysis.spectrum,
            &b.point.analysis.spectrum,
            NEWTON_PICARD_BOUND,
        );
    }
}

#[test]
fn the_subspace_follows_multipliers_across_the_bound() {
    // Three slaved states whose damping grows with μ. Bautin's orbits are
    // half-period symmetric, so their eigenvalues of H are
    // exp(−π(0.20 + 0.01 j + 0.2 μ)) (T/2 = π): they cross ρ = 0.5 at
    // μ = 0.103, 0.053, 0.003, which the branch passes on its unstable part
    // (μ from 0 to the fold at −0.25) and again on its stable part (up to
    // 0.5). The subspace must grow and shrink with them while the fold stays
    // where the dense method finds it, with no spurious special point.
    let problem = augmented("bautin", &crossing_rates());
    let params = params(-0.5, 0.5, 0.01);
    let dense = branch(&problem, bautin_start(&problem), false, &params);
    let reduced = branch(&problem, bautin_start(&problem), true, &params);
    let kinds = |c: &Collect| c.special.iter().map(|s| s.kind).collect::<Vec<_>>();
    assert_eq!(kinds(&dense), kinds(&reduced));
    let (a, b) = (
        only(&dense, SpecialKind::FoldOfCycles),
        only(&reduced, SpecialKind::FoldOfCycles),
    );
    assert!((a.point.parameter() - b.point.parameter()).abs() < 1e-8);
    let sizes: Vec<usize> = reduced
        .points
        .iter()
        .map(|p| p.analysis.spectrum.len())
        .collect();
    let (smallest, largest) = (
        sizes.iter().min().copied().unwrap(),
        sizes.iter().max().copied().unwrap(),
    );
    assert!(
        largest > smallest,
        "the subspace kept {smallest} vectors throughout"
    );
    assert!(largest < problem.system.dimension());
    // At every point the multipliers above the bound are the slaved ones
    // that lie above it there (Bautin's orbits are half-period symmetric:
    // these are H's eigenvalues, exp(−a T/2) with T = 2π), plus the trivial
    // one and the radial one when it is above: none may be missing. Points
    // within 1e-3 of a crossing are not counted (the count flips there).
    for point in &reduced.points {
        let mu = point.parameter();
        let slaved = |j: usize| (-PI * (0.20 + 0.01 * j as f64 + 0.2 * mu)).exp();
        if (0..3).any(|j| (slaved(j) - NEWTON_PICARD_BOUND).abs() < 1e-3) {
            continue;
        }
        let expected = (0..3).filter(|j| slaved(*j) > NEWTON_PICARD_BOUND).count();
        let above = point
            .analysis
            .spectrum
            .iter()
            .filter(|z| modulus(z) > NEWTON_PICARD_BOUND)
            .count();
        assert!(
            (expected + 1..=expected + 2).contains(&above),
            "μ = {mu}: {above} above the bound, {expected} slaved expected: {:?}",
            point.analysis.spectrum
        );
    }
}

#[test]
fn newton_picard_gives_way_to_dense_shooting_where_the_subspace_outgrows_its_limit() {
    // The problem of the test above: the subspace grows along the branch.
    // With a limit below its largest size, the branch goes on densely from
    // the first orbit past the limit (each orbit's spectrum is then
    // complete), records where, and finds the fold where dense does.
    let problem = augmented("bautin", &crossing_rates());
    let n = problem.system.dimension();
    let params = params(-0.5, 0.5, 0.01);
    let start = bautin_start(&problem);
    let limited = |dense_beyond: Option<usize>| {
        let mut settings = settings(problem.system.as_ref(), true);
        settings.method = ShootingMethod::NewtonPicard {
            bound: NEWTON_PICARD_BOUND,
            dense_beyond,
        };
        let start = start(&settings);
        common::trace_orbits(&problem, 0, &start, settings, &params)
    };
    let (free, free_problem) = limited(None);
    assert_eq!(free_problem.dense_from, None);
    let sizes: Vec<usize> = free
        .points
        .iter()
        .map(|p| p.analysis.spectrum.len())
        .collect();
    let largest = *sizes.iter().max().unwrap();
    assert!(largest < n);
    let limit = largest - 1;
    let (adaptive, adaptive_problem) = limited(Some(limit));
    let first_dense = adaptive
        .points
        .iter()
        .position(|p| p.analysis.spectrum.len() == n)
        .expect("a switch to dense shooting");
    assert_eq!(
        adaptive_problem.dense_from,
        Some(adaptive.points[first_dense].parameter())
    );
    for (k, point) in adaptive.points.iter().enumerate() {
        let dense = point.analysis.spectrum_bound.is_none();
        assert_eq!(dense, k >= first_dense, "orbit {k}");
        if !dense {
            assert!(point.analysis.spectrum.len() <= limit, "orbit {k}");
        }
    }
    let dense = branch(&problem, bautin_start(&problem), false, &params);
    let (a, b) = (
        only(&dense, SpecialKind::FoldOfCycles),
        only(&adaptive, SpecialKind::FoldOfCycles),
    );
    // 1e-8 as in the tests above: both locate the same zero exactly.
    assert!((a.point.parameter() - b.point.parameter()).abs() < 1e-8);
}

#[test]
fn continue_chooses_newton_picard_by_size_and_gives_way_to_dense_on_a_wide_subspace() {
    // 42 states (Bautin and 40 slaved ones), twelve of them slow enough
    // that their eigenvalues of the half-period map, exp(−a π), lie above
    // 0.5: with the radial and trivial ones the dominant subspace needs more
    // than 42/4 directions, so the default (Newton–Picard from 40 states)
    // gives way to dense shooting at the first orbit. The file says so, the
    // fold is Bautin's, and a resumed branch is the uninterrupted one.
    let mut rates: Vec<String> = (0..12)
        .map(|j| format!("{}", 0.01 * f64::from(j + 1)))
        .collect();
    rates.extend((0..28).map(|j| format!("{}", 2.0 + 0.5 * f64::from(j))));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("wide.json");
    std::fs::write(&path, augmented_spec("bautin", &rates).to_string()).unwrap();
    let problem = path.to_str().unwrap();
    common::succeed(
        dir.path(),
        &[
            "eq", problem, "--par", "mu", "--range", "-0.5:0.5", "-o", "eq.json",
        ],
    );
    let orbits = |extra: &[&str]| {
        let mut args = vec!["continue", problem, "--par", "mu", "--range", "-0.5:0.5"];
        args.extend_from_slice(extra);
        common::succeed(dir.path(), &args)
    };
    let report = orbits(&["--from", "eq.json", "--point", "HB1", "-o", "full.json"]);
    assert!(
        report.contains("gave way to dense") && report.contains("more than 11 of 42"),
        "{report}"
    );
    let full = common::read(dir.path(), "full.json");
    assert_eq!(full["shooting"]["newton"], "newton-picard");
    assert_eq!(full["shooting"]["dense_beyond"], 11);
    let points = full["points"].as_array().unwrap();
    assert_eq!(full["stats"]["dense_from"], points[0]["par"]);
    for point in points {
        assert!(point.get("unlisted_multipliers_below").is_none());
        assert_eq!(point["multipliers"].as_array().unwrap().len(), 42);
    }
    let fold = full["special"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["type"] == "LPC")
        .unwrap();
    // Bautin's fold of cycles at μ = −β²/4 = −0.25; 1e-6 as in the
    // library tests (the locator's tolerance is far tighter).
    assert!(
        (fold["par"].as_f64().unwrap() + 0.25).abs() < 1e-6,
        "{fold}"
    );
    orbits(&[
        "--from",
        "eq.json",
        "--point",
        "HB1",
        "--max-points",
        "10",
        "-o",
        "part.json",
    ]);
    orbits(&["--resume", "part.json", "-o", "resumed.json"]);
    let resumed = common::read(dir.path(), "resumed.json");
    let again = resumed["points"].as_array().unwrap();
    assert_eq!(points.len(), again.len());
    assert_eq!(resumed["stats"]["dense_from"], full["stats"]["dense_from"]);
    for (k, (p, q)) in points.iter().zip(again).enumerate() {
        // Both runs shoot these orbits densely from the same tracer state:
        // the same numbers to 1e-10 relative, as for dense branches.
        let (a, b) = (p["par"].as_f64().unwrap(), q["par"].as_f64().unwrap());
        assert!(
            (a - b).abs() <= 1e-10 * a.abs().max(1e-3),
            "orbit {k}: {a} against {b}"
        );
    }
}

use crate::common;

#[test]
fn continue_records_the_method_and_the_bound_and_refuses_what_it_cannot_do() {
    let dir = tempfile::tempdir().unwrap();
    common::bautin_branches(dir.path(), &["--method", "newton-picard"]);
    let branch = common::read(dir.path(), "po.json");
    assert_eq!(branch["shooting"]["newton"], "newton-picard");
    assert_eq!(branch["shooting"]["multiplier_bound"], 0.5);
    // Bautin's orbits are half-period symmetric: the bound 0.5 on H's
    // eigenvalues is 0.25 on the multipliers.
    let point = &branch["points"][3];
    assert_eq!(point["unlisted_multipliers_below"], 0.25);
    let fold = branch["special"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["label"] == "LPC1")
        .unwrap();
    assert!(
        (fold["par"].as_f64().unwrap() + 0.25).abs() < 1e-6,
        "{fold}"
    );
    // Dense files say so and carry no bound.
    common::bautin_branches(dir.path(), &["--method", "dense"]);
    let branch = common::read(dir.path(), "po.json");
    assert_eq!(branch["shooting"]["newton"], "dense");
    assert!(branch["shooting"].get("multiplier_bound").is_none());
    assert!(branch["points"][3]
        .get("unlisted_multipliers_below")
        .is_none());
    // What Newton–Picard cannot do is refused, naming the option.
    for extra in [
        &["--method", "newton-picard", "--shooting", "multiple"][..],
        &["--method", "newton-picard", "--monodromy", "ind"][..],
        &["--multiplier-bound", "1.5"][..],
    ] {
        let problem = common::bundled("bautin");
        let mut args = vec![
            "continue",
            &problem,
            "--par",
            "mu",
            "--range",
            "-0.5:0.5",
            "--from",
            "eq.json",
            "--point",
            "HB1",
            "-o",
            "other.json",
        ];
        args.extend_from_slice(extra);
        let out = common::bifur(dir.path(), &args);
        assert_eq!(out.status.code(), Some(2), "{extra:?}");
        let message = String::from_utf8_lossy(&out.stderr);
        assert!(
            message.contains(extra[0]) || message.contains(extra[2]),
            "{message}"
        );
        assert!(!dir.path().join("other.json").exists());
    }
}

/// The modulus-sorted multipliers of a branch file's special point.
fn moduli(special: &serde_json::Value) -> Vec<f64> {
    let mut m: Vec<f64> = special["multipliers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|z| {
            let parts = common::numbers(z);
            parts[0].hypot(parts.get(1).copied().unwrap_or(0.0))
        })
        .collect();
    m.sort_by(|a, b| b.total_cmp(a));
    m
}

#[test]
#[ignore = "8 minutes: the README job's KERF branch twice, dense and Newton-Picard"]
fn newton_picard_finds_the_kerf_fold_where_dense_shooting_does() {
    // Issue 17: on the KERF branch Newton-Picard (forced; 16 of 25
    // directions dominant, so dense is the default there) locates LPC1 to
    // 1e-8 relative of dense shooting and gives its dominant multipliers to
    // 1e-6. Measured 2026-12-21: LPC1 28.9921841501 against 28.9921841503
    // (8e-12), the multipliers above 0.5 to 3e-7, the Jordan pair at 1
    // aside (its √ε splitting); 462 s against 66 s.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let problem = common::bundled("kerf-half-car");
    common::succeed(
        d,
        &[
            "eq", &problem, "--par", "V", "--range", "5:200", "-o", "eq.json",
        ],
    );
    let mut folds = Vec::new();
    for method in ["dense", "newton-picard"] {
        let output = format!("po-{method}.json");
        common::succeed(
            d,
            &[
                "continue",
                &problem,
                "--par",
                "V",
                "--range",
                "5:200",
                "--from",
                "eq.json",
                "--point",
                "HB1",
                "--max-points",
                "70",
                "--method",
                method,
                "-o",
                &output,
            ],
        );
        let branch = common::read(d, &output);
        let fold = branch["special"]
            .as_array()
            .unwrap()
            .iter()
            .find(|s| s["label"] == "LPC1")
            .unwrap_or_else(|| panic!("{method}: no LPC1"))
            .clone();
        folds.push(fold);
    }
    let (dense, reduced) = (&folds[0], &folds[1]);
    let (a, b) = (
        dense["par"].as_f64().unwrap(),
        reduced["par"].as_f64().unwrap(),
    );
    assert!((a - b).abs() < 1e-8 * a, "LPC1 {a} (dense) against {b}");
    let (ma, mb) = (moduli(dense), moduli(reduced));
    let dominant: Vec<f64> = ma
        .iter()
        .copied()
        .filter(|m| *m > NEWTON_PICARD_BOUND && (m - 1.0).abs() > 1e-3)
        .collect();
    assert!(!dominant.is_empty());
    for m in dominant {
        let nearest = mb
            .iter()
            .map(|n| (n - m).abs())
            .fold(f64::INFINITY, f64::min);
        assert!(
            nearest < 1e-6,
            "multiplier {m}: nearest Newton-Picard one {nearest} away"
        );
    }
}
