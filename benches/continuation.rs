//! Continuation benchmarks. Run: `cargo bench --bench continuation`.
//! Prints a table; figures go to docs/performance.md.

use bifur::cont::equilibrium::EquilibriumProblem;
use bifur::cont::orbit_start::{start_from_hopf, start_from_orbit, HopfPoint, KnownOrbit};
use bifur::cont::periodic::{OrbitSymmetry, PeriodicOrbitProblem, ShootingSettings};
use bifur::cont::{
    trace_branch, BranchPoint, ContinuationObserver, ContinuationParams, SpecialPoint,
};
use bifur::models::load_problem;
use std::path::Path;
use std::time::Instant;

#[path = "support/chain.rs"]
mod chain;
use chain::chain_problem;

#[derive(Default)]
struct Count {
    points: usize,
    special: usize,
}

impl ContinuationObserver for Count {
    fn on_point(&mut self, _index: usize, _point: &BranchPoint) -> bool {
        self.points += 1;
        true
    }
    fn on_special(&mut self, _special: &SpecialPoint) {
        self.special += 1;
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    println!("| benchmark | figure |");
    println!("|---|---|");

    // 1. Bautin: equilibria to HB1, then HB1 -> LPC1 -> mu = 0.5, defaults.
    let bautin = load_problem(&root.join("problems/bautin.json")).unwrap();
    let system = bautin.system.as_ref();
    let mut times = Vec::new();
    let mut points = 0;
    for _ in 0..7 {
        let start = Instant::now();
        let mut eq = EquilibriumProblem::new(system, bautin.parameters.clone(), 0);
        let params = ContinuationParams {
            parameter_min: -0.5,
            parameter_max: 0.5,
            ..Default::default()
        };
        let mut count = Count::default();
        trace_branch(
            &mut eq,
            &[0.0, 0.0, -0.1],
            &[0.0, 0.0, 1.0],
            &[0.0, 0.0, 1.0],
            &params,
            &mut count,
        )
        .unwrap();
        let settings = ShootingSettings::for_system(system);
        let orbit = start_from_hopf(
            system,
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
        let mut orbits = PeriodicOrbitProblem::new(
            system,
            vec![0.0, 1.0],
            0,
            settings,
            orbit.symmetry,
            &orbit.reference,
        );
        let mut count = Count::default();
        trace_branch(
            &mut orbits,
            &orbit.guess,
            &orbit.constraint,
            &orbit.orientation,
            &params,
            &mut count,
        )
        .unwrap();
        assert_eq!(count.special, 1);
        points = count.points;
        times.push(start.elapsed().as_secs_f64());
    }
    println!("| Bautin: equilibria to HB1, then orbits HB1 -> LPC1 -> mu = 0.5 (defaults, {points} orbits) | {:.1} ms |", median(times) * 1e3);

    // 2. 25-dimensional chain: time per converged periodic point, 1 segment
    //    and 8 segments on 1 and 2 threads.
    let chain = chain_problem(12);
    let system = chain.system.as_ref();
    assert_eq!(system.dimension(), 25);
    let r = ((1.0 + (1.0f64 + 4.0 * 0.2).sqrt()) / 2.0).sqrt();
    let mut x0 = vec![0.0; 25];
    for i in 0..12 {
        x0[2 * i] = r;
    }
    x0[24] = r / 2.0f64.sqrt();
    for (segments, threads) in [(1usize, 1usize), (1, 2), (8, 1), (8, 2)] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let (seconds, count) = pool.install(|| {
            let mut settings = ShootingSettings::for_system(system);
            settings.segments = segments;
            let parameters = chain.parameters.clone();
            let start = start_from_orbit(
                system,
                &KnownOrbit {
                    parameters: &parameters,
                    index: 0,
                    state: &x0,
                    period: 2.0 * std::f64::consts::PI,
                },
                OrbitSymmetry::None,
                1.0,
                &settings,
            )
            .unwrap();
            let mut orbits = PeriodicOrbitProblem::new(
                system,
                parameters,
                0,
                settings,
                start.symmetry,
                &start.reference,
            );
            let params = ContinuationParams {
                parameter_min: 0.0,
                parameter_max: 2.0,
                max_points: 20,
                ..Default::default()
            };
            let mut count = Count::default();
            let begin = Instant::now();
            trace_branch(
                &mut orbits,
                &start.guess,
                &start.constraint,
                &start.orientation,
                &params,
                &mut count,
            )
            .unwrap();
            (begin.elapsed().as_secs_f64(), count.points)
        });
        println!(
            "| 25-dim coupled-oscillator chain, {segments} segment(s), {threads} thread(s): time per converged orbit ({count} orbits) | {:.1} ms |",
            seconds / count as f64 * 1e3
        );
    }
}
