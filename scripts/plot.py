#!/usr/bin/env python3
"""Plot bifur result files with matplotlib, for users who script their figures.

Reads the same files as `bifur plot` (branch, curve, sweep, poincare, map,
series, lyapunov; formats in docs/formats.md) and draws them the same way:
branches stable solid / unstable dashed with labelled special points, sweeps
and sections as dots, maps as heat maps. Several files overlay.

    python3 scripts/plot.py eq.json po.json sweep.json -o fig.png [--x X] [--y Y]

Use it as a module too: `layers(path, x=None, y=None)` returns the drawable
pieces of one file, to style as you like.
"""

import argparse
import json
import sys


def _pick(path, wanted, available, what, default=0):
    if wanted is not None:
        if wanted not in available:
            sys.exit(f"{path}: '{wanted}' is not one of its {what} ({', '.join(available)})")
        return available.index(wanted)
    if len(available) <= default:
        sys.exit(f"{path}: it has no {what} to plot")
    return default


# SI units shown as a railway engineer reads them (as `bifur plot` does).
_DISPLAY = {"m": (1e3, "mm"), "rad": (1e3, "mrad")}


def _shown(units, name, text=None):
    """(factor, axis label) of quantity `name` under a file's `units`."""
    unit = units.get(name)
    factor, shown = _DISPLAY.get(unit, (1.0, unit))
    text = name if text is None else text
    return factor, f"{text} [{shown}]" if shown else text


def _scale(out, fx, fy):
    out["lines"] = [([(a * fx, b * fy) for a, b in line], dashed) for line, dashed in out["lines"]]
    out["dots"] = [(a * fx, b * fy) for a, b in out["dots"]]
    out["markers"] = [(a * fx, b * fy, label) for a, b, label in out["markers"]]


def layers(path, x=None, y=None):
    """(kind, data, labels) of one file: kind is 'lines', 'dots', 'cells'."""
    with open(path) as f:
        d = json.load(f)
    fmt = d.get("format", "")
    units = d.get("units", {})
    out = {"lines": [], "dots": [], "markers": [], "cells": None}
    # The quantities on the axes, with the axis texts (for their units).
    axes = None
    if fmt == "bifur.branch/1":
        states = d["states"]
        k = _pick(path, y, states, "states")
        periodic = d["kind"] == "periodic"

        def value(p):
            return p["max"][states[k]] if periodic else p["state"][k]

        segment, key = [], None
        for p in d["points"]:
            new = (p["stable"], p.get("run", 0))
            if key is not None and new != key:
                out["lines"].append((segment, not key[0]))
                segment = [segment[-1]] if key[1] == new[1] else []
            segment.append((p["par"], value(p)))
            key = new
        if segment:
            out["lines"].append((segment, not key[0]))
        for s in d.get("special", []):
            out["markers"].append((s["par"], value(s), s["label"]))
        axes = ((d["parameter"], None), (states[k], f"max {states[k]}" if periodic else None))
    elif fmt == "bifur.curve/1":
        # The first parameter (the speed) against the second, as bifur plot.
        out["lines"].append(([(p["par"][1], p["par"][0]) for p in d["points"]], False))
        for s in d.get("special", []):
            out["markers"].append((s["par"][1], s["par"][0], s["label"]))
        first, second = d["parameters"]
        axes = ((second, None), (first, None))
    elif fmt == "bifur.sweep/1":
        k = _pick(path, y, d["observe"], "observed states")
        name = d["observe"][k]
        out["dots"] = [(p["par"], m) for p in d["points"] for m in p["maxima"][name]]
        axes = ((d["parameter"], None), (name, f"max {name}"))
    elif fmt == "bifur.poincare/1":
        states = d["states"]
        others = [i for i, s in enumerate(states) if s != d["section"]["state"]] or [0]
        ix = _pick(path, x, states, "states") if x else others[0]
        iy = _pick(path, y, states, "states") if y else others[min(1, len(others) - 1)]
        out["dots"] = [(p["state"][ix], p["state"][iy]) for p in d["points"]]
        axes = ((states[ix], None), (states[iy], None))
    elif fmt == "bifur.map/1":
        if d["kind"] == "transient":
            k = _pick(path, y, d["observe"], "observed states")
            name = d["observe"][k]
            factor, legend = _shown(units, name, f"max |{name}|")
            field = lambda p: factor * p["max"][name]
        else:
            field, legend = (lambda p: p["max_real"]), "max Re λ"
        px, py = d["values"]
        grid = [[float("nan")] * len(px) for _ in py]
        for p in d["points"]:
            if "error" not in p:
                grid[p["j"]][p["i"]] = field(p)
        out["cells"] = (px, py, grid, legend)
        labels = tuple(d["parameters"])
    elif fmt == "bifur.series/1":
        cols = d["columns"]
        ix = _pick(path, x, cols, "columns") if x else 0
        iy = _pick(path, y, cols, "columns", 1)
        out["lines"].append(([(r[ix], r[iy]) for r in d["rows"]], False))
        axes = ((cols[ix], None), (cols[iy], None))
    elif fmt == "bifur.lyapunov/1":
        rows = d["trace"]
        for k in range(1, len(rows[0]) if rows else 1):
            out["lines"].append(([(r[0], r[k]) for r in rows], False))
        labels = ("t", "Lyapunov exponent")
    else:
        sys.exit(f"{path}: format '{fmt}' cannot be plotted")
    if axes is not None:
        (fx, x_label), (fy, y_label) = (_shown(units, *a) for a in axes)
        _scale(out, fx, fy)
        labels = (x_label, y_label)
    return out, labels


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("files", nargs="+")
    parser.add_argument("-o", "--output", required=True)
    parser.add_argument("--x")
    parser.add_argument("--y")
    parser.add_argument("--title")
    args = parser.parse_args()

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 6))
    axis_labels = None
    for n, path in enumerate(args.files):
        out, labels = layers(path, args.x, args.y)
        axis_labels = axis_labels or labels
        colour = f"C{n}"
        first = True
        for points, dashed in out["lines"]:
            xs, ys = zip(*points) if points else ((), ())
            ax.plot(xs, ys, "--" if dashed else "-", color=colour, lw=2,
                    label=path if first else None)
            first = False
        if out["dots"]:
            xs, ys = zip(*out["dots"])
            ax.plot(xs, ys, ".", color=colour, ms=4, label=path if first else None)
        for px, py, label in out["markers"]:
            ax.plot([px], [py], "ko", ms=5)
            ax.annotate(label, (px, py), textcoords="offset points", xytext=(5, 6))
        if out["cells"]:
            px, py, grid, legend = out["cells"]
            image = ax.pcolormesh(px, py, grid, shading="nearest", cmap="viridis")
            fig.colorbar(image, ax=ax, label=legend)
    ax.set_xlabel(axis_labels[0])
    ax.set_ylabel(axis_labels[1])
    if args.title:
        ax.set_title(args.title)
    if len(args.files) > 1:
        ax.legend(loc="upper left")
    fig.tight_layout()
    fig.savefig(args.output, dpi=120)
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
