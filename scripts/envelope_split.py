#!/usr/bin/env python3
"""Splits a Monte Carlo campaign's runs by the physical envelope, and reports per controller.

usage: envelope_split.py BATCH_DIR --scenario SCENARIO.yaml [--margin DEG] [--markdown]

For every run of BATCH_DIR/runs.csv (the output of `formation_sim batch`), the tilt the vehicle
needs just to hold its position against the mean wind of that run:

    tilt(t) = atan2(|s F_h(t)|, m g - s F_z(t))      (90 deg or more when s F_z(t) >= m g)

maximised over the scenario's duration at its step dt, with m the run's true mass (its
`plant.mass` column when the campaign draws it, else the scenario's `plant.mass`, else
`vehicle.mass`), s its `wind_scale` (1 when not drawn) and F(t) the scenario's wind force:
force components evaluated by the library itself (formation.WindComponent), air-velocity
components (`kind: velocity`, constant) as the drag of a vehicle at rest in that air
(plant.drag times the air velocity); Dryden turbulence has zero mean and is left out. A run is
inside the envelope when that tilt is at most vehicle.max_tilt minus --margin (default 5 deg,
for the manoeuvre and the turbulence, which the formula leaves out) and the vertical wind stays
below the weight. Needs a scenario with vehicle.max_tilt.

Prints, per controller and side (inside / outside), the (run, UAV) pairs, how many diverged,
how many ended more than 1 m off (settled RMS error), and the mean, median, p95 and maximum of
the settled RMS error over the pairs that did not diverge (as aggregate.csv: p95 by linear
interpolation). Needs the formation Python module (PYTHONPATH=build/python) under Debian's
/usr/bin/python3. Exit status: 0 done; 2 bad input; 1 anything else.
"""

import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import formation_py  # noqa: E402
from formation_py import InputError  # noqa: E402

PROG = "envelope_split.py"


def import_formation():
    try:
        import formation  # noqa: F401
    except ImportError as e:
        raise InputError(f"cannot import the formation module ({e}): build it and set PYTHONPATH=build/python")
    return sys.modules["formation"]


def opt(scenario, key):
    """The scenario's value of `key`, or None when the key is not set."""
    try:
        return scenario.get(key)
    except KeyError:
        return None


def wind_force_fn(fm, scenario):
    """F(t) [N] of the scenario's mean wind (see the module comment)."""
    force = []
    drag_velocity = [0.0, 0.0, 0.0]
    drag = opt(scenario, "plant.drag")
    for i, w in enumerate(opt(scenario, "wind") or []):
        if w["type"] == "dryden":
            continue
        if w.get("kind", "force") == "velocity":
            if w["type"] != "constant":
                raise InputError(f"wind[{i}]: only a constant air velocity is supported here, got type {w['type']}")
            drag_velocity = [a + b for a, b in zip(drag_velocity, w["amplitude"])]
            continue
        c = fm.WindComponent()
        c.type = getattr(fm.WindType, w["type"])
        c.amplitude = w["amplitude"]
        for key in ("start", "duration", "angular_frequency", "phase"):
            if key in w:
                setattr(c, key, w[key])
        if "wavelength" in w:
            c.wavelength = getattr(fm.GustWavelength, w["wavelength"])
        force.append(c)
    wind = fm.Wind(force)
    drag_force = [0.0, 0.0, 0.0]
    if any(drag_velocity):
        if drag is None:
            raise InputError("an air-velocity wind without plant.drag")
        drag_force = [d * v for d, v in zip(drag, drag_velocity)]

    def at(t):
        f = wind(t)
        return [f[0] + drag_force[0], f[1] + drag_force[1], f[2] + drag_force[2]]

    return at


def required_tilt(forces, mass, gravity, scale):
    """The worst tilt over `forces` [(|F_h|, F_z) at every step] for one run's mass and scale."""
    worst = 0.0
    for horizontal, up in forces:
        worst = max(worst, math.atan2(scale * horizontal, mass * gravity - scale * up))
    return worst


def p95(values):
    v = sorted(values)
    if not v:
        return float("nan")
    h = (len(v) - 1) * 0.95
    lo = int(math.floor(h))
    hi = min(lo + 1, len(v) - 1)
    return v[lo] + (h - lo) * (v[hi] - v[lo])


def metres(x):
    if math.isnan(x):
        return "-"
    return f"{x:.2f} m" if x >= 1 else f"{x * 1000:.1f} mm"


def main(argv):
    ap = formation_py.ArgumentParser(prog=PROG, description="Split a Monte Carlo campaign by the physical envelope.")
    ap.add_argument("batch_dir")
    ap.add_argument("--scenario", required=True)
    ap.add_argument("--margin", type=float, default=5.0, help="degrees below vehicle.max_tilt (default 5)")
    ap.add_argument("--markdown", action="store_true")
    args = ap.parse_args(argv)
    try:
        fm = import_formation()
        runs_csv = os.path.join(args.batch_dir, "runs.csv")
        if not os.path.isfile(runs_csv):
            raise InputError(f"{runs_csv}: no such file (expected a formation_sim batch output folder)")
        try:
            scenario = fm.load_scenario(args.scenario)
        except fm.ScenarioError as e:
            raise InputError(str(e))
        max_tilt = opt(scenario, "vehicle.max_tilt")
        if not max_tilt:
            raise InputError(f"{args.scenario}: vehicle.max_tilt is not set: no envelope to split by")
        gravity = scenario.get("vehicle.gravity")
        default_mass = opt(scenario, "plant.mass") or scenario.get("vehicle.mass")
        dt = scenario.get("dt")
        steps = int(round(scenario.get("duration") / dt))
        times = [k * dt for k in range(steps + 1)]
        force_at = wind_force_fn(fm, scenario)
        forces = []  # the same for every run: only the mass and the scale differ
        for t in times:
            f = force_at(t)
            forces.append((math.hypot(f[0], f[1]), f[2]))
        limit = max_tilt - math.radians(args.margin)

        rows = list(formation_py.read_csv(runs_csv, ["run_id", "controller", "rmse_settled", "diverged_at"],
                                          optional=["plant.mass", "wind_scale"]))
        if not rows:
            raise InputError(f"{runs_csv}: no runs")
        tilt_of_run = {}
        stats = {}
        for line, r in rows:
            run = r["run_id"]
            try:
                if run not in tilt_of_run:
                    mass = float(r["plant.mass"]) if r.get("plant.mass") else default_mass
                    scale = float(r["wind_scale"]) if r.get("wind_scale") else 1.0
                    tilt_of_run[run] = required_tilt(forces, mass, gravity, scale)
                e = float(r["rmse_settled"]) if r["rmse_settled"] else float("inf")
            except ValueError:
                raise InputError(f"{runs_csv}:{line}: plant.mass, wind_scale or rmse_settled is not a number")
            side = "inside" if tilt_of_run[run] <= limit else "outside"
            s = stats.setdefault((r["controller"], side), {"pairs": 0, "diverged": 0, "lost": 0, "rmse": []})
            s["pairs"] += 1
            if r["diverged_at"]:
                s["diverged"] += 1
                continue
            s["rmse"].append(e)
            if e > 1.0:
                s["lost"] += 1
    except InputError as e:
        formation_py.fail(PROG, e)
    except OSError as e:
        formation_py.fail(PROG, e, 1)

    inside_runs = sum(1 for t in tilt_of_run.values() if t <= limit)
    print(f"{args.batch_dir}: {len(tilt_of_run)} runs, {inside_runs} inside the envelope "
          f"(needed tilt <= {math.degrees(limit):.1f} deg = vehicle.max_tilt {math.degrees(max_tilt):.1f} - "
          f"{args.margin:g} deg), {len(tilt_of_run) - inside_runs} outside; needed tilt over the runs "
          f"{math.degrees(min(tilt_of_run.values())):.1f} to {math.degrees(max(tilt_of_run.values())):.1f} deg")
    controllers = []
    for _, r in rows:
        if r["controller"] not in controllers:
            controllers.append(r["controller"])
    header = ["controller", "envelope", "pairs", "diverged", "pairs > 1 m", "mean", "median", "p95", "max"]
    if args.markdown:
        print("| " + " | ".join(header) + " |")
        print("|" + "---|" * len(header))
    else:
        print(",".join(header))
    for c in controllers:
        for side in ("inside", "outside"):
            s = stats.get((c, side))
            if not s:
                continue
            v = sorted(s["rmse"])
            mean = sum(v) / len(v) if v else float("nan")
            median = v[(len(v) - 1) // 2] if len(v) % 2 else (v[len(v) // 2 - 1] + v[len(v) // 2]) / 2 if v else float("nan")
            cells = [c, side, str(s["pairs"]), str(s["diverged"]), str(s["lost"]),
                     metres(mean), metres(median), metres(p95(v)), metres(v[-1] if v else float("nan"))]
            print(("| " + " | ".join(cells) + " |") if args.markdown else ",".join(cells))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
