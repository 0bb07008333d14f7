#!/usr/bin/env python3
"""The thesis's equivalent conicities (section 3.1.1: lambda_e with a lateral
displacement of 2 mm) and its table 3.2 (the two main jumps of the contact
geometry) for the bundled S1002 wheel on UIC60 rails at 1:40 and 1:20.

lambda_e here is the secant (r_l - r_r) / (2 dy) at dy = 2 mm, the thesis's
definition; beside it the slope at the centre (what a linearisation at rest
sees) and EN 15302's tan(gamma_e) at 2 and 3 mm amplitude (`bifur
conicity`). Jumps are where `bifur geometry` reports the right wheel's
contact point jumping (0.05 mm rows). Writes results/thesis-table-3-2.txt.

Needs target/release/bifur (cargo build --release). Run from the
repository root: python3 scripts/thesis_table_3_2.py
"""
import csv, os, re, subprocess, tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIFUR = os.path.join(ROOT, "target", "release", "bifur")
PROFILES = os.path.join(ROOT, "problems", "profiles")
WHEEL = os.path.join(PROFILES, "MBench_S1002_v3.prw")
RAIL = os.path.join(PROFILES, "MBench_UIC60_v3.prr")
# The bundled rail is canted 1:40 already; 1:20 turns it by the difference
# (as scripts/two_car_problem.py does).
CONFIGURATIONS = [("UIC60 at 1:40", "0"), ("UIC60 at 1:20", "0.024964")]
THESIS = {"UIC60 at 1:40": ("0.102", "5.95", "8.90"), "UIC60 at 1:20": ("0.109", "7.70", "9.15")}
PROFILE_ARGS = ["--wheel", WHEEL, "--rail", RAIL]


def geometry(directory, inclination):
    out = os.path.join(directory, "geometry.csv")
    run = subprocess.run([BIFUR, "geometry", *PROFILE_ARGS, f"--inclination={inclination}",
                          "--range", "12", "--step", "0.05", "-o", out],
                         check=True, capture_output=True, text=True)
    rows = list(csv.DictReader(open(out)))
    y = [float(r["y"]) for r in rows]
    difference = [float(r["r_l"]) - float(r["r_r"]) for r in rows]
    jumps = [float(a) for a, b in re.findall(
        r"contact point jumps on the right wheel between y = ([-\d.]+) and ([-\d.]+) mm",
        run.stdout + run.stderr)]
    return y, difference, [j for j in jumps if j > 0]


def at(y, values, target):
    k = min(range(len(y)), key=lambda i: abs(y[i] - target))
    return values[k], k


def en15302(inclination):
    run = subprocess.run([BIFUR, "conicity", *PROFILE_ARGS, f"--inclination={inclination}",
                          "--amplitude-min", "2", "--amplitude-max", "3", "--amplitude-step", "1"],
                         check=True, capture_output=True, text=True)
    values = {}
    for line in run.stdout.splitlines():
        parts = line.split()
        if len(parts) == 2 and re.match(r"^[\d.]+$", parts[0]):
            values[float(parts[0])] = float(parts[1])
    return values


def main():
    lines = ["# S1002 on UIC60 (Manchester benchmark profiles) against the thesis's",
             "# DSB82-1 wheel on UIC60 (section 3.1.1 and table 3.2); written by",
             "# scripts/thesis_table_3_2.py",
             "| track | lambda_e, 2 mm (thesis) | ours, 2 mm secant | ours, slope at centre "
             "| EN 15302 tan(gamma_e) 2 / 3 mm | jumps (thesis) [mm] | contact jumps, right wheel (ours) [mm] |",
             "|---|---|---|---|---|---|---|"]
    with tempfile.TemporaryDirectory() as directory:
        for name, inclination in CONFIGURATIONS:
            y, difference, jumps = geometry(directory, inclination)
            plus, _ = at(y, difference, 0.002)
            secant = abs(plus) / (2 * 0.002)
            _, centre = at(y, difference, 0.0)
            slope = abs(difference[centre + 1] - difference[centre - 1]) / (
                y[centre + 1] - y[centre - 1]) / 2
            cone = en15302(inclination)
            thesis = THESIS[name]
            lines.append(
                f"| {name} | {thesis[0]} | {secant:.4f} | {slope:.4f} "
                f"| {cone.get(2.0, float('nan')):.4f} / {cone.get(3.0, float('nan')):.4f} "
                f"| {thesis[1]}, {thesis[2]} | {', '.join(f'{j:.2f}' for j in jumps)} |")
    text = "\n".join(lines) + "\n"
    print(text, end="")
    with open(os.path.join(ROOT, "results", "thesis-table-3-2.txt"), "w") as f:
        f.write(text)


if __name__ == "__main__":
    main()
