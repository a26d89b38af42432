"""formation.rotorpy: our controllers as RotorPy controllers and RotorPy's as formation.fly
controllers. The adapters take RotorPy's dicts as they are, so most tests use stand-ins written
here with RotorPy's interface (quad_params, state with q = [i, j, k, w], flat_output, the
control dict, a cmd_ctbm rigid body); the tests that need RotorPy itself (its Multirotor,
SE3Control, the example) skip with a message unless it can be imported (FORMATION_ROTORPY=<checkout>
or PYTHONPATH)."""
import math
import os
import subprocess
import sys
import warnings

import numpy as np
import pytest

import formation
import formation.rotorpy as frp
from conftest import SOURCE_DIR

D = 0.17 / math.sqrt(2)
# The numbers of RotorPy's Hummingbird (rotorpy/vehicles/hummingbird_params.py), the keys the
# adapters read.
HUMMINGBIRD = {
    "mass": 0.5, "Ixx": 3.65e-3, "Iyy": 3.68e-3, "Izz": 7.03e-3, "Ixy": 0.0, "Iyz": 0.0, "Ixz": 0.0,
    "num_rotors": 4,
    "rotor_pos": {"r1": np.array([D, D, 0]), "r2": np.array([D, -D, 0]), "r3": np.array([-D, -D, 0]),
                  "r4": np.array([-D, D, 0])},
    "rotor_directions": np.array([1, -1, 1, -1]),
    "k_eta": 5.57e-06, "k_m": 1.36e-07, "tau_m": 0.005, "rotor_speed_min": 0, "rotor_speed_max": 1500,
}
HOVER_SPEED = math.sqrt(0.5 * 9.81 / 4 / 5.57e-06)


def quat_xyzw(phi=0.0, theta=0.0, psi=0.0):
    """Rz(psi) Ry(theta) Rx(phi) as [i, j, k, w], written out (not through the module)."""
    cr, sr, cp, sp, cy, sy = (math.cos(phi / 2), math.sin(phi / 2), math.cos(theta / 2), math.sin(theta / 2),
                              math.cos(psi / 2), math.sin(psi / 2))
    return np.array([sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy,
                     cr * cp * cy + sr * sp * sy])


def rotation(q):
    """Body-to-world rotation matrix of [i, j, k, w]."""
    x, y, z, w = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def hover_state(x=(0.0, 0.0, 2.0), q=(0.0, 0.0, 0.0, 1.0), v=(0.0, 0.0, 0.0), w=(0.0, 0.0, 0.0)):
    return {"x": np.array(x, dtype=float), "v": np.array(v, dtype=float), "q": np.array(q, dtype=float),
            "w": np.array(w, dtype=float), "wind": np.zeros(3), "rotor_speeds": np.full(4, HOVER_SPEED)}


def flat(x=(0.0, 0.0, 2.0), yaw=0.0):
    return {"x": np.array(x, dtype=float), "x_dot": np.zeros(3), "x_ddot": np.zeros(3), "x_dddot": np.zeros(3),
            "x_ddddot": np.zeros(3), "yaw": yaw, "yaw_dot": 0.0}


class RigidBody:
    """A stand-in for RotorPy's Multirotor with control_abstraction='cmd_ctbm': thrust along
    body z, body moments through Euler's equations, q = [i, j, k, w]; a constant wind force;
    semi-implicit Euler at the sim rate."""

    def __init__(self, qp, force=(0.0, 0.0, 0.0)):
        self.m = qp["mass"]
        self.J = np.array([qp["Ixx"], qp["Iyy"], qp["Izz"]])
        self.force = np.array(force)

    def step(self, s, control, dt):
        R = rotation(s["q"])
        a = (R @ [0, 0, control["cmd_thrust"]] + self.force) / self.m - [0, 0, 9.81]
        w = s["w"]
        wdot = (control["cmd_moment"] - np.cross(w, self.J * w)) / self.J
        v = s["v"] + dt * a
        w = w + dt * wdot
        x, y, z, qw = s["q"]
        dq = 0.5 * np.array([qw * w[0] + y * w[2] - z * w[1], qw * w[1] + z * w[0] - x * w[2],
                             qw * w[2] + x * w[1] - y * w[0], -x * w[0] - y * w[1] - z * w[2]])
        q = s["q"] + dt * dq
        return dict(s, x=s["x"] + dt * v, v=v, w=w, q=q / np.linalg.norm(q))


# ---- our controller as a RotorPy controller ------------------------------------------------------

def test_the_nominal_model_from_quad_params():
    text = frp.controller_scenario_yaml(HUMMINGBIRD, "rbf_bsmc_robust", position_rate=100, sim_rate=500)
    sc = formation.scenario_from_yaml(text)
    assert sc["vehicle.mass"] == 0.5 and list(sc["vehicle.inertia"]) == [3.65e-3, 3.68e-3, 7.03e-3]
    assert sc["vehicle.arm_length"] == pytest.approx(0.17, rel=1e-12)
    assert sc["vehicle.max_tilt"] == pytest.approx(math.pi / 4, rel=1e-15)
    assert sc["plant.rotors.configuration"] == "x"
    assert sc["plant.rotors.thrust_coefficient"] == 5.57e-06 and sc["plant.rotors.torque_coefficient"] == 1.36e-07
    assert sc["plant.rotors.max_speed"] == 1500 and sc["plant.rotors.time_constant"] == 0.005
    assert sc["dt"] == 0.01 and sc["attitude_substeps"] == 5 and sc["gains.attitude.design"] == "robust"
    c = frp.Controller(HUMMINGBIRD, "rbf_bsmc_robust", position_rate=100, sim_rate=500)
    assert c.h == pytest.approx(0.002) and c.formation.attitude_substeps == 5
    plus = dict(HUMMINGBIRD, rotor_pos={"a": [0.2, 0, 0], "b": [0, 0.2, 0], "c": [-0.2, 0, 0], "d": [0, -0.2, 0]})
    assert formation.scenario_from_yaml(frp.controller_scenario_yaml(plus, "bsmc"))["plant.rotors.configuration"] == "plus"
    with pytest.raises(ValueError, match="one distance"):
        frp.controller_scenario_yaml(dict(plus, rotor_pos={"a": [0.2, 0, 0], "b": [0, 0.3, 0], "c": [-0.2, 0, 0],
                                                           "d": [0, -0.2, 0]}), "bsmc")
    with pytest.raises(ValueError, match="whole multiple"):
        frp.Controller(HUMMINGBIRD, "bsmc", position_rate=100, sim_rate=250)
    with pytest.raises(ValueError, match="unknown controller"):
        frp.Controller(HUMMINGBIRD, "pid")
    low = frp.controller_scenario_yaml(dict(HUMMINGBIRD, rotor_speed_min=100), "bsmc")
    assert formation.scenario_from_yaml(low)["plant.thrust_limits"][0] == pytest.approx(4 * 5.57e-06 * 100 ** 2)
    tuned = frp.Controller(HUMMINGBIRD, "bsmc", keys={"gains.attitude.design": "paper"})
    assert tuned.scenario["gains.attitude.design"] == "paper"


@pytest.mark.parametrize("name", ["bsmc", "rbf_bsmc_robust"])  # (rbf_bsmc starts from random weights)
def test_at_rest_on_the_reference_it_commands_hover(name):
    c = frp.Controller(HUMMINGBIRD, name, position_rate=100, sim_rate=100)
    out = c.update(0.0, hover_state(), flat())
    assert {"cmd_thrust", "cmd_moment", "cmd_motor_speeds", "cmd_motor_thrusts", "cmd_q", "cmd_w", "cmd_v",
            "cmd_acc"} <= set(out)
    assert out["cmd_thrust"] == pytest.approx(0.5 * 9.81, rel=1e-12)
    assert np.abs(out["cmd_moment"]).max() < 1e-12
    assert np.allclose(out["cmd_motor_speeds"], HOVER_SPEED, rtol=1e-9)
    assert np.allclose(out["cmd_motor_thrusts"], 0.5 * 9.81 / 4, rtol=1e-12)
    assert np.allclose(out["cmd_q"], [0, 0, 0, 1]) and np.allclose(out["cmd_acc"], [0, 0, 9.81])


def test_the_state_conversions():
    c = frp.Controller(HUMMINGBIRD, "bsmc")
    phi, theta, psi = 0.2, -0.3, 1.1
    w = np.array([0.4, -0.2, 0.7])
    m = c.measured(hover_state(q=quat_xyzw(phi, theta, psi), w=w))
    assert np.allclose(m["euler"], [phi, theta, psi], atol=1e-12)
    # ZYX kinematics written out: [phi', theta', psi'] from the body rates.
    sp, cp, tt, ct = math.sin(phi), math.cos(phi), math.tan(theta), math.cos(theta)
    want = [w[0] + sp * tt * w[1] + cp * tt * w[2], cp * w[1] - sp * w[2], (sp * w[1] + cp * w[2]) / ct]
    assert np.allclose(m["euler_rate"], want, atol=1e-12)
    r = c.reference({"x": [1, 2, 3], "x_dot": [0.1, 0, 0], "x_ddot": [0, 0.2, 0], "yaw": 0.5, "yaw_dot": 0.1})
    assert r["yaw_acceleration"] == 0 and list(r["acceleration"]) == [0, 0.2, 0] and r["yaw_rate"] == 0.1
    # the reverse: formation's measured state as RotorPy's
    back = frp.FromRotorPy(StandInPD(HUMMINGBIRD), HUMMINGBIRD)
    q = formation.quaternion_from_euler([phi, theta, psi])
    rates = formation.euler_rates_from_body_rates([phi, theta, psi], w)
    s = back.state({"position": [1, 2, 3], "velocity": [0, 0, 1], "euler": [phi, theta, psi], "euler_rate": rates})
    assert np.allclose(s["q"], quat_xyzw(phi, theta, psi), atol=1e-12) and np.allclose(s["w"], w, atol=1e-12)
    assert np.allclose(s["q"], [q[1], q[2], q[3], q[0]])
    assert np.allclose(s["rotor_speeds"], HOVER_SPEED)
    f = back.flat_output({"position": [1, 2, 3], "velocity": [0, 1, 0], "acceleration": [0, 0, 1], "yaw": 0.3,
                          "yaw_rate": 0.2, "yaw_acceleration": 0.1})
    assert f["yaw_dot"] == 0.2 and f["yaw_ddot"] == 0.1 and not f["x_dddot"].any()


def test_position_loop_at_position_rate_attitude_loop_every_call():
    c = frp.Controller(HUMMINGBIRD, "bsmc", position_rate=100, sim_rate=500)
    body = RigidBody(HUMMINGBIRD)
    s = hover_state(x=(0.3, 0, 2))
    setpoints, moments = [], []
    for k in range(10):
        out = c.update(k * 0.002, s, flat())
        setpoints.append(c.formation.setpoint["theta"])
        moments.append(out["cmd_moment"][1])
        s = body.step(s, out, 0.002)
    assert setpoints[0] == setpoints[4] != setpoints[5] == setpoints[9]  # every 5th call
    assert len(set(moments)) == 10  # the attitude loop at every call
    with pytest.raises(ValueError, match="sim_rate"):
        c.update(10 * 0.002 + 0.01, s, flat())  # a call 10 ms later, not 2 ms


def test_our_controller_flies_a_cmd_ctbm_rigid_body_in_wind():
    """rbf_bsmc_robust on the stand-in (RotorPy's conventions) at 500 Hz, 0.5 m from the point,
    yawed 0.3 rad from the reference's 1.0, with a 0.6 N wind force: on the point within 1 cm and
    the yaw within 10 mrad after 6 s (the estimate learns the force)."""
    c = frp.Controller(HUMMINGBIRD, "rbf_bsmc_robust", position_rate=100, sim_rate=500)
    body = RigidBody(HUMMINGBIRD, force=(0.6, -0.3, 0.0))
    s = hover_state(x=(0.5, -0.3, 1.8), q=quat_xyzw(psi=0.7))
    target = flat(x=(0, 0, 2), yaw=1.0)
    for k in range(3000):
        s = body.step(s, c.update(k * 0.002, s, target), 0.002)
    assert np.linalg.norm(s["x"] - target["x"]) < 0.01
    assert abs(c.measured(s)["euler"][2] - 1.0) < 0.01
    assert np.allclose(c.formation.disturbance_estimate, [0.6, -0.3, 0.0], atol=0.1)


# ---- a RotorPy controller as a formation.fly controller -------------------------------------------

class StandInPD:
    """A controller with RotorPy's interface (SE3Control's form: F_des from a PD on position,
    thrust along the body z axis of q = [i, j, k, w], an attitude PD on the rotation error)."""

    def __init__(self, qp):
        self.m = qp["mass"]
        self.J = np.diag([qp["Ixx"], qp["Iyy"], qp["Izz"]])

    def update(self, t, state, flat_output):
        F = self.m * (-6.5 * (state["x"] - flat_output["x"]) - 4.0 * (state["v"] - flat_output["x_dot"])
                      + flat_output["x_ddot"] + [0, 0, 9.81])
        R = rotation(state["q"])
        b3 = F / np.linalg.norm(F)
        c1 = np.array([math.cos(flat_output["yaw"]), math.sin(flat_output["yaw"]), 0])
        b2 = np.cross(b3, c1) / np.linalg.norm(np.cross(b3, c1))
        Rd = np.stack([np.cross(b2, b3), b2, b3]).T
        S = 0.5 * (Rd.T @ R - R.T @ Rd)
        err = np.array([-S[1, 2], S[0, 2], -S[0, 1]])
        w = state["w"]
        moment = self.J @ (-200 * err - 25 * (w - [0, 0, flat_output["yaw_dot"]])) + np.cross(w, self.J @ w)
        return {"cmd_thrust": float(F @ (R @ [0, 0, 1])), "cmd_moment": moment}


def hover_scenario(rel, position=(0.0, 0.0, 5.0), start=(0.4, -0.3, 4.6)):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", formation.ScenarioWarning)
        sc = formation.load_scenario(SOURCE_DIR / rel)
    sc["leader"] = {"type": "hover", "position": list(position), "yaw": 0.5}
    sc["formation"] = {"offsets": [[0, 0, 0]], "initial_positions": [list(start)]}
    sc["wind"] = []
    sc["duration"] = 6.0
    return sc


@pytest.mark.parametrize("rel", ["config/scenario1.yaml", "config/physical/scenario1.yaml"])
def test_a_rotorpy_style_controller_flies_our_vehicle(rel):
    """The stand-in through FromRotorPy, every substep: on eq. 2 (Euler angles only) and on the
    rigid body with rotors (quaternion and body rates given): at the point within 1 cm, at the
    reference yaw, after 4 s."""
    sc = hover_scenario(rel)
    qp = dict(HUMMINGBIRD, mass=sc["vehicle.mass"], Ixx=sc["vehicle.inertia"][0], Iyy=sc["vehicle.inertia"][1],
              Izz=sc["vehicle.inertia"][2])
    if "plant.mass" in sc and sc["plant.mass"]:
        qp["mass"] = sc["plant.mass"]
    tr = formation.fly(sc, frp.FromRotorPy(StandInPD(qp), qp))
    settled = tr["t"] >= 4.0
    assert tr["norm"][settled].max() < 0.01, tr["norm"][settled].max()
    assert np.abs(tr["psi"][settled] - 0.5).max() < 0.01
    assert tr["norm"][0] > 0.5


def test_from_rotorpy_flies_motor_speeds_when_no_thrust_is_given():
    class Speeds:
        def update(self, t, state, flat_output):
            return {"cmd_motor_speeds": np.full(4, HOVER_SPEED) * [1.0, 1.01, 1.0, 1.01]}

    thrust, moment = frp.FromRotorPy(Speeds(), HUMMINGBIRD)(0.0, formation.Vehicle(hover_scenario(
        "config/scenario1.yaml")).measured, {"position": [0, 0, 5], "velocity": [0, 0, 0], "acceleration": [0, 0, 0],
                                             "yaw": 0, "yaw_rate": 0})
    f = 5.57e-06 * HOVER_SPEED ** 2 * np.array([1.0, 1.01 ** 2, 1.0, 1.01 ** 2])
    assert thrust == pytest.approx(f.sum(), rel=1e-12)
    # rotors 2 and 4 (spin -1) faster: a negative yaw moment, no roll or pitch (they are opposite)
    assert moment[2] == pytest.approx(-(1.36e-07 / 5.57e-06) * (f[1] + f[3] - f[0] - f[2]), rel=1e-9)
    assert abs(moment[0]) < 1e-12 and abs(moment[1]) < 1e-12
    with pytest.raises(TypeError, match="RotorPy controller"):
        frp.FromRotorPy(object(), HUMMINGBIRD)


def test_import_rotorpy_says_how_to_point_at_it(tmp_path, monkeypatch):
    monkeypatch.setenv("FORMATION_ROTORPY", str(tmp_path))
    with pytest.raises(ImportError, match="holds no rotorpy/"):
        frp.import_rotorpy()
    monkeypatch.delenv("FORMATION_ROTORPY")
    if "rotorpy" in sys.modules or _rotorpy_importable():
        pytest.skip("RotorPy is importable here: the message of a missing RotorPy is not reachable")
    with pytest.raises(ImportError, match="FORMATION_ROTORPY"):
        frp.import_rotorpy()
    with pytest.raises(ImportError, match="FORMATION_ROTORPY"):
        frp.FromRotorPy(StandInPD(HUMMINGBIRD))  # quad_params None: RotorPy's Hummingbird


def _rotorpy_importable():
    try:
        import importlib.util  # noqa: PLC0415

        return importlib.util.find_spec("rotorpy") is not None
    except (ImportError, ValueError):
        return False


# ---- with RotorPy itself -------------------------------------------------------------------------

@pytest.fixture(scope="module")
def rotorpy():
    try:
        return frp.import_rotorpy()
    except ImportError as e:
        pytest.skip("RotorPy is not importable (%s); FORMATION_ROTORPY=<checkout> runs these tests" % e)


def test_with_rotorpy_our_controller_flies_its_multirotor(rotorpy):
    """rbf_bsmc_robust on RotorPy's Multirotor (Hummingbird, aerodynamics on, cmd_ctbm) at 500 Hz
    in a 3 m/s wind, from 0.3 m off the point: within 2 cm after 3 s."""
    from rotorpy.vehicles.multirotor import Multirotor

    qp = frp.hummingbird_params()
    c = frp.Controller(qp, "rbf_bsmc_robust", position_rate=100, sim_rate=500)
    vehicle = Multirotor(qp, control_abstraction="cmd_ctbm")
    s = hover_state(x=(0.3, -0.2, 1.8))
    s["rotor_speeds"] = np.full(4, math.sqrt(qp["mass"] * 9.81 / 4 / qp["k_eta"]))
    target = flat(x=(0, 0, 2))
    for k in range(2000):
        s["wind"] = np.array([3.0, 0.0, 0.0])
        s = vehicle.step(s, c.update(k * 0.002, s, target), 0.002)
    assert np.linalg.norm(s["x"] - target["x"]) < 0.02


def test_with_rotorpy_its_se3_flies_our_vehicle(rotorpy):
    from rotorpy.controllers.quadrotor_control import SE3Control

    sc = hover_scenario("config/scenario1.yaml")
    qp = dict(frp.hummingbird_params(), mass=sc["vehicle.mass"], Ixx=sc["vehicle.inertia"][0],
              Iyy=sc["vehicle.inertia"][1], Izz=sc["vehicle.inertia"][2])
    tr = formation.fly(sc, frp.FromRotorPy(SE3Control(qp), qp))
    assert tr["norm"][tr["t"] >= 4.0].max() < 0.01


def test_with_rotorpy_the_example_runs(rotorpy):
    try:
        import rotorpy.wind.dryden_winds  # noqa: F401  (needs torch)
    except ImportError as e:
        pytest.skip("RotorPy's DrydenGust cannot be imported (%s)" % e)
    p = subprocess.run([sys.executable, str(SOURCE_DIR / "examples" / "python" / "rotorpy_compare.py"), "--duration", "3"],
                       capture_output=True, text=True, env=dict(os.environ), timeout=600)
    assert p.returncode == 0, p.stderr
    lines = p.stdout.splitlines()
    assert lines[-2].startswith("rbf_bsmc_robust") and lines[-1].startswith("SE3Control")
    assert all(line.split()[-1] == "TIMEOUT" for line in lines[-2:])  # flown to the end


# ---- quad_params, t and sim_rate checked -----------------------------------------------------------

@pytest.mark.parametrize("key", ["mass", "Ixx", "Iyy", "Izz", "Ixy", "Ixz", "Iyz", "k_eta", "k_m", "rotor_speed_min",
                                 "rotor_speed_max", "tau_m"])
def test_a_quad_param_that_is_not_finite_is_refused_naming_it(key):
    """NaN passes every check written as a comparison (rotor_speed_min > 0, |Ixy| > 0): refused."""
    for bad in (float("nan"), float("inf")):
        qp = dict(HUMMINGBIRD, **{key: bad})
        with pytest.raises(ValueError, match=r"quad_params\['%s'\] must be a finite number" % key):
            frp.Controller(qp, "bsmc", position_rate=100, sim_rate=500)


def test_a_rotor_position_that_is_not_finite_is_refused():
    qp = dict(HUMMINGBIRD, rotor_pos=dict(HUMMINGBIRD["rotor_pos"], r1=np.array([np.nan, D, 0])))
    with pytest.raises(ValueError, match=r"rotor_pos'\] must hold 4 positions of 3 finite numbers"):
        frp.Controller(qp, "bsmc", position_rate=100, sim_rate=500)


def test_update_at_a_time_that_is_not_finite_is_refused():
    c = frp.Controller(HUMMINGBIRD, "bsmc", position_rate=100, sim_rate=500)
    c.update(0.0, hover_state(), flat())
    for t in (float("nan"), float("inf")):
        with pytest.raises(ValueError, match="expected a finite time"):
            c.update(t, hover_state(), flat())
    c.update(0.002, hover_state(), flat())  # the controller still flies at its rate


@pytest.mark.parametrize("rate", [100, 500, 1000])
def test_sim_rate_none_is_inferred_from_the_first_two_calls(rate):
    """sim_rate None: the spacing of the first two calls gives the rate; from the second call on the
    commands are those of a controller built with that sim_rate (the first call replayed on it)."""
    told = frp.Controller(HUMMINGBIRD, "rbf_bsmc_robust", position_rate=100, sim_rate=rate)
    inferred = frp.Controller(HUMMINGBIRD, "rbf_bsmc_robust", position_rate=100)
    assert inferred.sim_rate_inferred and inferred.sim_rate == 100
    body = RigidBody(HUMMINGBIRD, force=(0.3, 0.0, 0.0))
    s = hover_state(x=(0.3, -0.2, 1.8))
    h = 1.0 / rate
    for k in range(3 * rate // 100 * 5):
        want = told.update(k * h, s, flat())
        got = inferred.update(k * h, s, flat())
        if k >= 1:
            assert got["cmd_thrust"] == want["cmd_thrust"] and np.array_equal(got["cmd_moment"], want["cmd_moment"]), k
        s = body.step(s, want, h)
    assert not inferred.sim_rate_inferred and inferred.sim_rate == rate and inferred.h == told.h
    with pytest.raises(ValueError, match="sim_rate"):
        inferred.update(100.0, s, flat())  # the rate, once inferred, is held as a given one


def test_an_inferred_rate_that_is_not_a_whole_multiple_is_refused():
    c = frp.Controller(HUMMINGBIRD, "bsmc", position_rate=100)
    c.update(0.0, hover_state(), flat())
    with pytest.raises(ValueError, match="whole multiple of position_rate"):
        c.update(0.003, hover_state(), flat())  # 333 Hz
    c = frp.Controller(HUMMINGBIRD, "bsmc", position_rate=100)
    c.update(1.0, hover_state(), flat())
    with pytest.raises(ValueError, match="whole multiple of position_rate"):
        c.update(0.998, hover_state(), flat())  # backwards
