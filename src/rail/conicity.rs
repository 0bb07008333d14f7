//! Equivalent conicity tanγe from a rolling-radius-difference function Δr(y).
//!
//! - Thesis definition (eq. 3.2): `λe = ½ ∂(r_r − r_l)/∂y` at a given y
//!   ([`DeltaR::slope_conicity`]).
//! - EN 15302 integration method: the wheelset's kinematic (Klingel) motion
//!   `y'' = −Δr(y)/(2 e r0)` along the track is integrated over one
//!   wavelength λ for the amplitude ŷ; `tanγe = (2π/λ)² e r0`. With the energy
//!   integral `y'² = (S − s(y))/(e r0)`, `s(y) = ∫Δr dy`, the half wavelength
//!   is `∫ dy / y'` between the turning points `y_min < y_max`
//!   (`y_max − y_min = 2ŷ`, `s(y_min) = s(y_max) = S`). The result does not
//!   depend on `e r0`, which cancels.
//! - Harmonic linearisation: the first Fourier coefficient of Δr along
//!   `y = ŷ sin φ`: `tanγe = (1/(2πŷ)) ∫₀^{2π} Δr(ŷ sin φ) sin φ dφ`.
//!
//! An amplitude inside a zone where Δr vanishes gives `tanγe = 0` (no
//! restoring force, infinite wavelength), as EN 15302's case E4 expects.
//! Both give `tanγe = λ` exactly for a cone (`Δr = 2λy`). Amplitudes whose
//! motion would leave the range of the Δr data are refused, never
//! extrapolated.

use crate::numeric::roots;
use thiserror::Error;

/// Δr(y) as a piecewise-linear function of samples (SI units: y [m], Δr [m]).
#[derive(Clone, Debug)]
pub struct DeltaR {
    y: Vec<f64>,
    delta_r: Vec<f64>,
    /// `s(y_i) = ∫_{y_0}^{y_i} Δr dy` (exact for the piecewise-linear Δr).
    integral: Vec<f64>,
}

/// How tanγe is computed from Δr.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConicityMethod {
    /// EN 15302 integration of the linearised equation of motion.
    Integration,
    /// First-harmonic (describing-function) linearisation.
    Harmonic,
}

/// Why a conicity could not be computed.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum ConicityError {
    /// The samples are unusable (fewer than 3, unsorted, not finite).
    #[error("{0}")]
    BadData(String),
    /// The motion for this amplitude leaves the data range.
    #[error(
        "amplitude {:.2} mm needs Δr beyond the data range [{:.2}, {:.2}] mm",
        .amplitude * 1e3,
        .low * 1e3,
        .high * 1e3
    )]
    OutOfRange {
        /// The amplitude asked for [m].
        amplitude: f64,
        /// Lowest y of the data [m].
        low: f64,
        /// Highest y of the data [m].
        high: f64,
    },
    /// The swing of this amplitude is centred off y = 0 (an asymmetric Δr),
    /// and its centre plus or minus the amplitude leaves the data.
    #[error(
        "amplitude {:.2} mm: the oscillation's centre is shifted (asymmetric Δr) so far that the swing needs Δr beyond the data range [{:.2}, {:.2}] mm",
        .amplitude * 1e3,
        .low * 1e3,
        .high * 1e3
    )]
    CentreOutOfRange {
        /// The amplitude asked for [m].
        amplitude: f64,
        /// Lowest y of the data [m].
        low: f64,
        /// Highest y of the data [m].
        high: f64,
    },
    /// Δr gives no restoring motion at this amplitude (e.g. Δr ≤ 0 for y > 0).
    #[error(
        "no kinematic oscillation of amplitude {:.2} mm: Δr does not restore the wheelset",
        .amplitude * 1e3
    )]
    NoOscillation {
        /// The amplitude asked for [m].
        amplitude: f64,
    },
}

/// Gauss–Legendre nodes and weights on [−1, 1], 32 points (Golub–Welsch).
fn gauss_legendre(count: usize) -> Vec<(f64, f64)> {
    // Newton on the Legendre polynomial from Chebyshev-like starting points.
    let mut out = Vec::with_capacity(count);
    for i in 0..count {
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (count as f64 + 0.5)).cos();
        let mut derivative = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=count {
                let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            derivative = count as f64 * (x * p1 - p0) / (x * x - 1.0);
            let step = p1 / derivative;
            x -= step;
            if step.abs() < 1e-16 {
                break;
            }
        }
        out.push((x, 2.0 / ((1.0 - x * x) * derivative * derivative)));
    }
    out
}

impl DeltaR {
    /// From samples `y` [m] (strictly increasing) and `Δr` [m].
    pub fn new(y: Vec<f64>, delta_r: Vec<f64>) -> Result<Self, ConicityError> {
        if y.len() < 3 || y.len() != delta_r.len() {
            return Err(ConicityError::BadData(
                "Δr needs at least 3 (y, Δr) pairs".into(),
            ));
        }
        if y.iter().chain(&delta_r).any(|v| !v.is_finite()) {
            return Err(ConicityError::BadData(
                "Δr data holds a non-finite value".into(),
            ));
        }
        if let Some(k) = (1..y.len()).find(|&k| y[k] <= y[k - 1]) {
            return Err(ConicityError::BadData(format!(
                "y must increase strictly; row {} has y = {} after {}",
                k + 1,
                y[k],
                y[k - 1]
            )));
        }
        let mut integral = vec![0.0; y.len()];
        for k in 1..y.len() {
            integral[k] = integral[k - 1] + 0.5 * (delta_r[k] + delta_r[k - 1]) * (y[k] - y[k - 1]);
        }
        Ok(Self {
            y,
            delta_r,
            integral,
        })
    }

    /// Read a two-column text file `y Δr` in millimetres (`#` starts a
    /// comment); the error names the line.
    pub fn from_text_mm(text: &str) -> Result<Self, ConicityError> {
        let (mut y, mut d) = (Vec::new(), Vec::new());
        for (number, line) in text.lines().enumerate() {
            let line = line.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let fields: Vec<&str> = line
                .split(|c: char| c.is_whitespace() || c == ',' || c == ';')
                .filter(|s| !s.is_empty())
                .collect();
            let parse = |s: &str| s.parse::<f64>().ok();
            match (
                fields.first().and_then(|s| parse(s)),
                fields.get(1).and_then(|s| parse(s)),
            ) {
                (Some(a), Some(b)) if fields.len() == 2 => {
                    y.push(a * 1e-3);
                    d.push(b * 1e-3);
                }
                _ => {
                    return Err(ConicityError::BadData(format!(
                        "line {}: expected two numbers 'y_mm delta_r_mm', found '{line}'",
                        number + 1
                    )))
                }
            }
        }
        Self::new(y, d)
    }

    /// The data range `[y_min, y_max]` [m].
    pub fn range(&self) -> (f64, f64) {
        (self.y[0], self.y[self.y.len() - 1])
    }

    fn segment(&self, y: f64) -> usize {
        crate::util::knot_interval(&self.y, y)
    }

    /// Δr at `y` (linear interpolation; `y` must lie in the range).
    pub fn value(&self, y: f64) -> f64 {
        let k = self.segment(y);
        let t = (y - self.y[k]) / (self.y[k + 1] - self.y[k]);
        self.delta_r[k] + t * (self.delta_r[k + 1] - self.delta_r[k])
    }

    /// `s(y) = ∫_{y_0}^{y} Δr du` (exact for the piecewise-linear Δr).
    pub fn integral(&self, y: f64) -> f64 {
        let k = self.segment(y);
        let h = y - self.y[k];
        let slope = (self.delta_r[k + 1] - self.delta_r[k]) / (self.y[k + 1] - self.y[k]);
        self.integral[k] + h * (self.delta_r[k] + 0.5 * slope * h)
    }

    /// Thesis eq. 3.2: `½ dΔr/dy` at `y` (central difference over `h`).
    pub fn slope_conicity(&self, y: f64, h: f64) -> f64 {
        0.5 * (self.value(y + h) - self.value(y - h)) / (2.0 * h)
    }

    fn check_range(&self, low: f64, high: f64, amplitude: f64) -> Result<(), ConicityError> {
        let (a, b) = self.range();
        let slack = 1e-12 * (b - a);
        if low < a - slack || high > b + slack {
            return Err(ConicityError::OutOfRange {
                amplitude,
                low: a,
                high: b,
            });
        }
        Ok(())
    }

    /// tanγe for amplitude `amplitude` [m].
    pub fn equivalent_conicity(
        &self,
        amplitude: f64,
        method: ConicityMethod,
    ) -> Result<f64, ConicityError> {
        if amplitude.is_nan() || amplitude <= 0.0 {
            return Err(ConicityError::BadData(format!(
                "amplitude {amplitude} must be positive"
            )));
        }
        let nodes = gauss_legendre(48);
        match method {
            ConicityMethod::Harmonic => {
                self.check_range(-amplitude, amplitude, amplitude)?;
                // (1/(2πŷ)) ∫₀^{2π} Δr(ŷ sin φ) sin φ dφ, Gauss–Legendre on
                // each quarter (Δr is only piecewise smooth).
                let mut sum = 0.0;
                for quarter in 0..4 {
                    let (a, b) = (
                        quarter as f64 * std::f64::consts::FRAC_PI_2,
                        (quarter + 1) as f64 * std::f64::consts::FRAC_PI_2,
                    );
                    for &(x, w) in &nodes {
                        let phi = 0.5 * (a + b) + 0.5 * (b - a) * x;
                        sum += 0.5 * (b - a) * w * self.value(amplitude * phi.sin()) * phi.sin();
                    }
                }
                Ok(sum / (2.0 * std::f64::consts::PI * amplitude))
            }
            ConicityMethod::Integration => {
                // Centre c with s(c + ŷ) = s(c − ŷ) (c = 0 for an odd Δr).
                let (a, b) = self.range();
                let balance = |c: f64| self.integral(c + amplitude) - self.integral(c - amplitude);
                self.check_range(-amplitude, amplitude, amplitude)?;
                let mut c = 0.0;
                if balance(0.0).abs() > 1e-15 * amplitude {
                    let (lo, hi) = (a + amplitude, b - amplitude);
                    if lo >= hi {
                        return Err(ConicityError::OutOfRange {
                            amplitude,
                            low: a,
                            high: b,
                        });
                    }
                    // A restoring Δr makes the balance grow with the centre:
                    // when it does but keeps one sign over the centres the
                    // data allow, the swing's centre lies beyond the data.
                    if balance(lo) * balance(hi) > 0.0 {
                        return Err(if balance(hi) > balance(lo) {
                            ConicityError::CentreOutOfRange {
                                amplitude,
                                low: a,
                                high: b,
                            }
                        } else {
                            ConicityError::NoOscillation { amplitude }
                        });
                    }
                    // The balance keeps the sign it has at `lo` below the centre.
                    let sign = balance(lo).signum() * f64::from(balance(lo) != 0.0);
                    c = roots::bisection(lo, hi, 0.0, 200, |mid| sign * balance(mid) > 0.0);
                    self.check_range(c - amplitude, c + amplitude, amplitude)?;
                }
                let top = self.integral(c + amplitude);
                // Half wavelength / sqrt(e r0) = ∫ dy / sqrt(S − s(y)), with
                // y = c + ŷ sin θ removing the turning-point singularities.
                let mut half = 0.0;
                for &(x, w) in &nodes {
                    let theta = 0.5 * std::f64::consts::PI * x;
                    let y = c + amplitude * theta.sin();
                    let gap = top - self.integral(y);
                    let tolerance =
                        1e-14 * amplitude * self.delta_r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                    if gap < -tolerance {
                        return Err(ConicityError::NoOscillation { amplitude });
                    }
                    if gap <= tolerance {
                        // Δr vanishes over the whole swing (a dead zone): no
                        // restoring force, an infinite wavelength, tanγe = 0.
                        return Ok(0.0);
                    }
                    half += 0.5 * std::f64::consts::PI * w * amplitude * theta.cos() / gap.sqrt();
                }
                // λ = 2 half √(e r0);  tanγe = (2π/λ)² e r0 = (π/half)².
                Ok((std::f64::consts::PI / half).powi(2))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cone_has_its_own_conicity_at_every_amplitude() {
        // Truth: Δr = 2λy gives tanγe = λ by both methods (harmonic motion).
        let lambda = 0.15;
        let y: Vec<f64> = (-100..=100).map(|k| k as f64 * 1e-4).collect();
        let d: Vec<f64> = y.iter().map(|v| 2.0 * lambda * v).collect();
        let delta_r = DeltaR::new(y, d).unwrap();
        for amplitude in [1e-3, 3e-3, 9.9e-3] {
            for method in [ConicityMethod::Integration, ConicityMethod::Harmonic] {
                let value = delta_r.equivalent_conicity(amplitude, method).unwrap();
                assert!(
                    (value - lambda).abs() < 1e-10,
                    "{method:?} {amplitude}: {value}"
                );
            }
        }
        assert!((delta_r.slope_conicity(0.0, 1e-4) - lambda).abs() < 1e-12);
        assert!(matches!(
            delta_r.equivalent_conicity(0.0101, ConicityMethod::Integration),
            Err(ConicityError::OutOfRange { .. })
        ));
    }

    #[test]
    fn gauss_legendre_integrates_polynomials() {
        let nodes = gauss_legendre(48);
        let sum: f64 = nodes.iter().map(|(x, w)| w * x.powi(10)).sum();
        assert!((sum - 2.0 / 11.0).abs() < 1e-14);
    }
}
