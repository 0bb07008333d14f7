//! Critical values over a range of a second parameter, in parallel: the
//! linear and nonlinear critical values of [`crate::cont::critical`] at
//! each value, and where the kind of point setting the nonlinear one
//! changes.

use super::maps::{run_grid, MapError};
use crate::cont::critical::{critical_values, CriticalSettings, CriticalValues};
use crate::system::System;

/// Where the critical values are sought: the parameters, the first
/// (searched, as in [`critical_values`]) and the second (stepped through
/// `values`), and the initial state of the equilibria's search.
pub struct CriticalGrid<'a> {
    /// All parameter values of the problem; the two varied ones are overwritten.
    pub parameters: &'a [f64],
    /// Index of the first (continued) parameter.
    pub first: usize,
    /// Index of the second parameter, stepped over `values`.
    pub second: usize,
    /// Values of the second parameter (in its unit).
    pub values: &'a [f64],
    /// State the equilibrium search starts from (state units).
    pub initial_state: &'a [f64],
    /// Which indices of `values` to compute (a shard; all when `None`).
    pub selected: Option<&'a (dyn Fn(usize) -> bool + Sync)>,
}

/// The critical values at one value of the second parameter, or why they
/// could not be found.
pub type CriticalResult = Result<CriticalValues, String>;

/// The critical values at each value of the second parameter, with the
/// value.
pub type CriticalResults = Vec<(f64, CriticalResult)>;

/// The critical values at each of the grid's values of the second
/// parameter, computed in parallel on `threads` threads. `on_value(i, q,
/// result)` sees each on the calling thread as it finishes (in completion
/// order) and may stop the rest by returning false. Returns every result
/// computed, sorted by `q`.
pub fn critical_values_over<S: System + ?Sized + Sync>(
    system: &S,
    grid: &CriticalGrid,
    settings: &CriticalSettings,
    threads: usize,
    on_value: &mut dyn FnMut(usize, f64, &CriticalResult) -> bool,
) -> Result<CriticalResults, MapError> {
    let CriticalGrid {
        parameters,
        first,
        second,
        values,
        initial_state,
        selected,
    } = *grid;
    let mut results = Vec::new();
    let all = |_: usize| true;
    // A one-dimensional grid: the second axis is a single dummy value.
    run_grid(
        values,
        &[0.0],
        threads,
        selected.unwrap_or(&all),
        |q, _| {
            let mut at = parameters.to_vec();
            at[second] = q;
            critical_values(system, &at, first, initial_state, settings).map_err(|e| e.to_string())
        },
        &mut |cell| {
            let go_on = on_value(cell.i, cell.values.0, &cell.result);
            results.push((cell.values.0, cell.result));
            go_on
        },
    )?;
    results.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(results)
}

/// A change of the kind of point setting the nonlinear critical value
/// between neighbouring values `q_a`, `q_b` of the second parameter:
/// `(q_a, q_b, kind at q_a, kind at q_b)`.
pub type CriticalChangeAt = (f64, f64, Option<String>, Option<String>);

/// Where the kind of point setting the nonlinear critical value changes
/// between neighbouring values of the second parameter.
pub fn critical_changes(results: &CriticalResults) -> Vec<CriticalChangeAt> {
    let kinds: Vec<(f64, Option<String>)> = results
        .iter()
        .map(|(q, r)| {
            let kind = r
                .as_ref()
                .ok()
                .and_then(|v| v.source.as_ref().map(|s| s.kind.clone()));
            (*q, kind)
        })
        .collect();
    kind_changes(&kinds)
}

/// Where the kind changes between neighbours of `(q, kind)` (in the order
/// of q): what [`critical_changes`] reports, from the kinds alone (as a
/// merge of shards reads them back).
pub fn kind_changes(kinds: &[(f64, Option<String>)]) -> Vec<CriticalChangeAt> {
    kinds
        .windows(2)
        .filter(|pair| pair[0].1 != pair[1].1)
        .map(|pair| (pair[0].0, pair[1].0, pair[0].1.clone(), pair[1].1.clone()))
        .collect()
}
