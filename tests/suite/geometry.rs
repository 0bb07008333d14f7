//! Contact geometry from profiles: analytic cone on knife edge and the
//! Manchester benchmark pair S1002 / UIC60.

use bifur::rail::geometry::{geometry_table, GeometryParams, RailPlacement, TrackSetup};
use bifur::rail::profile::{Profile, ProfileKind, ProfileOptions};
use std::path::Path;

#[test]
fn cone_on_knife_edge() {
    // Truth: a cone of conicity λ touching knife-edge rails (contact fixed at
    // the rail edges Y = ±g). With roll included exactly, the two contact
    // conditions give r_r − r_l = λ(2y + (r_r + r_l) sin φ)/cos φ, which is
    // 2λy to first order; and the contact angle is the cone angle turned by
    // the roll: δ_r = atan λ + φ, δ_l = atan λ − φ. The knife is a 0.01 mm
    // arc, which moves the contact by ~r·δ: 1e-9 in Δr, 1e-6 in the angle.
    let lambda = 0.05;
    let wheel = Profile::cone(lambda, -0.03, 0.03);
    let rail = Profile::knife_edge(1e-5);
    let setup = TrackSetup {
        rails: RailPlacement::Position(0.75),
        inclination: 0.0,
        ..Default::default()
    };
    let params = GeometryParams {
        range: 0.005,
        step: 0.5e-3,
        ..Default::default()
    };
    let table = geometry_table(&wheel, &rail, &setup, &params).unwrap();
    for row in &table.rows {
        let (rr, rl) = (row.right.rolling_radius, row.left.rolling_radius);
        let exact = lambda * (2.0 * row.y + (rr + rl) * row.roll.sin()) / row.roll.cos();
        assert!(
            (rr - rl - exact).abs() < 2e-9,
            "y = {}: {} vs {exact}",
            row.y,
            rr - rl
        );
        assert!(
            (rr - rl - 2.0 * lambda * row.y).abs() <= 0.05 * (2.0 * lambda * row.y).abs() + 1e-12
        );
        assert!(
            (row.right.contact_angle - lambda.atan() - row.roll).abs() < 1e-6,
            "{:?}",
            row.right
        );
        assert!(
            (row.left.contact_angle - lambda.atan() + row.roll).abs() < 1e-6,
            "{:?}",
            row.left
        );
    }
    assert!(table.jumps.is_empty() && table.two_point.is_empty());
}

fn reference(name: &str) -> String {
    let local = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/profiles")
        .join(name);
    std::fs::read_to_string(local).unwrap()
}

/// The Manchester benchmark's S1002 wheel and UIC60 rail (already canted
/// 1:40, so no further inclination) on the default track set-up.
fn manchester_pair() -> (Profile, Profile, TrackSetup) {
    let read = |name: &str, kind: ProfileKind| {
        Profile::from_text(&reference(name), kind, &ProfileOptions::default()).unwrap()
    };
    let setup = TrackSetup {
        inclination: 0.0,
        ..Default::default()
    };
    (
        read("MBench_S1002_v3.prw", ProfileKind::Wheel),
        read("MBench_UIC60_v3.prr", ProfileKind::Rail),
        setup,
    )
}

#[test]
fn s1002_on_uic60_manchester_benchmark() {
    // Truth (Manchester contact benchmark set-up, the rail already canted):
    // the roll angle stays small and smooth up to flange contact, the contact
    // point jumps to the flange between 6 and 7 mm of lateral displacement,
    // and the table is symmetric (right at +y equals left at −y).
    let (wheel, rail, setup) = manchester_pair();
    let params = GeometryParams {
        range: 0.010,
        step: 0.1e-3,
        ..Default::default()
    };
    let table = geometry_table(&wheel, &rail, &setup, &params).unwrap();
    // Flange contact: the first row (y > 0) whose right contact angle exceeds
    // 0.6 rad (the flange flank) must lie between 6 and 7 mm and be reached
    // by a jump of the contact point.
    let first = table
        .rows
        .iter()
        .find(|r| r.y > 0.0 && r.right.contact_angle > 0.6)
        .expect("flange contact within 10 mm");
    assert!(
        first.y > 0.006 && first.y <= 0.007,
        "flange contact from {:.2} mm",
        first.y * 1e3
    );
    assert!(
        table
            .jumps
            .iter()
            .any(|j| j.2 == "right" && (j.1 - first.y).abs() < 1e-12),
        "no jump into flange contact at {:.2} mm: {:?}",
        first.y * 1e3,
        table.jumps
    );
    let n = table.rows.len();
    for k in 0..n {
        let (a, b) = (&table.rows[k], &table.rows[n - 1 - k]);
        assert!((a.y + b.y).abs() < 1e-12);
        assert!(
            (a.right.rolling_radius - b.left.rolling_radius).abs() < 1e-7,
            "y = {}",
            a.y
        );
        assert!(
            (a.right.contact_angle - b.left.contact_angle).abs() < 1e-5,
            "y = {}",
            a.y
        );
        assert!((a.roll + b.roll).abs() < 1e-7);
    }
    // Small, smooth roll before flange contact.
    for w in table.rows.windows(2) {
        if w[1].y.abs() < 0.006 && w[0].y.abs() < 0.006 {
            assert!(w[0].roll.abs() < 2e-3);
            assert!(
                (w[1].roll - w[0].roll).abs() < 1e-4,
                "roll jumps at y = {}",
                w[1].y
            );
        }
    }
}

#[test]
fn table_interpolation_linear_and_spline() {
    // Truth: for the cone on knife edge, r_r is very nearly linear in y, so
    // both interpolants reproduce the rows at the knots exactly and agree
    // between them to 1e-9 m; outside the table the lookup is refused.
    use bifur::rail::table::{ContactTable, Interpolation, Side};
    let wheel = Profile::cone(0.05, -0.03, 0.03);
    let rail = Profile::knife_edge(1e-5);
    let setup = TrackSetup {
        rails: RailPlacement::Position(0.75),
        inclination: 0.0,
        ..Default::default()
    };
    let params = GeometryParams {
        range: 0.005,
        step: 0.5e-3,
        ..Default::default()
    };
    let table = geometry_table(&wheel, &rail, &setup, &params).unwrap();
    let linear = ContactTable::new(&table, Interpolation::Linear).unwrap();
    let spline = ContactTable::new(&table, Interpolation::CubicSpline).unwrap();
    for row in &table.rows {
        for t in [&linear, &spline] {
            let g = t.side(Side::Right, row.y).unwrap();
            assert!((g.rolling_radius - row.right.rolling_radius).abs() < 1e-15);
            assert!(
                (t.side(Side::Left, row.y).unwrap().contact_angle - row.left.contact_angle).abs()
                    < 1e-15
            );
        }
    }
    for k in 0..40 {
        let y = -0.0049 + k as f64 * 0.00025;
        let (a, b) = (
            linear.side(Side::Right, y).unwrap(),
            spline.side(Side::Right, y).unwrap(),
        );
        assert!(
            (a.rolling_radius - b.rolling_radius).abs() < 1e-9,
            "y = {y}"
        );
    }
    let error = linear.side(Side::Left, 0.0051).unwrap_err();
    assert!(
        error.to_string().contains("outside the geometry table"),
        "{error}"
    );
    assert_eq!(
        ContactTable::contact_coordinate(0.004, 0.001, 0.0005),
        0.0025
    );
}

#[test]
fn uic519_profiles_reproduce_the_en15302_delta_r_cases() {
    // Truth: EN 15302 Annex E cases E1–E4 (tests/data/en15302) are Δr
    // functions of UIC 519 wheel profiles on rail A; the data do not say which
    // pair or gauge. Computing Δr for wheels A, B, H, I on rail A (plain files,
    // z up; the rail file is already canted, so inclination 0; flange-back
    // 1360 mm, r0 = 460 mm; gauge 1435.16 mm as the source's conicity routine
    // uses) identifies the pairs A–E1, B–E2, H–E3, I–E4: each case is closest
    // to its wheel, with a mean |ΔΔr| over |y| ≤ 5 mm of 0.046–0.078 mm
    // (bound 0.15 mm). Not matched: near flange contact (|y| > 6 mm) our Δr
    // rises earlier, and the jump in H–E3 near 2.4 mm sits 0.1 mm off, as if
    // the reference's gauge were ~0.3 mm wider; tanγe then leaves the EN 15302
    // band at 7–11 of 61 amplitudes (measured), so that is not asserted.
    let read = |name: &str| reference(name);
    let rail = Profile::from_text(
        &read("uic519-rail-A.dat"),
        ProfileKind::Rail,
        &ProfileOptions {
            z_up: true,
            ..Default::default()
        },
    )
    .unwrap();
    let setup = TrackSetup {
        rails: RailPlacement::Gauge {
            gauge: 1.43516,
            depth: 0.014,
        },
        inclination: 0.0,
        ..Default::default()
    };
    let params = GeometryParams {
        range: 0.0068,
        step: 0.1e-3,
        ..Default::default()
    };
    let data = |case: &str| -> Vec<(f64, f64)> {
        std::fs::read_to_string(
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join(format!("tests/data/en15302/delta-r-{case}.dat")),
        )
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|s| s.parse().unwrap()).collect();
            (v[0] * 1e-3, v[1] * 1e-3)
        })
        .collect()
    };
    let wheels = ["A", "B", "H", "I"];
    let cases = ["E1", "E2", "E3", "E4"];
    let tables: Vec<_> = wheels
        .iter()
        .map(|w| {
            let wheel = Profile::from_text(
                &read(&format!("uic519-wheel-{w}.dat")),
                ProfileKind::Wheel,
                &ProfileOptions {
                    z_up: true,
                    ..Default::default()
                },
            )
            .unwrap();
            geometry_table(&wheel, &rail, &setup, &params).unwrap()
        })
        .collect();
    for (k, case) in cases.iter().enumerate() {
        let reference = data(case);
        let mean_error = |table: &bifur::rail::geometry::GeometryTable| -> f64 {
            let mut sum = 0.0;
            let mut count = 0;
            for (y, dr) in &reference {
                if y.abs() <= 0.005 + 1e-12 {
                    let row = table
                        .rows
                        .iter()
                        .min_by(|a, b| (a.y - y).abs().total_cmp(&(b.y - y).abs()))
                        .unwrap();
                    sum += (row.right.rolling_radius - row.left.rolling_radius - dr).abs();
                    count += 1;
                }
            }
            sum / count as f64
        };
        let errors: Vec<f64> = tables.iter().map(mean_error).collect();
        eprintln!(
            "{case}: mean |ΔΔr| against wheels A, B, H, I: {:?} mm",
            errors
                .iter()
                .map(|e| (e * 1e6).round() / 1e3)
                .collect::<Vec<_>>()
        );
        let best = (0..4)
            .min_by(|a, b| errors[*a].total_cmp(&errors[*b]))
            .unwrap();
        assert_eq!(best, k, "{case} is closest to wheel {}", wheels[best]);
        assert!(errors[k] < 0.15e-3, "{case}: {:.3} mm", errors[k] * 1e3);
    }
}

#[test]
fn bad_profiles_are_refused_with_a_reason() {
    let options = ProfileOptions::default();
    let line = |n: usize, f: &dyn Fn(usize) -> (f64, f64)| -> String {
        (0..n)
            .map(|k| {
                let (y, z) = f(k);
                format!("{y} {z}\n")
            })
            .collect()
    };
    let cases: Vec<(String, &str)> = vec![
        (line(5, &|k| (k as f64, 0.0)), "too few points"),
        (
            line(20, &|k| (k as f64, 0.0)).replace("7 0", "7 nan"),
            "not finite",
        ),
        (
            line(20, &|k| (if k == 10 { 3.0 } else { k as f64 }, 0.0)),
            "folds back",
        ),
        (line(30, &|k| (k as f64 * 1e-3, 0.0)), "look like metres"),
        (
            line(20, &|k| (k as f64, 0.0)).replace("4 0", "4 x"),
            "line 5",
        ),
    ];
    for (text, fragment) in cases {
        let error = Profile::from_text(&text, ProfileKind::Rail, &options).unwrap_err();
        assert!(
            error.to_string().contains(fragment),
            "'{fragment}' not in: {error}"
        );
    }
    // A SIMPACK wheel file given as a rail is refused.
    let error = Profile::from_text(
        &reference("MBench_S1002_v3.prw"),
        ProfileKind::Rail,
        &options,
    )
    .unwrap_err();
    assert!(error.to_string().contains("wheel profile"), "{error}");
}

#[test]
fn geometry_command_writes_a_table() {
    let dir = tempfile::tempdir().unwrap();
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/profiles");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_bifur"))
        .args(["geometry", "--wheel"])
        .arg(data.join("MBench_S1002_v3.prw"))
        .arg("--rail")
        .arg(data.join("MBench_UIC60_v3.prr"))
        .args(["--inclination", "0", "--range", "8", "--step", "0.5", "-o"])
        .arg(dir.path().join("g.json"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let table: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("g.json")).unwrap()).unwrap();
    assert_eq!(table["format"], "bifur.geometry/1");
    assert_eq!(table["rows"].as_array().unwrap().len(), 33);
    let columns: Vec<&str> = table["columns"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c.as_str().unwrap())
        .collect();
    for needed in [
        "y",
        "roll",
        "z",
        "r_r",
        "r_l",
        "delta_r",
        "delta_l",
        "a_r",
        "a_l",
        "curv_wheel_r",
        "curv_wheel_l",
        "curv_rail_r",
        "curv_rail_l",
    ] {
        assert!(columns.contains(&needed), "{needed}");
    }
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_bifur"))
        .args(["geometry", "--wheel"])
        .arg(data.join("MBench_S1002_v3.prw"))
        .args(["--rail", "no-such-file.prr"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no-such-file.prr: cannot read the file"));
}

#[test]
fn second_contact_in_the_two_point_zone() {
    // Truth: S1002/UIC60 has a two-point zone around 4.3–5.3 mm where the
    // flange root comes within 0.1 mm of the rail while the tread still
    // carries; the second contact must exist there with a gap below the
    // threshold, on the flange side of the main one (larger radius), and
    // mirror exactly on the left at −y.
    let (wheel, rail, setup) = manchester_pair();
    let params = GeometryParams {
        range: 0.0055,
        step: 0.1e-3,
        ..Default::default()
    };
    let table = geometry_table(&wheel, &rail, &setup, &params).unwrap();
    let at = |y: f64| table.rows.iter().find(|r| (r.y - y).abs() < 1e-9).unwrap();
    let row = at(0.0045);
    let second = row.right_second.expect("a second contact at 4.5 mm");
    assert!(second.gap >= 0.0 && second.gap < 0.1e-3, "{second:?}");
    assert!(
        second.rolling_radius > row.right.rolling_radius
            && second.contact_angle > row.right.contact_angle
    );
    let mirror = at(-0.0045).left_second.expect("mirrored second contact");
    assert!(
        (mirror.gap - second.gap).abs() < 1e-9
            && (mirror.rolling_radius - second.rolling_radius).abs() < 1e-9
    );
    assert!(at(0.002).right_second.is_none());
}

#[test]
fn monotone_interpolation_has_a_continuous_slope_and_no_overshoot() {
    // The S1002/UIC60 (1:40) table jumps near |y| = 0.2 mm: Δr rises by
    // about 0.46 mm between two rows. Truths checked on the right rolling
    // radius over ±1 mm (0.1 mm rows): (a) the monotone interpolant passes
    // through every row (1e-15 m); (b) inside each interval it stays between
    // the two rows' values, where the natural spline overshoots next to the
    // jump (asserted: by more than 1 µm); (c) its slope is continuous at the
    // rows: second-order one-sided differences over 1e-8 m agree to 1e-4 of
    // the largest slope (rounding: 1e-16 · 0.46 m / 1e-8 m ≈ 5e-9; a cubic
    // Hermite interpolant is C¹ by construction, the linear one is not — it
    // fails this by its kinks, also asserted).
    use bifur::rail::table::{ContactTable, Interpolation, Side};
    let (wheel, rail, setup) = manchester_pair();
    let params = GeometryParams {
        range: 0.001,
        step: 0.1e-3,
        ..Default::default()
    };
    let table = geometry_table(&wheel, &rail, &setup, &params).unwrap();
    let monotone = ContactTable::new(&table, Interpolation::Monotone).unwrap();
    let spline = ContactTable::new(&table, Interpolation::CubicSpline).unwrap();
    let linear = ContactTable::new(&table, Interpolation::Linear).unwrap();
    let radius = |t: &ContactTable, y: f64| t.side(Side::Right, y).unwrap().rolling_radius;
    let mut spline_overshoot = 0.0f64;
    for w in table.rows.windows(2) {
        let (r0, r1) = (w[0].right.rolling_radius, w[1].right.rolling_radius);
        assert!((radius(&monotone, w[0].y) - r0).abs() < 1e-15);
        let (low, high) = (r0.min(r1), r0.max(r1));
        for k in 1..20 {
            let y = w[0].y + (w[1].y - w[0].y) * k as f64 / 20.0;
            let m = radius(&monotone, y);
            assert!(m >= low - 1e-15 && m <= high + 1e-15, "overshoot at {y}");
            let s = radius(&spline, y);
            spline_overshoot = spline_overshoot.max(low - s).max(s - high);
        }
    }
    assert!(
        spline_overshoot > 1e-6,
        "spline overshoot {spline_overshoot}"
    );
    let h = 1e-8;
    let kink = |t: &ContactTable| {
        let mut worst = 0.0f64;
        let mut largest = 0.0f64;
        for row in &table.rows[1..table.rows.len() - 1] {
            let f = |d: f64| radius(t, row.y + d);
            let left = (3.0 * f(0.0) - 4.0 * f(-h) + f(-2.0 * h)) / (2.0 * h);
            let right = (-3.0 * f(0.0) + 4.0 * f(h) - f(2.0 * h)) / (2.0 * h);
            worst = worst.max((left - right).abs());
            largest = largest.max(left.abs()).max(right.abs());
        }
        worst / largest
    };
    assert!(kink(&monotone) < 1e-4, "monotone kink {}", kink(&monotone));
    assert!(kink(&linear) > 1e-2, "linear kink {}", kink(&linear));
}

#[test]
fn smoothing_the_curvatures_leaves_the_other_columns_and_lines_alone() {
    // Thesis §5.3, fig. 5.10: a cubic spline smooths the jumps of the
    // profile curvatures at the contact. Truths: (a) only the four
    // curvature columns change (every other column bit for bit); (b) a
    // smoothing spline reproduces a straight line exactly (its penalty
    // ∫f''² is zero there), so curvature columns set to a + b·y come back
    // to 1e-9 of their size (the banded solve's rounding); (c) on S1002 /
    // UIC60 (0.02 mm rows over ±2 mm, the contact jump at ±0.2 mm) the
    // largest change of the right rail's curvature between two rows falls
    // by more than ten times with a 0.5 mm width (measured 73×: 9.50 →
    // 0.130 1/m).
    use bifur::rail::table::smooth_curvatures;
    let (wheel, rail, setup) = manchester_pair();
    let params = GeometryParams {
        range: 0.002,
        step: 0.02e-3,
        ..Default::default()
    };
    let table = geometry_table(&wheel, &rail, &setup, &params).unwrap();
    let mut smoothed = table.clone();
    smooth_curvatures(&mut smoothed, 0.5e-3);
    let largest_step = |t: &bifur::rail::geometry::GeometryTable| {
        t.rows
            .windows(2)
            .map(|w| (w[1].right.rail_curvature - w[0].right.rail_curvature).abs())
            .fold(0.0f64, f64::max)
    };
    for (a, b) in table.rows.iter().zip(&smoothed.rows) {
        assert_eq!((a.y, a.roll, a.z), (b.y, b.roll, b.z));
        for (s, t) in [(&a.right, &b.right), (&a.left, &b.left)] {
            assert_eq!(s.rolling_radius, t.rolling_radius);
            assert_eq!(s.contact_angle, t.contact_angle);
            assert_eq!(s.lateral_distance, t.lateral_distance);
        }
    }
    let (before, after) = (largest_step(&table), largest_step(&smoothed));
    assert!(
        after < before / 10.0,
        "largest step {before} 1/m, smoothed {after} 1/m"
    );

    let mut line = table.clone();
    for row in &mut line.rows {
        row.right.rail_curvature = 5.0 + 300.0 * row.y;
        row.left.wheel_curvature = -2.0 - 100.0 * row.y;
    }
    let mut smoothed_line = line.clone();
    smooth_curvatures(&mut smoothed_line, 0.5e-3);
    for (a, b) in line.rows.iter().zip(&smoothed_line.rows) {
        assert!((a.right.rail_curvature - b.right.rail_curvature).abs() < 1e-9 * 5.0);
        assert!((a.left.wheel_curvature - b.left.wheel_curvature).abs() < 1e-9 * 2.0);
    }
}
