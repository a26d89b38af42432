#!/usr/bin/env python3
"""The recorded flight's tracking error beside each simulated controller's, as Markdown.

usage: replay_table.py REPLAY_DIR [REPLAY_DIR ...] [--results NAME] [--out FILE]

Each REPLAY_DIR is a folder written by scripts/import_flight_log.py (recorded.csv,
scenario.yaml) with the formation_sim output of its scenario in REPLAY_DIR/NAME (default
`results`: formation_sim REPLAY_DIR/scenario.yaml --out REPLAY_DIR/results). One row per
folder: the window [settle_time, duration), and over it the mean tracking error |e| of the
logged flight (recorded.csv) and of each simulated controller (phases.csv, the phase after
settle_time: one UAV), in mm; a run that diverged shows "diverged at T s". The window and
the sample counts come from phases.csv; the recorded mean is over the log's samples in it.

It compares a simulated vehicle under a replayed measured force with a real flight: not a
flight result (the header says so). Standard library only. Exit 0 done, 2 bad input (one line
on stderr), 1 a write error.
"""

import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import formation_py  # noqa: E402
from formation_py import InputError  # noqa: E402

PROG = "replay_table.py"
PHASES = ["controller", "uav", "phase", "kind", "start", "end", "samples", "rmse", "mean", "max"]
SUMMARY = ["controller", "uav", "diverged_at"]
LABEL = "a simulated vehicle under a replayed measured force, beside a real flight; not a flight result"


def floats(path, line, r, columns):
    try:
        return [float(r[c]) for c in columns]
    except ValueError:
        raise InputError(f"{path}:{line}: a number is not a number")


def one(folder, results):
    """(label, window (start, end), recorded mean, {controller: mean or 'diverged at T s'}, order)."""
    out = os.path.join(folder, results)
    phases = list(formation_py.read_csv(os.path.join(out, "phases.csv"), PHASES))
    settled = [(line, r) for line, r in phases if r["kind"] == "formation"]
    if not settled:
        raise InputError(f"{os.path.join(out, 'phases.csv')}: no formation phase (the window after settle_time)")
    start, end = floats(os.path.join(out, "phases.csv"), settled[0][0], settled[0][1], ["start", "end"])
    diverged = {}
    for line, r in formation_py.read_csv(os.path.join(out, "summary.csv"), SUMMARY):
        if r["diverged_at"]:
            diverged[r["controller"]] = floats(os.path.join(out, "summary.csv"), line, r, ["diverged_at"])[0]
    cells, order = {}, []
    for line, r in settled:
        c = r["controller"]
        if c in cells:
            raise InputError(f"{os.path.join(out, 'phases.csv')}:{line}: {c} has more than one UAV or "
                             "formation phase; expected a replay of one UAV")
        order.append(c)
        if c in diverged:
            cells[c] = f"diverged at {diverged[c]:g} s"
        elif not r["mean"]:
            cells[c] = "no samples"
        else:
            cells[c] = floats(os.path.join(out, "phases.csv"), line, r, ["mean"])[0]
    rec_path = os.path.join(folder, "recorded.csv")
    total, n = 0.0, 0
    for line, r in formation_py.read_csv(rec_path, ["t", "norm"]):
        t, e = floats(rec_path, line, r, ["t", "norm"])
        if start - 1e-9 <= t < end - 1e-9:
            total += e
            n += 1
    if n == 0:
        raise InputError(f"{rec_path}: no sample in the window [{start:g}, {end:g}) s")
    return os.path.basename(os.path.normpath(folder)), (start, end), total / n, cells, order


def mm(x):
    """Metres as mm: 3 significant digits, whole mm from 1 m up; text as it is."""
    if not isinstance(x, float):
        return x
    return f"{1000 * x:.3g}" if abs(x) < 1 else f"{1000 * x:.0f}"


def main():
    ap = formation_py.ArgumentParser(prog=PROG)
    ap.add_argument("folders", nargs="+", metavar="REPLAY_DIR")
    ap.add_argument("--results", default="results")
    ap.add_argument("--out")
    a = ap.parse_args()
    try:
        rows = [one(f, a.results) for f in a.folders]
    except InputError as e:
        formation_py.fail(PROG, e)
    ctrls = []
    for *_, order in rows:
        for c in order:
            if c not in ctrls:
                ctrls.append(c)
    head = ["log", "window [s]", "recorded flight"] + [f"simulated {c}" for c in ctrls]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for label, (start, end), recorded, cells, _ in rows:
        lines.append("| " + " | ".join([label, f"{start:g}-{end:g}", mm(recorded)] +
                                       [mm(cells.get(c, "-")) for c in ctrls]) + " |")
    text = (f"Mean tracking error |e| in mm over each window (settle_time to the end of the log): "
            f"{LABEL}.\n\n" + "\n".join(lines) + "\n")
    formation_py.emit_text(PROG, text, a.out, f"{len(rows)} logs x {len(ctrls)} controllers")


if __name__ == "__main__":
    main()
