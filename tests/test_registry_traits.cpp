// The registry's traits of each controller (include/formation/registry.hpp): the gains sections
// it names are the loader's, its parameters are assembled from them, and the budget's questions
// (an estimate? what a step costs?) are answered from them as the budget counted before.
#ifdef FORMATION_HAVE_SIM_CORE
#include <catch2/catch.hpp>

#include <set>
#include <string>
#include <vector>

#include "budget.hpp"
#include "scenario.hpp"
#include "sim_test_files.hpp"

using namespace formation;
using namespace formation::sim;

TEST_CASE("each controller's gains sections are sections the loader reads", "[registry]") {
  const std::string base = formation::testing::slurp(std::string(FORMATION_SOURCE_DIR) + "/tests/batch/tiny_scenario.yaml");
  REQUIRE(base.find("\ngains:") == std::string::npos);
  std::set<std::string> sections;
  forEachController<double>([&](auto tag) {
    using C = typename decltype(tag)::type;
    REQUIRE(ControllerTraits<C>::gains.size() >= 1);
    for (const char* g : ControllerTraits<C>::gains) {
      sections.insert(g);
      INFO(C::name << ": gains." << g);
      std::vector<Warning> warnings;
      CHECK_NOTHROW(loadScenarioFromString(base + "gains: {" + g + ": {}}\n", "gains.yaml", warnings));
    }
  });
  CHECK(sections == std::set<std::string>{"position", "rbf", "rbf_robust", "dob", "smc", "mpc"});
  std::vector<Warning> warnings;
  CHECK_THROWS_AS(loadScenarioFromString(base + "gains: {no_such_section: {}}\n", "gains.yaml", warnings), InputError);
}

TEST_CASE("each controller's parameters come from its gains sections", "[registry]") {
  Scenario s = formation::testing::loadSourceScenario("config/scenario1.yaml");
  s.position_gains.c1 = 2.5;
  s.rbf.eta = 0.25;
  s.rbf_robust.dead_zone = 0.35;
  s.dob.bound = V3(1, 2, 3);
  s.smc.k_s = 1.5;
  s.mpc.horizon = 7;
  CHECK(controllerParams<Bsmcd>(s).c1 == 2.5);
  CHECK(controllerParams<RbfBsmcd>(s).position.c1 == 2.5);
  CHECK(controllerParams<RbfBsmcd>(s).rbf.eta == 0.25);
  CHECK(controllerParams<RbfBsmcRobustd>(s).position.c1 == 2.5);
  CHECK(controllerParams<RbfBsmcRobustd>(s).estimator.dead_zone == 0.35);
  CHECK(controllerParams<BsmcDobd>(s).position.c1 == 2.5);
  CHECK(controllerParams<BsmcDobd>(s).estimator.bound == V3(1, 2, 3));
  CHECK(controllerParams<Smcd>(s).k_s == 1.5);
  CHECK(controllerParams<Mpcd>(s).horizon == 7);
  CHECK(uavModelFor<Mpcd>(s).position.horizon == 7);  // the model the runner flies
}

TEST_CASE("the budget asks each controller's traits: its estimate and what a step costs", "[registry][budget]") {
  const Scenario s = formation::testing::loadSourceScenario("config/scenario1.yaml");
  const std::set<std::string> estimating{"rbf_bsmc", "rbf_bsmc_robust", "bsmc_dob"};
  forEachController<double, LibraryControllers<double>>([&](auto tag) {
    using C = typename decltype(tag)::type;
    const ControllerCost cost = controllerCost(s, C::name);
    INFO(C::name);
    CHECK(cost.has_estimator == (estimating.count(C::name) == 1));
    CHECK(cost.step_weight == (std::string(C::name) == "mpc" ? mpcStepWeight(s.mpc) : 1.0L));
    CHECK(cost.pilot_budget == (std::string(C::name) == "mpc" ? 64 : 1));
  });
  // budget.hpp's figure for the defaults: horizon 20, 50 iterations: 1 + 3 x 50 x (8000 / 3 + 1600) / 2000.
  CHECK(static_cast<double>(mpcStepWeight(MpcPositionController<double>::Params{})) == Approx(321));
  // The work a scenario counts: steps x UAVs per controller, an mpc step at its weight.
  Scenario t = s;
  t.controllers = {"bsmc", "mpc"};
  const long double per = static_cast<long double>(t.steps()) * static_cast<long double>(t.uavCount());
  CHECK(static_cast<double>(scenarioWork(t)) == Approx(static_cast<double>(per * (1 + mpcStepWeight(t.mpc)))));
}
#endif
