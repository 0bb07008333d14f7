//! Landing steps on breakpoints ([`Breakpoints`]): values of a linear
//! coordinate of the state at which the right-hand side is not smooth
//! (the knots of an interpolated table, the rows of a coefficient table
//! it looks up). A Runge–Kutta step that
//! straddles such a kink has an error estimate of low order in the step,
//! so the step-size controller, which assumes the method's order, rejects
//! step after step there. An integrator that lands a step on the kink
//! instead takes one step up to it and one from it.
//!
//! The landing is asked for only after a rejected step, so a kink too
//! small to matter costs nothing.

use crate::numeric::roots;
use crate::system::Breakpoints;

/// A step being landed on a kink: the step size asked for before (the
/// kink, not the size, failed it), and the kink.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Landing {
    /// The step size the controller had asked for [s].
    pub asked: f64,
    set: usize,
    kink: f64,
    corrections: usize,
}

/// Corrections of a landing step before it is taken as it is.
const MOST_CORRECTIONS: usize = 4;

/// A landing ends within this fraction of the kink's size (or of the
/// step's span in the coordinate) from the kink: the part of the step on
/// the kink's far side is then too small to count.
const LANDING_TOLERANCE: f64 = 1e-12;

impl Landing {
    /// The landing onto the first kink that the step just attempted
    /// between the states `ends` (with `rates` there, signed step `h` [s])
    /// straddles, over every set, and the step size [s] onto it; `None`
    /// when it straddles none.
    pub(crate) fn onto_first_kink(
        breakpoints: &[Breakpoints],
        ends: [&[f64]; 2],
        rates: [&[f64]; 2],
        h: f64,
    ) -> Option<(Landing, f64)> {
        let mut first: Option<(Landing, f64)> = None;
        for (set, points) in breakpoints.iter().enumerate() {
            let (g0, g1) = (points.value(ends[0]), points.value(ends[1]));
            let margin = 4.0 * f64::EPSILON * g0.abs().max(g1.abs());
            let Some(kink) = points.first_between(g0, g1, margin) else {
                continue;
            };
            let (r0, r1) = (points.value(rates[0]), points.value(rates[1]));
            let fraction = crossing_fraction(g0, g1, r0 * h, r1 * h, kink);
            if fraction > 0.0 && fraction < 1.0 && first.is_none_or(|(_, f)| fraction < f) {
                let landing = Landing {
                    asked: h.abs(),
                    set,
                    kink,
                    corrections: 0,
                };
                first = Some((landing, fraction));
            }
        }
        first.map(|(landing, fraction)| (landing, fraction * h.abs()))
    }

    /// The corrected step size [s] when the landing step just attempted
    /// (signed `h`, ending at `x_new` with rate `rate_end`) missed the kink
    /// by more than the tolerance: one Newton step in time on the
    /// coordinate. `None`: close enough, or corrected often enough.
    pub(crate) fn correction(
        &mut self,
        breakpoints: &[Breakpoints],
        start: &[f64],
        x_new: &[f64],
        rate_end: &[f64],
        h: f64,
    ) -> Option<f64> {
        let points = &breakpoints[self.set];
        let (g0, g1) = (points.value(start), points.value(x_new));
        let miss = self.kink - g1;
        let tolerance = LANDING_TOLERANCE * self.kink.abs().max((g1 - g0).abs());
        let rate = points.value(rate_end);
        if miss.abs() <= tolerance || self.corrections >= MOST_CORRECTIONS || rate == 0.0 {
            return None;
        }
        self.corrections += 1;
        let corrected = h + miss / rate;
        // Same direction, and not beyond the step first asked for.
        (corrected * h > 0.0 && corrected.abs() < self.asked).then_some(corrected.abs())
    }
}

/// The fraction `s` in (0, 1) of a step at which the coordinate, going
/// from `g0` with rate `r0·h` to `g1` with rate `r1·h` (rates times the
/// step, so in the coordinate's units), reaches `target`, on the cubic
/// Hermite curve through the two ends. `target` lies strictly between `g0`
/// and `g1`, so the curve crosses it; bisection finds the first crossing
/// to rounding.
pub fn crossing_fraction(g0: f64, g1: f64, r0: f64, r1: f64, target: f64) -> f64 {
    let curve = |s: f64| {
        let (s2, s3) = (s * s, s * s * s);
        (2.0 * s3 - 3.0 * s2 + 1.0) * g0
            + (s3 - 2.0 * s2 + s) * r0
            + (-2.0 * s3 + 3.0 * s2) * g1
            + (s3 - s2) * r1
            - target
    };
    // The first sign change on a grid, then bisection inside it: the cubic
    // may cross more than once when the rates disagree with the chord.
    let start = curve(0.0).signum();
    let grid = 8;
    let mut low = 0.0;
    let mut high = 1.0;
    for k in 1..=grid {
        let s = k as f64 / grid as f64;
        if curve(s).signum() != start {
            high = s;
            break;
        }
        low = s;
    }
    roots::bisection(low, high, 0.0, 60, |s| curve(s).signum() == start)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_crossing_of_a_cubic_is_found_to_rounding() {
        // g(s) = s³ on [0, 1]: g0 = 0, g1 = 1, rates 0 and 3 (times h = 1).
        let s = crossing_fraction(0.0, 1.0, 0.0, 3.0, 0.125);
        assert!((s - 0.5).abs() < 1e-14, "{s}");
        // A falling straight line.
        let s = crossing_fraction(1.0, -1.0, -2.0, -2.0, 0.5);
        assert!((s - 0.25).abs() < 1e-14, "{s}");
    }
}
