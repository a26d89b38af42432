"""The library level: the structs' defaults, the formulas, and the paper's loop written in Python."""
import math

import numpy as np
import pytest

import formation
from conftest import SOURCE_DIR


def test_defaults_are_the_papers():
    v = formation.QuadrotorParams()
    assert (v.mass, v.gravity, v.arm_length) == (0.68, 9.81, 0.17)  # Table 1
    assert v.inertia.tolist() == [0.007, 0.007, 0.012]
    g = formation.BsmcPositionGains()
    assert (g.lambda_, g.gamma, g.c1, g.c2, g.epsilon) == (3, 2, 2, 2, 0.05)  # Table 2
    a = formation.AttitudeGains()
    assert (a.lambda_, a.gamma, a.c1, a.c2, a.filter_frequency) == (5, 5, 2, 2, 50)
    r = formation.RbfParams()
    assert (r.neurons, r.a, r.eta, r.beta, r.center_range) == (50, 0.2, 0.2, 0.3, 15)
    assert r.b == pytest.approx(20 * math.sqrt(2), rel=1e-15)
    p = formation.PlantOptions()
    assert p.attitude_coupling == formation.AttitudeCoupling.actual and not p.limit_thrust
    m = formation.UavModel("rbf_bsmc")
    assert m.dt == 0.01 and m.controller == "rbf_bsmc" and m.has_estimator
    assert formation.UavModel("smc").position.k_p == 5
    assert "[kg]" in formation.QuadrotorParams.mass.__doc__
    assert "eq. 6" in formation.BsmcPositionGains.lambda_.__doc__


def test_keyword_construction_and_repr():
    v = formation.QuadrotorParams(mass=1.0, inertia=[0.01, 0.01, 0.02])
    assert v.mass == 1.0 and v.inertia.tolist() == [0.01, 0.01, 0.02]
    assert "mass=1.0" in repr(v)
    assert formation.PlantOptions(attitude_coupling=formation.AttitudeCoupling.commanded).to_dict()["attitude_coupling"] \
        == formation.AttitudeCoupling.commanded
    with pytest.raises(AttributeError):
        formation.QuadrotorParams(masss=1.0)
    with pytest.raises(ValueError):
        formation.UavModel("pid")


def test_follower_reference_is_eq3():
    leader = formation.SpiralTrajectory()  # centre [0, 0, 5], r = 5, period 20 s
    s = leader(5.0)  # a quarter turn: at (0, 5, 7.5), heading pi/2
    assert np.allclose(s.position, [0, 5, 7.5], atol=1e-12) and s.yaw == pytest.approx(math.pi / 2)
    ref = formation.follower_reference(s, np.array([2.0, 0.0, -1.0]))
    # Rot_z(pi/2) [2, 0, -1] = [0, 2, -1]
    assert np.allclose(ref.translation.position, [0, 7, 6.5], atol=1e-12)
    assert ref.yaw == s.yaw and ref.yaw_rate == pytest.approx(2 * math.pi / 20)


def test_converter_inverts_eq18():
    U = np.array([1.5, -2.0, 0.7])
    cmd = formation.convert_to_attitude(1.2, 9.81, U, 0.4)
    assert cmd.status == formation.ConverterStatus.ok
    a = formation.thrust_direction(np.array([cmd.phi, cmd.theta, cmd.psi])) * cmd.thrust / 1.2 - np.array([0, 0, 9.81])
    assert np.allclose(a, U, atol=1e-12)
    assert formation.convert_to_attitude(1.0, 9.81, np.array([0, 0, -9.81]), 0.0).status == \
        formation.ConverterStatus.vertical_singular


def test_wind_components():
    w = formation.Wind([formation.WindComponent(type=formation.WindType.step, start=1.0, amplitude=[1, 2, 3]),
                        formation.WindComponent(type=formation.WindType.sine, amplitude=[1, 0, 0],
                                                angular_frequency=math.pi)])
    assert w(0.5).tolist() == [1.0, 0, 0]
    assert np.allclose(w(2.0), [1, 2, 3], atol=1e-12)


def _fly(model, data, leader, schedule, i, wind, steps, dt, stride):
    """The loop of formation_sim (src/simulation.cpp) in Python: the sample at t is the state before
    the step and the signals applied over [t, t + dt)."""
    rows = []
    for k in range(steps):
        t = k * dt
        ref = formation.follower_reference(leader(t), schedule.offset(i, t))
        position = data.state.position
        e = position - ref.translation.position
        before = (position, data.state.velocity, data.state.euler)
        report = formation.step(model, data, ref, wind, t)
        assert report.finite
        if k % stride == 0:
            dhat = model.vehicle.mass * data.D_hat if model.has_estimator else np.zeros(3)
            rows.append(np.concatenate([[t], e, wind(t), dhat, *before, ref.translation.position, [ref.yaw, data.input.thrust],
                                        data.input.torque]))
    return np.array(rows)


@pytest.mark.parametrize("controller,variant", [("rbf_bsmc", "file"), ("mpc", "file"), ("rbf_bsmc", "schedule")])
def test_python_loop_reproduces_formation_sim_on_scenario1(controller, variant):
    sc = formation.load_scenario(str(SOURCE_DIR / "config" / "scenario1.yaml"))
    if variant == "schedule":  # a key the bindings never name: set and validated through the loader
        sc.set("formation.schedule", [{"start": 6.0, "transition": 3.0, "offsets": [[0, 2, 0], [-2, 0, 0], [0, -2, 0]]}])
        assert sc.formation_schedule().offset(0, 7.0).moving
    result = formation.run(sc, controllers=[controller])
    model, leader, wind = sc.uav_model(controller), sc.leader_trajectory(), sc.wind_model()
    columns = ["t", "ex", "ey", "ez", "dx", "dy", "dz", "dhat_x", "dhat_y", "dhat_z", "x", "y", "z", "vx", "vy", "vz",
               "phi", "theta", "psi", "x_ref", "y_ref", "z_ref", "psi_ref", "ft", "tau_phi", "tau_theta", "tau_psi"]
    for i in range(sc.uav_count):
        data = model.make_data(sc.initial_state(i), sc.uav_seed(i))
        mine = _fly(model, data, leader, sc.formation_schedule(), i, wind, sc.steps, sc.get("dt"), sc.output_stride)
        theirs = result.traces(controller, i + 1)
        for c, name in enumerate(columns):
            assert np.array_equal(mine[:, c], theirs[name]), (controller, i + 1, name)


def test_bsmc_steady_state_under_constant_wind():
    # eq. 13 without estimate, xi_dd = U + D exactly (commanded coupling): a constant D > c1 per axis
    # leaves e = (D - c1) / (c2 (gamma + lambda)) (bsmc_position.hpp; docs/authors_code.md "What the published figures show").
    model = formation.UavModel("bsmc")
    model.plant.attitude_coupling = formation.AttitudeCoupling.commanded
    mass = model.vehicle.mass
    D = np.array([4.0, -3.0, 6.0])  # [m/s^2]
    wind = formation.Wind([formation.WindComponent(type=formation.WindType.constant, amplitude=mass * D)])
    data = formation.UavData(model, formation.QuadrotorState(position=[0.0, 0.0, 5.0]))
    hover = formation.HoverTrajectory(position=[0.0, 0.0, 5.0])
    for k in range(2000):
        ref = formation.follower_reference(hover(k * 0.01), np.zeros(3))
        formation.step(model, data, ref, wind, k * 0.01)
    g = model.position
    expected = (D - np.sign(D) * g.c1) / (g.c2 * (g.gamma + g.lambda_))
    assert np.allclose(data.state.position - [0, 0, 5], expected, atol=1e-6), data.state.position


def test_python_wind_callable_equals_the_cpp_wind():
    sc = formation.load_scenario(str(SOURCE_DIR / "config" / "scenario1.yaml"))
    model, leader, wind = sc.uav_model("rbf_bsmc"), sc.leader_trajectory(), sc.wind_model()
    a = model.make_data(sc.initial_state(0), sc.uav_seed(0))
    b = a.copy()
    for k in range(700):  # past the first wind step at 5 s
        ref = formation.follower_reference(leader(k * 0.01), sc.offset(0))
        formation.step(model, a, ref, wind, k * 0.01)
        formation.step(model, b, ref, lambda t: wind(t), k * 0.01)
    assert np.array_equal(a.state.position, b.state.position)
    assert np.array_equal(a.weights, b.weights) and a.weights.shape == (50, 3)


def test_step_checks_its_arguments():
    model, other = formation.UavModel("rbf_bsmc"), formation.UavModel("bsmc")
    ref = formation.follower_reference(formation.HoverTrajectory()(0.0), np.zeros(3))
    with pytest.raises(TypeError, match="not a UavData of rbf_bsmc"):
        formation.step(model, other.make_data(), ref, None, 0.0)
    with pytest.raises(TypeError, match="not a UavModel"):
        formation.step("rbf_bsmc", model.make_data(), ref, None, 0.0)
    with pytest.raises(TypeError, match="wind must be"):
        formation.step(model, model.make_data(), ref, 3.0, 0.0)
    data = model.make_data(formation.QuadrotorState(position=[0.0, 0.0, 1.0]))
    kept = data.state.position
    formation.step(model, data, ref, None, 0.0)
    assert kept.tolist() == [0.0, 0.0, 1.0]  # a vector read is a copy: a later step leaves it alone
    with pytest.raises(ValueError):
        data.state.position[0] = 5.0  # read-only: assign the whole vector instead
    data.state.position = [0.0, 0.0, 2.0]
    assert data.state.position.tolist() == [0.0, 0.0, 2.0]


def test_rbf_update_per_stage_from_python():
    assert formation.RbfParams().update == formation.RbfUpdate.per_step
    sc = formation.load_scenario(str(SOURCE_DIR / "config" / "scenario1.yaml"))
    assert sc.gains.rbf.update == "per_step"  # the default, filled in
    assert "update:" not in sc.yaml  # per_step is not echoed: older scenario.yaml files stay as they were
    step = formation.run(sc, controllers=["rbf_bsmc"])
    sc.gains.rbf.update = "per_stage"
    assert sc.gains.rbf.update == "per_stage" and "    update: per_stage\n" in sc.yaml
    assert sc.uav_model("rbf_bsmc").position.rbf.update == formation.RbfUpdate.per_stage
    stage = formation.run(sc, controllers=["rbf_bsmc"])
    same = formation.run(formation.load_scenario(str(SOURCE_DIR / "config" / "scenario1_per_stage.yaml")))
    assert stage.summary["rmse_settled"].tolist() == same.summary["rmse_settled"].tolist()
    # Three updates a step settle closer than one, for every UAV.
    assert all(s < p for s, p in zip(stage.summary["rmse_settled"], step.summary["rmse_settled"]))
    with pytest.raises(formation.ScenarioError) as info:
        sc.gains.rbf.update = "per_substep"
    assert info.value.key == "gains.rbf.update"


def test_scenario_from_yaml_text():
    text = (SOURCE_DIR / "config" / "scenario1.yaml").read_text()
    sc = formation.scenario_from_yaml(text, "inline.yaml")
    assert sc.name == "scenario1" and sc.uav_count == 3 and sc.steps == 2000
    with pytest.raises(formation.ScenarioError) as info:
        formation.scenario_from_yaml(text.replace("dt: 0.01", "dt: zero"), "inline.yaml")
    assert (info.value.file, info.value.line, info.value.column) == ("inline.yaml", 9, 5) and "dt" in info.value.message


def test_attributes_come_from_the_field_tables():
    # Each bound field's docstring is its table's description, unit and the struct's default.
    assert formation.BsmcPositionGains.c1.__doc__ == "switching gain, eq. 13 [m/s^2] (default 2)"
    assert formation.SmcParams.k_s.__doc__ == "switching gain [m/s^2] (default 2)"
    assert formation.MpcParams.tolerance.__doc__ == "QP KKT tolerance (default 1e-09)"
    assert formation.SensorParams.delay.__doc__.endswith("[s] (default 0)")
    assert formation.QuadrotorParams.inertia.__doc__ == "Ix, Iy, Iz [kg m^2] (default [0.007, 0.007, 0.012])"
    # The attributes in the table's order (the scenario keys'; `lambda` is `lambda_`), then
    # those that are no scenario key.
    assert formation.BsmcPositionGains._fields == ("lambda_", "gamma", "c1", "c2", "epsilon")
    assert formation.RotorParams._fields == ("configuration", "thrust_coefficient", "torque_coefficient",
                                             "max_thrust", "time_constant", "arm_length")
    assert formation.RobustRbfParams._fields[-2:] == ("boundary_layer", "delta")
    # The plant's, the ground's and the leaders' tables: a member named otherwise than its key
    # (plant.ground is GroundParams.enabled) keeps its C++ name.
    assert formation.PlantOptions.mass.__doc__ == \
        "true mass when it differs from the vehicle's; 0: the same [kg] (default 0)"
    assert formation.PlantOptions.drag.__doc__.endswith("[N s/m] (default [0, 0, 0])")
    assert formation.PlantOptions.inertia.__doc__ == "true Ix, Iy, Iz; 0: the vehicle's [kg m^2] (default [0, 0, 0])"
    assert formation.GroundParams._fields == ("enabled", "crash_speed")
    assert formation.GroundParams.crash_speed.__doc__ == \
        "a touch-down faster than this is a crash (only with ground: true) [m/s] (default 1)"
    assert formation.GroundParams.enabled.__doc__.endswith("(default False)")
    assert formation.SpiralTrajectory._fields == ("center", "radius", "period", "climb_rate", "phase", "yaw_offset")
    assert formation.SpiralTrajectory.period.__doc__ == "one turn: w = 2 pi / period [s] (default 20)"
    assert formation.SpiralTrajectory.center.__doc__.endswith("[m] (default [0, 0, 5])")
    assert formation.HarmonicTerm._fields == ("amplitude", "angular_frequency", "phase")
    assert formation.HarmonicTerm.angular_frequency.__doc__ == "w [rad/s] (default 0)"
    assert formation.HoverTrajectory._fields == ("position", "yaw")
    assert formation.HoverTrajectory.yaw.__doc__ == "the fixed yaw [rad] (default 0)"
    assert formation.SpiralTrajectory(radius=2.5).radius == 2.5
    # A vector field reads as a read-only copy and is set whole, as every vector attribute.
    s = formation.SensorParams(position_noise=[0.1, 0.2, 0.3])
    assert s.position_noise.tolist() == [0.1, 0.2, 0.3]
    with pytest.raises(ValueError):
        s.position_noise[0] = 1
