//! Helpers shared by the integration tests: run the real binary in a
//! directory, find bundled problems, read result files.
#![allow(dead_code)]

use bifur::cont::orbit_start::OrbitStart;
use bifur::cont::periodic::{PeriodicOrbitProblem, ShootingSettings};
use bifur::cont::{
    trace_branch, BranchPoint, ContinuationObserver, ContinuationParams, SpecialPoint,
};
use bifur::problem::Problem;
use bifur::system::System;
use serde_json::Value;
use std::path::Path;
use std::process::{Command, Output};

/// Run `bifur ARGS` in `dir`.
pub fn bifur(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_bifur"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the binary runs")
}

/// Run `bifur ARGS` in `dir`, require success, return its standard output.
pub fn succeed(dir: &Path, args: &[&str]) -> String {
    let out = bifur(dir, args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Path of the bundled problem `problems/NAME.json`.
pub fn bundled(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("problems")
        .join(format!("{name}.json"))
        .display()
        .to_string()
}

/// The parameters of a branch file's folds of cycles (LPC), in file order.
pub fn fold_parameters(branch: &Value) -> Vec<f64> {
    branch["special"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|s| s["type"] == "LPC")
        .map(|s| s["par"].as_f64().unwrap())
        .collect()
}

/// `bifur explore` on the bundled two-cycles problem (two coexisting
/// stable cycle families) over μ ∈ [−0.6, 0.6] at `values` values, from
/// x = 0.3 and 1.3 with 50 s transients; the output options are the
/// caller's.
pub fn two_cycles_explore(values: &str) -> Vec<String> {
    [
        "explore",
        &bundled("two-cycles"),
        "--par",
        "mu",
        "--range",
        "-0.6:0.6",
        "--values",
        values,
        "--perturb",
        "x=0.3,1.3",
        "--t-transient",
        "50",
    ]
    .map(str::to_string)
    .to_vec()
}

/// A result file in `dir`, parsed.
pub fn read(dir: &Path, name: &str) -> Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join(name)).unwrap()).unwrap()
}

/// A JSON array of numbers.
pub fn numbers(value: &Value) -> Vec<f64> {
    value
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect()
}

/// In `dir`: the Bautin equilibria `eq.json` over μ ∈ [−0.5, 0.5] and the
/// orbit branch `po.json` from HB1, with `extra` options for `continue`.
pub fn bautin_branches(dir: &Path, extra: &[&str]) {
    let problem = bundled("bautin");
    succeed(
        dir,
        &[
            "eq", &problem, "--par", "mu", "--range", "-0.5:0.5", "-o", "eq.json",
        ],
    );
    let mut args = vec![
        "continue", &problem, "--par", "mu", "--range", "-0.5:0.5", "--from", "eq.json", "--point",
        "HB1", "-o", "po.json",
    ];
    args.extend_from_slice(extra);
    succeed(dir, &args);
}

/// In `dir`: the bundled vehicle `name`'s equilibria `eq.json` over V in
/// `range` and its orbit branch `po.json` from HB1, `max_points` orbits,
/// at default settings.
pub fn vehicle_branches(dir: &Path, name: &str, range: &str, max_points: &str) -> Output {
    let problem = bundled(name);
    succeed(
        dir,
        &[
            "eq", &problem, "--par", "V", "--range", range, "-o", "eq.json",
        ],
    );
    bifur(
        dir,
        &[
            "continue",
            &problem,
            "--par",
            "V",
            "--range",
            range,
            "--from",
            "eq.json",
            "--point",
            "HB1",
            "--max-points",
            max_points,
            "-o",
            "po.json",
        ],
    )
}

/// In `dir`: the conical wheelset's equilibria `eq.json` and its orbit
/// branch `po.json` from HB1 over V ∈ [1, 150] m/s, at default settings.
pub fn wheelset_branches(dir: &Path) {
    let problem = bundled("wheelset-conical");
    succeed(
        dir,
        &[
            "eq", &problem, "--par", "V", "--range", "1:150", "-o", "eq.json",
        ],
    );
    succeed(
        dir,
        &[
            "continue", &problem, "--par", "V", "--range", "1:150", "--from", "eq.json", "--point",
            "HB1", "-o", "po.json",
        ],
    );
}

/// A bundled problem's JSON with its profile paths made absolute, so an
/// edited copy can live in a temporary directory.
pub fn bundled_spec(name: &str) -> serde_json::Value {
    let path = Path::new(&bundled(name)).to_path_buf();
    let mut spec: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let base = path.parent().unwrap();
    let contact = &mut spec["model"]["contact"];
    for key in ["wheel", "rail"] {
        if let Some(file) = contact[key].as_str() {
            contact[key] = serde_json::json!(base.join(file).to_str().unwrap());
        }
    }
    spec
}

/// Write `spec` as `dir/file` and load it.
pub fn write_problem(dir: &Path, file: &str, spec: &serde_json::Value) -> bifur::problem::Problem {
    let path = dir.join(file);
    std::fs::write(&path, spec.to_string()).unwrap();
    bifur::models::load_problem(&path).unwrap()
}

/// The Manchester benchmark's S1002 wheel and UIC60 rail (bundled).
pub fn benchmark_profiles() -> (String, String) {
    let path = |name: &str| {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("problems/profiles")
            .join(name)
            .display()
            .to_string()
    };
    (path("MBench_S1002_v3.prw"), path("MBench_UIC60_v3.prr"))
}

/// `bifur patch` on `wheel` and `rail` (canted rail: inclination 0) at
/// `y` [mm] and `force` [N] with `elements`, written to `output`.
pub fn patch_command<'a>(
    wheel: &'a str,
    rail: &'a str,
    y: &'a str,
    force: &'a str,
    elements: &'a str,
    output: &'a str,
) -> Vec<&'a str> {
    vec![
        "patch",
        "--wheel",
        wheel,
        "--rail",
        rail,
        "--inclination",
        "0",
        "--y",
        y,
        "--N",
        force,
        "--elements",
        elements,
        "-o",
        output,
    ]
}

/// A continuation observer that keeps every point and special point.
#[derive(Default)]
pub struct Collect {
    /// The branch's points, in order.
    pub points: Vec<BranchPoint>,
    /// Its special points, in order.
    pub special: Vec<SpecialPoint>,
}

impl ContinuationObserver for Collect {
    fn on_point(&mut self, _index: usize, point: &BranchPoint) -> bool {
        self.points.push(point.clone());
        true
    }
    fn on_special(&mut self, special: &SpecialPoint) {
        self.special.push(special.clone());
    }
}

/// The periodic branch of `problem` in parameter `index` from `start`,
/// every point and special point kept, and the problem as it ended.
pub fn trace_orbits<'a>(
    problem: &'a Problem,
    index: usize,
    start: &OrbitStart,
    settings: ShootingSettings,
    params: &ContinuationParams,
) -> (Collect, PeriodicOrbitProblem<'a, dyn System + Send + Sync>) {
    let mut parameters = problem.parameters.clone();
    parameters[index] = start.guess[start.guess.len() - 1];
    let mut orbits = PeriodicOrbitProblem::new(
        problem.system.as_ref(),
        parameters,
        index,
        settings,
        start.symmetry,
        &start.reference,
    );
    let mut collect = Collect::default();
    trace_branch(
        &mut orbits,
        &start.guess,
        &start.constraint,
        &start.orientation,
        params,
        &mut collect,
    )
    .unwrap();
    (collect, orbits)
}

/// Send SIGTERM to a running `bifur` (it finishes the current point, writes
/// its file and exits 3).
#[cfg(unix)]
pub fn terminate(child: &std::process::Child) {
    let pid = child.id().to_string();
    assert!(std::process::Command::new("kill")
        .args(["-TERM", &pid])
        .status()
        .unwrap()
        .success());
}
