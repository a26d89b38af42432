"""The program level: formation.load_scenario / Scenario / run against formation_sim itself."""
import errno
import os
import pathlib
import pickle
import re
import shlex
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import formation
from conftest import SOURCE_DIR, assert_bits_equal, read_csv_columns, run_sim

# Every scenario of config/ (globbed, so that scenarios added later are covered); config/batch/
# holds batch files and config/tune/ tune files, not scenarios.
CONFIGS = sorted(p for p in (SOURCE_DIR / "config").rglob("*.yaml")
                 if not {"batch", "tune"} & set(p.relative_to(SOURCE_DIR / "config").parts))
BAD = sorted((SOURCE_DIR / "tests" / "cli" / "bad").glob("*.yaml"))
OUTPUTS = ["errors.csv", "disturbance.csv", "states.csv", "summary.csv", "scenario.yaml"]
# Result.traces' (N, 3) arrays and the per-axis columns they stack.
GROUPS = {"error": ["ex", "ey", "ez"], "disturbance": ["dx", "dy", "dz"], "dhat": ["dhat_x", "dhat_y", "dhat_z"],
          "position": ["x", "y", "z"], "velocity": ["vx", "vy", "vz"], "euler": ["phi", "theta", "psi"],
          "reference": ["x_ref", "y_ref", "z_ref"], "torque": ["tau_phi", "tau_theta", "tau_psi"]}


def test_configs_found():
    assert len(CONFIGS) >= 6, CONFIGS


@pytest.mark.parametrize("path", CONFIGS, ids=lambda p: str(p.relative_to(SOURCE_DIR / "config")))
def test_run_equals_formation_sim_bit_for_bit(sim, work, path):
    cli = work / "cli"
    run_sim(sim, path, "--out", cli, "--quiet", expect=(0, 3))  # 3: a run diverged (physical variants)
    result = formation.run(formation.load_scenario(str(path)))
    # The same bytes in every file...
    py = work / "py"
    result.write(str(py))
    written = sorted(p.name for p in cli.iterdir())  # every file formation_sim writes, also ones added later
    assert set(OUTPUTS) <= set(written)
    assert sorted(p.name for p in py.iterdir()) == written
    for name in written:
        assert (py / name).read_bytes() == (cli / name).read_bytes(), name
        assert result.csv(name).encode() == (cli / name).read_bytes(), name
    # ... and the arrays hold exactly the numbers of the files.
    summary = read_csv_columns(cli / "summary.csv")
    assert list(result.summary) == list(summary)
    assert list(result.summary["controller"]) == summary["controller"]
    assert result.summary["uav"].tolist() == [int(u) for u in summary["uav"]]
    for column in list(summary)[2:]:
        assert_bits_equal(result.summary[column], summary[column], "summary.csv " + column)
    files = {n: read_csv_columns(cli / n) for n in OUTPUTS[:3]}
    for controller, uav in result.runs:
        traces = result.traces(controller, uav)
        seen = set()
        for name, table in files.items():
            rows = [i for i, (c, u) in enumerate(zip(table["controller"], table["uav"])) if c == controller and int(u) == uav]
            for column in list(table)[2:]:
                seen.add(column)
                assert_bits_equal(traces[column], [table[column][i] for i in rows], "%s %s %s/%d" % (name, column, controller, uav))
        assert set(traces) == seen | set(GROUPS)
        for group, columns in GROUPS.items():  # the (N, 3) arrays hold the same numbers
            assert traces[group].shape == (len(traces["t"]), 3), group
            assert np.array_equal(traces[group], np.column_stack([traces[c] for c in columns]), equal_nan=True), group
    # A pickled result is the same result: every file, every number.
    back = pickle.loads(pickle.dumps(result))
    for name in written:
        assert back.csv(name).encode() == (cli / name).read_bytes(), name
    assert back.csv("separation.csv") == result.csv("separation.csv")  # the positions travel too
    assert back.runs == result.runs and back.diverged == result.diverged


@pytest.mark.parametrize("path", BAD, ids=lambda p: p.stem)
def test_bad_files_raise_the_cli_error(sim, path):
    # "# args: --controllers LIST" in the file's leading comments: the error is in that option.
    header = [l for l in path.read_text().splitlines() if l.startswith("#")]
    args = next((shlex.split(l[len("# args:"):]) for l in header if l.startswith("# args:")), [])
    if args[:1] == ["--max-steps"]:  # the program's budget option: formation.run has the default budget only
        pytest.skip("--max-steps is a command-line option, not an argument of formation.run")
    p = run_sim(sim, path, "--out", "/nonexistent/never_written", "--quiet", *args, expect=(2,))
    line = p.stderr.strip().splitlines()[0]
    with pytest.raises(formation.ScenarioError) as info:
        if args:
            assert args[0] == "--controllers", args
            formation.run(formation.load_scenario(str(path)), controllers=args[1])
        else:
            formation.load_scenario(str(path))
    e = info.value
    assert isinstance(e, ValueError)
    if args:  # an argument, no place in a file: the CLI's usage line, the keyword argument `controllers`
        assert line == "formation_sim: error: --" + str(e), line
        assert (e.file, e.line, e.column, e.key, e.message) == (None, None, None, "controllers", str(e))
        return
    m = re.match(r"^(.*):(\d+):(\d+): error: (.*)$", line)
    assert m, line
    assert (e.line, e.column, e.message) == (int(m.group(2)), int(m.group(3)), m.group(4))
    assert e.file == m.group(1) and str(e) == line
    # The file's "# expect: LINE:COLUMN: TEXT" says where.
    expect = path.read_text().splitlines()[0]
    em = re.match(r"# expect: (\d+):(\d+) (.*)", expect)
    if em:
        assert (e.line, e.column) == (int(em.group(1)), int(em.group(2)))
        assert em.group(3) in e.message


def test_missing_file():
    with pytest.raises(FileNotFoundError) as info:
        formation.load_scenario("/nonexistent/scenario.yaml")
    assert info.value.filename == "/nonexistent/scenario.yaml" and "no such file" in str(info.value)


def test_edits_are_validated_by_the_loader():
    sc = formation.load_scenario(str(SOURCE_DIR / "config" / "scenario1.yaml"))
    assert sc.get("gains.rbf.a") == 0.2
    assert sc.gains.rbf.a == 0.2
    assert sc["gains.smc.k_p"] == 5  # not in the file: its default, as scenario.yaml echoes it
    before = sc.yaml
    with pytest.raises(formation.ScenarioError) as info:
        sc.set("gains.rbf.a", -1.0)
    assert "gains.rbf.a" in str(info.value)
    with pytest.raises(formation.ScenarioError) as info:
        sc.gains.rbf.aa = 0.1
    assert "unknown key 'gains.rbf.aa'" in str(info.value) and "did you mean 'a'" in str(info.value)
    with pytest.raises(formation.ScenarioError):
        sc.set("formation.offsets", [[1, 2]])  # not 3 numbers
    with pytest.raises(formation.ScenarioError):
        sc.dt = 0.03  # duration 20 is not a whole multiple
    assert sc.yaml == before  # a rejected edit changes nothing
    sc.gains.rbf.a = 0.1
    sc["wind.0.amplitude"] = np.array([1.0, 2.0, 3.0])
    sc.formation.offsets[1] = [0, 1, 2]
    assert sc.gains.rbf.a == 0.1 and sc.get("wind.0.amplitude") == [1.0, 2.0, 3.0]
    assert sc.get("formation.offsets.1") == [0, 1, 2]
    sc.unset("gains.rbf.a")
    assert sc.gains.rbf.a == 0.2  # the library default
    with pytest.raises(KeyError):
        sc.get("gains.nothing_here")
    copy = sc.copy()
    copy.seed = 5
    assert sc.seed == 1 and copy.seed == 5


def test_edited_scenario_runs_as_the_same_edit_in_a_file(sim, work):
    sc = formation.load_scenario(str(SOURCE_DIR / "config" / "scenario1.yaml"))
    sc.gains.rbf.a = 0.1
    sc.set("plant.attitude_coupling", "actual")
    sc.duration = 6.0
    path = work / "edited.yaml"
    path.write_text(sc.source_yaml)
    run_sim(sim, path, "--out", work / "cli", "--quiet", "--controllers", "rbf_bsmc,smc", expect=(0, 3))
    result = formation.run(sc, controllers=["rbf_bsmc", "smc"])
    assert result.csv("summary.csv") == (work / "cli" / "summary.csv").read_text()
    assert result.csv("states.csv") == (work / "cli" / "states.csv").read_text()
    assert formation.run(sc, controllers="smc").runs == [("smc", 1), ("smc", 2), ("smc", 3)]
    # An argument, not a place in a file: no invented 'controllers:1:1:' position.
    with pytest.raises(formation.ScenarioError,
                       match=r"^controllers: unknown controller 'smcc' \(did you mean 'smc'\?\); expected one of: rbf_bsmc, ") as e:
        formation.run(sc, controllers=["smcc"])
    assert (e.value.file, e.value.line, e.value.column, e.value.key) == (None, None, None, "controllers")
    with pytest.raises(formation.ScenarioError, match=r"^controllers: 'smc' is listed twice$"):
        formation.run(sc, controllers="smc,smc")


def test_run_checks_the_budget_before_it_flies(tmp_path):
    # formation_sim's default budget: refused at once, before anything is flown.
    sc = formation.load_scenario(str(SOURCE_DIR / "config" / "scenario1.yaml"))
    longer = sc.copy()
    longer.duration, longer.output_dt = 1e5, longer.dt  # 1e7 samples of 12 runs: about 25 GiB of traces
    with pytest.raises(ValueError, match=r"^run: the traces would take [0-9.]+ GiB of memory \(12 runs x 10000000 samples\), "
                       r"above the budget of 2 GiB \(.*traces=False\)$"):
        formation.run(longer)
    with pytest.raises(ValueError, match="budget"):
        formation.run(longer, controllers="smc")  # 3 runs: still about 6 GiB
    # The mpc's steps at their worst-case cost: 1e8 steps of 3 UAVs, each counted as 321.
    longest = sc.copy()
    longest.duration = 1e6
    with pytest.raises(ValueError, match=r"^run: the runs take 300000000 steps \(3 runs x 100000000\), about [0-9.e+]+ with "
                       r"each mpc step counted as 321 .*above the budget of 10000000000 steps"):
        formation.run(longest, controllers="mpc", traces=False)
    # Every pair of UAVs of a controller at every substep with plant.downwash: 1000 UAVs over
    # 10,000 s are 1e9 steps (within 1e10) but 2.5e10 pair evaluations (hours).
    offsets = [[0.5 * (i % 10), 0.5 * (i // 10 % 10), 0.5 * (i // 100)] for i in range(1000)]
    (tmp_path / "flock.yaml").write_text(
        "name: flock\nduration: 10000.0\ndt: 0.01\nsettle_time: 0.5\noutput_dt: 5000.0\nplant: {downwash: true}\n"
        "leader: {type: hover, position: [0, 0, 0], yaw: 0}\ncontrollers: [bsmc]\n"
        f"formation:\n  offsets: {offsets}\n  initial_positions: {[[x, y, z + 5] for x, y, z in offsets]}\n")
    flock = formation.load_scenario(str(tmp_path / "flock.yaml"))
    with pytest.raises(ValueError, match=r"^run: the runs take 1000000000 steps \(1000 runs x 1000000\), about 2.6e\+10 with "
                       r"2.5e\+10 for plant.downwash: 5e\+05 pairs of UAVs evaluated at every substep .*fly fewer UAVs"):
        formation.run(flock, traces=False)


def test_result_write_raises_oserror_with_errno(tmp_path):
    # The folder cannot be made (its parent is a file): OSError's subclass for the errno, with it.
    sc = formation.load_scenario(str(SOURCE_DIR / "config" / "scenario1.yaml"))
    sc.duration = sc.settle_time + 0.5
    result = formation.run(sc, controllers="smc")
    (tmp_path / "file").write_text("not a folder\n")
    with pytest.raises(NotADirectoryError) as raised:
        result.write(tmp_path / "file" / "sub" / "out")
    assert raised.value.errno == errno.ENOTDIR
    assert "cannot create the output folder" in str(raised.value)


def test_result_does_not_depend_on_threads():
    sc = formation.load_scenario(str(SOURCE_DIR / "config" / "scenario1.yaml"))
    sc.duration = 5.0
    one = formation.run(sc, threads=1)
    two = formation.run(sc, threads=2)
    assert one.csv("errors.csv") == two.csv("errors.csv")
    no_traces = formation.run(sc, threads=2, traces=False)
    assert no_traces.csv("summary.csv") == one.csv("summary.csv")
    with pytest.raises(ValueError):
        no_traces.traces("rbf_bsmc", 1)
    with pytest.raises(KeyError):
        one.traces("rbf_bsmc", 0)  # UAVs count from 1


def test_gil_is_released_while_running():
    sc = formation.load_scenario(str(SOURCE_DIR / "config" / "scenario1.yaml"))
    sc.duration = 60.0
    done = []
    th = threading.Thread(target=lambda: done.append(formation.run(sc, threads=1, traces=False)))
    th.start()
    ticks = 0
    while th.is_alive():
        ticks += 1
        time.sleep(0.001)
    th.join()
    assert done
    # Holding the GIL, run() would leave this thread no turn at all while it simulates.
    assert ticks >= 20, ticks


LONG_RUN = r"""
import sys, time, formation
sc = formation.load_scenario(sys.argv[1])
sc.duration = 20000.0
sc.output_dt = 1.0
print("running", flush=True)
t0 = time.monotonic()
try:
    formation.run(sc, threads=1, traces=False)
    print("finished", flush=True)
except KeyboardInterrupt:
    print("interrupted after %.1f s" % (time.monotonic() - t0), flush=True)
"""


def test_ctrl_c_interrupts_a_long_run():
    p = subprocess.Popen([sys.executable, "-c", LONG_RUN, str(SOURCE_DIR / "config" / "scenario1.yaml")],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=os.environ.copy())
    assert p.stdout.readline().strip() == "running"
    time.sleep(1.0)
    sent = time.monotonic()
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=120)
    waited = time.monotonic() - sent
    assert out.startswith("interrupted"), (out, err)
    # 20000 s x 4 controllers x 3 UAVs takes minutes; the one UAV run under way ends within seconds.
    assert waited < 60, waited
