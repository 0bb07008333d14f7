//! Two-parameter continuation benchmarks (issue 6). Run:
//! `cargo bench --bench fold2`. Prints a table; figures go to
//! docs/performance.md.
//!
//! 1. Points per second along the Bautin LPC curve (β from 1 to 2 and 0.2).
//! 2. The 25-state chain: seconds per fold2 point against seconds per fold
//!    found "the slow way" (a one-parameter continuation from a large orbit
//!    down to the fold at each fixed β).

use bifur::cont::fold_curve::{CycleCurve, CycleCurveKind};
use bifur::cont::orbit_start::{start_from_orbit, KnownOrbit};
use bifur::cont::periodic::{OrbitSymmetry, PeriodicOrbitProblem, ShootingSettings};
use bifur::cont::{
    trace_branch, BranchPoint, ContinuationObserver, ContinuationParams, SpecialKind, SpecialPoint,
};
use bifur::models::load_problem;
use bifur::system::System;
use std::path::Path;
use std::time::Instant;

#[path = "support/chain.rs"]
mod chain;
use chain::chain_problem;

/// Counts points; with `stop_at_fold`, keeps the first LPC and stops.
struct Watch {
    points: usize,
    stop_at_fold: bool,
    fold: Option<Vec<f64>>,
}

impl ContinuationObserver for Watch {
    fn on_point(&mut self, _index: usize, _point: &BranchPoint) -> bool {
        self.points += 1;
        !(self.stop_at_fold && self.fold.is_some())
    }
    fn on_special(&mut self, special: &SpecialPoint) {
        if special.kind == SpecialKind::FoldOfCycles && self.fold.is_none() {
            self.fold = Some(special.point.y.clone());
        }
    }
}

/// The fold at fixed β by one-parameter continuation from the in-phase
/// orbit at μ = 0.3: the fold's unknowns, the number of orbits computed.
fn slow_way<'s>(
    system: &'s dyn System,
    parameters: &[f64],
    x0: &[f64],
    symmetry: OrbitSymmetry,
    settings: &ShootingSettings,
) -> (PeriodicOrbitProblem<'s, dyn System + 's>, Vec<f64>, usize) {
    let start = start_from_orbit(
        system,
        &KnownOrbit {
            parameters,
            index: 0,
            state: x0,
            period: 2.0 * std::f64::consts::PI,
        },
        symmetry,
        -1.0,
        settings,
    )
    .unwrap();
    let mut orbits = PeriodicOrbitProblem::new(
        system,
        parameters.to_vec(),
        0,
        settings.clone(),
        start.symmetry,
        &start.reference,
    );
    let params = ContinuationParams {
        parameter_min: -1.0,
        parameter_max: 1.0,
        max_points: 200,
        ..Default::default()
    };
    let mut watch = Watch {
        points: 0,
        stop_at_fold: true,
        fold: None,
    };
    trace_branch(
        &mut orbits,
        &start.guess,
        &start.constraint,
        &start.orientation,
        &params,
        &mut watch,
    )
    .unwrap();
    let fold = watch.fold.expect("a fold on the way down");
    (orbits, fold, watch.points)
}

fn in_phase_orbit(n: usize, oscillators: usize, mu: f64, beta: f64) -> Vec<f64> {
    let r = ((beta + (beta * beta + 4.0 * mu).sqrt()) / 2.0).sqrt();
    let mut x0 = vec![0.0; n];
    for i in 0..oscillators {
        x0[2 * i] = r;
    }
    if n > 2 * oscillators {
        x0[n - 1] = r / 2.0f64.sqrt();
    }
    x0
}

fn fold_curve_rate(
    system: &dyn System,
    parameters: &[f64],
    x0: &[f64],
    symmetry: OrbitSymmetry,
    range: (f64, f64),
    max_points: usize,
) -> (f64, usize, f64) {
    let settings = ShootingSettings::for_system(system);
    let (inner, fold, _) = slow_way(system, parameters, x0, symmetry, &settings);
    let mut curve = CycleCurve::new(inner, CycleCurveKind::Fold, 1, &fold).unwrap();
    let guess = curve.initial_guess(&fold);
    let m = guess.len();
    let mut constraint = vec![0.0; m];
    constraint[m - 1] = 1.0;
    let params = ContinuationParams {
        parameter_min: range.0,
        parameter_max: range.1,
        max_points,
        ds_max: 0.05,
        ..Default::default()
    };
    let mut watch = Watch {
        points: 0,
        stop_at_fold: false,
        fold: None,
    };
    let begin = Instant::now();
    trace_branch(
        &mut curve,
        &guess,
        &constraint,
        &constraint,
        &params,
        &mut watch,
    )
    .unwrap();
    let seconds = begin.elapsed().as_secs_f64();
    (seconds, watch.points, fold[fold.len() - 1])
}

fn main() {
    println!("| benchmark | figure |");
    println!("|---|---|");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let bautin = load_problem(&root.join("problems/bautin.json")).unwrap();
    let system = bautin.system.as_ref();
    let mut parameters = bautin.parameters.clone();
    parameters[0] = 0.3;
    let x0 = in_phase_orbit(2, 1, 0.3, 1.0);
    let (seconds, points, _) = fold_curve_rate(
        system,
        &parameters,
        &x0,
        OrbitSymmetry::HalfPeriod,
        (0.2, 2.0),
        300,
    );
    println!(
        "| Bautin LPC curve, beta 1 -> 2, symmetric half-period shooting ({points} points) | {:.0} points/s |",
        points as f64 / seconds
    );

    let chain = chain_problem(12);
    let system = chain.system.as_ref();
    let n = system.dimension();
    let mut parameters = chain.parameters.clone();
    parameters[0] = 0.3;
    let x0 = in_phase_orbit(n, 12, 0.3, 1.0);
    let (seconds, points, _) = fold_curve_rate(
        system,
        &parameters,
        &x0,
        OrbitSymmetry::None,
        (1.0, 1.5),
        20,
    );
    let per_point = seconds / points as f64;
    println!(
        "| 25-state chain: fold2 along the LPC curve, beta 1 -> 1.5 ({points} points) | {:.3} s per point |",
        per_point
    );
    let settings = ShootingSettings::for_system(system);
    let mut slow = Vec::new();
    for beta in [1.1, 1.25, 1.4] {
        parameters[1] = beta;
        let x0 = in_phase_orbit(n, 12, 0.3, beta);
        let begin = Instant::now();
        let (_, fold, orbits) = slow_way(system, &parameters, &x0, OrbitSymmetry::None, &settings);
        let seconds = begin.elapsed().as_secs_f64();
        let mu = fold[fold.len() - 1];
        println!(
            "| 25-state chain: the slow way at beta = {beta} ({orbits} orbits from mu = 0.3 to the fold at {mu:.8}; exact -beta^2/4 = {:.8}) | {seconds:.3} s |",
            -beta * beta / 4.0
        );
        slow.push(seconds);
    }
    let mean_slow = slow.iter().sum::<f64>() / slow.len() as f64;
    println!(
        "| 25-state chain: slow way / fold2, seconds per fold | {:.1} |",
        mean_slow / per_point
    );
}
