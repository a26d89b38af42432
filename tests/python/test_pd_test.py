"""A test build's controller pd_test (tests/controllers/formation_test_controllers.hpp: a plain PD
law U = a_d - kp e - kd e_dot, kp = c2 (lambda + gamma), kd = lambda + gamma + c2) from Python:
the registry's lists end with it, formation.run flies it from a scenario beside bsmc, and a step
loop of its UavModel holds the steady state a PD law leaves under a constant disturbance."""
import warnings

import numpy as np
import pytest

import formation
from conftest import SOURCE_DIR

LIBRARY = ["rbf_bsmc", "bsmc", "smc", "mpc", "rbf_bsmc_robust", "bsmc_dob"]

pytestmark = pytest.mark.skipif("pd_test" not in formation.test_controllers(),
                                reason="a build without FORMATION_TEST_CONTROLLERS")


def test_the_registry_lists_it_last_outside_the_default_set():
    assert formation.test_controllers() == ["pd_test"]
    assert formation.known_controllers() == LIBRARY + ["pd_test"]
    assert "pd_test" not in formation.default_controllers()
    m = formation.UavModel("pd_test")
    assert type(m).__name__ == "UavModelPdTest" and m.controller == "pd_test" and not m.has_estimator
    assert type(m.position).__name__ == "PdTestParams"


def test_run_flies_it_from_a_scenario_within_c1_over_kp_of_bsmc():
    """Scenario 1 (the ideal model: commanded coupling) with controllers [pd_test, bsmc]: both start
    together and bsmc without its estimate is the same linear law plus c1 sg(s), so the difference
    of their errors obeys d_dd + kd d_dot + kp d = c1 sg(s): |d| <= c1 / kp = 0.2 m on each axis,
    reached while s keeps its sign."""
    path = SOURCE_DIR / "config" / "scenario1.yaml"
    text = path.read_text() + "\ncontrollers: [pd_test, bsmc]\n"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", formation.ScenarioWarning)
        sc = formation.scenario_from_yaml(text, file=str(path))
    assert sc.controllers == ["pd_test", "bsmc"]
    result = formation.run(sc, threads=2)
    for u in range(1, sc.uav_count + 1):
        pd, bsmc = result.traces("pd_test", u), result.traces("bsmc", u)
        assert np.array_equal(pd["t"], bsmc["t"])
        d = np.stack([pd[k] - bsmc[k] for k in ("ex", "ey", "ez")])
        assert np.abs(d).max() <= 0.2 + 1e-9
        assert np.abs(d).max() == pytest.approx(0.2, rel=1e-6)
        assert not np.any(pd["dhat_x"]) and not np.any(pd["dhat_y"]) and not np.any(pd["dhat_z"])


def test_a_step_loop_leaves_d_over_kp_under_a_constant_disturbance():
    """xi_dd = U + D exactly (commanded coupling) and U = -kp e - kd e_dot at a hover: a constant D
    leaves e = D / kp (kp = 10 with the paper's position gains)."""
    model = formation.UavModel("pd_test")
    model.plant.attitude_coupling = formation.AttitudeCoupling.commanded
    mass = model.vehicle.mass
    D = np.array([4.0, -3.0, 6.0])  # [m/s^2]
    wind = formation.Wind([formation.WindComponent(type=formation.WindType.constant, amplitude=mass * D)])
    data = formation.UavData(model, formation.QuadrotorState(position=[0.0, 0.0, 5.0]))
    hover = formation.HoverTrajectory(position=[0.0, 0.0, 5.0])
    for k in range(2000):
        ref = formation.follower_reference(hover(k * 0.01), np.zeros(3))
        report = formation.step(model, data, ref, wind, k * 0.01)
        assert report.finite
    assert np.allclose(data.state.position - [0, 0, 5], D / 10, atol=1e-6), data.state.position
    assert not np.any(data.D_hat) and not np.any(data.s)
