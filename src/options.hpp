#pragma once
// What formation_sim's commands share (the single run, batch and merge): the exit statuses,
// the usage error and the values of the options they have in common (INTERFACES.md "Command
// line").
#include <string>
#include <vector>

#include "budget.hpp"
#include "diagnostics.hpp"
#include "scenario.hpp"

namespace formation::sim {
/// Exit statuses of the contract.
enum ExitStatus { exit_ok = 0, exit_other = 1, exit_input = 2, exit_diverged = 3 };


/// The value of a thread-count option (`--threads`, `--jobs`): an integer from 1 to 1024.
unsigned parseThreadCount(const std::string& option, const std::string& value);

/// The value of `--format`: csv or npy (npy refused on a big-endian host).
TraceFormat parseFormatOption(const std::string& value);

/// Loads a scenario file with `--set KEY=VALUE` overrides (`sets`: the arguments, in order)
/// applied to its tree: KEY a dotted scenario key (gains.position.c1), VALUE parsed as YAML, a
/// later --set of the same key winning. The file is checked alone first (its errors as
/// loadScenario reports them, InputError); then the scenario with every override, by the
/// loader's own rules. An error that an override brings is a UsageError naming it:
/// `--set ARGUMENT: KEY: WHAT` (the first override whose addition makes the scenario invalid).
/// Without overrides, loadScenario itself.
Scenario loadScenarioWithSets(const std::string& path, const std::vector<std::string>& sets,
                              std::vector<Warning>& warnings);
}  // namespace formation::sim
