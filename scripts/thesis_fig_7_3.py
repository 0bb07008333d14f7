#!/usr/bin/env python3
"""The linear critical speed of the KERF half car against the lateral
stiffness of the simple moving track (thesis section 7.1.2, fig. 7.3;
figs 7.4/7.5 are the vertical stiffness, which moves nothing here). For each
stiffness, `bifur eq` over 5-300 m/s on kerf-half-car-track with the track's
lateral damping at 20 % of critical (the bundled file's choice), listing the
Hopf points with the body that moves most: the frame mode's instability
interval (HB1-HB2 on rigid track) and the wheelset's hunting mode.
Writes results/thesis-fig-7-3.txt. The nonlinear critical speeds of fig. 7.3
are not computed here (continuation per stiffness; not done yet).

Needs target/release/bifur (cargo build --release). Run from the
repository root: python3 scripts/thesis_fig_7_3.py
"""
import json, math, os, re, subprocess, tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIFUR = os.path.join(ROOT, "target", "release", "bifur")
STIFFNESSES = [1e6, 3e6, 1e7, 2.5e7, 4e7, 6e7, 1e8, 3e8, 1e9, 1e10]
TRACK_MASS = 500.0


def hopf_points(problem):
    with tempfile.TemporaryDirectory() as directory:
        out = subprocess.run([BIFUR, "eq", problem, "--par", "V", "--range", "5:300",
                              "-o", os.path.join(directory, "eq.json")],
                             check=True, capture_output=True, text=True).stdout
    found = []
    for line in out.splitlines():
        m = re.match(r"\s*(HB\d+): V = ([\d.]+) \(omega = ([\d.]+).*mode: (\w+) (\d+) %", line)
        if m:
            found.append((m.group(1), float(m.group(2)), float(m.group(3)), m.group(4), int(m.group(5))))
    return found


def main():
    base = json.load(open(os.path.join(ROOT, "problems", "kerf-half-car-track.json")))
    contact = base["model"]["contact"]
    for key in ("wheel", "rail"):
        contact[key] = os.path.join(ROOT, "problems", contact[key])
    lines = ["# KERF half car on the moving track: Hopf points against the lateral track",
             "# stiffness (vertical 100 MN/m; lateral damping 20 % of critical);",
             "# written by scripts/thesis_fig_7_3.py",
             "| lateral stiffness [MN/m] | Hopf points: V [m/s] (omega [rad/s], body moving most) |",
             "|---|---|"]
    with tempfile.TemporaryDirectory() as directory:
        for stiffness in STIFFNESSES:
            spec = json.loads(json.dumps(base))
            track = spec["model"]["track"]
            track["stiffness"]["y"] = stiffness
            track["damping"]["y"] = 0.2 * 2.0 * math.sqrt(stiffness * TRACK_MASS)
            path = os.path.join(directory, "track.json")
            with open(path, "w") as f:
                json.dump(spec, f)
            points = hopf_points(path)
            text = ", ".join(f"{label} {v:.2f} ({w:.1f}, {body} {share} %)"
                             for label, v, w, body, share in points)
            lines.append(f"| {stiffness / 1e6:g} | {text} |")
    text = "\n".join(lines) + "\n"
    print(text, end="")
    with open(os.path.join(ROOT, "results", "thesis-fig-7-3.txt"), "w") as f:
        f.write(text)


if __name__ == "__main__":
    main()
