#!/usr/bin/env python3
"""rbf_bsmc_robust against RotorPy's SE3 controller, both on RotorPy's vehicle.

Both fly RotorPy's AscTec Hummingbird (rotorpy.vehicles.hummingbird_params: rotor dynamics,
parasitic and rotor drag, translational lift) in rotorpy.simulate.simulate at 500 Hz, with the
control abstraction cmd_ctbm (collective thrust and body moments), along a circle of radius 2 m
at 2 m height, once every 10 s (1.26 m/s), from the circle's start (its position and velocity;
--from-rest: at rest there), in a 4 m/s mean wind along x with Dryden gusts (RotorPy's
DrydenGust at altitude 2 m with sig_wind 60 per axis: RotorPy's sigma is a parameter of its
discrete filter, not the gusts' deviation, which the script measures and prints; 60 is the top of
the range RotorPy's own wind_filter_example draws). Both meet the same gusts: the wind is drawn
once (numpy seeded) and replayed. Ours is formation.rotorpy.Controller:
its nominal model from the same quad_params, the position loop at 100 Hz, the saturation-aware
attitude loop at every call (500 Hz). Prints each controller's mean and maximum tracking error,
the time flown and RotorPy's exit status (its ExitStatus: with terminate=False a flight that
lasts the whole duration ends in TIMEOUT, "Simulation end time reached"; any other status is a
failure RotorPy detected, such as OVER_SPEED, and the flight stopped there). What each status
seen means is printed, in RotorPy's words, above the table.

RotorPy is not part of this project: point at a checkout (github.com/spencerfolk/rotorpy) with
FORMATION_ROTORPY=<checkout> (or PYTHONPATH). It needs numpy, scipy and, for DrydenGust, torch
(Debian: python3-numpy python3-scipy python3-torch).

    FORMATION_ROTORPY=~/src/rotorpy PYTHONPATH=build/python /usr/bin/python3 \\
        examples/python/rotorpy_compare.py [--duration 20] [--mean-wind 4] [--sigma 60] [--seed 0] [--from-rest]
"""
import argparse
import time

import numpy as np

import formation.rotorpy as frp


class ReplayWind:
    """A RotorPy wind profile that gives a precomputed series, one value per update() call."""

    def __init__(self, series):
        self.series, self.k = series, 0

    def update(self, t, position):
        w = self.series[min(self.k, len(self.series) - 1)]
        self.k += 1
        return w


def fly(controller, qp, args, wind_series):
    from rotorpy.estimators.nullestimator import NullEstimator
    from rotorpy.sensors.external_mocap import MotionCapture
    from rotorpy.sensors.imu import Imu
    from rotorpy.simulate import simulate
    from rotorpy.trajectories.circular_traj import ThreeDCircularTraj
    from rotorpy.vehicles.multirotor import Multirotor
    from rotorpy.world import World

    dt = 1.0 / args.rate
    vehicle = Multirotor(qp, control_abstraction="cmd_ctbm")
    trajectory = ThreeDCircularTraj(center=np.array([0.0, 0.0, 2.0]), radius=np.array([2.0, 2.0, 0.0]),
                                    freq=np.array([0.1, 0.1, 0.0]))
    hover = np.sqrt(qp["mass"] * 9.81 / (qp["num_rotors"] * qp["k_eta"]))
    start = trajectory.update(0.0)
    x0 = {"x": start["x"], "v": np.zeros(3) if args.from_rest else start["x_dot"], "q": np.array([0.0, 0.0, 0.0, 1.0]), "w": np.zeros(3),
          "wind": np.zeros(3), "rotor_speeds": np.full(qp["num_rotors"], hover)}
    quiet = {"pos_noise_density": np.zeros(3), "vel_noise_density": np.zeros(3), "att_noise_density": np.zeros(3),
             "rate_noise_density": np.zeros(3), "vel_artifact_max": 0, "vel_artifact_prob": 0,
             "rate_artifact_max": 0, "rate_artifact_prob": 0}
    start = time.perf_counter()
    out = simulate(World.empty((-20, 20, -20, 20, -20, 20)), x0, vehicle, controller, trajectory,
                   ReplayWind(wind_series), Imu(p_BS=np.zeros(3), R_BS=np.eye(3), sampling_rate=args.rate),
                   MotionCapture(sampling_rate=args.rate, mocap_params=quiet, with_artifacts=False), NullEstimator(),
                   args.duration, dt, 0.25, use_mocap=False, terminate=False)
    wall = time.perf_counter() - start
    t, state, flat, status = out[0], out[1], out[3], out[8]
    error = np.linalg.norm(state["x"] - flat["x"], axis=1)
    return t, error, status, wall


def exit_meaning(status, t_flown, duration):
    """What RotorPy's exit status of a flight means, from the status itself (its name and
    RotorPy's own text): TIMEOUT is the whole duration flown, anything else a failure."""
    if status is None:
        return "none: RotorPy returned no exit status (flown %.3g s)" % t_flown
    words = getattr(status, "value", str(status))
    if status.name == "TIMEOUT":
        return "RotorPy's \"%s\": the whole %g s flown (terminate=False: no early stop)" % (words, duration)
    if status.name == "COMPLETE":
        return "RotorPy's \"%s\": stopped at the trajectory's end, t = %.3g s" % (words, t_flown)
    return "RotorPy's \"%s\": a failure, the flight stopped at t = %.3g s" % (words, t_flown)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=20.0, help="[s] (default %(default)s)")
    ap.add_argument("--rate", type=int, default=500, help="RotorPy's sim rate [Hz] (default %(default)s)")
    ap.add_argument("--position-rate", type=int, default=100, help="our position loop [Hz] (default %(default)s)")
    ap.add_argument("--mean-wind", type=float, default=4.0, help="mean wind along x [m/s] (default %(default)s)")
    ap.add_argument("--sigma", type=float, default=60.0, help="DrydenGust's sig_wind per axis (default %(default)s)")
    ap.add_argument("--seed", type=int, default=0, help="numpy seed of the gusts (default %(default)s)")
    ap.add_argument("--from-rest", action="store_true", help="start at rest (default: on the circle, at its velocity)")
    ap.add_argument("--settle", type=float, default=5.0, help="errors also over t >= this [s] (default %(default)s)")
    args = ap.parse_args()

    frp.import_rotorpy()  # FORMATION_ROTORPY or PYTHONPATH; an ImportError that says so otherwise
    from rotorpy.controllers.quadrotor_control import SE3Control
    try:
        from rotorpy.wind.dryden_winds import DrydenGust
    except ImportError as e:
        raise SystemExit("rotorpy_compare.py: RotorPy's DrydenGust cannot be imported (%s): it needs torch "
                         "(apt-get install python3-torch)" % e)

    qp = frp.hummingbird_params()
    np.random.seed(args.seed)
    gust = DrydenGust(dt=1.0 / args.rate, avg_wind=np.array([args.mean_wind, 0.0, 0.0]),
                      sig_wind=np.full(3, args.sigma), altitude=2.0)
    steps = int(round(args.duration * args.rate)) + 2
    wind = [gust.update(k / args.rate, None) for k in range(steps)]
    w = np.array(wind)
    print("RotorPy Hummingbird (%.2f kg), circle r = 2 m at 1.26 m/s from %s, %g s at %d Hz; wind mean %s m/s, "
          "gusts' standard deviation %s m/s (measured)" % (
              qp["mass"], "rest" if args.from_rest else "the circle's start", args.duration, args.rate,
              np.round(w.mean(axis=0), 2), np.round(w.std(axis=0), 2)))
    controllers = [
        ("rbf_bsmc_robust (formation.rotorpy.Controller, %d/%d Hz)" % (args.position_rate, args.rate),
         frp.Controller(qp, "rbf_bsmc_robust", position_rate=args.position_rate, sim_rate=args.rate)),
        ("SE3Control (RotorPy)", SE3Control(qp)),
    ]
    flights = [(label,) + fly(controller, qp, args, wind) for label, controller in controllers]
    seen = []
    for _, t, _, status, _ in flights:
        name = status.name if status is not None else "none"
        if name not in seen:
            seen.append(name)
            print("exit %s: %s" % (name, exit_meaning(status, float(t[-1]), args.duration)))
    print("%-58s %10s %10s %14s %10s %10s  %s" % ("controller", "mean [m]", "max [m]", "mean t>=%gs" % args.settle,
                                                 "wall [s]", "flown [s]", "exit"))
    for label, t, error, status, wall in flights:
        settled = t >= args.settle
        print("%-58s %10.4f %10.4f %14.4f %10.1f %10.3f  %s" % (
            label, error.mean(), error.max(), error[settled].mean() if settled.any() else float("nan"), wall,
            float(t[-1]), status.name if status is not None else "none"))


if __name__ == "__main__":
    main()
