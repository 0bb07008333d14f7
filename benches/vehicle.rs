//! Railway vehicle benchmarks (issue 5). Run: `cargo bench --bench vehicle`.
//! RHS and Jacobian cost of the bundled vehicles (2 to 121 states), and a
//! 10 s simulation of each at 50 m/s (repetitions fewer for the larger
//! ones, so the run stays near a minute).

use bifur::models::load_problem;
use bifur::ode::{Integrator, IntegratorParams, NoObserver, SystemOde};
use std::path::Path;
use std::time::Instant;

fn main() {
    println!("| benchmark | figure |");
    println!("|---|---|");
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for name in [
        "wheelset-conical",
        "wheelset",
        "cooperrider",
        "kerf-half-car",
        "kerf-half-car-track",
        "two-car-test-vehicle",
    ] {
        let problem = load_problem(&root.join(format!("problems/{name}.json"))).unwrap();
        let system = problem.system.as_ref();
        let n = system.dimension();
        let mut p = problem.parameters.clone();
        p[system.parameter_index("V").unwrap()] = 50.0;
        let x: Vec<f64> = (0..n).map(|i| 1e-3 * (i as f64 + 1.0)).collect();
        let mut dx = vec![0.0; n];
        // Fewer repetitions above KERF's 25 states.
        let scale = (n as f64 / 25.0).max(1.0);
        let count = (2_000_000.0 / scale) as usize;
        // The parameters bound once, as integrations and Newton steps do.
        let bound = system.bind(&p);
        let begin = Instant::now();
        for _ in 0..count {
            bound.rhs(0.0, std::hint::black_box(&x), &mut dx);
        }
        let rhs = begin.elapsed().as_secs_f64() / count as f64;
        let mut jac = vec![0.0; n * n];
        let count = (200_000.0 / scale) as usize;
        let begin = Instant::now();
        for _ in 0..count {
            let rows = faer::MatMut::from_row_major_slice_mut(&mut jac, n, n);
            bound.jacobian(0.0, std::hint::black_box(&x), rows);
        }
        let jacobian = begin.elapsed().as_secs_f64() / count as f64;
        let begin = Instant::now();
        let differences = ((count / 4) as f64 / scale) as usize;
        for _ in 0..differences {
            bifur::system::central_difference_jacobian(
                system,
                0.0,
                std::hint::black_box(&x),
                &p,
                faer::MatMut::from_row_major_slice_mut(&mut jac, n, n),
            );
        }
        let whole = begin.elapsed().as_secs_f64() / differences as f64;
        let mut x0 = problem.initial_state.clone();
        x0[0] = 5e-3;
        let ode = SystemOde::new(system, &p);
        let mut integrator = Integrator::new(IntegratorParams::default(), n).unwrap();
        let begin = Instant::now();
        let outcome = integrator
            .integrate(&ode, 0.0, &x0, 10.0, &mut NoObserver)
            .unwrap();
        let simulation = begin.elapsed().as_secs_f64();
        println!(
            "| {name} ({n} states): RHS evaluation | {:.0} ns |",
            rhs * 1e9
        );
        println!(
            "| {name}: Jacobian (exact: affine part cached, contact by forward-mode differentiation) | {:.2} µs |",
            jacobian * 1e6
        );
        println!(
            "| {name}: Jacobian by central differences of the whole RHS ({} RHS) | {:.2} µs |",
            2 * n,
            whole * 1e6
        );
        println!(
            "| {name}: 10 s simulation at 50 m/s, DOP853 rtol 1e-8 ({} steps) | {:.2} ms |",
            outcome.stats.steps,
            simulation * 1e3
        );
    }
}
