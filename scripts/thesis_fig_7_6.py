#!/usr/bin/env python3
"""The KERF half car's linear and nonlinear critical speeds against the
coefficient of adhesion on the simple moving track (thesis section 7.1.3,
figs 7.6/7.7):
lateral track stiffness 20 and 40 MN/m (lateral damping 20 % of critical,
as the bundled file), vertical 60 MN/m, the thesis's values; our rails are
UIC60 at 1:40 (fig. 7.7's inclination; our 1:20 contact is not the
thesis's, docs/thesis.md). For each stiffness, `bifur eq` finds HB1 at
mu = 0.3 and `bifur fold2` follows it over mu in [0.05, 0.55]; `bifur
continue` takes the orbits from HB1 down to their fold LPC1 (60 orbits)
and fold2 follows that fold over mu too. With `--mark` the values at 0.1,
0.2, 0.3, 0.4, 0.5 are listed. The fold is the HB1 branch's: whether
another family's fold lies lower on this track (on rigid track the frame
mode's does, 28.99 m/s) is `bifur explore`'s question, not asked here.
Writes results/thesis-fig-7-6.txt and results/thesis-fig-7-6-*.json
(about 10 minutes).

Needs target/release/bifur (cargo build --release; or $BIFUR). Run from the
repository root: python3 scripts/thesis_fig_7_6.py
"""
import json, math, os, re, subprocess, tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIFUR = os.environ.get("BIFUR", os.path.join(ROOT, "target", "release", "bifur"))
LATERAL = [2e7, 4e7]
VERTICAL = 6e7
TRACK_MASS = 500.0
MARKS = [0.1, 0.2, 0.3, 0.4, 0.5]


def run(*args):
    return subprocess.run([BIFUR, *args], check=True, capture_output=True, text=True).stdout


def main():
    base = json.load(open(os.path.join(ROOT, "problems", "kerf-half-car-track.json")))
    contact = base["model"]["contact"]
    for key in ("wheel", "rail"):
        contact[key] = os.path.join(ROOT, "problems", contact[key])
    lines = ["# KERF half car on the moving track (vertical 60 MN/m, lateral damping",
             "# 20 % of critical, UIC60 at 1:40): the linear critical speed (HB1) and the",
             "# fold of the orbits from it (LPC1) against the coefficient of adhesion;",
             "# written by scripts/thesis_fig_7_6.py",
             "| lateral stiffness [MN/m] | point | " + " | ".join(f"mu = {m:g}" for m in MARKS)
             + " | HB1's omega at 0.3 [rad/s] |",
             "|---|---|" + "---|" * (len(MARKS) + 1)]
    with tempfile.TemporaryDirectory() as directory:
        for stiffness in LATERAL:
            spec = json.loads(json.dumps(base))
            track = spec["model"]["track"]
            track["stiffness"]["y"] = stiffness
            track["stiffness"]["z"] = VERTICAL
            track["damping"]["y"] = 0.2 * 2.0 * math.sqrt(stiffness * TRACK_MASS)
            spec["name"] = f"kerf-half-car-track-{stiffness / 1e6:g}"
            path = os.path.join(directory, "track.json")
            with open(path, "w") as f:
                json.dump(spec, f)
            eq = os.path.join(directory, "eq.json")
            out = run("eq", path, "--par", "V", "--range", "5:300", "-o", eq)
            omega = float(re.search(r"HB1: V = [\d.]+ \(omega = ([\d.]+)", out).group(1))
            tag = f"{stiffness / 1e6:g}"
            curve = os.path.join(ROOT, "results", f"thesis-fig-7-6-{tag}.json")
            run("fold2", path, "--from", eq, "--point", "HB1", "--par", "V", "--par2", "mu",
                "--range2", "0.05:0.55", "--range", "5:300",
                "--mark", ",".join(str(m) for m in MARKS), "-o", curve)
            po = os.path.join(directory, "po.json")
            run("continue", path, "--par", "V", "--range", "5:300", "--from", eq, "--point",
                "HB1", "--max-points", "60", "-o", po)
            folds = os.path.join(ROOT, "results", f"thesis-fig-7-6-{tag}-lpc.json")
            run("fold2", path, "--from", po, "--point", "LPC1", "--par", "V", "--par2", "mu",
                "--range2", "0.05:0.55", "--range", "5:300",
                "--mark", ",".join(str(m) for m in MARKS), "-o", folds)
            for name, kind in ((curve, "HB1"), (folds, "LPC1")):
                data = json.load(open(name))
                # The start (mu = 0.3) is the curve's first point, not a UZ.
                found = [(s["par"][1], s["par"][0]) for s in data["special"]
                         if s["type"] == "UZ"]
                found.append(tuple(reversed(data["points"][0]["par"])))
                value = {m: next(v for q, v in found if abs(q - m) < 1e-6) for m in MARKS}
                values = " | ".join(f"{value[m]:.2f}" for m in MARKS)
                lines.append(f"| {tag} | {kind} | {values} | {omega:.1f} |")
    text = "\n".join(lines) + "\n"
    print(text, end="")
    with open(os.path.join(ROOT, "results", "thesis-fig-7-6.txt"), "w") as f:
        f.write(text)


if __name__ == "__main__":
    main()
