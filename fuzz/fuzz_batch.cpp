// libFuzzer target: the batch loader (loadBatchFromText) on arbitrary bytes. The batch's base
// scenario is looked up next to a batch file in the folder FUZZ_BATCH_DIR (default: the
// current folder); fuzz/run_fuzz.sh puts tests/batch/tiny_scenario.yaml there, so that inputs
// with `scenario: tiny_scenario.yaml` reach the grid and Monte Carlo checks.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "batch.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string dir = [] {
    const char* d = std::getenv("FUZZ_BATCH_DIR");
    return std::string(d && *d ? d : ".");
  }();
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<formation::sim::Warning> warnings;
  try {
    const formation::sim::BatchSpec spec = formation::sim::loadBatchFromText(text, dir + "/fuzz_batch.yaml", warnings);
    formation::sim::checkBatchBudget(spec, 10000000000LL);
  } catch (const formation::sim::InputError&) {
  }
  return 0;
}
