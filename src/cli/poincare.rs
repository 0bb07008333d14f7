//! `bifur poincare`: Poincaré section points (a plane crossed in a direction,
//! or every maximum of a state), written as they are found to a
//! `bifur.poincare/1` file.

use super::common::{duration, finite_number};
use super::common::{non_negative, positive, state_index, IntegratorArgs};
use super::progress::DelayedProgress;
use super::{command_line, parse_assignment, ProblemArgs, EXIT_PARTIAL};
use anyhow::{bail, Context, Result};
use bifur::analysis::poincare::{poincare_section, Section, SectionLimits};
use bifur::io::analysis::{PoincareHeader, PointStats, SectionPoint, SectionRecord};
use bifur::io::formats;
use bifur::io::results::ResultFile;
use bifur::io::results::ResultHeader;
use bifur::ode::Direction;
use bifur::system::System;
use clap::Args;
use std::path::PathBuf;

#[derive(Args, Debug)]
pub struct PoincareArgs {
    #[command(flatten)]
    pub problem: ProblemArgs,
    /// The section plane STATE=VALUE[,up|down|either] (default up: crossings
    /// with STATE increasing).
    #[arg(long, allow_hyphen_values = true, conflicts_with = "maxima")]
    pub section: Option<String>,
    /// Instead of a plane, the state at every local maximum of STATE (thesis
    /// fig. 5.8).
    #[arg(long)]
    pub maxima: Option<String>,
    /// Number of section points.
    #[arg(long, default_value_t = 1000)]
    pub points: usize,
    /// Time discarded before the first point [s].
    #[arg(value_parser = duration, long, default_value_t = 100.0)]
    pub transient: f64,
    /// Longest integration after the transient [s].
    #[arg(value_parser = finite_number, long = "t-max", default_value_t = 1e6)]
    pub t_max: f64,
    #[command(flatten)]
    pub integrator: IntegratorArgs,
    /// Output file (bifur.poincare/1).
    #[arg(short, long, default_value = "poincare.json")]
    pub output: PathBuf,
}

/// The section `--section` or `--maxima` names, and its record.
fn section(args: &PoincareArgs, system: &dyn System) -> Result<(Section, SectionRecord)> {
    let names = system.state_names();
    Ok(match (&args.section, &args.maxima) {
        (Some(text), None) => {
            let (plane, direction) = match text.split_once(',') {
                Some((plane, direction)) => (plane, direction.trim()),
                None => (text.as_str(), "up"),
            };
            let (name, value) = parse_assignment(plane, "--section")?;
            let direction = match direction {
                "up" => Direction::Rising,
                "down" => Direction::Falling,
                "either" => Direction::Either,
                other => bail!("--section {text}: direction '{other}' is not up, down or either"),
            };
            let state = state_index(system, name, "--section")?;
            (
                Section::Plane {
                    state,
                    value,
                    direction,
                },
                SectionRecord::Plane {
                    state: names[state].clone(),
                    value,
                    direction: format!("{direction:?}").to_lowercase(),
                },
            )
        }
        (None, Some(name)) => {
            let state = state_index(system, name, "--maxima")?;
            (
                Section::Maximum { state },
                SectionRecord::Maximum {
                    state: names[state].clone(),
                },
            )
        }
        _ => bail!("give the section: --section STATE=VALUE[,up|down|either] or --maxima STATE"),
    })
}

pub fn run(args: PoincareArgs) -> Result<i32> {
    let problem = args.problem.load()?;
    let system = problem.system.as_ref();
    let names = system.state_names();
    let (section, description) = section(&args, system)?;
    if args.points == 0 {
        bail!("--points 0: ask for at least one point");
    }
    let transient = non_negative(args.transient, "--transient")?;
    let t_max = positive(args.t_max, "--t-max")?;
    let params = args.integrator.params()?;
    let header = PoincareHeader {
        header: ResultHeader::new(formats::POINCARE, &problem.name, command_line())
            .with_units(problem.unit_map()),
        states: names.to_vec(),
        parameters: super::common::fixed_parameters(system, &problem.parameters, &[]),
        section: description,
        transient,
    };
    let mut file = ResultFile::create(&args.output, &header, "points")
        .with_context(|| format!("cannot write {}", args.output.display()))?;
    let mut progress = DelayedProgress::new("poincare", args.points as f64);
    let mut write_error = None;
    let result = poincare_section(
        system,
        &problem.parameters,
        &problem.initial_state,
        section,
        SectionLimits {
            count: args.points,
            transient,
            max_time: t_max,
        },
        &params,
        &mut |t, x| {
            let point = SectionPoint {
                t,
                state: x.to_vec(),
            };
            if let Err(e) = file.push(&point) {
                write_error = Some(e);
                return false;
            }
            let done = file.len();
            progress.update(done as f64, || format!("{done} points, t = {t:.3}"));
            true
        },
    );
    progress.finish();
    if let Some(e) = write_error {
        return Err(e).with_context(|| format!("writing {} failed", args.output.display()));
    }
    finish(&args, result.map(|_| ()), &mut file, names, t_max)
}

/// Close the file and say how the section ended; the exit code.
fn finish(
    args: &PoincareArgs,
    result: Result<(), bifur::ode::OdeError>,
    file: &mut ResultFile,
    names: &[String],
    t_max: f64,
) -> Result<i32> {
    let found = file.len();
    let stats = PointStats {
        points: found,
        seconds: None,
    };
    match result {
        Ok(()) => {
            let complete = found == args.points;
            let reason = if complete {
                "all points found".to_string()
            } else {
                format!(
                    "only {found} of {} points within --t-max {t_max}",
                    args.points
                )
            };
            file.finish(&reason, complete, &stats)?;
            println!(
                "{found} section points written to {} ({reason})",
                args.output.display()
            );
            Ok(if complete { 0 } else { EXIT_PARTIAL })
        }
        Err(e) => {
            let message = e.describe(names);
            file.finish(&message, false, &stats)?;
            eprintln!("error: {message}");
            eprintln!(
                "the {found} points found before it are in {}",
                args.output.display()
            );
            Ok(EXIT_PARTIAL)
        }
    }
}
