//! Central differences with one step rule: `h = ε^(1/3) max(|x|, size)`,
//! where `size` is the variable's typical size (1 for a parameter, a
//! state's [`crate::system::System::typical_size`]). Truncation (`O(h²)`)
//! and rounding (`O(ε/h)`) errors then balance at about `ε^(2/3) ≈ 4e-11`
//! relative, and a variable that is naturally small (a railway
//! displacement of a millimetre) is not perturbed by a large part of its
//! motion. The quotient divides by the distance actually represented in
//! floating point between `x + h` and `x − h`, not by `2h`.

/// The step for a variable at `x` whose typical size is `size`:
/// `ε^(1/3) max(|x|, size)`.
pub fn step(x: f64, size: f64) -> f64 {
    f64::EPSILON.cbrt() * x.abs().max(size)
}

/// The two points `x ± h` of the step rule and the distance between them
/// as represented in floating point.
pub fn points(x: f64, size: f64) -> (f64, f64, f64) {
    points_with_step(x, step(x, size))
}

/// `x ± h` for a given `h`, and the represented distance between them.
pub fn points_with_step(x: f64, h: f64) -> (f64, f64, f64) {
    let (plus, minus) = (x + h, x - h);
    (plus, minus, (plus - x) + (x - minus))
}

/// The derivative of a vector function of one variable at `x`, by the
/// central difference of the step rule, into `out`: `f(v, values)` writes
/// the function's values with the variable at `v`. `plus` and `minus` are
/// work arrays of the output's length.
pub fn central(
    x: f64,
    size: f64,
    plus: &mut [f64],
    minus: &mut [f64],
    out: &mut [f64],
    f: impl FnMut(f64, &mut [f64]),
) {
    central_with_step(x, step(x, size), plus, minus, out, f);
}

/// [`central`] with a given step `h` (Richardson's extrapolation halves
/// the rule's step).
pub fn central_with_step(
    x: f64,
    h: f64,
    plus: &mut [f64],
    minus: &mut [f64],
    out: &mut [f64],
    mut f: impl FnMut(f64, &mut [f64]),
) {
    let (at_plus, at_minus, width) = points_with_step(x, h);
    f(at_plus, plus);
    f(at_minus, minus);
    for (o, (a, b)) in out.iter_mut().zip(plus.iter().zip(minus.iter())) {
        *o = (a - b) / width;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn central_difference_of_a_smooth_function_is_accurate_to_the_rule() {
        // Truth: d/dx (sin x, x³) = (cos x, 3x²). The rule's truncation
        // error is h² f‴/6 with h = ε^(1/3) max(|x|, 1): about 4e-11 for
        // sin (varying on the scale 1) up to |x| = 2, and relative 4e-11
        // for x³ (varying on the scale |x|) at any x; 1e-9 leaves room for
        // rounding.
        for x in [-2.0, -1e-3, 0.0, 0.7, 2.0] {
            let (mut plus, mut minus, mut out) = ([0.0; 1], [0.0; 1], [0.0; 1]);
            central(x, 1.0, &mut plus, &mut minus, &mut out, |v, values| {
                values[0] = v.sin();
            });
            assert!((out[0] - x.cos()).abs() < 1e-9, "x = {x}");
        }
        for x in [-40.0, -1.5, 0.5, 3.0, 1e6] {
            let (mut plus, mut minus, mut out) = ([0.0; 1], [0.0; 1], [0.0; 1]);
            central(x, 1.0, &mut plus, &mut minus, &mut out, |v, values| {
                values[0] = v * v * v;
            });
            assert!((out[0] / (3.0 * x * x) - 1.0).abs() < 1e-9, "x = {x}");
        }
    }

    #[test]
    fn the_width_is_the_represented_distance() {
        // x + h is not exactly representable for most h: the quotient must
        // use the distance the evaluations were actually made at.
        let (plus, minus, width) = points(1.0 + 1e-9, 1.0);
        assert_eq!(width, (plus - (1.0 + 1e-9)) + ((1.0 + 1e-9) - minus));
        assert!(plus > minus && width > 0.0);
    }
}
