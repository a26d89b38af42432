"""scripts/import_flight_log.py against logs it must not trust, on small logs in the Neural-Fly
format written here: numbers that overflow (a 401-digit integer, a time span past the largest
float, --mass near 0, positions near the largest float) are one line and exit 2, never a
traceback or an 'inf' written; a file name holding a newline is escaped in scenario.yaml; a FIFO,
/dev/zero and a log past formation_sim's series limits are refused before they are read; the four
files are one set (a write error leaves the old set); the replay is on the right vehicle by
default (the logged mass fitted) and a force the simulated vehicle cannot hold is a warning."""
import builtins
import errno
import importlib.util
import math
import os
import re
import subprocess
import sys

import pytest

from conftest import SOURCE_DIR, run_sim
from test_replay import MASS, importer, numbers, write_log

FILES = ("disturbance.csv", "reference.csv", "recorded.csv", "scenario.yaml")


def load_script(name):
    sys.path.insert(0, str(SOURCE_DIR / "scripts"))
    spec = importlib.util.spec_from_file_location(name.replace(".py", ""), SOURCE_DIR / "scripts" / name)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def one_line_exit_2(p, *fragments):
    assert p.returncode == 2, (p.returncode, p.stdout, p.stderr)
    assert p.stderr.count("\n") == 1 and p.stderr.startswith("import_flight_log.py: error: "), p.stderr
    assert "Traceback" not in p.stderr
    for f in fragments:
        assert f in p.stderr, p.stderr


def replace_field(path, line, column, value):
    """Row `line` (1-based, the header is 1) of the log at `path`: its field `column` set to `value`."""
    import csv

    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    rows[line - 1][rows[0].index(column)] = value
    with open(path, "w", newline="") as f:
        csv.writer(f).writerows(rows)


# ---- numbers that overflow -----------------------------------------------------------------------

def test_a_401_digit_integer_is_one_line_exit_2(work):
    log = work / "log.csv"
    write_log(log, seconds=2.0)
    replace_field(log, 3, "fa", "[1" + "0" * 400 + ", 0, 0]")
    one_line_exit_2(importer(log, "--out", work / "o", "--settle-time", "0.5", "--mass", "force"),
                    "log.csv:3: column fa: expected finite numbers")
    replace_field(log, 3, "fa", "[0, 0, 0]")
    replace_field(log, 4, "R", "[[1" + "0" * 400 + ", 0, 0], [0, 1, 0], [0, 0, 1]]")
    one_line_exit_2(importer(log, "--out", work / "o", "--settle-time", "0.5"), "log.csv:4: column R")
    replace_field(log, 4, "R", "[" * 5000 + "]" * 5000)  # deeper than Python's recursion limit
    one_line_exit_2(importer(log, "--out", work / "o", "--settle-time", "0.5"), "log.csv:4: column R")
    assert not (work / "o").exists()


def test_a_time_span_past_the_largest_float_is_one_line_exit_2(work):
    log = work / "log.csv"
    write_log(log, seconds=2.0)
    replace_field(log, 2, "t", "-1.7e308")
    replace_field(log, 3, "t", "1.7e308")
    one_line_exit_2(importer(log, "--out", work / "o", "--mass", "force"), "log.csv:3: column t", "not a time span")


def test_a_mass_near_zero_is_refused_not_written_as_inf(work):
    log = work / "log.csv"
    write_log(log, seconds=2.0)
    one_line_exit_2(importer(log, "--out", work / "o", "--settle-time", "0.5", "--mass", "1e-320"),
                    "column fa", "1e-320 kg is not finite")
    assert not (work / "o").exists()


def test_positions_whose_difference_overflows_are_refused(work):
    log = work / "log.csv"
    write_log(log, seconds=2.0)
    replace_field(log, 2, "p", "[1.7e308, 0, 0]")
    replace_field(log, 2, "p_d", "[-1.7e308, 0, 0]")
    one_line_exit_2(importer(log, "--out", work / "o", "--settle-time", "0.5", "--mass", "force"),
                    "log.csv:2: columns p, p_d: the tracking error p - p_d is not finite")
    replace_field(log, 2, "p", "[1.5e308, 1.5e308, 0]")  # e finite, |e| past the largest float
    replace_field(log, 2, "p_d", "[0, 0, 0]")
    one_line_exit_2(importer(log, "--out", work / "o", "--settle-time", "0.5", "--mass", "force"), "log.csv:2:")


def test_every_number_written_is_finite(work, sim):
    log = work / "log.csv"
    write_log(log, seconds=6.0)
    p = importer(log, "--out", work / "o", "--settle-time", "0.5")
    assert p.returncode == 0, p.stderr
    for f in FILES[:3]:
        for column, values in numbers(work / "o" / f).items():
            assert all(math.isfinite(x) for x in values), (f, column)
    run_sim(sim, work / "o" / "scenario.yaml", "--out", work / "o" / "results", "--quiet")


# ---- names -----------------------------------------------------------------------------------

def test_a_log_name_with_a_newline_cannot_inject_a_key(work, sim):
    name = "nl\nintegrator: euler #\u2028x.csv"
    log = work / name
    write_log(log, seconds=6.0)
    p = importer(log, "--out", work / "o", "--settle-time", "0.5")
    assert p.returncode == 0, p.stderr
    text = (work / "o" / "scenario.yaml").read_text()
    assert "\nintegrator" not in text and "\u2028" not in text
    assert "nl\\nintegrator: euler #\\u2028x.csv" in text.splitlines()[0]
    run_sim(sim, work / "o" / "scenario.yaml", "--out", work / "o" / "results", "--quiet")  # the program loads it


# ---- what is read: regular files within the series limits ------------------------------------------

def test_the_series_limits_are_the_programs():
    """formation_py's copy of formation_sim's series limits equals src/series_file.hpp's."""
    header = (SOURCE_DIR / "src" / "series_file.hpp").read_text()
    assert re.search(r"max_bytes = 64u << 20;", header) and re.search(r"max_rows = 1000000;", header)
    fp = load_script("formation_py.py")
    assert fp.SERIES_MAX_BYTES == 64 << 20 and fp.SERIES_MAX_ROWS == 1000000


def test_a_fifo_and_a_device_are_refused_without_reading(work):
    fifo = work / "log.fifo"
    os.mkfifo(fifo)
    for path in (fifo, "/dev/zero"):
        p = subprocess.run([sys.executable, str(SOURCE_DIR / "scripts" / "import_flight_log.py"), str(path), "--out",
                            str(work / "o")], capture_output=True, text=True, timeout=60)
        one_line_exit_2(p, "not a regular file")


def test_a_log_past_the_row_limit_is_refused_as_soon_as_it_is_met(work, monkeypatch):
    """The row limit is formation_sim's (a smaller one here, set where the scripts take it from):
    the row past it is refused, and the rows after it are never read."""
    imp = load_script("import_flight_log.py")
    monkeypatch.setattr(imp.formation_py, "SERIES_MAX_ROWS", 40)
    log = work / "log.csv"
    write_log(log, seconds=2.0)  # 101 rows
    read = []
    real = imp.formation_py.read_csv

    def counting(*a, **k):
        for x in real(*a, **k):
            read.append(x[0])
            yield x

    monkeypatch.setattr(imp.formation_py, "read_csv", counting)
    with pytest.raises(imp.InputError, match="log.csv:42: more than 40 rows"):
        imp.convert(str(log), "force", 0.1)
    assert max(read) == 41  # the header, then rows 2-41: nothing past the limit


def test_a_line_without_end_is_not_held_in_memory(work):
    log = work / "log.csv"
    with open(log, "w") as f:
        f.write(",t,p,p_d,fa\n0," + "1" * (3 << 20))
    p = importer(log, "--out", work / "o", "--mass", "force")
    one_line_exit_2(p, "log.csv:2: a line longer than")


# ---- the four files are one set ------------------------------------------------------------------

def test_a_write_error_leaves_the_old_set(work, monkeypatch):
    """A full disk at the third file: the old four files stay as they were (not the new
    disturbance.csv and reference.csv beside the old recorded.csv and scenario.yaml), no
    staging folder is left, and the exit status is 1 with one line; the folder's other entries
    (a results/ folder) are kept across a replacement."""
    imp = load_script("import_flight_log.py")
    old_log, new_log = work / "a.csv", work / "b.csv"
    write_log(old_log, seconds=2.0)
    write_log(new_log, seconds=3.0)
    out = work / "replay"
    monkeypatch.setattr(sys, "argv", ["import_flight_log.py", str(old_log), "--out", str(out), "--settle-time", "0.5"])
    imp.main()
    (out / "results").mkdir()
    (out / "results" / "summary.csv").write_text("kept\n")
    before = {f: (out / f).read_bytes() for f in FILES}
    real_open = builtins.open

    def full_disk(path, mode="r", *a, **k):
        if "w" in mode and os.path.basename(str(path)).startswith("recorded.csv"):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))
        return real_open(path, mode, *a, **k)

    monkeypatch.setattr(builtins, "open", full_disk)
    monkeypatch.setattr(sys, "argv", ["import_flight_log.py", str(new_log), "--out", str(out), "--settle-time", "0.5"])
    with pytest.raises(SystemExit) as e:
        imp.main()
    assert e.value.code == 1
    monkeypatch.setattr(builtins, "open", real_open)
    assert {f: (out / f).read_bytes() for f in FILES} == before
    assert sorted(os.listdir(work)) == ["a.csv", "b.csv", "replay"]  # no staging folder left
    imp.main()  # the disk has room again: the new set, results/ kept
    assert (out / "reference.csv").read_bytes() != before["reference.csv"]
    assert (out / "results" / "summary.csv").read_text() == "kept\n"
    assert sorted(os.listdir(work)) == ["a.csv", "b.csv", "replay"]


# ---- the vehicle the force is replayed on ---------------------------------------------------------

def test_the_default_replays_on_the_right_vehicle(work):
    """Without --mass the logged mass is fitted and fa replayed as an acceleration (the force on
    the 2.5 kg logged vehicle scaled to the simulated 0.78 kg one), not as a force on the lighter
    vehicle."""
    log = work / "log.csv"
    write_log(log, seconds=2.0)
    p = importer(log, "--out", work / "o", "--settle-time", "0.5")
    assert p.returncode == 0, p.stderr
    assert "fitted mass 2.5 kg" in p.stdout
    assert "kind: acceleration" in (work / "o" / "scenario.yaml").read_text()
    assert abs(numbers(work / "o" / "disturbance.csv")["x"].mean() - 0.1) < 1e-9  # fa / m, not fa
    assert "warning" not in p.stderr


def test_a_force_the_simulated_vehicle_cannot_hold_is_a_warning(work):
    """The simulated vehicle's rotors give 4 k w_max^2 = 24.0 N and its tilt limit is 45 deg:
    fa / 0.01 kg times its 0.78 kg needs more thrust than that; a measured 10 N sideways force
    replayed as a force on it needs a tilt of atan(10 / 7.65) = 52.6 deg. Both warn on stderr
    (one line each), exit 0; the fitted replay of the same log does not."""
    log = work / "log.csv"
    write_log(log, seconds=2.0)
    p = importer(log, "--out", work / "o", "--settle-time", "0.5", "--mass", "0.01")
    assert p.returncode == 0, p.stderr
    assert re.search(r"^import_flight_log.py: warning: the replayed force at t = \S+ s \(line \d+\) needs \S+ N of "
                     r"thrust, above the 24 N its rotors give to hold the simulated 0.78 kg vehicle in place$",
                     p.stderr, re.M), p.stderr
    p = importer(log, "--out", work / "o", "--settle-time", "0.5", "--mass", str(MASS))
    assert p.returncode == 0 and "warning" not in p.stderr, p.stderr
    for line in range(2, 103):
        replace_field(log, line, "fa", "[-10.0, 0.0, 0.0]")
    p = importer(log, "--out", work / "o", "--settle-time", "0.5", "--mass", "force")
    assert p.returncode == 0, p.stderr
    assert "needs a tilt of 52.6 deg, above its 45 deg limit" in p.stderr and "--mass fit" in p.stderr, p.stderr
    assert p.stderr.count("\n") == 1
