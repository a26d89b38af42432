#!/usr/bin/env python3
"""Speed of the Python module, side by side with formation_sim (not a ctest test: the figures
depend on the machine and on what else runs on it).

    PYTHONPATH=build/python /usr/bin/python3 scripts/bench_python.py [--rounds 11] [--threads 1]

1. formation.run on a scenario (default config/scenario1.yaml) against `formation_sim` on the
   same file, interleaved round by round: the median wall time of each and their ratio. Both
   sides do the same work: load, simulate, write the five output files (formation.run +
   Result.write); the time of formation.run alone (no files) is shown too.
2. The per-call cost of formation.step from Python on Scenario 1's rbf_bsmc UAV 1: the step call
   alone (references precomputed), a whole Python loop iteration (leader, follower_reference,
   step), against the C++ cost per step inside formation.run (one thread, no traces).
"""
import argparse
import os
import pathlib
import shutil
import statistics
import subprocess
import tempfile
import time

import formation

ROOT = pathlib.Path(__file__).resolve().parents[1]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=str(ROOT / "config" / "scenario1.yaml"))
    ap.add_argument("--bin", default=str(ROOT / "build" / "apps" / "formation_sim"))
    ap.add_argument("--rounds", type=int, default=11)
    ap.add_argument("--threads", type=int, default=1, help="threads of both runners (default %(default)s)")
    ap.add_argument("--steps", type=int, default=2000, help="Python step calls per timing (default %(default)s)")
    args = ap.parse_args()
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="formation_bench_"))
    try:
        cli, py, py_run = [], [], []
        for _ in range(args.rounds):
            t0 = time.perf_counter()
            subprocess.run([args.bin, args.scenario, "--out", str(tmp / "cli"), "--quiet", "--threads", str(args.threads)],
                           check=True)
            cli.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            r = formation.run(formation.load_scenario(args.scenario), threads=args.threads)
            t1 = time.perf_counter()
            r.write(str(tmp / "py"))
            py.append(time.perf_counter() - t0)
            py_run.append(t1 - t0)
        for name in ("errors.csv", "disturbance.csv", "states.csv", "summary.csv", "scenario.yaml"):
            assert (tmp / "cli" / name).read_bytes() == (tmp / "py" / name).read_bytes(), name
        m_cli, m_py, m_run = (statistics.median(x) for x in (cli, py, py_run))
        print("%s, %d thread(s), median of %d interleaved rounds:" % (os.path.relpath(args.scenario), args.threads, args.rounds))
        print("  formation_sim (process, load, run, write)   %8.1f ms" % (1e3 * m_cli))
        print("  formation.run + Result.write                 %8.1f ms   ratio to formation_sim %.3f" % (1e3 * m_py, m_py / m_cli))
        print("  formation.run alone (no files)               %8.1f ms   ratio to formation_sim %.3f" % (1e3 * m_run, m_run / m_cli))

        sc = formation.load_scenario(args.scenario)
        model, leader, wind = sc.uav_model("rbf_bsmc"), sc.leader(), sc.wind()
        dt, n = sc.get("dt"), args.steps
        refs = [formation.follower_reference(leader(k * dt), sc.offset(0)) for k in range(n)]
        call, loop = [], []
        for _ in range(args.rounds):
            data = model.make_data(sc.initial_state(0), sc.uav_seed(0))
            step = formation.step
            t0 = time.perf_counter()
            for k in range(n):
                step(model, data, refs[k], wind, k * dt)
            call.append((time.perf_counter() - t0) / n)
            data = model.make_data(sc.initial_state(0), sc.uav_seed(0))
            offset = sc.offset(0)
            t0 = time.perf_counter()
            for k in range(n):
                t = k * dt
                ref = formation.follower_reference(leader(t), offset)
                step(model, data, ref, wind, t)
            loop.append((time.perf_counter() - t0) / n)
        one = formation.load_scenario(args.scenario)
        cpp = []
        for _ in range(args.rounds):
            t0 = time.perf_counter()
            formation.run(one, controllers=["rbf_bsmc"], threads=1, traces=False)
            cpp.append((time.perf_counter() - t0) / (one.steps * one.uav_count))
        m_call, m_loop, m_cpp = (statistics.median(x) for x in (call, loop, cpp))
        print("rbf_bsmc (50 neurons) per step, median of %d rounds of %d steps:" % (args.rounds, n))
        print("  formation.step called from Python            %8.2f us" % (1e6 * m_call))
        print("  Python loop iteration (leader, reference, step) %5.2f us" % (1e6 * m_loop))
        print("  C++ step inside formation.run                %8.2f us   (Python call / C++ = %.1f)" % (1e6 * m_cpp, m_call / m_cpp))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
