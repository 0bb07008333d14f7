//! The linear and nonlinear critical values of one parameter (the speed)
//! at fixed other parameters, by continuation alone (thesis §4.1, §7.1):
//!
//! 1. equilibria from the initial state, up the range: the first Hopf
//!    point is the linear critical value;
//! 2. periodic orbits from every Hopf point, and from every PD or BPC point
//!    of those branches (one level of branch switching);
//! 3. the nonlinear critical value is the lowest parameter at which any of
//!    these branches holds a stable orbit: a fold (LPC) where a branch
//!    turns stable, the Hopf point of a supercritical branch, or a PD/BPC/NS
//!    point bounding a stable part — whichever is lowest, and which one set
//!    it is reported.

use super::branch_switch::{switch_start, SwitchPoint};
use super::driver::{
    trace_branch, BranchPoint, ContError, ContinuationObserver, ContinuationParams, SpecialData,
    SpecialKind, SpecialPoint, StopReason, Unlocated,
};
use super::equilibrium::EquilibriumProblem;
use super::orbit_start::{start_from_hopf, HopfPoint, KnownOrbit, OrbitStart};
use super::periodic::{PeriodicOrbitProblem, ShootingSettings};
use crate::system::System;

/// Settings of a critical-speed computation.
#[derive(Clone, Debug)]
pub struct CriticalSettings {
    /// Parameter range `[min, max]` searched.
    pub range: (f64, f64),
    /// Continuation settings of the equilibrium branch (`eq`'s defaults;
    /// the range is set from `range`).
    pub equilibria: ContinuationParams,
    /// Continuation settings of every orbit branch (`continue`'s defaults,
    /// with the model's state weight; the range is set from `range`).
    pub orbits: ContinuationParams,
    /// Shooting settings of the periodic-orbit branches.
    pub shooting: ShootingSettings,
    /// Amplitude of the first orbit off a Hopf, PD or BPC point [state units].
    pub amplitude: f64,
}

/// Where the nonlinear critical value comes from.
#[derive(Clone, Debug, PartialEq)]
pub struct CriticalSource {
    /// `LPC`, `HB`, `PD`, `BPC`, `NS`, or `orbit` (the lowest stable point
    /// of a branch when no special point bounds it).
    pub kind: String,
    /// The branch: `HB1` or `HB1/PD1` (switched at PD1 of HB1's branch).
    pub branch: String,
}

/// Both critical values at one set of parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct CriticalValues {
    /// First Hopf point of the equilibria (None: none in range).
    pub linear: Option<f64>,
    /// Lowest parameter with a stable periodic orbit (None: none found).
    pub nonlinear: Option<f64>,
    /// Where the nonlinear critical value comes from (a fold of cycles or the Hopf point).
    pub source: Option<CriticalSource>,
    /// Every Hopf point found, ascending.
    pub hopf_points: Vec<f64>,
    /// Orbit branches traced.
    pub branches: usize,
    /// Failures of single branches (the rest still count), as messages.
    pub warnings: Vec<String>,
}

#[derive(Default)]
struct Collect {
    points: Vec<BranchPoint>,
    special: Vec<(SpecialPoint, usize)>,
    /// Where the branch left the range, if it did.
    left_at: Option<f64>,
    /// Special points bracketed but not located.
    unlocated: Vec<Unlocated>,
    /// The process was asked to stop before the branch ended.
    interrupted: bool,
}

impl ContinuationObserver for Collect {
    fn on_point(&mut self, _index: usize, point: &BranchPoint) -> bool {
        self.points.push(point.clone());
        true
    }
    fn on_special(&mut self, special: &SpecialPoint) {
        self.special.push((special.clone(), self.points.len()));
    }
}

/// The lowest parameter at which one orbit branch holds a stable orbit,
/// and what sets it. `points` are `(parameter, stable)` in branch order;
/// `special` are `(parameter, label, k)` for a special point lying between
/// points `k` and `k + 1`; `start` is `(parameter, label)` of the point the
/// branch left (a Hopf point), counted when the first orbit is stable.
/// Candidates: every stable orbit ("orbit"), every special point next to a
/// stable orbit (a fold where the branch turns stable, a PD/NS bounding a
/// stable part), and the start.
pub fn lowest_stable_parameter(
    points: &[(f64, bool)],
    special: &[(f64, String, usize)],
    start: (f64, &str),
) -> Option<(f64, String)> {
    let mut best: Option<(f64, String)> = None;
    let mut offer = |value: f64, label: &str| {
        if best.as_ref().is_none_or(|(b, _)| value < *b) {
            best = Some((value, label.to_string()));
        }
    };
    if points.first().is_some_and(|p| p.1) {
        offer(start.0, start.1);
    }
    for p in points.iter().filter(|p| p.1) {
        offer(p.0, "orbit");
    }
    for (value, label, k) in special {
        let stable_next = |i: usize| points.get(i).is_some_and(|p| p.1);
        if stable_next(*k) || stable_next(k + 1) {
            offer(*value, label);
        }
    }
    best
}

/// [`lowest_stable_parameter`] of a collected branch (kinds as labels).
fn lowest_stable(collect: &Collect, start_kind: &str, start_value: f64) -> Option<(f64, String)> {
    let points: Vec<(f64, bool)> = collect
        .points
        .iter()
        .map(|p| (p.parameter(), p.analysis.stable))
        .collect();
    // `after` counts the points before the special one.
    let special: Vec<(f64, String, usize)> = collect
        .special
        .iter()
        .map(|(s, after)| {
            (
                s.point.parameter(),
                s.kind.label().to_string(),
                after.saturating_sub(1),
            )
        })
        .collect();
    lowest_stable_parameter(&points, &special, (start_value, start_kind))
}

/// A branch that leaves the low end of the range while unstable may turn
/// stable below it: the nonlinear value in range is then only an upper
/// bound (or missing); a fold bracketed but not located is not offered.
/// Say so.
fn warn_if_cut(
    collect: &Collect,
    name: &str,
    settings: &CriticalSettings,
    result: &mut CriticalValues,
) {
    let unstable_end = collect.points.last().is_some_and(|p| !p.analysis.stable);
    if let Some(p) = collect.left_at {
        if unstable_end && p <= settings.range.0 {
            result.warnings.push(format!(
                "{name}: the orbit branch left the range at {p} while unstable; a fold below the range may set the nonlinear value"
            ));
        }
    }
    for point in &collect.unlocated {
        result.warnings.push(format!("{name}: {point}"));
    }
    if collect.interrupted {
        result.warnings.push(format!(
            "{name}: interrupted before the orbit branch ended; a fold further on may set the nonlinear value"
        ));
    }
}

fn trace_orbits<S: System + ?Sized>(
    system: &S,
    parameters: &[f64],
    index: usize,
    start: &OrbitStart,
    settings: &CriticalSettings,
) -> Result<Collect, ContError> {
    let mut problem = PeriodicOrbitProblem::new(
        system,
        parameters.to_vec(),
        index,
        settings.shooting.clone(),
        start.symmetry,
        &start.reference,
    );
    let mut collect = Collect::default();
    let params = start.bounded(&within_range(&settings.orbits, settings));
    let summary = trace_branch(
        &mut problem,
        &start.guess,
        &start.constraint,
        &start.orientation,
        &params,
        &mut collect,
    )?;
    if let StopReason::LeftRange { parameter } = summary.stop {
        collect.left_at = Some(parameter);
    }
    collect.interrupted = matches!(summary.stop, StopReason::Interrupted);
    collect.unlocated = summary.unlocated;
    Ok(collect)
}

fn within_range(params: &ContinuationParams, settings: &CriticalSettings) -> ContinuationParams {
    ContinuationParams {
        parameter_min: settings.range.0,
        parameter_max: settings.range.1,
        ..params.clone()
    }
}

/// The Hopf points of the equilibria from `x0` up from the low end of the
/// range, in ascending order, and warnings: the equilibria stopped before
/// the range's end (a linear value of "none" holds only up to there), a
/// special point bracketed but not located.
fn hopf_points<S: System + ?Sized>(
    system: &S,
    p: &[f64],
    index: usize,
    x0: &[f64],
    settings: &CriticalSettings,
) -> Result<(Vec<SpecialPoint>, Vec<String>), ContError> {
    let n = system.dimension();
    let mut equilibria = EquilibriumProblem::new(system, p.to_vec(), index);
    let mut guess = x0.to_vec();
    guess.push(settings.range.0);
    let mut constraint = vec![0.0; n + 1];
    constraint[n] = 1.0;
    let mut collect = Collect::default();
    let summary = trace_branch(
        &mut equilibria,
        &guess,
        &constraint,
        &constraint,
        &within_range(&settings.equilibria, settings),
        &mut collect,
    )?;
    let mut hopf: Vec<SpecialPoint> = collect
        .special
        .into_iter()
        .map(|(s, _)| s)
        .filter(|s| s.kind == SpecialKind::Hopf)
        .collect();
    hopf.sort_by(|a, b| a.point.parameter().total_cmp(&b.point.parameter()));
    let short = (!matches!(summary.stop, StopReason::LeftRange { .. })).then(|| {
        let last = collect
            .points
            .last()
            .map_or(settings.range.0, |p| p.parameter());
        format!(
            "the equilibria stopped at {last} before the end of the range ({}): \
             a Hopf point above it is not seen",
            summary.stop
        )
    });
    let mut warnings: Vec<String> = short.into_iter().collect();
    warnings.extend(summary.unlocated.iter().map(|u| format!("equilibria: {u}")));
    Ok((hopf, warnings))
}

/// Both critical values of parameter `index` from the equilibrium near
/// `x0` (at the low end of the range).
pub fn critical_values<S: System + ?Sized>(
    system: &S,
    parameters: &[f64],
    index: usize,
    x0: &[f64],
    settings: &CriticalSettings,
) -> Result<CriticalValues, ContError> {
    let n = system.dimension();
    let mut p = parameters.to_vec();
    p[index] = settings.range.0;
    let (hopf, short) = hopf_points(system, &p, index, x0, settings)?;
    let mut result = CriticalValues {
        linear: hopf.first().map(|s| s.point.parameter()),
        nonlinear: None,
        source: None,
        hopf_points: hopf.iter().map(|s| s.point.parameter()).collect(),
        branches: 0,
        warnings: short,
    };
    let offer = |value: f64, kind: String, branch: String, result: &mut CriticalValues| {
        if result.nonlinear.is_none_or(|v| value < v) {
            result.nonlinear = Some(value);
            result.source = Some(CriticalSource { kind, branch });
        }
    };
    for (k, special) in hopf.iter().enumerate() {
        let name = format!("HB{}", k + 1);
        let SpecialData::Hopf {
            omega,
            eigenvector_re: re,
            eigenvector_im: im,
        } = &special.data
        else {
            result.warnings.push(format!("{name}: no Hopf eigenvector"));
            continue;
        };
        let h = special.point.parameter();
        let mut at = p.clone();
        at[index] = h;
        let start = match start_from_hopf(
            system,
            &HopfPoint {
                parameter: h,
                state: &special.point.y[..n],
                omega: *omega,
                re,
                im,
            },
            settings.amplitude,
            &settings.shooting,
        ) {
            Ok(start) => start,
            Err(e) => {
                result.warnings.push(format!("{name}: {e}"));
                continue;
            }
        };
        let orbits = match trace_orbits(system, &at, index, &start, settings) {
            Ok(c) => c,
            Err(e) => {
                result.warnings.push(format!("{name}: {e}"));
                continue;
            }
        };
        result.branches += 1;
        warn_if_cut(&orbits, &name, settings, &mut result);
        if let Some((value, kind)) = lowest_stable(&orbits, "HB", h) {
            offer(value, kind, name.clone(), &mut result);
        }
        // One level of branch switching at PD and BPC points.
        let mut counts = std::collections::HashMap::new();
        for (switch, _) in &orbits.special {
            let count = counts.entry(switch.kind).or_insert(0);
            *count += 1;
            if !matches!(
                switch.kind,
                SpecialKind::PeriodDoubling | SpecialKind::BranchPointOfCycles
            ) {
                continue;
            }
            let switch_name = format!("{name}/{}{count}", switch.kind.label());
            let SpecialData::Switch { direction } = &switch.data else {
                result
                    .warnings
                    .push(format!("{switch_name}: no switching direction"));
                continue;
            };
            let y = &switch.point.y;
            let m = settings.shooting.segments;
            let period = y[m * n];
            let mut at = p.clone();
            at[index] = switch.point.parameter();
            let point = SwitchPoint {
                orbit: KnownOrbit {
                    parameters: &at,
                    index,
                    state: &y[..n],
                    period,
                },
                kind: switch.kind,
                direction,
                multipliers: Some(&switch.point.analysis.spectrum),
            };
            let started = switch_start(
                system,
                &point,
                settings.amplitude,
                &settings.shooting,
                &within_range(&settings.orbits, settings),
            )
            .and_then(|switched| trace_orbits(system, &at, index, &switched.start, settings));
            match started {
                Ok(branch) => {
                    result.branches += 1;
                    warn_if_cut(&branch, &switch_name, settings, &mut result);
                    let value = switch.point.parameter();
                    if let Some((value, kind)) = lowest_stable(&branch, switch.kind.label(), value)
                    {
                        offer(value, kind, switch_name, &mut result);
                    }
                }
                Err(e) => result.warnings.push(format!("{switch_name}: {e}")),
            }
        }
    }
    Ok(result)
}
