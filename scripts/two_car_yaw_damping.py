#!/usr/bin/env python3
"""The two-car train's linear critical speeds against the KERF bogie's yaw
damping at c_steering = 750 kN/m (thesis fig. 8.19, its linear half): `bifur
eq` at the nominal damping, then `bifur fold2` of the KERF bogie's Hopf
point (the one whose mode moves the KERF bogie most) over yaw_damping
0.1-2 (10 % to 200 % of nominal), at default steps. The two-axle bogies'
Hopf points do not depend on the KERF's yaw dampers; the table lists the
lowest one beside the KERF's. Writes results/two-car-hopf-vs-yaw-damping.*
(json, png, txt). The nonlinear half of fig. 8.19 (the fold curve) is not
computed here.

Needs target/release/bifur (cargo build --release). Run from the
repository root: python3 scripts/two_car_yaw_damping.py (about a minute).
"""
import json, os, subprocess, tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIFUR = os.path.join(ROOT, "target", "release", "bifur")
PROBLEM = os.path.join(ROOT, "problems", "two-car-test-vehicle.json")
OUT = os.path.join(ROOT, "results", "two-car-hopf-vs-yaw-damping")
STEERING = "c_steering=7.5e5"


def run(*args):
    return subprocess.run([BIFUR, *args], check=True, capture_output=True, text=True).stdout


def mode(special):
    shares = sorted(special.get("mode_shares", {}).items(), key=lambda kv: -kv[1])[:3]
    return ", ".join(f"{name} {100 * share:.0f} %" for name, share in shares)


def main():
    with tempfile.TemporaryDirectory() as directory:
        eq = os.path.join(directory, "eq.json")
        run("eq", PROBLEM, "--par", "V", "--range", "5:150", "--set", STEERING, "-o", eq)
        special = json.load(open(eq))["special"]
        hopf = [s for s in special if s["type"] == "HB"]
        # The KERF bogie's onset: the lowest Hopf point whose mode is mostly
        # the KERF frame and its wheelset.
        def kerf_share(s):
            shares = s.get("mode_shares", {})
            return shares.get("kerf", 0.0) + shares.get("ws1", 0.0)
        kerf = min((s for s in hopf if kerf_share(s) > 0.5), key=lambda s: s["par"])
        lowest = min(hopf, key=lambda s: s["par"])
        run("fold2", PROBLEM, "--set", STEERING, "--from", eq, "--point", kerf["label"],
            "--par", "V", "--range", "5:200", "--par2", "yaw_damping", "--range2", "0.1:2",
            "-o", OUT + ".json")
    run("plot", OUT + ".json", "-o", OUT + ".png", "--title",
        "two-car train, 750 kN/m: the KERF bogie's linear critical speed against yaw damping")
    curve = json.load(open(OUT + ".json"))["points"]
    lines = ["# two-car train, UIC60 1:40, c_steering 750 kN/m: Hopf points against the",
             "# KERF bogie's yaw damping (fraction of nominal); written by",
             "# scripts/two_car_yaw_damping.py",
             f"# the lowest Hopf point ({lowest['label']}, mode {mode(lowest)}) "
             f"stays at {lowest['par']:.4f} m/s: it does not involve the KERF bogie",
             f"# the KERF bogie's Hopf point followed: {kerf['label']} at nominal damping "
             f"({kerf['par']:.4f} m/s, mode {mode(kerf)})",
             "| yaw damping | KERF Hopf point V [m/s] | omega [rad/s] |", "|---|---|---|"]
    points = sorted((p["par"][1], p["par"][0], p["omega"]) for p in curve)
    for target in [0.1, 0.2, 0.3, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0]:
        d, v, w = min(points, key=lambda p: abs(p[0] - target))
        lines.append(f"| {d:.3f} | {v:.3f} | {w:.2f} |")
    text = "\n".join(lines) + "\n"
    print(text, end="")
    with open(OUT + ".txt", "w") as f:
        f.write(text)


if __name__ == "__main__":
    main()
