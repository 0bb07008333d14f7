//! Lyapunov exponents by the variational equations with periodic
//! re-orthonormalisation (Benettin, Galgani, Giorgilli & Strelcyn 1980):
//! `k` tangent vectors `W` follow `W' = J(x) W`; every `interval` they are
//! orthonormalised by modified Gram–Schmidt, `W = Q R`, and `ln R_ii`
//! accumulates; `λ_i = Σ ln R_ii / T`.

use crate::ode::monodromy::Variational;
use crate::ode::{Integrator, IntegratorParams, NoObserver, OdeError};
use crate::system::System;

/// Settings of a Lyapunov computation.
#[derive(Clone, Debug)]
pub struct LyapunovSettings {
    /// Number of exponents (1..=n).
    pub exponents: usize,
    /// Total time after the transient.
    pub duration: f64,
    /// Transient discarded first.
    pub transient: f64,
    /// Time between re-orthonormalisations. Default 1.0.
    pub interval: f64,
    /// Integration settings for the reference trajectory and its tangent flow.
    pub integrator: IntegratorParams,
}

/// Result: the exponents and their convergence trace `[t, λ1, ..., λk]`.
#[derive(Clone, Debug)]
pub struct LyapunovResult {
    /// The exponent estimates [1/s], largest first.
    pub exponents: Vec<f64>,
    /// Running estimates after each renormalisation: time [s] then the exponents [1/s].
    pub trace: Vec<Vec<f64>>,
}

/// Modified Gram–Schmidt on the `k` columns of the row-major `n × k`
/// matrix `w`; returns the norms `R_ii` before normalisation.
fn orthonormalise(w: &mut [f64], n: usize, k: usize) -> Vec<f64> {
    let mut norms = Vec::with_capacity(k);
    for j in 0..k {
        for i in 0..j {
            let dot: f64 = (0..n).map(|r| w[r * k + i] * w[r * k + j]).sum();
            for r in 0..n {
                w[r * k + j] -= dot * w[r * k + i];
            }
        }
        let norm = (0..n).map(|r| w[r * k + j].powi(2)).sum::<f64>().sqrt();
        for r in 0..n {
            w[r * k + j] /= norm;
        }
        norms.push(norm);
    }
    norms
}

/// The first `settings.exponents` Lyapunov exponents [1/time unit] from
/// `x0`; each trace row `[t, λ1, ..., λk]` also goes to `on_trace` as it is
/// computed (so a long run can be written as it goes).
pub fn lyapunov_exponents<S: System + ?Sized>(
    system: &S,
    parameters: &[f64],
    x0: &[f64],
    settings: &LyapunovSettings,
    on_trace: &mut dyn FnMut(&[f64]),
) -> Result<LyapunovResult, OdeError> {
    let n = system.dimension();
    let k = settings.exponents.clamp(1, n);
    let ode = crate::ode::SystemOde::new(system, parameters);
    let mut plain = Integrator::new(settings.integrator.clone(), n)?;
    let settled = plain.integrate(&ode, 0.0, x0, settings.transient, &mut NoObserver)?;
    let tangent = Variational::new(system, parameters, k, None);
    let mut controlled = settings.integrator.clone();
    controlled.controlled_components = Some(n);
    let mut integrator = Integrator::new(controlled, n + n * k)?;
    let mut z = vec![0.0; n + n * k];
    z[..n].copy_from_slice(&settled.x);
    for j in 0..k {
        z[n + j * k + j] = 1.0;
    }
    let mut sums = vec![0.0; k];
    let mut trace = Vec::new();
    let steps = (settings.duration / settings.interval).ceil().max(1.0) as usize;
    let mut t = settings.transient;
    for step in 1..=steps {
        let t_next = settings.transient + (step as f64 * settings.interval).min(settings.duration);
        let outcome = integrator.integrate(&tangent, t, &z, t_next, &mut NoObserver)?;
        z = outcome.x;
        let norms = orthonormalise(&mut z[n..], n, k);
        for (s, r) in sums.iter_mut().zip(&norms) {
            *s += r.ln();
        }
        t = t_next;
        let elapsed = t - settings.transient;
        let mut row = vec![elapsed];
        row.extend(sums.iter().map(|s| s / elapsed));
        on_trace(&row);
        trace.push(row);
    }
    let elapsed = t - settings.transient;
    Ok(LyapunovResult {
        exponents: sums.iter().map(|s| s / elapsed).collect(),
        trace,
    })
}
