#pragma once
// What formation_sim's commands share (the single run, batch and merge): the exit statuses,
// the usage error and the values of the options they have in common (INTERFACES.md "Command
// line").
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "budget.hpp"
#include "diagnostics.hpp"
#include "scenario.hpp"

namespace formation::sim {
/// Exit statuses of the contract.
enum ExitStatus { exit_ok = 0, exit_other = 1, exit_input = 2, exit_diverged = 3 };

/// One option of a command: its spellings, its value's name ("" for a flag) and its help. A
/// command's table is what its parser accepts (parseOptions) and what its help lists
/// (writeOptionHelp), so the help names every option there is.
struct OptionSpec {
  const char* name;
  const char* alias;    ///< another spelling ("" if none)
  const char* value;    ///< "" for a flag
  const char* help;     ///< lines after the first indented by the writer
  const char* missing;  ///< what a missing value is said to be: `NAME needs MISSING`
};

/// Walks `args` by the table `options`. An argument that spells one of them calls `on_option`
/// with the entry and its value (the next argument; none left: UsageError `NAME needs MISSING`,
/// "" for a flag), except `--help`, which writes `help` on stdout and stops the walk; `on_option`
/// returns false to stop there too (after printing the version). Any other argument that
/// starts with '-' is a UsageError `COMMAND: unknown option 'A' (see HINT)` (`command` ""
/// leaves out its `COMMAND: `); the rest are passed to `on_argument`, in order. Returns false
/// when the walk was stopped.
bool parseOptions(const std::vector<std::string>& args, const std::vector<OptionSpec>& options,
                  const std::string& command, const std::string& hint,
                  const std::function<void(std::ostream&)>& help,
                  const std::function<bool(const OptionSpec&, const std::string&)>& on_option,
                  const std::function<void(const std::string&)>& on_argument);

/// What the commands that fly one input file into a folder (batch, tune) read alike: the file,
/// --out DIR (not empty), --jobs N, --quiet and --max-steps N (each command's table has them).
struct FolderArguments {
  std::string input, out_arg;
  bool quiet = false;
  unsigned jobs = 0;  ///< 0: availableCpus()
  long long max_steps = ResourceBudget{}.max_steps;
};

/// Walks `args` by `options` (parseOptions) for `command` (batch, tune): its shared options and
/// its one input file, the `what` ("batch file"), into `a`; any other option to `on_other`.
/// UsageErrors: `COMMAND: more than one WHAT given ('A', 'B')`, `COMMAND: no WHAT given (see
/// formation_sim COMMAND --help)`. Returns false after printing the help (`help`).
bool parseFolderArguments(
    const std::vector<std::string>& args, const std::vector<OptionSpec>& options,
    const std::string& command, const std::string& what,
    const std::function<void(std::ostream&)>& help, FolderArguments& a,
    const std::function<void(const OptionSpec&, const std::string&)>& on_other);

/// Runs a command's reading of its arguments, `read` (true: go on; false: it printed the help
/// or the version). A UsageError it throws is printed on stderr as `formation_sim: error: WHAT`.
/// Returns -1 to go on, else the exit status: exit_ok after the help, exit_input after an error.
int readArguments(const std::function<bool()>& read);

/// Writes an option's entry of a help: `  NAME[, ALIAS] [VALUE]` (the alias with `alias`), padded
/// to `column` (at least one space), then `help`, its later lines indented to `column`.
void writeOptionHelp(std::ostream& out, const OptionSpec& option, const std::string& help,
                     std::size_t column, bool alias);

/// Writes the entries of `options` but --help (writeOptionHelp with each one's own help, no
/// alias), padded to `column`.
void writeOptionsHelp(std::ostream& out, const std::vector<OptionSpec>& options,
                      std::size_t column);

/// The value of a thread-count option (`--threads`, `--jobs`): an integer from 1 to 1024.
unsigned parseThreadCount(const std::string& option, const std::string& value);

/// The default of a thread-count option: the CPUs this process may run on (its affinity mask),
/// at least 1.
unsigned availableCpus();

/// The exit status of a command that an exception stopped, called inside a `catch (...)`: the
/// exception, rethrown, is printed on stderr as `formation_sim: error: WHAT` (out of memory, its
/// message, or an unknown exception) and the status is exit_other.
int reportException();

/// The value of `--max-steps`: an integer >= 1.
long parseStepLimit(const std::string& value);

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
