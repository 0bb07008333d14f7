#!/usr/bin/env python3
"""Compare two output directories of scripts/output_regression.sh.

JSON files are compared after removing what legitimately differs between
two builds of bifur: the version string and wall-clock timings (any key
named "seconds", ending in "_seconds" or in "_per_second"). Other files
(CSV, SVG, the captured stdout with its timing lines removed) must match
byte for byte. Prints one line per file and exits 1 if any differs.
"""
import json
import re
import sys
from pathlib import Path

TIMING = re.compile(r"(^|_)seconds$|_per_second$")
# The parallel tools (sweep, eigmap, transient, critical) write their rows
# in completion order.
UNORDERED = ("sweep", "eig", "map", "ws-critical")
# Plots drawn from such files (their point order follows the rows).
ORDER_DEPENDENT = ("fig.svg", "map.svg")


def scrub(value, root):
    """The record without version and timings, its output directory `root`
    written as <out> (it appears in recorded command lines)."""
    if isinstance(value, dict):
        return {
            k: scrub(v, root)
            for k, v in value.items()
            if k != "version" and not TIMING.search(k)
        }
    if isinstance(value, list):
        return [scrub(v, root) for v in value]
    if isinstance(value, str):
        return value.replace(root, "<out>")
    return value


def rows_sorted(value):
    """Lists of records sorted, for files whose row order is not defined."""
    if isinstance(value, dict):
        return {k: rows_sorted(v) for k, v in value.items()}
    if isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
        return sorted((rows_sorted(v) for v in value), key=lambda v: json.dumps(v, sort_keys=True))
    return value


def stdout_lines(path, root):
    # Timings printed by the CLI ("in 1.2 s", "1.2 s per point") vary.
    text = path.read_text(errors="replace").replace(root, "<out>")
    return [re.sub(r"\d+(\.\d+)? ?(s|ms|µs|cells/s)\b", "<time>", line) for line in text.splitlines()]


def main():
    old, new = Path(sys.argv[1]), Path(sys.argv[2])
    differ = 0
    names = sorted({p.name for p in old.iterdir()} | {p.name for p in new.iterdir()})
    for name in names:
        a, b = old / name, new / name
        if name == "bifur":
            continue
        if not a.exists() or not b.exists():
            print(f"MISSING {name}: only in {'new' if b.exists() else 'old'}")
            differ += 1
            continue
        if name in ORDER_DEPENDENT:
            print(f"skipped {name} (drawn from rows in completion order)")
            continue
        if name.endswith(".json"):
            left = scrub(json.loads(a.read_text()), str(old))
            right = scrub(json.loads(b.read_text()), str(new))
            if name.startswith(UNORDERED):
                left, right = rows_sorted(left), rows_sorted(right)
            # Key order matters too (files are compared as written).
            same = json.dumps(left) == json.dumps(right)
        elif name == "stdout.txt":
            same = stdout_lines(a, str(old)) == stdout_lines(b, str(new))
        else:
            same = a.read_bytes().replace(str(old).encode(), b"<out>") == b.read_bytes().replace(
                str(new).encode(), b"<out>"
            )
        print(("same    " if same else "DIFFERS ") + name)
        differ += not same
    print(f"{differ} of {len(names) - 1} files differ")
    sys.exit(1 if differ else 0)


if __name__ == "__main__":
    main()
