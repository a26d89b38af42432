#!/usr/bin/env python3
"""Speed of the Python module, side by side with formation_sim (not a ctest test: the figures
depend on the machine and on what else runs on it).

    PYTHONPATH=build/python /usr/bin/python3 scripts/bench_python.py [--rounds 11] [--threads 1]

1. formation.run on a scenario (default config/scenario1.yaml) against `formation_sim` on the
   same file, interleaved round by round: the median wall and CPU time (user + system, all
   threads; the steadier figure on a shared machine) of each and their ratio. Both
   sides do the same work: load, simulate, write the five output files (formation.run +
   Result.write); the time of formation.run alone (no files) is shown too.
2. The per-call cost of formation.step from Python on Scenario 1's UAV 1 (rbf_bsmc, bsmc, mpc):
   the step call alone (references precomputed), a whole Python loop iteration (leader,
   follower_reference, step), against the C++ cost per step inside formation.run (one
   thread, no traces; it includes the leader, the reference and the metrics).
3. Result.traces (the arrays made from the stored doubles) against Result._traces_via_csv (the
   CSV text written and parsed back, as traces() was made before), at each --traces-durations
   (default 20 and 200 s of flight): one run's traces (rbf_bsmc, UAV 1) and all the runs' (the
   12 of Scenario 1), wall time, interleaved round by round, beside the time of formation.run.
   `--only-traces` runs this part alone.
4. formation.fly (the controller apart from the vehicle), CPU time, interleaved round by round:
   a. with a formation.Controller (the loop in C++) against formation.run, per controller of the
      scenario: fly on every UAV (each its own Controller) against run(controllers=[name],
      threads=1) followed by traces() of every UAV (the same output), and their ratio;
   b. a Python controller called every substep: the cost per call of a trivial callable (constant
      hover thrust; what fly itself costs around a Python call: the measured and reference dicts,
      the call, the vehicle's substep), of a PID written in Python (numpy, as a user writes one),
      and of the object path with a formation.Controller behind Python methods, beside the C++
      cost per substep of fly with that formation.Controller.
   `--only-fly` runs this part alone.
"""
import math
import os
import pathlib
import resource
import shutil
import statistics
import subprocess
import tempfile
import time
import sys
import warnings

import formation

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import formation_py  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]


def main():
    ap = formation_py.ArgumentParser(prog="bench_python.py", description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=str(ROOT / "config" / "scenario1.yaml"))
    ap.add_argument("--bin", default=str(ROOT / "build" / "apps" / "formation_sim"))
    ap.add_argument("--rounds", type=int, default=11)
    ap.add_argument("--threads", type=int, default=1, help="threads of both runners (default %(default)s)")
    ap.add_argument("--duration", type=float, help="run the scenario with this duration [s] instead (a copy in a temporary folder)")
    ap.add_argument("--steps", type=int, default=2000, help="Python step calls per timing (default %(default)s)")
    ap.add_argument("--traces-durations", default="20,200",
                    help="flight durations [s] of the traces() timing (default %(default)s)")
    ap.add_argument("--only-traces", action="store_true", help="only the traces() timing (part 3)")
    ap.add_argument("--only-fly", action="store_true", help="only the formation.fly timing (part 4)")
    args = ap.parse_args()
    if args.only_traces:
        bench_traces(args)
        return
    if args.only_fly:
        bench_fly(args)
        return
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="formation_bench_"))
    try:
        if args.duration:
            edited = formation.load_scenario(args.scenario)
            edited.duration = args.duration
            path = tmp / ("%s_%gs.yaml" % (edited.name, args.duration))
            path.write_text(edited.source_yaml)
            args.scenario = str(path)
        cli, py, py_run, cli_cpu, py_cpu = [], [], [], [], []

        def children_cpu():
            u = resource.getrusage(resource.RUSAGE_CHILDREN)
            return u.ru_utime + u.ru_stime

        for _ in range(args.rounds):
            c0, t0 = children_cpu(), time.perf_counter()
            subprocess.run([args.bin, args.scenario, "--out", str(tmp / "cli"), "--quiet", "--threads", str(args.threads)],
                           check=True, stderr=subprocess.DEVNULL)
            cli.append(time.perf_counter() - t0)
            cli_cpu.append(children_cpu() - c0)
            c0, t0 = time.process_time(), time.perf_counter()
            r = formation.run(formation.load_scenario(args.scenario), threads=args.threads)
            t1 = time.perf_counter()
            r.write(str(tmp / "py"))
            py.append(time.perf_counter() - t0)
            py_cpu.append(time.process_time() - c0)
            py_run.append(t1 - t0)
        for name in ("errors.csv", "disturbance.csv", "states.csv", "summary.csv", "scenario.yaml"):
            assert (tmp / "cli" / name).read_bytes() == (tmp / "py" / name).read_bytes(), name
        m_cli, m_py, m_run, c_cli, c_py = (statistics.median(x) for x in (cli, py, py_run, cli_cpu, py_cpu))
        ratios = [p / c for p, c in zip(py, cli)]
        cpu_ratios = [p / c for p, c in zip(py_cpu, cli_cpu)]
        print("%s%s, %d thread(s), median of %d interleaved rounds:" % (
            os.path.relpath(args.scenario) if not args.duration else "the scenario",
            " with duration %g s" % args.duration if args.duration else "", args.threads, args.rounds))
        print("                                              wall [ms]   CPU [ms]")
        print("  formation_sim (process, load, run, write)   %8.1f   %8.1f" % (1e3 * m_cli, 1e3 * c_cli))
        print("  formation.run + Result.write (same work)    %8.1f   %8.1f" % (1e3 * m_py, 1e3 * c_py))
        print("  formation.run alone (no files)              %8.1f" % (1e3 * m_run))
        print("  ratio Python / formation_sim, median of the per-round ratios: wall %.3f, CPU %.3f" % (
            statistics.median(ratios), statistics.median(cpu_ratios)))

        sc = formation.load_scenario(args.scenario)
        leader, wind, dt, n = sc.leader_trajectory(), sc.wind_model(), sc.get("dt"), args.steps
        refs = [formation.follower_reference(leader(k * dt), sc.offset(0)) for k in range(n)]
        print("per step of UAV 1, CPU time, median of %d rounds of %d steps [us]:" % (args.rounds, n))
        print("  controller   step from Python   Python loop iteration   C++ step in formation.run   Python - C++")
        for controller in ("rbf_bsmc", "bsmc", "mpc"):
            model = sc.uav_model(controller)
            call, loop, cpp = [], [], []
            for _ in range(args.rounds):
                data = model.make_data(sc.initial_state(0), sc.uav_seed(0))
                step = formation.step
                t0 = time.process_time()
                for k in range(n):
                    step(model, data, refs[k], wind, k * dt)
                call.append((time.process_time() - t0) / n)
                data = model.make_data(sc.initial_state(0), sc.uav_seed(0))
                offset = sc.offset(0)
                t0 = time.process_time()
                for k in range(n):
                    t = k * dt
                    step(model, data, formation.follower_reference(leader(t), offset), wind, t)
                loop.append((time.process_time() - t0) / n)
                t0 = time.process_time()
                formation.run(sc, controllers=[controller], threads=1, traces=False)
                cpp.append((time.process_time() - t0) / (sc.steps * sc.uav_count))
            m_call, m_loop, m_cpp = (statistics.median(x) for x in (call, loop, cpp))
            print("  %-10s %16.2f %23.2f %27.2f %14.2f" % (controller, 1e6 * m_call, 1e6 * m_loop, 1e6 * m_cpp,
                                                          1e6 * (m_call - m_cpp)))
        t0 = time.process_time()
        for _ in range(n):
            formation.sg(0.01, 0.05)
        print("  (a trivial bound call, formation.sg: %.2f us)" % (1e6 * (time.process_time() - t0) / n))
        bench_traces(args)
        bench_fly(args)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def bench_traces(args):
    print("Result.traces from the stored doubles against the CSV round trip (_traces_via_csv), wall time,")
    print("median of %d interleaved rounds [ms]:" % args.rounds)
    print("  flight   samples   run (1 thread)   one run: doubles   CSV   ratio   all runs: doubles   CSV   ratio")
    for duration in (float(d) for d in args.traces_durations.split(",")):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", formation.ScenarioWarning)
            sc = formation.load_scenario(args.scenario)
        sc.duration = duration
        t0 = time.perf_counter()
        result = formation.run(sc, threads=1)
        run_time = time.perf_counter() - t0
        controller, uav = result.runs[0]
        new_one, old_one, new_all, old_all = [], [], [], []
        for _ in range(args.rounds):
            for method, out in ((result.traces, new_one), (result._traces_via_csv, old_one)):
                t0 = time.perf_counter()
                method(controller, uav)
                out.append(time.perf_counter() - t0)
            for method, out in ((result.traces, new_all), (result._traces_via_csv, old_all)):
                t0 = time.perf_counter()
                for c, u in result.runs:
                    method(c, u)
                out.append(time.perf_counter() - t0)
        n1, o1, na, oa = (1e3 * statistics.median(x) for x in (new_one, old_one, new_all, old_all))
        print("  %5g s %9d %14.1f ms %18.2f %6.1f %6.1f %17.1f %7.1f %6.1f" % (
            duration, len(result.traces(controller, uav)["t"]), 1e3 * run_time, n1, o1, o1 / n1, na, oa, oa / na))


class _Proxy:
    """A formation.Controller behind Python methods (fly's object path)."""

    def __init__(self, c):
        self.c = c

    def position(self, measured, t, reference):
        return self.c.position(measured, t, reference=reference)

    def attitude(self, measured, t):
        return self.c.attitude(measured, t)

    def set_applied_thrust(self, thrust):
        self.c.set_applied_thrust(thrust)


def _pid(mass, gravity, inertia):
    import numpy as np  # noqa: PLC0415

    state = {"i": np.zeros(3), "t": None}

    def pid(t, measured, reference):
        e = reference["position"] - measured["position"]
        de = reference["velocity"] - measured["velocity"]
        if state["t"] is not None:
            state["i"] += e * (t - state["t"])
        state["t"] = t
        f = mass * (4.0 * e + 2.8 * de + 1.0 * state["i"] + reference["acceleration"] + [0.0, 0.0, gravity])
        c, s = math.cos(reference["yaw"]), math.sin(reference["yaw"])
        fx, fy = c * f[0] + s * f[1], -s * f[0] + c * f[1]
        target = np.array([math.atan2(-fy, math.hypot(fx, f[2])), math.atan2(fx, f[2]), reference["yaw"]])
        return float(np.linalg.norm(f)), inertia * (100.0 * (target - measured["euler"]) - 16.0 * measured["euler_rate"])

    return pid


def bench_fly(args):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", formation.ScenarioWarning)
        sc = formation.load_scenario(args.scenario)
    if args.duration:
        sc.duration = args.duration
    n_uav, substeps = sc.uav_count, sc.steps * sc.get("attitude_substeps")
    print("formation.fly with a formation.Controller against formation.run, %s, CPU time, median of %d interleaved "
          "rounds [ms]:" % (os.path.relpath(args.scenario), args.rounds))
    print("  controller   fly (%d UAVs)   run + traces (1 thread)   run alone   fly / (run + traces)   fly / run" % n_uav)
    for name in sc.controllers:
        fly, run, run_only = [], [], []
        for _ in range(args.rounds):
            t0 = time.process_time()
            for u in range(1, n_uav + 1):
                formation.fly(sc, formation.Controller(sc, name, uav=u), uav=u)
            fly.append(time.process_time() - t0)
            t0 = time.process_time()
            r = formation.run(sc, controllers=[name], threads=1)
            t1 = time.process_time()
            for u in range(1, n_uav + 1):
                r.traces(name, u)
            run.append(time.process_time() - t0)
            run_only.append(t1 - t0)
        ratios = [f / r for f, r in zip(fly, run)]
        ratios_only = [f / r for f, r in zip(fly, run_only)]
        print("  %-10s %12.1f %25.1f %11.1f %22.3f %11.3f" % (
            name, 1e3 * statistics.median(fly), 1e3 * statistics.median(run), 1e3 * statistics.median(run_only),
            statistics.median(ratios), statistics.median(ratios_only)))

    mass, gravity = sc.get("vehicle.mass"), sc.get("vehicle.gravity")
    inertia = sc.vehicle.inertia
    hover = (mass * gravity, [0.0, 0.0, 0.0])
    kinds = [("trivial callable (constant hover thrust)", lambda: (lambda t, measured, reference: hover)),
             ("PID in Python (numpy)", lambda: _pid(mass, gravity, inertia)),
             ("object path: a formation.Controller (bsmc) behind Python methods",
              lambda: _Proxy(formation.Controller(sc, "bsmc", uav=1))),
             ("formation.Controller (bsmc), the loop in C++", lambda: formation.Controller(sc, "bsmc", uav=1))]
    times = {k: [] for k, _ in kinds}
    for _ in range(args.rounds):
        for label, make in kinds:
            c = make()
            t0 = time.process_time()
            formation.fly(sc, c, uav=1)
            times[label].append(time.process_time() - t0)
    print("formation.fly on UAV 1, per substep (%d substeps), CPU time, median of %d rounds [us]:" % (substeps, args.rounds))
    base = 1e6 * statistics.median(times[kinds[-1][0]]) / substeps
    for label, _ in kinds:
        per = 1e6 * statistics.median(times[label]) / substeps
        print("  %-66s %8.2f   (%+.2f against the C++ loop)" % (label, per, per - base))


if __name__ == "__main__":
    main()
