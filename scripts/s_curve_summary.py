#!/usr/bin/env python3
"""ws1's angle of attack and lateral position through the two-car train's
S-curve (problems/two-car-test-vehicle-s-curve*.json), per phase.

    scripts/s_curve_summary.py SERIES.json...

The layout: ws1 starts 3 m before the first (right-hand) curve and runs at
V; the curvature reverses 100 m later and the track is straight again 100 m
after that. For every series (bifur.series/1 with the columns t, ws1.psi
and ws1.y) one row: the parameters set on its command line, the extreme
angles [mrad] and lateral positions [mm] while ws1 is in the first curve,
after the reversal, and after the exit, and the angle and position in the
first curve's steady part (the mean over its last 2 s).
"""
import json
import re
import sys

FIRST_CURVE, REVERSAL, EXIT = 3.0, 103.0, 203.0  # ws1's distances [m]


def main(paths):
    if not paths:
        sys.exit(__doc__)
    print("| run | first curve: psi [mrad], y [mm] | steady in it: psi, y | "
          "after the reversal: psi, y | after the exit: psi |")
    print("|---|---|---|---|---|")
    for path in paths:
        series = json.load(open(path))
        speed = series["parameters"]["V"]
        column = {c: k for k, c in enumerate(series["columns"])}
        rows = series["rows"]
        times = [FIRST_CURVE / speed, REVERSAL / speed, EXIT / speed, float("inf")]

        def between(a, b, name):
            return [r[column[name]] for r in rows if a <= r[column["t"]] < b]

        def extremes(a, b, name, scale):
            values = between(a, b, name)
            return f"{min(values) * scale:+.1f} / {max(values) * scale:+.1f}"

        steady = [sum(v) / len(v) for v in (between(times[1] - 2.0, times[1], c)
                                            for c in ("ws1.psi", "ws1.y"))]
        settings = " ".join(re.findall(r"--set (\S+)", series["command"])) or "defaults"
        print(f"| {series['problem']} {settings} "
              f"| {extremes(0, times[1], 'ws1.psi', 1e3)}, {extremes(0, times[1], 'ws1.y', 1e3)} "
              f"| {steady[0] * 1e3:+.1f}, {steady[1] * 1e3:+.2f} "
              f"| {extremes(times[1], times[2], 'ws1.psi', 1e3)}, "
              f"{extremes(times[1], times[2], 'ws1.y', 1e3)} "
              f"| {extremes(times[2], times[3], 'ws1.psi', 1e3)} |")


if __name__ == "__main__":
    main(sys.argv[1:])
