//! Wheel and rail profiles: reading SIMPACK `.prw`/`.prr` files and plain
//! two-column `y z` text (mm), orientation, checks, and a smoothing cubic
//! spline with continuous slope and curvature.
//!
//! Canonical form used everywhere inside (SI units): the lateral coordinate
//! `s` [m] points to the field side (outward) of a right-hand wheel or rail,
//! and `z` [m] points down: for a wheel it is the increase of rolling radius
//! over the tread datum (the flange tip has the largest `z`, the flange lies
//! at negative `s`); for a rail it is the depth below the top (the gauge face
//! lies at negative `s`). SIMPACK files are brought there by their own
//! `mirror.y`/`mirror.z` flags and `units.len.f`; plain files by the options
//! of [`ProfileOptions`].

use thiserror::Error;

/// Whether a profile is a wheel or a rail.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProfileKind {
    /// A wheel profile.
    Wheel,
    /// A rail profile.
    Rail,
}

/// How to orient a plain `y z` file (SIMPACK files carry their own flags).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProfileOptions {
    /// Mirror `y` (use when the flange, or the rail's gauge face, lies at
    /// positive `y` in the file).
    pub mirror_y: bool,
    /// The file's `z` points up (flip it to the canonical downward `z`).
    pub z_up: bool,
    /// Shift added to `y` after mirroring [m].
    pub shift_y: f64,
    /// Shift added to `z` after flipping [m].
    pub shift_z: f64,
    /// Smoothing value of the spline [m³] (0 interpolates).
    pub smoothing: f64,
}

impl Default for ProfileOptions {
    fn default() -> Self {
        Self {
            mirror_y: false,
            z_up: false,
            shift_y: 0.0,
            shift_z: 0.0,
            smoothing: 0.0,
        }
    }
}

/// Why a profile could not be read.
#[derive(Clone, Debug, PartialEq, Error)]
#[error("{0}")]
pub struct ProfileError(pub String);

/// A profile as a smooth function `z(s)`: a cubic spline through (or, with
/// smoothing, near) the points, natural at the ends.
#[derive(Clone, Debug)]
pub struct Profile {
    /// Wheel or rail.
    pub kind: ProfileKind,
    /// Knots `s_i` [m], strictly increasing.
    s: Vec<f64>,
    /// Spline values `z_i` [m] at the knots.
    z: Vec<f64>,
    /// Second derivatives `z''_i` [1/m] at the knots.
    second: Vec<f64>,
}

/// Raw points of a SIMPACK file with its orientation flags applied.
/// Points `(y, z)` [m] and the header's profile kind.
type SimpackPoints = (Vec<(f64, f64)>, Option<ProfileKind>);

fn read_simpack(text: &str) -> Result<SimpackPoints, ProfileError> {
    let mut points = Vec::new();
    let (mut mirror_y, mut mirror_z) = (false, false);
    let (mut shift_y, mut shift_z) = (0.0, 0.0);
    let mut factor = 1000.0;
    let mut kind = None;
    let mut inside = false;
    for (number, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.starts_with('!') || line.starts_with('%') || line.is_empty() {
            continue;
        }
        let content = line.split('!').next().unwrap_or("").trim();
        if content == "point.begin" {
            inside = true;
            continue;
        }
        if content == "point.end" {
            inside = false;
            continue;
        }
        if inside {
            let values: Vec<f64> = content
                .split_whitespace()
                .map(|v| v.parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| {
                    ProfileError(format!(
                        "line {}: expected numbers 'y z [weight]', found '{content}'",
                        number + 1
                    ))
                })?;
            if values.len() < 2 {
                return Err(ProfileError(format!(
                    "line {}: a point needs y and z",
                    number + 1
                )));
            }
            points.push((values[0], values[1]));
            continue;
        }
        if let Some((key, value)) = content.split_once('=') {
            let (key, value) = (key.trim(), value.trim().trim_matches('\''));
            let number_value = || {
                value.parse::<f64>().map_err(|_| {
                    ProfileError(format!(
                        "line {}: '{key}' needs a number, found '{value}'",
                        number + 1
                    ))
                })
            };
            match key {
                "mirror.y" => mirror_y = number_value()? != 0.0,
                "mirror.z" => mirror_z = number_value()? != 0.0,
                "shift.y" => shift_y = number_value()?,
                "shift.z" => shift_z = number_value()?,
                "units.len.f" => factor = number_value()?,
                "type" if kind.is_none() => {
                    kind = Some(if number_value()? == 1.0 {
                        ProfileKind::Wheel
                    } else {
                        ProfileKind::Rail
                    })
                }
                _ => {}
            }
        }
    }
    if factor.is_nan() || factor <= 0.0 {
        return Err(ProfileError(format!(
            "units.len.f = {factor} must be positive"
        )));
    }
    let oriented = points
        .into_iter()
        .map(|(y, z)| {
            let y = if mirror_y { -y } else { y } + shift_y;
            let z = if mirror_z { -z } else { z } + shift_z;
            (y / factor, z / factor)
        })
        .collect();
    Ok((oriented, kind))
}

/// Raw points of a two-column file in mm (`#`, `%`, `!` start comments).
fn read_columns(text: &str) -> Result<Vec<(f64, f64)>, ProfileError> {
    let mut points = Vec::new();
    for (number, raw) in text.lines().enumerate() {
        let line = raw.split(['#', '%', '!']).next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let values: Vec<f64> = line
            .split(|c: char| c.is_whitespace() || c == ',' || c == ';')
            .filter(|v| !v.is_empty())
            .map(|v| v.parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| {
                ProfileError(format!(
                    "line {}: expected two numbers 'y z' in mm, found '{line}'",
                    number + 1
                ))
            })?;
        if values.len() < 2 {
            return Err(ProfileError(format!(
                "line {}: expected two numbers 'y z' in mm",
                number + 1
            )));
        }
        points.push((values[0] * 1e-3, values[1] * 1e-3));
    }
    Ok(points)
}

impl Profile {
    /// Read a profile file: SIMPACK when the text holds `point.begin`,
    /// two columns in mm otherwise. `kind` must match a SIMPACK file's type.
    pub fn from_text(
        text: &str,
        kind: ProfileKind,
        options: &ProfileOptions,
    ) -> Result<Profile, ProfileError> {
        let mut points = if text.contains("point.begin") {
            let (points, file_kind) = read_simpack(text)?;
            if let Some(file_kind) = file_kind {
                if file_kind != kind {
                    return Err(ProfileError(format!(
                        "the file is a {} profile (header type), not a {} profile",
                        if file_kind == ProfileKind::Wheel {
                            "wheel"
                        } else {
                            "rail"
                        },
                        if kind == ProfileKind::Wheel {
                            "wheel"
                        } else {
                            "rail"
                        }
                    )));
                }
            }
            points
        } else {
            read_columns(text)?
        };
        for p in &mut points {
            if options.mirror_y {
                p.0 = -p.0;
            }
            if options.z_up {
                p.1 = -p.1;
            }
            p.0 += options.shift_y;
            p.1 += options.shift_z;
        }
        if points.len() >= 2 {
            let span = points.iter().map(|p| p.0).fold(f64::NEG_INFINITY, f64::max)
                - points.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
            if span < 1e-3 {
                return Err(ProfileError(format!(
                    "the lateral extent is only {:.3} mm: the numbers look like metres, profiles are read in mm",
                    span * 1e3
                )));
            }
            if span > 10.0 {
                return Err(ProfileError(format!("the lateral extent is {:.1} m: the numbers look like µm or wrong units; profiles are read in mm", span)));
            }
        }
        Self::from_points(points, kind, options.smoothing)
    }

    /// Build from canonical points `(s, z)` [m], in file order.
    pub fn from_points(
        mut points: Vec<(f64, f64)>,
        kind: ProfileKind,
        smoothing: f64,
    ) -> Result<Profile, ProfileError> {
        if let Some((k, _)) = points
            .iter()
            .enumerate()
            .find(|(_, p)| !p.0.is_finite() || !p.1.is_finite())
        {
            return Err(ProfileError(format!("point {} is not finite", k + 1)));
        }
        if points.len() < 10 {
            return Err(ProfileError(format!(
                "too few points ({}); a profile needs at least 10",
                points.len()
            )));
        }
        // Order by s; files may run either way.
        if points.first().map(|p| p.0) > points.last().map(|p| p.0) {
            points.reverse();
        }
        // Drop vertical or overhanging ends (flange back, rail sides): the
        // contact search needs z as a function of s.
        let mut start = 0;
        while start + 1 < points.len() && points[start + 1].0 <= points[start].0 {
            start += 1;
        }
        let mut end = points.len();
        while end > start + 1 && points[end - 1].0 <= points[end - 2].0 {
            end -= 1;
        }
        let points = &points[start..end];
        if let Some(k) = (1..points.len()).find(|&k| points[k].0 <= points[k - 1].0) {
            return Err(ProfileError(format!(
                "the profile folds back at point {} (s = {:.4} mm after {:.4} mm): it is unsorted or self-intersecting",
                start + k + 1,
                points[k].0 * 1e3,
                points[k - 1].0 * 1e3
            )));
        }
        if points.len() < 10 {
            return Err(ProfileError(
                "fewer than 10 points remain once vertical ends are removed".into(),
            ));
        }
        if smoothing.is_nan() || smoothing < 0.0 {
            return Err(ProfileError(format!(
                "smoothing {smoothing} must be non-negative"
            )));
        }
        let s: Vec<f64> = points.iter().map(|p| p.0).collect();
        let data: Vec<f64> = points.iter().map(|p| p.1).collect();
        let (z, second) = smoothing_spline(&s, &data, smoothing);
        Ok(Profile { kind, s, z, second })
    }

    /// Analytic profiles for tests, sampled every 0.1 mm over `[s0, s1]`
    /// (at least 200 points).
    fn sampled(kind: ProfileKind, s0: f64, s1: f64, f: impl Fn(f64) -> f64) -> Profile {
        let count = (((s1 - s0) / 1e-4).round() as usize).max(200);
        let points = (0..=count).map(|k| {
            let s = s0 + (s1 - s0) * k as f64 / count as f64;
            (s, f(s))
        });
        Profile::from_points(points.collect(), kind, 0.0).expect("valid analytic profile")
    }

    /// A conical wheel of conicity `λ` (radius decreasing outward), no flange.
    pub fn cone(conicity: f64, s0: f64, s1: f64) -> Profile {
        Self::sampled(ProfileKind::Wheel, s0, s1, |s| -conicity * s)
    }

    /// A rail head that is a circular arc of radius `radius` [m].
    pub fn circular_rail(radius: f64, half_width: f64) -> Profile {
        Self::sampled(ProfileKind::Rail, -half_width, half_width, |s| {
            radius - (radius * radius - s * s).sqrt()
        })
    }

    /// A knife-edge rail: a very sharp crown (radius `radius`, e.g. 1 mm).
    pub fn knife_edge(radius: f64) -> Profile {
        Self::sampled(ProfileKind::Rail, -0.9 * radius, 0.9 * radius, |s| {
            radius - (radius * radius - s * s).sqrt()
        })
    }

    /// `[s_min, s_max]` [m].
    pub fn range(&self) -> (f64, f64) {
        (self.s[0], self.s[self.s.len() - 1])
    }

    fn interval(&self, s: f64) -> usize {
        crate::util::knot_interval(&self.s, s)
    }

    /// `(z, z', z'')` at `s` (clamped to the range).
    pub fn evaluate(&self, s: f64) -> (f64, f64, f64) {
        let (lo, hi) = self.range();
        let s = s.clamp(lo, hi);
        let k = self.interval(s);
        let h = self.s[k + 1] - self.s[k];
        let (a, b) = ((self.s[k + 1] - s) / h, (s - self.s[k]) / h);
        let (m0, m1) = (self.second[k], self.second[k + 1]);
        let z = a * self.z[k]
            + b * self.z[k + 1]
            + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h * h / 6.0;
        let slope = (self.z[k + 1] - self.z[k]) / h
            + ((1.0 - 3.0 * a * a) * m0 + (3.0 * b * b - 1.0) * m1) * h / 6.0;
        let second = a * m0 + b * m1;
        (z, slope, second)
    }

    /// Profile curvature `z''/(1 + z'²)^(3/2)` [1/m] at `s` (positive where
    /// `z` is convex upward, i.e. curving away from the other body for a rail).
    pub fn curvature(&self, s: f64) -> f64 {
        let (_, d1, d2) = self.evaluate(s);
        d2 / (1.0 + d1 * d1).powf(1.5)
    }

    /// The knots (for plotting and output).
    pub fn knots(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.s.iter().copied().zip(self.z.iter().copied())
    }
}

/// Cubic smoothing spline (Reinsch 1967; Green & Silverman 1994, §2.3):
/// minimise `Σ (z_i − f(s_i))² + λ ∫ f''² ds`. Returns the fitted values and
/// second derivatives at the knots (natural ends). `λ = 0` interpolates.
/// The banded system `(R + λ QᵀQ) γ = Qᵀ z` is solved by a band Cholesky.
pub(crate) fn smoothing_spline(s: &[f64], z: &[f64], lambda: f64) -> (Vec<f64>, Vec<f64>) {
    let n = s.len();
    let m = n - 2;
    let h: Vec<f64> = (0..n - 1).map(|i| s[i + 1] - s[i]).collect();
    // Q (n × m): column j (interior knot j+1) has 1/h_j, −1/h_j − 1/h_{j+1}, 1/h_{j+1}.
    let q = |j: usize| -> [f64; 3] { [1.0 / h[j], -1.0 / h[j] - 1.0 / h[j + 1], 1.0 / h[j + 1]] };
    // Symmetric pentadiagonal A = R + λ QᵀQ, stored as diagonals 0, 1, 2.
    let mut d0 = vec![0.0; m];
    let mut d1 = vec![0.0; m];
    let mut d2 = vec![0.0; m];
    for j in 0..m {
        d0[j] = (h[j] + h[j + 1]) / 3.0;
        if j + 1 < m {
            d1[j] = h[j + 1] / 6.0;
        }
        let qj = q(j);
        d0[j] += lambda * (qj[0] * qj[0] + qj[1] * qj[1] + qj[2] * qj[2]);
        if j + 1 < m {
            let qk = q(j + 1);
            // Column j touches rows j..j+2, column j+1 rows j+1..j+3.
            d1[j] += lambda * (qj[1] * qk[0] + qj[2] * qk[1]);
        }
        if j + 2 < m {
            let qk = q(j + 2);
            d2[j] += lambda * (qj[2] * qk[0]);
        }
    }
    let mut rhs: Vec<f64> = (0..m)
        .map(|j| {
            let qj = q(j);
            qj[0] * z[j] + qj[1] * z[j + 1] + qj[2] * z[j + 2]
        })
        .collect();
    // Band Cholesky A = L Lᵀ with L lower, bandwidth 2.
    let mut l0 = vec![0.0; m];
    let mut l1 = vec![0.0; m];
    let mut l2 = vec![0.0; m];
    for j in 0..m {
        let mut diag = d0[j];
        if j >= 1 {
            diag -= l1[j - 1] * l1[j - 1];
        }
        if j >= 2 {
            diag -= l2[j - 2] * l2[j - 2];
        }
        l0[j] = diag.max(1e-300).sqrt();
        if j + 1 < m {
            let mut v = d1[j];
            if j >= 1 {
                v -= l1[j - 1] * l2[j - 1];
            }
            l1[j] = v / l0[j];
        }
        if j + 2 < m {
            l2[j] = d2[j] / l0[j];
        }
    }
    // Forward: L y = rhs.
    for j in 0..m {
        let mut v = rhs[j];
        if j >= 1 {
            v -= l1[j - 1] * rhs[j - 1];
        }
        if j >= 2 {
            v -= l2[j - 2] * rhs[j - 2];
        }
        rhs[j] = v / l0[j];
    }
    // Backward: Lᵀ γ = y.
    for j in (0..m).rev() {
        let mut v = rhs[j];
        if j + 1 < m {
            v -= l1[j] * rhs[j + 1];
        }
        if j + 2 < m {
            v -= l2[j] * rhs[j + 2];
        }
        rhs[j] = v / l0[j];
    }
    let gamma = rhs;
    // Fitted values g = z − λ Q γ.
    let mut fitted = z.to_vec();
    for j in 0..m {
        let qj = q(j);
        fitted[j] -= lambda * qj[0] * gamma[j];
        fitted[j + 1] -= lambda * qj[1] * gamma[j];
        fitted[j + 2] -= lambda * qj[2] * gamma[j];
    }
    let mut second = vec![0.0; n];
    second[1..n - 1].copy_from_slice(&gamma);
    (fitted, second)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolating_spline_reproduces_a_circle_and_its_curvature() {
        // Truth: a circular rail head of radius 0.3 m has curvature 1/0.3
        // everywhere; the interpolating spline on 0.1 mm knots recovers it to
        // 1e-4 relative away from the natural ends.
        let rail = Profile::circular_rail(0.3, 0.03);
        for s in [-0.02, -0.005, 0.0, 0.013, 0.02] {
            let (z, _, _) = rail.evaluate(s);
            assert!((z - (0.3 - (0.09f64 - s * s).sqrt())).abs() < 1e-12);
            let k = rail.curvature(s);
            assert!((k * 0.3 - 1.0).abs() < 1e-4, "curvature {k} at {s}");
        }
    }

    #[test]
    fn smoothing_fits_a_line_through_noise() {
        // Truth: with a large smoothing value the spline tends to the
        // least-squares line; noise of ±1e-5 on a line leaves the fit within
        // 1e-5 of it and with a curvature near zero.
        let points: Vec<(f64, f64)> = (0..200)
            .map(|k| {
                let s = k as f64 * 1e-4;
                (s, 0.05 * s + if k % 2 == 0 { 1e-5 } else { -1e-5 })
            })
            .collect();
        let profile = Profile::from_points(points, ProfileKind::Rail, 1e-3).unwrap();
        for s in [0.003, 0.01, 0.015] {
            let (z, slope, second) = profile.evaluate(s);
            assert!((z - 0.05 * s).abs() < 1e-5, "{z}");
            assert!(
                (slope - 0.05).abs() < 1e-2 && second.abs() < 1.0,
                "{slope} {second}"
            );
        }
    }
}
