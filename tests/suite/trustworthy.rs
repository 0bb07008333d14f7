//! Issue 16: no lost or destroyed file, inputs bounded and never
//! overwritten, bundled problems found from any directory.

use crate::common;

use common::{bifur, bundled, succeed};
use std::path::Path;

fn stderr(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Run `bifur ARGS` in `dir`, require the refusal exit code 2 and a
/// message containing `expected`.
fn refused(dir: &Path, args: &[&str], expected: &str) {
    let out = bifur(dir, args);
    let message = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {message}");
    assert!(message.contains(expected), "{args:?}: {message}");
}

/// A problem with no equilibrium (dx/dt = 1 + x²): `eq` fails at its
/// first point, after its output was opened.
fn write_equilibrium_free_problem(dir: &Path) {
    std::fs::write(
        dir.join("no-equilibrium.json"),
        r#"{"format": "bifur.problem/1", "name": "no-equilibrium",
            "model": {"kind": "ode", "states": ["x"], "equations": {"x": "1 + x^2 + 0*a"}},
            "parameters": {"a": 0.0}, "initial_state": {"x": 0.0}}"#,
    )
    .unwrap();
}

#[test]
fn a_failed_run_leaves_the_existing_output_untouched() {
    let dir = tempfile::tempdir().unwrap();
    write_equilibrium_free_problem(dir.path());
    let good = "{\"a good branch\": true}\n";
    std::fs::write(dir.path().join("eq.json"), good).unwrap();
    let out = bifur(
        dir.path(),
        &[
            "eq",
            "no-equilibrium.json",
            "--par",
            "a",
            "--range",
            "0:1",
            "-o",
            "eq.json",
        ],
    );
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert_eq!(
        std::fs::read_to_string(dir.path().join("eq.json")).unwrap(),
        good
    );
    // Nothing was computed, so no partial file is left either.
    assert!(!dir.path().join("eq.partial.json").exists());

    // A figure from a file with nothing to draw keeps the old figure.
    std::fs::write(dir.path().join("fig.svg"), "<svg>old</svg>").unwrap();
    let out = bifur(dir.path(), &["plot", "eq.json", "-o", "fig.svg"]);
    assert_ne!(out.status.code(), Some(0));
    assert_eq!(
        std::fs::read_to_string(dir.path().join("fig.svg")).unwrap(),
        "<svg>old</svg>"
    );
    assert!(!dir.path().join("fig.partial.svg").exists());
}

#[test]
fn a_successful_run_replaces_the_output_and_leaves_no_partial_file() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("x.csv"), "old\n").unwrap();
    let out = bifur(
        dir.path(),
        &[
            "simulate",
            &bundled("lorenz"),
            "--t-end",
            "1",
            "-o",
            "x.csv",
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let text = std::fs::read_to_string(dir.path().join("x.csv")).unwrap();
    assert!(text.starts_with("t,x,y,z\n"), "{text}");
    assert!(!dir.path().join("x.partial.csv").exists());
}

#[test]
fn an_output_that_is_an_input_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let problem = dir.path().join("lorenz.json");
    std::fs::copy(bundled("lorenz"), &problem).unwrap();
    let before = std::fs::read(&problem).unwrap();
    let out = bifur(
        dir.path(),
        &[
            "simulate",
            "lorenz.json",
            "--t-end",
            "1",
            "-o",
            "./lorenz.json",
        ],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("it is an input of this run"),
        "{}",
        stderr(&out)
    );
    assert_eq!(std::fs::read(&problem).unwrap(), before);

    // The --from branch file of a continuation.
    std::fs::copy(bundled("bautin"), dir.path().join("bautin.json")).unwrap();
    let eq = [
        "eq",
        "bautin.json",
        "--par",
        "mu",
        "--range",
        "-0.5:0.5",
        "-o",
        "eq.json",
    ];
    assert!(bifur(dir.path(), &eq).status.success());
    let branch = std::fs::read(dir.path().join("eq.json")).unwrap();
    let out = bifur(
        dir.path(),
        &[
            "continue",
            "bautin.json",
            "--par",
            "mu",
            "--range",
            "-0.5:0.5",
            "--from",
            "eq.json",
            "--point",
            "HB1",
            "-o",
            "eq.json",
        ],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("it is an input of this run"),
        "{}",
        stderr(&out)
    );
    assert_eq!(std::fs::read(dir.path().join("eq.json")).unwrap(), branch);
}

#[test]
fn an_endless_input_ends_with_a_message() {
    let dir = tempfile::tempdir().unwrap();
    let out = bifur(dir.path(), &["info", "/dev/zero"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("larger than bifur reads"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn bundled_problems_resolve_from_any_directory() {
    let dir = tempfile::tempdir().unwrap();
    let out = bifur(dir.path(), &["info", "lorenz"]);
    assert!(out.status.success(), "{}", stderr(&out));
    // BIFUR_PROBLEMS is searched before the source tree.
    let mine = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(bundled("lorenz"))
        .unwrap()
        .replace("\"name\": \"lorenz\"", "\"name\": \"my-lorenz\"");
    std::fs::write(mine.path().join("lorenz.json"), text).unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_bifur"))
        .args(["info", "lorenz"])
        .current_dir(dir.path())
        .env("BIFUR_PROBLEMS", mine.path())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("problem my-lorenz"), "{stdout}");
    // A name found nowhere lists every place looked in.
    let out = bifur(dir.path(), &["info", "no-such"]);
    let message = stderr(&out);
    assert!(
        message.contains("problems/no-such.json") && message.contains("/problems/no-such.json,")
            || message.matches("no-such.json").count() >= 2,
        "{message}"
    );
}

/// Start a long CSV simulation in `dir` and wait until rows reached the
/// partial file.
#[cfg(unix)]
fn long_simulation(dir: &Path) -> std::process::Child {
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_bifur"))
        .args([
            "simulate",
            &bundled("lorenz"),
            "--t-end",
            "2000",
            "--dt",
            "1e-3",
            "-o",
            "x.csv",
        ])
        .current_dir(dir)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let partial = dir.join("x.partial.csv");
    let start = std::time::Instant::now();
    while std::fs::metadata(&partial).map_or(0, |m| m.len()) < 100_000 {
        assert!(start.elapsed().as_secs() < 60, "no rows written");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child
}

#[cfg(unix)]
#[test]
fn a_killed_simulation_leaves_the_old_output_untouched() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("x.csv"), "old\n").unwrap();
    let mut child = long_simulation(dir.path());
    child.kill().unwrap();
    child.wait().unwrap();
    assert_eq!(
        std::fs::read_to_string(dir.path().join("x.csv")).unwrap(),
        "old\n"
    );
}

#[cfg(unix)]
#[test]
fn sigterm_finishes_the_file_with_whole_rows_and_exits_3() {
    let dir = tempfile::tempdir().unwrap();
    let child = long_simulation(dir.path());
    common::terminate(&child);
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    assert!(stderr(&out).contains("interrupted"), "{}", stderr(&out));
    assert!(!dir.path().join("x.partial.csv").exists());
    let text = std::fs::read_to_string(dir.path().join("x.csv")).unwrap();
    assert!(text.ends_with('\n'));
    let rows: Vec<&str> = text.lines().skip(1).collect();
    assert!(rows.len() > 1000, "{} rows", rows.len());
    for line in &rows {
        assert_eq!(line.split(',').count(), 4, "cut-off row: {line:?}");
    }
    let last_t: f64 = rows
        .last()
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(last_t < 2000.0);
}

#[test]
fn an_interrupted_branch_is_written_with_its_reason() {
    // The driver checks the flag before each step: set it in-process and
    // trace a branch through the library.
    let problem = bifur::load_problem(Path::new(&bundled("bautin"))).unwrap();
    let system = problem.system.as_ref();
    let index = system.parameter_index("mu").unwrap();
    let mut eq = bifur::EquilibriumProblem::new(system, problem.parameters.clone(), index);
    let n = system.dimension();
    let mut guess = problem.initial_state.clone();
    guess.push(-0.5);
    let mut constraint = vec![0.0; n + 1];
    constraint[n] = 1.0;
    let params = bifur::ContinuationParams::default();
    struct Count(usize);
    impl bifur::cont::ContinuationObserver for Count {
        fn on_point(&mut self, _: usize, _: &bifur::BranchPoint) -> bool {
            self.0 += 1;
            if self.0 == 3 {
                bifur::util::request_interrupt();
            }
            true
        }
        fn on_special(&mut self, _: &bifur::cont::SpecialPoint) {}
    }
    let mut count = Count(0);
    let summary = bifur::cont::trace_branch(
        &mut eq,
        &guess,
        &constraint,
        &constraint,
        &params,
        &mut count,
    )
    .unwrap();
    assert_eq!(summary.stop, bifur::cont::StopReason::Interrupted);
    assert_eq!(summary.points, 3);
    assert!(summary.stop.is_failure());
    assert_eq!(summary.stop.to_string(), "interrupted");
}

#[test]
fn a_branch_of_another_problem_is_refused_with_both_names() {
    let dir = tempfile::tempdir().unwrap();
    let original = std::fs::read_to_string(bundled("bautin")).unwrap();
    std::fs::write(dir.path().join("bautin.json"), &original).unwrap();
    let eq = [
        "eq",
        "bautin.json",
        "--par",
        "mu",
        "--range",
        "-0.5:0.5",
        "-o",
        "eq.json",
    ];
    assert!(bifur(dir.path(), &eq).status.success());
    let branch: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("eq.json")).unwrap())
            .unwrap();
    assert_eq!(branch["problem_hash"].as_str().unwrap().len(), 16);
    let start = |problem: &str| {
        bifur(
            dir.path(),
            &[
                "continue", problem, "--par", "mu", "--range", "-0.5:0.5", "--from", "eq.json",
                "--point", "HB1", "-o", "po.json",
            ],
        )
    };
    // Same states, another name.
    let renamed = original.replace("\"name\": \"bautin\"", "\"name\": \"bautin-copy\"");
    std::fs::write(dir.path().join("copy.json"), renamed).unwrap();
    let out = start("copy.json");
    assert_eq!(out.status.code(), Some(2));
    let message = stderr(&out);
    assert!(
        message.contains("of problem 'bautin', not of 'bautin-copy'"),
        "{message}"
    );
    // Same name, edited since the branch was computed.
    let edited = original.replace("\"beta\": 1.0", "\"beta\": 1.5");
    assert_ne!(edited, original);
    std::fs::write(dir.path().join("bautin.json"), edited).unwrap();
    let out = start("bautin.json");
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("has changed since"),
        "{}",
        stderr(&out)
    );
    assert!(!dir.path().join("po.json").exists());
    // The original again: the start is accepted.
    std::fs::write(dir.path().join("bautin.json"), &original).unwrap();
    let out = start("bautin.json");
    assert!(out.status.success(), "{}", stderr(&out));
}

/// Every quick bundled vehicle continues from its HB1 at default settings
/// (no --ds, --ds-max, --amplitude or --state-weight) to its first fold of
/// cycles or to the end of its range. Each fold must be the one the tuned
/// settings of docs/cli.md find, to 1e-6 relative (the fold is located by
/// bisection to Newton's tolerance, whatever the steps). The conical
/// wheelset and the conical bogie have folds (the bogie's flange-contact
/// pair at 77.04/75.69 m/s, which a state weight of 1 stepped across); the
/// Cooperrider bogie has none up to 200 m/s. The KERF half car takes
/// minutes and is the README test's.
#[test]
fn bundled_vehicles_reach_their_fold_or_range_end_with_default_settings() {
    let dir = tempfile::tempdir().unwrap();
    let lpc = |out: &std::process::Output| -> Option<f64> {
        String::from_utf8_lossy(&out.stdout).lines().find_map(|l| {
            l.trim()
                .strip_prefix("LPC1: V = ")
                .map(|v| v.parse().unwrap())
        })
    };
    for name in ["wheelset-conical", "bogie-conical", "cooperrider"] {
        let problem = bundled(name);
        let eq = [
            "eq", &problem, "--par", "V", "--range", "1:200", "-o", "eq.json",
        ];
        let out = bifur(dir.path(), &eq);
        assert!(out.status.success(), "{name}: {}", stderr(&out));
        let continue_args = [
            "continue", &problem, "--par", "V", "--range", "1:200", "--from", "eq.json", "--point",
            "HB1", "-o", "po.json",
        ];
        let out = bifur(dir.path(), &continue_args);
        assert_eq!(out.status.code(), Some(0), "{name}: {}", stderr(&out));
        let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
        let has_fold = name != "cooperrider";
        assert_eq!(lpc(&out).is_some(), has_fold, "{name}: {stdout}");
        match lpc(&out) {
            Some(fold) => {
                let mut tuned = continue_args.to_vec();
                *tuned.last_mut().unwrap() = "tuned.json";
                tuned.extend(["--ds", "1e-3", "--ds-max", "0.5", "--amplitude", "1e-4"]);
                let out = bifur(dir.path(), &tuned);
                let reference =
                    lpc(&out).unwrap_or_else(|| panic!("{name}: tuned run has no LPC1"));
                assert!(
                    (fold - reference).abs() < 1e-6 * reference,
                    "{name}: LPC1 {fold} with defaults, {reference} tuned"
                );
            }
            None => {
                let end: f64 = stdout
                    .split("reached the end of the parameter range at ")
                    .nth(1)
                    .and_then(|rest| rest.split(')').next())
                    .and_then(|v| v.parse().ok())
                    .unwrap_or_else(|| panic!("{name}: {stdout}"));
                assert!((end - 200.0).abs() < 1e-6, "{name}: ends at {end}");
            }
        }
    }
}

/// The S1002/UIC60 wheelset continues from its HB1 at default settings to
/// its first fold of cycles (70.877 m/s, 0.23 m/s below HB1: the fourth
/// orbit, the ninth since orbits from a Hopf point start a quarter period
/// later, measured; `--max-points 12` is the budget that ends the run soon after,
/// since its branch goes on into non-smooth geometry, docs/status.md). At
/// a fold of cycles a second Floquet multiplier is 1 besides the trivial
/// one, a Jordan pair (`double_multiplier_at_one` says how close).
#[test]
fn the_profile_wheelset_reaches_its_first_fold_with_default_settings() {
    let dir = tempfile::tempdir().unwrap();
    let out = common::vehicle_branches(dir.path(), "wheelset", "1:200", "12");
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let branch: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("po.json")).unwrap())
            .unwrap();
    let fold = branch["special"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["label"] == "LPC1")
        .unwrap_or_else(|| panic!("no LPC1: {}", String::from_utf8_lossy(&out.stdout)));
    let v = fold["par"].as_f64().unwrap();
    assert!((70.0..71.107).contains(&v), "LPC1 at {v}");
    assert!(double_multiplier_at_one(fold), "{}", fold["multipliers"]);
}

/// Whether a special point's Floquet multipliers hold exactly one double
/// multiplier at 1 (the trivial one and the fold's, a Jordan pair at a
/// fold of cycles). A Jordan pair perturbed by ε (the monodromy's
/// rounding and the fold's location error) splits into 1 ± √ε around a
/// mean that moves by O(ε) only: so the test is the pair's mean within
/// 1e-6 of 1 and its spread within 2√1e-6 = 2e-3, and every other
/// multiplier farther than 2e-3 from 1. (A window of 1e-4 on each
/// multiplier failed when a rounding-level change split a KERF pair to
/// 1 ± 2.3e-4; the train's LPC1 in results/ has mean 4.8e-7, spread
/// 1.6e-3.)
fn double_multiplier_at_one(special: &serde_json::Value) -> bool {
    let mut multipliers: Vec<(f64, f64)> = special["multipliers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|z| (z[0].as_f64().unwrap(), z[1].as_f64().unwrap()))
        .collect();
    let distance = |z: &(f64, f64)| (z.0 - 1.0).hypot(z.1);
    multipliers.sort_by(|a, b| distance(a).total_cmp(&distance(b)));
    let [a, b] = [multipliers[0], multipliers[1]];
    let mean = ((a.0 + b.0) / 2.0 - 1.0).hypot((a.1 + b.1) / 2.0);
    let spread = (a.0 - b.0).hypot(a.1 - b.1);
    mean < 1e-6 && spread < 2e-3 && multipliers.get(2).is_none_or(|z| distance(z) > 2e-3)
}

/// The KERF variants without the spin degree of freedom and on the moving
/// track continue from HB1 at default settings to a fold of cycles below
/// it (measured 2026-12-21: no-spin LPC1 33.2475 m/s after orbit 32 of the
/// branch, track LPC1 149.6746 m/s after orbit 11 with LPC2 149.7539 just
/// above it, the narrow S next to its HB1 at 151.37 that coarser
/// tolerances stepped over). The budget is two orbits past the fold, so
/// the orbit after it is on the branch. The truth a fold has to meet is
/// its own: a second Floquet multiplier at 1 besides the trivial one (as
/// for the wheelset), and the stability changing across it.
fn kerf_variant_reaches_a_fold_with_default_settings(name: &str, max_points: &str) {
    let dir = tempfile::tempdir().unwrap();
    let (branch, fold) = first_fold_below_hb1(dir.path(), name, max_points);
    let points = branch["points"].as_array().unwrap();
    let stable = |p: &serde_json::Value| p["stable"].as_bool().unwrap();
    // A special point's index is that of the orbit before it.
    let before = points.iter().find(|p| p["index"] == fold["index"]);
    let after = points
        .iter()
        .find(|p| p["index"].as_u64() > fold["index"].as_u64());
    let (Some(before), Some(after)) = (before, after) else {
        panic!("{name}: no orbit on both sides of LPC1 within {max_points} orbits");
    };
    assert_ne!(
        stable(before),
        stable(after),
        "{name}: no change of stability at LPC1"
    );
}

#[test]
fn the_kerf_half_car_without_spin_reaches_a_fold_with_default_settings() {
    kerf_variant_reaches_a_fold_with_default_settings("kerf-half-car-no-spin", "35");
}

#[test]
fn the_kerf_half_car_on_the_moving_track_reaches_a_fold_with_default_settings() {
    kerf_variant_reaches_a_fold_with_default_settings("kerf-half-car-track", "14");
}

/// The two-car train (121 states) from its HB1 at default settings to its
/// first fold of cycles (LPC1 84.49991 m/s, the 11th orbit, in
/// results/two-car-hb1-po.json): about 8 minutes on a 2-core machine, too
/// long for CI's suite, so it runs on demand (`cargo test --release --
/// --ignored`). The truth a fold has to meet, as above: the Jordan pair at
/// 1, below HB1.
#[test]
#[ignore = "8 minutes: the 121-state train's branch to its first fold"]
fn the_two_car_train_reaches_its_first_fold_with_default_settings() {
    let dir = tempfile::tempdir().unwrap();
    first_fold_below_hb1(dir.path(), "two-car-test-vehicle", "12");
}

/// The bundled vehicle `name`'s branch from HB1 over 5–200 m/s at default
/// settings (`max_points` orbits) and its LPC1, checked to lie below HB1
/// with the Jordan pair of multipliers at 1.
fn first_fold_below_hb1(
    dir: &Path,
    name: &str,
    max_points: &str,
) -> (serde_json::Value, serde_json::Value) {
    let out = common::vehicle_branches(dir, name, "5:200", max_points);
    assert_eq!(out.status.code(), Some(0), "{name}: {}", stderr(&out));
    let hopf = common::read(dir, "eq.json")["special"][0]["par"]
        .as_f64()
        .unwrap();
    let branch = common::read(dir, "po.json");
    let fold = branch["special"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["label"] == "LPC1")
        .unwrap_or_else(|| panic!("{name}: no LPC1: {}", String::from_utf8_lossy(&out.stdout)))
        .clone();
    let v = fold["par"].as_f64().unwrap();
    assert!(v < hopf, "{name}: LPC1 {v} above HB1 {hopf}");
    assert!(
        double_multiplier_at_one(&fold),
        "{name}: {}",
        fold["multipliers"]
    );
    (branch, fold)
}

/// The file of a run without its timings and thread count.
fn without_timings(path: &Path) -> serde_json::Value {
    let mut value: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let object = value.as_object_mut().unwrap();
    object.remove("command");
    if let Some(stats) = object.get_mut("stats").and_then(|s| s.as_object_mut()) {
        for key in ["seconds", "cells_per_second", "threads"] {
            stats.remove(key);
        }
    }
    value
}

/// The same run twice, and on 1 and 2 threads, gives the same file but for
/// timings: grid cells are written row by row and sweep points ramp by
/// ramp, whatever order the threads finish them in.
#[test]
fn runs_are_deterministic_on_one_and_two_threads() {
    let dir = tempfile::tempdir().unwrap();
    let problem = bundled("bautin");
    let map = |threads: &str, output: &str| {
        let out = bifur(
            dir.path(),
            &[
                "eigmap",
                &problem,
                "--par",
                "mu",
                "--range",
                "-0.5:0.5",
                "--steps",
                "7",
                "--par2",
                "beta",
                "--range2",
                "-1:1",
                "--steps2",
                "6",
                "--threads",
                threads,
                "-o",
                output,
            ],
        );
        assert!(out.status.success(), "{}", stderr(&out));
        without_timings(&dir.path().join(output))
    };
    let one = map("1", "map1.json");
    assert_eq!(one, map("2", "map2.json"));
    assert_eq!(map("2", "map3.json"), map("2", "map4.json"));
    let cells: Vec<(u64, u64)> = one["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| (c["i"].as_u64().unwrap(), c["j"].as_u64().unwrap()))
        .collect();
    let mut sorted = cells.clone();
    sorted.sort();
    assert_eq!(cells, sorted);
    assert_eq!(cells.len(), 8 * 7);

    // Two ramps of a sweep, run in parallel.
    let sweep = |threads: &str, output: &str| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_bifur"))
            .args([
                "sweep",
                &problem,
                "--par",
                "mu",
                "--from",
                "0.3",
                "--to",
                "-0.2",
                "--step",
                "0.1",
                "--transient",
                "5",
                "--record",
                "5",
                "--start",
                "x=0.5",
                "--start",
                "x=0.01",
                "--both",
                "-o",
                output,
            ])
            .current_dir(dir.path())
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", stderr(&out));
        without_timings(&dir.path().join(output))
    };
    assert_eq!(sweep("1", "sweep1.json"), sweep("2", "sweep2.json"));
}

/// A damped oscillator simulated until its motion has decayed to 3e-7 is
/// not a periodic orbit: `--from-simulation` must say it decays (it used to
/// accept the tiny spiral, whose return gap is far below an absolute 1e-6).
#[test]
fn a_decayed_motion_is_not_taken_for_an_orbit() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("damped.json"),
        r#"{"format": "bifur.problem/1", "name": "damped",
            "model": {"kind": "ode", "states": ["x", "v"],
                      "equations": {"x": "v", "v": "-x - 2*zeta*v"}},
            "parameters": {"zeta": 0.05}, "initial_state": {"x": 1.0, "v": 0.0}}"#,
    )
    .unwrap();
    let out = bifur(
        dir.path(),
        &[
            "continue",
            "damped.json",
            "--par",
            "zeta",
            "--range",
            "0:0.1",
            "--from-simulation",
            "--at",
            "zeta=0.05",
            "--t-transient",
            "400",
            "-o",
            "po.json",
        ],
    );
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert!(
        stderr(&out).contains("decays towards an equilibrium"),
        "{}",
        stderr(&out)
    );
    assert!(!dir.path().join("po.json").exists());
}

/// A branch stopped at point k and resumed gives every point of the run
/// that was not stopped, to 1e-10 relative: the file keeps the tracer's
/// state (last point, tangent, step) after each point, so the resumed
/// predictor and corrector see the same numbers.
#[test]
fn a_resumed_branch_matches_the_uninterrupted_one() {
    resumed_branch_matches(&[]);
}

/// The same with Newton–Picard shooting, whose dominant subspace the file
/// does not keep: the resumed run builds it afresh, and its points are the
/// same roots to within Newton's tolerance (measured 4e-12 on the 32-state
/// Bautin ring, which has a proper subspace).
#[test]
fn a_resumed_newton_picard_branch_matches_the_uninterrupted_one() {
    resumed_branch_matches(&["--method", "newton-picard"]);
}

fn resumed_branch_matches(method: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let problem = bundled("bautin");
    let eq = [
        "eq", &problem, "--par", "mu", "--range", "-0.5:0.5", "-o", "eq.json",
    ];
    assert!(bifur(dir.path(), &eq).status.success());
    let orbits = |extra: &[&str]| {
        let mut args = vec!["continue", &problem, "--par", "mu", "--range", "-0.5:0.5"];
        args.extend_from_slice(extra);
        args.extend_from_slice(method);
        let out = bifur(dir.path(), &args);
        assert!(out.status.success(), "{args:?}: {}", stderr(&out));
    };
    orbits(&["--from", "eq.json", "--point", "HB1", "-o", "full.json"]);
    orbits(&[
        "--from",
        "eq.json",
        "--point",
        "HB1",
        "--max-points",
        "13",
        "-o",
        "part.json",
    ]);
    orbits(&["--resume", "part.json", "-o", "resumed.json"]);
    let read = |name: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(dir.path().join(name)).unwrap()).unwrap()
    };
    let (full, resumed) = (read("full.json"), read("resumed.json"));
    let (a, b) = (
        full["points"].as_array().unwrap(),
        resumed["points"].as_array().unwrap(),
    );
    assert!(a.len() > 13, "{} points", a.len());
    assert_eq!(a.len(), b.len());
    let close = |x: f64, y: f64| (x - y).abs() <= 1e-10 * x.abs().max(y.abs()).max(1e-300);
    for (k, (p, q)) in a.iter().zip(b).enumerate() {
        assert!(
            close(p["par"].as_f64().unwrap(), q["par"].as_f64().unwrap()),
            "point {k}"
        );
        assert!(
            close(p["period"].as_f64().unwrap(), q["period"].as_f64().unwrap()),
            "point {k}"
        );
        // A state is compared as a vector: each component to 1e-10 of
        // the state's largest (a component at rounding level, 1e-14, has
        // no relative accuracy of its own).
        let state = |v: &serde_json::Value| -> Vec<f64> {
            v["state"]
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap())
                .collect()
        };
        let (x, y) = (state(p), state(q));
        let size = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (a, b) in x.iter().zip(&y) {
            assert!(
                (a - b).abs() <= 1e-10 * size,
                "point {k}: {x:?} against {y:?}"
            );
        }
    }
    // A damaged resume state is refused with the field, not a panic.
    let mut damaged = read("part.json");
    damaged["resume"]["y"] = serde_json::json!([0.1]);
    std::fs::write(dir.path().join("damaged.json"), damaged.to_string()).unwrap();
    refused(
        dir.path(),
        &[
            "continue",
            &problem,
            "--par",
            "mu",
            "--range",
            "-0.5:0.5",
            "--resume",
            "damaged.json",
            "-o",
            "d.json",
        ],
        "field 'resume': y and tangent need",
    );
    let labels = |v: &serde_json::Value| -> Vec<String> {
        v["special"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s["label"].to_string())
            .collect()
    };
    assert_eq!(labels(&full), labels(&resumed));
    assert!(
        labels(&full).iter().any(|l| l.contains("LPC1")),
        "{:?}",
        labels(&full)
    );
}

/// An equilibrium branch (two runs from the start) stopped in both runs
/// and resumed equals the uninterrupted one, every point to 1e-10
/// relative, with the same indices and labels: the file keeps each run's
/// tracer state, a run that reached its end is kept, the others are taken
/// up in order.
#[test]
fn a_resumed_equilibrium_branch_matches_the_uninterrupted_one() {
    let dir = tempfile::tempdir().unwrap();
    let problem = bundled("bautin");
    let eq = |extra: &[&str]| {
        let mut args = vec!["eq", &problem, "--par", "mu", "--range", "-0.5:0.5"];
        args.extend_from_slice(extra);
        let out = bifur(dir.path(), &args);
        assert!(out.status.success(), "{args:?}: {}", stderr(&out));
    };
    eq(&["-o", "full.json"]);
    eq(&["--max-points", "5", "-o", "part.json"]);
    eq(&["--resume", "part.json", "-o", "resumed.json"]);
    let read = |name: &str| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(dir.path().join(name)).unwrap()).unwrap()
    };
    let (full, part, resumed) = (read("full.json"), read("part.json"), read("resumed.json"));
    let points = |v: &serde_json::Value| v["points"].as_array().unwrap().clone();
    assert!(points(&part).len() < 10 && points(&full).len() > 15);
    assert_eq!(points(&full).len(), points(&resumed).len());
    let close = |x: f64, y: f64| (x - y).abs() <= 1e-10 * x.abs().max(y.abs()).max(1e-300);
    for (p, q) in points(&full).iter().zip(&points(&resumed)) {
        assert_eq!((&p["index"], &p["run"]), (&q["index"], &q["run"]));
        assert!(close(
            p["par"].as_f64().unwrap(),
            q["par"].as_f64().unwrap()
        ));
        for (x, y) in p["state"]
            .as_array()
            .unwrap()
            .iter()
            .zip(q["state"].as_array().unwrap())
        {
            assert!(close(x.as_f64().unwrap(), y.as_f64().unwrap()), "{p} / {q}");
        }
    }
    let labels = |v: &serde_json::Value| -> Vec<(String, u64)> {
        v["special"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| {
                (
                    s["label"].as_str().unwrap().to_string(),
                    s["index"].as_u64().unwrap(),
                )
            })
            .collect()
    };
    assert_eq!(labels(&full), labels(&resumed));
    assert_eq!(full["stop_reason"], resumed["stop_reason"]);
    // A periodic --resume of it is refused by kind; a damaged state by field.
    let range = ["--par", "mu", "--range", "-0.5:0.5"];
    let continued = [
        &["continue", &problem][..],
        &range,
        &["--resume", "part.json"],
    ]
    .concat();
    refused(dir.path(), &continued, "--resume takes a Periodic branch");
    let mut damaged = part.clone();
    damaged["resume"][0]["tangent"] = serde_json::json!([1.0]);
    std::fs::write(dir.path().join("damaged.json"), damaged.to_string()).unwrap();
    let again = [&["eq", &problem][..], &range, &["--resume", "damaged.json"]].concat();
    refused(dir.path(), &again, "field 'resume[0]'");
}

/// A state that turns non-finite names the equation that produced it: here
/// only `v`'s rate, `sqrt(x - 0.5)`, fails once x falls below 0.5 (x's own
/// rate, `v`, stays finite at every finite stage).
#[test]
fn a_non_finite_state_names_its_equation() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("falls.json"),
        r#"{"format": "bifur.problem/1", "name": "falls",
            "model": {"kind": "ode", "states": ["x", "v"],
                      "equations": {"x": "-1", "v": "sqrt(x - 0.5)"}},
            "parameters": {}, "initial_state": {"x": 1.0, "v": 0.0}}"#,
    )
    .unwrap();
    let out = bifur(dir.path(), &["simulate", "falls.json", "--t-end", "2"]);
    assert_eq!(out.status.code(), Some(2));
    let message = stderr(&out);
    assert!(message.contains("non-finite"), "{message}");
    assert!(message.contains("in the equation(s) for v;"), "{message}");
}

/// A vehicle whose wheelset leaves the geometry table says so, with the
/// wheel, the coordinate and the table's range (the KERF table spans
/// ±12.01 mm): at the start (13 mm) and during a run, where a lateral kick
/// of 3 m/s throws the wheelset to the edge of the table.
#[test]
fn a_wheelset_outside_its_geometry_table_is_named_with_the_range() {
    let dir = tempfile::tempdir().unwrap();
    let problem = bundled("kerf-half-car");
    let out = bifur(
        dir.path(),
        &["simulate", &problem, "--x0", "ws.y=0.013", "--t-end", "1"],
    );
    assert_eq!(out.status.code(), Some(2));
    let message = stderr(&out);
    assert!(
        message.contains(
            "wheelset ws: the right wheel's table coordinate y = 13.000000 mm lies outside \
             the geometry table [-12.010, 12.010] mm"
        ),
        "{message}"
    );
    // All 25 rates fail together: the cause replaces the list of equations.
    assert!(!message.contains("in the equation(s)"), "{message}");
    let out = bifur(
        dir.path(),
        &[
            "simulate",
            &problem,
            "--x0",
            "ws.y_dot=3",
            "--set",
            "V=60",
            "--t-end",
            "1",
        ],
    );
    let message = stderr(&out);
    assert!(
        message.contains("mm lies outside the geometry table [-12.010, 12.010] mm"),
        "{message}"
    );
    // Newton's method for an equilibrium: the curve's quasi-static position
    // lies centimetres from rest, and the first iterate leaves the table
    // (after a millisecond of simulation, too short to settle; by default
    // `eq` simulates until Newton converges, next test).
    let curve = bundled("kerf-half-car-curve");
    refused(
        dir.path(),
        &[
            "eq",
            &curve,
            "--par",
            "V",
            "--range",
            "5:200",
            "--t-transient",
            "0.001",
        ],
        "lies outside the geometry table [-12.010, 12.010] mm",
    );
}

/// `eq` on the half car in its curve at default settings: Newton's method
/// does not converge from rest, so `eq` simulates a second at a time until
/// it does, says so, and traces the branch. Truth: the same Hopf point as
/// with the tuned options of scripts/curve_examples.sh (`--t-transient 5`,
/// default steps): HB1 at V = 40.2714 m/s. The record's eigenvalues and
/// its ω come from the same Jacobian, the one at the point: the pair on
/// the axis is the pair whose frequency the record names (the Jacobian
/// jumps at the geometry table's knots, and eigenvalues taken at Newton's
/// last iterate once named a 3.88 rad/s pair crossing where the 93.3 rad/s
/// one was on the axis).
#[test]
fn equilibria_in_a_curve_start_at_default_settings() {
    let dir = tempfile::tempdir().unwrap();
    let curve = bundled("kerf-half-car-curve");
    let out = succeed(
        dir.path(),
        &[
            "eq", &curve, "--par", "V", "--range", "5:50", "-o", "eq.json",
        ],
    );
    assert!(out.contains("after 1 s of simulation"), "{out}");
    let tuned = succeed(
        dir.path(),
        &[
            "eq",
            &curve,
            "--par",
            "V",
            "--range",
            "5:50",
            "--t-transient",
            "5",
            "-o",
            "tuned.json",
        ],
    );
    let hopf = |text: &str| -> f64 {
        let line = text.lines().find(|l| l.contains("HB1: V = ")).unwrap();
        line.split("V = ")
            .nth(1)
            .unwrap()
            .split(' ')
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    assert!((hopf(&out) - hopf(&tuned)).abs() < 1e-6, "{out}\n{tuned}");
    assert!((hopf(&out) - 40.2714).abs() < 1e-4, "{out}");
    let record = common::read(dir.path(), "eq.json");
    for special in record["special"].as_array().unwrap() {
        let omega = special["omega"].as_f64().unwrap();
        let nearest = special["eigenvalues"]
            .as_array()
            .unwrap()
            .iter()
            .map(|z| (z[0].as_f64().unwrap(), z[1].as_f64().unwrap()))
            .min_by(|a, b| a.0.abs().total_cmp(&b.0.abs()))
            .unwrap();
        // The locator's tolerance leaves the real part at 1e-6 of ω.
        assert!(nearest.0.abs() < 1e-6 * omega, "{special}");
        assert!((nearest.1.abs() - omega).abs() < 1e-9 * omega, "{special}");
    }
}

/// `eq` at a parameter value with no equilibrium starts the branch where
/// the range has one. x' = p − x² has equilibria x = ±√p for p ≥ 0 only;
/// at the problem's p = −1 Newton fails and the simulation from x = 1 runs
/// off to −∞, so `eq` tries the range's quarter points nearest −1 first
/// and starts at p = 0.5 (at −0.5 none exists; at 0 Newton meets the fold's
/// singular Jacobian). Truth: the fold (LP) at p = 0 to the locator's 1e-8,
/// both halves of the parabola covered to p = 1.
#[test]
fn equilibria_start_where_the_range_has_one() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("fold.json"),
        r#"{"format": "bifur.problem/1", "name": "fold",
            "model": {"kind": "ode", "states": ["x"], "equations": {"x": "p - x^2"}},
            "parameters": {"p": -1}, "initial_state": {"x": 1}}"#,
    )
    .unwrap();
    let eq = ["eq", "fold.json", "--par", "p", "--range", "-1:1"];
    let with = |extra: &[&'static str]| [&eq[..], extra].concat();
    let out = succeed(dir.path(), &with(&["-o", "eq.json"]));
    assert!(
        out.contains("no equilibrium found at p = -1") && out.contains("starts at p = 0.5"),
        "{out}"
    );
    let branch = common::read(dir.path(), "eq.json");
    let fold = branch["special"][0]["par"].as_f64().unwrap();
    assert_eq!(branch["special"][0]["type"], "LP");
    assert!(fold.abs() < 1e-8, "{fold}");
    let states: Vec<f64> = branch["points"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| (p["par"].as_f64().unwrap() - 1.0).abs() < 1e-6)
        .map(|p| p["state"][0].as_f64().unwrap())
        .collect();
    assert!(states.iter().any(|x| (x - 1.0).abs() < 1e-8), "{states:?}");
    assert!(states.iter().any(|x| (x + 1.0).abs() < 1e-8), "{states:?}");
    // With one direction the branch has to start at the problem's value:
    // the error says why.
    let out = bifur(dir.path(), &with(&["--direction", "up", "-o", "up.json"]));
    assert!(!out.status.success());
    assert!(stderr(&out).contains("no equilibrium near the initial state at p = -1"));
}

/// A series written one row per step (no --dt) stops at the size limit
/// with what to do, keeps its whole rows, and runs on with --force; a stiff
/// problem says so and why. The limit (1 GiB) is lowered to 100 kB here
/// through BIFUR_SERIES_LIMIT_GIB; x' = −1000 (x − cos t) at rtol 1e-6 takes
/// about 175 steps per second of t, all bounded by stability.
#[test]
fn a_per_step_series_stops_at_its_size_limit_and_a_stiff_problem_says_so() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("stiff.json"),
        r#"{"format": "bifur.problem/1", "name": "stiff",
            "model": {"kind": "ode", "states": ["x"],
                      "equations": {"x": "-lambda*(x - cos(t))"}},
            "parameters": {"lambda": 1000}, "initial_state": {"x": 0}}"#,
    )
    .unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec![
            "simulate",
            "stiff.json",
            "--t-end",
            "20",
            "--rtol",
            "1e-6",
            "--atol",
            "1e-9",
            "-o",
            "x.csv",
        ];
        args.extend_from_slice(extra);
        std::process::Command::new(env!("CARGO_BIN_EXE_bifur"))
            .args(&args)
            .current_dir(dir.path())
            .env("BIFUR_SERIES_LIMIT_GIB", "1e-4")
            .output()
            .unwrap()
    };
    let out = run(&["--method", "dop853"]);
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    let message = stderr(&out);
    assert!(
        message.contains("the series reached the limit of 0.0001 GiB"),
        "{message}"
    );
    assert!(message.contains("--dt"), "{message}");
    let text = std::fs::read_to_string(dir.path().join("x.csv")).unwrap();
    let rows: Vec<&str> = text.lines().skip(1).collect();
    assert!(rows.len() > 1000, "{} rows", rows.len());
    assert!(rows.iter().all(|r| r.split(',').count() == 2), "cut row");
    let out = run(&["--force", "--method", "dop853"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let message = stderr(&out);
    assert!(message.contains("the problem looks stiff"), "{message}");
    assert!(message.contains("--method rodas4"), "{message}");
    // The advice taken, and the default (auto: DOP853 until its steps are
    // bounded by stability, then RODAS, and it says so): the stiff method
    // steps by the slow solution and ends on
    // x(20) = λ (λ cos 20 + sin 20)/(λ² + 1) (the transient e^{−λt} is
    // gone) to 1e-4 (100·rtol of a unit solution).
    for method in [&["--method", "rodas4"][..], &[]] {
        let out = run(method);
        assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
        let message = stderr(&out);
        assert!(!message.contains("looks stiff"), "{message}");
        assert_eq!(
            message.contains("integrated by the stiff method"),
            method.is_empty(),
            "{message}"
        );
        check_stiff_solution(&dir.path().join("x.csv"));
    }
}

/// The last row of the stiff problem's series is its analytic value.
fn check_stiff_solution(path: &Path) {
    let text = std::fs::read_to_string(path).unwrap();
    let rows: Vec<&str> = text.lines().skip(1).collect();
    assert!(rows.len() < 2000, "{} rows", rows.len());
    let last: Vec<f64> = rows
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let lambda: f64 = 1000.0;
    let exact = lambda * (lambda * 20f64.cos() + 20f64.sin()) / (lambda * lambda + 1.0);
    assert_eq!(last[0], 20.0);
    assert!(
        (last[1] - exact).abs() < 1e-4,
        "x(20) = {} against {exact}",
        last[1]
    );
}

/// Work estimated at hours or gigabytes is refused with the estimate and
/// what to change, unless --force.
#[test]
fn work_beyond_the_limits_needs_force() {
    let dir = tempfile::tempdir().unwrap();
    let creep = |extra: &[&str]| {
        let mut args = vec![
            "creep", "--a", "0.006", "--b", "0.004", "--N", "5e4", "--xi-y", "1e-3", "--law",
            "fastsim",
        ];
        args.extend_from_slice(extra);
        bifur(dir.path(), &args)
    };
    let out = creep(&["--grid", "100000"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("1.000e10 elements per evaluation"),
        "{}",
        stderr(&out)
    );
    assert!(creep(&["--grid", "1001", "--force"]).status.success());

    let lorenz = bundled("lorenz");
    let out = bifur(
        dir.path(),
        &[
            "simulate", &lorenz, "--t-end", "1000", "--dt", "1e-9", "-o", "x.csv",
        ],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("1.000e12 rows"), "{}", stderr(&out));
    assert!(!dir.path().join("x.csv").exists() && !dir.path().join("x.partial.csv").exists());

    let out = bifur(
        dir.path(),
        &[
            "continue",
            &lorenz,
            "--par",
            "r",
            "--range",
            "20:30",
            "--from-simulation",
            "--at",
            "r=25",
            "--shooting",
            "multiple",
            "--segments",
            "20000",
        ],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("the Newton matrix of 20000 segments"),
        "{}",
        stderr(&out)
    );
}

/// Values a model cannot take are refused by name: a non-finite number
/// option, a negative duration, a speed that is not positive in --set; and
/// a continuation through V = 0 stops at the boundary with the reason.
#[test]
fn values_outside_their_domain_are_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let wheelset = bundled("wheelset-conical");
    let out = bifur(
        dir.path(),
        &[
            "creep", "--a", "0.006", "--b", "0.004", "--N", "5e4", "--xi-y", "nan",
        ],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("--xi-y") && stderr(&out).contains("nan is not a finite number"),
        "{}",
        stderr(&out)
    );
    let out = bifur(
        dir.path(),
        &[
            "eq",
            &wheelset,
            "--par",
            "V",
            "--range",
            "1:200",
            "--t-transient=-1",
        ],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("-1 s is negative"),
        "{}",
        stderr(&out)
    );
    let out = bifur(
        dir.path(),
        &["simulate", &wheelset, "--set", "V=-10", "--t-end", "1"],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("the speed V = -10 m/s is not positive"),
        "{}",
        stderr(&out)
    );
    let out = bifur(
        dir.path(),
        &[
            "eq", &wheelset, "--par", "V", "--range", "-50:150", "-o", "eq.json",
        ],
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("the boundary of the model's domain: beyond it the speed V = -"),
        "{stdout}"
    );
    let branch: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("eq.json")).unwrap())
            .unwrap();
    let lowest = branch["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["par"].as_f64().unwrap())
        .fold(f64::INFINITY, f64::min);
    assert!(lowest > 0.0 && lowest < 1e-3, "{lowest}");
}

#[test]
fn an_interrupted_critical_run_says_so_instead_of_claiming_every_value() {
    // Interrupted, each orbit branch stops after its current point, and
    // the values computed from those parts are written: the file must say
    // "interrupted" and not complete (before: "all values computed",
    // complete, exit 0), and exit 3.
    let dir = tempfile::tempdir().unwrap();
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_bifur"))
        .current_dir(dir.path())
        .args([
            "critical",
            &common::bundled("wheelset-conical"),
            "--par",
            "V",
            "--range",
            "5:150",
            "--par2",
            "k_x",
            "--range2",
            "5e5:2e6",
            "--steps",
            "400",
            "-o",
            "critical.json",
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    common::terminate(&child);
    let out = child.wait_with_output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(3),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let file = common::read(dir.path(), "critical.json");
    assert_eq!(file["complete"], false);
    assert_eq!(file["stop_reason"], "interrupted");
}
