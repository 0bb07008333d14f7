//! Ride on irregular track (thesis ch. 9): random tracks from the ORE B176
//! spectra, accelerometers on the bodies, and the spectra of what they
//! measure.

use crate::common;

use bifur::analysis::spectrum::welch;
use bifur::rail::track_spectrum::{sample_track, Direction, TrackSettings, TrackSpectrum};
use common::{bundled_spec, read, succeed};

fn settings(length: f64, seed: u64) -> TrackSettings {
    TrackSettings {
        length,
        spacing: 0.25,
        shortest_wavelength: 3.0,
        longest_wavelength: 70.0,
        taper: 20.0,
        seed,
    }
}

#[test]
fn a_generated_track_has_the_spectrum_it_was_made_from() {
    // 40 km of each rail, Welch with 512 m segments (about 155 of them at
    // half overlap). In each octave band inside 3-70 m the estimate's
    // variance is compared with the spectrum's integral over the same
    // frequencies. The estimate's relative standard error in a band of m
    // frequencies is about 1/sqrt(segments * m / 2) (neighbouring Hann bins
    // are correlated): 2.1 % in the widest-spaced octave (7 bins), less in
    // the others; the tolerance is five of those standard errors. A band
    // edge's leakage through the window is kept out by leaving two bins at
    // each edge of the generated band.
    let track = sample_track(TrackSpectrum::ErriHigh, &settings(40_000.0, 11)).unwrap();
    for (series, direction) in [
        (&track.lateral[0], Direction::Lateral),
        (&track.lateral[1], Direction::Lateral),
        (&track.vertical[0], Direction::Vertical),
        (&track.vertical[1], Direction::Vertical),
    ] {
        let estimate = welch(series, 0.25, 2048).unwrap();
        let step = estimate.frequency[1];
        let mut low = 1.0 / 70.0 + 2.0 * step;
        while 2.0 * low < 1.0 / 3.0 - 2.0 * step {
            let high = 2.0 * low;
            let bins: Vec<usize> = (0..estimate.frequency.len())
                .filter(|&k| estimate.frequency[k] >= low && estimate.frequency[k] <= high)
                .collect();
            let measured: f64 = bins.iter().map(|&k| estimate.density[k] * step).sum();
            let target: f64 = bins
                .iter()
                .map(|&k| {
                    TrackSpectrum::ErriHigh.density_per_metre(direction, estimate.frequency[k])
                        * step
                })
                .sum();
            let standard_error = 1.0 / (estimate.segments as f64 * bins.len() as f64 / 2.0).sqrt();
            let ratio = measured / target;
            assert!(
                (ratio - 1.0).abs() < 5.0 * standard_error,
                "{direction:?} {low:.4}-{high:.4} 1/m: measured/target {ratio:.4}, standard error {standard_error:.4}"
            );
            low = high;
        }
    }
    // The standard deviation over the whole band, against the spectrum's.
    let expected =
        TrackSpectrum::ErriHigh.band_standard_deviation(Direction::Lateral, 1.0 / 70.0, 1.0 / 3.0);
    let sd = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    let measured = sd(&track.lateral[0]);
    assert!(
        (measured / expected - 1.0).abs() < 0.05,
        "{measured} against {expected}"
    );
}

#[test]
fn a_seed_gives_one_track_bit_for_bit() {
    let a = sample_track(TrackSpectrum::ErriLow, &settings(500.0, 5)).unwrap();
    let b = sample_track(TrackSpectrum::ErriLow, &settings(500.0, 5)).unwrap();
    let c = sample_track(TrackSpectrum::ErriLow, &settings(500.0, 6)).unwrap();
    assert_eq!(a, b);
    assert_ne!(a.lateral[0], c.lateral[0]);
    // The rails are independent samples, and every series ramps in from 0.
    assert_ne!(a.lateral[0], a.lateral[1]);
    for series in a.lateral.iter().chain(&a.vertical) {
        assert_eq!(series[0], 0.0);
        assert_eq!(*series.last().unwrap(), 0.0);
    }
}

#[test]
fn bad_track_settings_are_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    for (args, message) in [
        (
            vec!["--spectrum", "fra-4", "--length", "100"],
            "--spectrum fra-4: not a known spectrum",
        ),
        (
            vec!["--spectrum", "erri-low", "--length", "50"],
            "the longest wavelength (70 m) must not exceed the track's length (50 m)",
        ),
        (
            vec![
                "--spectrum",
                "erri-low",
                "--length",
                "500",
                "--spacing",
                "2",
            ],
            "the shortest wavelength (3 m) must be at least two sample spacings (4 m)",
        ),
        (
            vec![
                "--spectrum",
                "erri-low",
                "--length",
                "500",
                "--wavelengths",
                "3-70",
            ],
            "--wavelengths 3-70: expected SHORTEST:LONGEST",
        ),
    ] {
        let mut all = vec!["irregularity"];
        all.extend(args);
        all.extend(["-o", "track.csv"]);
        let output = common::bifur(dir.path(), &all);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(!output.status.success(), "{all:?} succeeded");
        assert!(stderr.contains(message), "{all:?}: {stderr}");
    }
    assert!(!dir.path().join("track.csv").exists());
}

/// The series' column `name` (its index in the rows after `t`).
fn column(series: &serde_json::Value, name: &str) -> Vec<f64> {
    let k = series["columns"]
        .as_array()
        .unwrap()
        .iter()
        .position(|c| c == name)
        .unwrap_or_else(|| panic!("no column {name}"));
    series["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|row| row[k].as_f64().unwrap())
        .collect()
}

#[test]
fn an_accelerometer_measures_the_second_derivative_of_its_point() {
    // The KERF half car on a generated ERRI-high track at 30 m/s, with an
    // accelerometer on the frame off its centre (x = 1 m, y = 0.5 m, z =
    // -0.3 m). The truth: the point's lateral velocity y' + x psi' - z phi'
    // and vertical velocity z' + y phi' from the integrated velocity states,
    // differenced in time (central, dt = 1e-4 s: a truncation error of
    // (omega dt)^2 / 6, below 1e-3 up to 120 Hz, and the dense output's
    // error at rtol 1e-10). Tolerance 1 % of the largest acceleration.
    let dir = tempfile::tempdir().unwrap();
    succeed(
        dir.path(),
        &[
            "irregularity",
            "--spectrum",
            "erri-high",
            "--length",
            "300",
            "--seed",
            "3",
            "-o",
            "track.csv",
        ],
    );
    let mut spec = bundled_spec("kerf-half-car");
    spec["model"]["irregularities"] = serde_json::json!({"file": "track.csv", "start": 10.0});
    spec["model"]["sensors"] = serde_json::json!([
        {"name": "frame_front", "body": "frame", "at": [1.0, 0.5, -0.3]},
        {"name": "car_centre", "body": "car", "at": [0.0, 0.0, 0.0]}
    ]);
    spec["model"]["displacements"] = serde_json::json!(["yaw_damper_r"]);
    std::fs::write(dir.path().join("irregular.json"), spec.to_string()).unwrap();
    succeed(
        dir.path(),
        &[
            "simulate",
            "irregular.json",
            "--set",
            "V=30",
            "--t-end",
            "1.5",
            "--dt",
            "1e-4",
            "--rtol",
            "1e-10",
            "--atol",
            "1e-12",
            "-o",
            "ride.json",
        ],
    );
    let series = read(dir.path(), "ride.json");
    assert_eq!(series["units"]["frame_front.a_y"], "m/s^2");
    let velocity_y: Vec<f64> = {
        let (y, psi, phi) = (
            column(&series, "frame.y_dot"),
            column(&series, "frame.psi_dot"),
            column(&series, "frame.phi_dot"),
        );
        (0..y.len())
            .map(|k| y[k] + 1.0 * psi[k] + 0.3 * phi[k])
            .collect()
    };
    let velocity_z: Vec<f64> = {
        let (z, phi) = (
            column(&series, "frame.z_dot"),
            column(&series, "frame.phi_dot"),
        );
        (0..z.len()).map(|k| z[k] + 0.5 * phi[k]).collect()
    };
    for (velocity, name) in [
        (velocity_y, "frame_front.a_y"),
        (velocity_z, "frame_front.a_z"),
    ] {
        let measured = column(&series, name);
        let largest = measured.iter().fold(0.0f64, |m, a| m.max(a.abs()));
        assert!(
            largest > 0.05,
            "{name}: the track hardly moves the frame ({largest})"
        );
        let worst = (1..velocity.len() - 1)
            .map(|k| ((velocity[k + 1] - velocity[k - 1]) / 2e-4 - measured[k]).abs())
            .fold(0.0f64, f64::max);
        assert!(worst < 1e-2 * largest, "{name}: {worst} against {largest}");
    }
    // The right yaw damper (frame at (0, 1.25, -0.1) to car at (0, 1.25,
    // 0.9)) deflects by eq. 2.7 applied to both ends: longitudinally
    // -1.25 psi_frame (the car body does not yaw), laterally
    // y_frame + 0.1 phi_frame - y_car + 0.9 phi_car (to rounding).
    let (psi, y, phi, car_y, car_phi) = (
        column(&series, "frame.psi"),
        column(&series, "frame.y"),
        column(&series, "frame.phi"),
        column(&series, "car.y"),
        column(&series, "car.phi"),
    );
    let (dx, dy) = (
        column(&series, "yaw_damper_r.dx"),
        column(&series, "yaw_damper_r.dy"),
    );
    assert_eq!(series["units"]["yaw_damper_r.dx"], "m");
    for k in 0..psi.len() {
        assert!((dx[k] + 1.25 * psi[k]).abs() < 1e-15, "row {k}");
        let lateral = y[k] + 0.1 * phi[k] - car_y[k] + 0.9 * car_phi[k];
        assert!((dy[k] - lateral).abs() < 1e-15, "row {k}");
    }
    assert!(dx.iter().any(|v| v.abs() > 1e-5), "the damper hardly moves");
    // The car body's centre: its lateral acceleration is the rate of car.y_dot.
    let car = column(&series, "car_centre.a_y");
    assert!(car.iter().any(|a| a.abs() > 1e-3));

    // The spectrum of the measurement, raw and low-passed at 7 Hz (thesis
    // §9.2.2): the files say what they hold, the density's frequencies
    // step by 1/(segment dt), and the filter takes power away, leaving the
    // strongest frequency at or below the cut-off.
    let spectrum = |extra: &[&str], output: &str| {
        let mut args = vec![
            "spectrum",
            "ride.json",
            "--columns",
            "frame_front.a_y",
            "--segment",
            "4096",
            "-o",
            output,
        ];
        args.extend(extra);
        succeed(dir.path(), &args);
        read(dir.path(), output)
    };
    let raw = spectrum(&[], "raw.json");
    let filtered = spectrum(
        &["--low-pass", "7", "--filtered", "filtered.csv"],
        "psd.json",
    );
    assert_eq!(filtered["format"], "bifur.spectrum/1");
    assert_eq!(filtered["units"]["frame_front.a_y"], "m/s^2");
    let record = &filtered["spectra"][0];
    let frequency = common::numbers(&record["frequency"]);
    let density = common::numbers(&record["density"]);
    assert_eq!(frequency.len(), density.len());
    assert!((frequency[1] - 1.0 / (4096.0 * 1e-4)).abs() < 1e-9);
    let strongest = (1..density.len())
        .max_by(|a, b| density[*a].total_cmp(&density[*b]))
        .unwrap();
    assert!(frequency[strongest] <= 7.0, "{}", frequency[strongest]);
    let rms = |file: &serde_json::Value| file["spectra"][0]["rms"].as_f64().unwrap();
    assert!(
        rms(&filtered) < rms(&raw),
        "{} {}",
        rms(&filtered),
        rms(&raw)
    );
    assert!(dir.path().join("filtered.csv").exists());
}

#[test]
fn sensors_and_displacements_name_what_is_wrong() {
    let dir = tempfile::tempdir().unwrap();
    for (field, value, message) in [
        (
            "sensors",
            serde_json::json!([{"name": "s", "body": "roof", "at": [0.0, 0.0, 0.0]}]),
            "model.sensors[0].body",
        ),
        (
            "sensors",
            serde_json::json!([{"name": "car", "body": "car", "at": [0.0, 0.0, 0.0]}]),
            "model.sensors[0].name",
        ),
        (
            "displacements",
            serde_json::json!(["yaw_damper"]),
            "no suspension element 'yaw_damper'",
        ),
        (
            "displacements",
            serde_json::json!(["yaw_damper_l", "yaw_damper_l"]),
            "'yaw_damper_l' is listed twice",
        ),
    ] {
        let mut spec = bundled_spec("kerf-half-car");
        spec["model"][field] = value;
        let path = dir.path().join("bad.json");
        std::fs::write(&path, spec.to_string()).unwrap();
        let error = match bifur::models::load_problem(&path) {
            Ok(_) => panic!("{field}: accepted"),
            Err(e) => e.to_string(),
        };
        assert!(error.contains(message), "{field}: {error}");
    }
}

#[test]
fn the_surrogate_test_tells_chaos_from_coloured_noise() {
    // Thesis §9.3.2 finds a largest exponent near 0.2 for measured lateral
    // irregularities and asks for a surrogate-data test before reading it
    // as chaos. Truths: the Lorenz attractor's x is chaotic, so its Wolf
    // estimate lies outside those of 39 phase-randomised surrogates (p =
    // 0.05, the smallest two-sided rank p with 39); a generated ERRI track
    // is coloured Gaussian noise by construction, so its estimate lies
    // among its surrogates' (p well above 0.05), however positive it is.
    let dir = tempfile::tempdir().unwrap();
    succeed(
        dir.path(),
        &[
            "simulate",
            "lorenz",
            "--t-start",
            "0",
            "--t-end",
            "120",
            "--dt",
            "0.01",
            "--columns",
            "x",
            "-o",
            "lorenz.csv",
        ],
    );
    let text = std::fs::read_to_string(dir.path().join("lorenz.csv")).unwrap();
    let mut lines = text.lines();
    let mut kept = vec![lines.next().unwrap().to_string()];
    kept.extend(
        lines
            .filter(|l| l.split(',').next().unwrap().parse::<f64>().unwrap() >= 20.0)
            .map(String::from),
    );
    std::fs::write(dir.path().join("attractor.csv"), kept.join("\n") + "\n").unwrap();
    let p_value = |args: &[&str]| -> (f64, f64) {
        let mut all = vec!["lyapunov", "--surrogates", "39", "-o", "out.json"];
        all.extend(args);
        succeed(dir.path(), &all);
        let file = read(dir.path(), "out.json");
        (
            file["surrogates"]["p_value"].as_f64().unwrap(),
            file["exponents"][0].as_f64().unwrap(),
        )
    };
    let (chaos, lambda) = p_value(&[
        "--series",
        "attractor.csv",
        "--column",
        "x",
        "--delay",
        "0.1",
    ]);
    assert!(lambda > 0.3, "Lorenz: {lambda}");
    assert!((chaos - 0.05).abs() < 1e-12, "Lorenz: p = {chaos}");
    succeed(
        dir.path(),
        &[
            "irregularity",
            "--spectrum",
            "erri-low",
            "--length",
            "3000",
            "--seed",
            "4",
            "-o",
            "track.csv",
        ],
    );
    let (noise, lambda) = p_value(&[
        "--series",
        "track.csv",
        "--column",
        "y_right",
        "--delay",
        "2",
    ]);
    assert!(
        lambda > 0.0,
        "the track's estimate is positive too: {lambda}"
    );
    assert!(noise > 0.2, "track: p = {noise}");
}

#[test]
fn the_bundled_ride_problems_carry_their_sensors() {
    // The ride variants load (their track file resolves next to them), are
    // not autonomous (the irregularities depend on time), and write the
    // sensors' and the yaw damper's outputs with units.
    for (name, outputs) in [
        (
            "kerf-half-car-ride",
            vec!["car_floor.a_y", "frame_corner.a_z", "yaw_damper_r.dx"],
        ),
        (
            "two-car-test-vehicle-ride",
            vec![
                "car1_over_kerf.a_y",
                "bogie2_frame.a_y",
                "kerf_yaw_damper_r.dx",
            ],
        ),
        (
            "two-car-test-vehicle-ride-trailing",
            vec!["car1_over_bogie2.a_z", "kerf_frame.a_y"],
        ),
    ] {
        let problem = bifur::models::load_problem(std::path::Path::new(&common::bundled(name)))
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let system = problem.system.as_ref();
        assert!(!system.is_autonomous(), "{name}");
        let names = system.output_names();
        for output in outputs {
            let k = names
                .iter()
                .position(|n| n == output)
                .unwrap_or_else(|| panic!("{name}: no output {output} in {names:?}"));
            let unit = system.output_unit(k).unwrap();
            assert_eq!(
                unit,
                if output.ends_with(".dx") {
                    "m"
                } else {
                    "m/s^2"
                }
            );
        }
    }
}

#[test]
fn in_a_steady_curve_an_accelerometer_reads_the_cant_deficiency() {
    // kerf-half-car-curve: R = 500 m, cant 150 mm (sin beta = 0.15 / 1.5),
    // 30 m/s, where its quasi-static position is stable (HB1 at 40.27
    // m/s). Once the transient from rest has died away the body's own
    // accelerations vanish and the car body's accelerometer reads the
    // frame's V^2/R cos beta - g sin beta = 1.8 * 0.994987 - 0.981 =
    // 0.809977 m/s^2 (to 1e-4: what is left of the transient after 30 s).
    let dir = tempfile::tempdir().unwrap();
    let mut spec = bundled_spec("kerf-half-car-curve");
    spec["model"]["sensors"] =
        serde_json::json!([{"name": "floor", "body": "car", "at": [0.0, 0.0, 0.5]}]);
    std::fs::write(dir.path().join("curve.json"), spec.to_string()).unwrap();
    succeed(
        dir.path(),
        &[
            "simulate",
            "curve.json",
            "--t-end",
            "30",
            "--dt",
            "0.5",
            "--columns",
            "floor.a_y",
            "-o",
            "curve-run.json",
        ],
    );
    let series = read(dir.path(), "curve-run.json");
    let a = column(&series, "floor.a_y");
    let beta = (0.15f64 / 1.5).asin();
    let expected = 900.0 / 500.0 * beta.cos() - 9.81 * beta.sin();
    let last = *a.last().unwrap();
    assert!((last - expected).abs() < 1e-4, "{last} against {expected}");
}

#[test]
fn a_curve_layout_and_irregularities_act_together() {
    // kerf-half-car-s-curve (R = 300 m right then left, no cant, 14 m/s;
    // the car at s = 30 + 14 t) on the ERRI-low track: the car floor's
    // lateral acceleration averages V^2/R = 0.6533 m/s^2 inside the right
    // curve (t = 3..8 s) and -0.6533 inside the left one (t = 10..15 s),
    // the irregularities adding a ride vibration about it (their mean over
    // 5 s stays within 0.1 m/s^2), which a perfect track has not.
    let dir = tempfile::tempdir().unwrap();
    let mut spec = bundled_spec("kerf-half-car-s-curve");
    spec["model"]["irregularities"] = serde_json::json!({
        "file": std::path::Path::new(&common::bundled("kerf-half-car-ride"))
            .parent().unwrap().join("tracks/erri-low-1200m.csv").to_str().unwrap(),
        "start": 0.0
    });
    spec["model"]["sensors"] =
        serde_json::json!([{"name": "floor", "body": "car", "at": [0.0, 0.0, 0.5]}]);
    std::fs::write(dir.path().join("s.json"), spec.to_string()).unwrap();
    succeed(
        dir.path(),
        &[
            "simulate",
            "s.json",
            "--t-end",
            "16",
            "--dt",
            "0.01",
            "--columns",
            "floor.a_y",
            "-o",
            "s-run.json",
        ],
    );
    let series = read(dir.path(), "s-run.json");
    let (t, a) = (column(&series, "t"), column(&series, "floor.a_y"));
    let mean = |from: f64, to: f64| {
        let values: Vec<f64> = (0..t.len())
            .filter(|&k| t[k] >= from && t[k] < to)
            .map(|k| a[k])
            .collect();
        values.iter().sum::<f64>() / values.len() as f64
    };
    let expected = 14.0 * 14.0 / 300.0;
    assert!(
        (mean(3.0, 8.0) - expected).abs() < 0.1,
        "{}",
        mean(3.0, 8.0)
    );
    assert!(
        (mean(10.0, 15.0) + expected).abs() < 0.1,
        "{}",
        mean(10.0, 15.0)
    );
    let spread = (0..t.len())
        .filter(|&k| t[k] >= 3.0 && t[k] < 8.0)
        .map(|k| (a[k] - expected).abs())
        .fold(0.0f64, f64::max);
    assert!(spread > 0.05, "no ride vibration: {spread}");
}

#[test]
fn bad_spectrum_input_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let mut text = String::from("t,a\n");
    for k in 0..100 {
        text.push_str(&format!("{},{}\n", k as f64 * 0.01, (k as f64).sin()));
    }
    std::fs::write(dir.path().join("s.csv"), text).unwrap();
    std::fs::write(dir.path().join("uneven.csv"), "t,a\n0,1\n0.1,2\n0.3,1\n").unwrap();
    for (args, message) in [
        (
            vec!["s.csv", "--columns", "b"],
            "--columns b: not a column of",
        ),
        (
            vec!["s.csv", "--low-pass=-7"],
            "--low-pass -7: must be a positive number",
        ),
        (
            vec!["s.csv", "--segment", "512"],
            "100 samples are fewer than one segment of 512",
        ),
        (
            vec!["uneven.csv", "--segment", "8"],
            "the t column is not equally spaced",
        ),
    ] {
        let mut all = vec!["spectrum"];
        all.extend(args);
        all.extend(["-o", "psd.json"]);
        let output = common::bifur(dir.path(), &all);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(!output.status.success(), "{all:?} succeeded");
        assert!(stderr.contains(message), "{all:?}: {stderr}");
    }
    assert!(!dir.path().join("psd.json").exists());
}

#[test]
fn comfort_gives_sperlings_index_of_a_sine_and_refuses_bad_input_by_name() {
    // A 1.5 m/s² (150 cm/s²) sine at 1 Hz laterally and 0.3 m/s² at 6 Hz
    // vertically, 100 s at 200 Hz: Sperling's definition Wz = (A B(f))^0.3
    // with B from rail::comfort (its formula is tested there), to 1e-3
    // (the Welch estimate spreads the sine over bins where B changes by
    // well under 1 %, and the exponent 0.3 shrinks that).
    use bifur::rail::comfort::{sperling_weighting, VibrationDirection};
    let dir = tempfile::tempdir().unwrap();
    let mut text = String::from("t,floor.a_y,floor.a_z\n");
    for k in 0..20_000 {
        let t = k as f64 * 0.005;
        let tau = 2.0 * std::f64::consts::PI;
        text.push_str(&format!(
            "{t},{},{}\n",
            1.5 * (tau * t).sin(),
            0.3 * (tau * 6.0 * t).sin()
        ));
    }
    std::fs::write(dir.path().join("floor.csv"), text).unwrap();
    let output = common::bifur(
        dir.path(),
        &[
            "comfort",
            "floor.csv",
            "--lateral",
            "floor.a_y",
            "--vertical",
            "floor.a_z",
            "--segment",
            "2000",
            "-o",
            "wz.json",
        ],
    );
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("wz.json")).unwrap())
            .unwrap();
    assert_eq!(file["format"], "bifur.comfort/1");
    for (record, amplitude, frequency, direction) in [
        (&file["columns"][0], 1.5, 1.0, VibrationDirection::Lateral),
        (&file["columns"][1], 0.3, 6.0, VibrationDirection::Vertical),
    ] {
        let expected = (100.0 * amplitude * sperling_weighting(frequency, direction)).powf(0.3);
        let wz = record["wz"].as_f64().unwrap();
        assert!(
            (wz / expected - 1.0).abs() < 1e-3,
            "{record}: expected {expected}"
        );
    }
    std::fs::write(
        dir.path().join("track.csv"),
        "x,a\n0,1\n0.5,2\n1,1\n1.5,0\n",
    )
    .unwrap();
    for (args, message) in [
        (vec!["floor.csv"], "name the accelerations"),
        (
            vec!["floor.csv", "--lateral", "b"],
            "--lateral/--vertical b: not a column of",
        ),
        (
            vec!["floor.csv", "--lateral", "floor.a_y", "--band", "0.5:300"],
            "nothing above 100 Hz",
        ),
        (
            vec!["floor.csv", "--vertical", "floor.a_z", "--band", "5:1"],
            "--band 5:1: need MIN < MAX",
        ),
        (
            vec!["floor.csv", "--vertical", "floor.a_z", "--band=-1:5"],
            "--band -1:5: frequencies start at 0 Hz",
        ),
        (vec!["track.csv", "--lateral", "a"], "no t or time column"),
    ] {
        let mut all = vec!["comfort"];
        all.extend(args);
        all.extend(["-o", "refused.json"]);
        let output = common::bifur(dir.path(), &all);
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(!output.status.success(), "{all:?} succeeded");
        assert!(stderr.contains(message), "{all:?}: {stderr}");
    }
    assert!(!dir.path().join("refused.json").exists());
}
