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

/// Δr(y) in the file format (mm), sampled every 0.1 mm over ±10 mm.
fn delta_r_text(delta_r: impl Fn(f64) -> f64) -> String {
    (-100..=100)
        .map(|k| {
            let y = k as f64 * 0.1;
            format!("{y:.1} {:.12}\n", delta_r(y))
        })
        .collect()
}

/// Asymmetric Δr whose oscillation is centred off y = 0, with exact
/// answers: a linear Δr = 2λ(y + 3 mm) swings about y = −3 mm with
/// tanγe = λ at every amplitude; Δr = 2λ₁y (y > 0), 2λ₂y (y < 0) swings
/// with the two half-periods π/ω₁ + π/ω₂ (ω_i² ∝ λ_i), so
/// tanγe = (2 / (λ₁^-½ + λ₂^-½))², its centre moving to the flatter side.
/// Amplitudes whose swing leaves the ±10 mm data get no value, with the
/// data range as the reason. Tolerances: 1e-9 for the linear Δr (its swing
/// integrals are exact up to rounding and the centre's bisection); 2e-5 for
/// the kinked one, whose kink inside the swing limits the 48-point
/// Gauss–Legendre quadrature (5.5e-6 measured at 0.5 mm), well inside
/// EN 15302's four decimals.
#[test]
fn asymmetric_delta_r_gives_every_amplitude_it_can() {
    let shifted = DeltaR::from_text_mm(&delta_r_text(|y| 0.4 * (y + 3.0))).unwrap();
    let (l1, l2) = (0.3, 0.1);
    let kinked = DeltaR::from_text_mm(&delta_r_text(|y| {
        if y > 0.0 {
            2.0 * l1 * y
        } else {
            2.0 * l2 * y
        }
    }))
    .unwrap();
    let kinked_exact = (2.0 / (1.0 / f64::sqrt(l1) + 1.0 / f64::sqrt(l2))).powi(2);
    // The largest amplitude whose swing stays inside the data [mm].
    let shifted_limit = 7.0;
    let kinked_limit = 10.0 * (1.0 + (l2 / l1).sqrt()) / 2.0;
    for (delta_r, exact, limit, tolerance) in [
        (&shifted, 0.2, shifted_limit, 1e-9),
        (&kinked, kinked_exact, kinked_limit, 2e-5),
    ] {
        for amplitude_mm in [0.5, 1.0, 3.0, 5.0, 6.5, 7.5, 8.0, 9.0] {
            let result =
                delta_r.equivalent_conicity(amplitude_mm * 1e-3, ConicityMethod::Integration);
            if amplitude_mm < limit - 1e-6 {
                let value = result.unwrap_or_else(|e| panic!("{amplitude_mm} mm: {e}"));
                assert!(
                    (value - exact).abs() < tolerance * exact,
                    "{amplitude_mm} mm: {value} against {exact}"
                );
            } else {
                let error = result.unwrap_err();
                assert!(
                    matches!(error, ConicityError::CentreOutOfRange { .. }),
                    "{amplitude_mm} mm: {error}"
                );
                assert!(error.to_string().contains("data range"), "{error}");
            }
        }
    }
}

#[test]
fn the_conicity_table_keeps_going_past_an_amplitude_it_cannot_compute() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("shifted.dat");
    std::fs::write(&file, delta_r_text(|y| 0.4 * (y + 3.0))).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_bifur"))
        .args(["conicity", "--delta-r"])
        .arg(&file)
        .args([
            "--amplitude-min",
            "1",
            "--amplitude-max",
            "9",
            "--amplitude-step",
            "1",
            "-o",
        ])
        .arg(dir.path().join("table.csv"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert_eq!(stderr.matches("not computed").count(), 2, "{stderr}");
    let table = std::fs::read_to_string(dir.path().join("table.csv")).unwrap();
    let rows: Vec<&str> = table.lines().skip(1).collect();
    assert_eq!(rows.len(), 9, "{table}");
    for row in &rows[..7] {
        let value: f64 = row.split(',').nth(1).unwrap().parse().unwrap();
        assert!((value - 0.2).abs() < 1e-6, "{row}");
    }
    assert_eq!(rows[7], "8.0000,");
    assert_eq!(rows[8], "9.0000,");
}
