"""Adapters between formation and RotorPy (github.com/spencerfolk/rotorpy, a multirotor simulator
with aerodynamics in Python): our controllers fly RotorPy's Multirotor, RotorPy's controllers fly
formation's Vehicle. docs/python.md ("RotorPy") describes them.

    import formation.rotorpy as frp
    qp = frp.hummingbird_params()                      # RotorPy's quad_params (needs RotorPy)
    ours = frp.Controller(qp, "rbf_bsmc_robust", position_rate=100, sim_rate=500)
    # a RotorPy controller: ours.update(t, state, flat_output) -> {'cmd_thrust', 'cmd_moment', ...}
    # for Multirotor(qp, control_abstraction='cmd_ctbm'), e.g. in rotorpy.simulate.simulate(...)
    theirs = frp.FromRotorPy(SE3Control(qp), qp)      # a formation.fly controller
    traces = formation.fly(scenario, theirs, uav=1)

Controller and FromRotorPy need nothing of RotorPy's code: they take its dicts (quad_params,
state, flat_output, the control dict) as they are. What does need RotorPy (hummingbird_params,
import_rotorpy, and the example examples/python/rotorpy_compare.py) imports it when called, from
the folder named by the environment variable FORMATION_ROTORPY (a checkout holding rotorpy/) or
from sys.path, and raises an ImportError that says how to point at it otherwise.

Conventions (both frames z up, the body frame x forward, y left, z along the thrust):
- RotorPy's state: x (position, world) [m], v (velocity, world) [m/s], q the attitude as a
  quaternion [i, j, k, w] (scalar last, body to world: scipy's Rotation.from_quat), w the body
  rates [rad/s], rotor_speeds [rad/s]. formation's measured state: position, velocity, euler
  (ZYX roll, pitch, yaw: R = Rz(psi) Ry(theta) Rx(phi)) and euler_rate (their time derivatives),
  with quaternion [w, x, y, z] (scalar first) and body_rates when the plant is a rigid body.
  RotorPy -> formation: euler from q (formation.euler_and_rates_from_attitude, scalar moved
  first), euler_rate from w through the ZYX kinematics; formation -> RotorPy: q from the
  quaternion (or the Euler angles), w from body_rates (or the Euler rates).
- flat_output (x, x_dot, x_ddot, yaw, yaw_dot, and yaw_ddot when given) <-> the reference
  (position, velocity, acceleration, yaw, yaw_rate, yaw_acceleration), field for field; jerk and
  snap (x_dddot, x_ddddot) are not used by our controllers and given as zeros to RotorPy's.
- The command: cmd_thrust [N] is the collective thrust along body z, cmd_moment [N m] the body
  moments, for the cmd_ctbm abstraction: the thrust and torques our attitude loop gives (on the
  rigid body, body moments). Rotor i at r_i = (x_i, y_i) with spin s_i gives the moment
  (y_i f_i, -x_i f_i, s_i (k_m / k_eta) f_i) in both.
"""
import json as _json
import math as _math
import os as _os
import sys as _sys

import numpy as _np

from . import _core

__all__ = ["Controller", "FromRotorPy", "hummingbird_params", "import_rotorpy", "controller_scenario_yaml"]

def import_rotorpy():
    """The rotorpy package: from the checkout FORMATION_ROTORPY names (the folder holding
    rotorpy/), else from sys.path. ImportError saying how to get it otherwise (it is not a
    Debian package; its dependencies numpy, scipy and, for the Dryden wind, torch are:
    python3-numpy python3-scipy python3-torch)."""
    where = _os.environ.get("FORMATION_ROTORPY")
    if where:
        where = _os.path.abspath(where)
        if not _os.path.isdir(_os.path.join(where, "rotorpy")):
            raise ImportError("formation.rotorpy: FORMATION_ROTORPY=%s holds no rotorpy/ folder (give the folder of a "
                              "RotorPy checkout, github.com/spencerfolk/rotorpy)" % where)
        if where not in _sys.path:
            _sys.path.insert(0, where)
    try:
        import rotorpy  # noqa: PLC0415
    except ImportError as e:
        raise ImportError("formation.rotorpy: RotorPy cannot be imported (%s): set FORMATION_ROTORPY to a checkout "
                          "of github.com/spencerfolk/rotorpy (the folder holding rotorpy/), or put it on PYTHONPATH"
                          % e) from e
    return rotorpy


def hummingbird_params():
    """RotorPy's AscTec Hummingbird quad_params (rotorpy.vehicles.hummingbird_params); needs RotorPy."""
    import_rotorpy()
    from rotorpy.vehicles.hummingbird_params import quad_params  # noqa: PLC0415

    return quad_params


# ---- quad_params -> our controller's nominal model ---------------------------------------------

def _param(quad_params, key, default=None):
    """quad_params[key] (or `default` when absent and a default is given) as a finite float;
    ValueError naming the key otherwise (a NaN would pass every check written as a comparison)."""
    if key not in quad_params and default is not None:
        return float(default)
    try:
        x = float(quad_params[key])
    except KeyError:
        raise ValueError("formation.rotorpy: quad_params has no %r" % key) from None
    except (TypeError, ValueError):
        raise ValueError("formation.rotorpy: quad_params[%r] must be a number, got %r" % (key, quad_params[key])) from None
    if not _math.isfinite(x):
        raise ValueError("formation.rotorpy: quad_params[%r] must be a finite number, got %r" % (key, quad_params[key]))
    return x


def _rotor_geometry(quad_params):
    """(configuration, arm length [m]) of RotorPy's rotor_pos: 4 rotors at one distance, on the
    axes (plus) or at 45 degrees to them (x)."""
    if int(quad_params.get("num_rotors", 4)) != 4:
        raise ValueError("formation.rotorpy: our controllers know 4 rotors, quad_params has %s" % quad_params["num_rotors"])
    pos = [_np.asarray(p, dtype=float) for p in quad_params["rotor_pos"].values()]
    if len(pos) != 4:
        raise ValueError("formation.rotorpy: quad_params['rotor_pos'] has %d rotors, not 4" % len(pos))
    if not all(p.shape == (3,) and _np.isfinite(p).all() for p in pos):
        raise ValueError("formation.rotorpy: quad_params['rotor_pos'] must hold 4 positions of 3 finite numbers, got %r"
                         % (quad_params["rotor_pos"],))
    arms = [float(_np.hypot(p[0], p[1])) for p in pos]
    arm = _param(quad_params, "arm_length", sum(arms) / 4)
    if not (arm > 0) or max(abs(a - arms[0]) for a in arms) > 1e-6 * arms[0]:
        raise ValueError("formation.rotorpy: the rotors of quad_params['rotor_pos'] are not at one distance "
                         "from the centre (%s m)" % arms)
    if all(abs(abs(p[0]) - abs(p[1])) < 1e-6 * arm for p in pos):
        return "x", arm
    if all(min(abs(p[0]), abs(p[1])) < 1e-6 * arm for p in pos):
        return "plus", arm
    raise ValueError("formation.rotorpy: the rotors are neither on the body axes (plus) nor at 45 degrees to them (x)")


def controller_scenario_yaml(quad_params, name, position_rate=100, sim_rate=None):
    """The scenario (YAML text) our controller `name` is built from for RotorPy's vehicle
    `quad_params`: vehicle mass, inertia diag(Ixx, Iyy, Izz) and arm length, a 45 degree tilt
    limit (vehicle.max_tilt, PX4's MPC_TILTMAX_AIR default, as config/realistic/); plant.rotors (layout
    from rotor_pos, thrust_coefficient k_eta, torque_coefficient k_m, max_speed rotor_speed_max,
    the motor time constant tau_m as the lag; thrust_limits 4 k_eta [min^2, max^2] when
    rotor_speed_min > 0): what the controller knows of the actuators; dt 1/position_rate and
    attitude_substeps sim_rate/position_rate; the saturation-aware inner loop
    (gains.attitude.design: robust) that uses them. Leader, formation and duration are
    placeholders (the reference comes from flat_output)."""
    position_rate = float(position_rate)
    sim_rate = position_rate if sim_rate is None else float(sim_rate)
    if not (position_rate > 0 and _math.isfinite(position_rate)):
        raise ValueError("formation.rotorpy: position_rate must be a positive number of Hz, got %r" % position_rate)
    substeps = sim_rate / position_rate
    if not (sim_rate > 0 and _math.isfinite(sim_rate)) or abs(substeps - round(substeps)) > 1e-9 * substeps or round(substeps) < 1:
        raise ValueError("formation.rotorpy: sim_rate (%g Hz) must be a whole multiple of position_rate (%g Hz)"
                         % (sim_rate, position_rate))
    configuration, arm = _rotor_geometry(quad_params)
    k_eta, k_m = _param(quad_params, "k_eta"), _param(quad_params, "k_m")
    w_min, w_max = _param(quad_params, "rotor_speed_min"), _param(quad_params, "rotor_speed_max")
    mass = _param(quad_params, "mass")
    inertia = [_param(quad_params, k) for k in ("Ixx", "Iyy", "Izz")]
    tau_m = _param(quad_params, "tau_m", 0.0)
    for key in ("Ixy", "Ixz", "Iyz"):
        if _param(quad_params, key, 0.0) != 0:
            raise ValueError("formation.rotorpy: our controllers take a diagonal inertia; quad_params['%s'] is %g"
                             % (key, quad_params[key]))
    plant = {"attitude_coupling": "actual", "rotational": "rigid_body",
             "rotors": {"configuration": configuration, "thrust_coefficient": k_eta, "torque_coefficient": k_m,
                        "max_speed": w_max, "time_constant": tau_m}}
    if w_min > 0:
        plant["thrust_limits"] = [4 * k_eta * w_min ** 2, 4 * k_eta * w_max ** 2]
    dt = 1.0 / position_rate
    doc = {
        "name": "rotorpy_" + name,
        "description": "formation.rotorpy.Controller's model of a RotorPy vehicle",
        "duration": dt, "dt": dt, "attitude_substeps": int(round(substeps)), "seed": 1, "settle_time": 0.0,
        "controllers": [name],
        "gains": {"attitude": {"design": "robust"}},
        "vehicle": {"mass": mass, "gravity": 9.81,
                    "inertia": inertia,
                    "arm_length": arm, "max_tilt": _math.pi / 4},
        "plant": plant,
        "leader": {"type": "hover", "position": [0.0, 0.0, 0.0], "yaw": 0.0},
        "formation": {"offsets": [[0.0, 0.0, 0.0]], "initial_positions": [[0.0, 0.0, 0.0]]},
    }
    return _json.dumps(doc, indent=1)  # JSON is YAML


def _allocation(quad_params):
    """RotorPy's f_to_TM: rotor thrusts -> [thrust, moment_x, moment_y, moment_z]."""
    pos = [_np.asarray(p, dtype=float) for p in quad_params["rotor_pos"].values()]
    dirs = _np.asarray(quad_params["rotor_directions"], dtype=float)
    k = float(quad_params["k_m"]) / float(quad_params["k_eta"])
    return _np.vstack([_np.ones(len(pos)), [p[1] for p in pos], [-p[0] for p in pos], k * dirs])


def _quaternion_xyzw(q_wxyz):
    return _np.array([q_wxyz[1], q_wxyz[2], q_wxyz[3], q_wxyz[0]])


class Controller:
    """Our controller `name` (formation.known_controllers()) as a RotorPy controller, for
    Multirotor(quad_params, control_abstraction='cmd_ctbm'). Its nominal model is built from
    RotorPy's quad_params (controller_scenario_yaml: mass, Ixx/Iyy/Izz, the arm length of
    rotor_pos, k_eta, k_m, rotor_speed_min/max, tau_m), and `keys` ({dotted key: value}) changes
    that scenario (gains, e.g. {"gains.attitude.design": "paper"}).

    update(t, state, flat_output) is called at RotorPy's sim rate, `sim_rate` Hz, a whole multiple
    of `position_rate`: the position loop (positionControl) runs at every sim_rate/position_rate-th
    call, the attitude loop (attitudeControl) at every call. With sim_rate None (the default) the
    rate is inferred from the spacing of the first two calls (RotorPy's t_step): the first call is
    answered with the attitude loop at position_rate, then the controller is built again for the
    inferred rate and the first call replayed on it, so that from the second call on it is the
    controller built with that sim_rate (sim_rate_inferred is True until then). Both loops are
    discretised for these rates, so update() refuses calls at another spacing, a spacing that is
    not 1 / (k position_rate) at the second call, and a t that is not finite (ValueError naming
    sim_rate, or t). Every number of quad_params it uses must be finite (ValueError naming it). The realised thrust k_eta * sum(rotor_speeds^2) of RotorPy's
    state goes to the estimator (set_applied_thrust) when the state has rotor_speeds.

    Returns RotorPy's control dict: cmd_thrust [N] and cmd_moment [N m] (what cmd_ctbm flies),
    and, derived from them and the setpoint as RotorPy's SE3Control gives them: cmd_motor_thrusts
    and cmd_motor_speeds (RotorPy's allocation of cmd_thrust and cmd_moment), cmd_q (the
    setpoint's attitude, [i, j, k, w]), cmd_w (the setpoint's body rates: yaw rate only), cmd_v
    (the reference velocity), cmd_acc (the commanded acceleration plus gravity, m/s^2).
    `formation` is the formation.Controller inside (its U, D_hat, setpoint)."""

    def __init__(self, quad_params, name, position_rate=100, sim_rate=None, keys=None):
        if name not in _core.known_controllers():
            raise ValueError("formation.rotorpy.Controller: unknown controller %r (known: %s)"
                             % (name, ", ".join(_core.known_controllers())))
        self.name = name
        self.position_rate = float(position_rate)
        self._quad_params = quad_params
        self._keys = dict(keys or {})
        self._k_eta = _param(quad_params, "k_eta")
        self._to_rotors = _np.linalg.inv(_allocation(quad_params))
        self._calls = 0
        self._last_t = None
        self._setpoint = None
        self._first = None  # the first call's inputs, replayed once the rate is inferred
        self.sim_rate_inferred = sim_rate is None
        self._build(self.position_rate if sim_rate is None else sim_rate)

    def _build(self, sim_rate):
        text = controller_scenario_yaml(self._quad_params, self.name, self.position_rate, sim_rate)
        self.scenario = _core.scenario_from_yaml(text, "<formation.rotorpy: %s>" % self.name)
        for k, v in self._keys.items():
            self.scenario[k] = v
        self.formation = _core.Controller(self.scenario, self.name)
        self.sim_rate = float(sim_rate)
        self.h = self.formation.h
        self._n = self.formation.attitude_substeps
        self._gravity = float(self.scenario["vehicle.gravity"])

    def measured(self, state):
        """RotorPy's state as our measured state (position, velocity, euler, euler_rate)."""
        q = _np.asarray(state["q"], dtype=float)
        euler, rate = _core.euler_and_rates_from_attitude([q[3], q[0], q[1], q[2]], _np.asarray(state["w"], dtype=float))
        return {"position": _np.array(state["x"], dtype=float), "velocity": _np.array(state["v"], dtype=float),
                "euler": euler, "euler_rate": rate}

    @staticmethod
    def reference(flat_output):
        """RotorPy's flat_output as our reference."""
        return {"position": _np.array(flat_output["x"], dtype=float),
                "velocity": _np.array(flat_output["x_dot"], dtype=float),
                "acceleration": _np.array(flat_output["x_ddot"], dtype=float),
                "yaw": float(flat_output["yaw"]), "yaw_rate": float(flat_output["yaw_dot"]),
                "yaw_acceleration": float(flat_output.get("yaw_ddot", 0.0))}

    def _infer_rate(self, step):
        """The second call with sim_rate=None: RotorPy's sim rate is 1 / step, a whole multiple of
        position_rate; the controller is built again for it and the first call replayed."""
        n = 1.0 / (step * self.position_rate) if step > 0 else float("nan")
        if not (_math.isfinite(n) and round(n) >= 1 and abs(n - round(n)) <= 1e-6 * n):
            raise ValueError("formation.rotorpy.Controller: update() called %.9g s after the first call: sim_rate "
                             "(inferred as 1 / %.9g s) must be a whole multiple of position_rate (%g Hz); give "
                             "sim_rate = 1 / t_step" % (step, step, self.position_rate))
        self.sim_rate_inferred = False
        if int(round(n)) != self._n:
            self._build(round(n) * self.position_rate)
            self._calls = 0
            self._command(*self._first)
        self._first = None

    def update(self, t, state, flat_output):
        t = float(t)
        if not _math.isfinite(t):
            raise ValueError("formation.rotorpy.Controller: update() at t = %r: expected a finite time [s]" % t)
        if self._last_t is not None:
            step = t - self._last_t
            if self.sim_rate_inferred and self._calls == 1:
                self._infer_rate(step)
            elif not abs(step - self.h) <= 1e-6 * self.h:
                raise ValueError("formation.rotorpy.Controller: update() called %.9g s after the last call; it runs its "
                                 "attitude loop at sim_rate = %g Hz (every %.9g s): give sim_rate = 1 / t_step"
                                 % (step, self.sim_rate, self.h))
        self._last_t = t
        measured = self.measured(state)
        reference = self.reference(flat_output)
        applied = (self._k_eta * float(_np.sum(_np.square(state["rotor_speeds"])))) if "rotor_speeds" in state else None
        if self.sim_rate_inferred and self._calls == 0:
            self._first = (t, measured, reference, applied)
        return self._command(t, measured, reference, applied)

    def _command(self, t, measured, reference, applied):
        if self._calls % self._n == 0:
            self._setpoint = self.formation.position(measured, t, reference=reference)
        self._calls += 1
        thrust, moment = self.formation.attitude(measured, t)
        if applied is not None:
            self.formation.set_applied_thrust(applied)
        sp = self._setpoint
        rotor_thrusts = self._to_rotors @ _np.concatenate(([thrust], moment))
        speeds = rotor_thrusts / self._k_eta
        target = _np.array([sp["phi"], sp["theta"], sp["psi"]])
        return {"cmd_thrust": float(thrust), "cmd_moment": moment,
                "cmd_motor_thrusts": rotor_thrusts, "cmd_motor_speeds": _np.sign(speeds) * _np.sqrt(_np.abs(speeds)),
                "cmd_q": _quaternion_xyzw(_core.quaternion_from_euler(target)),
                "cmd_w": _core.body_rates_from_euler_rates(target, [0.0, 0.0, sp["yaw_rate"]]),
                "cmd_v": reference["velocity"],
                "cmd_acc": self.formation.U + [0.0, 0.0, self._gravity]}


class FromRotorPy:
    """A RotorPy controller (anything with update(t, state, flat_output) returning RotorPy's
    control dict, e.g. SE3Control(quad_params)) as a formation.fly controller: a callable
    (t, measured, reference) -> (thrust, torque), called every substep. The state it gives
    RotorPy's controller: x, v, q ([i, j, k, w], from measured['quaternion'] or the Euler angles),
    w (measured['body_rates'] or from the Euler rates), wind zero, rotor_speeds at hover for
    quad_params (formation's measured state has none); the flat_output: x, x_dot, x_ddot, yaw,
    yaw_dot, yaw_ddot from the reference, x_dddot and x_ddddot zero. It flies cmd_thrust and
    cmd_moment, or, when the dict has none, cmd_motor_thrusts or cmd_motor_speeds through
    quad_params' allocation (quad_params None: RotorPy's Hummingbird, which needs RotorPy)."""

    def __init__(self, controller, quad_params=None):
        if not callable(getattr(controller, "update", None)):
            raise TypeError("FromRotorPy: expected a RotorPy controller (with update(t, state, flat_output)), got a %s"
                            % type(controller).__name__)
        self.controller = controller
        self.quad_params = hummingbird_params() if quad_params is None else quad_params
        self._k_eta = float(self.quad_params["k_eta"])
        self._from_rotors = _allocation(self.quad_params)
        hover = float(self.quad_params["mass"]) * 9.81 / (len(self.quad_params["rotor_pos"]) * self._k_eta)
        self._hover_speeds = _np.full(len(self.quad_params["rotor_pos"]), _math.sqrt(hover))

    def state(self, measured):
        """formation's measured state as RotorPy's state dict."""
        if "quaternion" in measured:
            q = _quaternion_xyzw(measured["quaternion"])
            w = _np.asarray(measured["body_rates"], dtype=float)
        else:
            q = _quaternion_xyzw(_core.quaternion_from_euler(measured["euler"]))
            w = _core.body_rates_from_euler_rates(measured["euler"], measured["euler_rate"])
        return {"x": _np.asarray(measured["position"], dtype=float), "v": _np.asarray(measured["velocity"], dtype=float),
                "q": q, "w": w, "wind": _np.zeros(3), "rotor_speeds": self._hover_speeds.copy()}

    @staticmethod
    def flat_output(reference):
        """formation's reference as RotorPy's flat_output."""
        return {"x": _np.asarray(reference["position"], dtype=float),
                "x_dot": _np.asarray(reference["velocity"], dtype=float),
                "x_ddot": _np.asarray(reference["acceleration"], dtype=float),
                "x_dddot": _np.zeros(3), "x_ddddot": _np.zeros(3),
                "yaw": float(reference["yaw"]), "yaw_dot": float(reference["yaw_rate"]),
                "yaw_ddot": float(reference.get("yaw_acceleration", 0.0))}

    def __call__(self, t, measured, reference):
        out = self.controller.update(t, self.state(measured), self.flat_output(reference))
        if "cmd_thrust" in out and "cmd_moment" in out:
            return float(_np.asarray(out["cmd_thrust"]).reshape(-1)[0]), _np.asarray(out["cmd_moment"], dtype=float).reshape(3)
        if "cmd_motor_thrusts" in out:
            f = _np.asarray(out["cmd_motor_thrusts"], dtype=float)
        elif "cmd_motor_speeds" in out:
            w = _np.asarray(out["cmd_motor_speeds"], dtype=float)
            f = self._k_eta * w * _np.abs(w)
        else:
            raise ValueError("FromRotorPy: the controller returned none of cmd_thrust/cmd_moment, cmd_motor_thrusts, "
                             "cmd_motor_speeds (keys: %s)" % ", ".join(out))
        wrench = self._from_rotors @ f
        return float(wrench[0]), wrench[1:]
