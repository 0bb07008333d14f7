#!/usr/bin/env python3
"""Dense against Newton-Picard shooting on the Bautin mean-field ring of
scripts/bench_vs_auto.py (HB -> LPC -> mu = 0.5), for N oscillators
(n = 2N states). Prints the best of REPEATS wall times (the run's own
`stats.seconds`, equilibria excluded), the integration steps, the fold each
method found and the size of the dominant subspace at the last orbit.

Needs target/release/bifur (cargo build --release). Run from the
repository root:
    python3 scripts/bench_newton_picard.py [N ...]     (default 8 16 32 64)
"""
import json, os, subprocess, sys, tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "scripts"))
from bench_vs_auto import BIFUR, problem_json  # noqa: E402

REPEATS = 3


def run(directory, problem, method):
    best = None
    for _ in range(REPEATS):
        out = os.path.join(directory, f"po-{method}.json")
        subprocess.run([BIFUR, "continue", problem, "--par", "mu", "--range", "-0.5:0.5",
                        "--from", os.path.join(directory, "eq.json"), "--point", "HB1",
                        "-o", out, "--method", method], check=True, capture_output=True)
        branch = json.load(open(out))
        if best is None or branch["stats"]["seconds"] < best["stats"]["seconds"]:
            best = branch
    return best


def main():
    sizes = [int(a) for a in sys.argv[1:]] or [8, 16, 32, 64]
    print("| N | n | dense [s] | Newton-Picard [s] | ratio | steps dense / NP | LPC dense | LPC NP | p |")
    print("|---|---|---|---|---|---|---|---|---|")
    for n_osc in sizes:
        with tempfile.TemporaryDirectory() as directory:
            problem = os.path.join(directory, "ring.json")
            json.dump(problem_json(n_osc, False), open(problem, "w"))
            subprocess.run([BIFUR, "eq", problem, "--par", "mu", "--range", "-0.5:0.5",
                            "-o", os.path.join(directory, "eq.json")], check=True,
                           capture_output=True)
            dense = run(directory, problem, "dense")
            reduced = run(directory, problem, "newton-picard")
            fold = lambda b: next(s["par"] for s in b["special"] if s["label"] == "LPC1")
            seconds = lambda b: b["stats"]["seconds"]
            steps = lambda b: b["stats"]["integration"]["steps"]
            print(f"| {n_osc} | {2 * n_osc} | {seconds(dense):.2f} | {seconds(reduced):.2f} | "
                  f"{seconds(dense) / seconds(reduced):.2f} | {steps(dense)} / {steps(reduced)} | "
                  f"{fold(dense):.14f} | {fold(reduced):.14f} | "
                  f"{len(reduced['points'][-1]['multipliers'])} |")


if __name__ == "__main__":
    main()
