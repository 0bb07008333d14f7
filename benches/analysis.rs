//! Brute-force tool benchmarks (issue 7). Run: `cargo bench --bench analysis`.
//! Prints a table; figures go to docs/performance.md.
//!
//! 1. A 300-step sweep of the 25-state chain against the same diagram by
//!    continuation (the stable orbits from μ = 0.3 down to the fold, and on).
//! 2. Transient-map cells per second on 1 and 2 threads.

use bifur::analysis::maps::{run_grid, transient_response, TransientSettings};
use bifur::analysis::sweep::{ramp_values, sweep, SweepSettings};
use bifur::cont::orbit_start::{start_from_orbit, KnownOrbit};
use bifur::cont::periodic::{OrbitSymmetry, PeriodicOrbitProblem, ShootingSettings};
use bifur::cont::{
    trace_branch, BranchPoint, ContinuationObserver, ContinuationParams, SpecialPoint,
};
use bifur::ode::IntegratorParams;
use std::time::Instant;

#[path = "support/chain.rs"]
mod chain;
use chain::chain_problem;

#[derive(Default)]
struct Record {
    points: usize,
    lowest: f64,
    special: Vec<(String, f64)>,
}

impl ContinuationObserver for Record {
    fn on_point(&mut self, _index: usize, point: &BranchPoint) -> bool {
        self.points += 1;
        self.lowest = self.lowest.min(point.parameter());
        true
    }
    fn on_special(&mut self, special: &SpecialPoint) {
        self.special
            .push((special.kind.label().to_string(), special.point.parameter()));
    }
}

fn main() {
    println!("| benchmark | figure |");
    println!("|---|---|");
    let chain = chain_problem(12);
    let system = chain.system.as_ref();
    let n = system.dimension();
    assert_eq!(n, 25);
    let mu0 = 0.3;
    let r = ((1.0 + (1.0f64 + 4.0 * mu0).sqrt()) / 2.0).sqrt();
    let mut x0 = vec![0.0; n];
    for i in 0..12 {
        x0[2 * i] = r;
    }
    x0[24] = r / 2.0f64.sqrt();

    // 1a. The sweep: 300 steps of 0.002 from 0.3 to -0.3, 30 s transient
    //     and 20 s record per value (about 8 periods).
    let settings = SweepSettings {
        transient: 30.0,
        record: 20.0,
        observed: vec![0],
        disturbance: vec![],
        integrator: IntegratorParams::default(),
    };
    let values = ramp_values(0.3, -0.3, 0.002);
    let mut parameters = chain.parameters.clone();
    parameters[0] = mu0;
    let mut lowest_oscillating = f64::INFINITY;
    let begin = Instant::now();
    sweep(system, &parameters, 0, &values, &x0, &settings, &mut |p| {
        if p.maxima[0].iter().any(|m| *m > 0.1) {
            lowest_oscillating = lowest_oscillating.min(p.parameter);
        }
        true
    })
    .unwrap();
    let sweep_seconds = begin.elapsed().as_secs_f64();
    println!(
        "| 25-state chain: sweep of {} values (0.3 -> -0.3, transient 30 s + record 20 s each, rtol 1e-8) | {sweep_seconds:.2} s (last oscillation at mu = {lowest_oscillating:.3}) |",
        values.len() - 1
    );

    // 1b. The same diagram by continuation from the orbit at mu = 0.3, down
    //     through the fold and along the unstable orbits, default settings.
    let shooting = ShootingSettings::for_system(system);
    let start = start_from_orbit(
        system,
        &KnownOrbit {
            parameters: &parameters,
            index: 0,
            state: &x0,
            period: 2.0 * std::f64::consts::PI,
        },
        OrbitSymmetry::None,
        -1.0,
        &shooting,
    )
    .unwrap();
    let mut orbits = PeriodicOrbitProblem::new(
        system,
        parameters.clone(),
        0,
        shooting,
        start.symmetry,
        &start.reference,
    );
    let params = ContinuationParams {
        parameter_min: -0.3,
        parameter_max: 0.3,
        max_points: 60,
        ..Default::default()
    };
    let mut record = Record {
        lowest: f64::INFINITY,
        ..Default::default()
    };
    let begin = Instant::now();
    let summary = trace_branch(
        &mut orbits,
        &start.guess,
        &start.constraint,
        &start.orientation,
        &params,
        &mut record,
    )
    .unwrap();
    let continue_seconds = begin.elapsed().as_secs_f64();
    let specials: Vec<String> = record
        .special
        .iter()
        .map(|(l, p)| format!("{l} at {p:.6}"))
        .collect();
    println!(
        "| 25-state chain: the same branch by continuation (stable and unstable, {} orbits, {}; stop: {}) | {continue_seconds:.2} s (sweep time / continuation time = {:.2}) |",
        record.points,
        specials.join(", "),
        summary.stop,
        sweep_seconds / continue_seconds
    );

    // 2. Transient map: 8 x 8 cells, disturbance 0.3 of x0, 30 s + 10 s window.
    let first: Vec<f64> = (0..8).map(|k| -0.4 + 0.1 * k as f64).collect();
    let second: Vec<f64> = (0..8).map(|k| 0.5 + k as f64 / 7.0).collect();
    let transient = TransientSettings {
        disturbance: vec![(0, 0.3)],
        duration: 30.0,
        window: 10.0,
        observed: vec![0, 24],
        integrator: IntegratorParams::default(),
    };
    let start_state = vec![0.0; n];
    for threads in [1, 2] {
        let begin = Instant::now();
        let mut cells = 0;
        run_grid(
            &first,
            &second,
            threads,
            &|_| true,
            |mu, beta| {
                let mut p = chain.parameters.clone();
                p[0] = mu;
                p[1] = beta;
                transient_response(system, &p, &start_state, &transient).unwrap()
            },
            &mut |_| {
                cells += 1;
                true
            },
        )
        .unwrap();
        let seconds = begin.elapsed().as_secs_f64();
        println!(
            "| 25-state chain: transient map, {cells} cells (t = 30 s + 10 s window), {threads} thread(s) | {:.1} cells/s |",
            cells as f64 / seconds
        );
    }
}
