"""formation.tune against `formation_sim tune` (tests/tune/offset.yaml: a tune whose answer is known)."""
import re

import pytest

import formation
from conftest import SOURCE_DIR, run_sim

TUNE = SOURCE_DIR / "tests" / "tune"
OFFSET = TUNE / "offset.yaml"


def _built_with_nlopt():
    try:
        formation.tune(str(TUNE / "bad" / "zero_evaluations.yaml"))
    except formation.ScenarioError:
        return True
    except RuntimeError:  # "this module was built without NLopt"
        return False
    return True


pytestmark = pytest.mark.skipif(not _built_with_nlopt(), reason="formation was built without NLopt (libnlopt-cxx-dev)")


def without_wall_time(csv_text):
    return [re.sub(r",[^,]*$", "", line) for line in csv_text.splitlines()]


def test_tune_equals_the_command_line(sim, work):
    run_sim(sim, "tune", OFFSET, "--out", work / "cli", "--quiet", "--jobs", "2")
    seen = []
    t = formation.tune(str(OFFSET), jobs=1, callback=lambda e, best: seen.append((e, best)))
    assert t["tuned_yaml"] == (work / "cli" / "tuned.yaml").read_text()
    assert t["validation_csv"] == (work / "cli" / "validation.csv").read_text()
    assert without_wall_time(t["evaluations_csv"]) == without_wall_time((work / "cli" / "evaluations.csv").read_text())
    # The known optimum: the ranges' largest c1 and c2, e = (2 - 1.5) / (3 x 5).
    assert t["best"]["gains.position.c1"] == pytest.approx(1.5, abs=1e-3)
    assert t["best"]["gains.position.c2"] == pytest.approx(3.0, abs=1e-3)
    assert t["validation"]["best"]["objective"] == pytest.approx(1 / 30, rel=5e-3)
    assert t["validation"]["start"]["objective"] == pytest.approx(0.3, rel=5e-3)
    # One callback per evaluation, in order, with the best so far.
    assert [e["evaluation"] for e, _ in seen] == list(range(1, 41))
    assert seen[-1][1]["evaluation"] == t["best_evaluation"]
    assert all(best["objective"] <= e["objective"] for e, best in seen)
    assert seen[0][0]["phase"] == "start" and seen[0][0]["values"] == {"gains.position.c1": 0.5, "gains.position.c2": 1.0}


def test_tune_of_a_dict_and_into_a_folder(work, monkeypatch):
    monkeypatch.chdir(TUNE)  # the dict's scenario path is relative to the working folder
    spec = {
        "name": "tune_offset", "scenario": "offset_scenario.yaml", "controller": "bsmc",
        "parameters": {"gains.position.c1": {"min": 0.2, "max": 1.5}},
        "monte_carlo": {"runs": 2, "seed": 1}, "validation": {"runs": 2, "seed": 2},
        "search": {"global": "direct", "local": "neldermead", "evaluations": 15},
    }
    t = formation.tune(spec, jobs=2, out=work / "t")
    assert t["best"]["gains.position.c1"] == pytest.approx(1.5, abs=2e-3)
    assert t["validation"]["best"]["objective"] == pytest.approx(0.1, rel=5e-3)  # (2 - 1.5) / (1 x 5)
    assert 2 <= len(t["evaluations"]) <= 15  # the local search may stop before the budget
    assert (work / "t" / "tuned.yaml").read_text() == t["tuned_yaml"]
    again = formation.tune(spec, jobs=1, out=work / "t")  # the journal replayed: nothing flown
    assert again["replayed"] == len(t["evaluations"]) and all(e["replayed"] for e in again["evaluations"])
    assert again["validation_csv"] == t["validation_csv"]
    assert formation.load_scenario(str(work / "t" / "tuned.yaml")).get("gains.position.c1") == t["best"]["gains.position.c1"]


def test_bad_tune_files_raise_scenario_errors():
    with pytest.raises(formation.ScenarioError, match=r"zero_evaluations.yaml:11:52: error: search.evaluations"):
        formation.tune(str(TUNE / "bad" / "zero_evaluations.yaml"))
    with pytest.raises(formation.ScenarioError, match=r"not a numeric key of bsmc"):
        formation.tune(str(TUNE / "bad" / "not_a_key_of_controller.yaml"))
    with pytest.raises(formation.ScenarioError, match=r"above the budget of 1000 steps"):
        formation.tune(str(OFFSET), max_steps=1000)
    with pytest.raises(TypeError):
        formation.tune(str(OFFSET), callback=3)


def test_an_exception_in_the_callback_stops_the_tune():
    def stop(e, best):
        if e["evaluation"] == 3:
            raise KeyError("stop here")
    with pytest.raises(KeyError, match="stop here"):
        formation.tune(str(OFFSET), callback=stop)
