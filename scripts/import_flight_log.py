#!/usr/bin/env python3
"""Turns a flight log in the Neural-Fly format into a formation_sim replay (docs/replay.md).

usage: import_flight_log.py LOG.csv --out DIR [--mass fit | --mass KG | --mass force] [--settle-time S]

LOG.csv is a 50 Hz log as published with Neural-Fly (O'Connell et al., Science Robotics 2022):
a CSV whose columns include t (s), p and p_d (position and desired position, m), fa (the
measured aerodynamic residual force, N), each vector written as a bracketed list "[x, y, z]"
(and, for --mass fit, v, R, T_sp and hover_throttle); an unnamed index column first is
ignored. It writes, into DIR:

  disturbance.csv  t,x,y,z: fa as an acceleration fa / mass [m/s^2] (mass fitted, or --mass KG),
                   or with --mass force as the force itself [N]
  reference.csv    t,x,y,z: p_d [m]
  recorded.csv     t,ex,ey,ez,norm: the logged flight's own tracking error e = p - p_d [m]
  scenario.yaml    one UAV flying reference.csv (leader type series) from the log's first p,
                   under disturbance.csv (wind type series), on the realistic plant of
                   config/realistic/figure8_8p5ms.yaml (rotors, rigid body, mass and inertia
                   mismatch, tilt limit, sensor noise and delay, the saturation-aware inner
                   loop) without its drag (the measured fa already holds the aerodynamic force
                   of the vehicle moving through the air), with every controller

Times are shifted so that the log's first sample is at t = 0. The disturbance is replayed as an
acceleration, fa divided by the logged vehicle's mass and multiplied in the simulation by the
simulated vehicle's true mass (plant.mass): the simulated vehicle meets the acceleration the
logged one did. The logged mass is fitted (`--mass fit`, the default) by least squares from the
log itself, assuming fa = m (dv/dt + g e_z) - m g (T_sp / hover_throttle) R e_z (the thrust along
the body z axis at T_sp / hover_throttle times the weight; dv/dt by central differences), and
printed; `--mass KG` gives it; `--mass force` replays fa as the force itself, on the simulated
vehicle (a force measured on a heavier vehicle then overwhelms the lighter one). A warning says
when the replayed force needs more thrust than the simulated vehicle's rotors give, or more tilt
than its limit allows.

The log must be a regular file of at most 1,000,000 rows (formation_sim's limit of a series
file, as every file written is held to its 64 MiB); every number it gives, and every number
written, must be finite. The four files are written as one set (a staging folder swapped in for
DIR, DIR's other entries such as results/ kept): a write error leaves the old set.

Then:  formation_sim DIR/scenario.yaml --out DIR/results && scripts/replay_table.py DIR
Standard library only (the controllers' names from the Python module formation when it imports,
else the library's six). Exit 0 done, 2 bad input (one line on stderr), 1 a write error.
"""

import json
import math
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import formation_py  # noqa: E402
from formation_py import InputError  # noqa: E402

PROG = "import_flight_log.py"
GRAVITY = 9.81
DT, OUTPUT_DT = 0.01, 0.02
# The library's controllers, for when the Python module is not importable (the registry's
# list, include/formation/registry.hpp; tests/python/test_replay.py checks that the two agree).
LIBRARY_CONTROLLERS = ["rbf_bsmc", "bsmc", "smc", "mpc", "rbf_bsmc_robust", "bsmc_dob"]


def controllers():
    """The controllers the scenario lists: every controller of the registry, from the Python
    module (formation.known_controllers(), with a test build's) when it imports, else
    LIBRARY_CONTROLLERS; and whether they came from the module."""
    try:
        import formation  # noqa: PLC0415
    except ImportError:
        return LIBRARY_CONTROLLERS, False
    return list(formation.known_controllers()), True
# The simulated vehicle of scenario.yaml (written from these): its true mass, rotors and tilt limit.
SIM_MASS = 0.78
THRUST_COEFFICIENT = 8.54858e-06
MAX_SPEED = 838.0
MAX_TILT = 0.7853981633974483
MAX_THRUST = 4 * THRUST_COEFFICIENT * MAX_SPEED ** 2  # the rotors at full speed [N]


def vector(path, line, column, text, size):
    """The bracketed list `text` as `size` finite floats (or a bare number when size is 1)."""
    try:
        v = json.loads(text)
    except (ValueError, RecursionError):
        raise InputError(f"{path}:{line}: column {column}: expected a list [..] of {size} numbers, "
                         f"got '{shown(text)}'")
    if size == 1 and isinstance(v, (int, float)):
        v = [v]
    if (not isinstance(v, list) or len(v) != size
            or not all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)):
        raise InputError(f"{path}:{line}: column {column}: expected a list [..] of {size} numbers, "
                         f"got '{shown(text)}'")
    try:
        v = [float(x) for x in v]
    except OverflowError:  # an integer of hundreds of digits
        v = [math.inf]
    if not all(math.isfinite(x) for x in v):
        raise InputError(f"{path}:{line}: column {column}: expected finite numbers, got '{shown(text)}'")
    return v


def shown(text):
    """A value of the log as a message quotes it: its first 60 characters, escaped."""
    return formation_py.printable(text[:60])


def read_log(path, want_fit):
    """The log's rows: dicts of t (float), p, p_d, fa (3 floats) and, with want_fit, v, R (9), T_sp,
    hover_throttle (1 float each)."""
    columns = {"t": 1, "p": 3, "p_d": 3, "fa": 3}
    if want_fit:
        columns.update({"v": 3, "R": None, "T_sp": 1, "hover_throttle": 1})
    rows = []
    formation_py.check_regular_file(path)
    for line, f in formation_py.read_csv(path, list(columns), max_rows=formation_py.SERIES_MAX_ROWS):
        r = {}
        for c, size in columns.items():
            if c == "R":
                try:
                    m = json.loads(f[c])
                    flat = [float(x) for row in m for x in row]
                    if len(m) != 3 or len(flat) != 9 or not all(math.isfinite(x) for x in flat):
                        raise ValueError
                except (ValueError, TypeError, OverflowError, RecursionError):
                    raise InputError(f"{path}:{line}: column R: expected a 3x3 list of finite numbers")
                r[c] = flat
            else:
                v = vector(path, line, c, f[c], size)
                r[c] = v[0] if size == 1 else v
        if rows and not r["t"] > rows[-1]["t"]:
            raise InputError(f"{path}:{line}: column t: {r['t']!r} is not after the previous row's "
                             f"{rows[-1]['t']!r}; t must increase strictly")
        if rows and not math.isfinite(r["t"] - rows[0]["t"]):
            raise InputError(f"{path}:{line}: column t: {r['t']!r} is {r['t'] - rows[0]['t']!r} s after the first "
                             f"row's {rows[0]['t']!r}: not a time span")
        r["line"] = line
        rows.append(r)
    if len(rows) < 2:
        raise InputError(f"{path}: expected at least 2 rows of samples, got {len(rows)}")
    return rows


def fit_mass(rows):
    """Least-squares m in fa = m a, a = dv/dt + g e_z - g (T_sp / hover_throttle) R e_z; returns
    (m, rms of the residual, rms of fa)."""
    n = len(rows)
    num = den = 0.0
    acc = []
    for k in range(n):
        lo, hi = max(0, k - 1), min(n - 1, k + 1)
        dt = rows[hi]["t"] - rows[lo]["t"]
        r = rows[k]
        if not r["hover_throttle"] > 0:
            raise InputError(f"line {r['line']}: hover_throttle must be > 0 for --mass fit (or give --mass KG)")
        share = GRAVITY * r["T_sp"] / r["hover_throttle"]
        body_z = (r["R"][2], r["R"][5], r["R"][8])  # R e_z: the third column
        a = [(rows[hi]["v"][i] - rows[lo]["v"][i]) / dt + (GRAVITY if i == 2 else 0.0) - share * body_z[i]
             for i in range(3)]
        acc.append(a)
        num += sum(r["fa"][i] * a[i] for i in range(3))
        den += sum(x * x for x in a)
    if not den > 0:
        raise InputError("--mass fit: the log gives no acceleration to fit a mass to")
    m = num / den
    res = sum((rows[k]["fa"][i] - m * acc[k][i]) * (rows[k]["fa"][i] - m * acc[k][i])
              for k in range(n) for i in range(3))
    total = sum(rows[k]["fa"][i] * rows[k]["fa"][i] for k in range(n) for i in range(3))
    return m, math.sqrt(res / (3 * n)), math.sqrt(total / (3 * n))


def number(x):
    """The shortest decimal that reads back to x (Python's repr), as a YAML float."""
    s = repr(float(x))
    return s if any(c in s for c in ".eEn") else s + ".0"


def csv_text(header, rows):
    return header + "\n" + "".join(",".join(number(x) for x in r) + "\n" for r in rows)


SCENARIO = """\
# Written by scripts/import_flight_log.py from {log}.
# A simulated vehicle under a replayed measured force, beside a real flight; not a flight result.
name: {name}
description: >-
  Replay of the flight log {log_name}: one UAV flies the log's desired position p_d
  (reference.csv, the not-a-knot cubic spline through its samples) from the log's first
  position, under the log's measured aerodynamic residual force fa (disturbance.csv, {how}),
  with every controller. Plant, sensors and gains of config/realistic/figure8_8p5ms.yaml: the
  Hummingbird model (0.68 kg nominal), rigid-body attitude, RotorS Hummingbird rotors with a
  12.5 ms lag, true vehicle 15 % heavier (0.78 kg) with 10 % more inertia, 45 deg tilt limit,
  sensor noise and a 10 ms delay, the saturation-aware inner loop at 500 Hz; without the plant's
  drag, since fa already holds the aerodynamic force of the logged vehicle moving through the air.
  Settled metrics over t >= settle_time, the window scripts/replay_table.py compares with the
  logged flight's own error (recorded.csv).
duration: {duration}
dt: {dt}
attitude_substeps: 5
output_dt: {output_dt}
seed: 1
settle_time: {settle}
controllers: [{controllers}]
gains:
  attitude: {{design: robust}}
vehicle:
  mass: 0.68
  gravity: 9.81
  inertia: [0.007, 0.007, 0.012]
  arm_length: 0.17
  max_tilt: {max_tilt}
plant:
  attitude_coupling: actual
  rotational: rigid_body
  rotors:
    configuration: plus
    thrust_coefficient: {thrust_coefficient}
    torque_coefficient: 1.3677728e-07
    max_speed: {max_speed}
    time_constant: 0.0125
  mass: {sim_mass}
  inertia: [0.0077, 0.0077, 0.0132]
sensors:
  position_noise: 0.01
  velocity_noise: 0.02
  euler_noise: 0.005
  rate_noise: 0.02
  delay: 0.01
leader: {{type: series, file: reference.csv, yaw: 0.0}}
formation:
  offsets: [[0, 0, 0]]
  initial_positions: [[{x0}, {y0}, {z0}]]
wind:
  - {{type: series, file: disturbance.csv, kind: {kind}, scale: 1.0, time_offset: 0.0, interpolation: linear, outside: hold}}
"""


def thrust_needed(force):
    """The thrust [N] and tilt [rad] the simulated vehicle needs to hold its place against the
    force `force` [N]: the vector m g e_z - force."""
    need = [-force[0], -force[1], SIM_MASS * GRAVITY - force[2]]
    thrust = math.hypot(*need)
    return thrust, math.atan2(math.hypot(need[0], need[1]), need[2])


def convert(log, mass_arg="fit", settle_time=5.0):
    """The replay of the log `log` (read_log): ({file name: text} of the four files, the lines to
    print, the warnings). `mass_arg`: 'fit', 'force' or the logged mass in kg (a str or a
    number). Raises InputError for bad input."""
    mass = None
    printed, warnings = [], []
    if mass_arg not in ("fit", "force"):
        try:
            mass = float(mass_arg)
        except (TypeError, ValueError):
            raise InputError(f"--mass: expected a mass in kg, 'fit' or 'force', got '{formation_py.printable(str(mass_arg))}'")
        if not (math.isfinite(mass) and mass > 0):
            raise InputError(f"--mass: expected a mass > 0 kg, got {mass_arg}")
    if not (math.isfinite(settle_time) and settle_time >= 0):
        raise InputError(f"--settle-time: expected a number >= 0, got {settle_time}")
    rows = read_log(log, mass_arg == "fit")
    if mass_arg == "fit":
        mass, residual, rms = fit_mass(rows)
        if not (math.isfinite(mass) and mass > 0):
            raise InputError(f"--mass fit: the fit gives {mass!r} kg, not a mass (give --mass KG)")
        printed.append(f"{PROG}: fitted mass {mass:.4g} kg (residual rms {residual:.3g} N, fa rms {rms:.3g} N)")
    t0 = rows[0]["t"]
    span = rows[-1]["t"] - t0
    if not math.isfinite(span / DT):
        raise InputError(f"{formation_py.printable(log)}: the log spans {span:.6g} s, more steps of {DT:g} s than a "
                         f"float counts")
    steps = math.floor(span / DT + 1e-9)
    if not steps * DT > settle_time:
        raise InputError(f"{formation_py.printable(log)}: the log spans {span:.6g} s, not more than --settle-time "
                         f"({settle_time:g} s)")
    t = [r["t"] - t0 for r in rows]
    fa = [[x / mass for x in r["fa"]] for r in rows] if mass else [r["fa"] for r in rows]
    # Every number written must be finite: fa / mass overflows for a mass near 0, p - p_d for
    # positions near the largest float.
    most_thrust, most_tilt = (0.0, 0), (0.0, 0)  # (value, row)
    for k, r in enumerate(rows):
        if not all(math.isfinite(x) for x in fa[k]):
            raise InputError(f"{formation_py.printable(log)}:{r['line']}: column fa: {r['fa']} / {mass!r} kg is not "
                             f"finite (a mass too small: --mass)")
        force = [SIM_MASS * x for x in fa[k]] if mass else fa[k]
        if not all(math.isfinite(x) for x in force):
            raise InputError(f"{formation_py.printable(log)}:{r['line']}: column fa: the force on the simulated vehicle "
                             f"is not finite")
        thrust, tilt = thrust_needed(force)
        most_thrust, most_tilt = max(most_thrust, (thrust, k)), max(most_tilt, (tilt, k))
    rec = []
    for k, r in enumerate(rows):
        e = [r["p"][i] - r["p_d"][i] for i in range(3)]
        norm = math.hypot(*e)
        if not math.isfinite(norm):
            raise InputError(f"{formation_py.printable(log)}:{r['line']}: columns p, p_d: the tracking error p - p_d is "
                             f"not finite ({r['p']} - {r['p_d']})")
        rec.append([t[k]] + e + [norm])
    files = {
        "disturbance.csv": csv_text("t,x,y,z", [[t[k]] + fa[k] for k in range(len(rows))]),
        "reference.csv": csv_text("t,x,y,z", [[t[k]] + rows[k]["p_d"] for k in range(len(rows))]),
        "recorded.csv": csv_text("t,ex,ey,ez,norm", rec),
    }
    stem = os.path.splitext(os.path.basename(log))[0]
    name = re.sub(r"[^A-Za-z0-9_-]", "_", stem) or "replay"
    how = (f"replayed as the acceleration fa / {mass:.6g} kg times the simulated vehicle's true mass"
           if mass else "replayed as the measured force")
    p0 = rows[0]["p"]
    files["scenario.yaml"] = SCENARIO.format(
        log=formation_py.printable(log), log_name=formation_py.printable(os.path.basename(log).replace("'", "")),
        name=name, how=how,
        duration=number(round(steps * DT, 9)), dt=number(DT), output_dt=number(OUTPUT_DT),
        settle=number(settle_time), controllers=", ".join(controllers()[0]),
        x0=number(p0[0]), y0=number(p0[1]), z0=number(p0[2]),
        kind="acceleration" if mass else "force", sim_mass=number(SIM_MASS),
        thrust_coefficient=number(THRUST_COEFFICIENT), max_speed=number(MAX_SPEED), max_tilt=number(MAX_TILT))
    for f, text in files.items():
        if len(text.encode("utf-8")) > formation_py.SERIES_MAX_BYTES:
            raise InputError(f"{formation_py.printable(log)}: {f} would take {len(text.encode('utf-8'))} bytes, above "
                             f"formation_sim's limit of {formation_py.SERIES_MAX_BYTES} for a series file")
    if most_thrust[0] > MAX_THRUST or most_tilt[0] > MAX_TILT:
        if most_thrust[0] > MAX_THRUST:
            kw = most_thrust[1]
            what = f"{most_thrust[0]:.3g} N of thrust, above the {MAX_THRUST:.3g} N its rotors give"
        else:
            kw = most_tilt[1]
            what = f"a tilt of {math.degrees(most_tilt[0]):.3g} deg, above its {math.degrees(MAX_TILT):.3g} deg limit"
        warnings.append(f"{PROG}: warning: the replayed force at t = {t[kw]:.6g} s (line {rows[kw]['line']}) needs "
                        f"{what} to hold the simulated {SIM_MASS:g} kg vehicle in place"
                        + (" (fa is replayed as a force: is the logged vehicle heavier? --mass fit)"
                           if not mass else ""))
    printed.append(f"{PROG}: {len(rows)} samples over {span:.6g} s; disturbance as "
                   f"{'acceleration' if mass else 'force'}")
    return files, printed, warnings


def main():
    ap = formation_py.ArgumentParser(prog=PROG, description="Turns a Neural-Fly flight log into a formation_sim replay.")
    ap.add_argument("log")
    ap.add_argument("--out", required=True, help="the folder to write (created; its four files replaced as a set)")
    ap.add_argument("--mass", default="fit",
                    help="'fit' (the default: the logged vehicle's mass fitted from the log), the logged vehicle's "
                         "mass in kg, or 'force' (fa replayed as a force, on the simulated vehicle)")
    ap.add_argument("--settle-time", type=float, default=5.0,
                    help="s, the start of the compared window (default 5)")
    a = ap.parse_args()
    try:
        files, printed, warnings = convert(a.log, a.mass, a.settle_time)
    except InputError as e:
        formation_py.fail(PROG, e)
    for line in printed[:-1]:
        print(line)
    for line in warnings:
        print(line, file=sys.stderr)
    if not controllers()[1]:
        print(f"{PROG}: note: the Python module formation does not import (PYTHONPATH=build/python): the scenario "
              f"lists the library's controllers ({', '.join(LIBRARY_CONTROLLERS)})", file=sys.stderr)
    try:
        formation_py.write_set(a.out, files)
    except OSError as e:
        formation_py.fail(PROG, f"{formation_py.printable(a.out)}: cannot write: {e.strerror}", 1)
    out = formation_py.printable(a.out)
    print(f"{printed[-1].replace(PROG + ': ', PROG + ': wrote ' + out + '/ (', 1)}): run  formation_sim "
          f"{os.path.join(out, 'scenario.yaml')} --out {os.path.join(out, 'results')}")


if __name__ == "__main__":
    main()
