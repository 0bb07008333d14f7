//! `bifur continue --resume FILE`: take up a periodic branch where an
//! earlier run stopped (interrupted, killed, or out of points), from the
//! tracer's state the file keeps after each point.

use super::common::check_branch_problem;
use anyhow::{anyhow, bail, Context, Result};
use bifur::cont::periodic::OrbitSymmetry;
use bifur::cont::ResumeState;
use bifur::io::branch::{read_branch_with_fields, BranchKind, ShootingRecord, StartRecord};
use bifur::io::recorders::Labelled;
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
}

/// Read `path`, a periodic branch of `problem` continued in `parameter`;
/// the file's fixed parameters are set on `problem`.
pub fn read_resumed(path: &Path, problem: &mut Problem, parameter: &str) -> Result<Resumed> {
    let (branch, mut raw) = read_branch_with_fields(path)?;
    check_branch_problem(&branch, problem, path)?;
    if branch.kind != BranchKind::Periodic || branch.parameter != parameter {
        bail!(
            "{}: --resume takes a periodic branch continued in {parameter}; this is a {:?} branch in {}",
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
    let field = |raw: &mut Value, name: &str| raw.get_mut(name).map(Value::take);
    let state: ResumeState =
        serde_json::from_value(field(&mut raw, "resume").ok_or_else(|| {
            anyhow!(
            "{}: no 'resume' state (the file was written before bifur 0.2); recompute the branch",
            path.display()
        )
        })?)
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
    let as_list = |value: Option<Value>| match value {
        Some(Value::Array(list)) => list,
        _ => Vec::new(),
    };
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
        .zip(&special)
        .map(|(s, raw)| Labelled {
            label: s.label.clone(),
            parameter: s.par,
            stable: s.stable.unwrap_or(false),
            index: raw["index"].as_u64().unwrap_or(0) as usize,
            omega: None,
        })
        .collect();
    Ok(Resumed {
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
