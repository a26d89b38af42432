#pragma once
// formation_sim's command line (INTERFACES.md "Command line").
#include <string>

namespace formation::sim {
/// Exit statuses of the contract.
enum ExitStatus { exit_ok = 0, exit_other = 1, exit_input = 2, exit_diverged = 3 };
int runMain(int argc, char** argv);

/// A command-line usage error: printed as `formation_sim: error: MESSAGE`, exit 2.
struct UsageError {
  std::string message;
};

/// The value of a thread-count option (`--threads`, `--jobs`): an integer from 1 to 1024.
unsigned parseThreadCount(const std::string& option, const std::string& value);

enum class TraceFormat;
/// The value of `--format`: csv or npy (npy refused on a big-endian host).
TraceFormat parseFormatOption(const std::string& value);
}  // namespace formation::sim
