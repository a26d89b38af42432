"""scripts/import_flight_log.py and scripts/replay_table.py end to end, on a small log in the
Neural-Fly format written here (an unnamed index column, vectors as bracketed lists), then the
formation_sim run of the scenario it writes: the files by hand, the replayed force in
disturbance.csv, the table, --mass fit, and bad input."""
import csv
import math
import os
import subprocess
import sys

import numpy as np

import formation
from conftest import SOURCE_DIR, read_csv_columns, run_sim

IMPORT = SOURCE_DIR / "scripts" / "import_flight_log.py"
TABLE = SOURCE_DIR / "scripts" / "replay_table.py"
MASS = 2.5  # the synthetic logged vehicle [kg]
TRUE_MASS = 0.78  # the simulated vehicle's plant.mass in the scenario the importer writes


def lst(v):
    return "[" + ", ".join(repr(float(x)) for x in v) + "]"


def write_log(path, seconds=7.0, rate=50):
    """A figure-8 flown with a small error under a force that is m (dv/dt + g e_z - g (T_sp / hover) R e_z)
    exactly: v linear in t (central differences exact), R = I, hover_throttle 0.5."""
    n = int(seconds * rate) + 1
    cols = ["t", "p", "p_d", "v", "v_d", "q", "R", "w", "T_sp", "q_sp", "hover_throttle", "fa", "pwm"]
    rows = []
    for k in range(n):
        t = k / rate
        pd = [0.25 + 1.25 * math.sin(t), 0.0, 2.15 + 0.75 * math.sin(2 * t)]
        p = [pd[0] + 0.03 * math.cos(3 * t), 0.01 * math.sin(t), pd[2] - 0.02]
        v = [0.1 * t, -0.05 * t, 0.02 * t]  # dv/dt = (0.1, -0.05, 0.02)
        T = 0.5 + 0.01 * math.sin(t)
        a = [0.1, -0.05, 0.02 + 9.81 - 9.81 * T / 0.5]
        fa = [MASS * x for x in a]
        rows.append([str(k), repr(t), lst(p), lst(pd), lst(v), lst([0, 0, 0]), lst([1, 0, 0, 0]),
                     "[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]", lst([0, 0, 0]), lst([T]),
                     lst([1, 0, 0, 0]), lst([0.5]), lst(fa), lst([1000, 1000, 1000, 1000])])
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow([""] + cols)
        w.writerows(rows)
    return n


def importer(*args):
    return subprocess.run([sys.executable, str(IMPORT), *map(str, args)], capture_output=True, text=True)


def table(*args):
    return subprocess.run([sys.executable, str(TABLE), *map(str, args)], capture_output=True, text=True)


def numbers(path):
    c = read_csv_columns(path)
    return {k: np.array([float(x) for x in v]) for k, v in c.items() if k not in ("controller", "uav")}


def test_the_importer_lists_the_registry_s_controllers(work):
    """With the Python module importable the scenario lists every controller of the registry
    (formation.known_controllers(), a test build's too); without it the library's six, with a note
    saying so: the same six as the module's without the test build's."""
    log = work / "log.csv"
    write_log(log)
    p = importer(log, "--out", work / "with", "--mass", MASS)
    assert p.returncode == 0, p.stderr
    listed = "controllers: [%s]\n" % ", ".join(formation.known_controllers())
    assert listed in (work / "with" / "scenario.yaml").read_text() and "note:" not in p.stderr
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    p = subprocess.run([sys.executable, str(IMPORT), str(log), "--out", str(work / "without"), "--mass", str(MASS)],
                       capture_output=True, text=True, env=env, cwd=work)
    assert p.returncode == 0, p.stderr
    library = [c for c in formation.known_controllers() if c not in formation.test_controllers()]
    assert "controllers: [%s]\n" % ", ".join(library) in (work / "without" / "scenario.yaml").read_text()
    assert p.stderr.startswith("import_flight_log.py: note: the Python module formation does not import"), p.stderr


def test_import_run_and_table_end_to_end(work, sim):
    log = work / "custom_figure8_test_35wind.csv"
    n = write_log(log)
    out = work / "replay"
    p = importer(log, "--out", out, "--mass", MASS)
    assert p.returncode == 0, p.stderr
    # The four files, by hand.
    dist, ref, rec = numbers(out / "disturbance.csv"), numbers(out / "reference.csv"), numbers(out / "recorded.csv")
    assert list(read_csv_columns(out / "disturbance.csv")) == ["t", "x", "y", "z"]
    assert list(read_csv_columns(out / "recorded.csv")) == ["t", "ex", "ey", "ez", "norm"]
    t = np.arange(n) / 50
    assert np.array_equal(dist["t"], t) and np.array_equal(ref["t"], t) and np.array_equal(rec["t"], t)
    T = 0.5 + 0.01 * np.sin(t)
    np.testing.assert_allclose(dist["x"], 0.1, rtol=1e-14)  # fa / m: the acceleration
    np.testing.assert_allclose(dist["z"], 0.02 + 9.81 - 9.81 * T / 0.5, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(ref["x"], 0.25 + 1.25 * np.sin(t), rtol=0, atol=1e-15)
    np.testing.assert_allclose(ref["z"], 2.15 + 0.75 * np.sin(2 * t), rtol=0, atol=1e-15)
    e = np.stack([0.03 * np.cos(3 * t), 0.01 * np.sin(t), np.full_like(t, -0.02)])
    np.testing.assert_allclose(rec["norm"], np.linalg.norm(e, axis=0), rtol=1e-12)
    scenario = (out / "scenario.yaml").read_text()
    assert "kind: acceleration" in scenario and "leader: {type: series, file: reference.csv, yaw: 0.0}" in scenario
    assert "duration: 7.0\n" in scenario and "settle_time: 5.0\n" in scenario
    # formation_sim flies it with every controller (from the log's first position).
    results = out / "results"
    r = run_sim(sim, out / "scenario.yaml", "--out", results, "--quiet", expect=(0, 3))
    summary = read_csv_columns(results / "summary.csv")
    assert summary["controller"] == formation.known_controllers()  # the registry's (with the module importable)
    states = numbers(results / "states.csv")
    assert states["x"][0] == 0.25 + 0.03 and states["z"][0] == 2.15 - 0.02
    # The reference is the log's p_d (the spline through it), the disturbance the replayed
    # acceleration times the simulated vehicle's true mass (no drag: d is exactly the wind).
    d = numbers(results / "disturbance.csv")
    ts = d["t"]
    np.testing.assert_allclose(states["x_ref"], 0.25 + 1.25 * np.sin(ts), atol=2e-6)
    np.testing.assert_allclose(d["dx"], 0.1 * TRUE_MASS, rtol=1e-14)
    np.testing.assert_allclose(d["dz"], TRUE_MASS * np.interp(ts, t, dist["z"]), rtol=1e-12)
    # The Python module loads the same scenario: the leader is a SeriesTrajectory, the wind the
    # replayed acceleration times the true mass, the file's path echoed absolute.
    sc = formation.load_scenario(str(out / "scenario.yaml"))
    leader = sc.leader()
    assert type(leader).__name__ == "SeriesTrajectory" and leader.end_time() == 7.0
    assert abs(leader(1.0).position[0] - (0.25 + 1.25 * math.sin(1.0))) < 2e-6
    assert abs(sc.wind()(1.0)[0] - 0.1 * TRUE_MASS) < 1e-14
    assert sc.get("wind.0.file") == str((out / "disturbance.csv").resolve())
    # The table: the recorded mean over [5, 7) beside each controller's phases.csv mean.
    p = table(out)
    assert p.returncode == 0, p.stderr
    lines = p.stdout.splitlines()
    assert "not a flight result" in lines[0]
    head = [c.strip() for c in lines[2].strip("|").split("|")]
    assert head[:3] == ["log", "window [s]", "recorded flight"] and len(head) == 3 + len(formation.known_controllers())
    row = [c.strip() for c in lines[4].strip("|").split("|")]
    assert row[:2] == ["replay", "5-7"]
    window = (t >= 5 - 1e-9) & (t < 7 - 1e-9)
    assert row[2] == f"{1000 * rec['norm'][window].mean():.3g}"
    phases = read_csv_columns(results / "phases.csv")
    for c, cell in zip(head[3:], row[3:]):
        ctrl = c.replace("simulated ", "")
        i = [k for k in range(len(phases["controller"])) if phases["controller"][k] == ctrl and phases["kind"][k] == "formation"]
        assert len(i) == 1
        if summary["diverged_at"][summary["controller"].index(ctrl)]:
            assert cell.startswith("diverged at")
        else:
            m = float(phases["mean"][i[0]])
            assert cell == (f"{1000 * m:.3g}" if m < 1 else f"{1000 * m:.0f}")
    assert r.returncode == 0 or any(summary["diverged_at"])


HAND = np.array([[0, 0.25, -0.5, 1], [1, 0.75, 0.5, 0], [3, -0.25, 1.5, 0.5], [4, 0.25, 0, 0]])


def by_hand(t, interpolation="linear", outside="hold"):
    """The samples of HAND read at times t (dyadic: every step below is exact)."""
    ts, v = HAND[:, 0], HAND[:, 1:]
    t = np.array(t, dtype=float)
    if outside == "repeat":
        period = ts[-1] - ts[0]
        out = (t < ts[0]) | (t > ts[-1])
        t = np.where(out, ts[0] + np.mod(t - ts[0], period), t)
    if interpolation == "linear":
        f = np.stack([np.interp(t, ts, v[:, i]) for i in range(3)], axis=1)
    else:
        f = v[np.clip(np.searchsorted(ts, t, side="right") - 1, 0, len(ts) - 1)]
    if outside == "zero":
        f[(t < ts[0]) | (t > ts[-1])] = 0
    return f


def test_disturbance_csv_is_the_file_interpolated_by_hand(work, sim):
    """disturbance.csv's d, bit for bit: linear, hold, each outside mode, time_offset, scale, and an
    acceleration times the true mass (plant.mass), each on its own UAV (uavs); UAV 6 meets only a
    constant."""
    (work / "gust.csv").write_text("t,x,y,z\n" + "".join(",".join(repr(float(x)) for x in r) + "\n" for r in HAND))
    (work / "s.yaml").write_text(
        "name: hand\nduration: 10.0\ndt: 0.015625\noutput_dt: 0.125\nsettle_time: 1.0\n"
        "plant: {attitude_coupling: commanded, mass: 0.75}\nleader: {type: hover, position: [0, 0, 5]}\n"
        "formation:\n  offsets: [[0, 0, 0], [2, 0, 0], [4, 0, 0], [6, 0, 0], [8, 0, 0], [10, 0, 0]]\n"
        "  initial_positions: [[0, 0, 5], [2, 0, 5], [4, 0, 5], [6, 0, 5], [8, 0, 5], [10, 0, 5]]\n"
        "wind:\n"
        "  - {type: series, file: gust.csv, kind: force, time_offset: 0.5, uavs: [1]}\n"
        "  - {type: series, file: gust.csv, kind: force, interpolation: hold, uavs: [2]}\n"
        "  - {type: series, file: gust.csv, kind: force, time_offset: 1, outside: zero, uavs: [3]}\n"
        "  - {type: series, file: gust.csv, kind: force, outside: repeat, uavs: [4]}\n"
        "  - {type: series, file: gust.csv, kind: acceleration, scale: -2, time_offset: -0.5, uavs: [5]}\n"
        "  - {type: constant, amplitude: [0.125, 0, 0], uavs: [6]}\n"
        "controllers: [bsmc]\n")
    run_sim(sim, work / "s.yaml", "--out", work / "out", "--quiet")
    c = read_csv_columns(work / "out" / "disturbance.csv")
    uav = np.array([int(x) for x in c["uav"]])
    t = np.array([float(x) for x in c["t"]])
    d = np.stack([np.array([float(x) for x in c[k]]) for k in ("dx", "dy", "dz")], axis=1)
    expected = {
        1: lambda t: by_hand(t - 0.5),
        2: lambda t: by_hand(t, "hold"),
        3: lambda t: by_hand(t - 1, outside="zero"),
        4: lambda t: by_hand(t, outside="repeat"),
        5: lambda t: by_hand(t + 0.5) * -2 * 0.75,
        6: lambda t: np.tile([0.125, 0, 0], (len(t), 1)),
    }
    for k, f in expected.items():
        sel = uav == k
        assert sel.sum() == 80
        assert np.array_equal(d[sel], f(t[sel])), (k, d[sel][:12], f(t[sel])[:12])


def test_mass_fit_and_force(work):
    log = work / "log.csv"
    write_log(log, seconds=2.0)
    p = importer(log, "--out", work / "fit", "--mass", "fit", "--settle-time", "0.5")
    assert p.returncode == 0, p.stderr
    fitted = float(p.stdout.split("fitted mass ")[1].split(" kg")[0])
    assert abs(fitted - MASS) < 1e-3 * MASS  # printed to 4 digits
    np.testing.assert_allclose(numbers(work / "fit" / "disturbance.csv")["y"], -0.05, rtol=1e-9)
    # Without --mass: the fit, the default.
    p = importer(log, "--out", work / "default", "--settle-time", "0.5")
    assert p.returncode == 0 and "fitted mass" in p.stdout, p.stderr
    for f in ("disturbance.csv", "reference.csv", "recorded.csv", "scenario.yaml"):
        assert (work / "default" / f).read_bytes() == (work / "fit" / f).read_bytes(), f
    # --mass force: the measured force itself.
    p = importer(log, "--out", work / "force", "--settle-time", "0.5", "--mass", "force")
    assert p.returncode == 0, p.stderr
    np.testing.assert_allclose(numbers(work / "force" / "disturbance.csv")["x"], 0.1 * MASS, rtol=1e-14)
    assert "kind: force" in (work / "force" / "scenario.yaml").read_text()


def test_bad_logs_are_one_line_exit_2(work):
    log = work / "bad.csv"
    write_log(log, seconds=1.0)
    text = log.read_text().splitlines()
    cases = [
        ("\n".join(text), None),  # the log as written loads
        (text[0].replace(",fa,", ",f_a,") + "\n" + "\n".join(text[1:]), "missing column(s) fa"),
        ("\n".join(text[:3] + [text[3].replace(text[3].split(",")[1], "0.0", 1)] + text[4:]), "bad.csv:4: column t"),
        ("\n".join(text[:2] + [text[2].replace('"[', '"[1.0, ', 1)] + text[3:]), "bad.csv:3: column p: expected a list"),
        ("\n".join(text[:2]), "at least 2 rows"),
    ]
    for content, message in cases:
        log.write_text(content + "\n")
        p = importer(log, "--out", work / "o", "--settle-time", "0.5")
        if message is None:
            assert p.returncode == 0, p.stderr
            continue
        assert p.returncode == 2, (message, p.stdout, p.stderr)
        assert p.stderr.count("\n") == 1 and p.stderr.startswith("import_flight_log.py: error: "), p.stderr
        assert message in p.stderr, p.stderr
    for args, message in [(["--mass", "-1"], "--mass: expected a mass > 0"), (["--mass", "x"], "--mass: expected"),
                          (["--settle-time", "9"], "not more than --settle-time")]:
        write_log(log, seconds=2.0)
        p = importer(log, "--out", work / "o", "--settle-time", "0.5", *args)
        assert p.returncode == 2 and message in p.stderr, p.stderr
    p = table(work / "nowhere")
    assert p.returncode == 2 and p.stderr.startswith("replay_table.py: error: "), p.stderr
