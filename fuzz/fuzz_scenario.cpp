// libFuzzer target: the scenario loader (loadScenarioFromString) on arbitrary bytes. Any input
// must give a Scenario or an InputError; anything else (a crash, another exception, a hang, an
// allocation past -rss_limit_mb) is a finding. See fuzz/README.md.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "scenario.hpp"
#include "simulation.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<formation::sim::Warning> warnings;
  try {
    const formation::sim::Scenario s = formation::sim::loadScenarioFromString(text, "fuzz.yaml", warnings);
    // What the program does next with a loaded scenario, short of running it: the estimate
    // and the echo, which must load again.
    (void)formation::sim::estimateResources(s);
    std::vector<formation::sim::Warning> again;
    (void)formation::sim::loadScenarioFromString(formation::sim::scenarioToYaml(s), "echo.yaml", again);
  } catch (const formation::sim::InputError&) {
  }
  return 0;
}
