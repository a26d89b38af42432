#!/usr/bin/env python3
"""The clearance table of one formation_sim output folder, as Markdown.

usage: clearance_table.py RESULTS_DIR [--out FILE]

Reads RESULTS_DIR/clearance.csv (INTERFACES.md "Clearance to the scene") and prints one row per
controller and one column per box: the smallest clearance (m) of any of the controller's UAVs to
that box over the run, the UAV and the time it was reached. A negative clearance is a
penetration (the vehicle's sphere inside the box by that much). A last column lists, per UAV,
the boxes its clearance reached 0 or less, each with its t_min: with scene.solid: true that is
the box the UAV touched and the time of the contact (its run ended there); with open boxes the
deepest point of each pass through a box.
Standard library only. Exit 0 done, 2 bad input (one line on stderr), 1 a write error.
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import formation_py  # noqa: E402
from formation_py import InputError  # noqa: E402

PROG = "clearance_table.py"
COLUMNS = ["controller", "uav", "box", "min_clearance", "t_min"]


def read(path):
    """The rows of clearance.csv, one at a time (none kept): dicts of controller, uav (int), box,
    min_clearance and t_min (floats, or both None for a box no sample reached)."""
    seen = False
    for line, r in formation_py.read_csv(path, COLUMNS):
        try:
            r["uav"] = int(r["uav"])
            for c in ("min_clearance", "t_min"):
                r[c] = float(r[c]) if r[c] else None
        except ValueError:
            raise InputError(f"{path}:{line}: a number is not a number")
        if (r["min_clearance"] is None) != (r["t_min"] is None):
            raise InputError(f"{path}:{line}: min_clearance and t_min must be both given or both empty")
        seen = True
        yield r
    if not seen:
        raise InputError(f"{path}: no rows")


def table(rows):
    """The Markdown table of the clearance rows `rows` (an iterable, read once, in one pass; what
    is kept is one cell per controller and box and the boxes each UAV touched) and the counts
    (controllers, boxes)."""
    boxes, ctrls = {}, {}  # first appearance order (dicts keep it)
    best = {}  # (controller, box) -> (min_clearance, t_min, uav)
    touched = {}  # controller -> uav -> [(t_min, order, box)]
    order = 0
    for r in rows:
        boxes.setdefault(r["box"], None)
        ctrls.setdefault(r["controller"], None)
        if r["min_clearance"] is None:
            continue
        c, b, u = r["controller"], r["box"], r["uav"]
        key = (r["min_clearance"], r["t_min"])
        if (c, b) not in best or key < best[(c, b)][:2]:
            best[(c, b)] = (r["min_clearance"], r["t_min"], u)
        touched.setdefault(c, {}).setdefault(u, [])
        if r["min_clearance"] <= 0:
            touched[c][u].append((r["t_min"], order, b))
        order += 1
    head = ["controller"] + list(boxes) + ["clearance <= 0 (UAV: box t_min)"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for c in ctrls:
        cells = [c]
        for b in boxes:
            if (c, b) not in best:
                cells.append("-")
                continue
            m, t, u = best[(c, b)]
            cells.append(f"{m:.3f} (UAV {u}, {t:.1f} s)")
        hits = []
        for u in sorted(touched.get(c, {})):
            hit = sorted(touched[c][u])
            if hit:
                hits.append(f"{u}: " + ", ".join(f"{b} {t:.2f} s" for t, _, b in hit))
        cells.append("; ".join(hits) if hits else "none")
        lines.append("| " + " | ".join(cells) + " |")
    text = ("smallest clearance to each box over the UAVs, m (the UAV, the time it was reached); "
            "negative = penetration\n\n" + "\n".join(lines) + "\n")
    return text, len(ctrls), len(boxes)


def main():
    ap = formation_py.ArgumentParser(prog=PROG)
    ap.add_argument("results_dir")
    ap.add_argument("--out")
    a = ap.parse_args()
    try:
        text, n_ctrls, n_boxes = table(read(os.path.join(a.results_dir, "clearance.csv")))
    except InputError as e:
        formation_py.fail(PROG, e)
    formation_py.emit_text(PROG, text, a.out, f"{n_ctrls} controllers x {n_boxes} boxes")


if __name__ == "__main__":
    main()
