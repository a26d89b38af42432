"""The network, coupling and faults keys from Python: read with their defaults filled in, edited
like any key through the same loader (its checks, its echo), a bad value raising ScenarioError
with the key; the library's LinkModel, BurstChannel and CouplingParams from their field tables."""
import math

import numpy as np
import pytest

import formation
from conftest import SOURCE_DIR

NET = SOURCE_DIR / "tests" / "cli" / "network" / "network_keys.yaml"

BASE = """name: plain
duration: 2.0
dt: 0.01
settle_time: 0.5
controllers: [bsmc]
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[-1, 0, 0], [1, 0, 0], [0, 1, 0]]
  initial_positions: [[-1, 0, 2], [1, 0, 2], [0, 1, 2]]
"""


def test_keys_read_as_the_file_gives_them_and_defaults_filled_in():
    sc = formation.load_scenario(str(NET))
    assert sc.network.leader.rate == 40.0
    assert sc.network.leader.burst.p_leave == 0.2
    assert list(sc.network.leader.origin) == [1.0, 2.0, 3.0]
    assert "loss" not in sc.keys("network.leader")  # burst instead
    assert sc.network.neighbours.loss == 0.1
    assert sc.network.neighbours.range == math.inf  # .inf: no limit
    assert "origin" not in sc.keys("network.neighbours")
    assert sc.network.prediction == "extrapolate"
    assert sc["formation.coupling.max_velocity_correction"] == 0.75
    assert sc["formation.coupling.graph"] == {"edges": [[1, 2], [3, 2]]}  # 1-based, as in the file
    assert sc.formation.on_loss == "close_ranks"
    assert sc["faults.1"] == {"uav": 1, "at": 1.0, "type": "rotor", "rotor": 3, "efficiency": 0.6}
    plain = formation.scenario_from_yaml(BASE)
    assert "network" not in plain and "faults" not in plain and "formation.coupling" not in plain
    assert "formation.on_loss" not in plain


def test_edits_go_through_the_loader_and_reach_the_echo():
    sc = formation.scenario_from_yaml(BASE)
    sc.network = {"leader": {"rate": 10}}
    assert sc.network.leader.latency == 0.0 and sc.network.leader.range == math.inf  # LinkModel's defaults
    assert sc.network.prediction == "hold"
    sc.network.leader.latency = 0.1
    sc.network.leader.range = 50.0
    assert "network:\n  leader:\n    rate: 10.0\n    latency: 0.1\n" in sc.yaml
    assert "    range: 50.0\n" in sc.yaml
    sc.network.leader.range = math.inf
    assert "    range: .inf\n" in sc.yaml
    sc["formation.coupling"] = {"gain": 0.5, "graph": {"nearest": 1}}
    assert sc["formation.coupling.graph"] == {"nearest": 1, "by": "offsets"}
    sc.formation.coupling.graph = "ring"
    assert "    graph: ring\n" in sc.yaml
    sc.faults = [{"uav": 3, "at": 0.5, "type": "lost"}]
    sc.formation.on_loss = "close_ranks"
    assert "faults:\n  - {uav: 3, at: 0.5, type: lost}\n" in sc.yaml
    assert "  on_loss: close_ranks\n" in sc.yaml
    again = formation.scenario_from_yaml(sc.yaml)  # the echo reloads to itself
    assert again.yaml == sc.yaml
    del sc.formation.on_loss  # first: close_ranks with no UAV lost would be a warning
    del sc.faults
    del sc.formation.coupling
    del sc.network
    assert sc.yaml == formation.scenario_from_yaml(BASE).yaml  # back to the plain echo, byte for byte


def test_a_bad_value_raises_with_its_key_and_changes_nothing():
    sc = formation.load_scenario(str(NET))
    before = sc.yaml
    cases = [
        ("network.neighbours.loss", 1.5, "network.neighbours.loss: expected a number in [0, 1], got 1.5"),
        ("network.leader.rate", 0, "network.leader.rate: expected a number > 0, got 0"),
        ("network.leader.loss", 0.1,
         "network.leader: give loss (independent losses) or burst (a Gilbert-Elliott channel), not both"),
        ("network.neighbours.origin", [0, 0, 0], "unknown key 'network.neighbours.origin'"),
        ("formation.coupling.graph", {"edges": [[1, 4]]},
         "formation.coupling.graph.edges[0][1]: expected an integer from 1 to 3 (a UAV of formation.offsets), got 4"),
        ("formation.coupling.graph", {"nearest": 3},
         "formation.coupling.graph.nearest: expected an integer from 1 to 2 (the number of UAVs - 1), got 3"),
        ("formation.coupling.gain", -1, "formation.coupling.gain: expected a number >= 0, got -1"),
        ("faults.0.at", 2.0, "faults[0].at: expected a time in [0, duration) = [0, 2.0) s, got 2.0"),
        ("faults.2.uav", 4, "faults[2].uav: expected an integer from 1 to 3 (a UAV of formation.offsets), got 4"),
        ("faults.1.rotor", 5, "faults[1].rotor: expected an integer from 1 to 4, got 5"),
        ("formation.on_loss", "reform", "formation.on_loss: unknown value 'reform'"),
    ]
    for key, value, message in cases:
        with pytest.raises(formation.ScenarioError) as info:
            sc[key] = value
        assert info.value.key == key
        assert info.value.message.startswith(message), (key, info.value.message)
    with pytest.raises(formation.ScenarioError) as info:
        del sc.plant.rotors  # the rotor fault needs them
    assert info.value.message.startswith("faults[1].type: a rotor fault needs plant.rotors")
    assert sc.yaml == before


def test_library_structs_from_the_field_tables():
    link = formation.LinkModel(rate=20.0, latency=0.02)
    assert (link.rate, link.latency, link.jitter, link.loss) == (20.0, 0.02, 0.0, 0.0)
    assert link.range == math.inf and not link.has_burst
    assert isinstance(link.origin, np.ndarray) and list(link.origin) == [0.0, 0.0, 0.0]
    assert "[Hz] (default 50)" in formation.LinkModel.rate.__doc__
    assert formation.LinkModel._fields == ("rate", "latency", "jitter", "loss", "range", "origin", "has_burst", "burst")
    link.validate(0.01)
    link.rate = 0.0
    with pytest.raises(ValueError, match=r"^network\.neighbours\.rate: expected a number > 0 \(Hz\), got 0"):
        link.validate(0.01, "network.neighbours")
    link.rate, link.latency = 100.0, 1000.0  # more than 65536 messages in flight
    with pytest.raises(ValueError, match=r"^network\.leader\.rate: expected a rate whose messages in flight"):
        link.validate(0.01)
    burst = formation.BurstChannel(p_enter=0.1, p_leave=0.3, loss=1.0)
    assert burst.stationary_loss() == pytest.approx(0.25)
    assert formation.BurstChannel._fields == ("p_enter", "p_leave", "loss")
    coupling = formation.CouplingParams(gain=0.5)
    assert coupling.velocity_gain == 0.0 and coupling.max_correction == math.inf
    coupling.validate()
    coupling.max_correction = 0.0
    with pytest.raises(ValueError, match=r"^formation\.coupling\.max_correction: expected a number > 0"):
        coupling.validate()
