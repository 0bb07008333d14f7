use bifur::ode::monodromy::{flow_with_sensitivities, MonodromyMethod};
use bifur::ode::{Integrator, IntegratorParams, NoObserver, SystemOde};
use bifur::problem::Problem;
use std::path::Path;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let problem = Problem::load(Path::new(&args[1])).unwrap();
    let branch: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&args[2]).unwrap()).unwrap();
    let k: usize = args[3].parse().unwrap();
    let pt = &branch["points"][k];
    let system = problem.system.as_ref();
    let mut p = problem.parameters.clone();
    let iv = system.parameter_index("V").unwrap();
    p[iv] = pt["par"].as_f64().unwrap();
    let x0: Vec<f64> = pt["state"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
    let half = 0.5 * pt["period"].as_f64().unwrap();
    for (rtol, atol) in [(1e-9, 1e-11), (1e-11, 1e-13)] {
        let mut params = IntegratorParams::default();
        params.rtol = rtol;
        params.atol = atol;
        for par in [None, Some(iv)] {
            let t = std::time::Instant::now();
            let flow = flow_with_sensitivities(system, &p, par, 0.0, &x0, half, &params, MonodromyMethod::Variational).unwrap();
            println!("rtol {rtol:e} par {par:?}: {:?} in {:.3} s", flow.stats, t.elapsed().as_secs_f64());
        }
        let ode = SystemOde::new(system, &p);
        let mut integ = Integrator::new(params, system.dimension()).unwrap();
        let out = integ.integrate(&ode, 0.0, &x0, half, &mut NoObserver).unwrap();
        println!("   state only: {:?}", out.stats);
    }
}
