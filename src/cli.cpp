#include "cli.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <new>
#include <string>
#include <vector>

#include "batch.hpp"
#include "npy.hpp"
#include "options.hpp"
#include "output.hpp"
#include "scenario.hpp"
#include "separation.hpp"
#include "flight_view.hpp"
#include "budget.hpp"
#include "simulation.hpp"
#include "text.hpp"
#include "tune.hpp"

namespace formation::sim {

namespace {

std::string shortNumber(double x) {  // 6 significant digits, for messages
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", x);
  return b;
}

constexpr const char* kVersion = "0.1.0";

/// The options of the single run (OptionSpec): the help's synopsis and option list are written
/// from this table, and the parser accepts what it holds.
const std::vector<OptionSpec>& runOptions() {
  static const std::vector<OptionSpec> options = {
      {"--out", "", "DIR", "output folder (default results/<name>/)", "a value"},
      {"--controllers", "", "LIST", "", "a value"},  // written from the registry (printHelp)
      {"--set", "", "KEY=VALUE",
       "set a scenario key: dotted, the value YAML (gains.position.c1=5, name=c1_5,\n"
       "'formation.offsets=[[1, 0, 0]]'), checked as the file's own key; repeatable\n"
       "(the last of a key wins); the echoed scenario.yaml has the value",
       "a value"},
      {"--separation", "", "", "also write separation.csv (every pair's distance over time)", ""},
      {"--view", "", "", "also write flight.html: the run's 3-D replay, one offline HTML file", ""},
      {"--quiet", "-q", "", "no summary table on stdout, no notes on stderr", ""},
      {"--verbose", "", "", "the notes for each UAV rather than one line per controller", ""},
      {"--threads", "", "N", "run on N threads (default: all cores; results do not depend on it)",
       "a value"},
      {"--format", "", "csv|npy",
       "the trace files: csv (default) or npy (errors.npy, disturbance.npy,\n"
       "states.npy: NumPy structured arrays with the CSV's columns, np.load reads\n"
       "them; summary.csv, phases.csv, scenario.yaml are the same)",
       "a value"},
      {"--max-output", "", "SIZE",
       "refuse runs whose trace files would exceed SIZE (default 2G; K, M, G, T)", "a value"},
      {"--max-steps", "", "N",
       "refuse runs of more than N position-loop steps in all (default 1e10)", "a value"},
      {"--help", "-h", "", "this text", ""},
      {"--version", "", "", "the version", ""},
  };
  return options;
}

void printHelp(std::ostream& out) {
  out << "formation_sim " << kVersion
      << ": multi-quadrotor formation flight under wind, RBF-BSMC and baselines\n"
         "\n"
         "usage:\n";
  // The synopsis: every option of the table but --help and --version, wrapped at 100 columns.
  std::string line = "  formation_sim SCENARIO.yaml";
  const std::string indent(16, ' ');
  for (const OptionSpec& o : runOptions()) {
    const std::string name = o.name;
    if (name == "--help" || name == "--version") continue;
    std::string item = "[" + name + (*o.value ? std::string(" ") + o.value : "") + "]";
    if (name == "--set") item = "[--set KEY=VALUE ...]";
    if (line.size() + 1 + item.size() > 100) {
      out << line << "\n";
      line = indent + item;
    } else {
      line += " " + item;
    }
  }
  out << line << "\n";
  out << "  formation_sim batch BATCH.yaml [--out DIR] [--jobs N] [--shard I/N] [--traces "
         "[--format csv|npy]] [--quiet]\n"
         "  formation_sim merge SHARD_DIR... [--out DIR] [--quiet]\n"
         "  formation_sim tune TUNE.yaml [--out DIR] [--jobs N] [--quiet]\n"
         "  formation_sim --help | --version\n"
         "\n"
         "Runs every listed controller on every UAV of the scenario and writes errors.csv,\n"
         "disturbance.csv, states.csv, summary.csv, phases.csv and scenario.yaml into DIR\n"
         "(default results/<name>/).\n"
         "\n"
         "options:\n";
  for (const OptionSpec& o : runOptions()) {
    std::string help = o.help;
    if (std::string(o.name) == "--controllers")
      help = "comma-separated subset of: " + join(allControllers(), ",") +
             "\n(default: the scenario's controllers, else " + join(knownControllers(), ",") + ")";
    writeOptionHelp(out, o, help, 23, true);
  }
  out << "\n"
         "batch runs a parameter grid and/or Monte Carlo campaign over a base scenario on all "
         "cores\n"
         "(runs.csv, aggregate.csv; resumable, shardable); merge combines shard folders.\n"
         "See formation_sim batch --help and formation_sim merge --help.\n"
         "\n"
         "exit status: 0 done, 2 bad input, 3 a simulation diverged, 1 anything else.\n";
}

/// The notes of what the step reports counted (nothing passes silently): one line per
/// controller with the counts over its UAVs, or (verbose) the lines of each UAV.
void printNotes(std::ostream& err, const std::vector<UavRun>& runs, bool verbose) {
  if (verbose) {
    for (const auto& r : runs) {
      const Metrics& m = r.metrics;
      if (m.converter_singular_steps || m.thrust_limited_steps || m.solver_warning_steps)
        err << "formation_sim: note: " << r.controller << " UAV " << r.uav << ": "
            << m.thrust_limited_steps << " steps with the thrust clamped to its limits, "
            << m.converter_singular_steps << " with uz + g = 0 (no thrust direction), "
            << m.solver_warning_steps << " with the QP stopped at its iteration cap\n";
      if (m.tilt_limited_steps || m.rotor_saturated_steps)
        err << "formation_sim: note: " << r.controller << " UAV " << r.uav << ": "
            << m.tilt_limited_steps << " steps with the commanded tilt limited (vehicle.max_tilt), "
            << m.rotor_saturated_steps << " with a saturated rotor (plant.rotors)\n";
    }
    return;
  }
  for (std::size_t i = 0; i < runs.size();) {
    std::size_t j = i;
    Metrics sum;
    while (j < runs.size() && runs[j].controller == runs[i].controller) {
      const Metrics& m = runs[j++].metrics;
      sum.thrust_limited_steps += m.thrust_limited_steps;
      sum.converter_singular_steps += m.converter_singular_steps;
      sum.solver_warning_steps += m.solver_warning_steps;
      sum.tilt_limited_steps += m.tilt_limited_steps;
      sum.rotor_saturated_steps += m.rotor_saturated_steps;
    }
    std::string counts;
    bool first = true;
    auto add = [&](long n, const char* what) {
      if (!n) return;
      counts +=
          (first ? std::to_string(n) + " steps (of dt) " : ", " + std::to_string(n) + " ") + what;
      first = false;
    };
    add(sum.thrust_limited_steps, "with the thrust clamped to its limits");
    add(sum.converter_singular_steps, "with uz + g = 0 (no thrust direction)");
    add(sum.solver_warning_steps, "with the QP stopped at its iteration cap");
    add(sum.tilt_limited_steps, "with the tilt limited (vehicle.max_tilt)");
    add(sum.rotor_saturated_steps, "with a rotor saturated in a substep (plant.rotors)");
    const std::size_t uavs = j - i;
    if (!counts.empty())
      err << "formation_sim: note: " << runs[i].controller << ", " << uavs
          << (uavs == 1 ? " UAV" : " UAVs") << ": " << counts
          << (uavs == 1 ? "" : "; --verbose: each UAV") << "\n";
    i = j;
  }
}

/// What the single run's command line says.
struct RunArguments {
  std::string scenario_path, out_dir, controllers;
  std::vector<std::string> sets;
  bool quiet = false, have_controllers = false, separation = false, verbose = false, view = false;
  unsigned threads = 0;
  TraceFormat format = TraceFormat::csv;
  ResourceBudget budget;
};

/// Reads the single run's arguments into `r` (UsageError on a bad one); false after printing
/// --help or --version.
bool parseRunArguments(const std::vector<std::string>& args, RunArguments& r) {
  auto on_option = [&](const OptionSpec& o, const std::string& v) {
    const std::string name = o.name;
    if (name == "--version") {
      std::cout << "formation_sim " << kVersion << "\n";
      return false;
    } else if (name == "--out") {
      r.out_dir = v;
      if (r.out_dir.empty()) throw UsageError{"--out: expected a folder, got an empty path"};
    } else if (name == "--max-output") {
      if (!parseByteSize(v, r.budget.max_output_bytes))
        throw UsageError{"--max-output: expected a size such as 500M or 8G, got '" + v + "'"};
    } else if (name == "--max-steps") {
      r.budget.max_steps = parseStepLimit(v);
    } else if (name == "--controllers") {
      r.controllers = v;
      r.have_controllers = true;
    } else if (name == "--set") {
      r.sets.push_back(v);
    } else if (name == "--verbose") {
      r.verbose = true;
    } else if (name == "--separation") {
      r.separation = true;
    } else if (name == "--view") {
      r.view = true;
    } else if (name == "--quiet") {
      r.quiet = true;
    } else if (name == "--threads") {
      r.threads = parseThreadCount("--threads", v);
    } else if (name == "--format") {
      r.format = parseFormatOption(v);
    }
    return true;
  };
  auto on_argument = [&](const std::string& a) {
    if (!r.scenario_path.empty())
      throw UsageError{"more than one scenario file given ('" + r.scenario_path + "', '" + a +
                       "')"};
    r.scenario_path = a;
  };
  if (!parseOptions(args, runOptions(), "", "--help", printHelp, on_option, on_argument))
    return false;
  if (r.scenario_path.empty()) throw UsageError{"no scenario file given (see --help)"};
  if (r.view && !flightViewAvailable())
    throw UsageError{
        "--view: this formation_sim was built without three.js (Debian's libjs-three); install it "
        "and "
        "rebuild, or run scripts/flight_view.py on the output folder"};
  return true;
}

/// The safety warnings of a run: pairs closer than safety.min_separation, and the first time
/// each vehicle came closer than safety.min_clearance to a box.
void warnSafety(const Scenario& s, const std::vector<UavRun>& runs) {
  for (const auto& v : separationViolations(s, runs))  // safety.min_separation
    std::cerr << "formation_sim: warning: " << v.controller << ": UAVs " << v.uav_a << " and "
              << v.uav_b << " came within " << shortNumber(v.distance)
              << " m of each other at t = " << v.t
              << " s (safety.min_separation: " << shortNumber(s.safety_min_separation) << " m)\n";
  for (const auto& r : runs)  // safety.min_clearance: the first time each vehicle came closer
    if (const ClearanceEvent& c = r.clearance_warning; c.happened())
      std::cerr << "formation_sim: warning: " << r.controller << ": UAV " << r.uav
                << " came within " << shortNumber(c.clearance) << " m of the box "
                << s.scene[static_cast<std::size_t>(c.box)].name << " at t = " << c.t
                << " s (safety.min_clearance: " << shortNumber(s.safety_min_clearance) << " m)\n";
}

/// Says on stderr when each diverged UAV diverged; whether any did.
bool reportDiverged(const std::vector<UavRun>& runs) {
  bool diverged = false;
  for (const auto& r : runs)
    if (r.diverged()) {
      diverged = true;
      std::cerr << "formation_sim: " << r.controller << " UAV " << r.uav
                << " diverged at t = " << r.metrics.diverged_at << " s"
                << (r.metrics.divergence_reason.empty() ? "" : ": " + r.metrics.divergence_reason)
                << " (traces kept up to then)\n";
    }
  return diverged;
}

/// The line naming the files written.
void printWritten(std::ostream& out, const std::filesystem::path& dir, const Scenario& s,
                  const RunArguments& a) {
  const char* clearance = s.scene.empty() ? "" : ",clearance";
  if (a.format == TraceFormat::npy)
    out << "wrote " << dir.string() << "/{errors,disturbance,states}.npy, {summary,phases"
        << (a.separation ? ",separation" : "") << (s.has_downwash ? ",downwash" : "")
        << (s.has_safety_filter ? ",safety" : "")
        << (s.hasNetworkOutputs() ? ",network,formation" : "") << clearance
        << "}.csv, scenario.yaml" << (a.view ? ", flight.html" : "") << "\n";
  else
    out << "wrote " << dir.string() << "/{errors,disturbance,states,summary,phases"
        << (a.separation ? ",separation" : "") << (s.has_downwash ? ",downwash" : "")
        << (s.has_safety_filter ? ",safety" : "")
        << (s.hasNetworkOutputs() ? ",network,formation" : "") << clearance
        << "}.csv, scenario.yaml" << (a.view ? ", flight.html" : "") << "\n";
}

}  // namespace

int runMain(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (!args.empty() && args[0] == "tune")
    return runTuneCommand(std::vector<std::string>(args.begin() + 1, args.end()));
  if (!args.empty() && (args[0] == "batch" || args[0] == "merge")) {
    const std::vector<std::string> rest(args.begin() + 1, args.end());
    return args[0] == "batch" ? runBatchCommand(rest) : runMergeCommand(rest);
  }
  RunArguments a;
  if (const int status = readArguments([&] { return parseRunArguments(args, a); }); status >= 0)
    return status;

  Scenario s;
  try {
    std::vector<Warning> warnings;
    s = loadScenarioWithSets(a.scenario_path, a.sets, warnings);
    for (const auto& w : warnings) std::cerr << w.format() << "\n";
    if (a.have_controllers) s.controllers = parseControllerList(a.controllers, "--controllers");
    const ResourceEstimate estimate = estimateResources(s, a.format, a.separation);
    checkBudget(s, estimate, a.budget);
    if (a.view &&
        estimate.samples > kFlightViewMaxSamples) {  // the page reads every sample into memory
      std::cerr << "formation_sim: error: --view: " << estimate.samples
                << " output samples (controllers x UAVs x "
                << "samples); the page holds at most " << kFlightViewMaxSamples
                << ": raise output_dt or run fewer controllers\n";
      return exit_input;
    }
  } catch (const InputError& e) {
    std::cerr << e.format() << "\n";
    return exit_input;
  } catch (const UsageError& e) {
    std::cerr << "formation_sim: error: " << printable(shortened(e.message, 360)) << "\n";
    return exit_input;
  }

  const std::filesystem::path out = a.out_dir.empty() ? std::filesystem::path("results") / s.name
                                                      : std::filesystem::path(a.out_dir);
  try {
    OutputSet set(out);  // an unwritable --out is reported here, before the simulation
    RunOptions options;
    options.threads = a.threads;
    const std::vector<UavRun> runs =
        runIntoOutputs(set, s, options, a.separation, a.format);  // traces streamed to files
    if (a.view)
      set.write("flight.html", flightViewHtml(set.staging()));  // read back from the staged files
    set.commit();
    warnSafety(s, runs);
    if (!a.quiet) printSummary(std::cout, s, runs);
    if (!a.quiet) printNotes(std::cerr, runs, a.verbose);  // what the step reports counted
    const bool diverged = reportDiverged(runs);
    if (!a.quiet) printWritten(std::cout, out, s, a);
    return diverged ? exit_diverged : exit_ok;
  } catch (...) {
    return reportException();
  }
}

}  // namespace formation::sim
