#!/usr/bin/env python3
"""Sweeps the RBF learning rate a (eq. 14) on Scenario 1 from Python and prints the settled RMSE.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/gain_sweep.py [--values 0.05,0.1,0.2,0.4]

Each value is set on the scenario (validated by formation_sim's loader) and run with the C++
runner; the numbers are those `formation_sim` gives for the same edit of the file.
"""
import argparse
import pathlib

import numpy as np

import formation

ROOT = pathlib.Path(__file__).resolve().parents[2]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default=str(ROOT / "config" / "scenario1.yaml"))
    ap.add_argument("--key", default="gains.rbf.a", help="dotted scenario key (default %(default)s)")
    ap.add_argument("--values", default="0.05,0.1,0.2,0.4")
    ap.add_argument("--controller", default="rbf_bsmc")
    args = ap.parse_args()
    sc = formation.load_scenario(args.scenario)
    print("%-12s %18s %18s" % (args.key, "rmse_settled [m]", "max_settled [m]"))
    for value in (float(v) for v in args.values.split(",")):
        sc.set(args.key, value)
        s = formation.run(sc, controllers=[args.controller], traces=False).summary
        print("%-12g %18.6g %18.6g" % (value, np.mean(s["rmse_settled"]), np.max(s["max_settled"])))


if __name__ == "__main__":
    main()
