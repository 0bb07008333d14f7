//! Observers that write a traced branch to its file as it is computed:
//! each point and special point becomes a typed record of
//! [`super::branch`]. What to show the user meanwhile (a progress bar) is
//! the caller's: it receives every point through `on_progress`.

use super::branch::{
    BranchWriter, EquilibriumPoint, EquilibriumSpecial, Orbit, OrbitPoint, OrbitSpecial,
    SpecialFields,
};
use crate::cont::periodic::{orbit_profile, OrbitSymmetry};
use crate::cont::{BranchPoint, ContinuationObserver, SpecialPoint};
use crate::field::UniqueMap;
use crate::linalg::Complex;
use crate::ode::IntegratorParams;
use crate::system::System;

/// A located special point as the run reports it: its label, parameter
/// value and stability.
#[derive(Clone, Debug, PartialEq)]
pub struct Labelled {
    pub label: String,
    pub parameter: f64,
    pub stable: bool,
    /// The point's index on the branch (the point after which it lies).
    pub index: usize,
    /// The Hopf frequency [rad/s], for Hopf points.
    pub omega: Option<f64>,
}

/// Writes an equilibrium branch: one run of the driver (`run` counts the
/// directions traced from the same start; the second skips its start).
pub struct EquilibriumRecorder<'a> {
    pub writer: &'a mut BranchWriter,
    pub system: &'a dyn System,
    pub run: usize,
    /// Points written by earlier runs.
    pub offset: usize,
    pub on_progress: &'a mut dyn FnMut(usize, &BranchPoint),
    /// The special points written.
    pub labels: Vec<Labelled>,
    /// A failure to write, which stops the run.
    pub error: Option<std::io::Error>,
}

impl ContinuationObserver for EquilibriumRecorder<'_> {
    fn on_point(&mut self, index: usize, point: &BranchPoint) -> bool {
        if self.run > 0 && index == 0 {
            return true;
        }
        let n = self.system.dimension();
        let x = &point.y[..n];
        let record = EquilibriumPoint {
            index: self.offset + index,
            run: self.run,
            par: point.parameter(),
            state: x.to_vec(),
            norm: x.iter().map(|v| v * v).sum::<f64>().sqrt(),
            stable: point.analysis.stable,
            eigenvalues: point.analysis.spectrum.clone(),
            newton_iterations: point.newton_iterations,
        };
        if let Err(e) = self.writer.push_point(&record) {
            self.error = Some(e);
            return false;
        }
        (self.on_progress)(index, point);
        true
    }

    fn on_special(&mut self, special: &SpecialPoint) {
        let n = self.system.dimension();
        let record = EquilibriumSpecial {
            index: self.offset + special.after_index,
            run: self.run,
            par: special.point.parameter(),
            state: special.point.y[..n].to_vec(),
            bracket: [special.bracket.0, special.bracket.1],
            eigenvalues: special.point.analysis.spectrum.clone(),
            data: SpecialFields::from(&special.data),
        };
        match self.writer.push_special(special.kind.label(), &record) {
            Ok(label) => self.labels.push(Labelled {
                label,
                parameter: special.point.parameter(),
                stable: special.point.analysis.stable,
                index: record.index,
                omega: record.data.omega,
            }),
            Err(e) => self.error = Some(e),
        }
    }
}

/// How a periodic branch's orbits are laid out and profiled, for its
/// records.
pub struct OrbitLayout<'a> {
    pub system: &'a dyn System,
    /// The parameter values (the continuation parameter's is replaced by
    /// each point's).
    pub parameters: Vec<f64>,
    /// The continuation parameter's index.
    pub index: usize,
    /// Shooting segments (the period follows the segments' states).
    pub segments: usize,
    pub symmetry: OrbitSymmetry,
    /// The integrator of each orbit's profile (max, min, norm).
    pub profile: IntegratorParams,
}

impl OrbitLayout<'_> {
    /// The record of the orbit at `point` (its profile by one integration
    /// over the period).
    pub fn orbit(&self, point: &BranchPoint) -> Orbit {
        let n = self.system.dimension();
        let x0 = &point.y[..n];
        let period = point.y[self.segments * n];
        let mut p = self.parameters.clone();
        p[self.index] = point.parameter();
        let names = self.system.state_names();
        let by_name = |values: &[f64]| -> UniqueMap<f64> {
            names.iter().cloned().zip(values.iter().copied()).collect()
        };
        let (max, min, norm, profile_error) =
            match orbit_profile(self.system, &p, x0, period, &self.profile) {
                Ok(profile) => (
                    Some(by_name(&profile.max)),
                    Some(by_name(&profile.min)),
                    Some(profile.l2_norm),
                    None,
                ),
                Err(e) => (None, None, None, Some(e.to_string())),
            };
        let (multipliers, half_period_multipliers) = self.multipliers(&point.analysis.spectrum);
        Orbit {
            par: point.parameter(),
            state: x0.to_vec(),
            period,
            max,
            min,
            norm,
            profile_error,
            stable: point.analysis.stable,
            symmetric: self
                .system
                .symmetry()
                .map(|_| self.symmetry == OrbitSymmetry::HalfPeriod),
            multipliers,
            half_period_multipliers,
            trivial_multiplier_error: point.analysis.accuracy,
            detection_suspended: !point.analysis.reliable,
        }
    }

    /// The Floquet multipliers from the analysed spectrum: for a
    /// half-period symmetric orbit the spectrum is that of H, whose squares
    /// are the multipliers (both are recorded).
    fn multipliers(&self, spectrum: &[Complex]) -> (Vec<Complex>, Option<Vec<Complex>>) {
        if self.symmetry == OrbitSymmetry::HalfPeriod {
            let squared = spectrum
                .iter()
                .map(|z| [z[0] * z[0] - z[1] * z[1], 2.0 * z[0] * z[1]])
                .collect();
            (squared, Some(spectrum.to_vec()))
        } else {
            (spectrum.to_vec(), None)
        }
    }
}

/// Writes a periodic branch, and keeps each orbit's stability for the
/// branch's nonlinear critical value.
pub struct OrbitRecorder<'a> {
    pub writer: &'a mut BranchWriter,
    pub layout: OrbitLayout<'a>,
    pub on_progress: &'a mut dyn FnMut(usize, &BranchPoint),
    /// The special points written.
    pub labels: Vec<Labelled>,
    /// `(parameter, stable)` of every orbit.
    pub stability: Vec<(f64, bool)>,
    /// A failure to write, which stops the run.
    pub error: Option<std::io::Error>,
}

impl ContinuationObserver for OrbitRecorder<'_> {
    fn on_point(&mut self, index: usize, point: &BranchPoint) -> bool {
        let record = OrbitPoint {
            index,
            orbit: self.layout.orbit(point),
            newton_iterations: point.newton_iterations,
        };
        if let Err(e) = self.writer.push_point(&record) {
            self.error = Some(e);
            return false;
        }
        self.stability
            .push((point.parameter(), point.analysis.stable));
        (self.on_progress)(index, point);
        true
    }

    fn on_special(&mut self, special: &SpecialPoint) {
        let record = OrbitSpecial {
            index: special.after_index,
            orbit: self.layout.orbit(&special.point),
            bracket: [special.bracket.0, special.bracket.1],
            data: SpecialFields::from(&special.data),
        };
        match self.writer.push_special(special.kind.label(), &record) {
            Ok(label) => self.labels.push(Labelled {
                label,
                parameter: special.point.parameter(),
                stable: special.point.analysis.stable,
                index: special.after_index,
                omega: None,
            }),
            Err(e) => self.error = Some(e),
        }
    }
}
