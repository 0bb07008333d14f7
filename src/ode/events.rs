//! Event location: the times at which a scalar function `g(t, x(t))` crosses
//! zero in a chosen direction, found on the dense output of each step.
//!
//! This is what Poincaré sections and period detection use. The root is
//! bracketed by the step and refined by Brent's method on the continuous
//! extension until the bracket is below 4 ulp of `t`, so the located time is as
//! accurate as the dense output itself (7th order for DOP853).

use super::integrator::Step;

/// Which zero crossings count.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    /// `g` goes from negative to non-negative.
    Rising,
    /// `g` goes from positive to non-positive.
    Falling,
    /// Either.
    Either,
}

/// A located event.
#[derive(Clone, Debug, PartialEq)]
pub struct EventHit {
    pub t: f64,
    pub x: Vec<f64>,
}

/// Watches the steps of an integration for zero crossings of `g`.
pub struct EventLocator<G: Fn(f64, &[f64]) -> f64> {
    g: G,
    direction: Direction,
    previous: Option<f64>,
    work: Vec<f64>,
}

impl<G: Fn(f64, &[f64]) -> f64> EventLocator<G> {
    pub fn new(g: G, direction: Direction) -> Self {
        Self {
            g,
            direction,
            previous: None,
            work: Vec::new(),
        }
    }

    /// Forget the last value of `g` (for a new integration).
    pub fn reset(&mut self) {
        self.previous = None;
    }

    fn crosses(&self, before: f64, after: f64) -> bool {
        let rising = before < 0.0 && after >= 0.0;
        let falling = before > 0.0 && after <= 0.0;
        match self.direction {
            Direction::Rising => rising,
            Direction::Falling => falling,
            Direction::Either => rising || falling,
        }
    }

    /// The crossing inside `step`, if there is one. (At most one per step is
    /// reported: steps are far shorter than the time between sections.)
    pub fn check(&mut self, step: &Step<'_>) -> Option<EventHit> {
        let g_old = match self.previous {
            Some(v) => v,
            None => (self.g)(step.t_old, step.x_old),
        };
        let g_new = (self.g)(step.t_new, step.x_new);
        self.previous = Some(g_new);
        if !self.crosses(g_old, g_new) {
            return None;
        }
        self.work.resize(step.x_old.len(), 0.0);
        let t = self.brent(step, g_old, g_new);
        let mut x = vec![0.0; step.x_old.len()];
        step.interpolate(t, &mut x);
        Some(EventHit { t, x })
    }

    fn value_at(&mut self, step: &Step<'_>, t: f64) -> f64 {
        step.interpolate(t, &mut self.work);
        (self.g)(t, &self.work)
    }

    /// Brent's method (R. P. Brent, *Algorithms for Minimization without
    /// Derivatives*, 1973, ch. 4) on `[t_old, t_new]`.
    fn brent(&mut self, step: &Step<'_>, g_old: f64, g_new: f64) -> f64 {
        let (mut a, mut b) = (step.t_old, step.t_new);
        let (mut fa, mut fb) = (g_old, g_new);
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
            fb = self.value_at(step, b);
        }
        b
    }
}
