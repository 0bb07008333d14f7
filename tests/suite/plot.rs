//! `bifur plot`: the layers drawn from each format (exact structure) and the
//! figures themselves (valid SVG with the expected labels and styled paths;
//! PNG files with the PNG signature).

use crate::common;
use common::{bautin_branches, benchmark_profiles, bifur, bundled, patch_command, succeed};

use bifur::plot::{layers_of_file, Axes, Layer};
use std::path::Path;

/// Equilibria, orbits from HB1 and a downward sweep of the Bautin problem.
fn bautin_files(d: &Path) {
    let problem = bundled("bautin");
    bautin_branches(d, &[]);
    succeed(
        d,
        &[
            "sweep",
            &problem,
            "--par",
            "mu",
            "--from",
            "0.3",
            "--to",
            "-0.4",
            "--step",
            "0.05",
            "--x0",
            "x=1",
            "--transient",
            "100",
            "--record",
            "20",
            "-o",
            "sweep.json",
        ],
    );
}

fn count_lines(layers: &[Layer]) -> (usize, usize, Vec<String>) {
    let mut solid = 0;
    let mut dashed = 0;
    let mut labels = Vec::new();
    for layer in layers {
        match layer {
            Layer::Line { dashed: true, .. } => dashed += 1,
            Layer::Line { .. } => solid += 1,
            Layer::Marker { label, .. } => labels.push(label.clone()),
            _ => {}
        }
    }
    (solid, dashed, labels)
}

#[test]
fn branch_layers_split_at_stability_changes() {
    // Equilibrium branch: down from μ = −0.1 (stable, run 0), up from it
    // (stable to HB1, then unstable): two solid lines, one dashed, HB1.
    // Orbit branch from HB1: unstable to LPC1, then stable: one dashed, one
    // solid, joined at the change; LPC1 labelled.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    bautin_files(d);
    let axes = Axes::default();
    let eq = layers_of_file(&d.join("eq.json"), &axes, 0).unwrap();
    assert_eq!(count_lines(&eq.layers), (2, 1, vec!["HB1".to_string()]));
    assert_eq!((eq.x_label.as_str(), eq.y_label.as_str()), ("mu", "x"));
    let po = layers_of_file(&d.join("po.json"), &axes, 1).unwrap();
    assert_eq!(count_lines(&po.layers), (1, 1, vec!["LPC1".to_string()]));
    assert_eq!(po.y_label, "max x");
    let (Layer::Line { points: a, .. }, Layer::Line { points: b, .. }) =
        (&po.layers[0], &po.layers[1])
    else {
        panic!("two lines first");
    };
    assert_eq!(a.last(), b.first(), "segments join at the stability change");
    // The sweep: one dot cloud holding every recorded maximum.
    let sweep = layers_of_file(&d.join("sweep.json"), &axes, 2).unwrap();
    let Layer::Dots { points, .. } = &sweep.layers[0] else {
        panic!("dots");
    };
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("sweep.json")).unwrap()).unwrap();
    let maxima: usize = file["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["maxima"]["x"].as_array().unwrap().len())
        .sum();
    assert_eq!(points.len(), maxima);
    // Asking for a state the file lacks is an error naming it.
    let wrong = layers_of_file(
        &d.join("po.json"),
        &Axes {
            x: None,
            y: Some("q".into()),
        },
        0,
    )
    .unwrap_err()
    .to_string();
    assert!(
        wrong.contains("'q' is not one of its states (x, y)"),
        "{wrong}"
    );
}

#[test]
fn overlay_figure_is_valid_svg_with_labels_and_styled_paths() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    bautin_files(d);
    succeed(
        d,
        &[
            "plot",
            "eq.json",
            "po.json",
            "sweep.json",
            "-o",
            "fig.svg",
            "--title",
            "Bautin",
        ],
    );
    let svg = std::fs::read_to_string(d.join("fig.svg")).unwrap();
    assert!(svg.trim_start().starts_with("<svg"));
    assert!(svg.trim_end().ends_with("</svg>"));
    assert_eq!(svg.matches("<svg").count(), 1);
    assert_eq!(svg.matches("<text").count(), svg.matches("</text>").count());
    let texts: Vec<&str> = svg
        .split("<text")
        .skip(1)
        .map(|t| {
            t.split('>')
                .nth(1)
                .unwrap()
                .split('<')
                .next()
                .unwrap()
                .trim()
        })
        .collect();
    for wanted in [
        "HB1",
        "LPC1",
        "Bautin",
        "mu",
        "x",
        "eq.json",
        "po.json",
        "sweep.json",
    ] {
        assert_eq!(
            texts.iter().filter(|t| **t == wanted).count(),
            1,
            "label {wanted} in {texts:?}"
        );
    }
    // Each file draws in its own colour: the branch lines as polylines of
    // width 2 (solid ones with many vertices, dashes with two), the sweep
    // as filled circles.
    let polylines = |colour: &str| -> Vec<usize> {
        svg.split("<polyline")
            .skip(1)
            .filter(|p| {
                p.contains(&format!("stroke=\"{colour}\"")) && p.contains("stroke-width=\"2\"")
            })
            .map(|p| {
                p.split("points=\"")
                    .nth(1)
                    .unwrap()
                    .split('"')
                    .next()
                    .unwrap()
                    .split_whitespace()
                    .count()
            })
            .collect()
    };
    let eq = polylines("#1F77B4");
    let po = polylines("#D62728");
    assert!(eq.iter().filter(|&&n| n > 2).count() >= 2, "{eq:?}");
    assert!(eq.iter().filter(|&&n| n == 2).count() > 5, "dashes: {eq:?}");
    assert!(po.iter().filter(|&&n| n > 2).count() >= 1, "{po:?}");
    assert!(po.iter().filter(|&&n| n == 2).count() > 5, "dashes: {po:?}");
    let dots = svg.matches("fill=\"#2CA02C\"").count();
    assert!(dots >= 15, "{dots}");
}

#[test]
fn every_format_plots_to_png_and_bad_input_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let hopf = bundled("hopf");
    succeed(
        d,
        &[
            "simulate", &hopf, "--set", "mu=0.2", "--x0", "x=0.1", "--t-end", "30", "--dt", "0.05",
            "-o", "s.json",
        ],
    );
    succeed(
        d,
        &[
            "poincare",
            &hopf,
            "--set",
            "mu=0.2",
            "--x0",
            "x=0.1",
            "--maxima",
            "x",
            "--points",
            "20",
            "--transient",
            "0",
            "-o",
            "p.json",
        ],
    );
    succeed(
        d,
        &[
            "lyapunov",
            &bundled("lorenz"),
            "--exponents",
            "2",
            "--t",
            "20",
            "--transient",
            "1",
            "-o",
            "l.json",
        ],
    );
    succeed(
        d,
        &[
            "eigmap",
            &bundled("bautin"),
            "--par",
            "mu",
            "--range",
            "-1:1",
            "--steps",
            "4",
            "--par2",
            "beta",
            "--range2",
            "0:1",
            "--steps2",
            "3",
            "-o",
            "m.json",
        ],
    );
    for (file, extra) in [
        ("s.json", vec!["--x", "x", "--y", "y"]),
        ("s.json", vec![]),
        ("p.json", vec![]),
        ("l.json", vec![]),
        ("m.json", vec![]),
    ] {
        let mut args = vec!["plot", file, "-o", "f.png"];
        args.extend(extra);
        succeed(d, &args);
        let bytes = std::fs::read(d.join("f.png")).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{file}");
    }
    let cases: &[(&[&str], &str)] = &[
        (&["plot", "missing.json", "-o", "f.svg"], "missing.json"),
        (
            &["plot", "s.json", "-o", "f.pdf"],
            "must end in .svg or .png",
        ),
        (
            &["plot", "s.json", "-o", "f.svg", "--size", "9"],
            "WIDTHxHEIGHT",
        ),
        (
            &["plot", "s.json", "-o", "f.svg", "--y", "zz"],
            "'zz' is not one of its columns",
        ),
    ];
    for (args, expected) in cases {
        let out = bifur(d, args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(expected), "{args:?}: {stderr}");
    }
    std::fs::write(d.join("x.json"), "{\"format\": \"other/1\"}").unwrap();
    let out = bifur(d, &["plot", "x.json", "-o", "f.svg"]);
    assert!(String::from_utf8_lossy(&out.stderr).contains("format 'other/1' cannot be plotted"));
}

#[test]
fn a_patch_plots_its_loaded_elements_and_hertz_ellipse() {
    // Truth: the file's own numbers. One cell per element the solver counts
    // as loaded (pressure above 1e-6 of the peak), in MPa; the dashed line is
    // Hertz's ellipse, reaching ±b laterally and ±a longitudinally.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (wheel, rail) = benchmark_profiles();
    succeed(
        d,
        &patch_command(&wheel, &rail, "3", "6e4", "12", "patch.json"),
    );
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("patch.json")).unwrap()).unwrap();
    assert_eq!(file["format"], "bifur.patch/1");
    let cells = file["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 13 * 13);
    let pressures: Vec<f64> = cells.iter().map(|c| c[3].as_f64().unwrap()).collect();
    let peak = pressures.iter().copied().fold(0.0, f64::max);
    let loaded = pressures.iter().filter(|p| **p > 1e-6 * peak).count();
    let layers = layers_of_file(&d.join("patch.json"), &Axes::default(), 0).unwrap();
    let Layer::Cells { cells: drawn, .. } = &layers.layers[0] else {
        panic!("cells first: {:?}", layers.layers[0]);
    };
    assert_eq!(drawn.len(), loaded);
    let top = drawn.iter().map(|c| c.2).fold(0.0, f64::max);
    assert!((top - peak * 1e-6).abs() < 1e-9 * top);
    let Layer::Line { points, dashed, .. } = &layers.layers[1] else {
        panic!("the ellipse second");
    };
    let (a, b) = (
        file["hertz"]["a"].as_f64().unwrap(),
        file["hertz"]["b"].as_f64().unwrap(),
    );
    let widest = points.iter().map(|p| p.0.abs()).fold(0.0, f64::max);
    let longest = points.iter().map(|p| p.1.abs()).fold(0.0, f64::max);
    assert!(*dashed && (widest - b).abs() < 1e-12 && (longest - a).abs() < 1e-3 * a);
    succeed(d, &["plot", "patch.json", "-o", "patch.png"]);
    let bytes = std::fs::read(d.join("patch.png")).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
}

#[test]
fn railway_plots_show_millimetres_and_milliradians_with_units() {
    // Result files keep SI values and name their units; the plot shows m
    // as mm and rad as mrad (factor 1000, exact in binary to well below
    // 1e-12 relative) and labels the axes with the units. A file without
    // `units` (written before 0.2) keeps its SI values and plain labels.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let out = common::vehicle_branches(d, "wheelset-conical", "1:150", "8");
    assert!(out.status.success());
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("po.json")).unwrap()).unwrap();
    assert_eq!(file["units"]["ws.y"], "m");
    assert_eq!(file["units"]["ws.psi"], "rad");
    let maxima = |name: &str| -> Vec<f64> {
        file["points"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p["max"][name].as_f64().unwrap())
            .collect()
    };
    let drawn = |axes: &Axes, path: &Path| -> (Vec<(f64, f64)>, String, String) {
        let layers = layers_of_file(path, axes, 0).unwrap();
        let points = layers
            .layers
            .iter()
            .flat_map(|l| match l {
                Layer::Line { points, .. } => points.clone(),
                _ => Vec::new(),
            })
            .collect();
        (points, layers.x_label, layers.y_label)
    };
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1e-300);
    for (state, unit) in [("ws.y", "mm"), ("ws.psi", "mrad")] {
        let axes = Axes {
            x: None,
            y: Some(state.into()),
        };
        let (points, x_label, y_label) = drawn(&axes, &d.join("po.json"));
        assert_eq!(x_label, "V [m/s]");
        assert_eq!(y_label, format!("max {state} [{unit}]"));
        let si = maxima(state);
        for value in &si {
            assert!(
                points.iter().any(|p| close(p.1, 1e3 * value)),
                "{state}: {value} m not drawn as {} {unit}",
                1e3 * value
            );
        }
    }
    // The same file without units: SI values, no brackets.
    let mut old = file.clone();
    old.as_object_mut().unwrap().remove("units");
    std::fs::write(d.join("old.json"), old.to_string()).unwrap();
    let axes = Axes::default();
    let (points, x_label, y_label) = drawn(&axes, &d.join("old.json"));
    assert_eq!((x_label.as_str(), y_label.as_str()), ("V", "max ws.y"));
    for value in maxima("ws.y") {
        assert!(points.iter().any(|p| close(p.1, value)), "{value}");
    }
}

#[test]
fn spectrum_layers_are_log_densities_against_frequency() {
    // A sine of amplitude 0.3 at 6.25 Hz (on a bin): the line's highest
    // point is at 6.25 Hz, its value log10 of the density there, and the
    // zero frequency is left out; the axes name Hz and the column's unit.
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut text = String::from("t,a\n");
    for k in 0..8192 {
        let t = k as f64 * 0.01;
        text.push_str(&format!(
            "{t},{}\n",
            0.3 * (2.0 * std::f64::consts::PI * 6.25 * t).sin()
        ));
    }
    std::fs::write(d.join("sine.csv"), text).unwrap();
    succeed(
        d,
        &["spectrum", "sine.csv", "--segment", "512", "-o", "psd.json"],
    );
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("psd.json")).unwrap()).unwrap();
    assert_eq!(file["frequency_unit"], "Hz");
    let layers = layers_of_file(&d.join("psd.json"), &Axes::default(), 0).unwrap();
    assert_eq!(layers.x_label, "frequency [Hz]");
    assert!(
        layers.y_label.starts_with("log10 density"),
        "{}",
        layers.y_label
    );
    let Layer::Line { points, .. } = &layers.layers[0] else {
        panic!("a line");
    };
    assert!(points.iter().all(|(f, _)| *f > 0.0));
    let top = points.iter().max_by(|a, b| a.1.total_cmp(&b.1)).unwrap();
    assert!((top.0 - 6.25).abs() < 1e-12, "{top:?}");
    let density = file["spectra"][0]["density"][32].as_f64().unwrap();
    assert!((top.1 - density.log10()).abs() < 1e-12);
    succeed(d, &["plot", "psd.json", "-o", "psd.svg"]);
    assert!(std::fs::read_to_string(d.join("psd.svg"))
        .unwrap()
        .contains("frequency [Hz]"));
}
