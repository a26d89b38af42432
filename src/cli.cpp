#include "cli.hpp"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <new>
#include <string>
#include <vector>

#include "batch.hpp"
#include "npy.hpp"
#include "output.hpp"
#include "scenario.hpp"
#include "separation.hpp"
#include "flight_view.hpp"
#include "budget.hpp"
#include "simulation.hpp"
#include "text.hpp"

namespace formation::sim {

namespace {

std::string shortNumber(double x) {  // 6 significant digits, for messages
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", x);
  return b;
}

constexpr const char* kVersion = "0.1.0";

void printHelp(std::ostream& out) {
  out << "formation_sim " << kVersion << ": multi-quadrotor formation flight under wind, RBF-BSMC and baselines\n"
         "\n"
         "usage:\n"
         "  formation_sim SCENARIO.yaml [--out DIR] [--controllers LIST] [--separation] [--quiet]\n"
         "                [--format csv|npy] [--max-output SIZE] [--max-steps N] [--view]\n"
         "  formation_sim batch BATCH.yaml [--out DIR] [--jobs N] [--shard I/N] [--traces [--format csv|npy]] [--quiet]\n"
         "  formation_sim merge SHARD_DIR... [--out DIR] [--quiet]\n"
         "  formation_sim --help | --version\n"
         "\n"
         "Runs every listed controller on every UAV of the scenario and writes errors.csv,\n"
         "disturbance.csv, states.csv, summary.csv, phases.csv and scenario.yaml into DIR\n"
         "(default results/<name>/).\n"
         "\n"
         "options:\n"
         "  --out DIR            output folder\n"
         "  --controllers LIST   comma-separated subset of: rbf_bsmc,bsmc,smc,mpc\n"
         "  --separation         also write separation.csv (every pair's distance over time)\n"
         "  --quiet              no summary table on stdout\n"
         "  --threads N          run on N threads (default: all cores; results do not depend on it)\n"
         "  --format csv|npy     the trace files: csv (default) or npy (errors.npy, disturbance.npy,\n"
         "                       states.npy: NumPy structured arrays with the CSV's columns, np.load reads\n"
         "                       them; summary.csv, phases.csv, scenario.yaml are the same)\n"
         "  --max-output SIZE    refuse runs whose trace files would exceed SIZE (default 2G; K, M, G, T)\n"
         "  --max-steps N        refuse runs of more than N position-loop steps in all (default 1e10)\n"
         "  --view               also write flight.html: the run's 3-D replay, one offline HTML file\n"
         "\n"
         "batch runs a parameter grid and/or Monte Carlo campaign over a base scenario on all cores\n"
         "(runs.csv, aggregate.csv; resumable, shardable); merge combines shard folders.\n"
         "See formation_sim batch --help and formation_sim merge --help.\n"
         "\n"
         "exit status: 0 done, 2 bad input, 3 a simulation diverged, 1 anything else.\n";
}

}  // namespace

int runMain(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (!args.empty() && (args[0] == "batch" || args[0] == "merge")) {
    const std::vector<std::string> rest(args.begin() + 1, args.end());
    return args[0] == "batch" ? runBatchCommand(rest) : runMergeCommand(rest);
  }
  std::string scenario_path, out_dir, controllers;
  bool quiet = false, have_controllers = false, separation = false, view = false;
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
      if (a == "--help" || a == "-h") {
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
    s = loadScenario(scenario_path, warnings);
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
    for (const auto& r : runs) {  // what the step reports counted, so that nothing passes silently
      if (quiet) break;
      const Metrics& m = r.metrics;
      if (m.converter_singular_steps || m.thrust_limited_steps || m.solver_warning_steps)
        std::cerr << "formation_sim: note: " << r.controller << " UAV " << r.uav << ": "
                  << m.thrust_limited_steps << " steps with the thrust clamped to its limits, "
                  << m.converter_singular_steps << " with uz + g = 0 (no thrust direction), "
                  << m.solver_warning_steps << " with the QP stopped at its iteration cap\n";
      if (m.tilt_limited_steps || m.rotor_saturated_steps)
        std::cerr << "formation_sim: note: " << r.controller << " UAV " << r.uav << ": " << m.tilt_limited_steps
                  << " steps with the commanded tilt limited (vehicle.max_tilt), " << m.rotor_saturated_steps
                  << " with a saturated rotor (plant.rotors)\n";
    }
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
