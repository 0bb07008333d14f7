#!/usr/bin/env bash
# Coverage-guided fuzzing of every text bifur reads (issue 16), with the
# cargo-fuzz targets in fuzz/: seeds the corpora from the bundled problems,
# profiles and a branch file, runs each target for SECONDS (default 60) and
# prints how many cases each ran. Needs a nightly toolchain and cargo-fuzz
# (`cargo install cargo-fuzz`). A crash leaves its input in
# fuzz/artifacts/TARGET/ and makes this script fail.
#
#   scripts/fuzz.sh [SECONDS]
set -euo pipefail
seconds="${1:-60}"
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root/fuzz"
mkdir -p corpus/problem_file corpus/expression corpus/profile corpus/branch_file
# The beam-track vehicle takes seconds to assemble: left out of the seeds.
for f in "$root"/problems/*.json; do
    case "$f" in *-beam.json) ;; *) cp "$f" corpus/problem_file/ ;; esac
done
cp "$root"/problems/profiles/*.pr? corpus/profile/ 2>/dev/null || true
printf '%s' 'mu*x - y + x*(x^2 + y^2)' > corpus/expression/cubic
printf '%s' 'sqrt(abs(x)) * exp(-y^2) / (1 + ln(1 + x^2))' > corpus/expression/smooth
(cd "$root" && cargo run --release --quiet -- eq bautin --par mu --range -0.5:0.5 \
    -o "$root/fuzz/corpus/branch_file/eq.json" > /dev/null)
for target in problem_file expression profile branch_file; do
    log="$(mktemp)"
    cargo +nightly fuzz build "$target" 2> "$log" || {
        tail -40 "$log"
        echo "$target: the target does not build"
        exit 1
    }
    cargo +nightly fuzz run "$target" "corpus/$target" -- \
        -max_total_time="$seconds" -timeout=60 -rss_limit_mb=4096 2> "$log" || {
        tail -40 "$log"
        echo "$target: CRASH (input in fuzz/artifacts/$target/)"
        exit 1
    }
    runs="$(grep -o 'Done [0-9]* runs' "$log" | tail -1)"
    echo "$target: ${runs:-no count} in ${seconds} s, no crash"
    rm -f "$log"
done
