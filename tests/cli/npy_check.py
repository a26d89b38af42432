"""Checks the npy traces of a run against the CSV traces of the same run (formation_sim
--format npy, INTERFACES.md): for errors, disturbance and states, np.load(NPY_DIR/NAME.npy) is a
1-D structured array with the CSV's columns as fields ('controller' |S<longest name>, 'uav'
<i4, the rest <f8), one record per CSV row, every value equal to the CSV's bit for bit (the
CSV's shortest round-trip numbers read with float(); NaN matches NaN).

    /usr/bin/python3 npy_check.py CSV_DIR NPY_DIR

Exit 0 when they match, 1 with the differences on stderr, 77 when numpy is not installed.
"""
import csv
import os
import sys

try:
    import numpy as np
except ImportError:
    print("SKIPPED: numpy is not installed for %s" % sys.executable)
    sys.exit(77)


def check(csv_path, npy_path):
    problems = []
    with open(csv_path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    a = np.load(npy_path)  # no pickle: a plain structured array
    if a.ndim != 1 or a.shape[0] != len(body):
        return ["shape %s, the CSV has %d rows" % (a.shape, len(body))]
    if list(a.dtype.names) != header:
        return ["fields %s, the CSV's columns are %s" % (a.dtype.names, header)]
    width = max([len(r[0]) for r in body] + [1])
    want = [("controller", "|S%d" % width), ("uav", "<i4")] + [(c, "<f8") for c in header[2:]]
    if a.dtype.descr != want:
        problems.append("descr %s, expected %s" % (a.dtype.descr, want))
    names = [r[0].encode() for r in body]
    if list(a["controller"]) != names:
        problems.append("the controller column differs")
    if not np.array_equal(a["uav"], np.array([int(r[1]) for r in body], dtype="<i4")):
        problems.append("the uav column differs")
    for k, column in enumerate(header[2:], start=2):
        x = np.array([float(r[k]) for r in body], dtype="<f8")
        y = a[column]
        same = (x.view("<u8") == y.view("<u8")) | (np.isnan(x) & np.isnan(y))
        if not same.all():
            i = int(np.argmin(same))
            problems.append("%s: %d values differ, first at row %d: CSV %r, npy %r"
                            % (column, int((~same).sum()), i + 1, x[i], y[i]))
    return problems


def main():
    if len(sys.argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    failed = False
    for stem in ("errors", "disturbance", "states"):
        c = os.path.join(sys.argv[1], stem + ".csv")
        n = os.path.join(sys.argv[2], stem + ".npy")
        problems = check(c, n)
        for p in problems:
            print("%s: %s" % (n, p), file=sys.stderr)
        failed = failed or bool(problems)
        if not problems:
            print("%s: %d records equal to %s" % (n, np.load(n).shape[0], c))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
