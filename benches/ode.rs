//! Integrator and monodromy benchmarks. Run: `cargo bench --bench ode`.
//! Prints a table; figures go to docs/performance.md.

use bifur::models::load_problem;
use bifur::ode::{
    flow_with_monodromy, Integrator, IntegratorParams, Method, MonodromyMethod, NoObserver,
    SystemOde,
};
use bifur::system::System;
use std::path::Path;
use std::time::Instant;

/// Median wall time [s] of `runs` calls of `work`.
fn median_seconds(runs: usize, mut work: impl FnMut()) -> f64 {
    let mut times: Vec<f64> = (0..runs)
        .map(|_| {
            let start = Instant::now();
            work();
            start.elapsed().as_secs_f64()
        })
        .collect();
    times.sort_by(f64::total_cmp);
    times[runs / 2]
}

/// x' = A x, a chain of 25 states: a tridiagonal, diagonally damped matrix
/// with skew coupling (oscillatory, decaying), with its exact Jacobian.
/// `stiff` adds damping rising from 1 to 1e4 1/s along the chain.
struct LinearChain {
    n: usize,
    names: Vec<String>,
    stiff: bool,
}

impl LinearChain {
    fn entry(&self, i: usize, j: usize) -> f64 {
        if i == j {
            let extra = if self.stiff {
                10f64.powf(4.0 * i as f64 / (self.n - 1) as f64)
            } else {
                0.0
            };
            -0.1 - 0.01 * i as f64 - extra
        } else if j == i + 1 {
            1.0
        } else if i == j + 1 {
            -1.0
        } else {
            0.0
        }
    }
}

impl System for LinearChain {
    fn dimension(&self) -> usize {
        self.n
    }
    fn state_names(&self) -> &[String] {
        &self.names
    }
    fn parameter_names(&self) -> &[String] {
        &[]
    }
    fn default_parameters(&self) -> Vec<f64> {
        Vec::new()
    }
    fn rhs(&self, _t: f64, x: &[f64], _p: &[f64], dx: &mut [f64]) {
        for i in 0..self.n {
            let mut v = self.entry(i, i) * x[i];
            if i + 1 < self.n {
                v += x[i + 1];
            }
            if i > 0 {
                v -= x[i - 1];
            }
            dx[i] = v;
        }
    }
    fn jacobian(&self, _t: f64, _x: &[f64], _p: &[f64], mut jac: faer::MatMut<'_, f64>) {
        for i in 0..self.n {
            for j in 0..self.n {
                jac[(i, j)] = self.entry(i, j);
            }
        }
    }
    fn has_exact_jacobian(&self) -> bool {
        true
    }
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let lorenz = load_problem(&root.join("problems/lorenz.json")).expect("bundled problem");
    let system = lorenz.system.as_ref();
    let params = IntegratorParams {
        rtol: 1e-10,
        atol: 1e-12,
        ..Default::default()
    };
    let ode = SystemOde::new(system, &lorenz.parameters);
    let mut integrator = Integrator::new(params.clone(), 3).unwrap();
    let t_end = 100.0;
    let mut stats = Default::default();
    let seconds = median_seconds(7, || {
        stats = integrator
            .integrate(&ode, 0.0, &lorenz.initial_state, t_end, &mut NoObserver)
            .unwrap()
            .stats;
    });
    println!("| benchmark | figure |");
    println!("|---|---|");
    println!(
        "| DOP853, Lorenz r=28, rtol 1e-10, t = 0..{t_end} | {:.3} ms, {} steps |",
        seconds * 1e3,
        stats.steps
    );
    println!(
        "| DOP853 steps per second (Lorenz) | {:.3e} |",
        stats.steps as f64 / seconds
    );
    println!(
        "| RHS evaluations per second inside DOP853 (Lorenz) | {:.3e} |",
        stats.rhs_evaluations as f64 / seconds
    );
    let mut dx = [0.0; 3];
    let x = [1.0, 2.0, 3.0];
    let calls = 1_000_000;
    let rhs_seconds = median_seconds(5, || {
        for k in 0..calls {
            system.rhs(
                k as f64,
                std::hint::black_box(&x),
                &lorenz.parameters,
                &mut dx,
            );
            std::hint::black_box(&dx);
        }
    });
    println!(
        "| Lorenz RHS evaluation alone (compiled expression) | {:.1} ns |",
        rhs_seconds / calls as f64 * 1e9
    );

    let chain = LinearChain {
        n: 25,
        names: (0..25).map(|i| format!("x{i}")).collect(),
        stiff: false,
    };
    let x0: Vec<f64> = (0..25).map(|i| (i as f64 * 0.3).sin()).collect();
    let monodromy_params = IntegratorParams {
        rtol: 1e-10,
        atol: 1e-12,
        ..Default::default()
    };
    for (label, method) in [
        ("variational equations", MonodromyMethod::Variational),
        (
            "internal numerical differentiation",
            MonodromyMethod::InternalDifferentiation,
        ),
    ] {
        let mut stats = Default::default();
        let seconds = median_seconds(5, || {
            stats = flow_with_monodromy(&chain, &[], 0.0, &x0, 10.0, &monodromy_params, method)
                .unwrap()
                .stats;
        });
        println!(
            "| monodromy matrix, 25-dim linear chain, T = 10, rtol 1e-10, {label} | {:.2} ms ({} steps, {} RHS evaluations) |",
            seconds * 1e3, stats.steps, stats.rhs_evaluations
        );
    }
    let stiff_chain = LinearChain {
        stiff: true,
        ..chain
    };
    let ode = SystemOde::new(&stiff_chain, &[]);
    for method in [Method::Dop853, Method::Auto, Method::Rodas4] {
        let params = IntegratorParams {
            method,
            rtol: 1e-8,
            atol: 1e-10,
            ..Default::default()
        };
        let mut integrator = Integrator::new(params, 25).unwrap();
        let mut stats = Default::default();
        let seconds = median_seconds(5, || {
            stats = integrator
                .integrate(&ode, 0.0, &x0, 10.0, &mut NoObserver)
                .unwrap()
                .stats;
        });
        println!(
            "| stiff 25-dim chain (damping 1 to 1e4 1/s), T = 10, rtol 1e-8, {method} | {:.2} ms ({} steps, {} RHS evaluations, {} Jacobians) |",
            seconds * 1e3, stats.steps, stats.rhs_evaluations, stats.jacobian_evaluations
        );
    }
    println!(
        "(threads available to rayon: {})",
        rayon::current_num_threads()
    );
}
