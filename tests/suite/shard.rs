//! `--shard K/N` and `bifur merge`: the shards, run one after another and
//! merged, give byte for byte the file of the whole run, except its timings
//! (the command line is the whole run's: `--shard` removed, `-o` the
//! merged file's).

use crate::common;
use common::{bifur, bundled, succeed, two_cycles_explore, wheelset_branches};
use std::path::Path;

/// The file's text with its timing fields blanked.
fn without_timings(dir: &Path, name: &str) -> String {
    let text = std::fs::read_to_string(dir.join(name)).unwrap();
    let mut out = String::new();
    // Blank the value after each timing key up to the next ',' or '}'.
    let mut rest = text.as_str();
    while let Some(at) = ["\"seconds\"", "\"cells_per_second\""]
        .iter()
        .filter_map(|k| rest.find(k).map(|i| (i, k.len())))
        .min()
    {
        let (start, length) = at;
        out.push_str(&rest[..start + length]);
        rest = &rest[start + length..];
        let end = rest.find([',', '}', '\n']).unwrap_or(rest.len());
        out.push_str(":T");
        rest = &rest[end..];
    }
    out.push_str(rest);
    out
}

/// Run `args` whole into `whole.json`, then as `n` shards (in reverse
/// order) and merge them into `whole.json` again; the two texts must agree.
fn shards_merge_to_the_whole_run(dir: &Path, args: &[&str], n: usize) {
    let mut whole = args.to_vec();
    whole.extend(["-o", "whole.json"]);
    succeed(dir, &whole);
    let expected = without_timings(dir, "whole.json");
    std::fs::remove_file(dir.join("whole.json")).unwrap();
    let names: Vec<String> = (1..=n).map(|k| format!("part{k}.json")).collect();
    for k in (1..=n).rev() {
        let shard = format!("{k}/{n}");
        let mut part = args.to_vec();
        part.extend(["--shard", &shard, "-o", &names[k - 1]]);
        succeed(dir, &part);
    }
    let mut merge = vec!["merge", "-o", "whole.json"];
    merge.extend(names.iter().map(String::as_str));
    succeed(dir, &merge);
    assert_eq!(
        without_timings(dir, "whole.json"),
        expected,
        "{args:?} in {n} shards"
    );
}

#[test]
fn sharded_maps_sweeps_and_critical_runs_merge_into_the_whole_runs_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let brusselator = bundled("brusselator");
    // 30 cells in 3 shards of 10; 4 in 5 (one shard empty).
    let eigmap = [
        "eigmap",
        &brusselator,
        "--par",
        "A",
        "--range",
        "0.5:2",
        "--steps",
        "4",
        "--par2",
        "B",
        "--range2",
        "1:4",
        "--steps2",
        "5",
    ];
    shards_merge_to_the_whole_run(d, &eigmap, 3);
    let small = [
        "eigmap",
        &brusselator,
        "--par",
        "A",
        "--range",
        "0.5:2",
        "--steps",
        "1",
        "--par2",
        "B",
        "--range2",
        "1:4",
        "--steps2",
        "1",
    ];
    shards_merge_to_the_whole_run(d, &small, 5);
    let transient = [
        "transient",
        &brusselator,
        "--par",
        "A",
        "--range",
        "0.8:1.2",
        "--steps",
        "2",
        "--par2",
        "B",
        "--range2",
        "1.5:2.5",
        "--steps2",
        "2",
        "--disturb",
        "x=0.1",
        "--t",
        "2",
    ];
    shards_merge_to_the_whole_run(d, &transient, 2);
    let hopf = bundled("hopf");
    // Four ramps (two starts, both ways), two shards of two.
    let sweep = [
        "sweep",
        &hopf,
        "--par",
        "mu",
        "--from",
        "-0.2",
        "--to",
        "0.2",
        "--step",
        "0.1",
        "--transient",
        "5",
        "--record",
        "7",
        "--start",
        "x=0.1",
        "--start",
        "x=0.6",
        "--both",
    ];
    shards_merge_to_the_whole_run(d, &sweep, 2);
    // Four values of the second parameter in three shards.
    let bautin = bundled("bautin");
    let critical = [
        "critical", &bautin, "--par", "mu", "--range", "-0.5:0.5", "--par2", "beta", "--range2",
        "0.6:1.2", "--steps", "3",
    ];
    shards_merge_to_the_whole_run(d, &critical, 3);
}

#[test]
fn a_sharded_sensitivity_merges_into_the_whole_ranking() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    wheelset_branches(d);
    let problem = bundled("wheelset-conical");
    let args = [
        "sensitivity",
        &problem,
        "--from",
        "po.json",
        "--point",
        "LPC1",
    ];
    shards_merge_to_the_whole_run(d, &args, 3);
}

#[test]
fn merge_refuses_what_is_not_one_whole_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let brusselator = bundled("brusselator");
    let map = |extra: &[&str], out: &str| {
        let mut args = vec![
            "transient",
            &brusselator,
            "--par",
            "A",
            "--range",
            "0.5:2",
            "--steps",
            "2",
            "--par2",
            "B",
            "--range2",
            "1:4",
            "--steps2",
            "2",
            "--disturb",
            "x=0.1",
            "-o",
            out,
        ];
        args.extend(extra);
        succeed(d, &args);
    };
    map(&["--shard", "1/2", "--t", "1"], "a.json");
    map(&["--shard", "2/2", "--t", "1"], "b.json");
    map(&["--shard", "2/2", "--t", "2"], "c.json");
    map(&["--t", "1"], "whole.json");
    let refused = |files: &[&str], expected: &str| {
        let mut args = vec!["merge", "-o", "m.json"];
        args.extend(files);
        let out = bifur(d, &args);
        assert_eq!(out.status.code(), Some(2), "{files:?}");
        let message = String::from_utf8_lossy(&out.stderr);
        assert!(message.contains(expected), "{files:?}: {message}");
        assert!(!d.join("m.json").exists());
    };
    refused(&["a.json"], "shards missing: 2/2");
    refused(&["a.json", "a.json"], "are both shard 1/2");
    refused(&["a.json", "c.json"], "differ in field 'settings'");
    refused(&["a.json", "whole.json"], "not a shard");
    succeed(d, &["merge", "-o", "m.json", "b.json", "a.json"]);
    let out = bifur(
        d,
        &[
            "eigmap",
            &brusselator,
            "--par",
            "A",
            "--range",
            "0.5:2",
            "--par2",
            "B",
            "--range2",
            "1:4",
            "--shard",
            "3/2",
        ],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("1..=N"));
}

#[test]
fn a_sharded_exploration_merges_and_traces_into_the_whole_runs_file() {
    // The two-cycles problem (two coexisting stable cycles with known
    // folds, tests/suite/explore.rs): the whole run's summary, and that of
    // `explore --cells` on the merged cells of three shards, are the same
    // text but for the command line; a shard traces nothing.
    let explore = two_cycles_explore("7");
    let run = |dir: &Path, extra: &[&str]| {
        let mut args: Vec<&str> = explore.iter().map(String::as_str).collect();
        args.extend(extra);
        succeed(dir, &args)
    };
    let without_command = |dir: &Path| -> String {
        let text = std::fs::read_to_string(dir.join("ex.json")).unwrap();
        text.lines()
            .filter(|l| !l.trim_start().starts_with("\"command\""))
            .collect::<Vec<_>>()
            .join("\n")
    };
    let whole = tempfile::tempdir().unwrap();
    run(whole.path(), &["-o", "ex.json"]);
    let sharded = tempfile::tempdir().unwrap();
    let d = sharded.path();
    for k in 1..=3 {
        let (shard, name) = (format!("{k}/3"), format!("part{k}.json"));
        let out = run(d, &["--shard", &shard, "-o", &name]);
        assert!(out.contains("join the shards with bifur merge"), "{out}");
        let part: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join(&name)).unwrap()).unwrap();
        assert_eq!(part["branches"].as_array().map(Vec::len), Some(0));
        assert_eq!(part["shard"]["items"], 14);
    }
    succeed(
        d,
        &[
            "merge",
            "-o",
            "cells.json",
            "part2.json",
            "part3.json",
            "part1.json",
        ],
    );
    run(d, &["--cells", "cells.json", "-o", "ex.json"]);
    assert_eq!(without_command(d), without_command(whole.path()));
    // Cells of another exploration, or a shard, are refused.
    let mut other_values: Vec<String> = two_cycles_explore("5");
    other_values.extend(["--cells".to_string(), "cells.json".to_string()]);
    let other = bifur(
        d,
        &other_values.iter().map(String::as_str).collect::<Vec<_>>(),
    );
    let stderr = String::from_utf8_lossy(&other.stderr);
    assert!(
        stderr.contains("field 'values'") && stderr.contains("another exploration"),
        "{stderr}"
    );
    let mut shard_as_cells: Vec<&str> = explore.iter().map(String::as_str).collect();
    shard_as_cells.extend(["--cells", "part1.json"]);
    let stderr = String::from_utf8_lossy(&bifur(d, &shard_as_cells).stderr).into_owned();
    assert!(stderr.contains("bifur merge first"), "{stderr}");
    // An interrupted shard is not merged, nor interrupted cells traced.
    for (name, key) in [("part1.json", "shard"), ("cells.json", "cells")] {
        let mut file: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join(name)).unwrap()).unwrap();
        file["complete"] = false.into();
        std::fs::write(d.join(format!("stopped-{key}.json")), file.to_string()).unwrap();
    }
    let out = bifur(
        d,
        &[
            "merge",
            "-o",
            "m.json",
            "stopped-shard.json",
            "part2.json",
            "part3.json",
        ],
    );
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        stderr.contains("was interrupted (complete: false); rerun that shard"),
        "{stderr}"
    );
    let mut stopped: Vec<&str> = explore.iter().map(String::as_str).collect();
    stopped.extend(["--cells", "stopped-cells.json"]);
    let stderr = String::from_utf8_lossy(&bifur(d, &stopped).stderr).into_owned();
    assert!(
        stderr.contains("an interrupted run (complete: false)"),
        "{stderr}"
    );
}
