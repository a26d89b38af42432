"""The controller apart from the vehicle in Python: formation.Vehicle, formation.Controller and
formation.fly. fly with a formation.Controller equals formation.run bit for bit on every file of
config/ (every controller each file lists, every UAV, divergences and crashes included); the
Python paths of fly and a loop written with Vehicle.step give the same bits; a PID written here
holds a hover on the realistic plant; the registry drives the bindings."""
import copy
import math
import warnings

import numpy as np
import pytest

import formation
from conftest import SOURCE_DIR

def load(rel):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", formation.ScenarioWarning)
        return formation.load_scenario(SOURCE_DIR / rel)


def config_files():
    return sorted(str(p.relative_to(SOURCE_DIR)) for p in (SOURCE_DIR / "config").rglob("*.yaml")
                  if not {"batch", "tune"} & set(p.relative_to(SOURCE_DIR).parts))


def same_bits(a, b):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and bool((a.view(np.uint64) == b.view(np.uint64)).all())


def assert_same_traces(got, want, what, skip=()):
    assert sorted(got) == sorted(want), what
    for k in want:
        if k in skip:
            continue
        assert same_bits(got[k], want[k]), "%s: %s differs (%d vs %d rows)" % (what, k, len(got["t"]), len(want["t"]))


# ---- fly with a formation.Controller is formation.run ---------------------------------------------

@pytest.mark.parametrize("rel", config_files())
def test_fly_equals_run_on_every_config_file(rel):
    sc = load(rel)
    if "\n  downwash:" in sc.yaml:  # plant.downwash: the UAVs fly together, which fly (one UAV) refuses
        with pytest.raises(ValueError, match="plant.downwash"):
            formation.fly(sc, formation.Controller(sc, sc.controllers[0], uav=1), uav=1)
        return
    if "\n  filter:" in sc.yaml:  # safety.filter: the UAVs fly together too (each avoids the others)
        with pytest.raises(ValueError, match="safety.filter"):
            formation.fly(sc, formation.Controller(sc, sc.controllers[0], uav=1), uav=1)
        return
    if "\n  coupling:" in sc.yaml:  # formation.coupling: each UAV's reference depends on the others'
        with pytest.raises(ValueError, match="formation.coupling"):
            formation.fly(sc, formation.Controller(sc, sc.controllers[0], uav=1), uav=1)
        return
    result = formation.run(sc, threads=2)
    for name in sc.controllers:
        for u in range(1, sc.uav_count + 1):
            got = formation.fly(sc, formation.Controller(sc, name, uav=u), uav=u)
            want = result.traces(name, u)
            assert_same_traces(got, want, "%s %s UAV %d" % (rel, name, u))
            assert got["position"].shape == (len(got["t"]), 3)


def test_the_config_files_include_divergences():
    """The equality above covers runs that stop early (physical/scenario1: rbf_bsmc diverges)."""
    sc = load("config/physical/scenario1.yaml")
    result = formation.run(sc, controllers=["rbf_bsmc"], threads=1)
    m = result.metrics("rbf_bsmc", 3)
    assert m["diverged_at"] < 2.0
    got = formation.fly(sc, formation.Controller(sc, "rbf_bsmc", uav=3), uav=3)
    assert len(got["t"]) == m["samples"] < sc.steps // sc.output_stride
    assert got["t"][-1] < m["diverged_at"]


def test_fly_stops_at_a_ground_crash_as_run_does():
    sc = load("config/scenario1.yaml")
    sc["plant.ground"] = True
    sc["plant.ground_crash_speed"] = 0.5
    sc["plant.thrust_limits"] = [0.0, 20.0]
    sc["wind"] = [{"type": "step", "start": 1.0, "amplitude": [0, 0, -30]}]  # pushed down, thrust capped
    result = formation.run(sc, threads=2)
    for name in sc.controllers:
        for u in range(1, sc.uav_count + 1):
            m = result.metrics(name, u)
            assert 1.0 < m["diverged_at"] < 3.0, (name, u)
            got = formation.fly(sc, formation.Controller(sc, name, uav=u), uav=u)
            assert_same_traces(got, result.traces(name, u), "crash %s %d" % (name, u))
            assert len(got["t"]) == m["samples"]


def test_fly_leaves_the_controller_as_the_flight_left_it():
    sc = load("config/scenario1.yaml")
    c = formation.Controller(sc, "rbf_bsmc", uav=2)
    fresh = c.copy()
    first = formation.fly(sc, c, uav=2)
    assert c.setpoint is not None and fresh.setpoint is None
    again = formation.fly(sc, fresh, uav=2)  # the copy taken before: the same flight
    assert_same_traces(again, first, "copy")
    later = formation.fly(sc, c, uav=2)  # the flown one starts with its learnt weights: another flight
    assert not same_bits(later["x"], first["x"])
    assert same_bits(later["x"][:1], first["x"][:1])  # from the same initial state


# ---- the Python paths give the same bits ---------------------------------------------------------

class Proxy:
    """A formation.Controller behind Python methods: fly's object path."""

    def __init__(self, c):
        self.c = c

    def position(self, measured, t, reference):
        return self.c.position(measured, t, reference=reference)

    def attitude(self, measured, t):
        return self.c.attitude(measured, t)

    def set_applied_thrust(self, thrust):
        self.c.set_applied_thrust(thrust)


@pytest.mark.parametrize("rel,name,uav", [("config/scenario1.yaml", "rbf_bsmc", 1),
                                          ("config/realistic/scenario1.yaml", "rbf_bsmc_robust", 2),
                                          ("config/robust/gusts.yaml", "bsmc_dob", 3)])
def test_the_object_path_of_fly_equals_the_native_one(rel, name, uav):
    sc = load(rel)
    want = formation.fly(sc, formation.Controller(sc, name, uav=uav), uav=uav)
    got = formation.fly(sc, Proxy(formation.Controller(sc, name, uav=uav)), uav=uav)
    assert_same_traces(got, want, rel, skip=("dhat_x", "dhat_y", "dhat_z", "dhat"))
    assert not got["dhat"].any()  # a Python controller has no estimate in the traces


def test_the_callable_path_of_fly_equals_the_native_one():
    """Called every substep; position() at each step's first substep, the commanded attitude
    returned third (scenario 1 is the commanded coupling, its thrust unlimited: the realised
    thrust is the command)."""
    sc = load("config/scenario1.yaml")
    assert sc.plant.attitude_coupling == "commanded"
    c = formation.Controller(sc, "bsmc", uav=3)
    calls = {"n": 0, "sp": None}

    def law(t, measured, reference):
        if calls["n"] % c.attitude_substeps == 0:
            calls["sp"] = c.position(measured, t, reference=reference)
        calls["n"] += 1
        thrust, torque = c.attitude(measured, t)
        sp = calls["sp"]
        return thrust, torque, (sp["phi"], sp["theta"], sp["heading"])

    got = formation.fly(sc, law, uav=3)
    want = formation.run(sc, controllers=["bsmc"], threads=1).traces("bsmc", 3)
    assert_same_traces(got, want, "callable")
    assert calls["n"] == sc.steps * sc.get("attitude_substeps")


@pytest.mark.parametrize("rel,name,uav", [("config/scenario1.yaml", "rbf_bsmc", 2),
                                          ("config/realistic/scenario1.yaml", "rbf_bsmc_robust", 1)])
def test_a_python_loop_over_vehicle_step_is_formation_sim(rel, name, uav):
    """The canonical loop written with Vehicle and Controller: per step measured and position(),
    per substep measured, attitude(), step(..., commanded_euler), set_applied_thrust(), gives
    formation_sim's states and thrusts at every output sample (noise, delay, rotors, rigid body)."""
    sc = load(rel)
    want = formation.run(sc, controllers=[name], threads=1).traces(name, uav)
    v = formation.Vehicle(sc, uav=uav)
    c = formation.Controller(sc, name, uav=uav)
    n, stride = v.attitude_substeps, sc.output_stride
    positions, euler, ft, times = [], [], [], []
    for k in range(sc.steps):
        assert v.t == k * sc.dt and v.substep == k * n
        if k % stride == 0:
            positions.append(v.state["position"])
            euler.append(v.state["euler"])
            times.append(v.t)
        sp = c.position(v.measured, v.t)  # its default reference is the scenario's, as the vehicle's
        for j in range(n):
            thrust, torque = c.attitude(v.measured, v.t)
            report = v.step(thrust, torque, commanded_euler=(sp["phi"], sp["theta"], sp["heading"]))
            c.set_applied_thrust(report["thrust"])
            assert report["finite"]
        if k % stride == 0:
            ft.append(report["thrust"])
    assert same_bits(times, want["t"])
    assert same_bits(positions, want["position"])
    assert same_bits(euler, want["euler"])
    assert same_bits(ft, want["ft"])


# ---- the vehicle on its own ----------------------------------------------------------------------

def test_vehicle_hover_thrust_holds_and_zero_thrust_falls():
    sc = load("config/scenario1.yaml")
    sc["wind"] = []
    v = formation.Vehicle(sc, uav=1)
    x0 = v.state["position"]
    assert same_bits(x0, sc.initial_state(0).position)
    m, g = sc.vehicle.mass, sc.vehicle.gravity
    for _ in range(100):
        r = v.step(m * g, [0, 0, 0])
    assert np.allclose(v.state["position"], x0, atol=1e-12) and np.abs(v.state["velocity"]).max() < 1e-12
    assert r["thrust"] == m * g and not r["disturbance"].any()
    fall = formation.Vehicle(sc, uav=1)
    for _ in range(100):  # 1 s at h = 0.01 s
        fall.step(0.0, np.zeros(3))
    assert fall.t == pytest.approx(1.0, abs=1e-12)
    assert fall.state["position"][2] == pytest.approx(x0[2] - 0.5 * g, rel=1e-12)  # RK4: exact on t^2
    assert fall.state["velocity"][2] == pytest.approx(-g, rel=1e-12)


def test_vehicle_reference_is_the_scenarios():
    sc = load("config/missions/survey_four.yaml")
    leader, schedule = sc.leader_trajectory(), sc.formation_schedule()
    v = formation.Vehicle(sc, uav=3)
    for _ in range(37):
        v.step(sc.vehicle.mass * sc.vehicle.gravity, [0, 0, 0])
    want = formation.follower_reference(leader(v.t), schedule.offset(2, v.t))
    got = v.reference
    assert same_bits(got["position"], want.translation.position)
    assert same_bits(got["velocity"], want.translation.velocity)
    assert same_bits(got["acceleration"], want.translation.acceleration)
    assert got["yaw"] == want.yaw and got["yaw_rate"] == want.yaw_rate


def test_measured_once_per_substep_and_every_substep_measured():
    sc = load("config/realistic/scenario1.yaml")  # noise and a 10 ms delay
    a, b = formation.Vehicle(sc, uav=1), formation.Vehicle(sc, uav=1)
    thrust = 0.78 * 9.81
    for k in range(12):
        y = a.measured
        assert same_bits(a.measured["position"], y["position"]) and same_bits(a.measured["euler"], y["euler"])
        assert not same_bits(y["euler"], a.state["euler"])  # noise
        a.step(thrust, [0, 0, 0])
        b.step(thrust, [0, 0, 0])  # b is never read: step() measures it
    assert same_bits(a.state["position"], b.state["position"])  # measuring does not touch the truth
    ya, yb = a.measured, b.measured
    for key in ("position", "velocity", "euler", "euler_rate", "quaternion"):
        assert same_bits(ya[key], yb[key]), key
    assert set(a.state) == {"position", "velocity", "euler", "euler_rate", "quaternion", "body_rates"}
    q = a.state["quaternion"]
    assert np.linalg.norm(q) == pytest.approx(1.0, abs=1e-12)
    assert np.allclose(formation.euler_from_quaternion(q), a.state["euler"], atol=1e-12)
    assert set(formation.Vehicle(load("config/scenario1.yaml")).state) == {"position", "velocity", "euler", "euler_rate"}


def test_commanded_coupling_follows_the_commanded_attitude():
    sc = load("config/scenario1.yaml")
    sc["wind"] = []
    assert sc.plant.attitude_coupling == "commanded"
    m, g, theta = sc.vehicle.mass, sc.vehicle.gravity, 0.2
    v = formation.Vehicle(sc, uav=1)
    for _ in range(100):
        v.step(m * g / math.cos(theta), [0, 0, 0], commanded_euler=[0, theta, 0])
    assert v.state["velocity"][0] == pytest.approx(g * math.tan(theta), rel=1e-12)
    assert abs(v.state["velocity"][2]) < 1e-12 and not v.state["euler"].any()
    level = formation.Vehicle(sc, uav=1)
    for _ in range(100):
        level.step(m * g / math.cos(theta), [0, 0, 0])  # None: its own (level) attitude
    assert level.state["velocity"][0] == 0


def test_attitude_conversions():
    e = np.array([0.3, -0.2, 1.1])
    q = formation.quaternion_from_euler(e)
    assert np.allclose(formation.euler_from_quaternion(q), e, atol=1e-14)
    rates = np.array([0.1, -0.4, 0.7])
    w = formation.body_rates_from_euler_rates(e, rates)
    assert np.allclose(formation.euler_rates_from_body_rates(e, w), rates, atol=1e-14)
    e2, r2 = formation.euler_and_rates_from_attitude(2.0 * q, w)  # normalised first
    assert np.allclose(e2, e, atol=1e-14) and np.allclose(r2, rates, atol=1e-13)
    # A pure yaw: q = [cos(psi/2), 0, 0, sin(psi/2)].
    assert np.allclose(formation.quaternion_from_euler([0, 0, 1.0]), [math.cos(0.5), 0, 0, math.sin(0.5)], atol=1e-15)
    with pytest.raises(ValueError):
        formation.euler_from_quaternion([0, 0, 0, 0])


# ---- a Python PID on the realistic plant ---------------------------------------------------------

def test_a_python_pid_holds_a_hover_on_the_realistic_plant():
    """A PID written here (gravity from the nominal 0.68 kg; the true vehicle is 0.78 kg), called
    every substep (500 Hz) on config/realistic/figure8_4ms.yaml's plant and air: rigid body, plus
    rotors with a 12.5 ms lag, drag, noisy sensors 10 ms late, a 4 m/s mean wind with moderate
    Dryden turbulence. Bound: after 5 s of the 30 s hover, the error stays below 0.15 m, its
    mean below 0.06 m (measured: 0.069 m and 0.033 m)."""
    sc = load("config/realistic/figure8_4ms.yaml")
    sc["leader"] = {"type": "hover", "position": [0, 0, 5], "yaw": 0.0}
    sc["formation"] = {"offsets": [[0, 0, 0]], "initial_positions": [[0.5, -0.5, 4.5]]}
    mass, g = sc.vehicle.mass, sc.vehicle.gravity
    inertia = np.array(sc.vehicle.inertia)
    state = {"i": np.zeros(3), "t": None}

    def pid(t, measured, reference):
        e = reference["position"] - measured["position"]
        de = reference["velocity"] - measured["velocity"]
        if state["t"] is not None:
            state["i"] += e * (t - state["t"])
        state["t"] = t
        a = 16.0 * e + 6.4 * de + 8.0 * state["i"] + reference["acceleration"]
        f = mass * (a + [0, 0, g])
        psi = reference["yaw"]
        c, s = math.cos(psi), math.sin(psi)
        fx, fy = c * f[0] + s * f[1], -s * f[0] + c * f[1]  # in the yaw frame
        theta = math.atan2(fx, f[2])
        phi = math.atan2(-fy, math.hypot(fx, f[2]))
        euler, rate = measured["euler"], measured["euler_rate"]
        target = np.array([phi, theta, psi])
        torque = inertia * (225.0 * (target - euler) - 24.0 * rate)
        return float(np.linalg.norm(f)), torque

    tr = formation.fly(sc, pid, uav=1)
    assert len(tr["t"]) == sc.steps // sc.output_stride  # no divergence
    settled = tr["t"] >= 5.0
    err = tr["norm"][settled]
    assert err.max() < 0.15 and err.mean() < 0.06, (err.max(), err.mean())
    assert tr["norm"][0] > 0.8  # it started 0.87 m away
    assert not tr["dhat"].any()


# ---- arguments and errors ------------------------------------------------------------------------

def test_errors():
    sc = load("config/scenario1.yaml")
    with pytest.raises(ValueError, match="unknown controller 'pid'"):
        formation.Controller(sc, "pid")
    with pytest.raises(ValueError, match="expected 1 to 3"):
        formation.Vehicle(sc, uav=0)
    with pytest.raises(ValueError, match="expected 1 to 3"):
        formation.fly(sc, formation.Controller(sc, "bsmc"), uav=4)
    with pytest.raises(TypeError, match="integer"):
        formation.Controller(sc, "bsmc", uav=True)
    with pytest.raises(TypeError, match="formation.Scenario"):
        formation.Vehicle("config/scenario1.yaml")
    with pytest.raises(TypeError, match="controller: expected a formation.Controller"):
        formation.fly(sc, 42)
    with pytest.raises(TypeError, match=r"expected \(thrust, torque\)"):
        formation.fly(sc, lambda t, y, r: 1.0)
    with pytest.raises(TypeError, match="torque: expected 3 numbers"):
        formation.fly(sc, lambda t, y, r: (1.0, [0, 0]))
    with pytest.raises(ZeroDivisionError):  # the controller's own exception, as it is
        formation.fly(sc, lambda t, y, r: 1 / 0)
    c = formation.Controller(sc, "bsmc")
    with pytest.raises(ValueError, match="call position"):
        c.attitude(formation.Vehicle(sc).measured, 0.0)
    with pytest.raises(TypeError, match="no key 'euler_rate'"):
        c.position({"position": [0, 0, 0], "velocity": [0, 0, 0], "euler": [0, 0, 0]}, 0.0)
    other = load("config/realistic/scenario1.yaml")  # 5 attitude substeps
    with pytest.raises(ValueError, match="attitude substeps"):
        formation.fly(sc, formation.Controller(other, "bsmc"))
    longer = sc.copy()
    longer.duration, longer.output_dt = 1e5, longer.dt  # 1e7 samples: 2.2 GiB of traces
    with pytest.raises(ValueError, match="above the budget of 2 GiB"):
        formation.fly(longer, formation.Controller(longer, "bsmc"))
    v = formation.Vehicle(sc)
    with pytest.raises(TypeError, match="thrust: expected a number"):
        v.step("1", [0, 0, 0])
    assert v.substep == 0  # nothing stepped


def test_controller_position_and_reference_forms():
    sc = load("config/scenario1.yaml")
    c = formation.Controller(sc, "rbf_bsmc_robust", uav=1)
    v = formation.Vehicle(sc, uav=1)
    d = c.copy().position(v.measured, 0.0)
    ref = v.reference
    assert set(d) == {"thrust", "phi", "theta", "psi", "heading", "yaw_rate", "yaw_acceleration", "converter",
                      "control", "tilt_limited", "thrust_limited"}
    assert d["psi"] == ref["yaw"] and d["converter"] == formation.ConverterStatus.ok
    e = c.copy().position(formation.QuadrotorState(position=v.state["position"]), 0.0, reference=ref)
    assert e == d  # a QuadrotorState, an explicit reference dict: the same setpoint
    assert c.setpoint is None  # copies do not share state: c itself has no setpoint yet
    c.position(v.measured, 0.0)
    thrust, torque = c.attitude(v.measured, 0.0)
    assert thrust == d["thrust"] and torque.shape == (3,)
    assert c.has_estimator and c.D_hat.shape == (3,) and c.h == c.dt == 0.01
    assert copy.deepcopy(c).setpoint == c.setpoint


# ---- the registry drives the bindings -------------------------------------------------------------

def test_registry_driven_bindings():
    names = formation.known_controllers()
    assert names == ["rbf_bsmc", "bsmc", "smc", "mpc", "rbf_bsmc_robust", "bsmc_dob"] + formation.test_controllers()
    assert list(formation.model_types) == names
    camel = {"rbf_bsmc": "RbfBsmc", "bsmc": "Bsmc", "smc": "Smc", "mpc": "Mpc", "rbf_bsmc_robust": "RbfBsmcRobust",
             "bsmc_dob": "BsmcDob", "pd_test": "PdTest"}
    for n in names:
        cls = formation.model_types[n]
        assert cls.__name__ == "UavModel" + camel[n] and cls.controller == n
        assert hasattr(formation, "UavData" + camel[n])
        assert formation.UavModel(n).controller == n
        assert formation.Controller(load("config/scenario1.yaml"), n).name == n
    assert formation.StepReport._fields == ("finite", "converter", "control", "thrust_limited", "tilt_limited",
                                            "rotor_saturated", "ground_crash", "impact_speed")
    sc = load("config/realistic/scenario1.yaml")  # rotors, tilt limit: the two fields can be set
    model, leader, wind = sc.uav_model("bsmc"), sc.leader_trajectory(), sc.wind_model()
    data = model.make_data(sc.initial_state(0), sc.uav_seed(0))
    seen = set()
    for k in range(300):
        t = k * sc.dt
        r = formation.step(model, data, formation.follower_reference(leader(t), sc.offset(0)), wind, t)
        seen |= {f for f in ("tilt_limited", "rotor_saturated") if getattr(r, f)}
    assert "rotor_saturated" in seen
    assert "UavModelRbfBsmcParams" not in dir(formation)
    assert "RbfBsmcParams" in formation.UavModelRbfBsmc.position.__doc__
