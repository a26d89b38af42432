#include "options.hpp"

#include <sched.h>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <iostream>
#include <new>
#include <thread>

#include "npy.hpp"
#include "text.hpp"
#include "yaml_reader.hpp"

namespace formation::sim {

bool parseOptions(const std::vector<std::string>& args, const std::vector<OptionSpec>& options,
                  const std::string& command, const std::string& hint,
                  const std::function<void(std::ostream&)>& help,
                  const std::function<bool(const OptionSpec&, const std::string&)>& on_option,
                  const std::function<void(const std::string&)>& on_argument) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    const OptionSpec* found = nullptr;
    for (const OptionSpec& o : options)
      if (a == o.name || (*o.alias && a == o.alias)) found = &o;
    if (!found) {
      if (!a.empty() && a[0] == '-')
        throw UsageError{(command.empty() ? "" : command + ": ") + "unknown option '" + a +
                         "' (see " + hint + ")"};
      on_argument(a);
      continue;
    }
    std::string value;
    if (*found->value) {
      if (i + 1 >= args.size())
        throw UsageError{std::string(found->name) + " needs " + found->missing};
      value = args[++i];
    }
    if (std::string(found->name) == "--help") {
      help(std::cout);
      return false;
    }
    if (!on_option(*found, value)) return false;
  }
  return true;
}

bool parseFolderArguments(
    const std::vector<std::string>& args, const std::vector<OptionSpec>& options,
    const std::string& command, const std::string& what,
    const std::function<void(std::ostream&)>& help, FolderArguments& a,
    const std::function<void(const OptionSpec&, const std::string&)>& on_other) {
  auto on_option = [&](const OptionSpec& o, const std::string& v) {
    const std::string name = o.name;
    if (name == "--out") {
      a.out_arg = v;
      if (a.out_arg.empty()) throw UsageError{"--out: expected a folder"};
    } else if (name == "--jobs") {
      a.jobs = parseThreadCount("--jobs", v);
    } else if (name == "--max-steps") {
      a.max_steps = parseStepLimit(v);
    } else if (name == "--quiet") {
      a.quiet = true;
    } else {
      on_other(o, v);
    }
    return true;
  };
  auto on_argument = [&](const std::string& v) {
    if (!a.input.empty())
      throw UsageError{command + ": more than one " + what + " given ('" + a.input + "', '" + v +
                       "')"};
    a.input = v;
  };
  const std::string hint = "formation_sim " + command + " --help";
  if (!parseOptions(args, options, command, hint, help, on_option, on_argument)) return false;
  if (a.input.empty()) throw UsageError{command + ": no " + what + " given (see " + hint + ")"};
  return true;
}

int readArguments(const std::function<bool()>& read) {
  try {
    return read() ? -1 : exit_ok;
  } catch (const UsageError& e) {
    std::cerr << "formation_sim: error: " << printable(shortened(e.message, 360)) << "\n";
    return exit_input;
  }
}

void writeOptionHelp(std::ostream& out, const OptionSpec& option, const std::string& help,
                     std::size_t column, bool alias) {
  std::string head = std::string("  ") + option.name +
                     (alias && *option.alias ? std::string(", ") + option.alias : "") +
                     (*option.value ? std::string(" ") + option.value : "");
  head.resize(std::max<std::size_t>(head.size() + 1, column), ' ');
  out << head;
  for (std::size_t pos = 0;;) {  // the help's lines, the later ones under the first
    const std::size_t nl = help.find('\n', pos);
    out << help.substr(pos, nl == std::string::npos ? std::string::npos : nl - pos) << "\n";
    if (nl == std::string::npos) break;
    out << std::string(column, ' ');
    pos = nl + 1;
  }
}

void writeOptionsHelp(std::ostream& out, const std::vector<OptionSpec>& options,
                      std::size_t column) {
  for (const OptionSpec& o : options)
    if (std::string(o.name) != "--help") writeOptionHelp(out, o, o.help, column, false);
}

unsigned parseThreadCount(const std::string& option, const std::string& value) {
  long n = 0;
  if (!parseLong(value, n) || n < 1 || n > 1024)
    throw UsageError{option + ": expected an integer from 1 to 1024, got '" + value + "'"};
  return static_cast<unsigned>(n);
}

unsigned availableCpus() {
#ifdef CPU_COUNT
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) == 0) {
    const int n = CPU_COUNT(&set);
    if (n > 0) return static_cast<unsigned>(n);
  }
#endif
  return std::max(1u, std::thread::hardware_concurrency());
}

int reportException() {
  try {
    throw;
  } catch (const std::bad_alloc&) {
    std::cerr << "formation_sim: error: out of memory\n";
  } catch (const std::exception& e) {
    std::cerr << "formation_sim: error: " << printable(shortened(e.what(), 360)) << "\n";
  } catch (...) {
    std::cerr << "formation_sim: error: an unknown exception\n";
  }
  return exit_other;
}

long parseStepLimit(const std::string& value) {
  long n = 0;
  if (!parseLong(value, n) || n < 1)
    throw UsageError{"--max-steps: expected an integer >= 1, got '" + value + "'"};
  return n;
}

TraceFormat parseFormatOption(const std::string& value) {
  TraceFormat format = TraceFormat::csv;
  if (!parseTraceFormat(value, format))
    throw UsageError{"--format: expected csv or npy, got '" + value + "'"};
  if (format == TraceFormat::npy && !npy::hostIsLittleEndian())
    throw UsageError{
        "--format npy: this host is big-endian; the npy traces are written on little-endian hosts "
        "only "
        "(use --format csv)"};
  return format;
}

namespace {
struct ScenarioSet {
  std::string argument;  ///< KEY=VALUE as given
  std::string key;
  YAML::Node value;
};

ScenarioSet parseSet(const std::string& argument) {
  const std::string shown = "--set " + YamlReader::shortText(argument);
  const std::size_t eq = argument.find('=');
  if (eq == std::string::npos)
    throw UsageError{
        shown +
        ": expected KEY=VALUE, a dotted scenario key and its value (e.g. gains.position.c1=5)"};
  ScenarioSet s{argument, argument.substr(0, eq), YAML::Node()};
  if (!isDottedKey(s.key))
    throw UsageError{
        shown + ": '" + YamlReader::shortText(s.key) +
        "' is not a dotted scenario key (words joined by '.', e.g. gains.position.c1)"};
  const std::string text = argument.substr(eq + 1);
  try {
    s.value = parseYamlDocument(text, shown, "a --set value");
  } catch (const InputError& e) {
    throw UsageError{shown + ": the value is not YAML: " + e.what()};
  }
  if (!s.value || s.value.IsNull())
    throw UsageError{shown + ": " + s.key + ": expected a value after '='"};
  return s;
}
}  // namespace

Scenario loadScenarioWithSets(const std::string& path, const std::vector<std::string>& sets,
                              std::vector<Warning>& warnings) {
  std::vector<ScenarioSet> parsed;
  for (const std::string& a : sets)
    parsed.push_back(parseSet(a));  // usage errors before the file is read
  if (parsed.empty()) return loadScenario(path, warnings);
  {
    std::vector<Warning>
        ignored;  // the file alone; its warnings are those of the final scenario's load
    loadScenario(path, ignored);
  }
  const std::string text = readInputFile(
      path, "scenario file", [&](const std::string& m) { throw InputError(path, 1, 1, m); });
  // Each override on the scenario with the ones before it: the first that makes it invalid is
  // the one the error is reported at (all of them are applied together when they load). The
  // file is parsed again for each tree (a clone would lose the places of the warnings).
  auto applied = [&](std::size_t n) {
    YAML::Node doc = parseYamlDocument(text, path, "a scenario file");
    for (std::size_t i = 0; i < n; ++i) {
      const std::string path_error = setDotted(doc, parsed[i].key, YAML::Clone(parsed[i].value));
      if (!path_error.empty())
        throw UsageError{"--set " + YamlReader::shortText(parsed[i].argument) + ": " + path_error};
    }
    return doc;
  };
  try {
    return loadScenarioFromNode(applied(parsed.size()), path, warnings);
  } catch (const InputError& all) {
    for (std::size_t n = 1; n <= parsed.size(); ++n) {
      std::vector<Warning> ignored;
      try {
        loadScenarioFromNode(applied(n), path, ignored);
      } catch (const InputError& e) {
        throw UsageError{"--set " + YamlReader::shortText(parsed[n - 1].argument) + ": " +
                         e.what()};
      }
    }
    throw UsageError{"--set " + YamlReader::shortText(parsed.back().argument) + ": " + all.what()};
  }
}

}  // namespace formation::sim
