//! Issue 16: hostile input never panics or aborts. Fixed-seed mutation
//! runs over problem files, expressions, profiles, vehicle descriptions and
//! branch files, each within a time budget; every case must come back as
//! `Ok` or as an error, never as a panic (caught and counted) or an abort
//! (a stack overflow would end the test binary). The counts are printed
//! (`cargo test --release --test fuzz -- --nocapture`).

use crate::common;

use bifur::models::problem_from_text;
use bifur::rail::profile::{Profile, ProfileKind, ProfileOptions};
use bifur::util::SplitMix64;
use common::bundled;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use std::time::{Duration, Instant};

/// Pieces that make interesting damage: JSON structure, numbers at the
/// edges of f64, expression syntax, deep nesting.
const FRAGMENTS: &[&str] = &[
    "{",
    "}",
    "[",
    "]",
    ",",
    ":",
    "\"",
    "null",
    "true",
    "-",
    "1e308",
    "-1e308",
    "1e-320",
    "0",
    "NaN",
    "\"x\"",
    "\"mu\"",
    "(",
    ")",
    "^",
    "*",
    "/",
    "+",
    "sqrt(",
    "ln(",
    "min(",
    "max(a,",
    "\\u0000",
    "\u{1F600}",
    "((((((((((",
    "))))))))))",
    "1/0",
    "--",
    "e",
    ".",
    "9999999999",
];

fn below(random: &mut SplitMix64, n: usize) -> usize {
    (random.next_u64() % n.max(1) as u64) as usize
}

/// `text` with a few random edits: deleted, duplicated or replaced spans,
/// inserted fragments.
fn mutate(random: &mut SplitMix64, text: &str) -> String {
    let mut chars: Vec<char> = text.chars().collect();
    for _ in 0..1 + below(random, 4) {
        let at = below(random, chars.len() + 1);
        match below(random, 4) {
            0 => {
                let end = (at + below(random, 40)).min(chars.len());
                chars.drain(at..end);
            }
            1 => {
                let end = (at + below(random, 200)).min(chars.len());
                let copy: Vec<char> = chars[at..end].to_vec();
                let count = 1 + below(random, 50);
                for _ in 0..count {
                    chars.splice(at..at, copy.iter().copied());
                }
            }
            2 => {
                let fragment = FRAGMENTS[below(random, FRAGMENTS.len())];
                chars.splice(at..at, fragment.chars());
            }
            _ => {
                if at < chars.len() {
                    chars[at] = char::from(b' ' + below(random, 95) as u8);
                }
            }
        }
    }
    chars.into_iter().collect()
}

/// Run `case` on mutations of `seeds` for `budget`; the number of cases.
fn fuzz(name: &str, seeds: &[String], budget: Duration, case: impl Fn(&str)) -> usize {
    let mut random = SplitMix64::new(0xf022);
    let start = Instant::now();
    let mut count = 0;
    let mut panics = Vec::new();
    while start.elapsed() < budget {
        let seed = &seeds[below(&mut random, seeds.len())];
        let text = mutate(&mut random, seed);
        if catch_unwind(AssertUnwindSafe(|| case(&text))).is_err() {
            panics.push(text);
        }
        count += 1;
    }
    println!("{name}: {count} cases, {} panics", panics.len());
    assert!(
        panics.is_empty(),
        "{name}: {} of {count} cases panicked; the first:\n{}",
        panics.len(),
        panics[0]
    );
    assert!(count > 20, "{name}: only {count} cases ran");
    count
}

fn read(path: &str) -> String {
    std::fs::read_to_string(path).unwrap()
}

#[test]
fn problem_files_and_expressions() {
    let seeds: Vec<String> = ["lorenz", "bautin", "vanderpol", "torus", "brusselator"]
        .iter()
        .map(|name| read(&bundled(name)))
        .collect();
    fuzz("problem files", &seeds, Duration::from_secs(3), |text| {
        let _ = problem_from_text(text, Path::new("problems/fuzz.json"));
    });
    let expressions: Vec<String> = [
        "mu*x - y + x*(x^2 + y^2)",
        "sqrt(abs(x)) * exp(-y^2) / (1 + ln(1 + x^2))",
        "min(max(x, -1), 1) ^ 3 - sign(y) * tanh(x)",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    fuzz(
        "expressions",
        &expressions,
        Duration::from_secs(2),
        |text| {
            let _ = bifur::expr::parse::parse(text);
        },
    );
}

#[test]
fn vehicle_descriptions() {
    let seeds = vec![
        read(&bundled("wheelset-conical")),
        read(&bundled("bogie-conical")),
    ];
    fuzz(
        "vehicle descriptions",
        &seeds,
        Duration::from_secs(3),
        |text| {
            let _ = problem_from_text(text, Path::new(&bundled("wheelset-conical")));
        },
    );
}

#[test]
fn profiles() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems/profiles");
    let seeds = vec![
        read(dir.join("MBench_S1002_v3.prw").to_str().unwrap()),
        read(dir.join("MBench_UIC60_v3.prr").to_str().unwrap()),
    ];
    fuzz("profiles", &seeds, Duration::from_secs(3), |text| {
        for kind in [ProfileKind::Wheel, ProfileKind::Rail] {
            let _ = Profile::from_text(text, kind, &ProfileOptions::default());
        }
    });
}

#[test]
fn branch_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = common::bifur(
        dir.path(),
        &[
            "eq",
            &bundled("bautin"),
            "--par",
            "mu",
            "--range",
            "-0.5:0.5",
            "-o",
            "eq.json",
        ],
    );
    assert!(out.status.success());
    let seeds = vec![std::fs::read_to_string(dir.path().join("eq.json")).unwrap()];
    let path = dir.path().join("mutated.json");
    fuzz("branch files", &seeds, Duration::from_secs(2), |text| {
        std::fs::write(&path, text).unwrap();
        if let Ok(branch) = bifur::io::branch::read_branch(&path) {
            let _ = branch.special("HB1", &path);
        }
    });
}
