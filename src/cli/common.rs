//! Options and lookups shared by the analysis subcommands.

use super::parse_assignment;
use anyhow::{anyhow, bail, Result};
use bifur::ode::{IntegratorParams, Method};
use bifur::system::System;
use clap::Args;

/// Integrator settings as options.
#[derive(Args, Clone, Debug)]
pub struct IntegratorArgs {
    /// Integration method: dopri5 or dop853.
    #[arg(long, default_value = "dop853")]
    pub method: Method,
    /// Relative tolerance.
    #[arg(long, default_value_t = 1e-8)]
    pub rtol: f64,
    /// Absolute tolerance (state units).
    #[arg(long, default_value_t = 1e-10)]
    pub atol: f64,
    /// Largest step [s].
    #[arg(long = "max-step")]
    pub max_step: Option<f64>,
    /// Most integration steps per integration.
    #[arg(long = "max-steps", default_value_t = 10_000_000)]
    pub max_steps: usize,
}

impl IntegratorArgs {
    /// The settings, checked.
    pub fn params(&self) -> Result<IntegratorParams> {
        let params = IntegratorParams {
            method: self.method,
            rtol: self.rtol,
            atol: self.atol,
            max_step: self.max_step.unwrap_or(f64::INFINITY),
            max_steps: self.max_steps,
            ..IntegratorParams::default()
        };
        params.validate()?;
        Ok(params)
    }
}

/// Index of state `name`, or an error listing the states.
pub fn state_index(system: &dyn System, name: &str, option: &str) -> Result<usize> {
    system.state_index(name.trim()).ok_or_else(|| {
        anyhow!(
            "{option} {name}: not a state (states: {})",
            system.state_names().join(", ")
        )
    })
}

/// Index of parameter `name`, or an error listing the parameters.
pub fn parameter_index(system: &dyn System, name: &str, option: &str) -> Result<usize> {
    system.parameter_index(name.trim()).ok_or_else(|| {
        anyhow!(
            "{option} {name}: not a parameter (parameters: {})",
            system.parameter_names().join(", ")
        )
    })
}

/// Observed states by name; the first state when none is given.
pub fn observed_states(system: &dyn System, names: &[String], option: &str) -> Result<Vec<usize>> {
    if names.is_empty() {
        return Ok(vec![0]);
    }
    names
        .iter()
        .map(|n| state_index(system, n, option))
        .collect()
}

/// `STATE=AMOUNT` entries into `(state index, amount)`.
pub fn state_amounts(
    system: &dyn System,
    entries: &[String],
    option: &str,
) -> Result<Vec<(usize, f64)>> {
    entries
        .iter()
        .map(|entry| {
            let (name, amount) = parse_assignment(entry, option)?;
            if !amount.is_finite() {
                bail!("{option} {entry}: the amount must be finite");
            }
            Ok((state_index(system, name, option)?, amount))
        })
        .collect()
}

/// A time option that must be positive and finite.
pub fn positive(value: f64, option: &str) -> Result<f64> {
    if value.is_nan() || value <= 0.0 || value.is_infinite() {
        bail!("{option} {value}: must be a positive number");
    }
    Ok(value)
}

/// A time option that must be non-negative and finite.
pub fn non_negative(value: f64, option: &str) -> Result<f64> {
    if value.is_nan() || value < 0.0 || value.is_infinite() {
        bail!("{option} {value}: must be zero or a positive number");
    }
    Ok(value)
}

/// Names and values of the parameters except `skip`, as a JSON object.
pub fn fixed_parameters(system: &dyn System, values: &[f64], skip: &[usize]) -> serde_json::Value {
    let map: serde_json::Map<String, serde_json::Value> = system
        .parameter_names()
        .iter()
        .zip(values)
        .enumerate()
        .filter(|(k, _)| !skip.contains(k))
        .map(|(_, (name, v))| (name.clone(), serde_json::json!(v)))
        .collect();
    serde_json::Value::Object(map)
}

/// Worker threads: `requested`, or one per core for 0.
pub fn worker_threads(requested: usize) -> usize {
    if requested == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        requested
    }
}

/// The special point `label` of a branch file: its kind and state, checked
/// against the problem's dimension.
pub fn special_kind_and_state(
    special: &serde_json::Value,
    dimension: usize,
    path: &std::path::Path,
    label: &str,
) -> Result<(bifur::cont::SpecialKind, Vec<f64>)> {
    let kind_text = special
        .get("type")
        .and_then(serde_json::Value::as_str)
        .unwrap_or_default();
    let kind = bifur::cont::SpecialKind::from_label(kind_text).ok_or_else(|| {
        anyhow!(
            "{}: point '{label}' has an unknown type '{kind_text}'",
            path.display()
        )
    })?;
    let state = bifur::io::branch::number_array(special, "state").ok_or_else(|| {
        anyhow!(
            "{}: point '{label}' has no numeric array 'state'",
            path.display()
        )
    })?;
    if state.len() != dimension {
        bail!(
            "{}: point '{label}' has {} states, the problem has {dimension}",
            path.display(),
            state.len()
        );
    }
    Ok((kind, state))
}
