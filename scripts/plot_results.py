#!/usr/bin/env python3
"""Figures like the paper's from one formation_sim output folder, or several runs overlaid.

usage: plot_results.py RESULTS_DIR [--out FIG_DIR] [--dpi N] [--manifest FILE]
       plot_results.py RUN_A RUN_B [RUN_C ...] --overlay [--out FIG_DIR] [--dpi N] [--manifest FILE]

Reads errors.csv, disturbance.csv, states.csv (or errors.npy, disturbance.npy, states.npy
of `formation_sim --format npy`) and summary.csv (columns as in INTERFACES.md; extra
columns are ignored) and, if present, scenario.yaml (for the scenario's name), for any number of UAVs and controllers, and writes into FIG_DIR
(default RESULTS_DIR/figures):

  trajectories_3d.png  3D paths, one subplot per controller: each UAV's reference
                       (x_ref, y_ref, z_ref, dashed) and flown path (solid), with the
                       formation shape (lines joining the UAVs at the same instant)
                       drawn at regular intervals
  errors.png           tracking errors e = xi - xi_d: one row per UAV, columns
                       e_x, e_y, e_z and |e|, every controller on each subplot
  disturbance.png      true disturbance d against each estimating controller's
                       estimate d_hat (N), one row per UAV, columns x, y, z
  wind.png             the wind profile: the true disturbance on UAV 1 per axis
  errors_norm.png      |e| of every UAV and controller on one log-scale axis

and, for a mission (phases.csv has a take-off or a formation change, or scenario.yaml a
scene; INTERFACES.md "Missions"; not for the approach phase every run has):

  mission_3d.png       3D view per controller: the scene's boxes (scenario.yaml
                       scene.boxes, e.g. a bridge's columns and deck), each UAV's flown
                       path, and formation snapshots (the UAVs joined at one instant) in
                       every phase, coloured by phase
  phases_errors.png    |e| over time per controller (one row each, every UAV), the
                       phases shaded and named, with each phase's mean |e| over its
                       UAVs written in its band

With --overlay, the runs of two or more folders (e.g. one scenario and the same with another
gain) in one figure, written into FIG_DIR (default RUN_A/figures):

  overlay_errors_norm.png  |e| over time, one row per controller, every UAV (line style) of
                           every run (colour and marker), the legend naming each run by its
                           folder (and its scenario's name when that differs)

Controllers are told apart by colour and by a marker each; a controller drawn earlier has a
wider line beneath the later ones, so that coinciding traces (BSMC and SMC in Scenario 1)
all stay visible. A run that diverged (summary.csv diverged_at non-empty) is marked in the
titles and legends, all giving the time of its first UAV to diverge (and how many others
did); its traces end early, and the axis limits are set by the runs that did not diverge so
that the others stay readable. --manifest FILE also writes a JSON description of what each
figure draws (its title, legend entries, axes' titles and texts, and every trace with its
run, controller, UAV, style, number of points, last time and largest value).

Exit status: 0 done; 2 bad input (missing folder or file, wrong columns, unreadable
values) or matplotlib missing; 1 anything else. Every error is one line on stderr.
Needs matplotlib and numpy; when the interpreter running it lacks them, it re-runs
itself under /usr/bin/python3 (Debian's, where python3-matplotlib installs).
"""

import csv
import math
import os
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import formation_py  # noqa: E402
from formation_py import InputError, ensure_modules, write_atomically  # noqa: E402

PROG = "plot_results.py"
REEXEC_GUARD = "FORMATION_PLOT_RESULTS_REEXEC"
FIGURES = ("trajectories_3d.png", "errors.png", "disturbance.png", "wind.png", "errors_norm.png")

COLUMNS = formation_py.OUTPUT_COLUMNS
# The columns the figures use (the others are checked for presence only).
USED = {
    "errors.csv": ["t", "ex", "ey", "ez", "norm"],
    "disturbance.csv": ["t", "dx", "dy", "dz", "dhat_x", "dhat_y", "dhat_z"],
    "states.csv": ["t", "x", "y", "z", "x_ref", "y_ref", "z_ref"],
}

DISPLAY = {"rbf_bsmc": "RBF-BSMC", "bsmc": "BSMC", "smc": "SMC", "mpc": "MPC"}
CONTROLLER_COLORS = {"rbf_bsmc": "tab:blue", "bsmc": "tab:orange", "smc": "tab:green", "mpc": "tab:purple"}
SPARE_COLORS = ["tab:red", "tab:brown", "tab:pink", "tab:olive", "tab:cyan", "tab:gray"]
# A marker per controller (placed sparsely, staggered between controllers) and a line that is
# wider the earlier the controller is drawn: two controllers whose traces coincide (BSMC and
# SMC after the transient of Scenario 1) both stay visible.
CONTROLLER_MARKERS = {"rbf_bsmc": "o", "bsmc": "s", "smc": "^", "mpc": "D"}
SPARE_MARKERS = ["v", "P", "X", "*", "<", ">", "h", "p"]
MARKER_SPACING = 0.12  # between two markers of one line, as a fraction of the axes' diagonal
# Runs of an overlay (--overlay): one colour each (not the controllers' colours: within an
# overlay the controller is given by the subplot, the UAV by the line style).
RUN_COLORS = ["tab:blue", "tab:red", "tab:green", "tab:purple", "tab:orange", "tab:brown",
              "tab:pink", "tab:olive", "tab:cyan", "tab:gray"]
RUN_MARKERS = ["o", "s", "^", "D", "v", "P", "X", "*", "<", ">"]
UAV_LINESTYLES = ["-", "--", ":", "-.", (0, (6, 1.5, 1, 1.5, 1, 1.5)), (0, (9, 3)), (0, (1, 1)),
                  (0, (4, 1, 1, 1, 1, 1, 1, 1)), (0, (6, 3, 1, 3)), (0, (2, 4))]


def fail(msg, status=2):
    formation_py.fail(PROG, msg, status)


# ----------------------------------------------------------------------------------------
# interpreter: find matplotlib, re-running under Debian's python3 when needed
# ----------------------------------------------------------------------------------------
def ensure_matplotlib():
    if "MPLCONFIGDIR" not in os.environ and not os.access(os.path.expanduser("~"), os.W_OK):
        os.environ["MPLCONFIGDIR"] = tempfile.mkdtemp(prefix="mpl-")  # quiet, no cache warning

    def try_import():
        try:
            import numpy  # noqa: F401
            import matplotlib
            matplotlib.use("Agg")
            import matplotlib.pyplot  # noqa: F401
            return True
        except ImportError:
            return False

    ensure_modules(PROG, __file__, try_import, "matplotlib", REEXEC_GUARD)


# ----------------------------------------------------------------------------------------
# input
# ----------------------------------------------------------------------------------------
def check_inputs(results_dir):
    if not os.path.exists(results_dir):
        raise InputError(f"{results_dir}: no such folder")
    if not os.path.isdir(results_dir):
        raise InputError(f"{results_dir}: not a folder")
    missing = [f for f in COLUMNS
               if not os.path.isfile(os.path.join(results_dir, f))
               and not (f in USED and os.path.isfile(os.path.join(results_dir, npy_name(f))))]
    if missing:
        raise InputError(f"{results_dir}: missing {', '.join(missing)} "
                         f"(is it a formation_sim output folder?)")


def parse_uav(path, line, text):
    try:
        u = int(text)
    except ValueError:
        raise InputError(f"{path}:{line}: uav '{text}' is not an integer")
    if u < 1:
        raise InputError(f"{path}:{line}: uav {u} (uav counts from 1)")
    return u


def npy_name(csv_name):
    """The binary trace written instead of csv_name by `formation_sim --format npy`."""
    return csv_name[:-len(".csv")] + ".npy"


def read_trace_npy(path, name):
    """read_trace for a `--format npy` trace (INTERFACES.md "Binary traces"): the same groups."""
    import numpy as np
    try:
        table = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as e:
        raise InputError(f"{path}: not a readable .npy file ({' '.join(str(e).split())})")
    names = table.dtype.names or ()
    absent = [c for c in COLUMNS[name] if c not in names]
    if table.ndim != 1 or absent:
        raise InputError(f"{path}: expected a 1-D structured array with the fields of {name}"
                         + (f" (missing {', '.join(absent)})" if absent else ""))
    if len(table) == 0:
        raise InputError(f"{path}: no data rows")
    cols = USED[name]
    controllers = [c.decode("utf-8").strip() for c in table["controller"]]
    uavs = table["uav"].astype(int)
    if (uavs < 1).any():
        raise InputError(f"{path}: uav {int(uavs.min())} (uav counts from 1)")
    out, order, rows = {}, [], {}
    for i, key in enumerate(zip(controllers, uavs.tolist())):
        rows.setdefault(key, []).append(i)
        if key[0] not in order:
            order.append(key[0])
    for key, idx in rows.items():
        a = np.column_stack([table[c][idx].astype(float) for c in cols])
        a = a[np.argsort(a[:, 0], kind="stable")]
        a[~np.isfinite(a)] = np.nan
        out[key] = {c: a[:, j] for j, c in enumerate(cols)}
    return out, order


def read_trace(results_dir, name):
    """{(controller, uav): {column: float array}}, and the controllers in order of appearance.
    Reads NAME.csv, or NAME.npy when only the binary trace is there (`--format npy`)."""
    import numpy as np
    from array import array
    path = os.path.join(results_dir, name)
    if not os.path.isfile(path) and os.path.isfile(os.path.join(results_dir, npy_name(name))):
        return read_trace_npy(os.path.join(results_dir, npy_name(name)), name)
    cols = USED[name]
    groups, order = {}, []
    line = 1
    try:
        with open(path, newline="", encoding="utf-8") as f:
            reader = csv.reader(f)
            idx = formation_py.csv_header(path, reader, COLUMNS[name])
            ci, ui = idx["controller"], idx["uav"]
            sel = [idx[c] for c in cols]
            width = max(idx.values()) + 1
            key_text, buf = None, None
            for line, row in enumerate(reader, start=2):
                if len(row) < width:
                    if not row or (len(row) == 1 and not row[0].strip()):
                        continue
                    raise InputError(f"{path}:{line}: {len(row)} fields, expected {len(idx)}")
                kt = (row[ci], row[ui])
                if kt != key_text:  # rows come in blocks of one controller and UAV
                    key = (row[ci].strip(), parse_uav(path, line, row[ui].strip()))
                    buf = groups.get(key)
                    if buf is None:
                        buf = groups[key] = array("d")
                        if key[0] not in order:
                            order.append(key[0])
                    key_text = kt
                buf.extend([float(row[k]) for k in sel])  # compact: 8 bytes a value
    except UnicodeDecodeError:  # before ValueError, its base class
        raise InputError(f"{path}: not a text file")
    except ValueError:
        for c, k in zip(cols, sel):
            try:
                float(row[k])
            except ValueError:
                raise InputError(f"{path}:{line}: {c} '{row[k].strip()}' is not a number")
        raise
    except OSError as e:
        raise InputError(f"{path}: cannot read: {e.strerror}")
    except csv.Error as e:
        raise InputError(f"{path}:{line}: {e}")
    if not groups:
        raise InputError(f"{path}: no data rows")
    out = {}
    for key, buf in groups.items():
        a = np.frombuffer(buf, dtype=float).reshape(-1, len(cols)).copy()
        a = a[np.argsort(a[:, 0], kind="stable")]
        a[~np.isfinite(a)] = np.nan  # +-inf cannot be drawn; nan leaves a gap
        out[key] = {c: a[:, j] for j, c in enumerate(cols)}
    return out, order


def read_summary(results_dir):
    """{(controller, uav): diverged_at or None}, controllers in order."""
    path = os.path.join(results_dir, "summary.csv")
    res, order = {}, []
    for line, r in formation_py.read_csv(path, COLUMNS["summary.csv"]):
        c = r["controller"]
        u = parse_uav(path, line, r["uav"])
        d = r["diverged_at"]
        if d:
            try:
                d = float(d)
            except ValueError:
                raise InputError(f"{path}:{line}: diverged_at '{d}' is not a number")
        else:
            d = None
        res[(c, u)] = d
        if c not in order:
            order.append(c)
    return res, order


PHASE_COLUMNS = ["controller", "uav", "phase", "kind", "start", "end", "samples", "rmse", "mean", "max"]


def read_phases(results_dir):
    """phases.csv as [(name, kind, start, end)] in order, and {(controller, uav, name): mean};
    None when the file is absent (an output folder from before missions)."""
    path = os.path.join(results_dir, "phases.csv")
    if not os.path.isfile(path):
        return None
    phases, means = [], {}
    for line, r in formation_py.read_csv(path, PHASE_COLUMNS):
        try:
            start, end = float(r["start"]), float(r["end"])
            mean = float(r["mean"]) if r["mean"] else float("nan")
        except ValueError:
            raise InputError(f"{path}:{line}: start, end or mean is not a number")
        key = (r["phase"], r["kind"], start, end)
        if key not in phases:
            phases.append(key)
        means[(r["controller"], parse_uav(path, line, r["uav"]), key[0])] = mean
    return phases, means


def read_scene(results_dir):
    """scene.boxes of scenario.yaml as [(name, (x0, y0, z0), (x1, y1, z1))] (the echo's
    one-line form `- {name: N, min: [..], max: [..]}`); [] if absent."""
    import re
    path = os.path.join(results_dir, "scenario.yaml")
    boxes, inside = [], False
    num = r"([-+0-9.eE]+|\.?nan|-?\.inf)"
    vec = rf"\[\s*{num}\s*,\s*{num}\s*,\s*{num}\s*\]"
    pat = re.compile(rf"-\s*\{{name:\s*([A-Za-z0-9_-]+),\s*min:\s*{vec},\s*max:\s*{vec}\s*\}}")
    try:
        with open(path) as f:
            for line in f:
                if line.startswith("scene:"):
                    inside = True
                    continue
                if inside and line[:1] not in (" ", "\t"):
                    break
                m = pat.search(line) if inside else None
                if m:
                    g = m.groups()
                    boxes.append((g[0], tuple(float(x) for x in g[1:4]), tuple(float(x) for x in g[4:7])))
    except (OSError, UnicodeDecodeError, ValueError):
        return []
    return boxes


def read_scenario(results_dir):
    """A few top-level scalars of scenario.yaml (no YAML library needed); {} if absent."""
    path = os.path.join(results_dir, "scenario.yaml")
    info = {}
    try:
        with open(path) as f:
            for line in f:
                if not line or line[0] in " \t#-":
                    continue
                key, sep, val = line.partition(":")
                if not sep:
                    continue
                val = val.strip()
                if val and val[0] in "\"'":
                    q = val[0]
                    end = val.find(q, 1)
                    val = val[1:end] if end > 0 else val[1:]
                else:
                    val = val.split(" #")[0].split("\t#")[0].strip()
                info[key.strip()] = val
    except (OSError, UnicodeDecodeError, ValueError, IndexError):  # optional: never fatal
        return {}
    return info


# ----------------------------------------------------------------------------------------
# figures
# ----------------------------------------------------------------------------------------
class Run:
    """Everything the figures need, read from one output folder."""

    def __init__(self, results_dir):
        check_inputs(results_dir)
        self.dir = results_dir
        self.errors, order_e = read_trace(results_dir, "errors.csv")
        self.dist, order_d = read_trace(results_dir, "disturbance.csv")
        self.states, order_s = read_trace(results_dir, "states.csv")
        self.diverged, order_sum = read_summary(results_dir)
        self.scenario = read_scenario(results_dir)
        self.name = self.scenario.get("name") or os.path.basename(os.path.normpath(results_dir))
        try:
            self.settle_time = float(self.scenario.get("settle_time", "2.0"))
        except ValueError:
            self.settle_time = None
        self.controllers = []
        for c in order_sum + order_e + order_d + order_s:
            if c not in self.controllers:
                self.controllers.append(c)
        keys = set(self.errors) | set(self.dist) | set(self.states)
        self.uavs = sorted({u for _, u in keys})
        for label, table in (("errors.csv", self.errors), ("disturbance.csv", self.dist),
                             ("states.csv", self.states)):
            absent = sorted(keys - set(table))
            if absent:
                c, u = absent[0]
                print(f"{PROG}: warning: {label} has no rows for controller {c} UAV {u}"
                      + (f" (and {len(absent) - 1} more)" if len(absent) > 1 else ""), file=sys.stderr)
        phases = read_phases(results_dir)
        self.phases, self.phase_means = phases if phases else ([], {})
        self.scene = read_scene(results_dir)
        spare = iter(SPARE_COLORS * 4)
        spare_marker = iter(SPARE_MARKERS * 4)
        self.color, self.marker = {}, {}
        for c in self.controllers:
            self.color[c] = CONTROLLER_COLORS.get(c) or next(spare)
            self.marker[c] = CONTROLLER_MARKERS.get(c) or next(spare_marker)
        # a mission: a take-off or a formation change (phases.csv), or a scene to fly through
        self.is_mission = (any(kind in ("takeoff", "transition") for _, kind, _, _ in self.phases)
                           or bool(self.scene))

    def style(self, c, ctrls, lw=1.0):
        """plot() keywords of controller c among ctrls (the controllers drawn on one axis):
        its colour and marker, markers staggered between controllers, and the line wider and
        lower the earlier c is drawn, so that coinciding traces all show."""
        k, n = ctrls.index(c), len(ctrls)
        return dict(color=self.color[c], marker=self.marker[c], ms=4.5, mew=1.0, mfc="none",
                    markevery=(MARKER_SPACING * (k + 0.5) / n, MARKER_SPACING),
                    lw=lw * (1.0 + 0.6 * (n - 1 - k) / max(1, n - 1)), zorder=2 + 0.01 * k)

    def div_uavs(self, c):
        """[(uav, diverged_at)] of controller c, the first to diverge first (summary.csv): the
        one source of every title's, legend's and note's divergence times."""
        d = [(u, t) for (cc, u), t in self.diverged.items() if cc == c and t is not None]
        return sorted(d, key=lambda ut: (ut[1], ut[0]))

    def is_diverged(self, c):
        return bool(self.div_uavs(c))

    def first_divergence(self, c, others=True):
        """'UAV u at t s' of the first of c's UAVs to diverge (and how many others did), or ''."""
        d = self.div_uavs(c)
        if not d:
            return ""
        return f"UAV {d[0][0]} at {d[0][1]:.3g} s" + (f" (+{len(d) - 1} UAVs)" if others and len(d) > 1 else "")

    def label(self, c, long=False):
        name = DISPLAY.get(c, c)
        d = self.div_uavs(c)
        if not d:
            return name
        if long:  # two lines: a subplot title
            what = ", ".join(f"UAV {u} at {t:.3g} s" for u, t in d[:3]) + (" ..." if len(d) > 3 else "")
            return f"{name}\ndiverged: {what}"
        return f"{name} (diverged: {self.first_divergence(c, others=False)})"

    def divergence_note(self):
        parts = [f"{DISPLAY.get(c, c)} {self.first_divergence(c)}" for c in self.controllers
                 if self.is_diverged(c)]
        return ("diverged: " + "; ".join(parts)) if parts else ""

    def title(self, what):
        note = self.divergence_note()
        return f"{what} — {self.name}" + (f"\n{note}" if note else "")


def finish(fig, path, dpi, top_in, bottom_in=0.0, right_in=0.0, tight=True):
    """Lay out leaving top_in / bottom_in / right_in inches free (titles, legends); write the
    PNG atomically, quantized to a 256-colour palette when Pillow is there (a third the size)."""
    import io
    import warnings
    import matplotlib.pyplot as plt
    w, h = fig.get_figwidth(), fig.get_figheight()
    rect = (0, min(0.4, bottom_in / h), max(0.5, 1 - right_in / w), max(0.5, 1 - top_in / h))
    if tight:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            fig.tight_layout(rect=rect, pad=0.5, h_pad=0.6, w_pad=0.8)
    if MANIFEST is not None:
        MANIFEST.append(describe(fig, path))
    buf = io.BytesIO()
    fig.savefig(buf, dpi=dpi, format="png")
    plt.close(fig)
    data = buf.getvalue()
    try:
        from PIL import Image
        rgb = Image.open(io.BytesIO(data)).convert("RGB")
        for colors in (256, 64):  # fewer colours only when the figure is still big
            out = io.BytesIO()
            rgb.quantize(colors=colors).save(out, format="PNG", optimize=True)
            if out.tell() < len(data):
                data = out.getvalue()
            if len(data) <= 200_000:
                break
    except Exception:  # no Pillow, or an old one: keep matplotlib's PNG
        pass
    write_atomically(path, data)


MANIFEST = None  # with --manifest FILE: a list, one description per figure written


def gid(**meta):
    """A line's identity in the manifest (matplotlib keeps it as the line's gid)."""
    import json
    return json.dumps(meta, sort_keys=True)


def describe(fig, path):
    """What a figure draws, read back from its artists: the title, every legend's entries,
    each axis's title and texts, and each identified line (gid) with its style and data range."""
    import json
    import numpy as np
    from matplotlib.colors import to_hex

    def texts(artists):
        return [t.get_text() for t in artists if t is not None and t.get_text()]
    legends = list(fig.legends) + [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
    d = {"file": os.path.basename(path),
         "title": fig._suptitle.get_text() if getattr(fig, "_suptitle", None) else "",
         "legend": [t for leg in legends for t in texts([leg.get_title()] + list(leg.get_texts()))],
         "axes": [], "texts": texts(fig.texts), "lines": []}
    for k, ax in enumerate(fig.axes):
        d["axes"].append({"title": " ".join(texts([ax.title, getattr(ax, "_left_title", None),
                                                   getattr(ax, "_right_title", None)])),
                          "xlabel": ax.get_xlabel(), "ylabel": ax.get_ylabel(), "yscale": ax.get_yscale(),
                          "texts": texts(ax.texts)})
        for line in ax.get_lines():
            g = line.get_gid()
            if not g:
                continue
            meta = json.loads(g)
            x = np.asarray(line.get_xdata(), dtype=float)
            y = np.asarray(line.get_ydata(), dtype=float)
            ok = np.isfinite(x) & np.isfinite(y)
            meta.update(axes=k, points=int(ok.sum()),
                        t_end=float(x[ok][-1]) if ok.any() else None,
                        y_max=float(y[ok].max()) if ok.any() else None,
                        y_mean=float(y[ok].mean()) if ok.any() else None,
                        color=to_hex(line.get_color()), linestyle=str(line.get_linestyle()),
                        linewidth=float(line.get_linewidth()), marker=str(line.get_marker()),
                        zorder=float(line.get_zorder()))
            d["lines"].append(meta)
    return d


def head_in(run, lines=1):
    """Inches the suptitle needs (one more line when something diverged)."""
    return 0.12 + 0.24 * (lines + bool(run.divergence_note()))


def suptitle(fig, text):
    fig.suptitle(text, fontsize=12, y=1 - 0.08 / fig.get_figheight(), va="top")


LEGEND_ROW_IN = 0.27


def finite_range(arrays):
    import numpy as np
    lo, hi = math.inf, -math.inf
    for a in arrays:
        a = a[np.isfinite(a)]
        if a.size:
            lo, hi = min(lo, float(a.min())), max(hi, float(a.max()))
    return (lo, hi) if lo <= hi else None


def readable_limits(ax, kept, all_arrays, pad=0.05):
    """If some traces (diverged runs) reach far beyond the others, limit the axis to the others."""
    r_kept, r_all = finite_range(kept), finite_range(all_arrays)
    if r_kept is None or r_all is None:
        return
    span = max(r_kept[1] - r_kept[0], 1e-9 + 1e-6 * max(abs(r_kept[0]), abs(r_kept[1])))
    if r_all[0] < r_kept[0] - 0.5 * span or r_all[1] > r_kept[1] + 0.5 * span:
        ax.set_ylim(r_kept[0] - pad * span * 3, r_kept[1] + pad * span * 3)


def clip_to_truth(ax, truth, estimates, min_span=2.0):
    """Scale the axis to the true disturbance when estimates (the transient of an untrained
    network, a diverged run) reach far beyond it; say how far they went."""
    r_true, r_all = finite_range(truth), finite_range(truth + estimates)
    if r_true is None or r_all is None:
        return
    span = max(r_true[1] - r_true[0], min_span)
    if r_all[0] < r_true[0] - 0.5 * span or r_all[1] > r_true[1] + 0.5 * span:
        ax.set_ylim(r_true[0] - 0.35 * span, r_true[1] + 0.35 * span)
        r_est = finite_range(estimates)
        ax.text(0.99, 0.03, rf"$\hat d$ off scale: {r_est[0]:.3g} to {r_est[1]:.3g} N",
                transform=ax.transAxes, ha="right", va="bottom", fontsize=7, color="0.35",
                bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="0.8", alpha=0.85))


def mark_end(ax, t, y, color):
    """An x at the last finite sample of a diverged trace."""
    import numpy as np
    ok = np.isfinite(y)
    if ok.any():
        i = np.nonzero(ok)[0][-1]
        ax.plot([t[i]], [y[i]], marker="x", color=color, ms=6, mew=1.5, clip_on=True)


def settle_words(t):
    """The settle marker's label: what the line at settle_time means, in words."""
    return f" settled from {t:g} s"


def nice_interval(duration, max_count=10):
    for step in (0.1, 0.2, 0.25, 0.5, 1, 2, 2.5, 5, 10, 15, 20, 25, 30, 50, 60, 100, 120, 200, 250,
                 300, 500, 600, 1000, 1200, 2000, 3600, 7200):
        if duration / step <= max_count:
            return step
    return duration / max_count


def decimate(n, limit=4000):
    return max(1, int(math.ceil(n / limit)))


def plot_trajectories(run, path, dpi):
    import numpy as np
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    ctrls = [c for c in run.controllers if any((c, u) in run.states for u in run.uavs)]
    if not ctrls:
        raise InputError(f"{run.dir}/states.csv: no trajectories")
    n = len(ctrls)
    ncols = n if n <= 3 else int(math.ceil(math.sqrt(n)))
    nrows = int(math.ceil(n / ncols))
    uav_color = {u: plt.cm.tab10(k % 10) for k, u in enumerate(run.uavs)}
    head = head_in(run)
    fig = plt.figure(figsize=(4.8 * ncols, 4.6 * nrows + head + 1.1))

    # One box for all subplots: the references plus the paths of the runs that did not diverge.
    ref_pts, kept_pts, t_end = [], [], 0.0
    for c in ctrls:
        for u in run.uavs:
            s = run.states.get((c, u))
            if s is None:
                continue
            ref_pts.append(np.column_stack([s["x_ref"], s["y_ref"], s["z_ref"]]))
            if run.diverged.get((c, u)) is None:
                kept_pts.append(np.column_stack([s["x"], s["y"], s["z"]]))
            t_end = max(t_end, float(np.nanmax(s["t"])) if np.isfinite(s["t"]).any() else 0.0)
    pts = np.vstack(ref_pts + kept_pts)
    pts = pts[np.all(np.isfinite(pts), axis=1)]
    if pts.size == 0:
        lo, hi = np.zeros(3) - 1, np.zeros(3) + 1
    else:
        lo, hi = pts.min(axis=0), pts.max(axis=0)
    span = hi - lo
    pad = np.maximum(0.08 * span.max(), 0.5)
    lo, hi = lo - pad, hi + pad
    span = hi - lo
    aspect = np.maximum(span, 0.45 * span.max())  # equal scales, but no axis squashed flat

    interval = nice_interval(t_end) if t_end > 0 else 1.0
    for k, c in enumerate(ctrls):
        ax = fig.add_subplot(nrows, ncols, k + 1, projection="3d")
        for u in run.uavs:
            s = run.states.get((c, u))
            if s is None:
                continue
            st = decimate(len(s["t"]), 3000)
            r = np.column_stack([s["x_ref"], s["y_ref"], s["z_ref"]])
            ax.plot(r[::st, 0], r[::st, 1], r[::st, 2], ls="--", lw=0.9, color=uav_color[u], alpha=0.75)
            rr = r[np.isfinite(r).all(axis=1)]
            if rr.size and np.ptp(rr, axis=0).max() < 1e-3 * max(1.0, span.max()):  # hover: a point
                ax.scatter([rr[0, 0]], [rr[0, 1]], [rr[0, 2]], marker="*", s=60, color=uav_color[u],
                           depthshade=False)
            p = np.column_stack([s["x"], s["y"], s["z"]])
            outside = np.any((p < lo) | (p > hi), axis=1)  # 3D axes do not clip: mask by hand
            p[outside] = np.nan
            ax.plot(p[::st, 0], p[::st, 1], p[::st, 2], ls="-", lw=1.3, color=uav_color[u])
            if np.isfinite(p[0]).all():
                ax.scatter([p[0, 0]], [p[0, 1]], [p[0, 2]], marker="o", s=18, color=uav_color[u],
                           depthshade=False)
            if run.diverged.get((c, u)) is not None:
                ok = np.nonzero(np.isfinite(p).all(axis=1))[0]
                if ok.size:
                    q = p[ok[-1]]
                    ax.scatter([q[0]], [q[1]], [q[2]], marker="x", s=40, color=uav_color[u],
                               depthshade=False)
        # formation shape: the UAVs' positions at the same instant, joined in UAV order
        traces = [run.states[(c, u)] for u in run.uavs if (c, u) in run.states]
        if traces:
            common_end = min(float(np.nanmax(s["t"])) for s in traces)
            for j in range(int(math.floor(common_end / interval + 1e-9)) + 1):
                tj = j * interval
                shape = []
                for s in traces:
                    i = int(np.clip(np.searchsorted(s["t"], tj), 0, len(s["t"]) - 1))
                    if i > 0 and abs(s["t"][i - 1] - tj) < abs(s["t"][i] - tj):
                        i -= 1
                    shape.append([s["x"][i], s["y"][i], s["z"][i]])
                shape = np.array(shape)
                if not np.isfinite(shape).all() or np.any((shape < lo) | (shape > hi)):
                    continue
                if len(shape) >= 3:
                    shape = np.vstack([shape, shape[:1]])
                if len(shape) >= 2:
                    ax.plot(shape[:, 0], shape[:, 1], shape[:, 2], color="k", lw=0.8, alpha=0.85)
                ax.scatter(shape[:, 0], shape[:, 1], shape[:, 2], color="k", s=5, depthshade=False)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_zlim(lo[2], hi[2])
        try:
            ax.set_box_aspect(tuple(aspect))
        except AttributeError:  # matplotlib < 3.3
            pass
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        ax.set_title(run.label(c, long=True), fontsize=10,
                     color="firebrick" if run.is_diverged(c) else "black")
        ax.tick_params(labelsize=8, pad=0)

    # two legend rows: the UAVs' colours, then what the line styles mean
    uav_handles = [Line2D([], [], color=uav_color[u], lw=2, label=f"UAV {u}") for u in run.uavs]
    style_handles = [
        Line2D([], [], color="0.3", ls="-", lw=1.3, label="flown path"),
        Line2D([], [], color="0.3", ls="--", lw=0.9, label="reference (x_ref, y_ref, z_ref)"),
        Line2D([], [], color="k", lw=0.8 if len(run.uavs) > 1 else 0, marker=".",
               label=(f"formation every {interval:g} s" if len(run.uavs) > 1
                      else f"position every {interval:g} s")),
        Line2D([], [], color="0.3", ls="", marker="o", ms=4, label="start")]
    if any(run.is_diverged(c) for c in ctrls):
        style_handles.append(Line2D([], [], color="0.3", ls="", marker="x", ms=6, label="diverged"))
    per_row = 10 if ncols > 1 else 5
    uav_rows = int(math.ceil(len(uav_handles) / per_row))
    style_rows = 1 if ncols > 1 else 2
    leg_rows = uav_rows + style_rows
    h = fig.get_figheight()
    fig.legend(handles=style_handles, loc="lower center", fontsize=9, frameon=False,
               ncol=int(math.ceil(len(style_handles) / style_rows)), bbox_to_anchor=(0.5, 0.0))
    fig.legend(handles=uav_handles, loc="lower center", fontsize=9, frameon=False,
               ncol=min(len(uav_handles), per_row),
               bbox_to_anchor=(0.5, (0.05 + LEGEND_ROW_IN * style_rows) / h))
    suptitle(fig, run.title("Formation trajectories"))
    bottom = (0.35 + LEGEND_ROW_IN * leg_rows) / h
    two_line = any(run.is_diverged(c) for c in ctrls[:ncols])  # first-row titles of two lines
    fig.subplots_adjust(left=0.04, right=0.96, bottom=bottom, top=1 - (head + 0.3 + 0.2 * two_line) / h,
                        wspace=0.08, hspace=0.2)
    finish(fig, path, dpi, top_in=0, tight=False)


def controller_legend(fig, run, ctrls, extra=(), top_in=0.0):
    from matplotlib.lines import Line2D
    handles = list(extra) + [Line2D([], [], color=run.color[c], lw=1.6, marker=run.marker[c], ms=4.5,
                                    mfc="none", label=run.label(c)) for c in ctrls]
    h = fig.get_figheight()
    fig.legend(handles=handles, loc="upper center", ncol=min(len(handles), 5), fontsize=9,
               frameon=False, bbox_to_anchor=(0.5, 1 - top_in / h))
    return int(math.ceil(len(handles) / 5))


def plot_errors(run, path, dpi):
    import matplotlib.pyplot as plt
    ctrls = [c for c in run.controllers if any((c, u) in run.errors for u in run.uavs)]
    nu = len(run.uavs)
    cols = [("ex", "$e_x$ [m]"), ("ey", "$e_y$ [m]"), ("ez", "$e_z$ [m]"), ("norm", r"$\|e\|$ [m]")]
    head = head_in(run)
    rows_leg = int(math.ceil(len(ctrls) / 5))
    top_in = head + LEGEND_ROW_IN * rows_leg
    fig, axes = plt.subplots(nu, 4, figsize=(14, 2.0 * nu + top_in + 0.4), sharex=True, squeeze=False)
    for r, u in enumerate(run.uavs):
        for k, (col, lab) in enumerate(cols):
            ax = axes[r][k]
            kept, every = [], []
            for c in ctrls:
                e = run.errors.get((c, u))
                if e is None:
                    continue
                ax.plot(e["t"], e[col], gid=gid(controller=c, uav=u, quantity=col), **run.style(c, ctrls))
                every.append(e[col])
                if run.diverged.get((c, u)) is not None:
                    mark_end(ax, e["t"], e[col], run.color[c])
                    ax.axvline(run.diverged[(c, u)], color=run.color[c], ls=":", lw=1.0)
                else:
                    kept.append(e[col])
            readable_limits(ax, kept, every)
            ax.axhline(0, color="0.6", lw=0.5, zorder=0)
            ax.grid(True, lw=0.3, alpha=0.6)
            ax.tick_params(labelsize=9)
            div = [c for c in ctrls if run.diverged.get((c, u)) is not None]
            title = f"UAV {u}: {lab.split(' [')[0]}"
            if div:
                title += (" (diverged: " + ", ".join(DISPLAY.get(c, c) for c in div) + ")" if len(div) <= 2
                          else f" ({len(div)} diverged)")
            ax.set_title(title, fontsize=9, color="firebrick" if div else "black")
            ax.set_ylabel(lab, fontsize=9)
            if r == nu - 1:
                ax.set_xlabel("t [s]", fontsize=9)
    suptitle(fig, run.title(r"Tracking errors $e = \xi - \xi_d$"))
    controller_legend(fig, run, ctrls, top_in=head)
    finish(fig, path, dpi, top_in=top_in)


def reference_disturbance(run, u):
    """The true disturbance on UAV u: from the longest trace (a run that did not diverge)."""
    best = None
    for c in run.controllers:
        d = run.dist.get((c, u))
        if d is None:
            continue
        if best is None or len(d["t"]) > len(run.dist[(best, u)]["t"]):
            best = c
    return best


def is_estimating(run, c):
    import numpy as np
    for u in run.uavs:
        d = run.dist.get((c, u))
        if d is None:
            continue
        for k in ("dhat_x", "dhat_y", "dhat_z"):
            v = d[k]
            if np.any(v[np.isfinite(v)] != 0):
                return True
    return False


def plot_disturbance(run, path, dpi):
    import numpy as np
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    est = [c for c in run.controllers if is_estimating(run, c)]
    nu = len(run.uavs)
    head = head_in(run)
    true_handle = Line2D([], [], color="k", lw=1.8, label="true $d$")
    # markers only to tell several estimates apart (one estimate: the dashed line alone)
    est_marker = {c: run.marker[c] if len(est) > 1 else "" for c in est}
    est_handles = [Line2D([], [], color=run.color[c], lw=1.2, ls="--", marker=est_marker[c], ms=4.5,
                          mfc="none", label=rf"{run.label(c)} estimate $\hat d$") for c in est]
    other_true = []
    rows_leg = int(math.ceil((1 + len(est)) / 5))
    top_in = head + LEGEND_ROW_IN * rows_leg
    fig, axes = plt.subplots(nu, 3, figsize=(13, 2.0 * nu + top_in + 0.4), sharex=True, squeeze=False)
    for r, u in enumerate(run.uavs):
        ref = reference_disturbance(run, u)
        for k, ax_name in enumerate("xyz"):
            ax = axes[r][k]
            truth, estimates = [], []
            if ref is not None:
                d = run.dist[(ref, u)]
                ax.plot(d["t"], d["d" + ax_name], color="k", lw=1.8, zorder=2,
                        gid=gid(controller=ref, uav=u, quantity="d" + ax_name))
                truth.append(d["d" + ax_name])
                # a disturbance that depends on the flight differs between controllers: show it
                for c in run.controllers:
                    o = run.dist.get((c, u))
                    if c == ref or o is None:
                        continue
                    m = min(len(o["t"]), len(d["t"]))
                    a, b = o["d" + ax_name][:m], d["d" + ax_name][:m]
                    tol = 1e-6 * (1 + np.nanmax(np.abs(b))) if m and np.isfinite(b).any() else 1e-6
                    if m and np.nanmax(np.abs(a - b), initial=0.0) > tol:
                        ax.plot(o["t"], o["d" + ax_name], color=run.color[c], lw=0.9, ls=":")
                        if c not in other_true:
                            other_true.append(c)
            for c in est:
                o = run.dist.get((c, u))
                if o is None:
                    continue
                v = o["dhat_" + ax_name]
                st = run.style(c, est, lw=1.2)
                st["zorder"] += 1
                st["marker"] = est_marker[c]
                ax.plot(o["t"], v, ls="--", gid=gid(controller=c, uav=u, quantity="dhat_" + ax_name), **st)
                estimates.append(v)
                if run.diverged.get((c, u)) is not None:
                    mark_end(ax, o["t"], v, run.color[c])
                    ax.axvline(run.diverged[(c, u)], color=run.color[c], ls=":", lw=1.0)
            clip_to_truth(ax, truth, estimates)
            ax.grid(True, lw=0.3, alpha=0.6)
            ax.tick_params(labelsize=9)
            ax.set_title(f"UAV {u}: $d_{ax_name}$" + (f" and $\\hat d_{ax_name}$" if est else ""),
                         fontsize=9)
            ax.set_ylabel(f"force {ax_name} [N]", fontsize=9)
            if r == nu - 1:
                ax.set_xlabel("t [s]", fontsize=9)
    extra = [true_handle] + est_handles + [
        Line2D([], [], color=run.color[c], lw=0.9, ls=":", label=f"true $d$ in the {run.label(c)} run")
        for c in other_true]
    h = fig.get_figheight()
    fig.legend(handles=extra, loc="upper center", ncol=min(len(extra), 5), fontsize=9, frameon=False,
               bbox_to_anchor=(0.5, 1 - head / h))
    what = r"Disturbance $d$ and its estimates $\hat d$ (force, N)" if est else \
        "Disturbance d (force, N) — no controller estimates it"
    suptitle(fig, run.title(what))
    finish(fig, path, dpi, top_in=top_in)


def plot_wind(run, path, dpi):
    import matplotlib.pyplot as plt
    u = run.uavs[0]
    ref = reference_disturbance(run, u)
    fig, axes = plt.subplots(3, 1, figsize=(9, 6.6), sharex=True)
    colors = ["tab:red", "tab:green", "tab:blue"]
    for k, ax_name in enumerate("xyz"):
        ax = axes[k]
        if ref is not None:
            d = run.dist[(ref, u)]
            ax.plot(d["t"], d["d" + ax_name], color=colors[k], lw=1.5)
        ax.axhline(0, color="0.6", lw=0.5, zorder=0)
        ax.grid(True, lw=0.3, alpha=0.6)
        ax.set_ylabel(f"$d_{ax_name}$ [N]")
    axes[-1].set_xlabel("t [s]")
    sub = ""
    if ref is not None:
        sub = f"true disturbance force on UAV {u}"
        if run.diverged.get((ref, u)) is not None:
            sub += f" (every run diverged; shown up to {run.diverged[(ref, u)]:.3g} s)"
    suptitle(fig, f"Wind profile — {run.name}" + (f"\n{sub}" if sub else ""))
    finish(fig, path, dpi, top_in=0.12 + 0.24 * (1 + bool(sub)))


def plot_errors_norm(run, path, dpi):
    import numpy as np
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    ctrls = [c for c in run.controllers if any((c, u) in run.errors for u in run.uavs)]
    # the legend's width (right of the axes) from its longest label: 9 pt, about 0.075 in a character
    right_in = max(2.3, 0.5 + 0.075 * max([len(run.label(c)) for c in ctrls] + [16]))
    fig, ax = plt.subplots(figsize=(10 + right_in - 2.3, 6.2))
    ls = {u: UAV_LINESTYLES[k % len(UAV_LINESTYLES)] for k, u in enumerate(run.uavs)}
    drawn = False
    for c in ctrls:
        for u in run.uavs:
            e = run.errors.get((c, u))
            if e is None:
                continue
            v = np.where(e["norm"] > 0, e["norm"], np.nan)
            if np.isfinite(v).any():
                drawn = True
            ax.plot(e["t"], v, ls=ls[u], gid=gid(controller=c, uav=u, quantity="norm"),
                    **run.style(c, ctrls))
            if run.diverged.get((c, u)) is not None:
                mark_end(ax, e["t"], v, run.color[c])
    if drawn:
        ax.set_yscale("log")
    if run.settle_time is not None and run.settle_time > 0:
        ax.axvline(run.settle_time, color="0.5", lw=0.8, ls="--")
        ax.text(run.settle_time, 1.0, settle_words(run.settle_time), transform=ax.get_xaxis_transform(),
                fontsize=9, color="0.35", va="top", ha="left")
    ax.grid(True, which="major", lw=0.4, alpha=0.7)
    ax.grid(True, which="minor", lw=0.2, alpha=0.4)
    ax.set_xlabel("t [s]")
    ax.set_ylabel(r"$\|e\|$ [m] (log scale)")
    # one legend outside the axes, right: it never hides a trace, whatever the data
    handles = [Line2D([], [], color=run.color[c], lw=1.6, marker=run.marker[c], ms=4.5, mfc="none",
                      label=run.label(c)) for c in ctrls]
    if len(run.uavs) > 1:
        handles += [Line2D([], [], ls="", label=" "), Line2D([], [], ls="", label="UAV (line style)")]
        handles += [Line2D([], [], color="0.2", ls=ls[u], lw=1.2, label=f"UAV {u}") for u in run.uavs]
    fig.legend(handles=handles, loc="upper left", fontsize=9, frameon=False,
               title="controller (colour)" if len(run.uavs) > 1 else f"controller (UAV {run.uavs[0]})",
               title_fontsize=9, bbox_to_anchor=(1 - right_in / fig.get_figwidth() + 0.01,
                                                 1 - (head_in(run) + 0.2) / fig.get_figheight()))
    suptitle(fig, run.title("Tracking error norm |e|, every UAV and controller"))
    finish(fig, path, dpi, top_in=head_in(run), right_in=right_in)


PHASE_KIND_COLORS = {"takeoff": "0.85", "approach": "0.85", "transition": "#f6c89f"}
SNAPSHOT_COLORS = ["indigo", "darkgoldenrod", "teal", "sienna", "olivedrab", "slateblue"]  # not tab10 (UAVs)
PHASE_FORMATION_COLORS = ["#cfe3f5", "#d5ecd0", "#e6dcf0", "#f3e3c3", "#d6eeee", "#f0d6de"]


def phase_colors(run):
    """A background colour per phase: grey for take-off, orange for transitions, and one pale
    colour per formation name."""
    names, colors = [], {}
    for name, kind, _, _ in run.phases:
        if kind in PHASE_KIND_COLORS:
            colors[name] = PHASE_KIND_COLORS[kind]
        else:
            if name not in names:
                names.append(name)
            colors[name] = PHASE_FORMATION_COLORS[names.index(name) % len(PHASE_FORMATION_COLORS)]
    return colors


def box_faces(lo, hi):
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    v = [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0),
         (x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)]
    idx = [(0, 1, 2, 3), (4, 5, 6, 7), (0, 1, 5, 4), (2, 3, 7, 6), (1, 2, 6, 5), (0, 3, 7, 4)]
    return [[v[i] for i in f] for f in idx]


def plot_mission_3d(run, path, dpi):
    import numpy as np
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection
    ctrls = [c for c in run.controllers if any((c, u) in run.states for u in run.uavs)]
    if not ctrls:
        raise InputError(f"{run.dir}/states.csv: no trajectories")
    n = len(ctrls)
    ncols = min(n, 2) if n <= 4 else 3
    nrows = int(math.ceil(n / ncols))
    head = head_in(run)
    fig = plt.figure(figsize=(6.4 * ncols, 4.9 * nrows + head + 0.9))
    uav_color = {u: plt.cm.tab10(k % 10) for k, u in enumerate(run.uavs)}
    colors = phase_colors(run)
    # the snapshots' colours: black for take-off, red for transitions, one per formation
    dark, k_form = {}, 0
    for name, kind, _, _ in run.phases:
        if name in dark:
            continue
        if kind in ("takeoff", "approach"):
            dark[name] = "k"
        elif kind == "transition":
            dark[name] = "magenta"
        else:
            dark[name] = SNAPSHOT_COLORS[k_form % len(SNAPSHOT_COLORS)]
            k_form += 1

    pts = []
    for c in ctrls:
        for u in run.uavs:
            s = run.states.get((c, u))
            if s is not None and run.diverged.get((c, u)) is None:
                pts.append(np.column_stack([s["x_ref"], s["y_ref"], s["z_ref"]]))
                pts.append(np.column_stack([s["x"], s["y"], s["z"]]))
    for _, lo_b, hi_b in run.scene:
        pts.append(np.array([lo_b, hi_b]))
    if not pts:  # everything diverged: the references still give the box
        for c in ctrls:
            for u in run.uavs:
                s = run.states.get((c, u))
                if s is not None:
                    pts.append(np.column_stack([s["x_ref"], s["y_ref"], s["z_ref"]]))
    allp = np.vstack(pts)
    allp = allp[np.all(np.isfinite(allp), axis=1)]
    lo, hi = allp.min(axis=0), allp.max(axis=0)
    pad = np.maximum(0.05 * (hi - lo).max(), 0.5)
    lo, hi = lo - pad, hi + pad
    lo[2] = min(lo[2], 0.0)
    span = hi - lo

    # snapshot times: the middle of every phase, and more along long ones (about 14 in all)
    t_end = max(e for _, _, _, e in run.phases) if run.phases else 0.0
    every = max(t_end / 14.0, 1e-9)
    snaps = []
    for name, kind, a, b in run.phases:
        k = max(1, int(round((b - a) / every)))
        snaps += [(a + (j + 0.5) * (b - a) / k, name) for j in range(k)]

    for k, c in enumerate(ctrls):
        ax = fig.add_subplot(nrows, ncols, k + 1, projection="3d")
        for name, lo_b, hi_b in run.scene:
            ax.add_collection3d(Poly3DCollection(box_faces(lo_b, hi_b), facecolor="0.6", edgecolor="0.35",
                                                 linewidths=0.4, alpha=0.35))
        traces = {u: run.states[(c, u)] for u in run.uavs if (c, u) in run.states}
        for u, s in traces.items():
            st = decimate(len(s["t"]), 3000)
            p = np.column_stack([s["x"], s["y"], s["z"]])
            p[np.any((p < lo) | (p > hi), axis=1)] = np.nan
            ax.plot(p[::st, 0], p[::st, 1], p[::st, 2], lw=0.8, color=uav_color[u], alpha=0.9)
            if run.diverged.get((c, u)) is not None:
                ok = np.nonzero(np.isfinite(p).all(axis=1))[0]
                if ok.size:
                    q = p[ok[-1]]
                    ax.scatter([q[0]], [q[1]], [q[2]], marker="x", s=40, color=uav_color[u], depthshade=False)
        for tj, name in snaps:
            shape = []
            for u, s in traces.items():
                if len(s["t"]) == 0 or s["t"][-1] < tj - 1e-9:
                    shape = []
                    break
                i = int(np.clip(np.searchsorted(s["t"], tj), 0, len(s["t"]) - 1))
                shape.append([s["x"][i], s["y"][i], s["z"][i]])
            shape = np.array(shape)
            if len(shape) == 0 or not np.isfinite(shape).all() or np.any((shape < lo) | (shape > hi)):
                continue
            ring = np.vstack([shape, shape[:1]]) if len(shape) >= 3 else shape
            ax.plot(ring[:, 0], ring[:, 1], ring[:, 2], color=dark[name], lw=1.2)
            ax.scatter(shape[:, 0], shape[:, 1], shape[:, 2], color=dark[name], s=9, depthshade=False)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_zlim(lo[2], hi[2])
        try:
            ax.set_box_aspect(tuple(np.maximum(span, 0.3 * span.max())))
        except AttributeError:
            pass
        ax.view_init(elev=24, azim=-62)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        ax.tick_params(labelsize=8, pad=0)
        ax.set_title(run.label(c, long=True), fontsize=10, color="firebrick" if run.is_diverged(c) else "black")
    handles = [Line2D([], [], color=uav_color[u], lw=2, label=f"UAV {u}") for u in run.uavs]
    seen = []
    for name, kind, _, _ in run.phases:
        if name not in seen:
            seen.append(name)
            handles.append(Line2D([], [], color=dark[name], lw=1.2, marker=".", label=f"snapshot: {name}"))
    if run.scene:
        handles.append(Patch(facecolor="0.6", edgecolor="0.35", alpha=0.5, label="scene (scene.boxes)"))
    h = fig.get_figheight()
    rows = int(math.ceil(len(handles) / 6))
    fig.legend(handles=handles, loc="lower center", ncol=min(6, len(handles)), fontsize=9, frameon=False)
    suptitle(fig, run.title("Mission: paths and formation snapshots per phase"))
    fig.subplots_adjust(left=0.02, right=0.98, bottom=(0.2 + LEGEND_ROW_IN * rows) / h,
                        top=1 - (head + 0.35) / h, wspace=0.05, hspace=0.12)
    finish(fig, path, dpi, top_in=0, tight=False)


def plot_phases_errors(run, path, dpi):
    import numpy as np
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    ctrls = [c for c in run.controllers if any((c, u) in run.errors for u in run.uavs)]
    n = max(1, len(ctrls))
    head = head_in(run)
    fig, axes = plt.subplots(n, 1, figsize=(11, 2.1 * n + head + 0.8), sharex=True, squeeze=False)
    colors = phase_colors(run)
    ls = {u: UAV_LINESTYLES[k % len(UAV_LINESTYLES)] for k, u in enumerate(run.uavs)}
    uav_color = {u: plt.cm.tab10(k % 10) for k, u in enumerate(run.uavs)}
    for k, c in enumerate(ctrls):
        ax = axes[k][0]
        for name, kind, a, b in run.phases:
            ax.axvspan(a, b, color=colors[name], lw=0, zorder=0)
        drawn = False
        for u in run.uavs:
            e = run.errors.get((c, u))
            if e is None:
                continue
            v = np.where(e["norm"] > 0, e["norm"], np.nan)
            drawn = drawn or bool(np.isfinite(v).any())
            ax.plot(e["t"], v, color=uav_color[u], ls=ls[u], lw=0.8, zorder=2,
                    gid=gid(controller=c, uav=u, quantity="norm"))
            if run.diverged.get((c, u)) is not None:
                mark_end(ax, e["t"], v, uav_color[u])
        if drawn:
            ax.set_yscale("log")
        t_all = max((b for _, _, _, b in run.phases), default=1.0) or 1.0
        for j, (name, kind, a, b) in enumerate(run.phases):
            means = [run.phase_means.get((c, u, name), float("nan")) for u in run.uavs]
            means = [m for m in means if m == m]
            label = name if k == 0 else ""
            mean = sum(means) / len(means) if means else None
            value = "-" if mean is None else (f"{1000 * mean:.3g} mm" if mean < 1 else f"{mean:.3g} m")
            txt = (label + "\n" if label else "") + value
            y = 0.97 if (b - a) > 0.08 * t_all or j % 2 == 0 else 0.62  # narrow neighbours: staggered
            ax.text((a + b) / 2, y, txt, transform=ax.get_xaxis_transform(), ha="center", va="top",
                    fontsize=6.5, color="0.25", zorder=3, clip_on=True)
        ax.grid(True, which="major", axis="y", lw=0.4, alpha=0.6)
        ax.set_ylabel(r"$\|e\|$ [m]")
        ax.set_title(run.label(c), fontsize=9, loc="left", color="firebrick" if run.is_diverged(c) else "black")
    axes[-1][0].set_xlabel("t [s]")
    handles = [Line2D([], [], color=uav_color[u], ls=ls[u], lw=1.2, label=f"UAV {u}") for u in run.uavs]
    fig.legend(handles=handles, loc="lower center", ncol=min(10, len(handles)), fontsize=9, frameon=False)
    suptitle(fig, run.title("Tracking error |e| per phase (band text: mean |e| over the UAVs)"))
    finish(fig, path, dpi, top_in=head, bottom_in=0.35)


def run_labels(runs):
    """A legend name per run: its folder's name, with the scenario's name when that differs;
    the folder's path when two runs would otherwise share a name."""
    labels = []
    for run in runs:
        base = os.path.basename(os.path.normpath(run.dir))
        labels.append(base if run.name in ("", base) else f"{base} ({run.name})")
    if len(set(labels)) < len(labels):
        labels = [os.path.normpath(run.dir) + ("" if run.name in ("", os.path.basename(os.path.normpath(run.dir)))
                                               else f" ({run.name})") for run in runs]
    return labels


def plot_overlay(runs, path, dpi):
    """|e| of several runs in one figure: one row per controller, every UAV; the run is told by
    colour and marker, the UAV by line style; the legend names each run."""
    import numpy as np
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    labels = run_labels(runs)
    ctrls, uavs = [], []
    for run in runs:
        ctrls += [c for c in run.controllers if c not in ctrls and any((c, u) in run.errors for u in run.uavs)]
        uavs += [u for u in run.uavs if u not in uavs]
    uavs.sort()
    if not ctrls:
        raise InputError(f"{runs[0].dir}/errors.csv: no tracking errors to overlay")
    nr, n = len(runs), len(ctrls)
    ls = {u: UAV_LINESTYLES[k % len(UAV_LINESTYLES)] for k, u in enumerate(uavs)}
    color = [RUN_COLORS[j % len(RUN_COLORS)] for j in range(nr)]
    marker = [RUN_MARKERS[j % len(RUN_MARKERS)] for j in range(nr)]
    right_in = 3.2
    head = 0.12 + 0.24 * 2
    fig, axes = plt.subplots(n, 1, figsize=(11 + right_in - 2.3, 2.5 * n + head + 0.6), sharex=True, squeeze=False)
    settles = sorted({r.settle_time for r in runs if r.settle_time is not None and r.settle_time > 0})
    for k, c in enumerate(ctrls):
        ax = axes[k][0]
        drawn, div = False, []
        for j, run in enumerate(runs):
            for u in uavs:
                e = run.errors.get((c, u))
                if e is None:
                    continue
                v = np.where(e["norm"] > 0, e["norm"], np.nan)
                drawn = drawn or bool(np.isfinite(v).any())
                ax.plot(e["t"], v, color=color[j], ls=ls[u], marker=marker[j], ms=4.5, mew=1.0, mfc="none",
                        markevery=(MARKER_SPACING * (j + 0.5) / nr, MARKER_SPACING),
                        lw=1.0 + 0.6 * (nr - 1 - j) / max(1, nr - 1), zorder=2 + 0.01 * j,
                        gid=gid(run=labels[j], folder=run.dir, controller=c, uav=u, quantity="norm"))
                if run.diverged.get((c, u)) is not None:
                    mark_end(ax, e["t"], v, color[j])
            if run.is_diverged(c):
                div.append(f"{labels[j]} diverged: {run.first_divergence(c)}")
        if drawn:
            ax.set_yscale("log")
        for t in settles:
            ax.axvline(t, color="0.5", lw=0.8, ls="--")
            if k == 0:
                ax.text(t, 1.0, settle_words(t), transform=ax.get_xaxis_transform(),
                        fontsize=9, color="0.35", va="top", ha="left")
        ax.grid(True, which="major", lw=0.4, alpha=0.7)
        ax.grid(True, which="minor", lw=0.2, alpha=0.4)
        ax.set_ylabel(r"$\|e\|$ [m]")
        ax.set_title(DISPLAY.get(c, c) + (" — " + "; ".join(div) if div else ""), loc="left",
                     color="firebrick" if div else "black")
    axes[-1][0].set_xlabel("t [s]")
    handles = [Line2D([], [], color=color[j], lw=1.6, marker=marker[j], ms=4.5, mfc="none", label=labels[j])
               for j in range(nr)]
    if len(uavs) > 1:
        handles += [Line2D([], [], ls="", label=" "), Line2D([], [], ls="", label="UAV (line style)")]
        handles += [Line2D([], [], color="0.2", ls=ls[u], lw=1.2, label=f"UAV {u}") for u in uavs]
    fig.legend(handles=handles, loc="upper left", frameon=False, title="run (colour, marker)",
               bbox_to_anchor=(1 - right_in / fig.get_figwidth() + 0.01, 1 - (head + 0.2) / fig.get_figheight()))
    suptitle(fig, f"Tracking error norm |e| of {nr} runs overlaid\n"
                  + " vs ".join(labels if sum(map(len, labels)) < 110 else [f"{nr} runs (legend)"]))
    finish(fig, path, dpi, top_in=head, right_in=right_in)


# ----------------------------------------------------------------------------------------
USAGE = f"{PROG} RESULTS_DIR [--out FIG_DIR] [--dpi N] | {PROG} RUN_A RUN_B [...] --overlay [--out FIG_DIR]"


def main():
    ap = formation_py.ArgumentParser(usage=USAGE.replace(PROG, "%(prog)s") + " [--manifest FILE]", prog=PROG,
                                     description="Figures like the paper's from one formation_sim output folder.")
    ap.add_argument("results_dirs", nargs="+", metavar="RESULTS_DIR",
                    help="a formation_sim output folder (several with --overlay)")
    ap.add_argument("--out", metavar="FIG_DIR",
                    help="where the PNGs go (default RESULTS_DIR/figures; with --overlay the first's)")
    ap.add_argument("--dpi", type=int, default=100, help="resolution of the PNGs (default 100)")
    ap.add_argument("--overlay", action="store_true",
                    help="draw the runs of two or more folders in one figure (overlay_errors_norm.png)")
    ap.add_argument("--manifest", metavar="FILE",
                    help="also write FILE: JSON, what each figure draws (titles, legends, lines)")
    args = ap.parse_args()
    if not 20 <= args.dpi <= 600:
        fail(f"--dpi {args.dpi}: expected 20 to 600")
    if args.overlay and len(args.results_dirs) < 2:
        fail(f"--overlay needs two or more RESULTS_DIR, got {len(args.results_dirs)} (usage: {USAGE})")
    if not args.overlay and len(args.results_dirs) > 1:
        fail(f"{len(args.results_dirs)} RESULTS_DIR given: several folders are drawn together with --overlay "
             f"(usage: {USAGE})")
    try:
        for d in args.results_dirs:
            check_inputs(d)  # before anything slow: bad input is reported at once
    except InputError as e:
        fail(e)
    ensure_matplotlib()
    global MANIFEST
    if args.manifest:
        MANIFEST = []
    import matplotlib.pyplot as plt
    # sizes read at the default 100 dpi (tick labels 9 pt, not matplotlib's 8.1)
    plt.rcParams.update({"font.size": 10, "axes.titlesize": 10, "axes.labelsize": 10,
                         "xtick.labelsize": 9, "ytick.labelsize": 9, "legend.fontsize": 9,
                         "savefig.facecolor": "white"})

    try:
        runs = [Run(d) for d in args.results_dirs]
    except InputError as e:
        fail(e)
    run = runs[0]
    out = args.out or os.path.join(args.results_dirs[0], "figures")
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as e:
        fail(f"{out}: cannot create the folder: {e.strerror}", 1)
    if args.overlay:
        name = os.path.join(out, "overlay_errors_norm.png")
        try:
            plot_overlay(runs, name, args.dpi)
        except InputError as e:
            fail(e)
        except OSError as e:
            fail(f"{name}: cannot write: {e.strerror}", 1)
        write_manifest(args.manifest)
        print(f"{PROG}: wrote overlay_errors_norm.png to {out}/ ({len(runs)} runs: "
              f"{', '.join(run_labels(runs))})")
        return
    plots = [(plot_trajectories, "trajectories_3d.png"), (plot_errors, "errors.png"),
             (plot_disturbance, "disturbance.png"), (plot_wind, "wind.png"),
             (plot_errors_norm, "errors_norm.png")]
    if run.is_mission:  # a take-off, a formation change or a scene (not every run's approach phase)
        plots += [(plot_mission_3d, "mission_3d.png"), (plot_phases_errors, "phases_errors.png")]
    for fn, name in plots:
        try:
            fn(run, os.path.join(out, name), args.dpi)
        except InputError as e:
            fail(e)
        except OSError as e:
            fail(f"{os.path.join(out, name)}: cannot write: {e.strerror}", 1)
    write_manifest(args.manifest)
    print(f"{PROG}: wrote {len(plots)} figures to {out}/ "
          f"({len(run.controllers)} controller(s), {len(run.uavs)} UAV(s))")


def write_manifest(path):
    import json
    if path is None:
        return
    try:
        write_atomically(path, json.dumps({"figures": MANIFEST}, indent=1, sort_keys=True) + "\n")
    except OSError as e:
        fail(f"{path}: cannot write: {e.strerror}", 1)


if __name__ == "__main__":
    try:
        main()
    except KeyboardInterrupt:
        sys.exit(130)
    except Exception as e:  # a bug: still one line, but say where (set the variable for a traceback)
        if os.environ.get("FORMATION_PLOT_DEBUG"):
            raise
        tb = e.__traceback__
        while tb.tb_next:
            tb = tb.tb_next
        fail(f"internal error: {type(e).__name__}: {e} (line {tb.tb_lineno}; "
             f"set FORMATION_PLOT_DEBUG=1 for a traceback)", 1)
