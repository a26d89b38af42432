// The test build's controller pd_test (tests/controllers/formation_test_controllers.hpp), a
// plain PD law registered in that one file: the registry lists it after the library's six, and
// it flies Scenario 1 from a scenario file as the derivation of a PD law on the ideal model says.
#if defined(FORMATION_HAVE_SIM_CORE) && defined(FORMATION_TEST_CONTROLLERS)
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "budget.hpp"
#include "scenario.hpp"
#include "simulation.hpp"
#include "sim_test_files.hpp"

using namespace formation;
using namespace formation::sim;

namespace {

/// config/scenario1.yaml as a scenario file naming `controllers` (the file names none).
Scenario scenario1With(const std::string& controllers) {
  const std::string path = std::string(FORMATION_SOURCE_DIR) + "/config/scenario1.yaml";
  std::string text = formation::testing::slurp(path);
  REQUIRE(text.find("\ncontrollers:") == std::string::npos);
  text += "\ncontrollers: [" + controllers + "]\n";
  std::vector<Warning> warnings;
  return loadScenarioFromString(text, path, warnings);
}

const UavRun& runOf(const std::vector<UavRun>& runs, const std::string& controller, int uav) {
  const auto it = std::find_if(runs.begin(), runs.end(),
                               [&](const UavRun& r) { return r.controller == controller && r.uav == uav; });
  REQUIRE(it != runs.end());
  return *it;
}

}  // namespace

TEST_CASE("pd_test: the registry lists it after the library's six, outside the default set", "[registry]") {
  std::vector<std::string> names;
  forEachController<double>([&](auto tag) { names.emplace_back(decltype(tag)::type::name); });
  CHECK(names == std::vector<std::string>{"rbf_bsmc", "bsmc", "smc", "mpc", "rbf_bsmc_robust", "bsmc_dob", "pd_test"});
  CHECK(allControllers() == names);
  CHECK(LibraryControllers<double>::size == 6);
  CHECK_FALSE(isController<double, LibraryControllers<double>>("pd_test"));
  CHECK(knownControllers() == std::vector<std::string>{"rbf_bsmc", "bsmc", "smc", "mpc"});
  // Its traits as the budget reads them: no estimate, a closed-form step.
  const Scenario s = scenario1With("pd_test");
  const ControllerCost cost = controllerCost(s, "pd_test");
  CHECK_FALSE(cost.has_estimator);
  CHECK(cost.step_weight == 1);
  CHECK(cost.pilot_budget == 1);
  // Its gains made from gains.position: kp = c2 (lambda + gamma), kd = lambda + gamma + c2.
  const auto p = controllerParams<PdTestController<double>>(s);
  CHECK(p.kp == 10);
  CHECK(p.kd == 7);
}

TEST_CASE("pd_test flies Scenario 1 within the PD law's bound, c1 / kp from bsmc's error", "[registry]") {
  const Scenario s = scenario1With("pd_test, bsmc");
  REQUIRE(s.controllers == std::vector<std::string>{"pd_test", "bsmc"});
  REQUIRE(s.plant.attitude_coupling == AttitudeCoupling::commanded);  // the ideal model: xi_dd = U + D
  const auto runs = runScenario(s);
  const auto& g = s.position_gains;
  const double kp = g.c2 * (g.lambda + g.gamma);
  const double m = s.vehicle.mass;
  for (int uav = 1; uav <= static_cast<int>(s.uavCount()); ++uav) {
    const UavRun& pd = runOf(runs, "pd_test", uav);
    const UavRun& bsmc = runOf(runs, "bsmc", uav);
    REQUIRE_FALSE(pd.diverged());
    REQUIRE(pd.samples.size() == bsmc.samples.size());
    // e_dd + kd e_dot + kp e = D with an impulse response (e^{-2t} - e^{-5t}) / 3 >= 0: once the
    // start (at most 3 m, decaying as e^{-2t}) is gone, |e_i| <= sup |D_i| / kp on each axis.
    V3 sup_d = V3::Zero();
    for (const Sample& smp : pd.samples) sup_d = sup_d.cwiseMax(smp.disturbance.cwiseAbs() / m);
    CHECK(sup_d.minCoeff() > 10);  // the steps and sines of Scenario 1's wind, as acceleration
    double worst_ratio = 0;
    for (const Sample& smp : pd.samples) {
      if (smp.t < 4) continue;
      for (int k = 0; k < 3; ++k) {
        INFO("UAV " << uav << " t = " << smp.t << " axis " << k << ": |e| " << std::abs(smp.error[k]) << " m, bound "
                    << sup_d[k] / kp << " m");
        CHECK(std::abs(smp.error[k]) <= sup_d[k] / kp + 0.01);
        worst_ratio = std::max(worst_ratio, std::abs(smp.error[k]) / (sup_d[k] / kp));
      }
    }
    CHECK(worst_ratio > 0.8);  // the bound is close to what the wind reaches
    // BSMC without its estimate is the same linear law plus the switching term c1 sg(s): from the
    // same start the difference d = e_pd - e_bsmc obeys d_dd + kd d_dot + kp d = c1 sg(s), so
    // |d_i| <= c1 / kp (0.2 m) at every instant, and it reaches c1 / kp while s keeps its sign.
    double largest = 0;
    for (std::size_t j = 0; j < pd.samples.size(); ++j) {
      REQUIRE(pd.samples[j].t == bsmc.samples[j].t);
      const V3 d = pd.samples[j].error - bsmc.samples[j].error;
      INFO("UAV " << uav << " t = " << pd.samples[j].t << ": e_pd - e_bsmc " << d.transpose());
      CHECK(d.cwiseAbs().maxCoeff() <= g.c1 / kp + 1e-9);
      largest = std::max(largest, d.cwiseAbs().maxCoeff());
    }
    CHECK(largest == Approx(g.c1 / kp).epsilon(1e-6));
  }
}

TEST_CASE("pd_test's model passes the library's checks; a gains.position whose kp overflows is refused", "[registry]") {
  Scenario s = scenario1With("pd_test");
  CHECK(validateModel(uavModelFor<PdTestController<double>>(s)).ok());
  s.position_gains.c2 = 1e308;
  s.position_gains.lambda = 1e308;
  const ParamError e = validateModel(uavModelFor<PdTestController<double>>(s));
  REQUIRE_FALSE(e.ok());
  CHECK(std::string(e.section) == "gains.position");
}
#endif
