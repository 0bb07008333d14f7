//! Forward-mode automatic differentiation: a number carried together with
//! its derivatives along a fixed number of directions.
//!
//! Code written once over [`Scalar`] runs on `f64` (the value) and on
//! [`Dual`] (the value and the exact derivatives, no difference step, no
//! rounding noise). The vehicles' wheel/rail contact is written this way,
//! so the variational equations of a shooting get a Jacobian whose error
//! does not grow as the step shrinks.

use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub, SubAssign};

/// The arithmetic that contact and creep code needs, on `f64` and on
/// [`Dual`]. Comparisons and branches use [`Scalar::value`].
pub trait Scalar:
    Copy
    + std::fmt::Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
    + AddAssign
    + SubAssign
{
    /// A constant (zero derivatives).
    fn constant(value: f64) -> Self;
    /// The value without its derivatives.
    fn value(self) -> f64;
    /// Square root.
    fn sqrt(self) -> Self;
    /// Cube root.
    fn cbrt(self) -> Self;
    /// `self^exponent` for a constant exponent (self > 0).
    fn powf(self, exponent: f64) -> Self;
    /// Sine and cosine together.
    fn sin_cos(self) -> (Self, Self);
    /// Exponential.
    fn exp(self) -> Self;
    /// `ln(1 + self)`.
    fn ln_1p(self) -> Self;
    /// `√(self² + other²)`; its derivative at (0, 0) is taken as 0.
    fn hypot(self, other: Self) -> Self;
    /// Absolute value (derivative of sign(x) at x ≠ 0).
    fn abs(self) -> Self;
    /// Clamped by value; the derivative is zero where the bound acts.
    fn clamp(self, low: f64, high: f64) -> Self;

    /// Sine.
    fn sin(self) -> Self {
        self.sin_cos().0
    }
    /// Cosine.
    fn cos(self) -> Self {
        self.sin_cos().1
    }
}

impl Scalar for f64 {
    fn constant(value: f64) -> Self {
        value
    }
    fn value(self) -> f64 {
        self
    }
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    fn cbrt(self) -> Self {
        f64::cbrt(self)
    }
    fn powf(self, exponent: f64) -> Self {
        f64::powf(self, exponent)
    }
    fn sin_cos(self) -> (Self, Self) {
        f64::sin_cos(self)
    }
    fn exp(self) -> Self {
        f64::exp(self)
    }
    fn ln_1p(self) -> Self {
        f64::ln_1p(self)
    }
    fn hypot(self, other: Self) -> Self {
        f64::hypot(self, other)
    }
    fn abs(self) -> Self {
        f64::abs(self)
    }
    fn clamp(self, low: f64, high: f64) -> Self {
        f64::clamp(self, low, high)
    }
}

/// Number of directions a [`Dual`] carries: the states one wheelset's
/// contact depends on (its own nine and its track body's four) fit.
pub const DIRECTIONS: usize = 16;

/// A value and its derivatives along [`DIRECTIONS`] directions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dual {
    /// The value.
    pub value: f64,
    /// Derivatives along each seeded direction.
    pub derivatives: [f64; DIRECTIONS],
}

impl Dual {
    /// The independent variable of direction `direction`, at `value`.
    pub fn variable(value: f64, direction: usize) -> Self {
        let mut derivatives = [0.0; DIRECTIONS];
        derivatives[direction] = 1.0;
        Self { value, derivatives }
    }

    /// `f(self)` given `f(value)` and `f'(value)` (the chain rule).
    fn chain(self, value: f64, slope: f64) -> Self {
        let mut derivatives = self.derivatives;
        derivatives.iter_mut().for_each(|d| *d *= slope);
        Self { value, derivatives }
    }
}

impl Scalar for Dual {
    fn constant(value: f64) -> Self {
        Self {
            value,
            derivatives: [0.0; DIRECTIONS],
        }
    }
    fn value(self) -> f64 {
        self.value
    }
    fn sqrt(self) -> Self {
        let root = self.value.sqrt();
        self.chain(root, 0.5 / root)
    }
    fn cbrt(self) -> Self {
        let root = self.value.cbrt();
        self.chain(root, 1.0 / (3.0 * root * root))
    }
    fn powf(self, exponent: f64) -> Self {
        let power = self.value.powf(exponent);
        self.chain(power, exponent * power / self.value)
    }
    fn sin_cos(self) -> (Self, Self) {
        let (sin, cos) = self.value.sin_cos();
        (self.chain(sin, cos), self.chain(cos, -sin))
    }
    fn exp(self) -> Self {
        let power = self.value.exp();
        self.chain(power, power)
    }
    fn ln_1p(self) -> Self {
        self.chain(self.value.ln_1p(), 1.0 / (1.0 + self.value))
    }
    fn hypot(self, other: Self) -> Self {
        let length = self.value.hypot(other.value);
        if length == 0.0 {
            return Self::constant(0.0);
        }
        let (a, b) = (self.value / length, other.value / length);
        let mut derivatives = [0.0; DIRECTIONS];
        for (d, (x, y)) in derivatives
            .iter_mut()
            .zip(self.derivatives.iter().zip(&other.derivatives))
        {
            *d = a * x + b * y;
        }
        Self {
            value: length,
            derivatives,
        }
    }
    fn abs(self) -> Self {
        if self.value < 0.0 {
            -self
        } else {
            self
        }
    }
    fn clamp(self, low: f64, high: f64) -> Self {
        if self.value < low {
            Self::constant(low)
        } else if self.value > high {
            Self::constant(high)
        } else {
            self
        }
    }
}

impl Add for Dual {
    type Output = Dual;
    fn add(mut self, other: Dual) -> Dual {
        self.value += other.value;
        for (d, o) in self.derivatives.iter_mut().zip(&other.derivatives) {
            *d += o;
        }
        self
    }
}

impl Sub for Dual {
    type Output = Dual;
    fn sub(mut self, other: Dual) -> Dual {
        self.value -= other.value;
        for (d, o) in self.derivatives.iter_mut().zip(&other.derivatives) {
            *d -= o;
        }
        self
    }
}

impl Mul for Dual {
    type Output = Dual;
    fn mul(self, other: Dual) -> Dual {
        let mut derivatives = [0.0; DIRECTIONS];
        for (d, (x, y)) in derivatives
            .iter_mut()
            .zip(self.derivatives.iter().zip(&other.derivatives))
        {
            *d = x * other.value + self.value * y;
        }
        Dual {
            value: self.value * other.value,
            derivatives,
        }
    }
}

impl Div for Dual {
    type Output = Dual;
    fn div(self, other: Dual) -> Dual {
        let quotient = self.value / other.value;
        let mut derivatives = [0.0; DIRECTIONS];
        for (d, (x, y)) in derivatives
            .iter_mut()
            .zip(self.derivatives.iter().zip(&other.derivatives))
        {
            *d = (x - quotient * y) / other.value;
        }
        Dual {
            value: quotient,
            derivatives,
        }
    }
}

impl Neg for Dual {
    type Output = Dual;
    fn neg(self) -> Dual {
        self.chain(-self.value, -1.0)
    }
}

impl Add<f64> for Dual {
    type Output = Dual;
    fn add(mut self, other: f64) -> Dual {
        self.value += other;
        self
    }
}

impl Sub<f64> for Dual {
    type Output = Dual;
    fn sub(mut self, other: f64) -> Dual {
        self.value -= other;
        self
    }
}

impl Mul<f64> for Dual {
    type Output = Dual;
    fn mul(self, other: f64) -> Dual {
        self.chain(self.value * other, other)
    }
}

impl Div<f64> for Dual {
    type Output = Dual;
    fn div(self, other: f64) -> Dual {
        self.chain(self.value / other, 1.0 / other)
    }
}

impl AddAssign for Dual {
    fn add_assign(&mut self, other: Dual) {
        *self = *self + other;
    }
}

impl SubAssign for Dual {
    fn sub_assign(&mut self, other: Dual) {
        *self = *self - other;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A function written once over [`Scalar`].
    fn sample<S: Scalar>(x: S, y: S) -> S {
        let (sin, cos) = (x * y).sin_cos();
        (x * x + y).sqrt() * sin / (y.cbrt() + 2.0) + cos * x.hypot(y) - (y * 3.0).powf(1.5)
            + (x * 0.3).exp().ln_1p()
    }

    #[test]
    fn derivatives_match_central_differences() {
        // Truth: central differences of the f64 version with h = 1e-6,
        // whose error (h² f'''/6 plus rounding) is below 1e-9 here.
        let (x0, y0) = (0.7, 1.3);
        let value = sample(Dual::variable(x0, 0), Dual::variable(y0, 1));
        assert_eq!(value.value, sample(x0, y0));
        let h = 1e-6;
        let dx = (sample(x0 + h, y0) - sample(x0 - h, y0)) / (2.0 * h);
        let dy = (sample(x0, y0 + h) - sample(x0, y0 - h)) / (2.0 * h);
        assert!((value.derivatives[0] - dx).abs() < 1e-9, "{value:?} {dx}");
        assert!((value.derivatives[1] - dy).abs() < 1e-9, "{value:?} {dy}");
        assert!(value.derivatives[2..].iter().all(|d| *d == 0.0));
    }
}
