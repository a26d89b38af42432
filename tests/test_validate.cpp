// formation/validate.hpp: the checks of the structs a C++ user fills by hand, with the scenario
// loader's rules and the loader's own use of them (the same message for the same value).
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include <formation/formation.hpp>

#include "param_error_text.hpp"

#ifdef FORMATION_HAVE_SIM_CORE
#include "scenario.hpp"
#include "simulation.hpp"
#endif

using namespace formation;

namespace {
using testing::message;
using testing::key;
}  // namespace

TEST_CASE("every controller's default model passes the checks", "[validate]") {
  CHECK(validateModel(UavModel<RbfBsmcd>{}).ok());
  CHECK(validateModel(UavModel<Bsmcd>{}).ok());
  CHECK(validateModel(UavModel<Smcd>{}).ok());
  CHECK(validateModel(UavModel<Mpcd>{}).ok());
  UavModel<RbfBsmcRobustd> robust;
  CHECK(validateParameters(robust).ok());  // the "derive" values are what a scenario file may hold
  deriveDefaults(robust);
  CHECK(validateModel(robust).ok());
  UavModel<BsmcDobd> dob;
  deriveDefaults(dob);
  CHECK(validateModel(dob).ok());
  CHECK(validateModel(UavModel<RbfBsmcf>{}).ok());
}

// A model flown without deriveDefaults flies another law silently (the robust estimator with
// its bandwidth left at 0 never learns): validateModel refuses it, naming deriveDefaults.
TEST_CASE("validateModel refuses a model whose derived values were never filled", "[validate]") {
  const std::string derive = "the value deriveDefaults(model) fills in (call it after filling the model, before making its data)";
  UavModel<RbfBsmcRobustd> robust;
  CHECK(message(validateModel(robust)) == "gains.rbf_robust.bandwidth: expected " + derive + ", got 0");
  CHECK(message(validateDerived(controllerModel(robust))) == message(validateModel(robust)));
  robust.position.estimator.bandwidth = 0.4;  // given: the next derived value is reported
  CHECK(message(validateModel(robust)) == "gains.rbf_robust.leakage: expected " + derive + ", got -1");
  robust.position.estimator.leakage = 0;
  CHECK(key(validateModel(robust)) == "gains.rbf_robust.boundary_layer");
  robust.position.estimator.boundary_layer = 0.1;  // not the position loop's epsilon (0.05)
  CHECK(key(validateModel(robust)) == "gains.rbf_robust.bound");
  robust.position.estimator.bound = Vec3<double>(1, 1, 1);
  CHECK(message(validateModel(robust)).rfind("gains.position.epsilon: expected the estimator's boundary_layer, which "
                                             "deriveDefaults(model) copies to it", 0) == 0);
  deriveDefaults(robust);  // keeps what was given, copies the boundary layer
  CHECK(robust.position.estimator.bandwidth == 0.4);
  CHECK(validateModel(robust).ok());
  CHECK(validateDerived(controllerModel(robust)).ok());

  UavModel<BsmcDobd> dob;
  CHECK(key(validateModel(dob)) == "gains.dob.bandwidth");
  CHECK(validateParameters(dob).ok());
  deriveDefaults(dob);
  CHECK(validateModel(dob).ok());

  // The robust attitude design's bandwidth, for any controller; the paper's design derives nothing.
  UavModel<Bsmcd> bsmc;
  CHECK(validateModel(bsmc).ok());
  bsmc.attitude.design = AttitudeDesign::robust;
  CHECK(message(validateModel(bsmc)) == "gains.attitude.bandwidth: expected " + derive + ", got 0");
  ControllerModel<Bsmcd> cm;
  cm.attitude.design = AttitudeDesign::robust;
  CHECK(key(validateDerived(cm)) == "gains.attitude.bandwidth");
  deriveDefaults(cm);
  CHECK(validateDerived(cm).ok());
  deriveDefaults(bsmc);
  CHECK(validateModel(bsmc).ok());
}

TEST_CASE("a ParamError reads as true in a condition when it is an error", "[validate]") {
  UavModel<Bsmcd> m;
  if (const ParamError e = validateModel(m)) FAIL("a default model is valid: " << message(e));
  m.dt = -1;
  bool refused = false;
  if (const ParamError e = validateModel(m)) refused = key(e) == "dt";
  CHECK(refused);
  CHECK(static_cast<bool>(validateModel(m)) == !validateModel(m).ok());
  CHECK_FALSE(static_cast<bool>(ParamError{}));
  static_assert(!std::is_convertible_v<ParamError, bool>, "explicit: no silent conversion to an integer");
}

// The fields a user set by hand that the step took silently (finite = true, a hang, a crash).
TEST_CASE("bad fields are reported with their scenario key", "[validate]") {
  UavModel<Bsmcd> m;
  m.plant.attitude_substeps = 0;
  CHECK(message(validateModel(m)) == "attitude_substeps: expected an integer from 1 to 10000, got 0");
  m.plant.attitude_substeps = 1000000000;
  CHECK(key(validateModel(m)) == "attitude_substeps");
  m.plant.attitude_substeps = 5;
  m.dt = -1;
  CHECK(message(validateModel(m)) == "dt: expected a number > 0, got -1");
  m.dt = 0.01;
  m.plant.drag = Vec3<double>(-100, -100, -100);
  CHECK(message(validateModel(m)) == "plant.drag: expected 3 numbers >= 0 (N s/m), got -100");
  m.plant.drag = Vec3<double>(0.1, 0.1, 0.1);
  m.plant.mass = 1e-300;  // drag / mass * h = 2e295: the explicit integrator amplifies it
  CHECK(key(validateModel(m)) == "plant.mass");
  m.plant.mass = 0;
  m.vehicle.max_tilt = -1;
  CHECK(key(validateModel(m)) == "vehicle.max_tilt");
  m.vehicle.max_tilt = std::numeric_limits<double>::infinity();  // none
  m.plant.has_rotors = true;
  m.plant.rotors.max_thrust = std::nan("");
  CHECK(message(validateModel(m)) == "plant.rotors.max_thrust: expected a number > 0 (N per rotor), got nan");
  m.plant.rotors.max_thrust = 1e308;  // 4 max_thrust overflows
  CHECK(key(validateModel(m)) == "plant.rotors.max_thrust");
  m.plant.rotors.max_thrust = 6;
  m.plant.rotors.time_constant = -1;
  CHECK(key(validateModel(m)) == "plant.rotors.time_constant");
  m.plant.rotors.time_constant = 0.0125;
  m.sensors.delay = std::nan("");
  CHECK(key(validateModel(m)) == "sensors.delay");
  m.sensors.delay = 1e-12;  // 5e-10 substeps: not a whole number (1, 2, ...) of them
  CHECK(key(validateModel(m)) == "sensors.delay");
  m.sensors.delay = 0.004;  // 2 substeps of 2 ms
  CHECK(validateModel(m).ok());
  m.attitude.filter_frequency = 1e308;
  CHECK(key(validateModel(m)) == "gains.attitude.filter_frequency");

  UavModel<RbfBsmcRobustd> r;
  r.position.estimator.neurons = -1;
  CHECK(message(validateModel(r)) == "gains.rbf_robust.neurons: expected an integer from 1 to 100000, got -1");
  UavModel<RbfBsmcd> p;
  p.position.rbf.b = 1e-200;
  CHECK(key(validateModel(p)) == "gains.rbf.b");
  p.position.rbf.b = 10;
  p.position.rbf.update = RbfUpdate::per_stage;
  CHECK(validateModel(p).ok());
  p.position.rbf.update = static_cast<RbfUpdate>(7);  // not an enumerator (a C caller, a bad cast)
  CHECK(key(validateModel(p)) == "gains.rbf.update");
  UavModel<Mpcd> mpc;
  mpc.position.horizon = 1001;
  CHECK(message(validateModel(mpc)) == "gains.mpc.horizon: expected an integer from 1 to 1000, got 1001");
  UavModel<BsmcDobd> d;
  d.position.estimator.bound = Vec3<double>(1, std::nan(""), 1);
  CHECK(key(validateModel(d)) == "gains.dob.bound");
}

TEST_CASE("the Dryden filters and the sensor delay in substeps are checked for the substep", "[validate]") {
  DrydenParams<double> dry;
  CHECK(validateDryden(dry, 0.002, 3).ok());
  dry.airspeed = 1e300;
  CHECK(key(validateDryden(dry, 0.002, 3)) == "wind[3].airspeed");
  dry.airspeed = 5;
  dry.length_scale = Vec3<double>(100, 1e-300, 100);
  CHECK(key(validateDryden(dry, 0.002, 0)) == "wind[0].length_scale");
  CHECK(rules::delaySubsteps(0.01, 0.002) == 5);
  CHECK(rules::delaySubsteps(0.0, 0.002) == 0);
  CHECK(rules::delaySubsteps(0.003, 0.002) == -1);
  CHECK(rules::delaySubsteps(1e-12, 0.002) == -1);
}

#ifdef FORMATION_HAVE_SIM_CORE
// The loader refuses with the library's own check and message (FILE:LINE:COLUMN added).
TEST_CASE("the scenario loader reports the library's checks at the key", "[validate]") {
  const std::string tiny =
      "name: tiny\nduration: 1.0\ndt: 0.01\nsettle_time: 0.5\nleader: {type: hover, position: [0, 0, 5], yaw: 0.0}\n"
      "formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 5]]}\ncontrollers: [bsmc]\n";
  struct Case {
    std::string yaml, message;
  };
  const std::vector<Case> cases = {
      {"gains: {attitude: {filter_frequency: 1.0e+308}}\n",
       "gains.attitude.filter_frequency: expected a number > 0 whose command filter at the substep dt / "
       "attitude_substeps is finite, got 1.0e+308"},
      {"gains: {rbf: {b: 1.0e-200}}\n", "gains.rbf.b: expected a number > 0 with 1 / b^2 finite and > 0, got 1.0e-200"},
      {"plant: {drag: [0.1, 0.1, 0.1], mass: 1.0e-300}\n",
       "plant.mass: expected a mass with drag / mass * substep <= 2.785 (the rk4 integrator's stability limit), got "
       "1.0e-300"},
      {"gains: {rbf_robust: {neurons: 2147483648}}\n",
       "gains.rbf_robust.neurons: expected an integer from 1 to 100000, got 2147483648"},
  };
  for (const auto& c : cases) {
    INFO(c.yaml);
    std::vector<sim::Warning> warnings;
    try {
      (void)sim::loadScenarioFromString(tiny + c.yaml, "t.yaml", warnings);
      FAIL("accepted");
    } catch (const sim::InputError& e) {
      CHECK(e.what() == c.message);
      CHECK(e.line == 8);
    }
  }
  // The message of a struct filled by hand is the loader's, the value as shortest round trip.
  UavModel<Bsmcd> m;
  m.plant.drag = Vec3<double>(0.1, 0.1, 0.1);
  m.plant.mass = 1e-300;
  CHECK(sim::paramErrorMessage(validateModel(m)) ==
        "plant.mass: expected a mass with drag / mass * substep <= 2.785 (the rk4 integrator's stability limit), got 1e-300");
}
#endif
