#!/usr/bin/env python3
"""Summarise results/two-car-ballast.json (scripts/two_car_ballast.sh; thesis
section 8.5, figs 8.23/8.24): ws1's sink and wheel load on the hard and the
soft ballast and at the two changes, the car bodies' vertical accelerations
above the bogies, and the track's displacement at a fixed soft and a fixed
hard point as the train passes (the width of the dip under ws1). Writes
results/two-car-ballast.md and the figures results/two-car-ballast-8-23.svg
and results/two-car-ballast-8-24.svg (plain SVG, no plotting library).

Usage: python3 scripts/ballast_summary.py results/two-car-ballast.json
"""
import json
import math
import os
import sys

path = sys.argv[1]
run = json.load(open(path))
columns = run["columns"]
rows = run["rows"]
col = {name: [r[i] for r in rows] for i, name in enumerate(columns)}
t = col["t"]
problem = json.load(open(os.path.join("problems", "two-car-test-vehicle-ballast.json")))
track = problem["model"]["track"]
speed = run["parameters"]["V"] if isinstance(run["parameters"], dict) else 30.0
soft = track["vertical"]["ballast_sections"][0]
soft_from, soft_to = soft["from"], soft["to"]
x_ws = {b["name"]: b["x"] for b in problem["model"]["bodies"] if b["kind"] == "wheelset"}
start = track["start"]


def along(name, time):
    """Where wheelset `name` is along the track at `time` [m]."""
    return start + speed * time + x_ws[name]


def window(values, keep):
    return [v for v, time in zip(values, t) if keep(time)]


def mean(values):
    return sum(values) / len(values)


def stretch(name, lo, hi):
    """Times at which wheelset `name` is between lo and hi along the track."""
    return lambda time: lo <= along(name, time) < hi


settled = 0.3  # s: the train's sink into the track has died out (see the .md)
lines = ["# Two-car train over a change of ballast (thesis section 8.5)", "",
         f"From `{path}` (scripts/two_car_ballast.sh): V = {speed} m/s, ballast 200 MN/m, "
         f"20 MN/m from {soft_from} to {soft_to} m along the track.", ""]

# Fig. 8.23: ws1's sink and wheel load.
hard_before = stretch("ws1", along("ws1", settled), soft_from - 3.0)
soft_middle = stretch("ws1", soft_from + 3.0, soft_to - 3.0)
hard_after = stretch("ws1", soft_to + 3.0, soft_to + 20.0)
lines += ["## ws1 (fig. 8.23)", "",
          "| stretch | ws1.z [mm] | rail under ws1 [mm] | Q_r mean [kN] | Q_r range [kN] |",
          "|---|---|---|---|---|"]
for label, keep in [("hard, before", hard_before), ("soft", soft_middle), ("hard, after", hard_after)]:
    z = window(col["ws1.z"], keep)
    rail = window(col["ws1.rail_r_z"], keep)
    q = window(col["ws1.Q_r"], keep)
    lines.append(f"| {label} | {1e3 * mean(z):.3f} | {1e3 * mean(rail):.3f} | {mean(q) / 1e3:.2f} | "
                 f"{min(q) / 1e3:.2f} to {max(q) / 1e3:.2f} |")
lines.append("")
reference = mean(window(col["ws1.Q_r"], hard_before))
for label, at in [("onto the soft ballast", soft_from), ("back onto the hard", soft_to)]:
    near = window(col["ws1.Q_r"], stretch("ws1", at - 3.0, at + 3.0))
    swing = max(abs(q - reference) for q in near)
    lines.append(f"- ws1's wheel load within 3 m of the change {label} ({at} m): at most "
                 f"{swing / 1e3:.2f} kN from its mean on hard ballast ({reference / 1e3:.2f} kN).")
lines.append("")


def spectrum(values, dt, frequencies):
    """Power of `values` (mean removed) at each of `frequencies` [Hz] (a plain DFT)."""
    m = mean(values)
    values = [v - m for v in values]
    power = []
    for f in frequencies:
        w = 2 * math.pi * f * dt
        c = sum(v * math.cos(w * k) for k, v in enumerate(values))
        s = sum(v * math.sin(w * k) for k, v in enumerate(values))
        power.append(c * c + s * s)
    return power


# Car-body accelerations above the bogies: each sensor against the passage
# of the wheelsets under it over the two changes.
sensors = [("car1_over_kerf", ["ws1"]), ("car1_over_bogie2", ["ws2", "ws3"]),
           ("car2_over_bogie3", ["ws4", "ws5"])]
lines += ["## Car-body vertical accelerations (section 8.5)", "",
          "Dominant frequency and the share of the power between 5 and 15 Hz: a DFT over the whole "
          "run after the train has settled (t >= %.1f s), 0.25 Hz steps from 0.5 to 40 Hz." % settled, "",
          "| sensor | before the first change, max abs [m/s²] | within 0.5 s of its bogie's changes, max abs [m/s²] | dominant frequency [Hz] | power in 5-15 Hz |",
          "|---|---|---|---|---|"]
dt = t[1] - t[0]
frequencies = [0.5 + 0.25 * k for k in range(159)]
for sensor, wheelsets in sensors:
    a = col[f"{sensor}.a_z"]
    first = min((soft_from - start - x_ws[w]) / speed for w in wheelsets)
    quiet = window(a, lambda time: settled <= time < first)
    crossings = [(at - start - x_ws[w]) / speed for w in wheelsets for at in (soft_from, soft_to)]
    near = [v for v, time in zip(a, t) if any(c - 0.05 <= time <= c + 0.5 for c in crossings)]
    peak = max(abs(v) for v in near)
    # Every fourth sample (500 Hz) is enough below 40 Hz.
    power = spectrum(window(a, lambda time: time >= settled)[::4], 4 * dt, frequencies)
    dominant = frequencies[max(range(len(power)), key=power.__getitem__)]
    band = sum(p for f, p in zip(frequencies, power) if 5.0 <= f <= 15.0) / sum(power)
    quiet_text = f"{max(abs(v) for v in quiet):.4f}" if quiet else "-"
    lines.append(f"| {sensor} | {quiet_text} | {peak:.4f} | {dominant:.2f} | {100 * band:.1f} % |")
lines.append("")

# Fig. 8.24: the track at the two probes.
lines += ["## The track at a fixed point (fig. 8.24)", "",
          "| probe | peak under ws1 [mm] | dip under ws1: time [s] | length [m] | largest under any axle [mm] |",
          "|---|---|---|---|---|"]
probes = {p["name"]: p["x"] for p in track["probes"]}
for name, x in probes.items():
    z = col[f"{name}.rail_r_z"]
    passing = (x - start - x_ws["ws1"]) / speed
    # The dip: the interval around ws1's passage where the rail is below its
    # rest position (z down positive), between the zero crossings.
    k = min(range(len(t)), key=lambda i: abs(t[i] - passing))
    peak = max(z[max(0, k - 40):k + 40])
    lo = k
    while lo > 0 and z[lo] > 0.0:
        lo -= 1
    hi = k
    while hi < len(z) - 1 and z[hi] > 0.0:
        hi += 1
    width = t[hi] - t[lo]
    lines.append(f"| {name} ({x} m, {'soft' if soft_from <= x < soft_to else 'hard'}) | {1e3 * peak:.3f} | "
                 f"{width:.3f} | {width * speed:.2f} | {1e3 * max(z):.3f} |")
lines.append("")
lines.append("Thesis (section 8.5): ws1 sinks 0.5 mm on the hard and 1.9 mm on the soft track; its "
             "vertical contact force varies up to 4 kN at the change; car body above the single-axle "
             "bogie at most 0.14 m/s², above the two-axle bogie 0.1 m/s², around 10 Hz; the track is "
             "disturbed 0.106 s (3.18 m) on the hard and 0.175 s (5.25 m) on the soft ballast as the "
             "single-axle bogie passes.")
out = os.path.splitext(path)[0]
with open(out + ".md", "w") as f:
    f.write("\n".join(lines) + "\n")
print("\n".join(lines))


def svg(file, series, x_label, y_label, title):
    """A line plot of `series` [(label, xs, ys, colour)] as SVG."""
    width, height, left, bottom, top, right = 900, 500, 80, 60, 40, 20
    xs = [x for _, sx, _, _ in series for x in sx]
    ys = [y for _, _, sy, _ in series for y in sy]
    x0, x1, y0, y1 = min(xs), max(xs), min(ys), max(ys)
    pad = 0.05 * (y1 - y0 or 1.0)
    y0, y1 = y0 - pad, y1 + pad
    px = lambda x: left + (x - x0) / (x1 - x0) * (width - left - right)
    py = lambda y: height - bottom - (y - y0) / (y1 - y0) * (height - bottom - top)
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
             f'font-family="sans-serif" font-size="13">',
             f'<rect width="{width}" height="{height}" fill="white"/>',
             f'<text x="{width / 2}" y="24" text-anchor="middle" font-size="15">{title}</text>',
             f'<rect x="{left}" y="{top}" width="{width - left - right}" height="{height - top - bottom}" '
             'fill="none" stroke="black"/>']
    for k in range(6):
        xv = x0 + k * (x1 - x0) / 5
        yv = y0 + k * (y1 - y0) / 5
        parts.append(f'<text x="{px(xv):.1f}" y="{height - bottom + 18}" text-anchor="middle">{xv:.3g}</text>')
        parts.append(f'<text x="{left - 6}" y="{py(yv) + 4:.1f}" text-anchor="end">{yv:.3g}</text>')
    parts.append(f'<text x="{width / 2}" y="{height - 15}" text-anchor="middle">{x_label}</text>')
    parts.append(f'<text x="18" y="{height / 2}" text-anchor="middle" '
                 f'transform="rotate(-90 18 {height / 2})">{y_label}</text>')
    for n, (label, sx, sy, colour) in enumerate(series):
        points = " ".join(f"{px(x):.1f},{py(y):.1f}" for x, y in zip(sx, sy))
        parts.append(f'<polyline points="{points}" fill="none" stroke="{colour}" stroke-width="1.2"/>')
        parts.append(f'<text x="{width - right - 10}" y="{top + 18 + 16 * n}" text-anchor="end" '
                     f'fill="{colour}">{label}</text>')
    parts.append("</svg>")
    with open(file, "w") as f:
        f.write("\n".join(parts) + "\n")


settled_rows = [k for k, time in enumerate(t) if time >= settled]
distance = [along("ws1", t[k]) for k in settled_rows]
svg(out + "-8-23.svg", [("ws1, right wheel", distance, [col["ws1.Q_r"][k] / 1e3 for k in settled_rows], "black")],
    "ws1 along the track [m] (soft ballast %g-%g m)" % (soft_from, soft_to), "vertical wheel force Q [kN]",
    "Fig. 8.23: the vertical contact force over the change of ballast")
svg(out + "-8-24.svg",
    [(f"{name} ({x} m)", t, [1e3 * v for v in col[f'{name}.rail_r_z']], colour)
     for (name, x), colour in zip(probes.items(), ["black", "#c0392b"])],
    "t [s]", "rail displacement, down [mm]",
    "Fig. 8.24: the track at a soft and a hard point as the train passes")
print("wrote", out + ".md", out + "-8-23.svg", out + "-8-24.svg")
