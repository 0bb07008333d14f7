//! Small helpers shared across modules.

use std::sync::atomic::{AtomicBool, Ordering};

static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Ask long runs to stop after the point (step, cell) they are computing,
/// keeping what they computed; the CLI calls it on SIGINT and SIGTERM.
pub fn request_interrupt() {
    INTERRUPTED.store(true, Ordering::SeqCst);
}

/// True once [`request_interrupt`] was called.
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::Relaxed)
}

/// A tiny deterministic pseudo-random generator (SplitMix64, Steele et al.
/// 2014) for reproducible test points; not for statistics.
pub struct SplitMix64(u64);

impl SplitMix64 {
    /// A generator started from `seed`.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next pseudo-random 64-bit value.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `[low, high)`.
    pub fn uniform(&mut self, low: f64, high: f64) -> f64 {
        let unit = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        low + (high - low) * unit
    }
}

/// Golden-section search for a minimum of a unimodal `f` on `[a, b]`,
/// until the bracket is below `tolerance` (at most 100 steps). Returns the
/// better inner point and its value.
pub fn golden_section_minimum(
    f: impl Fn(f64) -> f64,
    mut a: f64,
    mut b: f64,
    tolerance: f64,
) -> (f64, f64) {
    let ratio = 0.5 * (5f64.sqrt() - 1.0);
    let mut c = b - ratio * (b - a);
    let mut d = a + ratio * (b - a);
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..100 {
        if (b - a).abs() <= tolerance {
            break;
        }
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - ratio * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + ratio * (b - a);
            fd = f(d);
        }
    }
    if fc < fd {
        (c, fc)
    } else {
        (d, fd)
    }
}

/// The knot interval `k` of increasing `knots` (at least two) holding `x`:
/// `knots[k] <= x <= knots[k + 1]`, the first or last interval for a point
/// outside, the lower interval for a point on an inner knot.
pub fn knot_interval(knots: &[f64], x: f64) -> usize {
    let n = knots.len();
    match knots.binary_search_by(|v| v.total_cmp(&x)) {
        Ok(k) => k.min(n - 2),
        Err(k) => k.clamp(1, n - 1) - 1,
    }
}
