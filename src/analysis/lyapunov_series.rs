//! The largest Lyapunov exponent of a measured scalar series (Wolf, Swift,
//! Swinney & Vastano 1985, "Determining Lyapunov exponents from a time
//! series", Physica 16D; thesis §9.3.2).
//!
//! The series is embedded by time delays, `v_i = (s_i, s_(i+d), …,
//! s_(i+(D−1)d))`. A fiducial point and its nearest neighbour (at least a
//! Theiler window apart in time, so the neighbour is not the same stretch of
//! trajectory) are followed for a fixed evolution time; `ln(L'/L)` of the
//! separation accumulates. When the separation outgrows `scale_max`, the
//! neighbour is replaced by the point near the fiducial trajectory whose
//! separation vector is closest in angle to the old one (so the direction of
//! fastest growth is kept); the exponent is the sum over the evolution time.

/// Settings of the estimate. Times are in samples of the series.
#[derive(Clone, Debug)]
pub struct SeriesSettings {
    /// Embedding dimension `D` (≥ 1).
    pub embedding: usize,
    /// Delay `d` between embedding coordinates [samples] (≥ 1).
    pub delay: usize,
    /// Evolution time between measurements [samples] (≥ 1).
    pub evolve: usize,
    /// Separations below this are noise: never chosen as neighbours [series units].
    pub scale_min: f64,
    /// Replace the neighbour when the separation exceeds this [series units].
    pub scale_max: f64,
    /// Neighbours closer in time than this are refused [samples].
    pub theiler_window: usize,
}

impl SeriesSettings {
    /// Defaults for a series: scales 0.1 % and 10 % of its range, evolution
    /// over one delay, Theiler window of one embedding window.
    pub fn for_series(series: &[f64], embedding: usize, delay: usize) -> Self {
        let (low, high) = series
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
                (l.min(v), h.max(v))
            });
        let extent = (high - low).max(f64::MIN_POSITIVE);
        Self {
            embedding,
            delay,
            evolve: delay,
            scale_min: 1e-3 * extent,
            scale_max: 0.1 * extent,
            theiler_window: embedding * delay,
        }
    }
}

/// The estimate and its convergence trace `[(elapsed samples, λ per sample)]`.
#[derive(Clone, Debug)]
pub struct SeriesExponent {
    /// Largest exponent [1/sample]; divide by the sampling interval for 1/s.
    pub exponent: f64,
    /// Divergence curve: (steps evolved, mean log separation).
    pub trace: Vec<(usize, f64)>,
    /// Number of neighbour replacements.
    pub replacements: usize,
}

/// Why an estimate cannot be made.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SeriesError {
    /// The series is too short.
    #[error("the embedding needs at least {needed} samples, the series has {found}")]
    TooShort {
        /// Samples needed.
        needed: usize,
        /// Samples found.
        found: usize,
    },
    /// An inconsistent setting, with what is wrong.
    #[error("{0}")]
    Settings(String),
    /// A reference sample has no neighbour within `scale_max`.
    #[error(
        "no neighbour within {scale_max} of the point at sample {sample} (raise the maximum scale)"
    )]
    NoNeighbour {
        /// The sample's index.
        sample: usize,
        /// The largest separation searched (series unit).
        scale_max: f64,
    },
}

struct Embedding<'a> {
    series: &'a [f64],
    dimension: usize,
    delay: usize,
    points: usize,
}

impl Embedding<'_> {
    fn coordinate(&self, i: usize, k: usize) -> f64 {
        self.series[i + k * self.delay]
    }

    fn distance_squared(&self, i: usize, j: usize) -> f64 {
        (0..self.dimension)
            .map(|k| (self.coordinate(i, k) - self.coordinate(j, k)).powi(2))
            .sum()
    }

    /// A replacement neighbour of fiducial point `i`: within the scales and
    /// the usable range, the smallest angle to `(old − i)` when `old` is
    /// given, else the nearest.
    fn neighbour(
        &self,
        i: usize,
        old: Option<usize>,
        settings: &SeriesSettings,
        last: usize,
    ) -> Option<usize> {
        let (min2, max2) = (settings.scale_min.powi(2), settings.scale_max.powi(2));
        let reference: Option<Vec<f64>> = old.map(|j| {
            (0..self.dimension)
                .map(|k| self.coordinate(j, k) - self.coordinate(i, k))
                .collect()
        });
        let reference_norm = reference
            .as_ref()
            .map(|r| r.iter().map(|v| v * v).sum::<f64>().sqrt());
        let mut best: Option<(f64, usize)> = None;
        let mut nearest: Option<(f64, usize)> = None;
        for j in 0..=last {
            if j.abs_diff(i) <= settings.theiler_window {
                continue;
            }
            let d2 = self.distance_squared(i, j);
            if d2 < min2 {
                continue;
            }
            if nearest.is_none_or(|(d, _)| d2 < d) {
                nearest = Some((d2, j));
            }
            if d2 > max2 {
                continue;
            }
            let score = match (&reference, reference_norm) {
                (Some(r), Some(rn)) if rn > 0.0 => {
                    let dot: f64 = (0..self.dimension)
                        .map(|k| (self.coordinate(j, k) - self.coordinate(i, k)) * r[k])
                        .sum();
                    // Angle first; distance breaks near-ties.
                    -(dot / (d2.sqrt() * rn)) + 1e-3 * d2.sqrt() / settings.scale_max
                }
                _ => d2,
            };
            if best.is_none_or(|(s, _)| score < s) {
                best = Some((score, j));
            }
        }
        best.or(nearest).map(|(_, j)| j)
    }
}

/// Largest Lyapunov exponent of `series` (equally spaced samples).
pub fn largest_exponent_from_series(
    series: &[f64],
    settings: &SeriesSettings,
) -> Result<SeriesExponent, SeriesError> {
    if settings.embedding == 0 || settings.delay == 0 || settings.evolve == 0 {
        return Err(SeriesError::Settings(
            "embedding, delay and evolution time must be at least 1".into(),
        ));
    }
    if settings.scale_min.is_nan()
        || settings.scale_min < 0.0
        || settings.scale_max.is_nan()
        || settings.scale_max <= settings.scale_min
    {
        return Err(SeriesError::Settings(format!(
            "need 0 <= scale_min ({}) < scale_max ({})",
            settings.scale_min, settings.scale_max
        )));
    }
    if let Some(bad) = series.iter().position(|v| !v.is_finite()) {
        return Err(SeriesError::Settings(format!(
            "sample {bad} of the series is not finite"
        )));
    }
    let window = (settings.embedding - 1) * settings.delay;
    let needed = window + 2 * settings.evolve + settings.theiler_window + 2;
    if series.len() < needed {
        return Err(SeriesError::TooShort {
            needed,
            found: series.len(),
        });
    }
    let embedding = Embedding {
        series,
        dimension: settings.embedding,
        delay: settings.delay,
        points: series.len() - window,
    };
    // Neighbours must be able to evolve as far as the fiducial point.
    let last = embedding.points - 1 - settings.evolve;
    let mut fiducial = 0;
    let mut neighbour =
        embedding
            .neighbour(fiducial, None, settings, last)
            .ok_or(SeriesError::NoNeighbour {
                sample: 0,
                scale_max: settings.scale_max,
            })?;
    let mut sum = 0.0;
    let mut elapsed = 0;
    let mut replacements = 0;
    let mut trace = Vec::new();
    while fiducial + settings.evolve < embedding.points
        && neighbour + settings.evolve < embedding.points
    {
        let before = embedding.distance_squared(fiducial, neighbour).sqrt();
        fiducial += settings.evolve;
        neighbour += settings.evolve;
        let after = embedding.distance_squared(fiducial, neighbour).sqrt();
        if before > 0.0 && after > 0.0 {
            sum += (after / before).ln();
            elapsed += settings.evolve;
            trace.push((elapsed, sum / elapsed as f64));
        }
        if fiducial > last {
            break;
        }
        let keep = after <= settings.scale_max
            && after >= settings.scale_min
            && neighbour <= last
            && neighbour.abs_diff(fiducial) > settings.theiler_window;
        if !keep {
            neighbour = embedding
                .neighbour(fiducial, Some(neighbour), settings, last)
                .ok_or(SeriesError::NoNeighbour {
                    sample: fiducial,
                    scale_max: settings.scale_max,
                })?;
            replacements += 1;
        }
    }
    if elapsed == 0 {
        return Err(SeriesError::TooShort {
            needed,
            found: series.len(),
        });
    }
    Ok(SeriesExponent {
        exponent: sum / elapsed as f64,
        trace,
        replacements,
    })
}
