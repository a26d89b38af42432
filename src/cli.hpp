#pragma once
// formation_sim's command line (INTERFACES.md "Command line").
namespace formation::sim {
/// Exit statuses of the contract.
enum ExitStatus { exit_ok = 0, exit_other = 1, exit_input = 2, exit_diverged = 3 };
int runMain(int argc, char** argv);
}  // namespace formation::sim
