#!/usr/bin/env python3
"""A 3-D replay of a formation_sim run in one self-contained HTML file (docs/viewer.md).

    scripts/flight_view.py RESULTS_DIR --out flight.html

RESULTS_DIR is any output folder of formation_sim: a single run (--format csv or npy), a
mission (its scene boxes are drawn) or one run of a batch run's traces (runs/<run_id>/). The
page is share/formation/viewer/viewer.html with three.js (Debian's libjs-three) and the run's
data inlined: it opens from file:// with no network. Positions are kept at every output sample
(integer micrometres), so the page shows the exact sample where its cursor stops.

Needs numpy, and PyYAML to read scenario.yaml (or else the Python module formation). Exit status: 0 written, 2 bad input (one line
`flight_view.py: error: ...`), 1 anything else.
"""
import argparse
import base64
import csv
import json
import os
import sys

import numpy as np

try:  # in scripts/: the scripts' one parser, whose usage errors are one line
    from formation_py import ArgumentParser
except ImportError:  # the Python package's copy (formation/_flight_view.py), without scripts/
    class ArgumentParser(argparse.ArgumentParser):
        def error(self, message):
            usage = " ".join(self.format_usage().split())
            print("%s: error: %s (%s)" % (self.prog, message, usage), file=sys.stderr)
            sys.exit(2)

# The data schema's version (the page's JSON "format"; docs/viewer.md "Data").
FORMAT = 1
# The arrays, each little-endian integers in base64, sample-major ([sample][uav][x, y, z]):
# positions in micrometres as int32 (5e-7 m from the sample at most), the desired slots and the
# error norms in millimetres as int32, the Euler angles in milliradians as int16.
SCALE = {"pos": 1e-6, "ref": 1e-3, "err": 1e-3, "att": 1e-3}
TYPES = {"pos": "<i4", "ref": "<i4", "err": "<i4", "att": "<i2"}
THREE_JS = "/usr/share/javascript/three/three.min.js"


class InputError(Exception):
    """Bad input: the message is the whole line after `error: `."""


def _here_or_repo(name):
    """The committed file `name` of share/formation/viewer/: next to this module (its copy in
    the Python package) or in the repository."""
    here = os.path.dirname(os.path.abspath(__file__))
    for d in (os.path.join(here, "viewer_files"), os.path.join(here, "..", "share", "formation", "viewer")):
        p = os.path.join(d, name)
        if os.path.isfile(p):
            return p
    raise FileNotFoundError("cannot find the viewer's %s (share/formation/viewer/)" % name)


def _read_scenario(folder):
    path = os.path.join(folder, "scenario.yaml")
    if not os.path.isfile(path):
        if os.path.isdir(os.path.join(folder, "runs")):
            runs = sorted(os.listdir(os.path.join(folder, "runs")))
            raise InputError("%s: a batch folder: give one run's folder, e.g. %s" % (
                folder, os.path.join(folder, "runs", runs[0] if runs else "0")))
        raise InputError("%s: no scenario.yaml: not an output folder of formation_sim" % folder)
    try:
        import yaml
    except ImportError:
        return _read_scenario_with_formation(path)
    with open(path, encoding="utf-8") as f:
        try:
            sc = yaml.safe_load(f)
        except yaml.YAMLError as e:
            raise InputError("%s: not YAML: %s" % (path, str(e).splitlines()[0]))
    if not isinstance(sc, dict):
        raise InputError("%s: not a scenario (a mapping)" % path)
    return sc


SCENARIO_KEYS = ("name", "description", "duration", "output_dt", "scene", "wind", "safety", "plant")


def _read_scenario_with_formation(path):
    """Without PyYAML: the keys the page needs through the Python module's loader."""
    try:
        import warnings
        import formation
    except ImportError:
        raise RuntimeError("reading scenario.yaml needs PyYAML (Debian: python3-yaml) or the Python module formation")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            sc = formation.load_scenario(path)
    except formation.ScenarioError as e:
        raise InputError(str(e).splitlines()[0])
    out = {}
    for key in SCENARIO_KEYS:
        try:
            out[key] = sc.get(key)
        except (KeyError, ValueError, AttributeError):
            pass
    return out


STATE_FIELDS = ("x", "y", "z", "phi", "theta", "psi", "x_ref", "y_ref", "z_ref")


def _read_traces(folder, name, fields):
    """{field: array} of states/errors, from the .npy file or else the .csv file."""
    npy, text = os.path.join(folder, name + ".npy"), os.path.join(folder, name + ".csv")
    if os.path.isfile(npy):
        try:
            a = np.load(npy, allow_pickle=False)
        except (ValueError, OSError) as e:
            raise InputError("%s: not a NumPy file: %s" % (npy, e))
        names = a.dtype.names or ()
        missing = [k for k in ("controller", "uav", "t") + tuple(fields) if k not in names]
        if missing:
            raise InputError("%s: no field %s" % (npy, missing[0]))
        out = {k: np.asarray(a[k], dtype=float) for k in ("t",) + tuple(fields)}
        out["uav"] = np.asarray(a["uav"], dtype=int)
        out["controller"] = np.array([c.decode() if isinstance(c, bytes) else str(c) for c in a["controller"]])
        return out
    if not os.path.isfile(text):
        raise InputError("%s: no %s.csv or %s.npy" % (folder, name, name))
    with open(text, newline="", encoding="utf-8") as f:
        rows = csv.reader(f)
        try:
            head = next(rows)
        except StopIteration:
            raise InputError("%s:1:1: empty file" % text)
        col = {h: i for i, h in enumerate(head)}
        missing = [k for k in ("controller", "uav", "t") + tuple(fields) if k not in col]
        if missing:
            raise InputError("%s:1:1: no column %s" % (text, missing[0]))
        ctrl, uav, vals = [], [], []
        idx = [col[k] for k in ("t",) + tuple(fields)]
        for line, r in enumerate(rows, start=2):
            try:
                ctrl.append(r[col["controller"]])
                uav.append(int(r[col["uav"]]))
                vals.append([float(r[i]) for i in idx])
            except (ValueError, IndexError):
                raise InputError("%s:%d:1: not a row of numbers" % (text, line))
    v = np.array(vals, dtype=float).reshape(-1, len(idx))
    out = {k: v[:, i] for i, k in enumerate(("t",) + tuple(fields))}
    out["uav"], out["controller"] = np.array(uav, dtype=int), np.array(ctrl)
    return out


def _small_file(folder, name):
    p = os.path.join(folder, name)
    if os.path.isfile(p):
        with open(p, encoding="utf-8") as f:
            return f.read()
    return None


def _mean_wind(sc):
    """The sum of the scenario's constant wind velocities (m/s), or None."""
    w, found = [0.0, 0.0, 0.0], False
    items = sc.get("wind") or []
    if isinstance(items, dict):
        items = [items]
    for item in items:
        if isinstance(item, dict) and item.get("type") == "constant" and item.get("kind", "velocity") == "velocity":
            amp = item.get("amplitude")
            if isinstance(amp, list) and len(amp) == 3:
                w = [a + float(b) for a, b in zip(w, amp)]
                found = True
    return w if found else None


def _ints(a, key):
    """The base64 text of `a` in the units and integer type of `key` (non-finite values 0,
    values beyond the type's range clipped to it)."""
    a = np.where(np.isfinite(a), a, 0.0)
    info = np.iinfo(np.dtype(TYPES[key]))
    q = np.clip(np.rint(a / SCALE[key]), info.min, info.max)
    return base64.b64encode(q.astype(TYPES[key]).tobytes()).decode("ascii")


def load(folder):
    """The page's data (the JSON of docs/viewer.md "Data") of an output folder."""
    sc = _read_scenario(folder)
    states = _read_traces(folder, "states", STATE_FIELDS)
    errors = _read_traces(folder, "errors", ("norm",))
    controllers = []
    for c in states["controller"]:
        if not controllers or controllers[-1] != c:
            if c not in controllers:
                controllers.append(str(c))
    if not controllers:
        raise InputError("%s: the traces have no samples" % folder)
    nu = int(states["uav"].max())
    dt = float(sc.get("output_dt") or 0.0)
    if not dt > 0:
        t = np.unique(states["t"])
        dt = float(t[1] - t[0]) if len(t) > 1 else 1.0
    runs = {}
    lo, hi = np.full(3, np.inf), np.full(3, -np.inf)
    for c in controllers:
        sel = states["controller"] == c
        k = np.rint(states["t"][sel] / dt).astype(int)
        u = states["uav"][sel] - 1
        n = int(k.max()) + 1
        blocks = {}
        for name in STATE_FIELDS:
            arr = np.full((n, nu), np.nan)
            arr[k, u] = states[name][sel]
            blocks[name] = arr
        esel = errors["controller"] == c
        err = np.full((n, nu), np.nan)
        ke = np.rint(errors["t"][esel] / dt).astype(int)
        keep = ke < n
        err[ke[keep], errors["uav"][esel][keep] - 1] = errors["norm"][esel][keep]
        # a UAV whose run stopped early (diverged) holds its last sample
        for arr in list(blocks.values()) + [err]:
            for j in range(nu):
                col = arr[:, j]
                good = np.isfinite(col)
                if good.any() and not good.all():
                    idx = np.where(good, np.arange(n), 0)
                    np.maximum.accumulate(idx, out=idx)
                    col[:] = col[idx]
        pos = np.stack([blocks["x"], blocks["y"], blocks["z"]], axis=2)
        fin = pos[np.isfinite(pos).all(axis=2)]
        if len(fin):
            lo, hi = np.minimum(lo, fin.min(axis=0)), np.maximum(hi, fin.max(axis=0))
        runs[c] = {
            "n": n,
            "pos": _ints(pos, "pos"),
            "att": _ints(np.stack([blocks["phi"], blocks["theta"], blocks["psi"]], axis=2), "att"),
            "ref": _ints(np.stack([blocks["x_ref"], blocks["y_ref"], blocks["z_ref"]], axis=2), "ref"),
            "err": _ints(err, "err"),
        }
    boxes = []
    scene = sc.get("scene") or {}
    for b in (scene.get("boxes") or []) if isinstance(scene, dict) else []:
        try:
            boxes.append({"name": str(b.get("name", "")), "min": [float(v) for v in b["min"]],
                          "max": [float(v) for v in b["max"]]})
        except (KeyError, TypeError, ValueError, AttributeError):
            raise InputError("%s: scene.boxes: not boxes of min and max" % os.path.join(folder, "scenario.yaml"))
        lo, hi = np.minimum(lo, boxes[-1]["min"]), np.maximum(hi, boxes[-1]["max"])
    if not np.isfinite(lo).all():
        lo, hi = np.zeros(3), np.ones(3)
    safety = sc.get("safety") or {}
    plant = sc.get("plant") or {}
    downwash = isinstance(plant, dict) and plant.get("downwash") not in (None, False)
    return {
        "format": FORMAT,
        "name": str(sc.get("name", os.path.basename(os.path.abspath(folder)))),
        "description": str(sc.get("description", "")),
        "duration": float(sc.get("duration", (max(r["n"] for r in runs.values()) - 1) * dt)),
        "output_dt": dt,
        "controllers": controllers,
        "uavs": nu,
        "scale": SCALE,
        "bounds": [lo.tolist(), hi.tolist()],
        "boxes": boxes,
        "wind": _mean_wind(sc),
        "downwash": bool(downwash),
        "min_separation": float(safety.get("min_separation", 0) or 0) if isinstance(safety, dict) else 0.0,
        "min_clearance": float(safety.get("min_clearance", 0) or 0) if isinstance(safety, dict) else 0.0,
        "files": {n: _small_file(folder, n) for n in ("summary.csv", "clearance.csv", "downwash.csv")},
        "runs": runs,
    }


def three_js(path=None):
    """three.js with its licence comment, ready to inline."""
    if not path:
        path = os.environ.get("FORMATION_THREE_JS")
    if not path:  # the copy in the Python package (formation/viewer_files), else Debian's
        try:
            path = _here_or_repo("three.min.js")
        except FileNotFoundError:
            path = THREE_JS
    if not os.path.isfile(path):
        raise RuntimeError("three.js not found at %s: install Debian's libjs-three (or set FORMATION_THREE_JS)" % path)
    with open(path, encoding="utf-8") as f:
        src = f.read()
    if "</script" in src.lower():
        raise RuntimeError("%s cannot be inlined: it holds </script" % path)
    import re
    m = re.search(r'REVISION\s*=\s*"([0-9a-z]+)"', src)
    with open(_here_or_repo("three-license.js"), encoding="utf-8") as f:
        lic = f.read().replace("@THREE_REVISION@", m.group(1) if m else "?")
    return lic + src


def html(data, three=None):
    """The page of `data` (load()'s result) as text."""
    with open(_here_or_repo("viewer.html"), encoding="utf-8") as f:
        page = f.read()
    js = json.dumps(data, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")
    a, b = page.split("/*@THREE_JS@*/")
    b1, b2 = b.split("/*@DATA@*/")
    return a + (three if three is not None else three_js()) + b1 + js + b2


def write(folder, out, three=None):
    """Writes the page of the output folder `folder` to `out` (atomically: a temporary file
    renamed over it); returns its size in bytes."""
    text = html(load(folder), three).encode("utf-8")
    tmp = "%s.tmp-%d" % (out, os.getpid())
    try:
        with open(tmp, "wb") as f:
            f.write(text)
        os.replace(tmp, out)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return len(text)


def main(argv=None):
    ap = ArgumentParser(prog="flight_view.py", description=__doc__.splitlines()[0])
    ap.add_argument("results", metavar="RESULTS_DIR")
    ap.add_argument("--out", default=None, help="the HTML file (default: RESULTS_DIR/flight.html)")
    ap.add_argument("--three", default=None, help="three.min.js to inline (default: %s)" % THREE_JS)
    a = ap.parse_args(argv)
    if not os.path.isdir(a.results):
        print("flight_view.py: error: %s: no such folder" % a.results, file=sys.stderr)
        return 2
    out = a.out or os.path.join(a.results, "flight.html")
    try:
        size = write(a.results, out, three_js(a.three))
    except InputError as e:
        print("flight_view.py: error: %s" % e, file=sys.stderr)
        return 2
    except (RuntimeError, OSError) as e:
        print("flight_view.py: error: %s" % e, file=sys.stderr)
        return 1
    print("%s: %.2f MB" % (out, size / 1e6))
    return 0


if __name__ == "__main__":
    sys.exit(main())
