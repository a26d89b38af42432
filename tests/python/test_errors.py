"""Errors and warnings as Python's: OSError subclasses for paths, TypeError for types, ValueError
(ScenarioError) for values, edits named by their key, warnings through `warnings`, os.PathLike
paths; UavModel's derived defaults; known_controllers."""
import pathlib
import warnings

import numpy as np
import pytest

import formation
from conftest import SOURCE_DIR

SCENARIO1 = SOURCE_DIR / "config" / "scenario1.yaml"
QUIET = SOURCE_DIR / "config" / "gusts.yaml"  # a scenario without loader warnings


def _load(path=QUIET):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # QUIET has none: any warning fails the test
        return formation.load_scenario(path)


def test_paths_are_os_errors(work):
    with pytest.raises(FileNotFoundError) as info:
        formation.load_scenario(work / "missing.yaml")
    assert info.value.filename == str(work / "missing.yaml") and info.value.errno == 2
    with pytest.raises(IsADirectoryError):
        formation.load_scenario(work)
    with pytest.raises(NotADirectoryError):
        formation.load_scenario(QUIET / "below_a_file.yaml")
    with pytest.raises(FileNotFoundError):
        formation.run_batch(work / "missing_batch.yaml")
    with pytest.raises(IsADirectoryError):
        formation.run_batch(work)
    # a file that is there but bad stays a ScenarioError, with its place
    (work / "bad.yaml").write_text(SCENARIO1.read_text().replace("dt: 0.01", "dt: zero"))
    with pytest.raises(formation.ScenarioError) as info:
        formation.load_scenario(work / "bad.yaml")
    assert isinstance(info.value, ValueError) and (info.value.line, info.value.column) == (9, 5)
    assert info.value.file == str(work / "bad.yaml") and info.value.key is None


def test_pathlike_everywhere(work):
    sc = _load(QUIET)  # a pathlib.Path
    assert sc.file == str(QUIET)
    assert formation.load_scenario(str(QUIET).encode()).yaml == sc.yaml  # bytes too
    sc.duration = 6.0
    result = formation.run(sc, controllers="bsmc")
    result.write(work / "out")
    assert (work / "out" / "summary.csv").read_text() == result.csv("summary.csv")
    batch = formation.run_batch(SOURCE_DIR / "tests" / "batch" / "small.yaml", jobs=1)
    assert batch["name"] == "small"
    assert formation.scenario_from_yaml(QUIET.read_text(), pathlib.Path("inline.yaml")).file == "inline.yaml"
    with pytest.raises(TypeError, match="path"):
        formation.load_scenario(42)
    (work / "file").write_text("")
    with pytest.raises(OSError):
        result.write(work / "file" / "below")  # a file where a folder should be


def test_wrong_types_are_type_errors():
    sc = _load()
    sc.duration = 6.0
    for bad in ("2", 2.0, True, [2]):
        with pytest.raises(TypeError, match="threads"):
            formation.run(sc, threads=bad)
    for bad in (0, 1025, -1, 10**30):
        with pytest.raises(ValueError, match="threads"):
            formation.run(sc, threads=bad)
    assert formation.run(sc, controllers="bsmc", threads=np.int64(2)).runs == formation.run(sc, controllers="bsmc").runs
    for bad in (3, ["bsmc", 3], {"bsmc": 1}):
        with pytest.raises(TypeError, match="controllers"):
            formation.run(sc, controllers=bad)
    with pytest.raises(TypeError):
        formation.run("config/gusts.yaml")  # a path is not a Scenario
    with pytest.raises(TypeError):
        sc.set("gains.rbf.a", object())
    with pytest.raises(TypeError, match="jobs"):
        formation.run_batch(SOURCE_DIR / "tests" / "batch" / "small.yaml", jobs="2")
    with pytest.raises(TypeError, match="shard"):
        formation.run_batch(SOURCE_DIR / "tests" / "batch" / "small.yaml", shard=(1.0, 2))
    model = formation.UavModel("bsmc")
    data = model.make_data()
    ref = formation.follower_reference(formation.HoverTrajectory()(0.0), np.zeros(3))
    with pytest.raises(TypeError, match="3 numbers"):
        formation.step(model, data, ref, lambda t: "north", 0.0)
    with pytest.raises(TypeError):
        model.make_data("not a state")
    with pytest.raises(TypeError):
        formation.UavModel("bsmc", derive="yes")


def test_edit_errors_name_the_key():
    with pytest.warns(formation.ScenarioWarning):
        sc = formation.load_scenario(SCENARIO1)
    with pytest.raises(formation.ScenarioError) as info:
        sc.gains.rbf.a = -1.0
    e = info.value
    assert isinstance(e, ValueError)
    assert str(e) == "<python>:gains.rbf.a: error: gains.rbf.a: expected a number > 0, got -1.0"
    assert (e.file, e.line, e.column, e.key) == ("<python>", None, None, "gains.rbf.a")
    assert e.message == "gains.rbf.a: expected a number > 0, got -1.0"
    with pytest.raises(formation.ScenarioError) as info:
        sc["formation.offsets.1"] = [1, 2]
    assert str(info.value).startswith("<python>:formation.offsets.1: error: formation.offsets[1]:")
    with pytest.raises(formation.ScenarioError) as info:
        sc.gains.rbf.aa = 0.1
    assert info.value.key == "gains.rbf.aa" and "unknown key 'gains.rbf.aa'" in info.value.message
    # an edit in conflict with a key of the file: the file's place of that key follows
    with pytest.raises(formation.ScenarioError) as info:
        sc.dt = 0.03
    assert str(info.value) == ("<python>:dt: error: duration: expected a whole multiple of dt (0.03 s) (%s:8:11)"
                               % SCENARIO1)
    with pytest.raises(formation.ScenarioError) as info:
        sc.unset("duration")
    assert info.value.key == "duration" and "duration" in info.value.message
    # errors from a file keep the file's place, and key None
    with pytest.raises(formation.ScenarioError) as info:
        formation.scenario_from_yaml(SCENARIO1.read_text().replace("dt: 0.01", "dt: zero"), "inline.yaml")
    assert (info.value.file, info.value.line, info.value.column, info.value.key) == ("inline.yaml", 9, 5, None)


def test_warnings_reach_the_warnings_module():
    with pytest.warns(formation.ScenarioWarning) as caught:
        sc = formation.load_scenario(SCENARIO1)
    assert issubclass(formation.ScenarioWarning, UserWarning)
    assert len(caught) == 1 and len(sc.warnings) == 1
    w = caught[0]
    assert str(w.message) == sc.warnings[0]
    assert str(w.message).startswith("%s:31:3: warning: wind: the vertical wind reaches" % SCENARIO1)
    assert (w.message.file, w.message.line, w.message.column) == (str(SCENARIO1), 31, 3)
    assert w.filename == __file__  # attributed to the caller, not to the module
    # an edit that adds a warning issues it (once); one that keeps the old one issues nothing
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sc.seed = 3
    q = _load()
    with pytest.warns(formation.ScenarioWarning, match="vertical wind") as caught:
        q.wind = [{"type": "constant", "amplitude": [0, 0, 40]}]
    assert len(caught) == 1 and caught[0].filename == __file__  # through ScenarioKey/__setattr__
    assert caught[0].message.file == "<python>" and caught[0].message.line is None
    assert q.warnings == [str(caught[0].message)] and str(caught[0].message).startswith("<python>: warning: wind:")
    # as errors, when asked
    with warnings.catch_warnings():
        warnings.simplefilter("error", formation.ScenarioWarning)
        with pytest.raises(formation.ScenarioWarning):
            formation.load_scenario(SCENARIO1)


def test_uav_model_derives_its_defaults():
    # A steady wind at a hover, the ideal inner loop: the robust RBF learns the wind (D_hat -> D
    # with its leakage's factor, test_robust.py) only with its derived bandwidth; left at 0
    # (derive=False) it never learns.
    D = np.array([4.0, -3.0, 6.0])

    def fly(model):
        model.plant.attitude_coupling = formation.AttitudeCoupling.commanded
        wind = formation.Wind([formation.WindComponent(type=formation.WindType.constant,
                                                       amplitude=model.vehicle.mass * D)])
        data = model.make_data(formation.QuadrotorState(position=[0.0, 0.0, 5.0]))
        hover = formation.HoverTrajectory(position=[0.0, 0.0, 5.0])
        for k in range(3000):
            formation.step(model, data, formation.follower_reference(hover(k * 0.01), np.zeros(3)), wind, k * 0.01)
        return data

    model = formation.UavModel("rbf_bsmc_robust")
    assert model.auto_derive and model.position.estimator.bandwidth == 0  # derived when it flies
    data = fly(model)
    est = model.position.estimator
    assert est.bandwidth == pytest.approx(2.0 / 5, rel=1e-12)  # min(c2, lambda + gamma) / 5
    assert np.allclose(data.D_hat, D * est.bandwidth / (est.bandwidth + est.leakage), rtol=1e-3)
    raw = formation.UavModel("rbf_bsmc_robust", derive=False)
    assert not raw.auto_derive
    assert np.all(np.abs(fly(raw).D_hat - D) > 1) and raw.position.estimator.bandwidth == 0  # nothing learnt
    # the same for the observer, and a model configured after UavModel(...) derives its final values
    dob = formation.UavModel("bsmc_dob")
    dob.plant.attitude_substeps = 5
    dob.attitude.design = formation.AttitudeDesign.robust
    dob.make_data()
    assert dob.attitude.bandwidth == pytest.approx(30.0)  # min(30, 0.1 / h), h = 2 ms
    assert dob.position.estimator.bandwidth == pytest.approx(30.0 / 5)


def test_known_controllers_lists_all_six():
    # then a test build's (FORMATION_TEST_CONTROLLERS: pd_test; none in a production build)
    assert formation.known_controllers() == ["rbf_bsmc", "bsmc", "smc", "mpc", "rbf_bsmc_robust", "bsmc_dob"] + \
        formation.test_controllers()
    assert formation.test_controllers() in ([], ["pd_test"])
    assert formation.default_controllers() == ["rbf_bsmc", "bsmc", "smc", "mpc"]
    assert set(formation.known_controllers()) == set(formation.model_types)
    for c in formation.known_controllers():
        assert formation.UavModel(c).controller == c
