//! Scalar roots, each method written once: bisection on a monotone
//! predicate, Brent's method on a bracket, Newton's method (optionally
//! safeguarded by a bracket), a clamped secant, and the Illinois regula
//! falsi as a bracket the caller drives (for roots of expensive functions
//! whose every evaluation is a computation the caller keeps, such as a
//! corrected point of a branch).

/// Bisection of `[lo, hi]` for the point where `above(x)` (the root lies
/// above `x`) turns false, until the bracket is at most `width` wide or
/// after `max_iterations` halvings. Returns the midpoint of the last
/// bracket.
pub fn bisection(
    mut lo: f64,
    mut hi: f64,
    width: f64,
    max_iterations: usize,
    mut above: impl FnMut(f64) -> bool,
) -> f64 {
    let mut iterations = 0;
    while iterations < max_iterations && hi - lo > width {
        let mid = 0.5 * (lo + hi);
        if above(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
        iterations += 1;
    }
    0.5 * (lo + hi)
}

/// Brent's method (R. P. Brent, *Algorithms for Minimization without
/// Derivatives*, 1973, ch. 4) for a root of `f` in `[a, b]` with
/// `f(a) = fa`, `f(b) = fb` of opposite signs, to the machine's resolution
/// of the root (`2ε|x|`), at most 200 evaluations.
pub fn brent(
    mut a: f64,
    mut b: f64,
    mut fa: f64,
    mut fb: f64,
    mut f: impl FnMut(f64) -> f64,
) -> f64 {
    if fb == 0.0 {
        return b;
    }
    let (mut c, mut fc) = (a, fa);
    let mut d = b - a;
    let mut e = d;
    for _ in 0..200 {
        if (fb > 0.0) == (fc > 0.0) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tolerance = 2.0 * f64::EPSILON * b.abs().max(f64::MIN_POSITIVE);
        let m = 0.5 * (c - b);
        if m.abs() <= tolerance || fb == 0.0 {
            return b;
        }
        if e.abs() >= tolerance && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                let qa = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * m * qa * (qa - r) - (b - a) * (r - 1.0));
                q = (qa - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tolerance * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tolerance {
            d
        } else {
            tolerance.copysign(m)
        };
        fb = f(b);
    }
    b
}

/// When Newton's method stops.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NewtonStop {
    /// Stop when the step is at most `absolute + relative |x|`.
    pub absolute: f64,
    /// Relative part of the step tolerance [-].
    pub relative: f64,
    /// At most this many steps.
    pub max_iterations: usize,
}

/// Newton's method from `x`: `f(x)` gives the value and the derivative.
/// With a `bracket` `(lo, hi)` around the root, a step that would leave it
/// is replaced by a bisection of the bracket kept on the sign of `f`
/// (safeguarded Newton); without one the plain iteration runs. Returns the
/// last iterate.
pub fn newton(
    mut x: f64,
    bracket: Option<(f64, f64)>,
    stop: NewtonStop,
    mut f: impl FnMut(f64) -> (f64, f64),
) -> f64 {
    let mut bracket = bracket.map(|(lo, hi)| (lo, hi, f(lo).0.signum()));
    for _ in 0..stop.max_iterations {
        let (value, slope) = f(x);
        let mut step = value / slope;
        let mut next = x - step;
        if let Some((lo, hi, sign_lo)) = &mut bracket {
            if value.signum() == *sign_lo {
                *lo = x;
            } else {
                *hi = x;
            }
            let (low, high) = (lo.min(*hi), lo.max(*hi));
            if !(next > low && next < high) {
                next = 0.5 * (*lo + *hi);
                step = x - next;
            }
        }
        x = next;
        if step.abs() <= stop.absolute + stop.relative * x.abs() {
            break;
        }
    }
    x
}

/// A secant iteration from `a`, `b` whose steps are clamped to at most
/// `max_step`, stopping when `|f| < f_tolerance`, the iterates are within
/// `x_tolerance`, the secant is flat, or after `max_iterations`. `f` may
/// fail (`None`), which ends the iteration with `None`. Returns the last
/// iterate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SecantSettings {
    /// Largest step allowed (x unit).
    pub max_step: f64,
    /// Stop when `|f|` is at most this (f unit).
    pub f_tolerance: f64,
    /// Stop when the step is at most this (x unit).
    pub x_tolerance: f64,
    /// The secant is flat when `|f(b) − f(a)|` is below this.
    pub flat: f64,
    /// At most this many iterations.
    pub max_iterations: usize,
}

/// See [`SecantSettings`].
pub fn secant(
    mut a: f64,
    mut b: f64,
    settings: &SecantSettings,
    mut f: impl FnMut(f64) -> Option<f64>,
) -> Option<f64> {
    let mut fa = f(a)?;
    let mut fb = f(b)?;
    for _ in 0..settings.max_iterations {
        if (fb - fa).abs() < settings.flat {
            break;
        }
        let c = b - fb * (b - a) / (fb - fa);
        let c = c.clamp(b - settings.max_step, b + settings.max_step);
        a = b;
        fa = fb;
        b = c;
        fb = f(b)?;
        if fb.abs() < settings.f_tolerance || (b - a).abs() < settings.x_tolerance {
            break;
        }
    }
    Some(b)
}

/// Which end of an [`Illinois`] bracket a new point replaced.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BracketEnd {
    /// The lower end `s_lo`.
    Low,
    /// The upper end `s_hi`.
    High,
}

/// The regula falsi with the Illinois modification on a bracket
/// `[s_lo, s_hi]` of a function with values of opposite signs at its ends,
/// driven by the caller: [`Illinois::next`] proposes the next point (kept
/// inside the middle 90 % of the bracket, so that a function known only by
/// its sign is bisected), the caller evaluates it and reports the value to
/// [`Illinois::update`], which says which end it replaced. An end retained
/// twice in a row has its value halved (the Illinois rule), which keeps the
/// convergence superlinear where plain regula falsi stalls.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Illinois {
    /// Lower end of the bracket.
    pub s_lo: f64,
    /// Upper end of the bracket.
    pub s_hi: f64,
    v_lo: f64,
    v_hi: f64,
    retained: Option<BracketEnd>,
}

impl Illinois {
    /// A bracket with values `v_lo` at `s_lo` and `v_hi` at `s_hi`.
    pub fn new(s_lo: f64, v_lo: f64, s_hi: f64, v_hi: f64) -> Self {
        Self {
            s_lo,
            s_hi,
            v_lo,
            v_hi,
            retained: None,
        }
    }

    /// The bracket's width.
    pub fn width(&self) -> f64 {
        self.s_hi - self.s_lo
    }

    /// The next point to evaluate.
    pub fn next(&self) -> f64 {
        let s = if self.v_hi != self.v_lo {
            self.s_lo - self.v_lo * (self.s_hi - self.s_lo) / (self.v_hi - self.v_lo)
        } else {
            0.5 * (self.s_lo + self.s_hi)
        };
        let width = self.width();
        s.clamp(self.s_lo + 0.05 * width, self.s_hi - 0.05 * width)
    }

    /// The value `v` (not zero) at `s`, the point [`Illinois::next`] gave:
    /// it replaces the end whose value has its sign.
    pub fn update(&mut self, s: f64, v: f64) -> BracketEnd {
        let sign = |x: f64| {
            if x > 0.0 {
                1
            } else if x < 0.0 {
                -1
            } else {
                0
            }
        };
        if sign(v) == sign(self.v_lo) {
            self.s_lo = s;
            self.v_lo = v;
            if self.retained == Some(BracketEnd::Low) {
                self.v_hi *= 0.5;
            }
            self.retained = Some(BracketEnd::Low);
            BracketEnd::Low
        } else {
            self.s_hi = s;
            self.v_hi = v;
            if self.retained == Some(BracketEnd::High) {
                self.v_lo *= 0.5;
            }
            self.retained = Some(BracketEnd::High);
            BracketEnd::High
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Truth for every method: the roots of x³ − 2 (2^(1/3)) and of
    // cos x − x (the Dottie number 0.739085133215160641655...), known to
    // more digits than f64 holds; each method must reach them to a few
    // ulps (its own stopping rule's resolution).
    const CUBE_ROOT_2: f64 = 1.259_921_049_894_873_2;
    const DOTTIE: f64 = 0.739_085_133_215_160_6;

    #[test]
    fn bisection_finds_the_switch_of_a_predicate() {
        let x = bisection(0.0, 2.0, 1e-15, 200, |x| x * x * x < 2.0);
        assert!((x - CUBE_ROOT_2).abs() < 1e-15);
        // Fixed iterations, no width: 200 halvings leave adjacent floats.
        let x = bisection(0.0, 1.0, 0.0, 200, |x| x.cos() - x > 0.0);
        assert!((x - DOTTIE).abs() <= 2.0 * f64::EPSILON);
    }

    #[test]
    fn brent_converges_to_the_resolution() {
        let f = |x: f64| x.cos() - x;
        let x = brent(0.0, 1.0, f(0.0), f(1.0), f);
        assert!((x - DOTTIE).abs() <= 4.0 * f64::EPSILON, "{x}");
        let g = |x: f64| x * x * x - 2.0;
        let x = brent(1.0, 2.0, g(1.0), g(2.0), g);
        assert!(
            (x - CUBE_ROOT_2).abs() <= 4.0 * f64::EPSILON * CUBE_ROOT_2,
            "{x}"
        );
    }

    #[test]
    fn newton_plain_and_safeguarded() {
        let stop = NewtonStop {
            absolute: 1e-15,
            relative: 0.0,
            max_iterations: 50,
        };
        let f = |x: f64| (x * x * x - 2.0, 3.0 * x * x);
        assert!((newton(1.0, None, stop, f) - CUBE_ROOT_2).abs() < 1e-15);
        // From x = 0.05 the plain step overshoots to ~267; the bracket
        // [0, 2] keeps the safeguarded iteration inside, and it converges
        // (by bisection where Newton's steps would leave the bracket, so it
        // may take as many steps as halving 2 down to 1e-15).
        let safeguarded = NewtonStop {
            max_iterations: 100,
            ..stop
        };
        let x = newton(0.05, Some((0.0, 2.0)), safeguarded, f);
        assert!((x - CUBE_ROOT_2).abs() < 1e-15, "{x}");
    }

    #[test]
    fn secant_and_illinois_converge() {
        let settings = SecantSettings {
            max_step: 0.5,
            f_tolerance: 1e-15,
            x_tolerance: 1e-16,
            flat: 1e-300,
            max_iterations: 60,
        };
        let x = secant(0.0, 0.1, &settings, |x| Some(x.cos() - x)).unwrap();
        assert!((x - DOTTIE).abs() < 1e-14, "{x}");
        assert_eq!(secant(0.0, 0.1, &settings, |_| None), None);
        let f = |x: f64| x.cos() - x;
        let mut bracket = Illinois::new(0.0, f(0.0), 1.0, f(1.0));
        let mut evaluations = 0;
        while bracket.width() > 1e-13 && evaluations < 80 {
            let s = bracket.next();
            bracket.update(s, f(s));
            evaluations += 1;
        }
        assert!(
            (bracket.s_lo - DOTTIE).abs() < 1e-13 && evaluations < 40,
            "{evaluations}"
        );
    }
}
