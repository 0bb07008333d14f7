//! `bifur continue --resume FILE` and `bifur eq --resume FILE`: take up a
//! branch where an earlier run stopped (interrupted, killed, or out of
//! points), from the tracer's state the file keeps after each point.

use super::common::check_branch_problem;
use anyhow::{anyhow, bail, Context, Result};
use bifur::cont::periodic::OrbitSymmetry;
use bifur::cont::ResumeState;
use bifur::io::branch::{
    read_branch_with_fields, BranchFile, BranchKind, ShootingRecord, StartRecord,
};
use bifur::io::recorders::{EarlierRun, Labelled};
use bifur::problem::Problem;
use serde_json::Value;
use std::path::Path;

/// What an earlier file of a branch gives a resumed run.
pub struct Resumed {
    /// The tracer's state after the file's last point.
    pub state: ResumeState,
    /// How the file's orbits were shot (the run must use the same).
    pub shooting: ShootingRecord,
    /// The symmetry the orbits were solved with.
    pub symmetry: OrbitSymmetry,
    /// Where the branch first started.
    pub start: StartRecord,
    /// The file's points and special points, to be written again first.
    pub points: Vec<Value>,
    /// The file's special points.
    pub special: Vec<Value>,
    /// The special points as the run reports them.
    pub labels: Vec<Labelled>,
    /// `(parameter, stable)` of every orbit written.
    pub stability: Vec<(f64, bool)>,
    /// Newton–Picard that gave way to dense shooting: the parameter of the
    /// file's first orbit shot densely (the run goes on densely).
    pub dense_from: Option<f64>,
}

/// Read `path`, a periodic branch of `problem` continued in `parameter`;
/// the file's fixed parameters are set on `problem`.
pub fn read_resumed(path: &Path, problem: &mut Problem, parameter: &str) -> Result<Resumed> {
    let (branch, mut raw) = open_resumed(path, problem, parameter, BranchKind::Periodic)?;
    let state: ResumeState = serde_json::from_value(field(&mut raw, "resume").unwrap_or_default())
        .with_context(|| format!("{}: field 'resume'", path.display()))?;
    let shooting: ShootingRecord =
        serde_json::from_value(field(&mut raw, "shooting").unwrap_or(Value::Null))
            .with_context(|| format!("{}: field 'shooting'", path.display()))?;
    let symmetry = match shooting.orbit_symmetry.as_str() {
        "halfperiod" => OrbitSymmetry::HalfPeriod,
        "spatial" => OrbitSymmetry::Spatial,
        "none" => OrbitSymmetry::None,
        other => bail!(
            "{}: field 'shooting.orbit_symmetry': '{other}' is not a symmetry",
            path.display()
        ),
    };
    let start: StartRecord =
        serde_json::from_value(field(&mut raw, "start").unwrap_or_default()).unwrap_or_default();
    // (x_0 … x_(m−1), T, p): the shooting unknowns and the parameter.
    let unknowns = shooting.segments * problem.system.dimension() + 2;
    if state.y.len() != unknowns || state.tangent.len() != unknowns || !state.ds.is_finite() {
        bail!(
            "{}: field 'resume': y and tangent need {unknowns} values each ({} segments of {} states, the period, the parameter) and ds a number; found {} and {}",
            path.display(),
            shooting.segments,
            problem.system.dimension(),
            state.y.len(),
            state.tangent.len()
        );
    }
    let points = as_list(field(&mut raw, "points"));
    let special = as_list(field(&mut raw, "special"));
    if points.len() != state.points {
        bail!(
            "{}: {} points written but the resume state is after point {}",
            path.display(),
            points.len(),
            state.points
        );
    }
    let stability = branch
        .points
        .iter()
        .map(|p| (p.par, p.stable.unwrap_or(false)))
        .collect();
    let labels = branch
        .special
        .iter()
        .map(|s| Labelled {
            label: s.label.clone(),
            parameter: s.par,
            stable: s.stable.unwrap_or(false),
            index: s.index.unwrap_or(0),
            omega: None,
            mode: None,
        })
        .collect();
    // Newton–Picard orbits say how small their unlisted multipliers are;
    // the first orbit that lists them all was shot densely.
    let dense_from = if shooting.dense_beyond.is_some() {
        points
            .iter()
            .find(|p| p.get("unlisted_multipliers_below").is_none())
            .and_then(|p| p["par"].as_f64())
    } else {
        None
    };
    Ok(Resumed {
        dense_from,
        state,
        shooting,
        symmetry,
        start,
        points,
        special,
        labels,
        stability,
    })
}

fn field(raw: &mut Value, name: &str) -> Option<Value> {
    raw.get_mut(name).map(Value::take)
}

fn as_list(value: Option<Value>) -> Vec<Value> {
    match value {
        Some(Value::Array(list)) => list,
        _ => Vec::new(),
    }
}

/// Read `path`, a branch of `kind` of `problem` continued in `parameter`
/// that keeps a resume state; the file's fixed parameters are set on
/// `problem`.
fn open_resumed(
    path: &Path,
    problem: &mut Problem,
    parameter: &str,
    kind: BranchKind,
) -> Result<(BranchFile, Value)> {
    let (branch, raw) = read_branch_with_fields(path)?;
    check_branch_problem(&branch, problem, path)?;
    if branch.kind != kind || branch.parameter != parameter {
        bail!(
            "{}: --resume takes a {kind:?} branch continued in {parameter}; this is a {:?} branch in {}",
            path.display(),
            branch.kind,
            branch.parameter
        );
    }
    for (name, value) in branch.fixed.iter() {
        problem
            .set_parameter(name, *value)
            .map_err(|e| anyhow!("{}: {e}", path.display()))?;
    }
    if raw.get("resume").is_none() {
        bail!(
            "{}: no 'resume' state (the file was written before bifur 0.2); recompute the branch",
            path.display()
        );
    }
    Ok((branch, raw))
}

/// Read `path`, an equilibrium branch of `problem` continued in
/// `parameter`: each run's resume state and records, by run.
pub fn read_resumed_equilibria(
    path: &Path,
    problem: &mut Problem,
    parameter: &str,
) -> Result<Vec<EarlierRun>> {
    let (_, mut raw) = open_resumed(path, problem, parameter, BranchKind::Equilibrium)?;
    let states: Vec<Option<ResumeState>> =
        serde_json::from_value(field(&mut raw, "resume").unwrap_or_default())
            .with_context(|| format!("{}: field 'resume' (a list by run)", path.display()))?;
    let points = as_list(field(&mut raw, "points"));
    let special = as_list(field(&mut raw, "special"));
    let of_run = |records: &[Value], run: usize| -> Vec<Value> {
        records
            .iter()
            .filter(|r| r["run"].as_u64() == Some(run as u64))
            .cloned()
            .collect()
    };
    let unknowns = problem.system.dimension() + 1;
    let mut runs = Vec::new();
    let mut offset = 0;
    for (run, state) in states.into_iter().enumerate() {
        // A run that never wrote a point starts afresh (as do those after it).
        let Some(state) = state else { break };
        let points = of_run(&points, run);
        if state.y.len() != unknowns || state.tangent.len() != unknowns || !state.ds.is_finite() {
            bail!(
                "{}: field 'resume[{run}]': y and tangent need {unknowns} values each (the states and the parameter) and ds a number",
                path.display()
            );
        }
        if points.len() + usize::from(run > 0) != state.points {
            bail!(
                "{}: run {run} has {} points written but its resume state is after point {}",
                path.display(),
                points.len(),
                state.points
            );
        }
        let special = of_run(&special, run);
        let written = points.len();
        runs.push(EarlierRun {
            state,
            points,
            special,
            offset,
        });
        offset += written;
    }
    Ok(runs)
}
