// The controller apart from the vehicle, in Python (include/formation/controller.hpp and
// vehicle.hpp): formation.Vehicle (one UAV's vehicle of a scenario, stepped substep by substep),
// formation.Controller (one of the library's controllers as formation_sim builds it, its two
// loops called from Python) and formation.fly (a controller flown on a scenario's vehicle,
// recorded as formation.run records a run). With a formation.Controller, fly runs the loop in
// C++ (the canonical loop of tests/support/canonical_loop.hpp, which is closed_loop.hpp's
// `step`), so it gives formation.run's traces bit for bit at formation.run's cost.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <string>

#include <pybind11/eval.h>

#include "common.hpp"
#include "run_recorder.hpp"
#include "scenario.hpp"
#include "budget.hpp"
#include "simulation.hpp"
#include "text.hpp"
#include "traces.hpp"

namespace formation::python {

namespace sim = formation::sim;
using V3 = Vec3<double>;

namespace {

std::string typeName(const py::handle& v) { return py::str(py::type::handle_of(v).attr("__name__")).cast<std::string>(); }

// ---- small conversions, quick for the per-substep calls -------------------------------------------

/// A new float64 array of the n numbers at p.
py::array_t<double> array(const double* p, py::ssize_t n) {
  py::array_t<double> a(n);
  std::memcpy(a.mutable_data(), p, static_cast<std::size_t>(n) * sizeof(double));
  return a;
}
py::array_t<double> array(const V3& v) { return array(v.data(), 3); }

/// `v` as Python's repr gives it, shortened, for a message.
std::string reprText(py::handle v) {
  const py::object r = py::reinterpret_steal<py::object>(PyObject_Repr(v.ptr()));
  if (!r) {
    PyErr_Clear();
    return "<" + typeName(v) + ">";
  }
  return sim::shortened(sim::printable(r.cast<std::string>()), 60);
}

/// numbers.Real (every numpy real scalar type registers with it), looked up once.
bool isReal(py::handle h) {
  static PyObject* real = py::object(py::module_::import("numbers").attr("Real")).release().ptr();  // kept for the process
  const int r = PyObject_IsInstance(h.ptr(), real);
  if (r < 0) throw py::error_already_set();
  return r == 1;
}

/// A real number: a float, an int or any numbers.Real (a numpy real scalar or a 0-d array of
/// one), not a bool, not a
/// str, None or a complex number (TypeError naming the value). A Python error raised while
/// converting (a KeyboardInterrupt from __float__) propagates unchanged. With `finite`, NaN and
/// infinities are a ValueError naming the value.
double number(py::handle h, const char* what, bool finite = false) {
  double x = 0;
  const auto realArray = [](py::handle a) {  // a numpy array of one real number, of no dimension
    if (!py::isinstance<py::array>(a)) return false;
    const auto arr = py::reinterpret_borrow<py::array>(a);
    const char kind = arr.dtype().kind();
    return arr.ndim() == 0 && (kind == 'f' || kind == 'i' || kind == 'u');
  };
  if (PyFloat_Check(h.ptr())) {
    x = PyFloat_AS_DOUBLE(h.ptr());
  } else if (PyBool_Check(h.ptr()) || !(PyLong_Check(h.ptr()) || isReal(h) || realArray(h))) {
    throw py::type_error(std::string(what) + ": expected a number, got " + reprText(h) + " (a " + typeName(h) +
                         ")");
  } else {
    x = PyFloat_AsDouble(h.ptr());
    if (x == -1.0 && PyErr_Occurred()) {
      if (!PyErr_ExceptionMatches(PyExc_OverflowError)) throw py::error_already_set();
      PyErr_Clear();
      throw py::value_error(std::string(what) + ": expected a finite number, got " + reprText(h) +
                            " (too large for a float)");
    }
  }
  if (finite && !std::isfinite(x))
    throw py::value_error(std::string(what) + ": expected a finite number, got " + reprText(h));
  return x;
}

/// 3 real numbers as a vector: a numpy array of 3 reals (float, int or unsigned dtype; an object
/// array's items as `number` takes them) or a list, tuple or other sequence of 3 of `number`'s
/// real numbers. TypeError naming `what` and what it got (how many numbers, which value);
/// a Python error raised while converting propagates unchanged; with `finite`, a non-finite
/// value is a ValueError.
V3 vec3(py::handle h, const char* what, bool finite = false) {
  V3 v;
  if (py::isinstance<py::array>(h)) {
    const auto a = py::reinterpret_borrow<py::array>(h);
    const char kind = a.dtype().kind();
    if (kind != 'f' && kind != 'i' && kind != 'u' && kind != 'O')
      throw py::type_error(std::string(what) + ": expected 3 numbers, got an array of dtype " +
                           py::str(a.dtype()).cast<std::string>());
    if (a.ndim() != 1 || a.size() != 3)
      throw py::type_error(std::string(what) + ": expected 3 numbers, got an array of shape " +
                           py::str(py::handle(h).attr("shape")).cast<std::string>());
    if (kind == 'f' && a.dtype().is(py::dtype::of<double>())) {
      const auto* p = static_cast<const char*>(a.data());
      const py::ssize_t stride = a.strides(0);
      for (int k = 0; k < 3; ++k) std::memcpy(&v[k], p + k * stride, sizeof(double));
    } else {
      for (int k = 0; k < 3; ++k) {
        const py::object item = a[py::int_(k)];
        if (kind == 'O') {
          v[k] = number(item, what, false);
        } else {
          v[k] = PyFloat_AsDouble(item.ptr());
          if (v[k] == -1.0 && PyErr_Occurred()) throw py::error_already_set();
        }
      }
    }
  } else if (PySequence_Check(h.ptr()) && !PyUnicode_Check(h.ptr()) && !PyBytes_Check(h.ptr()) &&
             !PyByteArray_Check(h.ptr()) && !PyDict_Check(h.ptr())) {
    const py::ssize_t n = PySequence_Size(h.ptr());
    if (n < 0) throw py::error_already_set();
    if (n != 3)
      throw py::type_error(std::string(what) + ": expected 3 numbers, got " + std::to_string(n) + " (a " +
                           typeName(h) + ")");
    for (int k = 0; k < 3; ++k) {
      const py::object item = py::reinterpret_steal<py::object>(PySequence_GetItem(h.ptr(), k));
      if (!item) throw py::error_already_set();
      v[k] = number(item, what, false);
    }
  } else {
    throw py::type_error(std::string(what) + ": expected 3 numbers, got " + reprText(h) + " (a " + typeName(h) + ")");
  }
  if (finite && !v.allFinite())
    throw py::value_error(std::string(what) + ": expected 3 finite numbers, got [" + sim::formatDouble(v[0]) + ", " +
                          sim::formatDouble(v[1]) + ", " + sim::formatDouble(v[2]) + "]");
  return v;
}

/// A state dict's (or a QuadrotorState's) position, velocity, euler, euler_rate.
QuadrotorState<double> stateFrom(py::handle h, const char* what) {
  if (py::isinstance<QuadrotorState<double>>(h)) return h.cast<QuadrotorState<double>>();
  if (!PyDict_Check(h.ptr()))
    throw py::type_error(std::string(what) + ": expected a dict with position, velocity, euler, euler_rate "
                         "(3 numbers each; Vehicle.measured is one) or a QuadrotorState, got a " + typeName(h));
  QuadrotorState<double> x;
  const auto get = [&](const char* key) {
    PyObject* v = PyDict_GetItemString(h.ptr(), key);
    if (!v) throw py::type_error(std::string(what) + ": no key '" + key + "' (position, velocity, euler, euler_rate)");
    return vec3(v, (std::string(what) + "['" + key + "']").c_str());
  };
  x.position = get("position");
  x.velocity = get("velocity");
  x.euler = get("euler");
  x.euler_rate = get("euler_rate");
  return x;
}

py::dict referenceDict(const FollowerReference<double>& r) {
  py::dict d;
  d["position"] = array(r.translation.position);
  d["velocity"] = array(r.translation.velocity);
  d["acceleration"] = array(r.translation.acceleration);
  d["yaw"] = r.yaw;
  d["yaw_rate"] = r.yaw_rate;
  d["yaw_acceleration"] = r.yaw_acceleration;
  return d;
}

/// A reference dict (position required; velocity, acceleration, yaw, yaw_rate, yaw_acceleration
/// 0 when left out) or a FollowerReference.
FollowerReference<double> referenceFrom(py::handle h) {
  if (py::isinstance<FollowerReference<double>>(h)) return h.cast<FollowerReference<double>>();
  if (!PyDict_Check(h.ptr()))
    throw py::type_error("reference: expected a dict (position, velocity, acceleration, yaw, yaw_rate, "
                         "yaw_acceleration) or a FollowerReference, got a " + typeName(h));
  FollowerReference<double> r;
  PyObject* p = PyDict_GetItemString(h.ptr(), "position");
  if (!p) throw py::type_error("reference: no key 'position'");
  r.translation.position = vec3(p, "reference['position']");
  if (PyObject* v = PyDict_GetItemString(h.ptr(), "velocity")) r.translation.velocity = vec3(v, "reference['velocity']");
  if (PyObject* v = PyDict_GetItemString(h.ptr(), "acceleration"))
    r.translation.acceleration = vec3(v, "reference['acceleration']");
  if (PyObject* v = PyDict_GetItemString(h.ptr(), "yaw")) r.yaw = number(v, "reference['yaw']");
  if (PyObject* v = PyDict_GetItemString(h.ptr(), "yaw_rate")) r.yaw_rate = number(v, "reference['yaw_rate']");
  if (PyObject* v = PyDict_GetItemString(h.ptr(), "yaw_acceleration"))
    r.yaw_acceleration = number(v, "reference['yaw_acceleration']");
  return r;
}

py::dict setpointDict(const AttitudeSetpoint<double>& sp) {
  py::dict d;
  d["thrust"] = sp.thrust;
  d["phi"] = sp.phi;
  d["theta"] = sp.theta;
  d["psi"] = sp.psi;
  d["heading"] = sp.heading;
  d["yaw_rate"] = sp.yaw_rate;
  d["yaw_acceleration"] = sp.yaw_acceleration;
  d["converter"] = sp.converter;
  d["control"] = sp.control;
  d["tilt_limited"] = sp.tilt_limited;
  d["thrust_limited"] = sp.thrust_limited;
  return d;
}

/// (thrust, torque) or (thrust, torque, commanded_euler) from a Python controller.
QuadrotorInput<double> inputFrom(py::handle result, const char* who, V3* commanded, bool* has_commanded) {
  const bool seq = PyTuple_Check(result.ptr()) || PyList_Check(result.ptr());
  const py::ssize_t n = seq ? PySequence_Fast_GET_SIZE(result.ptr()) : 0;
  if (!seq || n < 2 || n > 3)
    throw py::type_error(std::string(who) + ": expected (thrust, torque) or (thrust, torque, commanded_euler), got a " +
                         typeName(result));
  PyObject** items = PySequence_Fast_ITEMS(result.ptr());
  QuadrotorInput<double> u;
  u.thrust = number(items[0], (std::string(who) + ": the thrust").c_str(), true);
  u.torque = vec3(items[1], (std::string(who) + ": the torque").c_str(), true);
  if (has_commanded) *has_commanded = n == 3 && items[2] != Py_None;
  if (commanded && n == 3 && items[2] != Py_None)
    *commanded = vec3(items[2], (std::string(who) + ": the commanded attitude").c_str(), true);
  return u;
}

/// A 1-based UAV number of scenario `s` (an integer, not a bool): its 0-based index.
std::size_t uavIndex(const py::object& uav, const sim::Scenario& s, const char* what) {
  if (py::isinstance<py::bool_>(uav) || !PyIndex_Check(uav.ptr()))
    throw py::type_error(std::string(what) + ": expected an integer (UAVs count from 1), got a " + typeName(uav));
  const py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(uav.ptr()));
  if (!index) throw py::error_already_set();
  int overflow = 0;
  const long long n = PyLong_AsLongLongAndOverflow(index.ptr(), &overflow);
  const auto count = static_cast<long long>(s.uavCount());
  if (overflow != 0 || n < 1 || n > count)
    throw py::value_error(std::string(what) + ": expected 1 to " + std::to_string(count) + " (UAVs count from 1; the " +
                          "scenario has " + std::to_string(count) + "), got " + py::str(index).cast<std::string>());
  return static_cast<std::size_t>(n - 1);
}

QuadrotorState<double> initialState(const sim::Scenario& s, std::size_t i) {
  QuadrotorState<double> x0;
  x0.position = s.initial_positions[i];
  x0.euler.z() = s.initial_yaws[i];
  return x0;
}

// ---- the vehicle -----------------------------------------------------------------------------

/// One UAV's vehicle of a scenario as formation_sim flies it: the vehicle half of
/// sim::uavModelFor's model (plant, sensors, air-velocity wind and turbulence, ground), the
/// force wind, the reference, and the substep clock.
struct VehicleCore {
  std::shared_ptr<const sim::Scenario> scenario;
  std::size_t uav = 0;  ///< 0-based
  VehicleModel<double> vm;
  VehicleData<double> vd;
  Wind<double> wind;  ///< the force components (operator() leaves air velocity out)
  LeaderTrajectory<double> leader;
  FormationSchedule<double> schedule;
  double dt = 0.01;
  int n = 1;

  static VehicleCore make(std::shared_ptr<const sim::Scenario> s, std::size_t i) {
    VehicleCore v;
    v.scenario = s;
    v.uav = i;
    // The vehicle half does not depend on the controller: any of the registry's gives it.
    v.vm = vehicleModel(sim::uavModelFor<Bsmcd>(*s));
    v.vd = makeVehicleData(v.vm, initialState(*s, i), deriveSeed(s->seed, i));
    v.wind = Wind<double>{s->wind};
    v.leader = s->leader.build();
    v.schedule = s->formationSchedule();
    v.dt = s->dt;
    v.n = s->plant.attitude_substeps;
    v.has_leader_link = s->has_network && s->network.has_leader;
    if (v.has_leader_link)
      v.leader_link = makeLinkData<LeaderSample<double>>(s->network.leader, s->dt, linkSeed(s->seed, LinkKind::leader, 0, i));
    return v;
  }

  /// The time of the current substep as the runner computes it: k dt + h j.
  double time() const {
    const long k = vd.substep / n, j = vd.substep % n;
    return static_cast<double>(k) * dt + vm.h * static_cast<double>(j);
  }

  FollowerReference<double> reference(double t) const {
    return followerReference(evaluate(leader, t), schedule.offset(uav, t));
  }

  /// network.leader: the UAV's link from the ground station (its stream as formation_sim's).
  bool has_leader_link = false;
  LinkData<LeaderSample<double>> leader_link;

  /// The reference the UAV flies at t (once per step): reference(t) without network.leader;
  /// with it, the leader's state heard over the link (held or extrapolated), a hover at the
  /// start before the first message, as formation_sim's lockstep runner flies it.
  FollowerReference<double> flown(double t) {
    if (!has_leader_link) return reference(t);
    const sim::NetworkSpec& net = scenario->network;
    if (sendDue(net.leader, leader_link, t))
      send(net.leader, leader_link, t, evaluate(leader, t), leaderDistance(net.leader, vd.state.position));
    receive(leader_link, t);
    if (!recordUse(leader_link, t)) {
      FollowerReference<double> hover;
      hover.translation.position = scenario->initial_positions[uav];
      hover.yaw = scenario->initial_yaws[uav];
      return hover;
    }
    return followerReference(heard(leader_link.rx, t, net.prediction), schedule.offset(uav, t));
  }

  bool rigidBody() const { return vm.plant.rotational == RotationalModel::rigid_body; }

  py::dict stateDict(const QuadrotorState<double>& x, bool measured) const {
    py::dict d;
    d["position"] = array(x.position);
    d["velocity"] = array(x.velocity);
    d["euler"] = array(x.euler);
    d["euler_rate"] = array(x.euler_rate);
    if (rigidBody()) {
      const bool exact = !measured || !vm.sensors.enabled();
      const Quat<double> q = exact ? vd.plant.q : quaternionFromEuler(x.euler);
      const double wxyz[4] = {q.w(), q.x(), q.y(), q.z()};
      d["quaternion"] = array(wxyz, 4);
      d["body_rates"] = array(exact ? vd.plant.omega : bodyRatesFromEulerRates(x.euler, x.euler_rate));
    }
    return d;
  }
};

struct PyVehicle {
  VehicleCore v;

  py::dict step(py::handle thrust, py::handle torque, py::handle commanded_euler) {
    QuadrotorInput<double> u;
    u.thrust = number(thrust, "Vehicle.step: thrust", true);
    u.torque = vec3(torque, "Vehicle.step: torque", true);
    const V3 ce =
        commanded_euler.is_none() ? V3(v.vd.state.euler) : vec3(commanded_euler, "Vehicle.step: commanded_euler", true);
    const double t = v.time();
    measure(v.vm, v.vd);  // every substep is measured once before its controls, read or not
    const VehicleReport r = vehicleStep(v.vm, v.vd, u, ce, v.wind, t);
    py::dict d;
    d["t"] = t;
    d["finite"] = r.finite;
    d["thrust_limited"] = r.thrust_limited;
    d["rotor_saturated"] = r.rotor_saturated;
    d["ground_contact"] = r.ground_contact;
    d["ground_crash"] = r.ground_crash;
    d["impact_speed"] = r.impact_speed;
    d["thrust"] = v.vd.input.thrust;
    d["torque"] = array(v.vd.input.torque);
    d["disturbance"] = array(v.vd.disturbance);
    return d;
  }
};

// ---- the controller --------------------------------------------------------------------------

struct ControllerBase;

/// How the fly loop drives a controller: once per step position(), once per substep attitude()
/// and applied(); commanded() is the attitude a commanded coupling follows, finite() and dhat()
/// what the step report and the traces take from it.
template <class Policy>
sim::UavRun flyLoop(const sim::Scenario& s, VehicleCore& v, Policy& c, sim::SampleSink& sink, bool release_gil);

struct ControllerBase {
  virtual ~ControllerBase() = default;
  virtual std::unique_ptr<ControllerBase> clone() const = 0;
  virtual const char* name() const = 0;
  virtual bool hasEstimator() const = 0;
  virtual double dt() const = 0;
  virtual int substeps() const = 0;
  virtual double mass() const = 0;
  virtual AttitudeSetpoint<double> position(const QuadrotorState<double>& y, const FollowerReference<double>& r,
                                            double t) = 0;
  virtual QuadrotorInput<double> attitude(const QuadrotorState<double>& y, double t) = 0;
  virtual void setApplied(double thrust) = 0;
  virtual V3 U() const = 0;
  virtual V3 dHat() const = 0;
  virtual bool hasSetpoint() const = 0;
  virtual AttitudeSetpoint<double> setpoint() const = 0;
  virtual double appliedThrust() const = 0;
  virtual sim::UavRun fly(const sim::Scenario& s, VehicleCore& v, sim::SampleSink& sink) = 0;
};

template <class C> struct NativePolicy;

template <class C> struct ControllerImpl final : ControllerBase {
  ControllerModel<C> cm;
  ControllerData<C> cd;

  std::unique_ptr<ControllerBase> clone() const override { return std::make_unique<ControllerImpl>(*this); }
  const char* name() const override { return C::name; }
  bool hasEstimator() const override { return C::has_estimator; }
  double dt() const override { return cm.dt; }
  int substeps() const override { return cm.attitude_substeps; }
  double mass() const override { return cm.vehicle.mass; }
  AttitudeSetpoint<double> position(const QuadrotorState<double>& y, const FollowerReference<double>& r,
                                    double t) override {
    return positionControl(cm, cd, y, r, t);
  }
  QuadrotorInput<double> attitude(const QuadrotorState<double>& y, double t) override {
    return attitudeControl(cm, cd, y, t);
  }
  void setApplied(double thrust) override { setAppliedThrust(cd, thrust); }
  V3 U() const override { return cd.position_output.U; }
  V3 dHat() const override { return cd.position_output.D_hat; }
  bool hasSetpoint() const override { return cd.has_setpoint; }
  AttitudeSetpoint<double> setpoint() const override { return cd.setpoint; }
  double appliedThrust() const override { return cd.applied_thrust; }
  sim::UavRun fly(const sim::Scenario& s, VehicleCore& v, sim::SampleSink& sink) override;
};

/// The library's controller, called directly (no Python in the loop): what `step` composes.
template <class C> struct NativePolicy {
  const ControllerModel<C>& cm;
  ControllerData<C>& cd;
  V3 commanded_euler = V3::Zero();
  double mass;

  const char* name() const { return C::name; }
  bool hasEstimator() const { return C::has_estimator; }
  void position(const QuadrotorState<double>& y, const FollowerReference<double>& ref, double t, StepReport& r) {
    const AttitudeSetpoint<double> sp = positionControl(cm, cd, y, ref, t);
    r.control = sp.control;
    r.converter = sp.converter;
    r.tilt_limited = sp.tilt_limited;
    r.thrust_limited = sp.thrust_limited;
    commanded_euler = sp.commandedEuler();
  }
  QuadrotorInput<double> attitude(const QuadrotorState<double>& y, double t) { return attitudeControl(cm, cd, y, t); }
  void applied(double thrust) { setAppliedThrust(cd, thrust); }
  V3 commanded(const VehicleCore&) const { return commanded_euler; }
  bool finite() const { return cd.position_output.U.allFinite() && cd.position_output.D_hat.allFinite(); }
  V3 dhat() const { return C::has_estimator ? V3(mass * cd.position_output.D_hat) : V3::Zero(); }
  static constexpr bool vehicle_clamp = false;  // thrust_limited is the controller's, as in step
};

template <class C> sim::UavRun ControllerImpl<C>::fly(const sim::Scenario& s, VehicleCore& v, sim::SampleSink& sink) {
  NativePolicy<C> p{cm, cd, V3::Zero(), s.vehicle.mass};
  return flyLoop(s, v, p, sink, true);
}

template <class Policy>
sim::UavRun flyLoop(const sim::Scenario& s, VehicleCore& v, Policy& c, sim::SampleSink& sink, bool release_gil) {
  // The samples go straight into the traces' arrays (no copy of the run's samples).
  sim::RunRecorder rec(s, c.name(), v.uav, c.hasEstimator(), false, &sink);
  rec.observe(v.vd.state, 0.0);  // the clearance to the scene's boxes, at the start and every substep
  const long steps = s.steps(), stride = s.outputStride();
  const int n = v.n;
  const double h = v.vm.h;
  const bool physical = v.vm.physical();
  std::unique_ptr<py::gil_scoped_release> unlocked;
  if (release_gil) unlocked = std::make_unique<py::gil_scoped_release>();
  // Ctrl-C: Python's signal handlers run every 10 ms of the flight (the signal's exception is
  // raised here), however long a step takes; a clock read per step, the GIL taken only then.
  using Clock = std::chrono::steady_clock;
  constexpr auto kSignalPeriod = std::chrono::milliseconds(10);
  Clock::time_point next_check = Clock::now() + kSignalPeriod;
  for (long k = 0; k < steps; ++k) {
    if (Clock::now() >= next_check) {
      if (release_gil) {
        py::gil_scoped_acquire gil;
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      } else if (PyErr_CheckSignals() != 0) {
        throw py::error_already_set();
      }
      next_check = Clock::now() + kSignalPeriod;
    }
    const double t = static_cast<double>(k) * s.dt;
    const FollowerReference<double> ref = v.reference(t);  // the plan: the tracking error's reference
    const FollowerReference<double> flown = v.flown(t);
    if (!rec.beforeStep(t, v.vd.state, ref)) break;
    StepReport report;
    const QuadrotorState<double>& y = measure(v.vm, v.vd);
    c.position(y, flown, t, report);
    V3 felt = V3::Zero();
    for (int j = 0; j < n; ++j) {
      const double tj = t + h * static_cast<double>(j);
      const QuadrotorState<double>& yj = j == 0 ? y : measure(v.vm, v.vd);
      const QuadrotorInput<double> u = c.attitude(yj, tj);
      const V3 ce = c.commanded(v);
      const VehicleReport vr = vehicleStep(v.vm, v.vd, u, ce, v.wind, tj);
      if (j == 0) felt = v.vd.disturbance;  // the force felt at the step's start
      rec.observe(v.vd.state, t + h * static_cast<double>(j + 1));
      c.applied(v.vd.input.thrust);
      if (Policy::vehicle_clamp) report.thrust_limited |= vr.thrust_limited;
      report.rotor_saturated |= vr.rotor_saturated;
      if (vr.ground_crash && !report.ground_crash) {
        report.ground_crash = true;
        report.impact_speed = vr.impact_speed;
      }
    }
    report.finite = v.vd.state.allFinite() && c.finite() && std::isfinite(v.vd.input.thrust) &&
                    v.vd.input.torque.allFinite();
    if (!rec.afterStep(t, report)) break;
    if (k % stride != 0) continue;
    const V3 d = physical ? felt : V3(v.wind(t));
    rec.sample(t, ref, d, c.dhat(), v.vd.input);
  }
  sim::UavRun run = rec.finish();
  if (v.has_leader_link) {
    run.metrics.leader_link.present = true;
    run.metrics.leader_link.add(v.leader_link.counters);
  }
  return run;
}

/// A Python object with position(measured, t, reference=...) and attitude(measured, t) methods
/// (and optionally set_applied_thrust(thrust)).
struct ObjectPolicy {
  const VehicleCore& v;
  std::string label;
  py::object position_fn, attitude_fn, applied_fn;
  V3 commanded_euler = V3::Zero();
  bool has_commanded = false;

  const char* name() const { return label.c_str(); }
  bool hasEstimator() const { return false; }
  void position(const QuadrotorState<double>& y, const FollowerReference<double>& ref, double t, StepReport&) {
    const py::object sp = position_fn(v.stateDict(y, true), t, py::arg("reference") = referenceDict(ref));
    has_commanded = false;
    if (PyDict_Check(sp.ptr())) {  // a setpoint with phi, theta and heading (or psi): the commanded attitude
      PyObject* phi = PyDict_GetItemString(sp.ptr(), "phi");
      PyObject* theta = PyDict_GetItemString(sp.ptr(), "theta");
      PyObject* heading = PyDict_GetItemString(sp.ptr(), "heading");
      if (!heading) heading = PyDict_GetItemString(sp.ptr(), "psi");
      if (phi && theta && heading) {
        commanded_euler = V3(number(phi, "position(): phi", true), number(theta, "position(): theta", true),
                             number(heading, "position(): heading", true));
        has_commanded = true;
      }
    }
  }
  QuadrotorInput<double> attitude(const QuadrotorState<double>& y, double t) {
    const py::object res = attitude_fn(v.stateDict(y, true), t);
    return inputFrom(res, "attitude()", nullptr, nullptr);
  }
  void applied(double thrust) {
    if (applied_fn) applied_fn(thrust);
  }
  V3 commanded(const VehicleCore& vc) const { return has_commanded ? commanded_euler : V3(vc.vd.state.euler); }
  bool finite() const { return true; }
  V3 dhat() const { return V3::Zero(); }
  static constexpr bool vehicle_clamp = true;
};

/// A Python callable (t, measured, reference) -> (thrust, torque[, commanded_euler]) called every substep.
struct CallablePolicy {
  const VehicleCore& v;
  std::string label;
  py::object fn;
  V3 commanded_euler = V3::Zero();
  bool has_commanded = false;

  const char* name() const { return label.c_str(); }
  bool hasEstimator() const { return false; }
  void position(const QuadrotorState<double>&, const FollowerReference<double>&, double, StepReport&) {}
  QuadrotorInput<double> attitude(const QuadrotorState<double>& y, double t) {
    const py::object res = fn(t, v.stateDict(y, true), referenceDict(v.reference(t)));
    return inputFrom(res, "the controller", &commanded_euler, &has_commanded);
  }
  void applied(double) {}
  V3 commanded(const VehicleCore& vc) const { return has_commanded ? commanded_euler : V3(vc.vd.state.euler); }
  bool finite() const { return true; }
  V3 dhat() const { return V3::Zero(); }
  static constexpr bool vehicle_clamp = true;
};

struct PyController {
  std::shared_ptr<const sim::Scenario> scenario;
  std::size_t uav = 0;
  std::unique_ptr<ControllerBase> impl;
  LeaderTrajectory<double> leader;
  FormationSchedule<double> schedule;

  PyController() = default;
  PyController(const PyController& o)
      : scenario(o.scenario), uav(o.uav), impl(o.impl->clone()), leader(o.leader), schedule(o.schedule) {}

  static PyController make(py::handle scenario, const std::string& name, const py::object& uav) {
    PyController c;
    c.scenario = std::make_shared<const sim::Scenario>(scenarioOf(scenario, "Controller: scenario"));
    const sim::Scenario& s = *c.scenario;
    c.uav = uavIndex(uav, s, "Controller: uav");
    const bool known = name.find('\0') == std::string::npos && visitController<double>(name.c_str(), [&](auto tag) {
      using C = typename decltype(tag)::type;
      auto impl = std::make_unique<ControllerImpl<C>>();
      impl->cm = controllerModel(sim::uavModelFor<C>(s));  // as formation_sim builds it, defaults derived
      impl->cd = makeControllerData(impl->cm, deriveSeed(s.seed, c.uav), initialState(s, c.uav));
      c.impl = std::move(impl);
    });
    if (!known)
      throw py::value_error("Controller: unknown controller '" + sim::printable(name) +
                            "' (known: " + sim::join(sim::allControllers()) + ")");
    c.leader = s.leader.build();
    c.schedule = s.formationSchedule();
    return c;
  }

  FollowerReference<double> reference(double t) const {
    return followerReference(evaluate(leader, t), schedule.offset(uav, t));
  }
};

std::shared_ptr<const sim::Scenario> sharedScenario(py::handle scenario, const char* what) {
  return std::make_shared<const sim::Scenario>(scenarioOf(scenario, what));
}

py::object fly(py::handle scenario, py::handle controller, const py::object& uav_arg) {
  const std::shared_ptr<const sim::Scenario> s = sharedScenario(scenario, "fly: scenario");
  const std::size_t i = uavIndex(uav_arg, *s, "fly: uav");
  if (s->has_downwash)
    throw py::value_error("fly: with plant.downwash the UAVs of a controller fly together (each in the others' "
                          "wakes); fly flies one UAV alone: use formation.run, or set plant.downwash to false");
  if (s->has_safety_filter)
    throw py::value_error("fly: with safety.filter the UAVs of a controller fly together (each avoids the others); "
                          "fly flies one UAV alone: use formation.run, or set safety.filter.type to none");
  if (s->has_coupling)
    throw py::value_error("fly: with formation.coupling each UAV's reference depends on the others' states; fly "
                          "flies one UAV alone: use formation.run, or remove formation.coupling");
  if (!s->faults.empty())
    throw py::value_error("fly: faults act on a formation flown together; fly flies one UAV alone: use "
                          "formation.run, or remove faults");
  // formation_sim's default budget (--max-steps, --max-output), on this run's steps and the
  // memory of its traces, before anything is made.
  const sim::ResourceBudget budget;
  const long long steps = s->steps(), stride = std::max(1L, s->outputStride());
  const long long samples = (steps + stride - 1) / stride;
  const long long bytes = samples * static_cast<long long>(TraceBuilder::columnCount() * sizeof(double));
  if (steps > budget.max_steps)
    throw py::value_error("fly: the flight takes " + std::to_string(steps) + " steps, above the budget of " +
                          std::to_string(budget.max_steps) + " (give a shorter duration)");
  // An mpc step at its QP's worst case, counted as run and formation_sim count it (its gains:
  // those of the scenario the controller was built from).
  const bool native = Py_TYPE(controller.ptr()) == reinterpret_cast<PyTypeObject*>(py::type::of<PyController>().ptr());
  if (native && std::strcmp(controller.cast<PyController&>().impl->name(), "mpc") == 0) {
    const sim::Scenario& built = *controller.cast<PyController&>().scenario;
    const long double weight = sim::mpcStepWeight(built.mpc);
    const long double work = static_cast<long double>(steps) * weight;
    if (work > static_cast<long double>(budget.max_steps)) {
      char text[96];
      std::snprintf(text, sizeof text, "about %.3Lg with each mpc step counted as %.3Lg", work, weight);
      throw py::value_error("fly: the flight takes " + std::to_string(steps) + " steps, " + text +
                            " (gains.mpc: horizon " + std::to_string(built.mpc.horizon) + ", max_iterations " +
                            std::to_string(built.mpc.max_iterations) + ", its QP's worst case), above the budget of " +
                            std::to_string(budget.max_steps) +
                            " steps (lower gains.mpc.horizon or max_iterations, or give a shorter duration)");
    }
  }
  if (bytes > budget.max_output_bytes)
    throw py::value_error("fly: the traces would take " + sim::byteText(bytes) + " (" + std::to_string(samples) +
                          " samples), above the budget of " + sim::byteText(budget.max_output_bytes) +
                          " (give a larger output_dt or a shorter duration)");
  VehicleCore v = VehicleCore::make(s, i);
  TraceBuilder traces(static_cast<std::size_t>(samples));
  sim::UavRun run;
  if (native) {
    PyController& c = controller.cast<PyController&>();
    if (c.impl->dt() != s->dt || c.impl->substeps() != s->plant.attitude_substeps)
      throw py::value_error("fly: the controller runs at dt " + sim::formatDouble(c.impl->dt()) + " s with " +
                            std::to_string(c.impl->substeps()) + " attitude substeps, the scenario at dt " +
                            sim::formatDouble(s->dt) + " s with " + std::to_string(s->plant.attitude_substeps) +
                            " (build the controller from this scenario)");
    run = c.impl->fly(*s, v, traces);
  } else if (py::hasattr(controller, "position") && py::hasattr(controller, "attitude")) {
    ObjectPolicy p{v, typeName(controller), controller.attr("position"), controller.attr("attitude"),
                   py::hasattr(controller, "set_applied_thrust") ? py::object(controller.attr("set_applied_thrust"))
                                                                 : py::object()};
    run = flyLoop(*s, v, p, traces, false);
  } else if (PyCallable_Check(controller.ptr())) {
    CallablePolicy p{v, typeName(controller), py::reinterpret_borrow<py::object>(controller)};
    run = flyLoop(*s, v, p, traces, false);
  } else {
    throw py::type_error("fly: controller: expected a formation.Controller, an object with position and attitude "
                         "methods, or a callable (t, measured, reference) -> (thrust, torque), got a " +
                         typeName(controller));
  }
  // The traces, and why the flight stopped early as formation.run's metrics say it: diverged_at
  // (NaN: it flew the whole duration) and divergence_reason ("" then).
  return py::module_::import("formation._core")
      .attr("Flight")(traces.finish(), run.metrics.diverged_at, run.metrics.divergence_reason);
}

Quat<double> quaternionFrom(py::handle h) {
  const py::array_t<double, py::array::c_style | py::array::forcecast> a(py::reinterpret_borrow<py::object>(h));
  if (a.size() != 4) throw py::type_error("quaternion: expected 4 numbers [w, x, y, z]");
  const Quat<double> q(a.data()[0], a.data()[1], a.data()[2], a.data()[3]);
  const double norm = q.norm();
  if (!(norm > 0) || !std::isfinite(norm)) throw py::value_error("quaternion: expected a finite, nonzero quaternion");
  return q.normalized();
}

py::array_t<double> quaternionArray(const Quat<double>& q) {
  const double wxyz[4] = {q.w(), q.x(), q.y(), q.z()};
  return array(wxyz, 4);
}

/// formation.Flight: fly's traces (a dict) and why the flight stopped early.
void bindFlight(py::module_& m) {
  // formation.Flight: fly's traces (a dict) and why the flight stopped early
  py::dict scope;
  scope["__builtins__"] = py::module_::import("builtins");
  scope["__name__"] = "formation";
  py::exec(R"(
class Flight(dict):
  """What formation.fly returns: the traces as Result.traces gives them (a dict: the same keys,
  (N, 3) arrays included) and two attributes, as formation.run's metrics and summary.csv give
  them: diverged_at, the time [s] the flight stopped early (NaN: it flew the whole duration),
  and divergence_reason, why (the tracking error past divergence_limit, a non-finite state, a
  crash into the ground, ...; '' when it did not)."""

  diverged_at = float("nan")
  divergence_reason = ""

  def __init__(self, traces=(), diverged_at=float("nan"), divergence_reason=""):
      super().__init__(traces)
      self.diverged_at = diverged_at
      self.divergence_reason = divergence_reason

  def __reduce__(self):
      return (Flight, (dict(self), self.diverged_at, self.divergence_reason))
)", scope);
  m.attr("Flight") = scope["Flight"];
}

/// formation.Vehicle.
void bindVehicle(py::module_& m) {
  py::class_<PyVehicle>(m, "Vehicle",
                        "UAV `uav`'s vehicle of a scenario (1-based, as in the CSV files), with everything the scenario\n"
                        "sets: the true vehicle and plant (eq. 2 or the physical plant: rotors, drag, rigid body, model\n"
                        "mismatch), the sensors (noise, delay), the force wind (evaluated at every integrator stage) and\n"
                        "the air-velocity wind and Dryden turbulence (with the UAV's seed, as formation_sim), the ground;\n"
                        "at its initial state. Stepped one substep h = dt / attitude_substeps at a time by step(thrust,\n"
                        "torque): the vehicle half of include/formation/vehicle.hpp.")
      .def(py::init([](py::handle scenario, const py::object& uav) {
             const std::shared_ptr<const sim::Scenario> s = sharedScenario(scenario, "Vehicle: scenario");
             return PyVehicle{VehicleCore::make(s, uavIndex(uav, *s, "Vehicle: uav"))};
           }),
           py::arg("scenario"), py::arg("uav") = 1)
      .def_property_readonly("t", [](const PyVehicle& p) { return p.v.time(); },
                             "The time of the current substep [s]: k dt + j h after k steps and j substeps, as the runner counts.")
      .def_property_readonly("h", [](const PyVehicle& p) { return p.v.vm.h; }, "The substep dt / attitude_substeps [s].")
      .def_property_readonly("dt", [](const PyVehicle& p) { return p.v.dt; }, "The scenario's position-loop step [s].")
      .def_property_readonly("attitude_substeps", [](const PyVehicle& p) { return p.v.n; },
                             "Substeps per position-loop step.")
      .def_property_readonly("uav", [](const PyVehicle& p) { return static_cast<int>(p.v.uav) + 1; }, "1-based.")
      .def_property_readonly("substep", [](const PyVehicle& p) { return p.v.vd.substep; }, "Substeps taken.")
      .def_property_readonly("state", [](const PyVehicle& p) { return p.v.stateDict(p.v.vd.state, false); },
                             "The true state as a dict of numpy arrays: position [m], velocity [m/s] (world frame), euler\n"
                             "(ZYX roll, pitch, yaw [rad]), euler_rate [rad/s]; with plant.rotational rigid_body also\n"
                             "quaternion (body to world, [w, x, y, z]) and body_rates [rad/s]. A new dict each read.")
      .def_property_readonly("measured",
                             [](PyVehicle& p) { return p.v.stateDict(measure(p.v.vm, p.v.vd), true); },
                             "What the sensors give in the current substep (sensors.hpp: the state sensors.delay old, plus\n"
                             "noise; position and velocity sampled every attitude_substeps substeps), the keys of `state`\n"
                             "(with sensors, quaternion and body_rates are those of the measured angles). Without sensors,\n"
                             "the true state. Measured once per substep, at the first read (C++ measure(): the delay line\n"
                             "and the noise advance then); later reads in the same substep give the same numbers, and step()\n"
                             "measures a substep nobody read, so the noise and delay follow formation_sim's.")
      .def_property_readonly("reference", [](const PyVehicle& p) { return referenceDict(p.v.reference(p.v.time())); },
                             "The scenario's reference for this UAV at t (eq. 3): position [m], velocity [m/s], acceleration\n"
                             "[m/s^2], yaw [rad], yaw_rate [rad/s], yaw_acceleration [rad/s^2].")
      .def("step", &PyVehicle::step, py::arg("thrust"), py::arg("torque"), py::arg("commanded_euler") = py::none(),
           "Advances the vehicle by h from t under a collective thrust [N] and body torques [N m] (C++\n"
           "vehicleStep): thrust limits, the mixer, rotor limits and lag when the plant has them. Under\n"
           "plant.attitude_coupling commanded the translation follows commanded_euler ([phi, theta, psi] [rad],\n"
           "the attitude the converter asked for); None: the vehicle's own attitude at the substep's start.\n"
           "Returns a dict: t (the substep's start) [s], finite, thrust_limited, rotor_saturated, ground_contact,\n"
           "ground_crash, impact_speed [m/s], thrust [N] and torque [N m] as realised, disturbance (the force felt\n"
           "at the substep's start [N]: the force wind and, with drag, the aerodynamic force).")
      .def("copy", [](const PyVehicle& p) { return PyVehicle(p); }, "An independent copy (to branch a flight).")
      .def("__copy__", [](const PyVehicle& p) { return PyVehicle(p); })
      .def("__deepcopy__", [](const PyVehicle& p, const py::object&) { return PyVehicle(p); }, py::arg("memo"))
      .def("__repr__", [](const PyVehicle& p) {
        return "<formation.Vehicle " + p.v.scenario->name + " UAV " + std::to_string(p.v.uav + 1) + " at t = " +
               sim::formatDouble(p.v.time()) + " s>";
      });
}

/// formation.Controller.
void bindControllerClass(py::module_& m) {
  py::class_<PyController>(m, "Controller",
                           "One of the library's controllers for UAV `uav` (1-based) of a scenario, as formation_sim builds\n"
                           "it (the controller half of its closed-loop model, defaults derived; the UAV's seed; its initial\n"
                           "state as the estimate until the first attitude update): include/formation/controller.hpp.\n"
                           "position() once per dt, attitude() once per substep h = dt / attitude_substeps.")
      .def(py::init([](py::handle scenario, const std::string& name, const py::object& uav) {
             return PyController::make(scenario, name, uav);
           }),
           py::arg("scenario"), py::arg("name"), py::arg("uav") = 1)
      .def_property_readonly("name", [](const PyController& c) { return std::string(c.impl->name()); })
      .def_property_readonly("uav", [](const PyController& c) { return static_cast<int>(c.uav) + 1; }, "1-based.")
      .def_property_readonly("dt", [](const PyController& c) { return c.impl->dt(); }, "Position-loop period [s].")
      .def_property_readonly("h", [](const PyController& c) { return c.impl->dt() / c.impl->substeps(); },
                             "Attitude-loop period dt / attitude_substeps [s].")
      .def_property_readonly("attitude_substeps", [](const PyController& c) { return c.impl->substeps(); })
      .def_property_readonly("has_estimator", [](const PyController& c) { return c.impl->hasEstimator(); },
                             "Whether D_hat is a disturbance estimate.")
      .def("position",
           [](PyController& c, py::handle measured, double t, py::handle reference) {
             const QuadrotorState<double> y = stateFrom(measured, "Controller.position: measured");
             const FollowerReference<double> r = reference.is_none() ? c.reference(t) : referenceFrom(reference);
             return setpointDict(c.impl->position(y, r, t));
           },
           py::arg("measured"), py::arg("t"), py::arg("reference") = py::none(),
           "The position update (C++ positionControl), once per dt: the position loop and its estimator on the\n"
           "measured position and velocity (a dict with position, velocity, euler, euler_rate, as\n"
           "Vehicle.measured, or a QuadrotorState) towards `reference` (None: the scenario's for this UAV at t;\n"
           "or a dict position, velocity, acceleration, yaw, yaw_rate, yaw_acceleration, the missing ones 0, or a\n"
           "FollowerReference), then the converter (eq. 19). Returns the setpoint: thrust [N], phi, theta (the\n"
           "desired roll and pitch), psi (the reference yaw tracked), heading (the yaw eq. 19 converted at) [rad],\n"
           "yaw_rate, yaw_acceleration, converter (ConverterStatus), control (ControlStatus), tilt_limited,\n"
           "thrust_limited.")
      .def("attitude",
           [](PyController& c, py::handle measured, double t) {
             if (!c.impl->hasSetpoint())
               throw py::value_error("Controller.attitude: no setpoint yet (call position() first)");
             const QuadrotorInput<double> u =
                 c.impl->attitude(stateFrom(measured, "Controller.attitude: measured"), t);
             return py::make_tuple(u.thrust, array(u.torque));
           },
           py::arg("measured"), py::arg("t"),
           "The attitude update (C++ attitudeControl), once per substep after position(): (thrust [N], torque\n"
           "[N m] as a numpy array) from the measured attitude and rates and the last setpoint. attitude_substeps\n"
           "calls per position() call, as the controller is discretised for.")
      .def("set_applied_thrust", [](PyController& c, double thrust) { c.impl->setApplied(thrust); }, py::arg("thrust"),
           "The thrust the vehicle realised [N] (rotors, an ESC's telemetry) for the estimator's feedback at the\n"
           "next position update (C++ setAppliedThrust); call it after the attitude update it belongs to. By\n"
           "default the controller takes its own last command.")
      .def_property_readonly("applied_thrust", [](const PyController& c) { return c.impl->appliedThrust(); },
                             "The thrust taken as applied over the last substep [N].")
      .def_property_readonly("U", [](const PyController& c) { return c.impl->U(); },
                             "The commanded acceleration of the last position update [m/s^2] (eq. 8).")
      .def_property_readonly("D_hat", [](const PyController& c) { return c.impl->dHat(); },
                             "The disturbance estimate of the last position update as an acceleration [m/s^2].")
      .def_property_readonly("disturbance_estimate",
                             [](const PyController& c) { return V3(c.impl->mass() * c.impl->dHat()); },
                             "m D_hat [N]: the estimate the traces' dhat columns hold (zero without an estimator).")
      .def_property_readonly("setpoint",
                             [](const PyController& c) {
                               return c.impl->hasSetpoint() ? py::object(setpointDict(c.impl->setpoint())) : py::none();
                             },
                             "The last setpoint (as position() returned it), None before the first.")
      .def("copy", [](const PyController& c) { return PyController(c); }, "An independent copy (state included).")
      .def("__copy__", [](const PyController& c) { return PyController(c); })
      .def("__deepcopy__", [](const PyController& c, const py::object&) { return PyController(c); }, py::arg("memo"))
      .def("__repr__", [](const PyController& c) {
        return "<formation.Controller " + std::string(c.impl->name()) + " for UAV " + std::to_string(c.uav + 1) + " of " +
               c.scenario->name + ">";
      });
}

}  // namespace

void bindFly(py::module_& m) {
  bindFlight(m);
  bindVehicle(m);
  bindControllerClass(m);
  m.def("fly", &fly, py::arg("scenario"), py::arg("controller"), py::arg("uav") = 1,
        "Flies `controller` on UAV `uav`'s Vehicle of the scenario (1-based) at the scenario's rates for its\n"
        "duration, recorded as formation.run records a run, and returns a formation.Flight: the traces as\n"
        "Result.traces gives them (a dict: the same keys, (N, 3) arrays included) with diverged_at (the time\n"
        "[s] the flight stopped early, NaN when it did not) and divergence_reason (why; '' when it did not).\n"
        "The run stops where formation.run's would: a non-finite state or signal, the tracking error past\n"
        "divergence_limit, a crash into the ground. Refused (ValueError) past formation_sim's default\n"
        "budget, an mpc step counted at its QP's worst case as run counts it; Ctrl-C raises\n"
        "KeyboardInterrupt within about 10 ms of the current step. A Python controller's thrust and torque\n"
        "are real numbers (int, float, numpy real scalars or arrays; TypeError naming the value otherwise,\n"
        "ValueError when not finite); a Python error it raises propagates unchanged. `controller`:\n"
        "- a formation.Controller: flown in C++ (no Python per step; the GIL released), the canonical loop\n"
        "  of the library, so fly(sc, Controller(sc, name, uav=u), uav=u) equals\n"
        "  run(sc, controllers=[name]).traces(name, u) bit for bit; it is left as the flight left it;\n"
        "- an object with position(measured, t, reference=...) and attitude(measured, t) methods (as\n"
        "  Controller's): position once per dt with the step's reference, attitude once per substep, returning\n"
        "  (thrust, torque); set_applied_thrust(thrust) after each, if it has one;\n"
        "- a callable (t, measured, reference) -> (thrust, torque), called every substep with the reference\n"
        "  at the substep's t; it may return (thrust, torque, commanded_euler) for a commanded coupling.\n"
        "measured and reference are dicts as Vehicle.measured and Vehicle.reference give them. For Python\n"
        "controllers the dhat columns are zero, and under a commanded coupling the translation follows the\n"
        "setpoint's phi, theta, heading (an object's position() dict) or the returned commanded_euler, else\n"
        "the vehicle's own attitude.");

  m.def("quaternion_from_euler", [](const V3& euler) { return quaternionArray(quaternionFromEuler(euler)); },
        py::arg("euler"), "The unit quaternion [w, x, y, z] (body to world) of ZYX angles [phi, theta, psi] [rad]: Rz Ry Rx.");
  m.def("euler_from_quaternion", [](py::handle q) { return V3(eulerFromQuaternion(quaternionFrom(q))); },
        py::arg("quaternion"),
        "ZYX angles [phi, theta, psi] [rad] of a quaternion [w, x, y, z] (normalised first): phi, psi in\n"
        "(-pi, pi], theta in [-pi/2, pi/2].");
  m.def("euler_rates_from_body_rates", [](const V3& euler, const V3& w) { return V3(eulerRatesFromBodyRates(euler, w)); },
        py::arg("euler"), py::arg("body_rates"),
        "Euler-angle rates [rad/s] from body rates [rad/s] at ZYX angles `euler` (|cos theta| floored at 1e-9).");
  m.def("body_rates_from_euler_rates", [](const V3& euler, const V3& rate) { return V3(bodyRatesFromEulerRates(euler, rate)); },
        py::arg("euler"), py::arg("euler_rate"), "Body rates [rad/s] from Euler-angle rates [rad/s] at ZYX angles `euler`.");
  m.def("euler_and_rates_from_attitude",
        [](py::handle q, const V3& w) {
          V3 euler, rate;
          eulerAndRatesFromAttitude(quaternionFrom(q), w, euler, rate);
          return py::make_tuple(euler, rate);
        },
        py::arg("quaternion"), py::arg("body_rates"),
        "(euler, euler_rate): the ZYX angles of a quaternion [w, x, y, z] (normalised first) and the Euler-angle\n"
        "rates of body rates [rad/s], as the rigid-body plant gives the controllers.");
}

}  // namespace formation::python
