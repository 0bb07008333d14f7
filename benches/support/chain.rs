//! The 25-state test model shared by the benchmarks.

use bifur::models::problem_from_text;
use bifur::problem::Problem;
use std::path::Path;

/// N Bautin oscillators coupled through their mean, plus one damped mode
/// driven by the mean: dimension 2N + 1.
pub fn chain_problem(oscillators: usize) -> Problem {
    let mut states = Vec::new();
    let mut equations = Vec::new();
    let mut definitions = Vec::new();
    let mean_x: Vec<String> = (0..oscillators).map(|i| format!("x{i}")).collect();
    let mean_y: Vec<String> = (0..oscillators).map(|i| format!("y{i}")).collect();
    definitions.push(format!(
        "\"mx\": \"({})/{oscillators}\"",
        mean_x.join(" + ")
    ));
    definitions.push(format!(
        "\"my\": \"({})/{oscillators}\"",
        mean_y.join(" + ")
    ));
    for i in 0..oscillators {
        states.push(format!("\"x{i}\", \"y{i}\""));
        definitions.push(format!(
            "\"g{i}\": \"mu + beta*(x{i}^2 + y{i}^2) - (x{i}^2 + y{i}^2)^2\""
        ));
        equations.push(format!("\"x{i}\": \"g{i}*x{i} - y{i} + 0.5*(mx - x{i})\""));
        equations.push(format!("\"y{i}\": \"x{i} + g{i}*y{i} + 0.5*(my - y{i})\""));
    }
    states.push("\"w\"".into());
    equations.push("\"w\": \"-w + mx\"".into());
    let text = format!(
        "{{\"format\": \"bifur.problem/1\", \"name\": \"chain\", \"model\": {{\"kind\": \"ode\", \
         \"states\": [{}], \"definitions\": {{{}}}, \"equations\": {{{}}}}}, \
         \"parameters\": {{\"mu\": 0.2, \"beta\": 1.0}}}}",
        states.join(", "),
        definitions.join(", "),
        equations.join(", ")
    );
    problem_from_text(&text, Path::new("chain.json")).expect("valid generated problem")
}
