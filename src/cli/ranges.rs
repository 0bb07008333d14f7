//! Parsing of `MIN:MAX` ranges as users type them (negative values allowed).

use anyhow::{bail, Context, Result};

/// `"-0.5:0.5"` → `(-0.5, 0.5)`; `MIN < MAX` required.
pub fn parse_range(text: &str, option: &str) -> Result<(f64, f64)> {
    // Split at the ':' that separates the numbers (a leading '-' is a sign).
    let Some((low, high)) = text.split_once(':') else {
        bail!("{option} {text}: expected MIN:MAX, e.g. {option} -0.5:0.5");
    };
    let low: f64 = low
        .trim()
        .parse()
        .with_context(|| format!("{option} {text}: '{low}' is not a number"))?;
    let high: f64 = high
        .trim()
        .parse()
        .with_context(|| format!("{option} {text}: '{high}' is not a number"))?;
    if low >= high || !low.is_finite() || !high.is_finite() {
        bail!("{option} {text}: need MIN < MAX (both finite)");
    }
    Ok((low, high))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_parse_as_typed() {
        assert_eq!(parse_range("-0.5:0.5", "--range").unwrap(), (-0.5, 0.5));
        assert_eq!(parse_range("-2:-1", "--range").unwrap(), (-2.0, -1.0));
        assert_eq!(parse_range("1e-3:2E1", "--range").unwrap(), (1e-3, 20.0));
        assert!(parse_range("1:0", "--range")
            .unwrap_err()
            .to_string()
            .contains("MIN < MAX"));
        assert!(parse_range("0.5", "--range")
            .unwrap_err()
            .to_string()
            .contains("MIN:MAX"));
        assert!(parse_range("a:1", "--range")
            .unwrap_err()
            .to_string()
            .contains("'a' is not a number"));
    }
}
