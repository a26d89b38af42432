"""Scenario access as a notebook uses it: keys as data (not methods), dir() and hasattr for Tab
completion, copies, numpy arrays for numeric lists, pickling and multiprocessing."""
import copy
import multiprocessing
import pickle

import numpy as np
import pytest

import formation
from conftest import SOURCE_DIR

SCENARIO1 = SOURCE_DIR / "config" / "scenario1.yaml"


@pytest.fixture
def sc():
    with pytest.warns(formation.ScenarioWarning):  # scenario1's vertical wind (test_errors.py)
        return formation.load_scenario(SCENARIO1)


def test_wind_and_leader_are_keys(sc):
    # scenario1.yaml: wind[0] is a step of [10, 15, 5] N at 5 s
    assert sc.wind[0].type == "step" and sc.wind[0].start == 5.0
    assert sc.wind[0].amplitude.tolist() == [10.0, 15.0, 5.0]
    assert len(sc.wind) == len(sc.get("wind")) and sc.wind[-1].type == "sine" and sc.wind[-1].phase == 0.0
    assert sc.leader.type == "spiral" and sc.leader.radius == 5
    with pytest.raises(IndexError):
        sc.wind[len(sc.get("wind"))]
    # the builders under names of their own, the calls leader() and wind() working too (deprecated)
    assert isinstance(sc.wind_model(), formation.Wind) and isinstance(sc.leader_trajectory(), formation.SpiralTrajectory)
    with pytest.warns(DeprecationWarning, match="wind_model"):
        w = sc.wind()
    assert w(6.0).tolist() == sc.wind_model()(6.0).tolist()
    with pytest.warns(DeprecationWarning, match="leader_trajectory"):
        assert sc.leader()(0.0).position.tolist() == sc.leader_trajectory()(0.0).position.tolist()
    # setting through the key views
    before = sc.wind_model()(5.5)
    sc.wind[0].start = 6.0
    assert sc.get("wind.0.start") == 6.0
    assert np.allclose(before - sc.wind_model()(5.5), [10, 15, 5], rtol=0, atol=1e-12)  # the step not yet on
    # the properties that are keys too set the key
    sc.name = "renamed"
    assert sc.name == "renamed" and sc.get("name") == "renamed"
    with pytest.raises(AttributeError, match="read-only"):
        sc.steps = 5


def test_dir_hasattr_and_dunders(sc):
    assert {"position", "attitude", "rbf", "smc", "mpc"} <= set(dir(sc.gains))
    assert "lambda_" in dir(sc.gains.position) and "lambda" not in dir(sc.gains.position)
    assert {"gains", "wind", "leader", "dt", "formation", "get", "set"} <= set(dir(sc))
    assert not hasattr(sc.gains, "x") and not hasattr(sc, "nothing_here")
    assert hasattr(sc.gains, "rbf") and hasattr(sc, "dt")
    with pytest.raises(AttributeError):
        sc.gains.__array_interface__  # dunder names never go to the scenario
    with pytest.raises(AttributeError):
        sc._ipython_canary_method_should_not_exist_  # what IPython probes
    with pytest.raises(AttributeError):
        sc.gains._repr_html_
    assert sc.gains.position.lambda_ == 3.0  # Table 2
    assert "rbf" in sc.gains and "nothing" not in sc.gains
    assert "spiral" not in sc.leader and sc.get("wind")[0] in sc.wind  # a list holds its items
    assert sorted(sc.gains.rbf) == sorted(sc.get("gains.rbf"))  # iterating a mapping gives its keys
    assert sc.gains.rbf == sc.get("gains.rbf")


def test_copies_of_nodes(sc):
    view = copy.copy(sc.gains)  # another view of the same scenario
    view.rbf.a = 0.15
    assert sc.gains.rbf.a == 0.15
    deep = copy.deepcopy(sc.gains)  # a view of a copy of the scenario
    deep.rbf.a = 0.3
    assert deep.rbf.a == 0.3 and sc.gains.rbf.a == 0.15
    pair = copy.deepcopy([sc.gains.rbf, sc.gains.smc])  # one copy of the scenario for both
    pair[0].a = 0.4
    assert pair[1]._scenario is pair[0]._scenario and pair[1]._scenario.gains.rbf.a == 0.4
    c = copy.copy(sc)
    c.seed = 9
    assert sc.seed == 1 and copy.deepcopy(sc).gains.rbf.a == 0.15
    arr = copy.copy(sc.formation.offsets)
    assert type(arr) is np.ndarray and arr.flags.writeable
    arr[0, 0] = 100.0  # a plain array: the scenario is left alone
    assert sc.formation.offsets[0, 0] != 100.0


def test_numeric_lists_are_arrays(sc):
    offsets = sc.formation.offsets
    assert isinstance(offsets, np.ndarray) and offsets.dtype == np.float64 and offsets.shape == (3, 3)
    assert offsets.tolist() == [[float(x) for x in row] for row in sc.get("formation.offsets")]
    assert isinstance(sc.leader.center, np.ndarray) and sc.leader.center.tolist() == [0.0, 0.0, 5.0]
    assert isinstance(sc.gains.mpc.u_min, np.ndarray)
    assert isinstance(sc.controllers, list)  # a list of str stays a list
    assert np.linalg.norm(offsets, axis=1).shape == (3,)
    shifted = offsets + 1.0  # arithmetic gives plain arrays
    assert type(shifted) is np.ndarray
    shifted[0] = 0.0
    # Item assignment sets the key, validated by the loader as every edit...
    offsets[1] = [0, 1, 2]
    assert sc.get("formation.offsets.1") == [0.0, 1.0, 2.0] and offsets[1].tolist() == [0.0, 1.0, 2.0]
    offsets[2, 2] = -3.0
    assert sc.get("formation.offsets.2.2") == -3.0 and sc.formation.offsets[2, 2] == -3.0
    with pytest.raises(formation.ScenarioError):
        sc.dt = 0.03
    before = sc.yaml
    with pytest.raises(formation.ScenarioError):
        sc.gains.mpc.u_min[0] = float("nan")  # refused: array and scenario unchanged
    assert sc.yaml == before
    # ... and nothing else writes into it unseen.
    with pytest.raises(ValueError):
        offsets[0][0] = 5.0  # a view of it is read-only
    with pytest.raises(ValueError):
        offsets += 1.0
    assert sc.formation.offsets.tolist() == offsets.tolist()


def test_scenario_and_result_pickle(sc):
    sc.gains.rbf.a = 0.1
    back = pickle.loads(pickle.dumps(sc))
    assert back.yaml == sc.yaml and back.source_yaml == sc.source_yaml and back.file == sc.file
    assert back.warnings == sc.warnings
    # the file's places survive the pickle: an edit's error still points at the file's duration
    with pytest.raises(formation.ScenarioError) as info:
        back.dt = 0.03
    assert info.value.key == "dt" and str(info.value).endswith("(%s:8:11)" % SCENARIO1)
    sc.duration = 4.0  # now from Python: an error about it has no place in the file
    with pytest.raises(formation.ScenarioError) as info:
        pickle.loads(pickle.dumps(sc)).dt = 0.03
    assert str(info.value) == "<python>:dt: error: duration: expected a whole multiple of dt (0.03 s)"
    key = pickle.loads(pickle.dumps(sc.gains.rbf))
    assert isinstance(key, formation.ScenarioKey) and key.a == 0.1
    result = formation.run(sc, controllers=["rbf_bsmc", "bsmc"], threads=1)
    again = pickle.loads(pickle.dumps(result, protocol=pickle.HIGHEST_PROTOCOL))
    for name in ("errors.csv", "disturbance.csv", "states.csv", "summary.csv", "phases.csv", "scenario.yaml"):
        assert again.csv(name) == result.csv(name), name
    assert repr(again.metrics("bsmc", 2)) == repr(result.metrics("bsmc", 2))  # (NaN where no divergence)
    a, b = result.traces("rbf_bsmc", 3), again.traces("rbf_bsmc", 3)
    assert all(np.array_equal(a[k], b[k]) for k in a)
    no_traces = pickle.loads(pickle.dumps(formation.run(sc, controllers="smc", traces=False)))
    with pytest.raises(ValueError):
        no_traces.traces("smc", 1)


def _summary_of(scenario):
    result = formation.run(scenario, threads=1)
    return scenario.name, result


def test_multiprocessing_pool_runs_two_scenarios(sc):
    with pytest.warns(formation.ScenarioWarning):
        other = formation.load_scenario(SOURCE_DIR / "config" / "scenario2.yaml")
    for s in (sc, other):
        s.duration = 3.0
    sc.gains.rbf.a = 0.1
    # The arguments and the results cross to and from the workers as pickles. (fork: the ctest
    # driver, tests/python/run_pytest.py, is not an importable main module for spawn.)
    with multiprocessing.get_context("fork").Pool(2) as pool:
        out = pool.map(_summary_of, [sc, other])
    assert [name for name, _ in out] == [sc.name, other.name]
    for (name, result), s in zip(out, (sc, other)):
        here = formation.run(s, threads=1)
        assert result.csv("summary.csv") == here.csv("summary.csv")
        assert result.csv("states.csv") == here.csv("states.csv")
