#!/usr/bin/python3
"""Checks docs/cli.md's table "Every output column and its unit" against what formation_sim writes.

    check_units.py FORMATION_SIM SOURCE_DIR

Runs formation_sim into a scratch folder on scenarios that together write every output file
(tests/cli/physical/downwash_stack.yaml with --separation: downwash.csv and separation.csv;
tests/cli/clearance_pass.yaml: clearance.csv, and again with --format npy;
tests/cli/safety/head_on_pair.yaml: safety.csv; tests/cli/network/network_keys.yaml:
network.csv and formation.csv; the batch
tests/batch/small.yaml: runs.csv and aggregate.csv), reads the header of each CSV file and the
field names of each .npy file, and checks that
  - every column of every file written has a row of the table for that file, with a unit cell
    (empty only for names and counters, which the table lists with no unit);
  - every (file, column) of the table is written by one of these runs (no stale rows);
  - every file the table names is written.
A batch's grid and draw keys are matched by the table's `KEY` row. Each problem is one line;
exit 1 when there is any, 2 on a usage error.
"""
import ast
import os
import re
import subprocess
import sys
import tempfile

SECTION = "## Every output column and its unit"


def table(doc_path):
    """{(file, column): unit} from the section's table; 'every CSV file' rows under '*'."""
    with open(doc_path, encoding="utf-8") as f:
        text = f.read()
    if SECTION not in text:
        sys.exit("FAIL: %s has no section '%s'" % (doc_path, SECTION[3:]))
    body = text[text.index(SECTION) + len(SECTION):]
    body = body[:body.index("\n## ")] if "\n## " in body else body
    rows = {}
    for line in body.split("\n"):
        if not line.startswith("| ") or line.startswith("| file ") or line.startswith("|---"):
            continue
        cells = [c.strip() for c in re.split(r"(?<!\\)\|", line)[1:-1]]
        if len(cells) != 4:
            sys.exit("FAIL: %s: a row of the table without 4 cells: %s" % (doc_path, line))
        files = ["*"] if cells[0] == "every CSV file" else re.findall(r"`([^`]+)`", cells[0])
        for name in files:
            for column in re.findall(r"`([^`]+)`", cells[1]):
                rows[(name, column)] = cells[2]
    return rows


def npy_fields(path):
    with open(path, "rb") as f:
        magic = f.read(8)
        if magic[:6] != b"\x93NUMPY":
            raise ValueError("%s is not an npy file" % path)
        size = int.from_bytes(f.read(2 if magic[6] == 1 else 4), "little")
        header = ast.literal_eval(f.read(size).decode("latin1"))
    return [name for name, _ in header["descr"]]


def written(folder):
    """{file name: [columns]} of every CSV and npy file under folder (a batch's runs/ included)."""
    out = {}
    for dirpath, _, names in os.walk(folder):
        for name in names:
            path = os.path.join(dirpath, name)
            if name.endswith(".csv") and ".partial" not in dirpath:
                with open(path, encoding="utf-8") as f:
                    out.setdefault(name, set()).update(f.readline().rstrip("\n").split(","))
            elif name.endswith(".npy"):
                out.setdefault(name[:-4] + ".csv", set()).update(npy_fields(path))
    return out


def main(argv):
    if len(argv) != 3:
        print("usage: check_units.py FORMATION_SIM SOURCE_DIR", file=sys.stderr)
        return 2
    sim, src = os.path.abspath(argv[1]), os.path.abspath(argv[2])
    rows = table(os.path.join(src, "docs", "cli.md"))
    problems = []
    with tempfile.TemporaryDirectory() as work:
        runs = [
            [sim, os.path.join(src, "tests/cli/physical/downwash_stack.yaml"), "--separation", "--out", "dw"],
            [sim, os.path.join(src, "tests/cli/clearance_pass.yaml"), "--out", "cl"],
            [sim, os.path.join(src, "tests/cli/safety/head_on_pair.yaml"), "--out", "sf"],
            [sim, os.path.join(src, "tests/cli/network/network_keys.yaml"), "--out", "net"],
            [sim, os.path.join(src, "tests/cli/clearance_pass.yaml"), "--format", "npy", "--out", "npy"],
            [sim, "batch", os.path.join(src, "tests/batch/small.yaml"), "--out", "batch"],
        ]
        for cmd in runs:
            r = subprocess.run(cmd + ["--quiet"], cwd=work, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
            if r.returncode not in (0, 3):
                print("FAIL: %s exited %d: %s" % (" ".join(cmd), r.returncode, r.stderr.decode().strip()))
                return 1
        files = {}
        for folder in ("dw", "cl", "sf", "net", "npy", "batch"):
            for name, columns in written(os.path.join(work, folder)).items():
                files.setdefault(name, set()).update(columns)
    documented = set()
    for name, columns in sorted(files.items()):
        keys = set()
        header = sorted(columns)
        if name in ("runs.csv", "aggregate.csv"):
            # grid and draw keys: dotted scenario keys
            keys = {c for c in columns if "." in c}
        for column in header:
            if column in keys:
                ref = (name, "KEY")
            elif (name, column) in rows:
                ref = (name, column)
            elif ("*", column) in rows:
                ref = ("*", column)
            else:
                problems.append("FAIL: %s: column '%s' is not in docs/cli.md's table \"%s\""
                                % (name, column, SECTION[3:]))
                continue
            documented.add(ref)
            if ref not in rows:
                problems.append("FAIL: %s: the batch keys (%s) need the table's `KEY` row"
                                % (name, ", ".join(sorted(keys))))
    for ref in sorted(rows):
        if ref not in documented:
            problems.append("FAIL: docs/cli.md's table has %s `%s`, which no run wrote" % ref)
    for name in sorted({f for f, _ in rows} - {"*"} - set(files)):
        problems.append("FAIL: docs/cli.md's table names %s, which no run wrote" % name)
    for p in problems:
        print(p)
    if problems:
        return 1
    print("PASS: the %d columns of the %d files formation_sim writes are in docs/cli.md's table, and only they"
          % (sum(len(c) for c in files.values()), len(files)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
