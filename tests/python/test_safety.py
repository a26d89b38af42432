"""The safety filter from Python: sc.safety.filter edited like any key, formation.run's
safety.csv and metrics as formation_sim writes them, fly refusing a scenario with the filter."""
import pytest

import formation
from conftest import SOURCE_DIR, read_csv_columns, run_sim

PAIR = SOURCE_DIR / "tests" / "cli" / "safety" / "head_on_pair.yaml"


def test_filter_keys_are_edited_and_validated():
    sc = formation.load_scenario(str(PAIR))
    assert sc.safety.filter.min_separation == 0.6
    sc.safety.filter.min_separation = 0.7
    sc.safety.filter.alpha = [3.0, 5.0]
    assert "    min_separation: 0.7\n" in sc.yaml and "    alpha: [3.0, 5.0]\n" in sc.yaml
    with pytest.raises(formation.ScenarioError) as info:
        sc.safety.filter.min_separation = 0.3  # below 2 * vehicle.radius (0.27 m)
    assert info.value.key == "safety.filter.min_separation"
    assert info.value.message == "safety.filter.min_separation: expected a number >= 2 * vehicle.radius (0.54 m), got 0.3"
    with pytest.raises(formation.ScenarioError) as info:
        sc.safety.filter.horizon = 0.5
    assert info.value.message.startswith("safety.filter.horizon: expected a number > min_separation (0.7 m)")
    assert sc.safety.filter.min_separation == 0.7  # a refused edit changes nothing


def test_run_gives_the_numbers_of_formation_sim(sim, work):
    run_sim(sim, PAIR, "--out", work, "--quiet")
    result = formation.run(formation.load_scenario(str(PAIR)))
    assert result.csv("safety.csv").encode() == (work / "safety.csv").read_bytes()
    table = read_csv_columns(work / "safety.csv")
    for i, (controller, uav) in enumerate(zip(table["controller"], table["uav"])):
        m = result.metrics(controller, int(uav))
        assert repr(m["safety_active_time"]) == table["active_time"][i]
        assert repr(m["safety_max_correction"]) == table["max_correction"][i]
        assert m["safety_infeasible_steps"] == int(table["infeasible_steps"][i])
        assert m["safety_active_time"] > 0
    # min_separation is kept by the filter, and lost without it
    assert min(result.summary["min_separation"]) >= 0.6
    sc = formation.load_scenario(str(PAIR))
    sc.safety.filter.type = "none"
    off = formation.run(sc)
    assert max(off.summary["min_separation"]) < 0.54
    with pytest.raises(KeyError):
        off.csv("safety.csv")
    assert "safety_active_time" not in off.metrics("bsmc", 1)


def test_fly_refuses_the_filter():
    sc = formation.load_scenario(str(PAIR))
    with pytest.raises(ValueError, match=r"^fly: with safety.filter the UAVs of a controller fly together"):
        formation.fly(sc, formation.Controller(sc, "bsmc", uav=1), uav=1)
