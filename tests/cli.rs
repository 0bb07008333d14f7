//! The real `bifur` binary, run in a temporary directory.

use std::path::Path;
use std::process::{Command, Output};

fn bifur(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bifur"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the binary runs")
}

fn bundled(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("problems")
        .join(format!("{name}.json"))
        .display()
        .to_string()
}

#[test]
fn simulate_writes_json_and_csv_series() {
    let dir = tempfile::tempdir().unwrap();
    let problem = bundled("lorenz");
    let out = bifur(
        dir.path(),
        &[
            "simulate", &problem, "--t-end", "2", "--dt", "0.01", "--set", "r=10", "-o", "s.json",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(dir.path().join("s.json")).unwrap();
    let series: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(series["format"], "bifur.series/1");
    assert_eq!(series["parameters"]["r"], 10.0);
    assert_eq!(series["complete"], true);
    assert_eq!(series["columns"], serde_json::json!(["t", "x", "y", "z"]));
    let rows = series["rows"].as_array().unwrap();
    // Rows at t = 0, 0.01, ..., 2.00: 201 rows, evenly spaced to rounding.
    assert_eq!(rows.len(), 201);
    assert!((rows[100][0].as_f64().unwrap() - 1.0).abs() < 1e-12);

    let out = bifur(
        dir.path(),
        &[
            "simulate", &problem, "--t-end", "1", "--method", "dopri5", "--x0", "x=2", "-o",
            "s.csv",
        ],
    );
    assert!(out.status.success());
    let csv = std::fs::read_to_string(dir.path().join("s.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("t,x,y,z"));
    let first: Vec<f64> = lines
        .next()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert_eq!(first, vec![0.0, 2.0, 1.0, 1.0]);
}

#[test]
fn bundled_problem_by_name_from_the_project_root() {
    let out = Command::new(env!("CARGO_BIN_EXE_bifur"))
        .args(["info", "vanderpol"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("mu = 1") && text.contains("x -> -x"),
        "{text}"
    );
}

#[test]
fn bad_input_exits_2_with_a_message() {
    let dir = tempfile::tempdir().unwrap();
    let problem = bundled("lorenz");
    let cases: [(&[&str], &str); 5] = [
        (
            &["simulate", "no-such-problem", "--t-end", "1"],
            "cannot read the file",
        ),
        (
            &["simulate", &problem, "--t-end", "1", "--set", "rho=2"],
            "'rho' is not a parameter",
        ),
        (
            &["simulate", &problem, "--t-end", "1", "--set", "r"],
            "expected NAME=VALUE",
        ),
        (
            &["simulate", &problem, "--t-end", "1", "--x0", "x=abc"],
            "'abc' is not a number",
        ),
        (
            &["simulate", &problem, "--t-end", "1", "--rtol", "2"],
            "rtol = 2 must lie in (0, 1)",
        ),
    ];
    for (args, fragment) in cases {
        let out = bifur(dir.path(), args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(fragment), "{args:?}: {stderr}");
    }
}

#[test]
fn failure_mid_run_keeps_a_valid_partial_file_and_exits_3() {
    // x' = x² from x = 1 blows up at t = 1.
    let dir = tempfile::tempdir().unwrap();
    let problem = r#"{"format": "bifur.problem/1", "name": "blowup",
        "model": {"kind": "ode", "states": ["x"], "equations": {"x": "x^2"}},
        "initial_state": {"x": 1.0}}"#;
    std::fs::write(dir.path().join("blowup.json"), problem).unwrap();
    let out = bifur(
        dir.path(),
        &["simulate", "blowup.json", "--t-end", "2", "-o", "s.json"],
    );
    assert_eq!(out.status.code(), Some(3));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("x = ") && stderr.contains("t = 1.0000000"),
        "{stderr}"
    );
    let series: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("s.json")).unwrap()).unwrap();
    assert_eq!(series["complete"], false);
    assert!(series["stop_reason"]
        .as_str()
        .unwrap()
        .contains("t = 1.0000000"));
    assert!(series["rows"].as_array().unwrap().len() > 10);
}
