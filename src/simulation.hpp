#pragma once
// Runs a scenario: every listed controller flies every UAV from the same initial state under
// the same wind. Runs are independent and may go on several threads; the result does not
// depend on the thread count. With plant.downwash the UAVs of one controller act on each other:
// they fly together, substep by substep, one job per controller.

#include <atomic>
#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "run.hpp"
#include "scenario.hpp"

namespace formation::sim {

struct RunOptions {
  bool keep_traces = true;
  unsigned threads = 0;  ///< 0: all cores
  /// When set and it becomes true (from another thread, e.g. on Ctrl-C in the Python module),
  /// no further (controller, UAV) run starts; the runs under way finish and the result is partial.
  /// With plant.downwash (one job flies every UAV of a controller together) the job under way
  /// also ends at its next step.
  const std::atomic<bool>* stop = nullptr;
  /// Streaming: when set, job j (controller j / UAVs, UAV j % UAVs) sends its samples to
  /// `sink_for(j)` (called on the job's thread) instead of keeping them (keep_traces is ignored).
  std::function<std::unique_ptr<SampleSink>(std::size_t job)> sink_for;
};

/// Runs every controller of `s.controllers` on every UAV; results ordered by controller, then UAV.
std::vector<UavRun> runScenario(const Scenario& s, const RunOptions& options = {});

/// Runs one controller on one UAV (0-based index).
UavRun runUav(const Scenario& s, const std::string& controller, std::size_t uav, bool keep_traces);

/// Runs one controller on one UAV, each sample to `sink` as it is produced (none kept).
UavRun runUav(const Scenario& s, const std::string& controller, std::size_t uav, SampleSink& sink);

}  // namespace formation::sim
