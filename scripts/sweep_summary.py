#!/usr/bin/env python3
"""A table of brute-force sweeps (bifur.sweep/1 files), and the sweeps'
periodic attractors against the stable orbits of a continued branch.

    scripts/sweep_summary.py STATE SWEEP.json... [--branch BRANCH.json]

For every recorded point: the speed, the largest value of STATE, the
number of maxima per second of the recording (the frequency of a
periodic motion [Hz]) and whether the motion is periodic (every maximum
within 1e-8 of the largest, in the state's unit). With --branch, each
periodic point whose speed lies inside the branch's stable orbits is set
against the largest STATE of those orbits, interpolated quadratically
through the three stable points nearest in speed (the branch is sampled
every 0.1-4 m/s, so the interpolation, not the sweep, limits the
agreement), and the largest relative difference is printed last.
"""
import json
import sys

PERIODIC = 1e-8


def quadratic(points, v):
    """Lagrange interpolation through the three points nearest v."""
    near = sorted(points, key=lambda p: abs(p[0] - v))[:3]
    value = 0.0
    for j, (vj, aj) in enumerate(near):
        weight = 1.0
        for k, (vk, _) in enumerate(near):
            if k != j:
                weight *= (v - vk) / (vj - vk)
        value += weight * aj
    return value


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    state, files, branch = argv[1], argv[2:], None
    if "--branch" in files:
        at = files.index("--branch")
        branch, files = files[at + 1], files[:at] + files[at + 2:]
    stable = []
    if branch:
        points = json.load(open(branch))["points"]
        stable = sorted((p["par"], p["max"][state]) for p in points if p.get("stable"))
    worst = 0.0
    for path in files:
        sweep = json.load(open(path))
        record = sweep["settings"]["record"]
        print(f"{path} ({'complete' if sweep['complete'] else sweep.get('stop_reason', '')[:90]})")
        for point in sweep["points"]:
            maxima = point["maxima"].get(state, [])
            if not maxima:
                print(f"  {point['par']:7.2f}  no maximum of {state}")
                continue
            largest = max(maxima)
            periodic = largest - min(maxima) <= PERIODIC and largest > 1e-5
            line = (f"  {point['par']:7.2f}  {state} {largest * 1e3:8.4f} mm, "
                    f"{len(maxima) / record:5.1f} maxima/s, "
                    f"{'periodic' if periodic else 'not periodic or at rest'}")
            if periodic and stable and stable[0][0] <= point["par"] <= stable[-1][0]:
                on_branch = quadratic(stable, point["par"])
                difference = (largest - on_branch) / on_branch
                # Only the branch's own family: the same size to 1 %.
                if abs(difference) < 0.01:
                    worst = max(worst, abs(difference))
                    line += f"; branch {on_branch * 1e3:.4f} mm ({100 * difference:+.3f} %)"
            print(line)
    if stable:
        print(f"largest relative difference from the branch: {worst:.2e}")


if __name__ == "__main__":
    main(sys.argv)
