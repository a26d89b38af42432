#!/usr/bin/env python3
"""The numbers of docs/reproduction.md, computed from formation_sim output folders.

usage: analyze_reproduction.py RESULTS_DIR... [--out FILE.md] [--tol LIST] [--window S]
                               [--skip S] [--dhat-rel F] [--dhat-abs N]

Reads errors.csv, disturbance.csv, states.csv, summary.csv and scenario.yaml (columns as in
INTERFACES.md) of each folder and writes one markdown report: for every folder

  A. the run: vehicle, coupling, attitude substeps, thrust limits, the vertical wind
     against the weight m g;
  B. the metrics of summary.csv per controller and UAV, the largest |e| of the whole trace,
     and the ranking of the controllers by settled RMS error (mean over the UAVs;
     a controller with a diverged UAV is ranked after those without);
  C. convergence: per controller, UAV and wind interval (from t = 0 and from each wind
     change: a step, a rectangle edge, a gust start or end; sines are not changes), the
     time after the interval's start from which |e| stays below each tolerance of --tol
     until the next change ("—": not reached), and the peak |e| in the interval;
  D. the disturbance estimate (controllers whose dhat is not identically zero): per step of
     the wind, the step size |delta d|, the time after the step from which |dhat - d| stays
     within max(dhat-rel |delta d|, dhat-abs) and within dhat-abs until the next change,
     the peak |dhat - d| and the RMS |dhat - d| between steps (from --skip s after the step
     to the next change);
  E. constant-wind phases (only constant, step and rectangle components active): the mean
     error per axis over the last --window s of each phase (starting no earlier than --skip s
     after the phase starts) against the steady states the control laws predict:
       BSMC (bsmc_position.hpp)  e = (D/m - c1 sign(D)) / (c2 (gamma + lambda)),
       SMC  (smc_position.hpp)   e = (D/m - k_s sign(D)) / (k_p lambda),
       (inside the boundary layer: D/m / ((gamma + lambda)(c2 + c1/eps)), D/m / (lambda (k_p + k_s/eps)))
       MPC  (mpc_position.hpp)   e = (D/m) / K_p, K_p the position gain of the unconstrained
                                 MPC's first input, computed here from gains.mpc;
       RBF-BSMC                  no closed form (the estimate removes the offset);
  F. the RBF network (when rbf_bsmc ran): the hidden layer at each UAV's initial state
     (|h|^2, sum h, neurons with h_j > 0.2), the per-step estimator gain a |h|^2, the
     integral gain a |h|^2 / dt it amounts to (and / (1 - beta) with the momentum), the
     initial estimate W0^T h (the initial weights drawn by the formation module's controller,
     UavModel.make_data with the UAV's seed, as formation_sim draws them) and, as a check of that, the first
     step's estimate predicted from it against the logged one; |h|^2 along the flown path;
     the discrete leakage bound |s| < 2 (1 + beta) / (a eta) beyond which Algorithm 1's
     weights grow without bound, when |s| (rebuilt from e) first exceeds it, the largest
     |dhat| and the samples with a non-finite dhat; and, at the end of each wind interval,
     the leakage cap |h|^2 / eta (with s != 0 the update is stationary only where
     |D_hat| = |h|^2 / eta) against |d| / m;
  G. thrust: per controller and UAV, the samples with ft < 0, the sign changes of ft
     between consecutive samples, the samples at a thrust limit, the largest |ft|.
A last section compares the folders: mean settled RMS error per controller, and the
ratio BSMC / RBF-BSMC.

Defaults: --tol 0.05,0.01 (m), --window 2 (s), --skip 1 (s), --dhat-rel 0.1, --dhat-abs 0.5 (N).
Without --out the report goes to standard output.

Exit status: 0 done; 2 bad input (missing folder or file, wrong columns, unreadable values,
a scenario.yaml formation_sim's loader refuses); 1 anything else. Every error is one line
on stderr. Needs numpy and the formation Python module (PYTHONPATH=build/python: scenario.yaml
is read by its loader, the wind by its wind model, the RBF weights drawn by its controller);
when the interpreter running it lacks numpy it re-runs itself under /usr/bin/python3 (Debian's
python3-numpy), as plot_results.py does for matplotlib.
"""

import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import formation_py  # noqa: E402
from formation_py import InputError, ensure_modules, importable  # noqa: E402

PROG = "analyze_reproduction.py"
REEXEC_GUARD = "FORMATION_ANALYZE_REPRODUCTION_REEXEC"
NONE = "—"
DISPLAY = {"rbf_bsmc": "RBF-BSMC", "bsmc": "BSMC", "smc": "SMC", "mpc": "MPC"}

COLUMNS = formation_py.OUTPUT_COLUMNS
MPC_KNOWN_KEYS = {"horizon", "prediction_dt", "q_position", "q_velocity", "r_input", "terminal_weight",
                  "u_min", "u_max", "max_iterations", "tolerance", "warm_start"}


def fail(msg, status=2):
    formation_py.fail(PROG, msg, status)


def ensure_numpy():
    ensure_modules(PROG, __file__, importable("numpy"), "numpy", REEXEC_GUARD)


# ----------------------------------------------------------------------------------------
# input
# ----------------------------------------------------------------------------------------
def read_csv(folder, name):
    import numpy as np
    path = os.path.join(folder, name)
    if not os.path.isfile(path):
        raise InputError(f"{path}: missing (is {folder} a formation_sim output folder?)")
    want = COLUMNS[name]
    num = want[2:]  # after controller, uav
    groups = {}
    for line, r in formation_py.read_csv(path, want):
        try:
            key = (r["controller"], int(r["uav"]))
            vals = [float(r[c]) if r[c] != "" else math.nan for c in num]
        except ValueError:
            raise InputError(f"{path}:{line}: a value is not a number")
        groups.setdefault(key, []).append(vals)
    out = {}
    for key, rows in groups.items():
        arr = np.array(rows, dtype=float)
        out[key] = {c: arr[:, k] for k, c in enumerate(num)}
    if not out:
        raise InputError(f"{path}: no data rows")
    return out


def read_summary(folder):
    path = os.path.join(folder, "summary.csv")
    if not os.path.isfile(path):
        raise InputError(f"{path}: missing (is {folder} a formation_sim output folder?)")
    rows = []
    for line, r in formation_py.read_csv(path, COLUMNS["summary.csv"]):
        try:
            d = {"controller": r["controller"], "uav": int(r["uav"])}
            for c in COLUMNS["summary.csv"][2:]:
                d[c] = float(r[c]) if r[c] else None
        except ValueError:
            raise InputError(f"{path}:{line}: a value is not a number")
        rows.append(d)
    if not rows:
        raise InputError(f"{path}: no data rows")
    return rows


def import_formation():
    """The formation Python module (PYTHONPATH=build/python): its strict loader reads
    scenario.yaml, its controllers draw the RBF network's initial weights."""
    try:
        import formation  # noqa: F401
    except ImportError as e:
        raise InputError(f"cannot import the formation module ({e}): build it and set PYTHONPATH=build/python")
    return sys.modules["formation"]


def read_scenario(folder):
    """(the scenario as nested dicts, every default filled in; the formation.Scenario) of the
    folder's scenario.yaml, read by formation_sim's own loader (its warnings, already issued
    when the run was made, are not repeated)."""
    import warnings
    path = os.path.join(folder, "scenario.yaml")
    if not os.path.isfile(path):
        raise InputError(f"{path}: missing (formation_sim writes it with every run)")
    formation = import_formation()
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", formation.ScenarioWarning)
            sc = formation.load_scenario(path)
    except formation.ScenarioError as e:
        raise InputError(f"not a formation_sim scenario.yaml: {e}")
    except OSError as e:
        raise InputError(f"{path}: cannot read it: {e.strerror or e}")
    return sc.to_dict(), sc


# ----------------------------------------------------------------------------------------
# formatting
# ----------------------------------------------------------------------------------------
def g(v, digits=3):
    """digits significant digits, or NONE."""
    if v is None:
        return NONE
    try:
        v = float(v)
    except (TypeError, ValueError):
        return str(v)
    if math.isnan(v):
        return "nan"
    if math.isinf(v):
        return "inf" if v > 0 else "-inf"
    if v == 0:
        return "0"
    if abs(v) >= 1e6 or abs(v) < 1e-4:
        return f"{v:.{digits - 1}e}"
    return f"{v:.{digits}g}" if abs(v) >= 10 ** (digits - 1) else f"{v:#.{digits}g}".rstrip(".")


def vec(v, digits=3):
    return "[" + ", ".join(g(x, digits) for x in v) + "]"


def md_table(head, rows, right=None):
    right = right or [i > 0 for i in range(len(head))]
    rows = [[str(c) for c in r] for r in rows]
    w = [max([len(h)] + [len(r[i]) for r in rows]) for i, h in enumerate(head)]
    fmt_row = lambda cells: "| " + " | ".join(c.rjust(w[i]) if right[i] else c.ljust(w[i])
                                              for i, c in enumerate(cells)) + " |"
    sep = "| " + " | ".join(("-" * (w[i] - 1) + ":") if right[i] else "-" * w[i] for i in range(len(head))) + " |"
    return [fmt_row(head), sep] + [fmt_row(r) for r in rows]


def name_of(c):
    return DISPLAY.get(c, c)


# ----------------------------------------------------------------------------------------
# the scenario: wind changes, constant phases, gains
# ----------------------------------------------------------------------------------------
def wind_events(scen):
    """[(time, jump vector or None, label)]: the instants the wind changes (not sines)."""
    ev = []
    for w in scen.get("wind") or []:
        typ, amp = w.get("type"), [float(a) for a in w.get("amplitude", [0, 0, 0])]
        if typ == "step":
            ev.append((float(w["start"]), amp, "step"))
        elif typ == "rectangle":
            s, d = float(w["start"]), float(w["duration"])
            ev.append((s, amp, "rectangle start"))
            ev.append((s + d, [-a for a in amp], "rectangle end"))
        elif typ == "one_minus_cosine":
            s, d = float(w["start"]), float(w["duration"])
            ev.append((s, None, f"1-cos gust ({w.get('wavelength', 'full')}) start"))
            ev.append((s + d, None, f"1-cos gust ({w.get('wavelength', 'full')}) end"))
    merged = {}
    for t, jump, label in ev:
        key = round(t, 9)
        if key in merged:
            j0, l0 = merged[key]
            if j0 is not None and jump is not None:
                j0 = [a + b for a, b in zip(j0, jump)]
            else:
                j0 = None if (j0 is None and jump is None) else (j0 if jump is None else jump)
            merged[key] = (j0, l0 + " + " + label)
        else:
            merged[key] = (jump, label)
    dur = float(scen["duration"])
    return [(t, j, l) for t, (j, l) in sorted(merged.items()) if 0 < t < dur]


def constant_phases(scen, wind):
    """[(t0, t1, D)]: intervals on which the wind is constant and not zero; D the force of the
    scenario's wind model (`wind`, formation.Wind) inside the interval."""
    comps = scen.get("wind") or []
    if any(w.get("type") == "sine" and any(float(a) != 0 for a in w.get("amplitude", [0])) for w in comps):
        return []
    dur = float(scen["duration"])
    cuts = sorted({0.0, dur} | {round(t, 9) for t, _, _ in wind_events(scen)})
    out = []
    for t0, t1 in zip(cuts[:-1], cuts[1:]):
        tm = 0.5 * (t0 + t1)
        ok = True
        for w in comps:
            typ = w.get("type")
            if typ == "one_minus_cosine":
                s, d = float(w["start"]), float(w["duration"])
                if s <= tm <= s + d:
                    ok = False
            elif typ not in ("constant", "step", "rectangle"):
                ok = False
        D = [float(x) for x in wind(tm)]
        if ok and any(abs(x) > 0 for x in D):
            out.append((t0, t1, D))
    return out


def gains(scen, key):
    return ((scen.get("gains") or {}).get(key)) or {}


def steady_bsmc(Dm, p):
    lam, gam, c1, c2, eps = (float(p.get(k, d)) for k, d in
                             (("lambda", 3), ("gamma", 2), ("c1", 2), ("c2", 2), ("epsilon", 0.05)))
    out = []
    for d in Dm:
        e = (d - c1 * math.copysign(1, d)) / (c2 * (gam + lam)) if d != 0 else 0.0
        if abs((gam + lam) * e) <= eps or e * d < 0:  # inside the boundary layer
            e = d / ((gam + lam) * (c2 + c1 / eps))
        out.append(e)
    return out


def steady_smc(Dm, p):
    lam, kp, ks, eps = (float(p.get(k, d)) for k, d in
                        (("lambda", 2), ("k_p", 5), ("k_s", 2), ("epsilon", 0.05)))
    out = []
    for d in Dm:
        e = (d - ks * math.copysign(1, d)) / (kp * lam) if d != 0 else 0.0
        if abs(lam * e) <= eps or e * d < 0:
            e = d / (lam * (kp + ks / eps))
        out.append(e)
    return out


def mpc_gain(p):
    """(K_p, K_v) of the unconstrained MPC's first input u0 = a_d - K_p e_p - K_v e_v."""
    import numpy as np
    N = int(p.get("horizon", 20))
    h = float(p.get("prediction_dt", 0.1))
    Q = np.diag([float(p.get("q_position", 100)), float(p.get("q_velocity", 29))])
    r = float(p.get("r_input", 0.35))
    tw = float(p.get("terminal_weight", 1.0))
    A = np.array([[1.0, h], [0.0, 1.0]])
    B = np.array([[h * h / 2], [h]])
    P = Q.copy()
    for _ in range(100000):
        Pn = A.T @ P @ A - A.T @ P @ B @ np.linalg.solve(r + B.T @ P @ B, B.T @ P @ A) + Q
        if np.max(np.abs(Pn - P)) < 1e-12 * max(1.0, np.max(np.abs(P))):
            P = Pn
            break
        P = Pn
    H = r * np.eye(N)
    G = np.zeros((N, 2))
    Ak = np.eye(2)
    Gam = np.zeros((2, N))
    for k in range(1, N + 1):
        Gam = A @ Gam
        Gam[:, k - 1:k] += B
        Ak = A @ Ak
        W = tw * P if k == N else Q
        H += Gam.T @ W @ Gam
        G += Gam.T @ W @ Ak
    K = np.linalg.solve(H, G)[0]
    return float(K[0]), float(K[1])


# ----------------------------------------------------------------------------------------
# measurements
# ----------------------------------------------------------------------------------------
def norm_rows(X):
    """Euclidean norm of each row without overflow (components up to the float maximum)."""
    import numpy as np
    scale = np.max(np.abs(X), axis=1)
    safe = np.where(np.isfinite(scale) & (scale > 0), scale, 1.0)
    n = safe * np.sqrt(np.sum((X / safe[:, None]) ** 2, axis=1))
    return np.where(np.isfinite(scale), np.where(scale > 0, n, 0.0), scale)


def settle_after(t, x, t0, t1, tol, dt):
    """Time after t0 from which x < tol on every sample of [t0, t1); None if not at the end."""
    import numpy as np
    m = (t >= t0 - 1e-9) & (t < t1 - 1e-9)
    if not m.any():
        return None
    tt, xx = t[m], x[m]
    bad = ~(xx < tol)
    if not bad.any():
        return 0.0
    if bad[-1]:
        return None
    last = np.nonzero(bad)[0][-1]
    return float(tt[last] + dt - t0)


def analyze(folder, opts):
    import numpy as np
    scen, scenario = read_scenario(folder)
    summary = read_summary(folder)
    err = read_csv(folder, "errors.csv")
    dist = read_csv(folder, "disturbance.csv")
    states = read_csv(folder, "states.csv")
    name = scen.get("name", os.path.basename(os.path.normpath(folder)))
    dt = float(scen["dt"])
    out_dt = float(scen.get("output_dt", dt))
    dur = float(scen["duration"])
    veh = scen["vehicle"]
    m, grav = float(veh.get("mass", 0.68)), float(veh.get("gravity", 9.81))
    plant = scen.get("plant") or {}
    coupling = plant.get("attitude_coupling", "actual")
    limits = plant.get("thrust_limits")
    subs = int(scen.get("attitude_substeps", 1))
    settle = float(scen.get("settle_time", 2.0))
    ctrls = []
    for r in summary:
        if r["controller"] not in ctrls:
            ctrls.append(r["controller"])
    uavs = sorted({r["uav"] for r in summary})
    summ = {(r["controller"], r["uav"]): r for r in summary}
    events = wind_events(scen)
    L = []
    res = {"name": name, "folder": folder, "ctrls": ctrls, "uavs": uavs, "summary": summ}

    L += [f"## {name}", "",
          f"Folder `{folder}`. m = {g(m)} kg, g = {g(grav)} m/s², attitude coupling **{coupling}**, "
          f"attitude substeps {subs} (attitude loop at {g(1.0 / (dt / subs))} Hz), dt = {g(dt)} s, "
          f"thrust limits {vec(limits) + ' N' if limits else 'none'}, duration {g(dur)} s, "
          f"settled metrics from t = {g(settle)} s. Controllers: {', '.join(ctrls)}.", ""]

    # A. vertical wind vs weight (the wind is the same for every run: take the first trace)
    k0 = max(dist, key=lambda k: len(dist[k]["t"]))  # the longest trace (a diverged run's ends early)
    dz, td = dist[k0]["dz"], dist[k0]["t"]
    i = int(np.nanargmax(dz))
    above = float(np.mean(dz > m * grav)) * (td[-1] - td[0] + out_dt)
    L += [f"**Wind against weight.** Largest vertical wind {g(dz[i], 4)} N at t = {g(td[i], 4)} s; "
          f"weight m g = {g(m * grav, 4)} N; the vertical wind exceeds the weight for {g(above, 3)} s "
          f"of the run" + (" (exact compensation then needs negative thrust)." if above > 0 else "."), ""]
    res["wind_above_weight_s"] = above
    res["wind_z_max"] = (float(dz[i]), float(td[i]), m * grav)

    # B. metrics and ranking
    rows = []
    max_all = {}
    for c in ctrls:
        for u in uavs:
            r = summ.get((c, u))
            e = err.get((c, u))
            mx = float(np.nanmax(e["norm"])) if e is not None else None
            max_all[(c, u)] = mx
            rows.append([name_of(c), u, g(r["rmse"], 4), g(r["rmse_settled"], 4), g(r["max_settled"], 4),
                         g(mx, 4), g(r["dhat_rmse_settled"], 4), g(r["diverged_at"], 4)])
    L += ["**Metrics** (summary.csv; max |e| over the whole trace added):", ""]
    L += md_table(["controller", "uav", "rmse [m]", "rmse_settled [m]", "max_settled [m]", "max |e| [m]",
                   "dhat_rmse_settled [N]", "diverged_at [s]"], rows, [False] + [True] * 7)
    rank = []
    for c in ctrls:
        vals = [summ[(c, u)]["rmse_settled"] for u in uavs]
        div = [summ[(c, u)]["diverged_at"] for u in uavs if summ[(c, u)]["diverged_at"] is not None]
        ok = [v for v in vals if v is not None and math.isfinite(v)]
        mean = float(np.mean(ok)) if len(ok) == len(vals) else None
        # without divergence: by the mean; with: fewer diverged UAVs first, then the later first divergence
        rank.append((len(div), -(min(div)) if div else 0.0, mean if mean is not None else math.inf, c, mean, div))
    rank.sort(key=lambda x: x[:3])
    res["rank"] = [(c, mean, div) for _, _, _, c, mean, div in rank]
    txt = []
    for _, _, _, c, mean, div in rank:
        s = f"{name_of(c)} {g(mean, 4)} m" if mean is not None else f"{name_of(c)} —"
        if div:
            s += f" (diverged: {len(div)} of {len(uavs)} UAVs, first at {g(min(div), 4)} s)"
        txt.append(s)
    L += ["", "**Ranking by settled RMS error** (mean over the UAVs; a controller with diverged UAVs comes after "
          "those without, fewer diverged UAVs and a later divergence first): " + " < ".join(txt) + ".", ""]

    # C. convergence
    bounds = [0.0] + [t for t, _, _ in events] + [dur]
    labels = ["start"] + [f"{g(t, 4)} s" for t, _, _ in events]
    res["conv"] = {}
    for tol in opts.tol:
        rows = []
        for c in ctrls:
            for u in uavs:
                e = err.get((c, u))
                if e is None:
                    continue
                cells = [name_of(c), u]
                for k in range(len(bounds) - 1):
                    ts = settle_after(e["t"], e["norm"], bounds[k], bounds[k + 1], tol, out_dt)
                    msk = (e["t"] >= bounds[k] - 1e-9) & (e["t"] < bounds[k + 1] - 1e-9)
                    pk = float(np.nanmax(e["norm"][msk])) if msk.any() else None
                    res["conv"][(tol, c, u, k)] = (ts, pk)
                    cells.append(f"{g(ts, 3)} ({g(pk, 2)})")
                rows.append(cells)
        L += [f"**Convergence, |e| < {g(tol)} m**: time [s] after the interval's start from which |e| stays "
              f"below {g(tol)} m until the next wind change (— : not reached, or the trace ended), and in "
              f"brackets the peak |e| [m] in the interval. Intervals start at: " + ", ".join(labels) + ".", ""]
        L += md_table(["controller", "uav"] + [f"from {lb}" for lb in labels], rows, [False] + [True] * (len(labels) + 1))
        L += [""]

    # D. estimator
    est = [c for c in ctrls if any(np.nanmax(np.abs(np.stack([dist[(c, u)][k] for k in ("dhat_x", "dhat_y", "dhat_z")])))
                                   > 0 for u in uavs if (c, u) in dist)]
    res["est"] = {}
    if est:
        L += [f"**Disturbance estimate** |dhat − d| [N] after each wind change: step size |Δd| [N]; settling "
              f"time [s] to within max({g(opts.dhat_rel)} |Δd|, {g(opts.dhat_abs)} N) and to within "
              f"{g(opts.dhat_abs)} N, staying there until the next change (— : not reached); peak |dhat − d| "
              f"in the interval; RMS |dhat − d| from {g(opts.skip)} s after the change to the next change. "
              f"'start' is t = 0 (no wind yet; the initial weights give the initial estimate).", ""]
        rows = []
        for c in est:
            for u in uavs:
                dd = dist.get((c, u))
                if dd is None:
                    continue
                t = dd["t"]
                de = norm_rows(np.stack([dd["dhat_x"] - dd["dx"], dd["dhat_y"] - dd["dy"], dd["dhat_z"] - dd["dz"]], 1))
                for k in range(len(bounds) - 1):
                    t0, t1 = bounds[k], bounds[k + 1]
                    jump = None if k == 0 else events[k - 1][1]
                    size = math.sqrt(sum(x * x for x in jump)) if jump else None
                    tol_rel = max(opts.dhat_rel * size, opts.dhat_abs) if size else opts.dhat_abs
                    ts_rel = settle_after(t, de, t0, t1, tol_rel, out_dt)
                    ts_abs = settle_after(t, de, t0, t1, opts.dhat_abs, out_dt)
                    msk = (t >= t0 - 1e-9) & (t < t1 - 1e-9)
                    pk = float(np.nanmax(de[msk])) if msk.any() else None
                    mr = (t >= t0 + opts.skip - 1e-9) & (t < t1 - 1e-9)
                    rms = float(np.sqrt(np.mean(de[mr] ** 2))) if mr.any() else None
                    res["est"][(c, u, k)] = (size, ts_rel, ts_abs, pk, rms)
                    rows.append([name_of(c), u, labels[k], g(size, 3) if size else NONE, g(tol_rel, 3),
                                 g(ts_rel, 3), g(ts_abs, 3), g(pk, 3), g(rms, 3)])
        L += md_table(["controller", "uav", "from", "|Δd| [N]", "tol [N]", "t_s(tol) [s]",
                       f"t_s({g(opts.dhat_abs)} N) [s]", "peak [N]", "RMS [N]"], rows, [False, True, False] + [True] * 6)
        L += [""]

    # E. constant phases
    phases = constant_phases(scen, scenario.wind_model())
    res["phases"] = []
    if phases:
        pos = gains(scen, "position")
        smc = gains(scen, "smc")
        mpcp = gains(scen, "mpc")
        Kp = None
        mpc_note = ""
        if "mpc" in ctrls:
            try:
                Kp, Kv = mpc_gain(mpcp)
                extra = sorted(set(mpcp) - MPC_KNOWN_KEYS)
                mpc_note = (f" MPC: unconstrained first-input gains K_p = {g(Kp, 4)} 1/s², K_v = {g(Kv, 4)} 1/s "
                            f"from gains.mpc (the bounds are assumed inactive)" +
                            (f"; gains.mpc has keys this formula does not know ({', '.join(extra)}): "
                             f"the MPC may have changed, treat its prediction with care" if extra else "") + ".")
            except Exception as ex:  # noqa: BLE001
                mpc_note = f" MPC: no prediction ({type(ex).__name__})."
        L += [f"**Constant-wind phases**: mean error e = ξ − ξ_d per axis [m] over the window, against the "
              f"steady state of each law (D/m per axis; BSMC e = (D/m − c1 sign D)/(c2 (γ+λ)), SMC "
              f"e = (D/m − k_s sign D)/(k_p λ), MPC e = (D/m)/K_p).{mpc_note}", ""]
        rows = []
        for (t0, t1, D) in phases:
            w0 = max(t1 - opts.window, t0 + opts.skip)
            Dm = [x / m for x in D]
            pred = {"bsmc": steady_bsmc(Dm, pos), "smc": steady_smc(Dm, smc),
                    "mpc": [x / Kp for x in Dm] if Kp else None, "rbf_bsmc": None}
            for c in ctrls:
                for u in uavs:
                    e = err.get((c, u))
                    if e is None:
                        continue
                    msk = (e["t"] >= w0 - 1e-9) & (e["t"] < t1 - 1e-9)
                    if not msk.any():
                        meas = None
                    else:
                        meas = [float(np.mean(e[a][msk])) for a in ("ex", "ey", "ez")]
                    p = pred.get(c)
                    diff = [a - b for a, b in zip(meas, p)] if (meas and p) else None
                    res["phases"].append((t0, t1, D, w0, c, u, meas, p))
                    rows.append([f"{g(t0, 3)}–{g(t1, 3)} s", vec(D, 3), f"{g(w0, 4)}–{g(t1, 4)} s", name_of(c), u,
                                 vec(meas, 3) if meas else NONE, vec(p, 3) if p else NONE,
                                 vec(diff, 2) if diff else NONE])
        L += md_table(["phase", "D [N]", "window", "controller", "uav", "measured mean e [m]", "predicted e [m]",
                       "measured − predicted [m]"], rows, [False, False, False, False, True, True, True, True])
        L += [""]

    # F. RBF
    res["rbf"] = {}
    if "rbf_bsmc" in ctrls:
        rb = gains(scen, "rbf")
        n = int(rb.get("neurons", 50))
        a, b, eta = float(rb.get("a", 0.2)), float(rb.get("b", 28.284271247461902)), float(rb.get("eta", 0.2))
        beta, r = float(rb.get("beta", 0.3)), float(rb.get("center_range", 15))
        init = rb.get("initial_weights", "uniform")
        pos = gains(scen, "position")
        lam, gam = float(pos.get("lambda", 3)), float(pos.get("gamma", 2))
        model = scenario.uav_model("rbf_bsmc")  # its make_data draws W0 as formation_sim does
        cen = np.linspace(-r, r, n) if n > 1 else np.zeros(1)
        s_bound = 2 * (1 + beta) / (a * eta)

        def hidden(x, v):
            d2 = ((x[None, :] - cen[:, None]) ** 2).sum(1) + ((v[None, :] - cen[:, None]) ** 2).sum(1)
            return np.exp(-d2 / (b * b))

        L += [f"**RBF network** ({n} neurons, centres (c_j, c_j, c_j) with c = linspace(−{g(r)}, {g(r)}, {n}), "
              f"h_j = exp(−(|ξ − c_j|² + |ξ̇ − c_j|²)/b²), b = {g(b, 4)} (b² = {g(b * b, 4)}), a = {g(a)}, "
              f"η = {g(eta)}, β = {g(beta)}, initial weights {init}). The update W += a (h sᵀ − η|s| W) + β ΔW "
              f"changes D̂ = Wᵀh by about a|h|² s per step: an integrator of s with gain a|h|²/dt "
              f"(a|h|²/((1−β) dt) at low frequency, with the momentum). Leakage bound: the homogeneous update "
              f"W_{{k+1}} = (1 + β − aη|s|) W_k − β W_{{k−1}} is unstable for |s| > 2(1+β)/(aη) = {g(s_bound, 3)} m/s.", ""]
        rows = []
        rows2 = []
        for u in uavs:
            key = ("rbf_bsmc", u)
            if key not in states or key not in dist or key not in err:
                continue
            st, dd, ee = states[key], dist[key], err[key]
            x0 = np.array([st["x"][0], st["y"][0], st["z"][0]])
            v0 = np.array([st["vx"][0], st["vy"][0], st["vz"][0]])
            h = hidden(x0, v0)
            h2 = float(h @ h)
            W0 = np.array(model.make_data(scenario.initial_state(u - 1), scenario.uav_seed(u - 1)).weights)
            D0 = W0.T @ h
            # first step: s0 = (lambda + gamma) e0 + (xi_dot0 - xi_d_dot0), xi_d_dot0 by a 2nd-order difference
            pred1 = logged1 = None
            if len(st["t"]) >= 3 and abs((st["t"][1] - st["t"][0]) - dt) < 1e-9:
                ref = np.stack([st["x_ref"][:3], st["y_ref"][:3], st["z_ref"][:3]])
                vref = (-3 * ref[:, 0] + 4 * ref[:, 1] - ref[:, 2]) / (2 * dt)
                e0 = np.array([ee["ex"][0], ee["ey"][0], ee["ez"][0]])
                s0 = (lam + gam) * e0 + v0 - vref
                W1 = W0 + a * (np.outer(h, s0) - eta * np.linalg.norm(s0) * W0)
                pred1 = W1.T @ h * m
                logged1 = np.array([dd["dhat_x"][0], dd["dhat_y"][0], dd["dhat_z"][0]])
            # along the path
            X = np.stack([st["x"], st["y"], st["z"]], 1)
            V = np.stack([st["vx"], st["vy"], st["vz"]], 1)
            fin = np.all(np.isfinite(X), 1) & np.all(np.isfinite(V), 1)
            h2path = [float(hidden(X[k], V[k]) @ hidden(X[k], V[k])) for k in np.nonzero(fin)[0][::10]]
            # |s| rebuilt from e: s = (lambda + gamma) e + e_dot
            E = np.stack([ee["ex"], ee["ey"], ee["ez"]], 1)
            s_abs = None
            if len(ee["t"]) >= 3:
                Ed = np.gradient(E, ee["t"], axis=0)
                S = (lam + gam) * E + Ed
                s_abs = np.linalg.norm(S, axis=1)
            first_over = None
            if s_abs is not None:
                over = np.nonzero(s_abs > s_bound)[0]
                first_over = float(ee["t"][over[0]]) if over.size else None
            Dh = np.stack([dd["dhat_x"], dd["dhat_y"], dd["dhat_z"]], 1)
            dh_norm = norm_rows(Dh)
            finite = np.all(np.isfinite(Dh), axis=1)
            nonfinite = int((~finite).sum())
            first_nonfinite = float(dd["t"][np.nonzero(~finite)[0][0]]) if nonfinite else None
            jmax = int(np.argmax(np.where(finite, dh_norm, -1))) if finite.any() else None
            big = np.nonzero(finite & (dh_norm > 1e3))[0]
            res["rbf"][u] = dict(h2=h2, sumh=float(h.sum()), active=int((h > 0.2).sum()), hmin=float(h.min()),
                                 hmax=float(h.max()), gain_step=a * h2, gain=a * h2 / dt,
                                 gain_mom=a * h2 / ((1 - beta) * dt), D0=D0, pred1=pred1, logged1=logged1,
                                 h2min=min(h2path) if h2path else None, h2max=max(h2path) if h2path else None,
                                 s_bound=s_bound, first_over=first_over,
                                 s_max=float(np.nanmax(s_abs)) if s_abs is not None else None,
                                 dhat_max=float(dh_norm[jmax]) if jmax is not None else None,
                                 dhat_max_t=float(dd["t"][jmax]) if jmax is not None else None,
                                 first_big=float(dd["t"][big[0]]) if big.size else None,
                                 nonfinite=nonfinite, first_nonfinite=first_nonfinite, samples=len(dd["t"]))
            q = res["rbf"][u]
            rows.append([u, vec(x0, 3), g(h2, 4), g(q["sumh"], 4), f"{q['active']}/{n}",
                         f"{g(q['hmin'], 2)}–{g(q['hmax'], 2)}", g(q["gain_step"], 3), g(q["gain"], 3),
                         g(q["gain_mom"], 3), vec(D0, 3), vec(pred1, 4) if pred1 is not None else NONE,
                         vec(logged1, 4) if logged1 is not None else NONE])
            rows2.append([u, f"{g(q['h2min'], 3)}–{g(q['h2max'], 3)}", g(q["s_max"], 3), g(first_over, 4),
                          g(q["first_big"], 4), f"{g(q['dhat_max'], 3)} at {g(q['dhat_max_t'], 4)} s"
                          if q["dhat_max"] is not None else NONE,
                          f"{nonfinite} (from {g(first_nonfinite, 4)} s)" if nonfinite else "0"])
        L += md_table(["uav", "ξ(0) [m]", "|h|²", "Σh", "h_j > 0.2", "h_j range", "a|h|² [1/step]",
                       "a|h|²/dt [1/s²]", "with momentum [1/s²]", "W0ᵀh [m/s²]", "first D̂·m predicted [N]",
                       "first D̂·m logged [N]"], rows, [True, True] + [True] * 10)
        L += ["", "Along the flown path (RBF-BSMC) and the leakage bound:", ""]
        L += md_table(["uav", "|h|² range", "max |s| [m/s]", f"|s| > {g(s_bound, 3)} first [s]",
                       "|D̂·m| > 1000 N first [s]", "max finite |D̂·m| [N]", "non-finite D̂ samples"], rows2)
        L += [""]
        # the leakage caps the estimate: with s != 0 the update is stationary only where |D_hat| = |h|^2/eta
        rows3 = []
        for u in uavs:
            key = ("rbf_bsmc", u)
            if key not in states or key not in dist:
                continue
            st, dd = states[key], dist[key]
            for k in range(len(bounds) - 1):
                idx = np.nonzero(st["t"] < bounds[k + 1] - 1e-9)[0]
                if not idx.size or st["t"][-1] < bounds[k + 1] - out_dt - 1e-9:
                    continue  # the trace ended (diverged) before the interval's end
                j = idx[-1]
                if j >= len(dd["t"]):
                    continue
                x = np.array([st["x"][j], st["y"][j], st["z"][j]])
                v = np.array([st["vx"][j], st["vy"][j], st["vz"][j]])
                if not (np.all(np.isfinite(x)) and np.all(np.isfinite(v))):
                    continue
                h = hidden(x, v)
                h2 = float(h @ h)
                dvec = np.array([[dd["dx"][j], dd["dy"][j], dd["dz"][j]]])
                hvec = np.array([[dd["dhat_x"][j], dd["dhat_y"][j], dd["dhat_z"][j]]])
                dn = float(norm_rows(dvec)[0]) / m
                dh = float(norm_rows(hvec)[0]) / m
                de = float(norm_rows(hvec - dvec)[0])
                res["rbf"].setdefault(u, {}).setdefault("cap", []).append((float(st["t"][j]), h2, h2 / eta, dn, dh, de))
                rows3.append([u, g(st["t"][j], 4), vec(x, 3), g(h2, 3), g(h2 / eta, 3), g(dn, 3), g(dh, 3), g(de, 3)])
        if rows3:
            L += ["Leakage cap: with s ≠ 0 the update is stationary only where |D̂| = |h|²/η, so the estimate "
                  "cannot follow a disturbance larger than that. At the end of each wind interval:", ""]
            L += md_table(["uav", "t [s]", "ξ [m]", "|h|²", "|h|²/η [m/s²]", "|d|/m [m/s²]", "|D̂| [m/s²]",
                           "|dhat − d| [N]"], rows3)
            L += [""]

    # G. thrust
    rows = []
    res["thrust"] = {}
    for c in ctrls:
        for u in uavs:
            st = states.get((c, u))
            if st is None:
                continue
            ft = st["ft"]
            fin = ft[np.isfinite(ft)]
            neg = int((fin < 0).sum())
            sg = np.sign(fin)
            flips = int(np.sum(sg[1:] * sg[:-1] < 0))
            at_lo = at_hi = None
            if limits:
                lo, hi = float(limits[0]), float(limits[1])
                at_lo = int(np.sum(np.abs(fin - lo) < 1e-9))
                at_hi = int(np.sum(np.abs(fin - hi) < 1e-9))
            res["thrust"][(c, u)] = (neg, flips, at_lo, at_hi, len(ft))
            rows.append([name_of(c), u, f"{neg}/{len(ft)}", flips,
                         NONE if at_lo is None else f"{at_lo}/{len(ft)}", NONE if at_hi is None else f"{at_hi}/{len(ft)}",
                         g(float(np.max(np.abs(fin))) if fin.size else None, 4)])
    L += ["**Thrust** (states.csv ft, after the limits): samples with ft < 0, sign changes of ft between "
          "consecutive samples, samples at the lower and at the upper thrust limit, largest |ft|.", ""]
    L += md_table(["controller", "uav", "ft < 0", "sign changes", "at lower limit", "at upper limit", "max |ft| [N]"],
                  rows, [False, True, True, True, True, True, True])
    L += [""]
    return L, res


def comparison(results):
    L = ["## Comparison of the folders", "",
         "Mean settled RMS error over the UAVs [m] (— : a UAV diverged before the settle time or has no value; "
         "'div t' : the first divergence time [s]), and BSMC / RBF-BSMC: how many times smaller RBF-BSMC's "
         "settled error is (— : one of them diverged).", ""]
    ctrls = []
    for r in results:
        for c in r["ctrls"]:
            if c not in ctrls:
                ctrls.append(c)
    rows = []
    for r in results:
        cells = [r["name"]]
        means = {}
        for c in ctrls:
            item = next((x for x in r["rank"] if x[0] == c), None)
            if item is None:
                cells.append("")
                continue
            _, mean, div = item
            means[c] = None if div else mean
            s = g(mean, 4)
            if div:
                s += f" (div {g(min(div), 3)})"
            cells.append(s)
        ratio = (means["bsmc"] / means["rbf_bsmc"]) if (means.get("bsmc") and means.get("rbf_bsmc")) else None
        cells.append(g(ratio, 3))
        rows.append(cells)
    L += md_table(["scenario"] + [name_of(c) for c in ctrls] + ["BSMC / RBF-BSMC"], rows,
                  [False] + [True] * (len(ctrls) + 1))
    return L + [""]




def main():
    ap = formation_py.ArgumentParser(prog=PROG, description=__doc__.split("\n\n", 2)[2], formatter_class=argparse.RawDescriptionHelpFormatter,
                usage="%(prog)s RESULTS_DIR... [--out FILE.md] [--tol LIST] [--window S] [--skip S] "
                      "[--dhat-rel F] [--dhat-abs N]")
    ap.add_argument("folders", nargs="+", metavar="RESULTS_DIR")
    ap.add_argument("--out", metavar="FILE.md", help="write the report here (default: standard output)")
    ap.add_argument("--tol", default="0.05,0.01", metavar="LIST", help="error tolerances [m], comma-separated (default 0.05,0.01)")
    ap.add_argument("--window", type=float, default=2.0, metavar="S", help="averaging window at a phase's end [s] (default 2)")
    ap.add_argument("--skip", type=float, default=1.0, metavar="S",
                    help="time after a wind change left out of averages [s] (default 1)")
    ap.add_argument("--dhat-rel", type=float, default=0.1, metavar="F", help="estimate tolerance, fraction of the step (default 0.1)")
    ap.add_argument("--dhat-abs", type=float, default=0.5, metavar="N", help="estimate tolerance [N] (default 0.5)")
    args = ap.parse_args()
    try:
        args.tol = [float(x) for x in args.tol.split(",") if x.strip()]
        if not args.tol or any(not (x > 0) for x in args.tol):
            raise ValueError
    except ValueError:
        fail("--tol needs positive numbers, comma-separated (e.g. 0.05,0.01)")
    if not (args.window > 0 and args.skip >= 0 and args.dhat_rel >= 0 and args.dhat_abs > 0):
        fail("--window and --dhat-abs must be > 0, --skip and --dhat-rel >= 0")
    ensure_numpy()
    import numpy as np
    lines = ["# formation_sim reproduction analysis", "",
             f"Generated by `scripts/{PROG} {' '.join(sys.argv[1:])}`. Times in s, errors in m, forces in N. "
             f"Tolerances: |e| < {', '.join(g(x) for x in args.tol)} m; estimate within max({g(args.dhat_rel)} |Δd|, "
             f"{g(args.dhat_abs)} N); phase window {g(args.window)} s; {g(args.skip)} s skipped after a change.", ""]
    results = []
    try:
        for folder in args.folders:
            if not os.path.isdir(folder):
                raise InputError(f"{folder}: no such folder" if not os.path.exists(folder) else f"{folder}: not a folder")
            with np.errstate(over="ignore", invalid="ignore"):
                L, res = analyze(folder, args)
            lines += L
            results.append(res)
    except InputError as e:
        fail(e)
    if len(results) > 1:
        lines += comparison(results)
    text = "\n".join(lines) + "\n"
    formation_py.emit_text(PROG, text, args.out, f"{len(results)} folder(s)")


if __name__ == "__main__":
    try:
        main()
    except KeyboardInterrupt:
        sys.exit(130)
    except SystemExit:
        raise
    except Exception as e:  # a bug: still one line
        fail(f"internal error: {type(e).__name__}: {e}", 1)
