#pragma once
// Small file helpers shared by the tests that drive the program's code (src/): a shipped
// scenario by its path in the checkout, a whole file as bytes, a fresh scratch folder.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "scenario.hpp"

namespace formation::testing {

/// The scenario at `relative` (to the checkout, FORMATION_SOURCE_DIR); warnings dropped.
inline sim::Scenario loadSourceScenario(const std::string& relative) {
  std::vector<sim::Warning> warnings;
  return sim::loadScenario(std::string(FORMATION_SOURCE_DIR) + "/" + relative, warnings);
}

/// The whole file as bytes.
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// An empty path under the temporary folder: formation_test_<name>_<pid> (removed if present).
inline std::filesystem::path scratch(const std::string& name) {
  const std::filesystem::path p =
      std::filesystem::temp_directory_path() / ("formation_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(p);
  return p;
}

}  // namespace formation::testing
