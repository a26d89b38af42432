"""Shared fixtures of the Python tests. ctest sets FORMATION_SIM (the formation_sim binary),
FORMATION_SOURCE_DIR (the checkout), FORMATION_TEST_WORK (scratch) and PYTHONPATH (build/python)."""
import csv
import io
import os
import pathlib
import subprocess

import numpy as np
import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("FORMATION_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))


def _work_root():
    return pathlib.Path(os.environ.get("FORMATION_TEST_WORK", "/tmp/formation_pytest"))


@pytest.fixture(scope="session")
def sim():
    path = os.environ.get("FORMATION_SIM")
    if not path or not os.path.exists(path):
        pytest.skip("FORMATION_SIM is not set to the formation_sim binary (run the tests through ctest)")
    return path


@pytest.fixture
def work(request):
    d = _work_root() / request.node.name.replace("/", "_").replace("[", "_").replace("]", "")
    if d.exists():
        import shutil

        shutil.rmtree(d)
    d.mkdir(parents=True)
    return d


def run_sim(sim, *args, expect=(0,)):
    p = subprocess.run([sim, *map(str, args)], capture_output=True, text=True)
    assert p.returncode in expect, "formation_sim %s: exit %d\n%s" % (" ".join(map(str, args)), p.returncode, p.stderr)
    return p


def read_csv_columns(path):
    """A CSV file as column -> list of str, read by Python's csv module (independent of the module)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return {h: [r[i] for r in body] for i, h in enumerate(header)}


def as_float(fields):
    return np.array([float(x) if x != "" else np.nan for x in fields], dtype=float)


def assert_bits_equal(actual, fields, what):
    """actual (numpy float array) equals the decimal fields of a CSV bit for bit (NaN for empty)."""
    expected = as_float(fields)
    assert actual.dtype == np.float64, what
    assert actual.shape == expected.shape, "%s: %s rows, file %s" % (what, actual.shape, expected.shape)
    same = (actual.view(np.uint64) == expected.view(np.uint64)) | (np.isnan(actual) & np.isnan(expected))
    assert same.all(), "%s: first difference at row %d: %r != %r" % (
        what, int(np.argmin(same)), actual[np.argmin(same)], expected[np.argmin(same)])
