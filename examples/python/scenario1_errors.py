#!/usr/bin/env python3
"""Scenario 1 of the paper and its physical variant, run from Python; draws the error figure.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/scenario1_errors.py [--out FIG.png]

config/scenario1.yaml is the model behind the published figures (commanded attitude coupling,
the idealised inner loop); config/physical/scenario1.yaml closes the real loop, where RBF-BSMC
with the published values diverges within seconds (it is shown, not hidden).
"""
import argparse
import pathlib

import formation

ROOT = pathlib.Path(__file__).resolve().parents[2]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="scenario1_errors.png", help="figure file (default %(default)s)")
    args = ap.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    variants = [("idealised model (commanded attitude)", ROOT / "config" / "scenario1.yaml"),
                ("physical loop (actual attitude)", ROOT / "config" / "physical" / "scenario1.yaml")]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=False)
    for ax, (title, path) in zip(axes, variants):
        sc = formation.load_scenario(str(path))
        result = formation.run(sc)
        s = result.summary
        for controller in sc.controllers:
            tr = result.traces(controller, 1)
            ax.plot(tr["t"], tr["norm"], label=controller)
        ax.set_title(title)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("|e| of UAV 1 [m]")
        ax.set_yscale("log")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
        print(path.relative_to(ROOT))
        for i in range(len(s["controller"])):
            print("  %-9s UAV %d  rmse_settled %-12.6g diverged_at %.4g" % (
                s["controller"][i], s["uav"][i], s["rmse_settled"][i], s["diverged_at"][i]))
    fig.tight_layout()
    fig.savefig(args.out, dpi=120)
    print("wrote", args.out)


if __name__ == "__main__":
    main()
