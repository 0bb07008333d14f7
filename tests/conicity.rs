//! Equivalent conicity against the EN 15302 Annex E reference cases.

use bifur::rail::conicity::{ConicityError, ConicityMethod, DeltaR};
use std::path::Path;

fn data(name: &str) -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data/en15302")
            .join(name),
    )
    .unwrap()
}

/// (amplitude mm, expected, lower bound, upper bound), the bounds being the
/// tighter of the file's two bands.
fn expected(case: &str) -> Vec<(f64, f64, f64, f64)> {
    data(&format!("expected-{case}.dat"))
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|s| s.parse().unwrap()).collect();
            (v[0], v[1], v[3].max(v[5]), v[2].min(v[4]))
        })
        .collect()
}

#[test]
fn en15302_reference_cases_within_their_tolerance_bands() {
    // Truth: EN 15302 Annex E expected tanγe with its tolerance bands
    // (tests/data/en15302, from a public benchmark program of the standard).
    // The integration method is the standard's; every amplitude whose motion
    // stays inside the ±6.8 mm of the Δr data must lie in the band. Beyond
    // that the tool refuses (no extrapolation), which is checked too.
    for case in ["E1", "E2", "E3", "E4"] {
        let delta_r = DeltaR::from_text_mm(&data(&format!("delta-r-{case}.dat"))).unwrap();
        let (low, high) = delta_r.range();
        let mut checked = 0;
        let mut worst: f64 = 0.0;
        for (amplitude_mm, expected_value, lower, upper) in expected(case) {
            let amplitude = amplitude_mm * 1e-3;
            let result = delta_r.equivalent_conicity(amplitude, ConicityMethod::Integration);
            if amplitude > high.min(-low) + 1e-12 {
                assert!(
                    matches!(result, Err(ConicityError::OutOfRange { .. })),
                    "{case} {amplitude_mm}"
                );
                continue;
            }
            let value = result.unwrap();
            assert!(
                value >= lower && value <= upper,
                "{case} at {amplitude_mm} mm: {value:.4} outside [{lower}, {upper}] (expected {expected_value})"
            );
            worst = worst.max((value - expected_value).abs());
            checked += 1;
        }
        eprintln!(
            "{case}: {checked} amplitudes, largest deviation from the expected value {worst:.4}"
        );
        assert!(checked >= 55, "{case}: only {checked} amplitudes checked");
    }
}

#[test]
fn harmonic_linearisation_agrees_in_the_linear_range() {
    // Truth: for small amplitudes on a nearly linear Δr both methods see the
    // same slope; E1 at 1 mm: within 0.01 of each other.
    let delta_r = DeltaR::from_text_mm(&data("delta-r-E1.dat")).unwrap();
    let a = delta_r
        .equivalent_conicity(1e-3, ConicityMethod::Integration)
        .unwrap();
    let b = delta_r
        .equivalent_conicity(1e-3, ConicityMethod::Harmonic)
        .unwrap();
    assert!((a - b).abs() < 0.01, "{a} vs {b}");
}

#[test]
fn bad_delta_r_files_are_refused_with_the_line() {
    let error = DeltaR::from_text_mm("# y dr\n0 0\n1 x\n").unwrap_err();
    assert!(error.to_string().contains("line 3"), "{error}");
    let error = DeltaR::from_text_mm("0 0\n2 1\n1 2\n").unwrap_err();
    assert!(error.to_string().contains("increase strictly"), "{error}");
    let error = DeltaR::from_text_mm("0 0\n").unwrap_err();
    assert!(error.to_string().contains("at least 3"), "{error}");
}
