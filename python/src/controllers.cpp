// UavModel / UavData / step for each position controller (closed_loop.hpp), one UAV at a time.
#include <cctype>
#include <string>
#include <type_traits>

#include "common.hpp"
#include "scenario.hpp"
#include "simulation.hpp"
#include "text.hpp"

namespace formation::python {

namespace sim = formation::sim;

namespace {

/// A Python callable wind: f(t) -> force [N] (3 numbers). Slow (a Python call per integrator
/// stage); formation.Wind runs in C++.
struct PyWind {
  py::function f;
  Vec3<double> operator()(double t) const {
    const py::object v = f(t);
    try {
      return v.cast<Vec3<double>>();
    } catch (const py::cast_error&) {
      throw py::type_error("step: the wind callable must return 3 numbers (a force [N]), got a " +
                           py::str(py::type::handle_of(v).attr("__name__")).cast<std::string>());
    }
  }
};

/// One step with the wind given as a Wind, None (no wind) or a Python callable t -> force.
/// The library's checks (formation/validate.hpp, the scenario loader's rules): ValueError
/// naming the scenario key, before anything could hang (10**9 substeps) or crash (neurons -1).
/// The values left to be derived pass (validateParameters): make_data derives them unless the
/// model's auto_derive is off, which flies them as they are.
template <class C> void validateOrRaise(const UavModel<C>& model) {
  const ParamError e = validateParameters(model);
  if (!e.ok()) throw py::value_error(sim::paramErrorMessage(e));
}

template <class C>
StepReport stepAs(py::handle model, py::handle data, const FollowerReference<double>& ref, py::handle wind, double t) {
  const auto& mdl = model.cast<const UavModel<C>&>();
  validateOrRaise(mdl);
  if (!py::isinstance<UavData<C>>(data))
    throw py::type_error(std::string("step: the data is not a UavData of ") + C::name + " (use model.make_data)");
  auto& d = data.cast<UavData<C>&>();
  if (wind.is_none()) return step(mdl, d, ref, NoWind<double>{}, t);
  if (py::isinstance<Wind<double>>(wind)) return step(mdl, d, ref, wind.cast<const Wind<double>&>(), t);
  if (PyCallable_Check(wind.ptr())) return step(mdl, d, ref, PyWind{py::reinterpret_borrow<py::function>(wind)}, t);
  throw py::type_error("step: wind must be a formation.Wind, None or a callable t -> force [N]");
}

/// A model's auto_derive flag (instance attribute `_auto_derive`, default True).
bool autoDerive(const py::object& self) {
  const py::dict d = self.attr("__dict__");
  return !d.contains("_auto_derive") || d["_auto_derive"].cast<bool>();
}

using StepFn = StepReport (*)(py::handle, py::handle, const FollowerReference<double>&, py::handle, double);
struct StepEntry {
  PyTypeObject* model_type;
  StepFn fn;
};
/// Model type -> its step: one bound `step` that dispatches on the model's exact type (an
/// overload per controller and wind kind costs microseconds of overload resolution per call).
std::vector<StepEntry>& stepDispatch() {
  static std::vector<StepEntry> table;
  return table;
}

constexpr const char* kDeriveDefaultsDoc =
    "Fills, in place, every value left to be derived (closed_loop.hpp deriveDefaults), as formation_sim\n"
    "does before it flies: with attitude.design robust and attitude.bandwidth 0, the inner loop's\n"
    "bandwidth min(30, 0.1 / h, 0.35 / (lag + h / 2)) (h = dt / attitude_substeps, lag = the rotors'\n"
    "time constant when plant.has_rotors plus the sensor delay); for rbf_bsmc_robust and bsmc_dob the\n"
    "estimator's bandwidth, leakage, boundary layer (copied to position.epsilon) and bound. Explicit\n"
    "values are kept; a no-op for the paper's controllers with the paper's attitude loop.";

/// The class-name suffix of a controller: its name in CamelCase (rbf_bsmc_robust: RbfBsmcRobust).
std::string camelCase(const char* name) {
  std::string out;
  bool upper = true;
  for (const char* p = name; *p; ++p) {
    if (*p == '_') {
      upper = true;
      continue;
    }
    out += upper ? static_cast<char>(std::toupper(static_cast<unsigned char>(*p))) : *p;
    upper = false;
  }
  return out;
}

/// `position`'s doc: the parameters' Python class and the first line of its doc (library.cpp
/// binds every C::Params before the controllers).
template <class C> std::string paramsDoc() {
  const py::object cls = py::type::of<typename C::Params>();
  const std::string doc = py::str(cls.attr("__doc__")).cast<std::string>();
  return py::str(cls.attr("__name__")).cast<std::string>() + ": " + doc.substr(0, doc.find('\n'));
}

/// The parameters of a controller whose Params library.cpp does not bind (a test build's,
/// registry.hpp): a class `<Name>Params` made at its defaults, without attributes.
template <class C> void bindOtherParams(py::module_& m, const std::string& suffix) {
  using P = typename C::Params;
  if (py::detail::get_type_info(typeid(P))) return;
  py::class_<P> cls(m, (suffix + "Params").c_str(),
                    (std::string(C::name) + "'s parameters, made from the scenario's gains (its attributes are not bound).")
                        .c_str());
  cls.attr("_fields") = py::tuple();
  cls.def(py::init<>())
      .def("__copy__", [](const P& p) { return P(p); })
      .def("__deepcopy__", [](const P& p, py::dict) { return P(p); }, py::arg("memo"));
}

template <class C> void bindController(py::module_& m) {
  using Model = UavModel<C>;
  using Data = UavData<C>;
  const std::string suffix = camelCase(C::name);
  bindOtherParams<C>(m, suffix);
  const std::string params_doc = paramsDoc<C>();
  const std::string model_name = "UavModel" + suffix, data_name = "UavData" + suffix;
  // The data first: the model's make_data names its type in its signature.
  py::class_<Data> data(m, data_name.c_str(),
                        ("The mutable side of one UAV with " + std::string(C::name) +
                         ": the vehicle's state, the controller's memory and the last step's signals.")
                            .c_str());
  data.def_readwrite("state", &Data::state, "QuadrotorState of the simulated vehicle")
      .def_property_readonly("U", [](const Data& d) { return d.position_output.U; },
                             "commanded acceleration of the last step (eq. 8) [m/s^2]")
      .def_property_readonly("D_hat", [](const Data& d) { return d.position_output.D_hat; },
                             "disturbance estimate of the last step as an acceleration [m/s^2]; the force is m D_hat")
      .def_property_readonly("s", [](const Data& d) { return d.position_output.s; },
                             "sliding variable of the last step (eq. 9; zero for MPC)")
      .def_property_readonly("control_status", [](const Data& d) { return d.position_output.status; })
      .def_property_readonly("iterations", [](const Data& d) { return d.position_output.iterations; },
                             "solver iterations of the last step (0 for closed-form laws)")
      .def_readwrite("command", &Data::command, "AttitudeCommand: the converter's output (eq. 19)")
      .def_readwrite("input", &Data::input, "QuadrotorInput applied at the last substep (thrust after limits)")
      .def_property_readonly("attitude_reference",
                             [](const Data& d) {
                               py::dict r;
                               r["angle"] = d.attitude_reference.angle;
                               r["rate"] = d.attitude_reference.rate;
                               r["acceleration"] = d.attitude_reference.acceleration;
                               return r;
                             },
                             "The attitude loop's reference at the last substep: angle [rad], rate [rad/s],\n"
                             "acceleration [rad/s^2].")
      .def("copy", [](const Data& d) { return Data(d); }, "An independent copy (e.g. to branch a simulation).");
  if constexpr (std::is_same_v<C, RbfBsmcd>) {
    data.def_property_readonly("weights", [](const Data& d) { return Eigen::MatrixXd(d.controller.W1); },
                               "The RBF weights W_hat (neurons x 3), Algorithm 1's W1.");
    data.def_property_readonly("hidden", [](const Data& d) { return Eigen::VectorXd(d.controller.h); },
                               "The hidden layer h of the last update (eq. 11).");
  }

  py::class_<Model> model(m, model_name.c_str(), py::dynamic_attr(),
                          ("Every parameter of one UAV in closed loop with " + std::string(C::name) +
                           " (closed_loop.hpp): vehicle, plant, attitude gains, the position controller's\n"
                           "parameters and the position-loop step dt [s]. Constant while flying (Data holds the state).")
                              .c_str());
  model.def(py::init<>())
      .def_readwrite("vehicle", &Model::vehicle, "QuadrotorParams (defaults: paper Table 1)")
      .def_readwrite("plant", &Model::plant, "PlantOptions: coupling, thrust limits, substeps, integrator")
      .def_readwrite("attitude", &Model::attitude, "AttitudeGains (defaults: paper Table 2)")
      .def_readwrite("position", &Model::position, params_doc.c_str())
      .def_readwrite("dt", &Model::dt, "position-loop step [s] (default 0.01)")
      .def_readwrite("ground", &Model::ground, "GroundParams: ground contact (off by default)")
      .def_readwrite("sensors", &Model::sensors, "SensorParams: what the controllers measure (default: the exact state)")
      .def_property_readonly_static("controller", [](py::object) { return std::string(C::name); },
                                    "The controller's name in scenario files and CSVs.")
      .def_property_readonly_static("has_estimator", [](py::object) { return C::has_estimator; },
                                    "Whether position_output.D_hat is a disturbance estimate.")
      .def("make_data",
           [](py::object self, const py::object& initial, std::uint64_t seed) {
             Model& mdl = self.cast<Model&>();
             if (autoDerive(self)) deriveDefaults(mdl);
             validateOrRaise(mdl);
             return makeUavData(mdl, initial.is_none() ? QuadrotorState<double>{} : initial.cast<QuadrotorState<double>>(),
                                seed);
           },
           py::arg("initial") = py::none(), py::arg("seed") = 1,
           "The data (state and controller memory) for the initial state (a QuadrotorState; None: at rest\n"
           "at the origin); `seed` feeds the controller's random choices (the RBF weights). Unless\n"
           "auto_derive is False, it first fills the values left to be derived (derive_defaults(), in place),\n"
           "as formation_sim does before it flies. Raises ValueError on a bad parameter (model.validate()).")
      .def_property("auto_derive", [](py::object self) { return autoDerive(self); },
                    [](py::object self, bool on) { self.attr("__dict__")["_auto_derive"] = on; },
                    "Whether make_data() calls derive_defaults() first (default True; UavModel(controller,\n"
                    "derive=False) or auto_derive = False flies the values as they are: a robust estimator with\n"
                    "its bandwidth left at 0 then never learns).")
      .def("derive_defaults", [](Model& mdl) { deriveDefaults(mdl); }, kDeriveDefaultsDoc)
      .def("validate", [](const Model& mdl) { validateOrRaise(mdl); },
           "Checks every parameter with formation_sim's rules (formation/validate.hpp, INTERFACES.md\n"
           "\"Limits\") and what is derived from them; raises ValueError naming the scenario key\n"
           "(e.g. 'plant.rotors.max_thrust: expected a number > 0 (N per rotor), got nan'). make_data and\n"
           "step call it too.");
  model.attr("_fields") = py::make_tuple("vehicle", "plant", "attitude", "position", "dt", "ground", "sensors");

  stepDispatch().push_back({reinterpret_cast<PyTypeObject*>(model.ptr()), &stepAs<C>});
  py::dict types = m.attr("model_types");
  types[C::name] = model;
}

template <class C> py::object scenarioModel(const sim::Scenario& s) { return py::cast(sim::uavModelFor<C>(s)); }

}  // namespace

py::object scenarioUavModel(const sim::Scenario& s, const std::string& controller) {
  py::object model;
  if (visitController<double>(controller.c_str(), [&](auto tag) { model = scenarioModel<typename decltype(tag)::type>(s); }))
    return model;
  throw py::value_error("unknown controller '" + controller + "' (known: " + sim::join(sim::allControllers()) + ")");
}

void bindControllers(py::module_& m) {
  py::class_<StepReport> report(m, "StepReport", "Result of one closed-loop step.");
  report.def_readonly("finite", &StepReport::finite,
                      "the state and every signal of the step (U, D_hat, thrust, torques) are finite")
      .def_readonly("converter", &StepReport::converter, "ConverterStatus")
      .def_readonly("control", &StepReport::control, "ControlStatus")
      .def_readonly("thrust_limited", &StepReport::thrust_limited, "thrust was clamped at some substep")
      .def_readonly("tilt_limited", &StepReport::tilt_limited, "the converter's tilt limit changed the demand")
      .def_readonly("rotor_saturated", &StepReport::rotor_saturated, "a rotor saturated at some substep (plant.rotors)")
      .def_readonly("ground_crash", &StepReport::ground_crash, "reached the ground faster than model.ground.crash_speed")
      .def_readonly("impact_speed", &StepReport::impact_speed, "[m/s] the crash's touch-down speed (when ground_crash)");
  report.attr("_fields") = py::make_tuple("finite", "converter", "control", "thrust_limited", "tilt_limited",
                                          "rotor_saturated", "ground_crash", "impact_speed");

  // One UavModel/UavData pair per controller of the registry (include/formation/registry.hpp),
  // model_types (name -> model class, for formation.UavModel) filled on the way.
  m.attr("model_types") = py::dict();
  forEachController<double>([&](auto tag) { bindController<typename decltype(tag)::type>(m); });
  m.def("derive_defaults",
        [](py::object model) {
          for (const auto& e : stepDispatch())
            if (PyObject_IsInstance(model.ptr(), reinterpret_cast<PyObject*>(e.model_type)) == 1) {
              model.attr("derive_defaults")();
              return;
            }
          throw py::type_error("derive_defaults: the model is not a UavModel (use formation.UavModel(controller))");
        },
        py::arg("model"),
        (std::string("The same as model.derive_defaults(), for any UavModel. ") + kDeriveDefaultsDoc).c_str());
  m.def("step",
        [](py::handle model, py::handle data, const FollowerReference<double>& reference, py::handle wind, double t) {
          for (const auto& e : stepDispatch())
            if (Py_TYPE(model.ptr()) == e.model_type) return e.fn(model, data, reference, wind, t);
          for (const auto& e : stepDispatch())  // a Python subclass of a model type
            if (PyObject_IsInstance(model.ptr(), reinterpret_cast<PyObject*>(e.model_type)) == 1)
              return e.fn(model, data, reference, wind, t);
          throw py::type_error("step: the model is not a UavModel (use formation.UavModel(controller))");
        },
        py::arg("model"), py::arg("data"), py::arg("reference"), py::arg("wind"), py::arg("t"),
        "Advances one UAV by one position-loop step dt from time t [s] (closed_loop.hpp): position loop\n"
        "(eqs. 5-15) with its estimator, converter (eq. 19), attitude loop (eqs. 20-29) and plant (eq. 2)\n"
        "at dt / attitude_substeps. `wind` is a Wind (C++), None (no wind), or a Python callable t -> force\n"
        "[N] (much slower). Returns a StepReport; the data holds the new state and the step's signals.");
}

}  // namespace formation::python
