"""The network, coupling and faults from Python: formation.run's network.csv, formation.csv and
metrics as formation_sim writes them, fly flying a leader link as the program does and refusing
coupling and faults."""
import math

import numpy as np
import pytest

import formation
from conftest import SOURCE_DIR, read_csv_columns, run_sim

KEYS = SOURCE_DIR / "tests" / "cli" / "network" / "network_keys.yaml"

ONE_UAV = """name: one_link
duration: 2.0
dt: 0.01
settle_time: 0.5
controllers: [bsmc, smc]
leader: {type: hover, position: [0, 0, 2]}
formation:
  offsets: [[0, 0, 0]]
  initial_positions: [[0.5, 0, 2]]
network:
  leader: {rate: 10, latency: 0.04, jitter: 0.02, loss: 0.3}
  prediction: extrapolate
"""


def same_bits(a, b):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and bool((a.view(np.uint64) == b.view(np.uint64)).all())


def test_run_gives_the_files_and_numbers_of_formation_sim(sim, work):
    run_sim(sim, KEYS, "--out", work, "--quiet")
    result = formation.run(formation.load_scenario(str(KEYS)))
    for name in ("network.csv", "formation.csv", "summary.csv"):
        assert result.csv(name).encode() == (work / name).read_bytes(), name
    net = read_csv_columns(work / "network.csv")
    for i, (controller, uav, link) in enumerate(zip(net["controller"], net["uav"], net["link"])):
        m = result.metrics(controller, int(uav))["leader_link" if link == "leader" else "neighbour_link"]
        assert m["sent"] == int(net["sent"][i]) and m["received"] == int(net["received"][i])
        assert m["lost"] == int(net["lost"][i])
        assert repr(m["mean_age"]) == net["mean_age"][i]
    shape = read_csv_columns(work / "formation.csv")
    m2 = result.metrics("bsmc", 2)
    assert m2["lost_at"] == 1.5 and shape["lost_at"][1] == "1.5"
    assert math.isnan(result.metrics("bsmc", 1)["lost_at"])
    assert repr(result.metrics("bsmc", 1)["shape_rmse"]) == shape["shape_rmse"][0]


def test_without_network_keys_there_is_no_network_csv():
    sc = formation.load_scenario(str(SOURCE_DIR / "tests" / "batch" / "tiny_scenario.yaml"))
    result = formation.run(sc)
    with pytest.raises(KeyError):
        result.csv("network.csv")
    assert "shape_rmse" not in result.metrics(sc.controllers[0], 1)


def test_fly_flies_a_leader_link_as_run_does(work):
    path = work / "one_link.yaml"
    path.write_text(ONE_UAV)
    sc = formation.load_scenario(str(path))
    result = formation.run(sc)
    m = result.metrics("bsmc", 1)["leader_link"]
    assert m["sent"] == 20 and 0 < m["received"] < 20
    for name in sc.controllers:
        got = formation.fly(sc, formation.Controller(sc, name, uav=1), uav=1)
        want = result.traces(name, 1)
        for k in want:
            assert same_bits(got[k], want[k]), "%s: %s differs" % (name, k)


def test_fly_refuses_coupling_and_faults(work):
    path = work / "coupled.yaml"
    path.write_text(ONE_UAV.replace("  initial_positions: [[0.5, 0, 2]]\n",
                                    "  initial_positions: [[0.5, 0, 2]]\n  coupling: {gain: 0.5}\n"))
    sc = formation.load_scenario(str(path))
    with pytest.raises(ValueError, match=r"^fly: with formation.coupling"):
        formation.fly(sc, formation.Controller(sc, "bsmc", uav=1), uav=1)
    path.write_text(ONE_UAV + "faults:\n  - {uav: 1, at: 1.0, type: link_down}\n")
    sc = formation.load_scenario(str(path))
    with pytest.raises(ValueError, match=r"^fly: faults act on a formation"):
        formation.fly(sc, formation.Controller(sc, "bsmc", uav=1), uav=1)
