#!/usr/bin/env python3
"""Tracking and shape error after an event (a fault, a loss) in one formation_sim output folder,
as Markdown.

usage: shape_table.py RESULTS_DIR --from T [--threshold M] [--hold H] [--out FILE]

Reads RESULTS_DIR/errors.csv (the CSV traces: run formation_sim without --format npy),
summary.csv and formation.csv (written for a scenario with a network, coupling or faults;
without it no UAV was lost), and prints one row per controller over the
samples at t >= T of the UAVs still flying at the end (formation.csv's lost_at empty):
  - tracking: the RMS and the largest |e| (the UAV's position against its reference, the
    virtual leader's exact state plus its slot's offset), mm;
  - shape: at each sample, the RMS over the pairs (i, j) of those UAVs of |e_j - e_i|, which is
    |(p_j - p_i) - (Delta_j - Delta_i)|, their relative position against the desired one (the
    leader's own state cancels); its RMS over the samples and its largest value, mm;
  - re-formed after: the time from T to the first sample from which the shape error stays below
    --threshold M (m, default 0.1) for --hold H seconds (default: to the end of the run; a
    window that the run's end cuts short counts to the end), "no" when there is no such sample;
  - diverged: the UAVs that diverged (summary.csv's diverged_at), with the time.
Standard library only. Exit 0 done, 2 bad input (one line on stderr), 1 a write error.
"""

import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import formation_py  # noqa: E402
from formation_py import InputError  # noqa: E402

PROG = "shape_table.py"


def number(path, line, text):
    try:
        return float(text)
    except ValueError:
        raise InputError(f"{path}:{line}: expected a number, got '{formation_py.printable(text)}'")


def read(folder):
    """{controller: {uav: [(t, ex, ey, ez)]}}, {controller: {uav: diverged_at or None}},
    {controller: set of UAVs lost}, in the files' order."""
    errors = {}
    path = os.path.join(folder, "errors.csv")
    for line, r in formation_py.read_csv(path, ["controller", "uav", "t", "ex", "ey", "ez"]):
        errors.setdefault(r["controller"], {}).setdefault(r["uav"], []).append(
            tuple(number(path, line, r[c]) for c in ("t", "ex", "ey", "ez")))
    diverged = {}
    path = os.path.join(folder, "summary.csv")
    for line, r in formation_py.read_csv(path, ["controller", "uav", "diverged_at"]):
        diverged.setdefault(r["controller"], {})[r["uav"]] = number(path, line, r["diverged_at"]) if r["diverged_at"] else None
    lost = {}
    path = os.path.join(folder, "formation.csv")
    for _, r in (formation_py.read_csv(path, ["controller", "uav", "lost_at"]) if os.path.exists(path) else []):
        lost.setdefault(r["controller"], set())
        if r["lost_at"]:
            lost[r["controller"]].add(r["uav"])
    if not errors:
        raise InputError(f"{os.path.join(folder, 'errors.csv')}: no samples")
    return errors, diverged, lost


def reformed(shape, threshold, hold, start):
    """The time from `start` to the first sample of `shape` ([(t, error)]) from which the error
    stays below `threshold` for `hold` seconds (or to the end), as text; "no" when none."""
    n = len(shape)
    below_until = [None] * n  # the index past the run of samples below the threshold from k
    end = n
    for k in range(n - 1, -1, -1):
        if not shape[k][1] < threshold:
            end = k
        below_until[k] = end
    for k in range(n):
        stop = below_until[k]
        if stop > k and (stop == n or shape[stop][0] > shape[k][0] + hold):
            return f"{shape[k][0] - start:.2f} s"
    return "no"


def main():
    ap = formation_py.ArgumentParser(prog=PROG)
    ap.add_argument("results_dir")
    ap.add_argument("--from", dest="start", type=float, required=True, metavar="T")
    ap.add_argument("--threshold", type=float, default=0.1, metavar="M")
    ap.add_argument("--hold", type=float, default=math.inf, metavar="H")
    ap.add_argument("--out")
    a = ap.parse_args()
    if not (math.isfinite(a.start) and a.threshold > 0 and math.isfinite(a.threshold) and a.hold > 0):
        formation_py.fail(PROG, "--from must be a finite time, --threshold a finite number > 0 and --hold > 0")
    try:
        errors, diverged, lost = read(a.results_dir)
    except InputError as e:
        formation_py.fail(PROG, e)
    head = ["controller", "UAVs flying", "tracking RMS / max [mm]", "shape RMS / max [mm]",
            f"re-formed (shape < {1000 * a.threshold:g} mm" +
            (f" for {a.hold:g} s" if math.isfinite(a.hold) else " to the end") + ") after", "diverged"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for ctl, uavs in errors.items():
        flying = [u for u in uavs if u not in lost.get(ctl, set())]
        div = {u: t for u, t in diverged.get(ctl, {}).items() if t is not None}
        samples = {u: {round(s[0], 9): s[1:] for s in uavs[u] if s[0] >= a.start - 1e-9} for u in flying}
        times = sorted(set().union(*[set(s) for s in samples.values()])) if samples else []
        track = [math.sqrt(sum(c * c for c in e)) for u in flying for e in samples[u].values()]
        shape = []
        for t in times:
            here = [samples[u][t] for u in flying if t in samples[u]]
            pairs = [sum((x - y) ** 2 for x, y in zip(p, q)) for k, p in enumerate(here) for q in here[k + 1:]]
            shape.append((t, math.sqrt(sum(pairs) / len(pairs)) if pairs else float("nan")))
        cells = [ctl, f"{len(flying)} of {len(uavs)}"]
        cells.append(f"{1000 * math.sqrt(sum(x * x for x in track) / len(track)):.3g} / {1000 * max(track):.3g}"
                     if track else "-")
        values = [s for _, s in shape if math.isfinite(s)]
        cells.append(f"{1000 * math.sqrt(sum(x * x for x in values) / len(values)):.3g} / {1000 * max(values):.3g}"
                     if values else "-")
        if not values:
            cells.append("-")
        else:
            cells.append(reformed(shape, a.threshold, a.hold, a.start))
        cells.append(", ".join(f"UAV {u} at {t:g} s" for u, t in div.items()) or "none")
        lines.append("| " + " | ".join(cells) + " |")
    text = (f"from t = {a.start:g} s to the end, over the UAVs still flying (errors.csv's samples)\n\n" +
            "\n".join(lines) + "\n")
    formation_py.emit_text(PROG, text, a.out, f"{len(errors)} controllers")


if __name__ == "__main__":
    main()
