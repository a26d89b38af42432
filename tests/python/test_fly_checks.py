"""formation.fly and the module's entry points against hostile input: a Python controller's
numbers must be real and finite (a str, None or a complex number is a TypeError naming it, a
short list says how many it got), a KeyboardInterrupt stays one, the mpc at its worst case is
refused by the budget run applies, Ctrl-C stops a slow flight and a downwash run, a divergence is
reported (diverged_at, divergence_reason, the README's law flies), a controller name with a NUL
byte is refused whole, and a pickled Scenario flies the series samples it was pickled with or is
refused."""
import numbers
import os
import pickle
import re
import subprocess
import sys
import textwrap
import warnings

import numpy as np
import pytest

import formation
from conftest import SOURCE_DIR


def load(rel):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", formation.ScenarioWarning)
        return formation.load_scenario(SOURCE_DIR / rel)


SMALL = """name: small
duration: 3.0
dt: 0.01
vehicle: {mass: 1.0, gravity: 9.81, inertia: [0.01, 0.01, 0.02], arm_length: 0.17}
leader: {type: spiral, center: [0, 0, 5], radius: 5.0, period: 20.0, climb_rate: 0.5}
formation:
  offsets: [[2, 0, 0], [0, 0, 2], [0, 0, -2]]
  initial_positions: [[3, 2, 4], [2, 1, 4], [0, 0, 4]]
controllers: [bsmc]
"""


def small():
    return formation.scenario_from_yaml(SMALL, "small.yaml")


def in_child(code, timeout=120):
    """Runs `code` in a new interpreter (the signals it sends itself stay there; SMALL in its
    environment); the last line of its stdout, and its whole output for a message."""
    env = dict(os.environ, SMALL=SMALL)
    p = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True,
                       timeout=timeout, env=env, cwd=str(SOURCE_DIR))
    lines = p.stdout.strip().splitlines()
    return (lines[-1] if lines else ""), p.stdout + p.stderr


# ---- a Python controller's numbers ---------------------------------------------------------------

@pytest.mark.parametrize("torque,shown", [(["1", 0, 0], "a number, got '1' (a str)"),
                                          ([None, 0, 0], "a number, got None (a NoneType)"),
                                          ([1j, 0, 0], "a number, got 1j (a complex)"),
                                          (np.array([1j, 0, 0]), "3 numbers, got an array of dtype complex128"),
                                          (np.array(["1", "0", "0"]), "3 numbers, got an array of dtype <U1"),
                                          ([True, 0, 0], "a number, got True (a bool)")])
def test_a_torque_that_is_not_real_numbers_is_a_type_error_naming_it(torque, shown):
    sc = small()
    with pytest.raises(TypeError, match=re.escape("the torque: expected " + shown)):
        formation.fly(sc, lambda t, m, r: (9.81, torque))


def test_a_short_torque_says_how_many_numbers_it_got():
    sc = small()
    with pytest.raises(TypeError, match=r"the torque: expected 3 numbers, got 2 \(a list\)"):
        formation.fly(sc, lambda t, m, r: (9.81, [0.0, 0.0]))
    with pytest.raises(TypeError, match=r"expected 3 numbers, got an array of shape \(4,\)"):
        formation.fly(sc, lambda t, m, r: (9.81, np.zeros(4)))


@pytest.mark.parametrize("result", [(float("nan"), [0, 0, 0]), (9.81, [0, float("inf"), 0]),
                                    (9.81, np.array([0.0, 0.0, np.nan])), (10 ** 400, [0, 0, 0])])
def test_a_thrust_or_torque_that_is_not_finite_is_a_value_error(result):
    sc = small()
    with pytest.raises(ValueError, match="expected (a |3 )?finite number"):
        formation.fly(sc, lambda t, m, r: result)


def test_every_real_number_type_flies_the_same_bits():
    """int, float, numpy float32/int64 scalars, arrays of float32 and int, a 0-d array: one flight."""
    sc = small()
    want = formation.fly(sc, lambda t, m, r: (10.0, [0.0, 0.0, 0.0]))
    for thrust, torque in [(10, [0, 0, 0]), (np.float32(10), np.zeros(3, dtype=np.float32)),
                           (np.int64(10), np.zeros(3, dtype=np.int64)), (np.array(10.0), (0, 0.0, np.float64(0))),
                           (10.0, np.array([0, 0, 0], dtype=object))]:
        got = formation.fly(sc, lambda t, m, r, a=thrust, b=torque: (a, b))
        assert np.array_equal(got["x"], want["x"]) and np.array_equal(got["ft"], want["ft"]), (thrust, torque)


def test_vehicle_step_takes_the_same_numbers():
    v = formation.Vehicle(small())
    with pytest.raises(TypeError, match="'1' \\(a str\\)"):
        v.step(9.81, ["1", 0, 0])
    with pytest.raises(ValueError, match="finite"):
        v.step(float("nan"), [0, 0, 0])
    with pytest.raises(TypeError, match="got 2"):
        v.step(9.81, (0, 0))
    assert v.substep == 0  # nothing stepped
    v.step(np.float32(9.81), np.zeros(3, dtype=np.int32))
    assert v.substep == 1


class Interrupting:
    """A real number whose conversion is interrupted (Ctrl-C while __float__ runs)."""

    def __float__(self):
        raise KeyboardInterrupt


numbers.Real.register(Interrupting)


def test_an_error_raised_while_converting_propagates_unchanged():
    sc = small()
    with pytest.raises(KeyboardInterrupt):
        formation.fly(sc, lambda t, m, r: (Interrupting(), [0.0, 0.0, 0.0]))
    with pytest.raises(KeyboardInterrupt):
        formation.fly(sc, lambda t, m, r: (9.81, [0.0, Interrupting(), 0.0]))


def test_ctrl_c_during_a_python_controllers_flight_is_a_keyboard_interrupt():
    """SIGINT at 1 s into a 5e7-step flight of a callable returning lists is a KeyboardInterrupt,
    not the conversion's 'TypeError: the torque: expected 3 numbers'."""
    last, out = in_child("""
        import formation, os, signal, threading
        sc = formation.load_scenario("config/scenario1.yaml")
        sc["leader"] = {"type": "hover", "position": [0, 0, 5], "yaw": 0}
        sc["wind"] = []
        sc["duration"] = 500000.0
        sc["output_dt"] = 100.0
        threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        try:
            formation.fly(sc, lambda t, m, r: (9.81, [0, 0, 0]))
            print("finished")
        except KeyboardInterrupt:
            print("KeyboardInterrupt")
        except Exception as e:
            print(type(e).__name__, e)
    """)
    assert last == "KeyboardInterrupt", out


# ---- the budget and Ctrl-C of a native flight ----------------------------------------------------

def test_fly_refuses_the_mpc_at_its_worst_case_as_run_does():
    sc = small()
    sc["gains.mpc.horizon"] = 1000
    sc["gains.mpc.max_iterations"] = 1000000
    with pytest.raises(ValueError, match="mpc step counted"):
        formation.run(sc, controllers=["mpc"])
    with pytest.raises(ValueError, match=r"fly: the flight takes 300 steps, about 1\.52e\+14 with each mpc step "
                                         r"counted as 5\.06e\+11 \(gains\.mpc: horizon 1000, max_iterations 1000000"):
        formation.fly(sc, formation.Controller(sc, "mpc"))
    sc["settle_time"] = 0.0
    sc["duration"] = 0.05  # 5 steps, 2.5e12 counted: still refused
    with pytest.raises(ValueError, match="mpc step counted"):
        formation.fly(sc, formation.Controller(sc, "mpc"))
    sc["gains.mpc.horizon"] = 20
    sc["gains.mpc.max_iterations"] = 50
    sc["settle_time"] = 0.0
    assert len(formation.fly(sc, formation.Controller(sc, "mpc"))["t"]) == 5  # the defaults fly


def test_ctrl_c_stops_a_native_flight_whose_steps_are_slow():
    """An mpc of horizon 500 (within the budget: 3000 steps counted as 9.6e9) takes about 0.1 s a
    step here: 3000 steps are minutes, fewer than the 4096 steps between the signal checks of
    before. SIGINT at 0.5 s must end it with a KeyboardInterrupt long before it would finish."""
    last, out = in_child("""
        import formation, os, signal, threading
        sc = formation.scenario_from_yaml(os.environ["SMALL"], "small.yaml")
        sc["gains.mpc.horizon"] = 500
        sc["gains.mpc.max_iterations"] = 50
        sc["duration"] = 30.0
        c = formation.Controller(sc, "mpc")
        threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        try:
            formation.fly(sc, c)
            print("finished")
        except KeyboardInterrupt:
            print("KeyboardInterrupt")
    """, timeout=100)
    assert last == "KeyboardInterrupt", out


def test_ctrl_c_stops_a_run_with_downwash_within_its_job():
    """plant.downwash: one job flies every UAV of a controller together; a 1e6 s hover of 4 UAVs
    (1e8 steps each, within the budget) is one job of many minutes. SIGINT at 0.5 s must end it."""
    last, out = in_child("""
        import formation, os, signal, threading
        sc = formation.scenario_from_yaml(os.environ["SMALL"], "small.yaml")
        sc["leader"] = {"type": "hover", "position": [0, 0, 5], "yaw": 0}
        sc["formation"] = {"offsets": [[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0]],
                           "initial_positions": [[0, 0, 5], [1, 0, 5], [0, 1, 5], [1, 1, 5]]}
        sc["plant.downwash"] = {"range": 10.0}
        sc["duration"] = 1000000.0
        sc["output_dt"] = 1000.0
        threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        try:
            formation.run(sc, traces=False, threads=1)
            print("finished")
        except KeyboardInterrupt:
            print("KeyboardInterrupt")
    """, timeout=100)
    assert last == "KeyboardInterrupt", out


# ---- a divergence is reported --------------------------------------------------------------------

def test_fly_reports_the_divergence_run_reports():
    """A constant 9.81 N (no attitude control) on Scenario 1: the run stops at 15.17 s, |e| past
    divergence_limit, with 1517 of the 2000 samples; fly says so, as run's metrics do."""
    sc = load("config/scenario1.yaml")
    flight = formation.fly(sc, lambda t, measured, reference: (9.81, [0.0, 0.0, 0.0]), uav=1)
    assert isinstance(flight, dict) and isinstance(flight, formation.Flight)
    assert len(flight["t"]) == 1517
    assert flight.diverged_at == pytest.approx(15.17, abs=1e-9)
    assert flight.divergence_reason == "the tracking error exceeded divergence_limit (1000 m)"
    native = formation.fly(sc, formation.Controller(sc, "rbf_bsmc", uav=1), uav=1)
    m = formation.run(sc, controllers=["rbf_bsmc"], threads=1).metrics("rbf_bsmc", 1)
    assert np.isnan(native.diverged_at) and np.isnan(m["diverged_at"]) and native.divergence_reason == ""
    crashed = load("config/physical/scenario1.yaml")  # rbf_bsmc diverges on UAV 3
    m = formation.run(crashed, controllers=["rbf_bsmc"], threads=1).metrics("rbf_bsmc", 3)
    got = formation.fly(crashed, formation.Controller(crashed, "rbf_bsmc", uav=3), uav=3)
    assert got.diverged_at == m["diverged_at"] and got.divergence_reason


def readme_python_block():
    text = (SOURCE_DIR / "README.md").read_text()
    section = text[text.index("## The library in Python"):]
    return re.search(r"```python\n(.*?)```", section, re.S).group(1)


def test_the_readmes_python_example_flies_as_printed():
    """The README's block, run as printed (from the checkout): its law flies the 20 s on every
    UAV of Scenario 1 (the constant thrust it replaced diverged), with the figures it prints."""
    code = readme_python_block()
    assert "f.fly(sc, my_law, uav=1)" in code
    names = {}
    cwd = os.getcwd()
    os.chdir(SOURCE_DIR)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", formation.ScenarioWarning)
            exec(compile(code, "README.md", "exec"), names)
    finally:
        os.chdir(cwd)
    flight = names["flight"]
    assert np.isnan(flight.diverged_at) and flight.divergence_reason == ""
    assert len(flight["t"]) == 2000
    settled = flight["t"] >= 2.0
    assert round(float(flight["norm"][settled].mean()), 2) == 0.95  # the README's figures
    assert round(float(flight["norm"][settled].max()), 2) == 1.55
    for u in (2, 3):
        assert np.isnan(formation.fly(names["sc"], names["my_law"], uav=u).diverged_at)


# ---- names with a NUL byte -----------------------------------------------------------------------

def test_a_controller_name_with_a_nul_byte_is_refused_whole():
    sc = small()
    with pytest.raises(ValueError, match=r"unknown controller 'bsmc\\x00x'"):
        formation.Controller(sc, "bsmc\x00x")
    with pytest.raises(ValueError, match=r"'bsmc\\x00x'") as e:
        formation.run(sc, controllers=["bsmc\x00x"])
    assert "\x00" not in str(e.value)
    with pytest.raises(ValueError, match=r"'rbf_bsmc,bsmc\\x00'"):
        formation.run(sc, controllers="rbf_bsmc,bsmc\x00")


# ---- a pickled Scenario and its series files -----------------------------------------------------

def test_a_pickled_scenario_flies_the_series_it_was_pickled_with(work):
    """A scenario from text names its series file relative to the current folder; unpickled in
    another folder holding a file of the same name, it reads the file it was made from (the
    pickle holds the absolute folder); once that file changes, unpickling is refused."""
    (work / "other").mkdir()
    (work / "w.csv").write_text("t,x,y,z\n0,1,2,3\n1,2,3,4\n")
    (work / "other" / "w.csv").write_text("t,x,y,z\n0,9,9,9\n1,9,9,9\n")
    cwd = os.getcwd()
    try:
        os.chdir(work)
        sc = formation.scenario_from_yaml(SMALL + "wind:\n  - {type: series, file: w.csv, kind: force}\n", "x.yaml")
        blob = pickle.dumps(sc)
        want = formation.run(sc, threads=1).summary["rmse"]
        os.chdir(work / "other")
        again = pickle.loads(blob)
        assert list(formation.run(again, threads=1).summary["rmse"]) == list(want)
        assert again.get("wind")[0]["file"] == str(work / "w.csv")
        (work / "w.csv").write_text("t,x,y,z\n0,1,2,3\n1,2,3,5\n")  # edited since
        with pytest.raises(ValueError, match="the series file .*w.csv changed since the scenario was pickled"):
            pickle.loads(blob)
    finally:
        os.chdir(cwd)


def test_a_pickled_series_leader_is_checked_too(work):
    (work / "ref.csv").write_text("t,x,y,z\n0,0,0,5\n1,1,0,5\n2,2,1,5\n3,2,2,5\n")
    text = SMALL.replace("leader: {type: spiral, center: [0, 0, 5], radius: 5.0, period: 20.0, climb_rate: 0.5}",
                         "leader: {type: series, file: ref.csv, yaw: 0.0}")
    sc = formation.scenario_from_yaml(text, str(work / "s.yaml"))
    blob = pickle.dumps(sc)
    assert pickle.loads(blob).yaml == sc.yaml
    (work / "ref.csv").write_text("t,x,y,z\n0,0,0,5\n1,1,0,5\n2,2,1,5\n3,2,2,6\n")
    with pytest.raises(ValueError, match="ref.csv changed since the scenario was pickled"):
        pickle.loads(blob)
