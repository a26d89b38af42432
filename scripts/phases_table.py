#!/usr/bin/env python3
"""The per-phase table of one formation_sim output folder, as Markdown.

usage: phases_table.py RESULTS_DIR [--out FILE] [--claim M]

Reads RESULTS_DIR/phases.csv (INTERFACES.md "Missions") and prints one row per controller and
one column per phase: the mean tracking error |e| over the phase and its UAVs (each UAV's
mean, averaged), and after a slash the largest |e| of any UAV in that phase, in mm. A UAV that
diverged before a phase leaves it out (a phase none of them reached shows "diverged"), and a
phase in which some UAVs diverged says how many.
With --claim M (m), a last column says whether every formation phase's mean is below M
(the paper's bridge claim: mean below 5 cm except around the change of topology).
Standard library only. Exit 0 done, 2 bad input (one line on stderr), 1 a write error.
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import formation_py  # noqa: E402
from formation_py import InputError  # noqa: E402

PROG = "phases_table.py"
COLUMNS = ["controller", "uav", "phase", "kind", "start", "end", "samples", "rmse", "mean", "max"]


def read(path):
    rows = []
    for line, r in formation_py.read_csv(path, COLUMNS):
        try:
            for c in ("start", "end"):
                r[c] = float(r[c])
            for c in ("mean", "max"):
                r[c] = float(r[c]) if r[c] else None
        except ValueError:
            raise InputError(f"{path}:{line}: a number is not a number")
        rows.append(r)
    return rows


def main():
    ap = formation_py.ArgumentParser(prog=PROG)
    ap.add_argument("results_dir")
    ap.add_argument("--out")
    ap.add_argument("--claim", type=float)
    a = ap.parse_args()
    try:
        rows = read(os.path.join(a.results_dir, "phases.csv"))
    except InputError as e:
        formation_py.fail(PROG, e)
    phases, ctrls = [], []
    for r in rows:
        key = (r["phase"], r["kind"], r["start"], r["end"])
        if key not in phases:
            phases.append(key)
        if r["controller"] not in ctrls:
            ctrls.append(r["controller"])
    head = ["controller"] + [f"{p} ({s:g}-{e:g} s)" for p, _, s, e in phases]
    if a.claim is not None:
        head.append(f"formation phases: mean < {1000 * a.claim:g} mm?")
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for c in ctrls:
        cells, ok = [c], True
        for p, kind, _, _ in phases:
            sel = [r for r in rows if r["controller"] == c and r["phase"] == p]
            means = [r["mean"] for r in sel if r["mean"] is not None]
            maxes = [r["max"] for r in sel if r["max"] is not None]
            if not means:
                cells.append("diverged")
                ok = ok and kind not in ("formation",)
                continue
            mean = sum(means) / len(means)
            full = max(int(r["samples"]) for r in rows if r["phase"] == p)
            cut = sum(1 for r in sel if int(r["samples"]) < full)
            note = f" (diverged: {cut} of {len(sel)} UAVs)" if cut else ""
            cells.append(f"{1000 * mean:.3g} / {1000 * max(maxes):.3g}{note}")
            if kind == "formation" and a.claim is not None and not mean < a.claim:
                ok = False
        if a.claim is not None:
            cells.append("yes" if ok else "no")
        lines.append("| " + " | ".join(cells) + " |")
    text = ("mean |e| / max |e| per phase, mm (mean over the UAVs of each UAV's mean; max over "
            "the UAVs)\n\n" + "\n".join(lines) + "\n")
    formation_py.emit_text(PROG, text, a.out, f"{len(ctrls)} controllers x {len(phases)} phases")


if __name__ == "__main__":
    main()
