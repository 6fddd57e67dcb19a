#!/usr/bin/env python3
"""Compare two output trees of `scripts/record_outputs.sh` (before/after a change).

Every number must be identical (bit for bit) except run times, dates, the command
line, the core hash and the cache keys derived from it; arrays in timeseries.npz must be equal element for element.
Exit 0 when identical, 1 with the first differences listed otherwise.
"""

import json
import math
import pathlib
import sys

import numpy as np

# Run times and provenance; "key" is a run's cache key, which hashes the compiled core
# (so it changes with every rebuild whatever the numbers do).
IGNORED = {"key", "wall_s", "wall_seconds", "sweep_s", "setup_s", "total_s", "date", "command", "core",
           "timing", "figures_s", "source", "backend"}


def diff_json(a, b, path, out):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if k in IGNORED:
                continue
            if k not in a or k not in b:
                out.append(f"{path}/{k}: only in {'after' if k in b else 'before'}")
                continue
            diff_json(a[k], b[k], f"{path}/{k}", out)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{path}: length {len(a)} vs {len(b)}")
            return
        for i, (x, y) in enumerate(zip(a, b)):
            diff_json(x, y, f"{path}[{i}]", out)
    elif isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return
    elif a != b or type(a) is not type(b):
        out.append(f"{path}: {a!r} vs {b!r}")


def main(before, after):
    before, after = pathlib.Path(before), pathlib.Path(after)
    out, compared = [], 0
    for f in sorted(before.rglob("*.json")):
        if "runs" in f.parts:  # the per-run cache: its content is in results.json
            continue
        g = after / f.relative_to(before)
        if not g.exists():
            out.append(f"{g}: missing")
            continue
        diff_json(json.loads(f.read_text()), json.loads(g.read_text()), str(f.relative_to(before)), out)
        compared += 1
    for f in sorted(before.rglob("*.npz")):
        g = after / f.relative_to(before)
        if not g.exists():
            out.append(f"{g}: missing")
            continue
        a, b = np.load(f), np.load(g)
        for k in sorted(set(a.files) | set(b.files)):
            if k not in a.files or k not in b.files:
                out.append(f"{f.name}:{k}: only in one")
            elif a[k].shape != b[k].shape or not np.array_equal(a[k], b[k], equal_nan=True):
                out.append(f"{f.relative_to(before)}:{k}: arrays differ")
        compared += 1
    for line in out[:50]:
        print(line)
    print(f"compared {compared} files: {'identical' if not out else f'{len(out)} differences'}")
    return 0 if not out else 1


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:3]))
