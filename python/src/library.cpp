// The library's level: vehicle, plant options, gains, trajectories, the virtual leader, wind.
// Vectors are numpy arrays of 3 floats; defaults and doc strings are the headers' (units,
// equation numbers of Bui & Phung 2024).
#include "common.hpp"
#include "scenario.hpp"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <type_traits>

namespace formation::python {

namespace {

/// Vectors read as read-only numpy copies (so a stored value does not change under a later
/// step, and `x.position[0] = 1` is an error rather than a silent no-op); assign a whole vector.
inline py::array readonlyCopy(const Vec3<double>& v) {
  py::array_t<double> a(3);
  std::copy(v.data(), v.data() + 3, a.mutable_data());
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return std::move(a);
}
template <class T> auto vget(Vec3<double> T::*pm) {
  return [pm](const T& t) { return readonlyCopy(t.*pm); };
}
template <class T> auto vset(Vec3<double> T::*pm) {
  return [pm](T& t, const Vec3<double>& v) { t.*pm = v; };
}

/// Records the field names of a bound struct in `_fields` (for repr, to_dict and keyword
/// construction in formation/__init__.py) and adds a constructor taking them as keywords.
template <class T, class... Extra> void withFields(py::class_<T, Extra...>& cls, std::vector<std::string> fields) {
  cls.attr("_fields") = py::tuple(py::cast(fields));
  cls.def(py::init([](const py::kwargs& kw) {
            py::object obj = py::cast(T{});
            for (auto item : kw) obj.attr(item.first) = item.second;  // unknown names raise AttributeError
            return obj.cast<T>();
          }),
          "Defaults, then any field given as a keyword.");
  cls.def("copy", [](const T& t) { return T(t); }, "An independent copy.");
  cls.def("__copy__", [](const T& t) { return T(t); });
  cls.def("__deepcopy__", [](const T& t, const py::dict&) { return T(t); });
}

/// A scenario key as a Python attribute name: `lambda` (a keyword) is `lambda_`.
inline std::string attributeName(const char* key) {
  const std::string k = key;
  return k == "lambda" ? k + "_" : k;
}

/// A default for a docstring: the shortest form that reads back (0.05, 3, 8.54858e-06).
inline std::string defaultText(double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);  // the shortest form that reads back
  return std::string(buf, r.ptr);
}
template <class M> std::string defaultOf(const M& v) {
  if constexpr (std::is_same_v<M, bool>) return v ? "True" : "False";
  else if constexpr (IsFieldVector<M>::value)
    return "[" + defaultText(v[0]) + ", " + defaultText(v[1]) + ", " + defaultText(v[2]) + "]";
  else if constexpr (std::is_enum_v<M>) return py::str(py::cast(v)).cast<std::string>();
  else return defaultText(static_cast<double>(v));
}

/// Binds the fields of T's table (formation/fields.hpp) as attributes, each with the docstring
/// `DESCRIPTION [UNIT] (default VALUE)` from the table and T's default; 3-vectors as numpy
/// arrays (vget, vset). Returns the attribute names, in table order, for withFields.
/// The keys in `by_hand` are left to the caller to bind (a docstring of their own) but keep
/// their place in the returned names.
template <class T, class... Extra>
std::vector<std::string> bindFields(py::class_<T, Extra...>& cls, const std::vector<std::string>& by_hand = {}) {
  std::vector<std::string> names;
  const T defaults{};
  visitFields(defaults, [&](const auto& f, const auto& value) {
    using M = std::decay_t<decltype(value)>;
    names.push_back(attributeName(f.name()));
    if (std::find(by_hand.begin(), by_hand.end(), f.key) != by_hand.end()) return;
    std::string doc = f.description;
    if (*f.unit) doc += std::string(" [") + f.unit + "]";
    doc += " (default " + defaultOf(value) + ")";
    if constexpr (IsFieldVector<M>::value) {
      cls.def_property(names.back().c_str(), vget(f.member), vset(f.member), doc.c_str());
    } else {
      cls.def_readwrite(names.back().c_str(), f.member, doc.c_str());
    }
  });
  return names;
}

/// Enums.
void bindEnums(py::module_& m) {
  py::enum_<AttitudeCoupling>(m, "AttitudeCoupling",
                              "How the simulated vehicle is closed around the controller (INTERFACES.md `plant`).")
      .value("actual", AttitudeCoupling::actual, "eq. 2 as is: the translational dynamics see the simulated attitude")
      .value("commanded", AttitudeCoupling::commanded,
             "translational dynamics driven by the converter's commanded angles (ideal inner loop), as the\n"
             "authors' Simulink model that produced the paper's figures is wired");
  py::enum_<Integrator>(m, "Integrator", "Fixed-step integrator of the plant.")
      .value("rk4", Integrator::rk4)
      .value("euler", Integrator::euler);
  py::enum_<RbfInitialWeights>(m, "RbfInitialWeights", "Initial RBF weights W0 (Algorithm 1, lines 3-4).")
      .value("uniform", RbfInitialWeights::uniform, "uniform in [0, 1), as the authors' code")
      .value("zero", RbfInitialWeights::zero);
  py::enum_<RbfUpdate>(m, "RbfUpdate", "How often the RBF weights are updated (`gains.rbf.update`).")
      .value("per_step", RbfUpdate::per_step, "once per position-loop step, Algorithm 1")
      .value("per_stage", RbfUpdate::per_stage,
             "three times a step, as the authors' Simulink model at each stage of its ode3 solver");
  py::enum_<WindType>(m, "WindType", "Shape of a wind component (see WindComponent).")
      .value("constant", WindType::constant)
      .value("step", WindType::step)
      .value("rectangle", WindType::rectangle)
      .value("one_minus_cosine", WindType::one_minus_cosine)
      .value("sine", WindType::sine)
      .value("series", WindType::series);
  py::enum_<GustWavelength>(m, "GustWavelength", "Full or half wavelength of a 1-cosine gust.")
      .value("full", GustWavelength::full)
      .value("half", GustWavelength::half);
  py::enum_<ConverterStatus>(m, "ConverterStatus", "Outcome of the converter (eq. 19).")
      .value("ok", ConverterStatus::ok)
      .value("vertical_singular", ConverterStatus::vertical_singular,
             "|uz + g| below the threshold: no thrust direction realises U")
      .value("non_finite_input", ConverterStatus::non_finite_input, "U or psi_d is not finite: the outputs are NaN");
  py::enum_<ControlStatus>(m, "ControlStatus", "Outcome of a position-controller step.")
      .value("ok", ControlStatus::ok)
      .value("solver_max_iterations", ControlStatus::solver_max_iterations,
             "an iterative solver stopped at its cap; U is its best iterate")
      .value("solver_failed", ControlStatus::solver_failed, "an iterative solver failed; U is a safe fallback");
  py::enum_<AttitudeDesign>(m, "AttitudeDesign", "The attitude loop (INTERFACES.md `gains.attitude.design`).")
      .value("paper", AttitudeDesign::paper, "eqs. 20-29 with Table 2's gains")
      .value("robust", AttitudeDesign::robust,
             "the saturation-aware loop of robust_attitude.hpp: gains from the substep and the lag,\n"
             "torque authority from the thrust limits or the rotors");
  py::enum_<RotationalModel>(m, "RotationalModel", "Rotational dynamics of the simulated vehicle (`plant.rotational`).")
      .value("euler", RotationalModel::euler, "eq. 2 as printed: Euler-angle accelerations driven by the torques")
      .value("rigid_body", RotationalModel::rigid_body,
             "unit quaternion and body rates, I w_dot = tau - w x I w (rigid_body.hpp)");
  py::enum_<RotorConfiguration>(m, "RotorConfiguration", "Rotor layout of the mixer (`plant.rotors.configuration`).")
      .value("x", RotorConfiguration::x)
      .value("plus", RotorConfiguration::plus);
  py::enum_<RbfLearning>(m, "RbfLearning", "What drives the robust RBF estimator (`gains.rbf_robust.learning`).")
      .value("prediction", RbfLearning::prediction,
             "the velocity model's prediction error: D_hat_dot = bandwidth (D - D_hat)")
      .value("tracking", RbfLearning::tracking, "the reaching term of eq. 13 (the paper's signal), normalised")
      .value("composite", RbfLearning::composite, "the sum of both");
}

/// Vehicle and plant.
void bindVehicleAndPlant(py::module_& m) {
  {
    using T = QuadrotorParams<double>;
    py::class_<T> c(m, "QuadrotorParams", "Vehicle parameters. Defaults: paper Table 1 (AscTec Hummingbird).");
    const std::vector<std::string> names = bindFields(c, {"max_tilt"});
    c.def_readwrite("max_tilt", &T::max_tilt,
                    "tilt limit of every controller's converter [rad] (`vehicle.max_tilt`; default inf: none)");
    withFields(c, names);
  }
  {
    using T = QuadrotorState<double>;
    py::class_<T> c(m, "QuadrotorState", "State of one vehicle: position, velocity, Euler angles and their rates.");
    c.def_property("position", vget(&T::position), vset(&T::position), "xi = [x, y, z] [m]")
        .def_property("velocity", vget(&T::velocity), vset(&T::velocity), "xi_dot [m/s]")
        .def_property("euler", vget(&T::euler), vset(&T::euler), "Xi = [phi, theta, psi] (roll, pitch, yaw) [rad]")
        .def_property("euler_rate", vget(&T::euler_rate), vset(&T::euler_rate), "Xi_dot [rad/s]")
        .def("all_finite", &T::allFinite);
    withFields(c, {"position", "velocity", "euler", "euler_rate"});
  }
  {
    using T = QuadrotorInput<double>;
    py::class_<T> c(m, "QuadrotorInput", "Control inputs of eq. 1: total thrust and body torques.");
    c.def_readwrite("thrust", &T::thrust, "ft [N]").def_property("torque", vget(&T::torque), vset(&T::torque), "tau_phi, tau_theta, tau_psi [N m]");
    withFields(c, {"thrust", "torque"});
  }
  {
    using T = RotorParams<double>;
    py::class_<T> c(m, "RotorParams",
                    "Rotors (`plant.rotors`, rotors.hpp): mixer, per-rotor thrust limit, first-order lag. Defaults:\n"
                    "RotorS's hummingbird.xacro.");
    std::vector<std::string> names = bindFields(c, {"configuration", "max_thrust"});
    c.def_readwrite("configuration", &T::configuration, "RotorConfiguration (default plus)")
        .def_readwrite("max_thrust", &T::max_thrust, "per rotor [N] (default k_f 838^2 = 6.0)")
        .def_readwrite("arm_length", &T::arm_length, "l [m] (default 0.17; set it to the vehicle's)")
        .def("max_collective", &T::maxCollective, "4 max_thrust [N]");
    names.emplace_back("arm_length");  // no scenario key: vehicle.arm_length
    withFields(c, names);
  }
  {
    using T = SensorParams<double>;
    py::class_<T> c(m, "SensorParams",
                    "What the controllers measure (`sensors`, sensors.hpp): Gaussian noise (one standard deviation)\n"
                    "and a delay. Default: the exact state, no delay.");
    const std::vector<std::string> names = bindFields(c);
    c.def("enabled", &T::enabled, "Whether any noise or a delay is set.");
    withFields(c, names);
  }
  {
    using T = PlantOptions<double>;
    py::class_<T> c(m, "PlantOptions", "Plant options (INTERFACES.md `plant`). Thrust limits are off unless limit_thrust.");
    c.def_readwrite("attitude_coupling", &T::attitude_coupling, "AttitudeCoupling (default actual)")
        .def_readwrite("limit_thrust", &T::limit_thrust, "clamp the thrust to [thrust_min, thrust_max] (default False)")
        .def_readwrite("thrust_min", &T::thrust_min, "[N] (default 0), used when limit_thrust")
        .def_readwrite("thrust_max", &T::thrust_max, "[N] (default 20), used when limit_thrust")
        .def_readwrite("attitude_substeps", &T::attitude_substeps,
                       "attitude loop + plant run at dt / attitude_substeps (default 1)")
        .def_readwrite("integrator", &T::integrator, "Integrator (default rk4)")
        .def_readwrite("rotational", &T::rotational, "RotationalModel (default euler: eq. 2 as printed)")
        .def_readwrite("has_rotors", &T::has_rotors, "rotors with limits and lag, `rotors` (default False)")
        .def_readwrite("rotors", &T::rotors, "RotorParams, used when has_rotors")
        .def("physical", &T::physical, "Whether any physical-plant feature is set.")
        .def("thrust_ceiling", &T::thrustCeiling, "The largest total thrust the plant can give [N] (inf if none).")
        .def("clamp_thrust", &T::clampThrust, py::arg("ft"), "ft clamped to the limits when limit_thrust [N]");
    bindFields(c, {"attitude_coupling", "thrust_limits", "rotational", "rotors"});  // drag, mass, inertia
    withFields(c, {"attitude_coupling", "limit_thrust", "thrust_min", "thrust_max", "attitude_substeps", "integrator",
                   "rotational", "has_rotors", "rotors", "drag", "mass", "inertia"});
  }
}

/// Gains.
void bindGains(py::module_& m) {
  {
    using T = AttitudeGains<double>;
    py::class_<T> c(m, "AttitudeGains",
                    "Attitude gains (eqs. 20-29), shared by roll, pitch and yaw. Defaults: paper Table 2; epsilon\n"
                    "as the position loop's (authors' code); filter_frequency is this project's command filter.");
    const std::vector<std::string> names = bindFields(c, {"design", "bandwidth"});
    c.def_readwrite("design", &T::design, "AttitudeDesign (default paper)")
        .def_readwrite("bandwidth", &T::bandwidth,
                       "the robust design's w_att [rad/s] (default 0: derived by derive_defaults,\n"
                       "min(30, 0.1 / h, 0.35 / (lag + h / 2)), h the substep, lag the rotors' time constant plus\n"
                       "the sensor delay; a step with it still 0 uses min(30, 0.1 / h), no lag)");
    withFields(c, names);
  }
  {
    using T = BsmcPositionGains<double>;
    py::class_<T> c(m, "BsmcPositionGains",
                    "Position-loop gains of BSMC and RBF-BSMC (eqs. 5-15). Defaults: paper Table 2; epsilon from the\n"
                    "authors' code.");
    withFields(c, bindFields(c));
  }
  {
    using T = RbfParams<double>;
    py::class_<T> c(m, "RbfParams",
                    "RBF network parameters (eqs. 11-14, Algorithm 1). Defaults: the authors' code, the values behind\n"
                    "the published figures (Table 2 prints a = 0.1 and b = 10; see config/as_printed/).");
    const std::vector<std::string> names = bindFields(c, {"initial_weights", "update"});
    c.def_readwrite("initial_weights", &T::initial_weights, "RbfInitialWeights (default uniform)")
        .def_readwrite("update", &T::update, "RbfUpdate (default per_step)");
    withFields(c, names);
  }
  {
    using T = RbfBsmcParams<double>;
    py::class_<T> c(m, "RbfBsmcParams", "RBF-BSMC's parameters: the BSMC position gains and the RBF network's.");
    c.def_readwrite("position", &T::position, "BsmcPositionGains").def_readwrite("rbf", &T::rbf, "RbfParams");
    withFields(c, {"position", "rbf"});
  }
  {
    using T = RobustRbfParams<double>;
    py::class_<T> c(m, "RobustRbfParams",
                    "The robust RBF estimator of rbf_bsmc_robust (robust_rbf.hpp, `gains.rbf_robust`): the paper's\n"
                    "network with a normalised learning rate, projection, leakage, dead zone and anti-windup. A value\n"
                    "<= 0 for bandwidth or boundary_layer, < 0 for leakage or bound means derived (derive_defaults).");
    std::vector<std::string> names =
        bindFields(c, {"bandwidth", "leakage", "bound", "initial_weights", "learning", "boundary_layer"});
    c.def_readwrite("bandwidth", &T::bandwidth, "[rad/s] (default 0: min(attitude bandwidth / 5, 0.1 / dt))")
        .def_readwrite("leakage", &T::leakage, "[1/s] (default -1: bandwidth / 100; 0: none)")
        .def_property("bound", vget(&T::bound), vset(&T::bound),
                      "[m/s^2] per axis (default -1: the disturbance the vehicle can reject)")
        .def_readwrite("initial_weights", &T::initial_weights, "RbfInitialWeights (default zero)")
        .def_readwrite("learning", &T::learning, "RbfLearning (default prediction)")
        .def_readwrite("boundary_layer", &T::boundary_layer,
                       "the position loop's epsilon [m/s], replaces position.epsilon (default 0: the rule)")
        .def_readwrite("delta", &T::delta, "keeps the normalisation finite far from every centre (default 1e-6)");
    names.emplace_back("delta");  // no scenario key
    withFields(c, names);
  }
  {
    using T = BsmcEstimatorParams<double, RobustRbfParams<double>>;
    py::class_<T> c(m, "RbfBsmcRobustParams", "rbf_bsmc_robust's parameters: the BSMC position gains and the robust RBF's.");
    c.def_readwrite("position", &T::position, "BsmcPositionGains").def_readwrite("estimator", &T::estimator, "RobustRbfParams");
    withFields(c, {"position", "estimator"});
  }
  {
    using T = ObserverParams<double>;
    py::class_<T> c(m, "ObserverParams",
                    "The extended-state observer of bsmc_dob (disturbance_observer.hpp, `gains.dob`): both poles at\n"
                    "-bandwidth on the velocity model v_dot = a + D. A value <= 0 for bandwidth or boundary_layer,\n"
                    "< 0 for bound means derived (derive_defaults), by the robust RBF's rules.");
    const std::vector<std::string> names = bindFields(c, {"bandwidth", "bound", "boundary_layer"});
    c.def_readwrite("bandwidth", &T::bandwidth, "[rad/s] (default 0: min(attitude bandwidth / 5, 0.1 / dt))")
        .def_property("bound", vget(&T::bound), vset(&T::bound),
                      "[m/s^2] per axis (default -1: the disturbance the vehicle can reject)")
        .def_readwrite("boundary_layer", &T::boundary_layer,
                       "the position loop's epsilon [m/s], replaces position.epsilon (default 0: the rule)");
    withFields(c, names);
  }
  {
    using T = BsmcEstimatorParams<double, ObserverParams<double>>;
    py::class_<T> c(m, "BsmcDobParams", "bsmc_dob's parameters: the BSMC position gains and the observer's.");
    c.def_readwrite("position", &T::position, "BsmcPositionGains").def_readwrite("estimator", &T::estimator, "ObserverParams");
    withFields(c, {"position", "estimator"});
  }
  {
    using T = SmcPositionController<double>::Params;
    py::class_<T> c(m, "SmcParams",
                    "Gains of the first-order sliding-mode baseline `smc`: s = e_dot + lambda e,\n"
                    "U = xi_d_ddot - lambda e_dot - k_s sg(s, epsilon) - k_p s (smc_position.hpp).");
    withFields(c, bindFields(c));
  }
  {
    using T = MpcPositionController<double>::Params;
    py::class_<T> c(m, "MpcParams", "Parameters of the box-constrained linear MPC baseline `mpc` (mpc_position.hpp).");
    withFields(c, bindFields(c));
  }
}

/// References, leader and formation.
void bindReferences(py::module_& m) {
  using V3 = Vec3<double>;
  {
    using T = TranslationalReference<double>;
    py::class_<T> c(m, "TranslationalReference", "Desired translational motion of one UAV (world frame).");
    c.def_property("position", vget(&T::position), vset(&T::position), "xi_d [m]")
        .def_property("velocity", vget(&T::velocity), vset(&T::velocity), "xi_d_dot [m/s]")
        .def_property("acceleration", vget(&T::acceleration), vset(&T::acceleration), "xi_d_ddot [m/s^2]");
    withFields(c, {"position", "velocity", "acceleration"});
  }
  {
    using T = LeaderSample<double>;
    py::class_<T> c(m, "LeaderSample", "The leader's pose and its derivatives at one instant (world frame).");
    c.def_property("position", vget(&T::position), vset(&T::position), "xi_L [m]")
        .def_property("velocity", vget(&T::velocity), vset(&T::velocity), "[m/s]")
        .def_property("acceleration", vget(&T::acceleration), vset(&T::acceleration), "[m/s^2]")
        .def_readwrite("yaw", &T::yaw, "psi_L [rad]")
        .def_readwrite("yaw_rate", &T::yaw_rate, "[rad/s]")
        .def_readwrite("yaw_acceleration", &T::yaw_acceleration, "[rad/s^2]");
    withFields(c, {"position", "velocity", "acceleration", "yaw", "yaw_rate", "yaw_acceleration"});
  }
  {
    using T = FollowerReference<double>;
    py::class_<T> c(m, "FollowerReference", "The desired motion of one follower (eq. 3): translation and yaw.");
    c.def_readwrite("translation", &T::translation, "TranslationalReference for the position loop")
        .def_readwrite("yaw", &T::yaw, "psi_d [rad]")
        .def_readwrite("yaw_rate", &T::yaw_rate, "[rad/s]")
        .def_readwrite("yaw_acceleration", &T::yaw_acceleration, "[rad/s^2]");
    withFields(c, {"translation", "yaw", "yaw_rate", "yaw_acceleration"});
  }
  m.def("follower_reference",
        [](const LeaderSample<double>& leader, const V3& delta) { return followerReference<double>(leader, delta); },
        py::arg("leader"), py::arg("delta"),
        "eq. 3 and its first two time derivatives: xi_i^d = Rot_z(psi_L) Delta_i + xi_L, psi_i^d = psi_L,\n"
        "for the leader sample and the offset delta (Delta_i, leader frame) [m].");

  {
    using T = SpiralTrajectory<double>;
    py::class_<T> c(m, "SpiralTrajectory",
                    "Scenario 1 of the paper (eq. 30): x = cx + r cos(w t + phase), y = cy + r sin(w t + phase),\n"
                    "z = cz + climb_rate t, psi = w t + phase + yaw_offset, w = 2 pi / period.");
    const std::vector<std::string> names = bindFields(c);
    c.def("__call__", &T::operator(), py::arg("t"), "The LeaderSample at time t [s].");
    withFields(c, names);
  }
  {
    using T = HarmonicTerm<double>;
    py::class_<T> c(m, "HarmonicTerm", "One term amplitude * sin(angular_frequency * t + phase).");
    withFields(c, bindFields(c));
  }
  {
    using T = YawMode<double>;
    py::class_<T> c(m, "YawMode", "Yaw of the leader: the heading of the horizontal velocity, or a fixed angle.");
    c.def_readwrite("heading", &T::heading, "psi = atan2(y_dot, x_dot) (default True)")
        .def_readwrite("fixed", &T::fixed, "[rad], when not heading");
    withFields(c, {"heading", "fixed"});
  }
  {
    using T = HarmonicTrajectory<double>;
    py::class_<T> c(m, "HarmonicTrajectory",
                    "Each axis is offset + a sum of sines (HarmonicTerm); the authors' Scenario 2 path is one.");
    c.def_property("offset", vget(&T::offset), vset(&T::offset), "[m]")
        .def_property("x", [](const T& h) { return h.axis[0]; }, [](T& h, std::vector<HarmonicTerm<double>> v) { h.axis[0] = std::move(v); }, "terms of x")
        .def_property("y", [](const T& h) { return h.axis[1]; }, [](T& h, std::vector<HarmonicTerm<double>> v) { h.axis[1] = std::move(v); }, "terms of y")
        .def_property("z", [](const T& h) { return h.axis[2]; }, [](T& h, std::vector<HarmonicTerm<double>> v) { h.axis[2] = std::move(v); }, "terms of z")
        .def_readwrite("yaw", &T::yaw, "YawMode")
        .def_static("inspection_path", &T::inspectionPath, "The authors' Scenario 2 inspection path (docs/authors_code.md, section Scenario 2).")
        .def("__call__", &T::operator(), py::arg("t"), "The LeaderSample at time t [s].");
    withFields(c, {"offset", "x", "y", "z", "yaw"});
  }
  {
    using T = WaypointTrajectory<double>;
    py::class_<T>(m, "WaypointTrajectory",
                  "Piecewise path through points, minimum-jerk legs s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 (at rest\n"
                  "at every point, peak speed `speed`), turning in place to face each leg with heading yaw.")
        .def(py::init([](const std::vector<V3>& points, double speed, const py::object& yaw, double turn_rate) {
               if (points.size() < 2) throw py::value_error("WaypointTrajectory: at least 2 points");
               if (!(speed > 0) || !(turn_rate > 0)) throw py::value_error("WaypointTrajectory: speed and turn_rate must be > 0");
               return T::make(points, speed, yaw.is_none() ? YawMode<double>{} : yaw.cast<YawMode<double>>(), turn_rate);
             }),
             py::arg("points"), py::arg("speed") = 1.0, py::arg("yaw") = py::none(), py::arg("turn_rate") = 1.0,
             "points [m], speed [m/s] (peak of each leg), yaw (YawMode; None: YawMode(), the heading),\n"
             "turn_rate [rad/s] (peak).")
        .def("end_time", &T::endTime, "Total time of the path [s]; after it the leader holds the last point.")
        .def("__call__", &T::operator(), py::arg("t"), "The LeaderSample at time t [s].");
  }
  {
    using T = HoverTrajectory<double>;
    py::class_<T> c(m, "HoverTrajectory", "A fixed pose.");
    const std::vector<std::string> names = bindFields(c);
    c.def("__call__", &T::operator(), py::arg("t"), "The LeaderSample at time t [s].");
    withFields(c, names);
  }
  {
    using T = SeriesTrajectory<double>;
    py::class_<T>(m, "SeriesTrajectory",
                  "A sampled path (leader type series): the C2 not-a-knot cubic spline through the samples of a\n"
                  "CSV file t,x,y,z[,yaw]; before the first sample the first one held, after the last the last one,\n"
                  "at rest. Built by the scenario loader (Scenario.leader()).")
        .def("start_time", [](const T& s) { return s.spline ? s.spline->firstTime() : 0.0; }, "The first sample's time [s].")
        .def("end_time", [](const T& s) { return s.spline ? s.spline->lastTime() : 0.0; }, "The last sample's time [s].")
        .def("__call__", &T::operator(), py::arg("t"), "The LeaderSample at time t [s].");
  }
}

/// Formation changes (schedule.hpp) and the ground (ground.hpp).
void bindScheduleAndGround(py::module_& m) {
  {
    using T = OffsetSample<double>;
    py::class_<T> c(m, "OffsetSample", "One offset Delta_i(t) and its time derivatives.");
    c.def_property("delta", vget(&T::delta), vset(&T::delta), "[m]")
        .def_property("velocity", vget(&T::velocity), vset(&T::velocity), "[m/s]")
        .def_property("acceleration", vget(&T::acceleration), vset(&T::acceleration), "[m/s^2]")
        .def_readwrite("moving", &T::moving, "False while the offset is held (derivatives exactly zero)");
    withFields(c, {"delta", "velocity", "acceleration", "moving"});
  }
  {
    using T = FormationChange<double>;
    py::class_<T> c(m, "FormationChange", "One formation change: from start, the offsets move to `offsets` over `transition`.");
    c.def_readwrite("start", &T::start, "[s]")
        .def_readwrite("transition", &T::transition, "[s], > 0")
        .def_readwrite("offsets", &T::offsets, "the new Delta_i, one per UAV [m]");
    withFields(c, {"start", "transition", "offsets"});
  }
  {
    using T = FormationSchedule<double>;
    py::class_<T> c(m, "FormationSchedule",
                    "The offsets over time: `initial`, then each change along the 7th-order smoothstep.");
    c.def_readwrite("initial", &T::initial, "offsets before the first change [m]")
        .def_readwrite("changes", &T::changes, "FormationChange list")
        .def("valid", &T::valid)
        .def("offset", &T::offset, py::arg("uav"), py::arg("t"), "OffsetSample of UAV `uav` (0-based) at time t [s].");
    withFields(c, {"initial", "changes"});
  }
  m.def("follower_reference",
        [](const LeaderSample<double>& leader, const OffsetSample<double>& offset) { return followerReference(leader, offset); },
        py::arg("leader"), py::arg("offset"),
        "eq. 3 with a moving offset Delta(t) (an OffsetSample): xi_d = Rot_z(psi_L) Delta(t) + xi_L and its\n"
        "first two time derivatives; a held offset gives exactly follower_reference(leader, delta).");
  {
    using T = GroundParams<double>;
    py::class_<T> c(m, "GroundParams", "Ground contact: the plane z = 0 stops a UAV (off by default).");
    withFields(c, bindFields(c));  // enabled (plant.ground), crash_speed (plant.ground_crash_speed)
  }
}

/// Wind.
void bindWind(py::module_& m) {
  {
    using T = WindComponent<double>;
    py::class_<T> c(m, "WindComponent",
                    "One wind component, a force [N] in the world frame. By type: constant A; step A for t >= start;\n"
                    "rectangle A on [start, start + duration); one_minus_cosine (full) A/2 (1 - cos(2 pi tau / duration))\n"
                    "on [0, duration] with tau = t - start, (half) A/2 (1 - cos(pi tau / duration)) then A; sine\n"
                    "A sin(angular_frequency t + phase).");
    c.def_readwrite("type", &T::type, "WindType")
        .def_property("amplitude", vget(&T::amplitude), vset(&T::amplitude), "A [N]")
        .def_readwrite("start", &T::start, "[s]")
        .def_readwrite("duration", &T::duration, "[s], rectangle and 1-cosine")
        .def_readwrite("wavelength", &T::wavelength, "GustWavelength")
        .def_readwrite("angular_frequency", &T::angular_frequency, "[rad/s], sine")
        .def_readwrite("phase", &T::phase, "[rad], sine")
        .def("__call__", &T::operator(), py::arg("t"), "The component's force at time t [N].");
    withFields(c, {"type", "amplitude", "start", "duration", "wavelength", "angular_frequency", "phase"});
  }
  {
    using T = Wind<double>;
    py::class_<T>(m, "Wind", "A sum of wind components: wind(t) is the force [N] at time t [s].")
        .def(py::init([](const std::vector<WindComponent<double>>& c) { return T{c}; }),
             py::arg("components") = std::vector<WindComponent<double>>{})
        .def_readwrite("components", &T::components, "the WindComponent list")
        .def("scale", &T::scale, py::arg("k"), "Multiplies every component's amplitude by k.")
        .def("__call__", &T::operator(), py::arg("t"), "The force at time t [N].");
  }
}

/// Formulas.
void bindFormulas(py::module_& m) {
  using V3 = Vec3<double>;
  {
    using T = AttitudeCommand<double>;
    py::class_<T> c(m, "AttitudeCommand", "Converter output (eq. 19).");
    c.def_readwrite("phi", &T::phi, "phi_d [rad]")
        .def_readwrite("theta", &T::theta, "theta_d [rad]")
        .def_readwrite("psi", &T::psi, "psi_d [rad] (passed through)")
        .def_readwrite("thrust", &T::thrust, "ft [N]")
        .def_readwrite("status", &T::status, "ConverterStatus");
    withFields(c, {"phi", "theta", "psi", "thrust", "status"});
  }
  m.def("convert_to_attitude",
        [](double mass, double gravity, const V3& U, double psi_d, double threshold) {
          return convertToAttitude<double>(mass, gravity, U, psi_d, threshold);
        },
        py::arg("mass"), py::arg("gravity"), py::arg("U"), py::arg("psi_d"), py::arg("singular_threshold") = 1e-9,
        "eq. 19: theta_d = atan((ux cos psi_d + uy sin psi_d) / (uz + g)),\n"
        "phi_d = atan(cos theta_d (ux sin psi_d - uy cos psi_d) / (uz + g)), ft = m (uz + g) / (cos phi_d cos theta_d).");
  m.def("thrust_direction", &thrustDirection<double>, py::arg("euler"),
        "Body z axis in the world frame, R(phi, theta, psi) e3 (ZYX Euler angles), as in eq. 2.");
  m.def("sg", [](double x, double epsilon) { return sg(x, epsilon); }, py::arg("x"), py::arg("epsilon"),
        "The saturation of every sliding-mode law (after eq. 8): x/epsilon for |x| <= epsilon, sign(x) outside.");
  m.def("derive_seed", &deriveSeed, py::arg("base"), py::arg("stream"),
        "A seed derived from a base seed and a stream index (a UAV or a run id), as formation_sim derives them.");
}

}  // namespace

/// A link's and the coupling's parameters (network.hpp, coupling.hpp): the scenario's
/// `network.leader`, `network.neighbours` and `formation.coupling`, from their field tables.
void bindNetwork(py::module_& m) {
  py::enum_<Prediction>(m, "Prediction", "What a receiver does with its last message until the next (`network.prediction`).")
      .value("hold", Prediction::hold, "uses it as it is")
      .value("extrapolate", Prediction::extrapolate,
             "the leader's state at constant acceleration, a neighbour's at constant velocity");
  {
    using T = BurstChannel;
    py::class_<T> c(m, "BurstChannel",
                    "A Gilbert-Elliott two-state channel (`network.leader.burst`, network.hpp): per message sent\n"
                    "good -> bad with p_enter, bad -> good with p_leave; a message sent in the bad state is lost with loss.");
    const std::vector<std::string> names = bindFields(c);
    c.def("stationary_loss", &T::stationaryLoss, "The long-run fraction of messages lost: p_enter / (p_enter + p_leave) * loss.");
    withFields(c, names);
  }
  {
    using T = LinkModel;
    py::class_<T> c(m, "LinkModel",
                    "A radio link's parameters (`network.leader`, `network.neighbours`, network.hpp). Defaults: 50 Hz,\n"
                    "no delay, nothing lost, no range limit.");
    std::vector<std::string> names = bindFields(c);
    c.def_readwrite("has_burst", &T::has_burst, "use burst instead of loss (default False)")
        .def_readwrite("burst", &T::burst, "BurstChannel, used when has_burst")
        .def("max_delay", &T::maxDelay, "latency + jitter [s]: the longest delay a message can take")
        .def("channel_loss", &T::channelLoss, "The long-run fraction of messages the channel loses (in range).")
        .def("validate", [](const T& t, double step, const std::string& section) {
          const ParamError e = validateLink(t, section.c_str(), step);
          if (!e.ok()) throw py::value_error(sim::paramErrorMessage(e));
        }, py::arg("step"), py::arg("section") = "network.leader",
             "Checks the link with formation_sim's rules (rates > 0, delays >= 0, probabilities in [0, 1],\n"
             "range > 0, at most 65536 messages in flight at `step` [s]); raises ValueError naming SECTION.KEY.");
    names.emplace_back("has_burst");
    names.emplace_back("burst");
    withFields(c, names);
  }
  {
    using T = CouplingParams<double>;
    py::class_<T> c(m, "CouplingParams",
                    "Formation keeping from neighbours (`formation.coupling`, coupling.hpp): the corrections of a UAV's\n"
                    "reference toward its offsets from what it heard of its neighbours. Defaults: no correction.");
    const std::vector<std::string> names = bindFields(c);
    c.def("validate", [](const T& t) {
      const ParamError e = validateCoupling(t);
      if (!e.ok()) throw py::value_error(sim::paramErrorMessage(e));
    }, "Checks the gains with formation_sim's rules; raises ValueError naming formation.coupling.KEY.");
    withFields(c, names);
  }
}

void bindLibrary(py::module_& m) {
  bindEnums(m);
  bindVehicleAndPlant(m);
  bindGains(m);
  bindReferences(m);
  bindScheduleAndGround(m);
  bindWind(m);
  bindFormulas(m);
  bindNetwork(m);
}

}  // namespace formation::python
