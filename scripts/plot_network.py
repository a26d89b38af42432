#!/usr/bin/env python3
"""Tracking and shape error of each controller over the leader link's latency and loss.

usage: plot_network.py BATCH_DIR [--out FIG_DIR] [--name NAME] [--dpi N]

BATCH_DIR is the output folder of `formation_sim batch ... --traces` of a campaign whose grid
varies network.leader.latency and network.leader.loss (config/batch/network_latency_loss.yaml),
and possibly other keys (network.prediction): each value (or combination of values) of those
gets its own row of panels. It reads runs.csv (the tracking error: rmse_settled, and
diverged_at) and each run's traces runs/RUN_ID/errors.npy or errors.csv with its scenario.yaml's
settle_time, for the settled shape error of each UAV: the RMS over its partners j and the
samples at t >= settle_time of |e_j - e_i| = |(p_j - p_i) - (Delta_j - Delta_i)|, its position
relative to the others against the desired relative position (formation.csv's shape_rmse is the
same over the whole run, the initial transient included). It draws one PNG, FIG_DIR/NAME.png
(NAME default: the folder's name), with a grid of heatmaps, loss across and latency up: for
each controller (columns) and each value of the other keys, the median over the (run, UAV)
pairs that did not diverge of the settled tracking error and of the settled shape error, in mm
(the number in each cell; a shared logarithmic colour scale per quantity; a cell where pairs
diverged says how many, e.g. "2/12 div"). Also writes FIG_DIR/NAME.csv with every cell (the
other keys, latency, loss, controller, pairs, diverged, median_rmse_settled_m,
median_shape_settled_m).

Exit status: 0 done; 2 bad input (no runs.csv, a campaign that does not vary the two keys, a
run without its traces); 1 anything else. Every error is one line on stderr. Needs
matplotlib and numpy (Debian's /usr/bin/python3; the script re-runs itself there when the
python3 on PATH lacks them).
"""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import formation_py  # noqa: E402
from formation_py import InputError, ensure_modules, importable, read_csv, write_atomically  # noqa: E402

PROG = "plot_network.py"
REEXEC_GUARD = "FORMATION_PLOT_NETWORK_REEXEC"
LATENCY = "network.leader.latency"
LOSS = "network.leader.loss"
TAIL = ["controller", "uav", "rmse", "rmse_settled", "max_settled", "dhat_rmse_settled", "diverged_at",
        "min_separation"]


def fail(msg, status=2):
    formation_py.fail(PROG, msg, status)


def number(path, line, column, text):
    try:
        return float(text)
    except ValueError:
        raise InputError(f"{path}:{line}: {column}: expected a number, got '{formation_py.printable(text)}'")


def read_campaign(folder):
    """(rows, facet keys): one dict per (run, controller, UAV) with the grid's values, the
    tracking error and whether it diverged; each run's traces checked to be there."""
    path = os.path.join(folder, "runs.csv")
    if not os.path.isfile(path):
        raise InputError(f"{path}: no such file (expected a formation_sim batch output folder)")
    with open(path, encoding="utf-8") as f:
        header = f.readline().strip().split(",")
    if "controller" not in header:
        raise InputError(f"{path}:1: expected the header of a batch's runs.csv")
    varied = header[1:header.index("controller")]
    if LATENCY not in varied or LOSS not in varied:
        raise InputError(f"{path}:1: expected a campaign whose grid varies {LATENCY} and {LOSS}, got {varied}")
    facets = [k for k in varied if k not in (LATENCY, LOSS, "wind_scale")]
    rows = []
    for line, r in read_csv(path, ["run_id"] + varied + TAIL):
        rows.append({
            "run": r["run_id"],
            "uav": r["uav"],
            "facet": tuple(r[k] for k in facets),
            "latency": number(path, line, LATENCY, r[LATENCY]),
            "loss": number(path, line, LOSS, r[LOSS]),
            "controller": r["controller"],
            "diverged": r["diverged_at"] != "",
            "rmse": number(path, line, "rmse_settled", r["rmse_settled"]) if r["rmse_settled"] != "" else None,
        })
    for run in dict.fromkeys(r["run"] for r in rows):
        folder_run = os.path.join(folder, "runs", run)
        if not any(os.path.isfile(os.path.join(folder_run, f)) for f in ("errors.npy", "errors.csv")):
            raise InputError(f"{os.path.join(folder_run, 'errors.npy')}: no such file, nor errors.csv "
                             "(run the batch with --traces)")
        if not os.path.isfile(os.path.join(folder_run, "scenario.yaml")):
            raise InputError(f"{os.path.join(folder_run, 'scenario.yaml')}: no such file")
    if not rows:
        raise InputError(f"{path}: no runs")
    return rows, facets


def settle_time(path):
    """The settle_time of the echoed scenario.yaml `path` (a top-level key of its own line)."""
    with open(path, encoding="utf-8") as f:
        for line, text in enumerate(f, start=1):
            if text.startswith("settle_time:"):
                return number(path, line, "settle_time", text.split(":", 1)[1].strip())
    raise InputError(f"{path}: no settle_time")


def settled_shapes(folder_run, np):
    """{(controller, uav): the settled shape error} of one run from its errors traces."""
    npy = os.path.join(folder_run, "errors.npy")
    if os.path.isfile(npy):
        a = np.load(npy)
        ctl = [c.decode() for c in a["controller"]]
        uav, t, e = a["uav"], a["t"], np.stack([a["ex"], a["ey"], a["ez"]], axis=1)
    else:
        path = os.path.join(folder_run, "errors.csv")
        got = [(r["controller"], int(r["uav"]), *(number(path, line, c, r[c]) for c in ("t", "ex", "ey", "ez")))
               for line, r in read_csv(path, ["controller", "uav", "t", "ex", "ey", "ez"])]
        ctl = [g[0] for g in got]
        uav = np.array([g[1] for g in got])
        t = np.array([g[2] for g in got])
        e = np.array([g[3:] for g in got]).reshape(-1, 3)
    settle = settle_time(os.path.join(folder_run, "scenario.yaml"))
    out = {}
    ctl = np.array(ctl)
    for c in dict.fromkeys(ctl.tolist()):
        sel = (ctl == c) & (t >= settle - 1e-9)
        series = {}
        for u in dict.fromkeys(uav[sel].tolist()):
            k = sel & (uav == u)
            series[u] = dict(zip(np.round(t[k], 9).tolist(), e[k]))
        for i, si in series.items():
            total, count = 0.0, 0
            for j, sj in series.items():
                if j == i:
                    continue
                common = [tt for tt in si if tt in sj]
                if common:
                    d = np.array([sj[tt] - si[tt] for tt in common])
                    total += float((d * d).sum())
                    count += len(common)
            out[(c, str(i))] = (total / count) ** 0.5 if count else None
    return out


def median(v):
    v = sorted(v)
    n = len(v)
    if not n:
        return float("nan")
    return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])


def main():
    ap = formation_py.ArgumentParser(prog=PROG, description="Tracking and shape error over latency and loss.")
    ap.add_argument("folder", metavar="BATCH_DIR")
    ap.add_argument("--out", metavar="FIG_DIR", default=None, help="default: BATCH_DIR/figures")
    ap.add_argument("--name", default=None, help="the figure's file name without .png (default: the folder's name)")
    ap.add_argument("--dpi", type=int, default=110)
    args = ap.parse_args()
    if not 20 <= args.dpi <= 600:
        fail("--dpi must be within 20..600")
    if args.name is not None and (not args.name or "/" in args.name):
        fail(f"--name: expected a file name without '/', got '{formation_py.printable(args.name)}'")
    try:
        rows, facets = read_campaign(args.folder)
    except InputError as e:
        fail(e)

    ensure_modules(PROG, __file__, importable("matplotlib", "numpy"), "matplotlib and numpy", REEXEC_GUARD)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import LogNorm
    import numpy as np

    shapes = {}
    try:
        for r in rows:
            if r["run"] not in shapes:
                shapes[r["run"]] = settled_shapes(os.path.join(args.folder, "runs", r["run"]), np)
            r["shape"] = shapes[r["run"]].get((r["controller"], r["uav"]))
    except InputError as e:
        fail(e)
    name = args.name or os.path.basename(os.path.normpath(args.folder))
    out = args.out or os.path.join(args.folder, "figures")
    controllers = list(dict.fromkeys(r["controller"] for r in rows))
    facet_values = list(dict.fromkeys(r["facet"] for r in rows))
    lats = sorted({r["latency"] for r in rows})
    losses = sorted({r["loss"] for r in rows})

    cells = {}
    for r in rows:
        c = cells.setdefault((r["facet"], r["controller"], r["latency"], r["loss"]),
                             {"pairs": 0, "diverged": 0, "rmse": [], "shape": []})
        c["pairs"] += 1
        if r["diverged"]:
            c["diverged"] += 1
            continue
        if r["rmse"] is not None:
            c["rmse"].append(r["rmse"])
        if r["shape"] is not None:
            c["shape"].append(r["shape"])
    lines = [",".join(facets + ["latency_s", "loss", "controller", "pairs", "diverged", "median_rmse_settled_m",
                                "median_shape_settled_m"])]
    grids = {}
    for (fv, ctl, lat, loss), c in cells.items():
        mr, ms = median(c["rmse"]), median(c["shape"])
        lines.append(",".join(list(fv) + [repr(lat), repr(loss), ctl, str(c["pairs"]), str(c["diverged"]),
                                          repr(mr), repr(ms)]))
        for q, v in (("rmse", mr), ("shape", ms)):
            g = grids.setdefault((fv, ctl, q), {"med": np.full((len(lats), len(losses)), np.nan),
                                                "div": np.zeros((len(lats), len(losses)), dtype=int),
                                                "pairs": np.zeros((len(lats), len(losses)), dtype=int)})
            i, j = lats.index(lat), losses.index(loss)
            g["med"][i, j] = v * 1000
            g["div"][i, j] = c["diverged"]
            g["pairs"][i, j] = c["pairs"]

    quantities = (("rmse", "tracking error (settled RMS)"), ("shape", "shape error (settled RMS)"))
    norms = {}
    for q, _ in quantities:
        vals = np.concatenate([g["med"].ravel() for (fv, ctl, qq), g in grids.items() if qq == q])
        vals = vals[np.isfinite(vals) & (vals > 0)]
        norms[q] = LogNorm(vmin=vals.min(), vmax=max(vals.max(), vals.min() * 10)) if vals.size else None

    nrows = len(facet_values) * len(quantities)
    fig, axes = plt.subplots(nrows, len(controllers), figsize=(3.3 * len(controllers) + 1.4, 2.6 * nrows + 0.8),
                             squeeze=False, constrained_layout=True)
    for fi, fv in enumerate(facet_values):
        label = ", ".join(f"{k.split('.')[-1]} {v}" for k, v in zip(facets, fv))
        for qi, (q, qname) in enumerate(quantities):
            row = fi * len(quantities) + qi
            image = None
            for ci, ctl in enumerate(controllers):
                ax = axes[row][ci]
                g = grids.get((fv, ctl, q))
                if g is None:
                    ax.set_axis_off()
                    continue
                image = ax.imshow(g["med"], origin="lower", aspect="auto", cmap="viridis", norm=norms[q])
                for i in range(len(lats)):
                    for j in range(len(losses)):
                        text = f"{g['med'][i, j]:.3g}" if np.isfinite(g["med"][i, j]) else "-"
                        if g["div"][i, j]:
                            text += f"\n{g['div'][i, j]}/{g['pairs'][i, j]} div"
                        ax.text(j, i, text, ha="center", va="center", fontsize=6,
                                color="r" if g["div"][i, j] else "w")
                ax.set_xticks(range(len(losses)))
                ax.set_xticklabels([f"{v:g}" for v in losses], fontsize=7)
                ax.set_yticks(range(len(lats)))
                ax.set_yticklabels([f"{v * 1000:g}" for v in lats], fontsize=7)
                if row == nrows - 1:
                    ax.set_xlabel("leader link loss (fraction lost)", fontsize=7)
                if ci == 0:
                    ax.set_ylabel("leader link latency [ms]", fontsize=7)
                ax.set_title((f"{ctl}\n" if row == 0 else "") + qname + (f", {label}" if label else ""), fontsize=8)
            if image is not None:
                cb = fig.colorbar(image, ax=list(axes[row]), shrink=0.9, pad=0.02)
                cb.set_label(f"{q if q == 'shape' else 'tracking'} [mm]", fontsize=7)
                cb.ax.tick_params(which="both", labelsize=6)
    fig.suptitle(f"{name}: median over the (run, UAV) pairs that did not diverge (simulated)", fontsize=10)
    try:
        os.makedirs(out, exist_ok=True)
        png = os.path.join(out, f"{name}.png")
        fig.savefig(png + ".tmp.png", dpi=args.dpi)
        os.replace(png + ".tmp.png", png)
        write_atomically(os.path.join(out, f"{name}.csv"), "\n".join(lines) + "\n")
    except OSError as e:
        fail(f"{out}: cannot write: {e.strerror}", 1)
    plt.close(fig)
    print(f"{PROG}: wrote {png}")


if __name__ == "__main__":
    main()
