#!/usr/bin/env python3
"""Heatmaps of a stability campaign: settled RMS error and divergence over two varied keys.

usage: plot_stability.py BATCH_DIR... [--out FIG_DIR] [--dt SECONDS] [--bin WIDTH] [--dpi N]

Each BATCH_DIR is the output folder of `formation_sim batch` (its runs.csv). The x axis is
`attitude_substeps` (labelled with the inner-loop rate for the position step --dt, default
0.01 s); the y axis is the other varied key, or the drawn `wind_scale` in bins of --bin
(default 0.5). A campaign that varies one more key (listed first) gets one figure per
value of it. For every controller in runs.csv, one PNG `<folder>_<controller>.png` with two
panels: the median settled RMS error over the (run, UAV) pairs that did not diverge (log
colour scale, mm, the number in each cell) and the fraction of pairs that diverged. Also
writes `<folder>_<controller>.csv` with the cells (x, y, pairs, diverged, median_rmse_settled_m).

Exit status: 0 done; 2 bad input (missing folder or runs.csv, not a two-key campaign);
1 anything else. Every error is one line on stderr. Needs matplotlib and numpy (Debian's
/usr/bin/python3; the script re-runs itself there when the python3 on PATH lacks them).
"""

import csv
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import formation_py  # noqa: E402
from formation_py import InputError, ensure_modules, importable, write_atomically  # noqa: E402

PROG = "plot_stability.py"
REEXEC_GUARD = "FORMATION_PLOT_STABILITY_REEXEC"
X_KEY = "attitude_substeps"
FIRST_METRIC = "controller"


def fail(msg, status=2):
    formation_py.fail(PROG, msg, status)


def read_runs(folder):
    path = os.path.join(folder, "runs.csv")
    if not os.path.isfile(path):
        raise InputError(f"{path}: no such file (expected a formation_sim batch output folder)")
    with open(path, newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
        header = rows[0].keys() if rows else []
    header = list(header)
    if not rows or X_KEY not in header or FIRST_METRIC not in header:
        raise InputError(f"{path}: expected a campaign that varies {X_KEY} (and one other key or wind_scale)")
    varied = header[1:header.index(FIRST_METRIC)]
    others = [k for k in varied if k != X_KEY]
    if len(others) == 1:
        return rows, others[0], None
    if len(others) == 2:  # the first one splits the campaign into one figure per value
        return rows, others[1], others[0]
    raise InputError(f"{path}: expected one or two varied keys besides {X_KEY}, got {others}")


def cells(rows, y_key, controller, bin_width):
    out = {}
    for r in rows:
        if r["controller"] != controller:
            continue
        x = int(r[X_KEY])
        y = r[y_key]
        if y_key == "wind_scale":
            y = math.floor(float(y) / bin_width) * bin_width + bin_width / 2
        else:
            try:
                y = float(y)
            except ValueError:
                pass
        c = out.setdefault((x, y), {"pairs": 0, "diverged": 0, "rmse": []})
        c["pairs"] += 1
        if r["diverged_at"] != "":
            c["diverged"] += 1
        elif r["rmse_settled"] != "":
            c["rmse"].append(float(r["rmse_settled"]))
    return out


def median(v):
    v = sorted(v)
    n = len(v)
    if not n:
        return float("nan")
    return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])


def main():
    ap = formation_py.ArgumentParser(prog=PROG, description="Heatmaps of a stability campaign.")
    ap.add_argument("folders", metavar="BATCH_DIR", nargs="+")
    ap.add_argument("--out", metavar="FIG_DIR", default=None, help="default: each BATCH_DIR/figures")
    ap.add_argument("--dt", type=float, default=0.01, help="position-loop step of the campaign [s]")
    ap.add_argument("--bin", type=float, default=0.5, help="wind_scale bin width")
    ap.add_argument("--dpi", type=int, default=110)
    args = ap.parse_args()
    if not (args.dt > 0 and args.bin > 0 and 20 <= args.dpi <= 600):
        fail("--dt and --bin must be > 0 and --dpi within 20..600")
    try:
        loaded = [(f, *read_runs(f)) for f in args.folders]
    except InputError as e:
        fail(e)

    ensure_modules(PROG, __file__, importable("matplotlib", "numpy"), "matplotlib and numpy", REEXEC_GUARD)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm
    import numpy as np

    jobs = []
    for folder, rows, y_key, facet in loaded:
        name = os.path.basename(os.path.normpath(folder))
        if facet is None:
            jobs.append((folder, name, rows, y_key))
        else:
            for value in dict.fromkeys(r[facet] for r in rows):
                jobs.append((folder, f"{name}_{facet.split('.')[-1]}_{value}", [r for r in rows if r[facet] == value],
                             y_key))
    for folder, name, rows, y_key in jobs:
        out = args.out or os.path.join(folder, "figures")
        controllers = list(dict.fromkeys(r["controller"] for r in rows))
        for ctl in controllers:
            c = cells(rows, y_key, ctl, args.bin)
            xs = sorted({k[0] for k in c})
            ys = sorted({k[1] for k in c}, key=lambda v: (isinstance(v, str), v))
            med = np.full((len(ys), len(xs)), np.nan)
            div = np.full((len(ys), len(xs)), np.nan)
            lines = ["x_attitude_substeps,y_" + y_key + ",pairs,diverged,median_rmse_settled_m"]
            for (x, y), v in c.items():
                i, j = ys.index(y), xs.index(x)
                med[i, j] = median(v["rmse"]) * 1000
                div[i, j] = v["diverged"] / v["pairs"]
                lines.append(f"{x},{y},{v['pairs']},{v['diverged']},{median(v['rmse'])!r}")
            fig, axes = plt.subplots(1, 2, figsize=(11, 0.42 * len(ys) + 2.2))
            xl = [f"{x}\n{1 / (args.dt / x):.0f} Hz" for x in xs]
            yl = [f"{y:g}" if not isinstance(y, str) else y for y in ys]
            finite = med[np.isfinite(med) & (med > 0)]
            norm = LogNorm(vmin=max(finite.min(), 1e-3), vmax=max(finite.max(), finite.min() * 10)) if finite.size else None
            im = axes[0].imshow(np.where(np.isfinite(med), med, np.nan), origin="lower", aspect="auto",
                                cmap="viridis", norm=norm)
            fig.colorbar(im, ax=axes[0], label="median settled RMS error [mm]")
            im2 = axes[1].imshow(div, origin="lower", aspect="auto", cmap="Reds", vmin=0, vmax=1)
            fig.colorbar(im2, ax=axes[1], label="fraction of (run, UAV) pairs diverged")
            for ax, title in ((axes[0], "settled RMS error (runs that did not diverge)"),
                              (axes[1], "divergence")):
                ax.set_xticks(range(len(xs)))
                ax.set_xticklabels(xl, fontsize=7)
                ax.set_yticks(range(len(ys)))
                ax.set_yticklabels(yl, fontsize=7)
                ax.set_xlabel("attitude substeps (inner-loop rate)")
                ax.set_ylabel(y_key + (" (bin centre)" if y_key == "wind_scale" else ""))
                ax.set_title(f"{ctl}: {title}", fontsize=9)
            for i in range(len(ys)):
                for j in range(len(xs)):
                    if np.isfinite(med[i, j]):
                        axes[0].text(j, i, f"{med[i, j]:.3g}", ha="center", va="center", fontsize=6, color="w")
                    if np.isfinite(div[i, j]) and div[i, j] > 0:
                        axes[1].text(j, i, f"{div[i, j]:.2f}", ha="center", va="center", fontsize=6)
            fig.suptitle(f"{name} ({len([r for r in rows if r['controller'] == ctl])} run-UAV pairs)", fontsize=10)
            fig.tight_layout()
            try:
                os.makedirs(out, exist_ok=True)
                png = os.path.join(out, f"{name}_{ctl}.png")
                fig.savefig(png + ".tmp.png", dpi=args.dpi)
                os.replace(png + ".tmp.png", png)
                write_atomically(os.path.join(out, f"{name}_{ctl}.csv"), "\n".join(lines) + "\n")
            except OSError as e:
                fail(f"{out}: cannot write: {e.strerror}", 1)
            plt.close(fig)
            print(f"{PROG}: wrote {png}")


if __name__ == "__main__":
    main()
