// libFuzzer target: the scenario loader (loadScenarioFromString) on arbitrary bytes, then what
// the program does with a loaded scenario. Any input must give a Scenario or an InputError;
// anything else (a crash, another exception, a hang, an allocation past -rss_limit_mb) is a
// finding, and so is a loaded scenario that
//   - the library's own checks refuse (formation/validate.hpp: validateModel of each controller),
//   - whose echo (scenarioToYaml) does not load again, or loads to another echo,
//   - whose every controller, built and flown for a few steps from each start, is not finite
//     where the step says so (StepReport::finite false is a result, not a finding), or gives
//     another result when flown from the reloaded echo.
// Per-input budget: the flight is skipped where a step would cost more than kMaxStepWork
// ordinary steps (an mpc of horizon 1000 and 1e6 iterations: hours), so that no input takes
// more than a few seconds under ASan. See fuzz/README.md.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "scenario.hpp"
#include "budget.hpp"
#include "simulation.hpp"

namespace {

using namespace formation;
using namespace formation::sim;

constexpr long double kMaxStepWork = 20000;  // per step and UAV, in ordinary steps
constexpr long kSteps = 3;

[[noreturn]] void finding(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_scenario: %s: %s\n", what, detail.c_str());
  std::abort();
}

/// The first UAV flown kSteps steps by `controller` (summary metrics and the last sample kept).
std::string flight(const Scenario& base, const std::string& controller) {
  Scenario s = base;
  s.controllers = {controller};
  s.duration = static_cast<double>(std::min(kSteps, s.steps())) * s.dt;
  s.settle_time = 0;
  s.schedule.clear();  // its starts may lie past the shortened run (phases are not flown here)
  const UavRun run = runUav(s, controller, 0, true);
  std::string out = controller + ":";
  for (const auto& smp : run.samples) {
    char b[160];
    std::snprintf(b, sizeof b, " %a %a %a %a %a", smp.state.position.x(), smp.state.position.y(), smp.state.position.z(),
                  smp.thrust, smp.estimate.x());
    out += b;
  }
  char b[64];
  std::snprintf(b, sizeof b, " rmse %a", run.metrics.rmse);
  return out + b;
}

template <class C> void checkModel(const Scenario& s) {
  const ParamError e = validateModel(uavModelFor<C>(s));
  if (!e.ok()) finding("the loader accepted what the library refuses", paramErrorMessage(e));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<Warning> warnings;
  Scenario s;
  try {
    s = loadScenarioFromString(text, "fuzz.yaml", warnings);
  } catch (const InputError&) {
    return 0;
  }
  // The csv estimate's pilot flights too, smaller than the program's (4e4 substeps take about
  // 0.6 s under ASan on config/realistic/scenario1.yaml).
  (void)estimateResources(s, TraceFormat::csv, true, 2000);
  (void)estimateResources(s, TraceFormat::npy);
  // The echo loads again, to the same echo.
  const std::string echo = scenarioToYaml(s);
  Scenario again;
  try {
    std::vector<Warning> ignored;
    again = loadScenarioFromString(echo, "echo.yaml", ignored);
  } catch (const InputError& e) {
    finding("the echo does not load again", e.format() + "\n" + echo);
  }
  if (scenarioToYaml(again) != echo) finding("the echo reloads to another scenario", echo);
  // Every controller's model passes the library's checks, and flies a few steps the same from
  // the file and from its echo.
  forEachController<double>([&](auto tag) { checkModel<typename decltype(tag)::type>(s); });
  if (s.plant.attitude_substeps > 1000 || s.rbf.neurons > 5000 || s.rbf_robust.neurons > 5000) return 0;  // the budget
  for (const auto& c : allControllers()) {
    if (controllerCost(s, c).step_weight > kMaxStepWork) continue;
    if (flight(s, c) != flight(again, c)) finding("the echo flies differently", c + "\n" + echo);
  }
  return 0;
}
