#!/usr/bin/env python3
"""A markdown table of the metrics in the summary.csv of formation_sim output folders.

usage: metrics_table.py RESULTS_DIR... [--out FILE.md] [--label folder|name]

One row per results folder, controller and UAV, in the order given and the order of each
summary.csv: scenario, controller, uav, rmse, rmse_settled, max_settled (m),
dhat_rmse_settled (N), diverged_at (s). Numbers have 4 significant digits (so a 1.234 mm
error reads 0.001234). The scenario is named by its folder (default) or, with
--label name, by the name in the folder's scenario.yaml.
Without --out the table goes to standard output.

Exit status: 0 done; 2 bad input (missing folder or summary.csv, wrong columns,
unreadable values); 1 anything else. Every error is one line on stderr.
Only the standard library: any python3 runs it.
"""

import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import formation_py  # noqa: E402
from formation_py import InputError  # noqa: E402

PROG = "metrics_table.py"
COLUMNS = formation_py.OUTPUT_COLUMNS["summary.csv"]
NONE = "—"  # an empty field: no estimator, or no sample at t >= settle_time (diverged before)
NUMERIC = ["rmse", "rmse_settled", "max_settled", "dhat_rmse_settled", "diverged_at"]


def fail(msg, status=2):
    formation_py.fail(PROG, msg, status)


def fmt(text, empty, zeros=True):
    """4 significant digits (trailing zeros kept when zeros); 'empty' where the field is empty."""
    if text == "":
        return empty
    v = float(text)
    if math.isnan(v):
        return "nan"
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    if v == 0:
        return "0"
    if not zeros:
        return f"{v:.4g}"
    t = f"{v:#.4g}"  # keep trailing zeros: 1.050, 0.07760
    mant, e, exp = t.partition("e")
    return mant.rstrip(".") + e + exp


def scenario_name(folder):
    """The top-level name: of scenario.yaml, or None (no YAML library needed)."""
    try:
        with open(os.path.join(folder, "scenario.yaml")) as f:
            for line in f:
                if line.startswith("name:"):
                    v = line[5:].strip()
                    if v and v[0] in "\"'":
                        end = v.find(v[0], 1)
                        return v[1:end] if end > 0 else v[1:]
                    return v.split(" #")[0].split("\t#")[0].strip() or None
    except (OSError, UnicodeDecodeError):
        return None
    return None


def read_summary(folder):
    if not os.path.isdir(folder):
        raise InputError(f"{folder}: no such folder" if not os.path.exists(folder) else f"{folder}: not a folder")
    path = os.path.join(folder, "summary.csv")
    if not os.path.isfile(path):
        raise InputError(f"{path}: missing (is {folder} a formation_sim output folder?)")
    rows = []
    for line, r in formation_py.read_csv(path, COLUMNS):
        try:
            if int(r["uav"]) < 1:
                raise ValueError
        except ValueError:
            raise InputError(f"{path}:{line}: uav '{r['uav']}' is not an integer >= 1")
        for c in NUMERIC:
            if r[c] == "":  # no value: no estimator, or no sample after settle_time
                continue
            try:
                float(r[c])
            except ValueError:
                raise InputError(f"{path}:{line}: {c} '{r[c]}' is not a number")
        rows.append(r)
    if not rows:
        raise InputError(f"{path}: no data rows")
    return rows


def table(folders, label):
    head = ["scenario", "controller", "uav", "rmse [m]", "rmse_settled [m]", "max_settled [m]",
            "dhat_rmse_settled [N]", "diverged_at [s]"]
    body = []
    diverged = []
    for folder in folders:
        rows = read_summary(folder)
        base = os.path.basename(os.path.normpath(os.path.abspath(folder)))
        name = scenario_name(folder) if label == "name" else None
        scen = name or base
        for r in rows:
            body.append([scen, r["controller"], r["uav"], fmt(r["rmse"], NONE), fmt(r["rmse_settled"], NONE),
                         fmt(r["max_settled"], NONE), fmt(r["dhat_rmse_settled"], NONE),
                         fmt(r["diverged_at"], "no", zeros=False)])
            if r["diverged_at"]:
                diverged.append(f"{scen} {r['controller']} UAV {r['uav']} at {fmt(r['diverged_at'], '', zeros=False)} s")
    right = [False, False, True, True, True, True, True, True]
    widths = [max(len(h), *(len(b[i]) for b in body)) for i, h in enumerate(head)]

    def line(cells):
        return "| " + " | ".join(c.rjust(w) if r else c.ljust(w)
                                 for c, w, r in zip(cells, widths, right)) + " |"

    out = ["# formation_sim metrics", "",
           "Tracking error e = ξ − ξ_d in m: `rmse` over the whole run, `rmse_settled` and "
           "`max_settled` over t ≥ settle_time; `dhat_rmse_settled` is the RMS error of the "
           "disturbance estimate in N over t ≥ settle_time; `diverged_at` is when that UAV's run "
           "diverged (no: it did not). — : no value (the controller has no estimator, or the run "
           "diverged before settle_time). 4 significant digits.", "",
           line(head),
           "| " + " | ".join(("-" * (w - 1) + ":") if r else "-" * w for w, r in zip(widths, right)) + " |"]
    out += [line(b) for b in body]
    if diverged:
        out += ["", "Diverged: " + "; ".join(diverged) + "."]
    return "\n".join(out) + "\n", len(body)




def main():
    ap = formation_py.ArgumentParser(usage="%(prog)s RESULTS_DIR... [--out FILE.md] [--label folder|name]", prog=PROG, description="Markdown table of formation_sim summary.csv files.")
    ap.add_argument("folders", nargs="+", metavar="RESULTS_DIR", help="formation_sim output folders")
    ap.add_argument("--out", metavar="FILE.md", help="write the table here (default: standard output)")
    ap.add_argument("--label", choices=["folder", "name"], default="folder",
                    help="name the scenario by its folder (default) or by scenario.yaml's name")
    args = ap.parse_args()
    try:
        text, nrows = table(args.folders, args.label)
    except InputError as e:
        fail(e)
    formation_py.emit_text(PROG, text, args.out, f"{nrows} rows")


if __name__ == "__main__":
    try:
        main()
    except KeyboardInterrupt:
        sys.exit(130)
    except Exception as e:  # a bug: still one line
        fail(f"internal error: {type(e).__name__}: {e}", 1)
