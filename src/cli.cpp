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

/// One option of the single run: its spellings, its value's name ("" for a flag) and its help.
/// The help's synopsis and option list are written from this table, and an option absent from
/// it is refused before the parser looks at it, so the help lists every option there is.
struct OptionHelp {
  const char* name;
  const char* alias;  ///< another spelling ("" if none)
  const char* value;
  const char* help;   ///< lines after the first indented by the writer
};

const std::vector<OptionHelp>& runOptions() {
  static const std::vector<OptionHelp> options = {
      {"--out", "", "DIR", "output folder (default results/<name>/)"},
      {"--controllers", "", "LIST", ""},  // written from the registry (printHelp)
      {"--set", "", "KEY=VALUE",
       "set a scenario key: dotted, the value YAML (gains.position.c1=5, name=c1_5,\n"
       "'formation.offsets=[[1, 0, 0]]'), checked as the file's own key; repeatable\n"
       "(the last of a key wins); the echoed scenario.yaml has the value"},
      {"--separation", "", "", "also write separation.csv (every pair's distance over time)"},
      {"--view", "", "", "also write flight.html: the run's 3-D replay, one offline HTML file"},
      {"--quiet", "-q", "", "no summary table on stdout, no notes on stderr"},
      {"--verbose", "", "", "the notes for each UAV rather than one line per controller"},
      {"--threads", "", "N", "run on N threads (default: all cores; results do not depend on it)"},
      {"--format", "", "csv|npy",
       "the trace files: csv (default) or npy (errors.npy, disturbance.npy,\n"
       "states.npy: NumPy structured arrays with the CSV's columns, np.load reads\n"
       "them; summary.csv, phases.csv, scenario.yaml are the same)"},
      {"--max-output", "", "SIZE", "refuse runs whose trace files would exceed SIZE (default 2G; K, M, G, T)"},
      {"--max-steps", "", "N", "refuse runs of more than N position-loop steps in all (default 1e10)"},
      {"--help", "-h", "", "this text"},
      {"--version", "", "", "the version"},
  };
  return options;
}

bool isRunOption(const std::string& a) {
  for (const OptionHelp& o : runOptions())
    if (a == o.name || (*o.alias && a == o.alias)) return true;
  return false;
}

void printHelp(std::ostream& out) {
  out << "formation_sim " << kVersion << ": multi-quadrotor formation flight under wind, RBF-BSMC and baselines\n"
         "\n"
         "usage:\n";
  // The synopsis: every option of the table but --help and --version, wrapped at 100 columns.
  std::string line = "  formation_sim SCENARIO.yaml";
  const std::string indent(16, ' ');
  for (const OptionHelp& o : runOptions()) {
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
  out << "  formation_sim batch BATCH.yaml [--out DIR] [--jobs N] [--shard I/N] [--traces [--format csv|npy]] [--quiet]\n"
         "  formation_sim merge SHARD_DIR... [--out DIR] [--quiet]\n"
         "  formation_sim tune TUNE.yaml [--out DIR] [--jobs N] [--quiet]\n"
         "  formation_sim --help | --version\n"
         "\n"
         "Runs every listed controller on every UAV of the scenario and writes errors.csv,\n"
         "disturbance.csv, states.csv, summary.csv, phases.csv and scenario.yaml into DIR\n"
         "(default results/<name>/).\n"
         "\n"
         "options:\n";
  for (const OptionHelp& o : runOptions()) {
    std::string head = std::string("  ") + o.name + (*o.alias ? std::string(", ") + o.alias : "") +
                       (*o.value ? std::string(" ") + o.value : "");
    std::string help = o.help;
    if (std::string(o.name) == "--controllers")
      help = "comma-separated subset of: " + join(allControllers(), ",") + "\n(default: the scenario's controllers, else " +
             join(knownControllers(), ",") + ")";
    head.resize(std::max<std::size_t>(head.size() + 1, 23), ' ');
    out << head;
    for (std::size_t pos = 0;;) {  // the help's lines, the later ones under the first
      const std::size_t nl = help.find('\n', pos);
      out << help.substr(pos, nl == std::string::npos ? std::string::npos : nl - pos) << "\n";
      if (nl == std::string::npos) break;
      out << std::string(23, ' ');
      pos = nl + 1;
    }
  }
  out << "\n"
         "batch runs a parameter grid and/or Monte Carlo campaign over a base scenario on all cores\n"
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
        err << "formation_sim: note: " << r.controller << " UAV " << r.uav << ": " << m.thrust_limited_steps
            << " steps with the thrust clamped to its limits, " << m.converter_singular_steps
            << " with uz + g = 0 (no thrust direction), " << m.solver_warning_steps
            << " with the QP stopped at its iteration cap\n";
      if (m.tilt_limited_steps || m.rotor_saturated_steps)
        err << "formation_sim: note: " << r.controller << " UAV " << r.uav << ": " << m.tilt_limited_steps
            << " steps with the commanded tilt limited (vehicle.max_tilt), " << m.rotor_saturated_steps
            << " with a saturated rotor (plant.rotors)\n";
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
      counts += (first ? std::to_string(n) + " steps (of dt) " : ", " + std::to_string(n) + " ") + what;
      first = false;
    };
    add(sum.thrust_limited_steps, "with the thrust clamped to its limits");
    add(sum.converter_singular_steps, "with uz + g = 0 (no thrust direction)");
    add(sum.solver_warning_steps, "with the QP stopped at its iteration cap");
    add(sum.tilt_limited_steps, "with the tilt limited (vehicle.max_tilt)");
    add(sum.rotor_saturated_steps, "with a rotor saturated in a substep (plant.rotors)");
    const std::size_t uavs = j - i;
    if (!counts.empty())
      err << "formation_sim: note: " << runs[i].controller << ", " << uavs << (uavs == 1 ? " UAV" : " UAVs")
          << ": " << counts << (uavs == 1 ? "" : "; --verbose: each UAV") << "\n";
    i = j;
  }
}

}  // namespace

int runMain(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (!args.empty() && args[0] == "tune") return runTuneCommand(std::vector<std::string>(args.begin() + 1, args.end()));
  if (!args.empty() && (args[0] == "batch" || args[0] == "merge")) {
    const std::vector<std::string> rest(args.begin() + 1, args.end());
    return args[0] == "batch" ? runBatchCommand(rest) : runMergeCommand(rest);
  }
  std::string scenario_path, out_dir, controllers;
  std::vector<std::string> sets;
  bool quiet = false, have_controllers = false, separation = false, verbose = false, view = false;
  unsigned threads = 0;
  TraceFormat format = TraceFormat::csv;
  ResourceBudget budget;
  try {
    for (std::size_t i = 0; i < args.size(); ++i) {
      const std::string& a = args[i];
      auto value = [&](const char* opt) -> std::string {
        if (i + 1 >= args.size()) throw UsageError{std::string(opt) + " needs a value"};
        return args[++i];
      };
      if (!a.empty() && a[0] == '-' && !isRunOption(a)) {
        throw UsageError{"unknown option '" + a + "' (see --help)"};
      } else if (a == "--help" || a == "-h") {
        printHelp(std::cout);
        return exit_ok;
      } else if (a == "--version") {
        std::cout << "formation_sim " << kVersion << "\n";
        return exit_ok;
      } else if (a == "--out") {
        out_dir = value("--out");
        if (out_dir.empty()) throw UsageError{"--out: expected a folder, got an empty path"};
      } else if (a == "--max-output") {
        const std::string v = value("--max-output");
        if (!parseByteSize(v, budget.max_output_bytes))
          throw UsageError{"--max-output: expected a size such as 500M or 8G, got '" + v + "'"};
      } else if (a == "--max-steps") {
        const std::string v = value("--max-steps");
        long n = 0;
        if (!parseLong(v, n) || n < 1) throw UsageError{"--max-steps: expected an integer >= 1, got '" + v + "'"};
        budget.max_steps = n;
      } else if (a == "--controllers") {
        controllers = value("--controllers");
        have_controllers = true;
      } else if (a == "--set") {
        sets.push_back(value("--set"));
      } else if (a == "--verbose") {
        verbose = true;
      } else if (a == "--separation") {
        separation = true;
      } else if (a == "--view") {
        view = true;
      } else if (a == "--quiet" || a == "-q") {
        quiet = true;
      } else if (a == "--threads") {
        threads = parseThreadCount("--threads", value("--threads"));
      } else if (a == "--format") {
        format = parseFormatOption(value("--format"));
      } else if (!a.empty() && a[0] == '-') {
        throw UsageError{"unknown option '" + a + "' (see --help)"};
      } else if (scenario_path.empty()) {
        scenario_path = a;
      } else {
        throw UsageError{"more than one scenario file given ('" + scenario_path + "', '" + a + "')"};
      }
    }
    if (scenario_path.empty()) throw UsageError{"no scenario file given (see --help)"};
    if (view && !flightViewAvailable())
      throw UsageError{"--view: this formation_sim was built without three.js (Debian's libjs-three); install it and "
                       "rebuild, or run scripts/flight_view.py on the output folder"};
  } catch (const UsageError& e) {
    std::cerr << "formation_sim: error: " << printable(shortened(e.message, 360)) << "\n";
    return exit_input;
  }

  Scenario s;
  try {
    std::vector<Warning> warnings;
    s = loadScenarioWithSets(scenario_path, sets, warnings);
    for (const auto& w : warnings) std::cerr << w.format() << "\n";
    if (have_controllers) s.controllers = parseControllerList(controllers, "--controllers");
    const ResourceEstimate estimate = estimateResources(s, format, separation);
    checkBudget(s, estimate, budget);
    if (view && estimate.samples > kFlightViewMaxSamples) {  // the page reads every sample into memory
      std::cerr << "formation_sim: error: --view: " << estimate.samples << " output samples (controllers x UAVs x "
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

  const std::filesystem::path out = out_dir.empty() ? std::filesystem::path("results") / s.name : std::filesystem::path(out_dir);
  try {
    OutputSet set(out);  // an unwritable --out is reported here, before the simulation
    RunOptions options;
    options.threads = threads;
    const std::vector<UavRun> runs = runIntoOutputs(set, s, options, separation, format);  // traces streamed to files
    if (view) set.write("flight.html", flightViewHtml(set.staging()));  // read back from the staged files
    set.commit();
    for (const auto& v : separationViolations(s, runs))  // safety.min_separation
      std::cerr << "formation_sim: warning: " << v.controller << ": UAVs " << v.uav_a << " and " << v.uav_b
                << " came within " << shortNumber(v.distance) << " m of each other at t = " << v.t
                << " s (safety.min_separation: " << shortNumber(s.safety_min_separation) << " m)\n";
    for (const auto& r : runs)  // safety.min_clearance: the first time each vehicle came closer
      if (const ClearanceEvent& c = r.clearance_warning; c.happened())
        std::cerr << "formation_sim: warning: " << r.controller << ": UAV " << r.uav << " came within "
                  << shortNumber(c.clearance) << " m of the box " << s.scene[static_cast<std::size_t>(c.box)].name
                  << " at t = " << c.t << " s (safety.min_clearance: " << shortNumber(s.safety_min_clearance)
                  << " m)\n";
    if (!quiet) printSummary(std::cout, s, runs);
    if (!quiet) printNotes(std::cerr, runs, verbose);  // what the step reports counted
    bool diverged = false;
    for (const auto& r : runs)
      if (r.diverged()) {
        diverged = true;
        std::cerr << "formation_sim: " << r.controller << " UAV " << r.uav << " diverged at t = " << r.metrics.diverged_at
                  << " s" << (r.metrics.divergence_reason.empty() ? "" : ": " + r.metrics.divergence_reason)
                  << " (traces kept up to then)\n";
      }
    const char* clearance = s.scene.empty() ? "" : ",clearance";
    if (!quiet && format == TraceFormat::npy)
      std::cout << "wrote " << out.string() << "/{errors,disturbance,states}.npy, {summary,phases"
                << (separation ? ",separation" : "") << (s.has_downwash ? ",downwash" : "") << clearance
                << "}.csv, scenario.yaml" << (view ? ", flight.html" : "") << "\n";
    else if (!quiet)
      std::cout << "wrote " << out.string() << "/{errors,disturbance,states,summary,phases" << (separation ? ",separation" : "")
                << (s.has_downwash ? ",downwash" : "") << clearance << "}.csv, scenario.yaml"
                << (view ? ", flight.html" : "") << "\n";
    return diverged ? exit_diverged : exit_ok;
  } catch (const std::bad_alloc&) {
    std::cerr << "formation_sim: error: out of memory\n";
    return exit_other;
  } catch (const std::exception& e) {
    std::cerr << "formation_sim: error: " << printable(shortened(e.what(), 360)) << "\n";
    return exit_other;
  } catch (...) {
    std::cerr << "formation_sim: error: an unknown exception\n";
    return exit_other;
  }
}

}  // namespace formation::sim
