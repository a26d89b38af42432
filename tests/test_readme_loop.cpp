// README.md's C++ loops ("The library in C++"), as printed (tests/readme/extract_cpp.cmake
// copies its two blocks into readme_loops.inc), flown with every controller of the registry:
// the composed loop and the loop apart give formation_sim's numbers on the same setup, bit for
// bit, and without the README's deriveDefaults(model) the controllers that derive values are
// refused by its validateModel rather than flown with an estimator that never learns.
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include <formation/formation.hpp>

#include "same_bits.hpp"

#ifdef FORMATION_HAVE_SIM_CORE
#include "scenario.hpp"
#include "simulation.hpp"
#endif

namespace {

using formation::QuadrotorState;

struct ReadmeRun {
  int status = 0;  ///< what the block returned: 0 flown to its end, 2 refused by validateModel
  QuadrotorState<double> composed, apart;
};

// The README's blocks in one scope, with its `C` the controller under test. The blocks return 2
// when validateModel refuses the model; they fly 1000 steps of 10 ms otherwise.
template <class Controller> int readmeLoops(ReadmeRun& run, std::uint64_t readme_seed = 1) {
  using C = Controller;
#include "readme_loops.inc"
  run.composed = data.state;
  run.apart = vd.state;
  return 0;
}

template <class Controller> int readmeLoopsUnderived(ReadmeRun& run, std::uint64_t readme_seed = 1) {
  using C = Controller;
#include "readme_loops_underived.inc"
  run.composed = data.state;
  run.apart = vd.state;
  return 0;
}

template <class C> bool derivesValues() {
  formation::UavModel<C> model;
  model.plant.attitude_coupling = formation::AttitudeCoupling::commanded;
  return !formation::validateDerived(model).ok();
}

bool sameState(const QuadrotorState<double>& a, const QuadrotorState<double>& b) {
  using formation::testing::sameBits;
  return sameBits(a.position, b.position) && sameBits(a.velocity, b.velocity) && sameBits(a.euler, b.euler) &&
         sameBits(a.euler_rate, b.euler_rate);
}

}  // namespace

TEST_CASE("README's C++ loops fly every registry controller; composed and apart agree bit for bit", "[readme]") {
  int controllers = 0;
  formation::forEachController<double>([&](auto tag) {
    using C = typename decltype(tag)::type;
    ++controllers;
    INFO(C::name);
    ReadmeRun run;
    REQUIRE(readmeLoops<C>(run) == 0);
    CHECK(sameState(run.composed, run.apart));
    // Every controller holds the hover through the gust (the step's wind never ends): those with
    // a disturbance estimate within 5 cm of the leader after 10 s, the baselines without one
    // with an offset below 0.5 m.
    const double error = (run.composed.position - formation::Vec3<double>(0, 0, 5)).norm();
    CHECK(error < (C::has_estimator ? 0.05 : 0.5));
  });
  CHECK(controllers == 6 + static_cast<int>(formation::TestControllers<double>::size));  // and a test build's
}

TEST_CASE("README's C++ loops without deriveDefaults: refused for the controllers that derive values", "[readme]") {
  int refused = 0;
  formation::forEachController<double>([&](auto tag) {
    using C = typename decltype(tag)::type;
    INFO(C::name);
    ReadmeRun run;
    const int status = readmeLoopsUnderived<C>(run);
    if (derivesValues<C>()) {
      ++refused;
      CHECK(status == 2);
    } else {
      CHECK(status == 0);  // the paper's four derive nothing: the same flight
      ReadmeRun derived;
      readmeLoops<C>(derived);
      CHECK(sameState(run.composed, derived.composed));
    }
  });
  CHECK(refused == 2);  // rbf_bsmc_robust, bsmc_dob
}

#ifdef FORMATION_HAVE_SIM_CORE
// The README's setup as a scenario file: the hover at [0, 0, 5] from [1, 0, 4], the step of
// [2, 1, 0.5] N at 2 s, commanded coupling, the file's defaults (Table 1 and 2, the library's),
// 1001 steps so that the last sample (the state at a step's start) is the state after the
// README's 1000.
TEST_CASE("README's C++ loops give formation_sim's numbers for every registry controller", "[readme]") {
  using namespace formation::sim;
  const std::string yaml =
      "name: readme_loop\n"
      "duration: 10.01\n"
      "dt: 0.01\n"
      "output_dt: 0.01\n"
      "seed: 7\n"
      "plant: {attitude_coupling: commanded}\n"
      "leader: {type: hover, position: [0, 0, 5]}\n"
      "formation: {offsets: [[0, 0, 0]], initial_positions: [[1, 0, 4]]}\n"
      "wind:\n"
      "  - {type: step, start: 2.0, amplitude: [2, 1, 0.5]}\n";
  std::vector<Warning> warnings;
  const Scenario s = loadScenarioFromString(yaml, "readme_loop.yaml", warnings);
  REQUIRE(s.steps() == 1001);
  const std::uint64_t uav_seed = formation::deriveSeed(s.seed, 0);
  formation::forEachController<double>([&](auto tag) {
    using C = typename decltype(tag)::type;
    INFO(C::name);
    const UavRun program = runUav(s, C::name, 0, /*keep_traces=*/true);
    REQUIRE_FALSE(program.diverged());
    REQUIRE(program.samples.size() == 1001);
    // The README's blocks as printed, from the seed formation_sim gives UAV 1 (the README's is 1).
    ReadmeRun run;
    REQUIRE(readmeLoops<C>(run, uav_seed) == 0);
    CHECK(sameState(run.composed, program.samples.back().state));
    CHECK(sameState(run.apart, program.samples.back().state));
  });
}
#endif
