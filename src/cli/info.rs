//! `bifur info`: what a problem holds.

use super::ProblemArgs;
use anyhow::Result;
use clap::Args;

#[derive(Args, Debug)]
pub struct InfoArgs {
    #[command(flatten)]
    pub problem: ProblemArgs,
}

pub fn run(args: InfoArgs) -> Result<i32> {
    let problem = args.problem.load()?;
    let system = problem.system.as_ref();
    println!("problem {} ({})", problem.name, problem.file.display());
    if let Some(description) = &problem.description {
        println!("  {description}");
    }
    if let Some(source) = &problem.source {
        println!("source: {source}");
    }
    println!("states ({}):", system.dimension());
    for (name, value) in system.state_names().iter().zip(&problem.initial_state) {
        let unit = problem
            .unit(name)
            .map(|u| format!(" [{u}]"))
            .unwrap_or_default();
        println!("  {name}{unit}  (initial {value})");
    }
    println!("parameters ({}):", system.parameter_names().len());
    for (name, value) in system.parameter_names().iter().zip(&problem.parameters) {
        let unit = problem
            .unit(name)
            .map(|u| format!(" [{u}]"))
            .unwrap_or_default();
        println!("  {name} = {value}{unit}");
    }
    match system.symmetry() {
        Some(symmetry) => {
            let names = system.state_names();
            let maps: Vec<String> = (0..system.dimension())
                .map(|i| {
                    let sign = if symmetry.sign[i] < 0.0 { "-" } else { "" };
                    format!("{} -> {sign}{}", names[i], names[symmetry.target[i]])
                })
                .collect();
            println!("symmetry (Z2): {}", maps.join(", "));
        }
        None => println!("symmetry: none"),
    }
    println!(
        "time: {}",
        if system.is_autonomous() {
            "autonomous (equilibria and periodic orbits apply)"
        } else {
            "the right-hand side depends on time (t in an equation, track irregularities or a curve layout): simulate only"
        }
    );
    println!(
        "jacobian: {}",
        if system.has_exact_jacobian() {
            "exact (symbolic, or forward-mode differentiation for vehicles)"
        } else {
            "central differences"
        }
    );
    Ok(0)
}
