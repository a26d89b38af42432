#!/usr/bin/env python3
"""Side-by-side speed of formation_sim and RotorPy on comparable work, in one run.

The work: N vehicles (default 1) follow a circle for T seconds of simulated time (default 20)
with every loop at R Hz (default 500: controller and integrator step 1/R), under a constant
wind (or RotorPy's Dryden gust, --wind dryden; formation_sim then uses a constant wind of the
same mean, it has no Dryden model). Both tools are timed on this machine in the same run,
each figure the median of --reps repetitions:

  formation_sim   the whole process (YAML parsing, simulation, CSV traces written), per
                  controller: rbf_bsmc (the paper's), bsmc; N vehicles = an N-UAV formation;
  RotorPy         rotorpy.simulate.simulate() with its SE3 controller and Multirotor
                  (Crazyflie parameters), called once per vehicle (it simulates one vehicle
                  per call), timed in-process: the import is not counted.

RotorPy is not vendored here: give its source folder with --rotorpy-src DIR (or put it on
PYTHONPATH). When it cannot be imported, its rows are skipped with a message saying why.
Run with Debian's python (numpy and scipy from python3-numpy, python3-scipy):

  /usr/bin/python3 scripts/compare_rotorpy.py [--bin build/apps/formation_sim]
      [--rotorpy-src DIR] [--duration 20] [--rate 500] [--vehicles 1] [--wind constant|dryden]
      [--reps 5] [--rotorpy-reps 3] [--markdown]
"""
import os
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import formation_py  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
WIND = [1.0, -0.5, 0.2]  # constant wind [m/s for RotorPy, N for formation_sim: comparable work, not equal physics]


def scenario_yaml(duration, rate, vehicles):
    dt = 1.0 / rate
    offsets = ", ".join("[%g, 0, 0]" % (2.0 * i) for i in range(vehicles))
    starts = ", ".join("[%g, 0, 1]" % (5.0 + 2.0 * i) for i in range(vehicles))
    return f"""name: rotorpy_comparison
description: circle of radius 5 m at {rate} Hz for {duration} s, {vehicles} UAV(s), constant wind
duration: {duration}
dt: {dt!r}
seed: 1
settle_time: {min(2.0, duration / 2)!r}
vehicle: {{mass: 1.0, gravity: 9.81, inertia: [0.01, 0.01, 0.02], arm_length: 0.17}}
plant: {{attitude_coupling: commanded}}
leader: {{type: spiral, center: [0, 0, 1], radius: 5.0, period: 20.0, climb_rate: 0.0, phase: 0.0, yaw_offset: 1.5707963267948966}}
formation:
  offsets: [{offsets}]
  initial_positions: [{starts}]
wind:
  - {{type: constant, amplitude: [{WIND[0]}, {WIND[1]}, {WIND[2]}]}}
gains:
  position: {{lambda: 3, gamma: 2, c1: 2, c2: 2, epsilon: 0.05}}
  attitude: {{lambda: 5, gamma: 5, c1: 2, c2: 2, epsilon: 0.05}}
  rbf: {{neurons: 50, a: 0.2, b: 28.284271247461902, eta: 0.2, beta: 0.3, center_range: 15, initial_weights: uniform}}
"""


def time_formation(binary, scenario, controller, reps, threads):
    times = []
    with tempfile.TemporaryDirectory() as out:
        for _ in range(reps):
            start = time.perf_counter()
            r = subprocess.run([binary, scenario, "--controllers", controller, "--out", out, "--quiet",
                                "--threads", str(threads)], capture_output=True, text=True)
            times.append(time.perf_counter() - start)
            if r.returncode not in (0, 3):
                sys.exit("compare_rotorpy.py: error: formation_sim failed (%d): %s" % (r.returncode, r.stderr.strip()))
    return statistics.median(times)


def import_rotorpy(wind):
    """(modules, None) or (None, reason)."""
    try:
        import numpy as np
        from rotorpy.controllers.quadrotor_control import SE3Control
        from rotorpy.estimators.nullestimator import NullEstimator
        from rotorpy.sensors.external_mocap import MotionCapture
        from rotorpy.sensors.imu import Imu
        from rotorpy.simulate import simulate
        from rotorpy.trajectories.circular_traj import ThreeDCircularTraj
        from rotorpy.vehicles.crazyflie_params import quad_params
        from rotorpy.vehicles.multirotor import Multirotor
        from rotorpy.wind.default_winds import ConstantWind
        from rotorpy.world import World
        DrydenGust = None
        if wind == "dryden":  # this module needs torch too
            from rotorpy.wind.dryden_winds import DrydenGust
    except Exception as e:  # ImportError, or a missing dependency inside RotorPy
        return None, "%s: %s" % (type(e).__name__, e)
    return dict(np=np, SE3Control=SE3Control, NullEstimator=NullEstimator, MotionCapture=MotionCapture, Imu=Imu,
                simulate=simulate, ThreeDCircularTraj=ThreeDCircularTraj, quad_params=quad_params,
                Multirotor=Multirotor, ConstantWind=ConstantWind, DrydenGust=DrydenGust, World=World), None


def time_rotorpy(m, duration, rate, vehicles, wind, reps):
    np = m["np"]
    qp = m["quad_params"]
    times = []
    for _ in range(reps):
        start = time.perf_counter()
        for i in range(vehicles):
            vehicle = m["Multirotor"](qp)
            controller = m["SE3Control"](qp)
            traj = m["ThreeDCircularTraj"](center=np.array([2.0 * i, 0, 1]), radius=np.array([5, 5, 0]),
                                           freq=np.array([0.05, 0.05, 0]))
            wind_profile = (m["ConstantWind"](*WIND) if wind == "constant"
                            else m["DrydenGust"](dt=1.0 / rate, avg_wind=np.array(WIND), sig_wind=np.array([0.5, 0.5, 0.2])))
            x0 = dict(vehicle.initial_state)
            x0["x"] = np.array([5.0 + 2.0 * i, 0, 1])
            world = m["World"].empty((-50, 50, -50, 50, -50, 50))
            imu = m["Imu"](p_BS=np.zeros(3), R_BS=np.eye(3), sampling_rate=rate)
            mocap = m["MotionCapture"](sampling_rate=rate, mocap_params={
                "pos_noise_density": np.zeros(3), "vel_noise_density": np.zeros(3), "att_noise_density": np.zeros(3),
                "rate_noise_density": np.zeros(3), "vel_artifact_max": 0, "vel_artifact_prob": 0,
                "rate_artifact_max": 0, "rate_artifact_prob": 0}, with_artifacts=False)
            m["simulate"](world, x0, vehicle, controller, traj, wind_profile, imu, mocap, m["NullEstimator"](),
                          duration, 1.0 / rate, 0.25, use_mocap=False, terminate=False)
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main():
    ap = formation_py.ArgumentParser(prog="compare_rotorpy.py", description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default=os.path.join(ROOT, "build", "apps", "formation_sim"))
    ap.add_argument("--rotorpy-src", help="RotorPy's source folder (the one holding rotorpy/)")
    ap.add_argument("--duration", type=float, default=20.0)
    ap.add_argument("--rate", type=int, default=500)
    ap.add_argument("--vehicles", type=int, default=1)
    ap.add_argument("--wind", choices=["constant", "dryden"], default="constant")
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--rotorpy-reps", type=int, default=3)
    ap.add_argument("--threads", type=int, default=1, help="formation_sim --threads (default 1)")
    ap.add_argument("--markdown", action="store_true", help="print the table as Markdown")
    a = ap.parse_args()
    if not (a.duration > 0 and a.rate > 0 and a.vehicles > 0 and a.reps > 0 and a.rotorpy_reps > 0):
        sys.exit("compare_rotorpy.py: error: --duration, --rate, --vehicles and the repetitions must be positive")
    if not os.access(a.bin, os.X_OK):
        sys.exit("compare_rotorpy.py: error: no program at %s (build first, or give --bin)" % a.bin)
    if a.rotorpy_src:
        sys.path.insert(0, os.path.abspath(a.rotorpy_src))

    rows = []  # (tool, what, median seconds)
    with tempfile.TemporaryDirectory() as tmp:
        scenario = os.path.join(tmp, "scenario.yaml")
        with open(scenario, "w") as f:
            f.write(scenario_yaml(a.duration, a.rate, a.vehicles))
        for c in ("rbf_bsmc", "bsmc"):
            rows.append(("formation_sim", c + ", whole process, CSV written", time_formation(a.bin, scenario, c, a.reps, a.threads)))

    m, why = import_rotorpy(a.wind)
    if m is None:
        print("compare_rotorpy.py: RotorPy skipped: it cannot be imported (%s); give --rotorpy-src DIR with its "
              "source (github.com/spencerfolk/rotorpy) or put it on PYTHONPATH" % why, file=sys.stderr)
    else:
        rows.append(("RotorPy", "simulate(), SE3Control, %s wind, in-process" % a.wind,
                     time_rotorpy(m, a.duration, a.rate, a.vehicles, a.wind, a.rotorpy_reps)))

    head = "%g s simulated, %d vehicle(s), every loop at %d Hz (%d steps per vehicle)" % (
        a.duration, a.vehicles, a.rate, round(a.duration * a.rate))
    base = rows[0][2]
    if a.markdown:
        print("| tool | run | median wall [s] | vs formation_sim rbf_bsmc |\n|---|---|---:|---:|")
        for tool, what, t in rows:
            print("| %s | %s | %.4g | %.3gx |" % (tool, what, t, t / base))
        print("\n%s; formation_sim medians of %d runs, RotorPy of %d." % (head, a.reps, a.rotorpy_reps))
    else:
        print(head)
        print("%-14s %-52s %14s %12s" % ("tool", "run", "median[s]", "ratio"))
        for tool, what, t in rows:
            print("%-14s %-52s %14.4g %11.3gx" % (tool, what, t, t / base))


if __name__ == "__main__":
    main()
