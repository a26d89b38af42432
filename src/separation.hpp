#pragma once
// Separation between the UAVs of one controller (INTERFACES.md: summary.csv's min_separation,
// safety.min_separation, separation.csv). Computed after the runs from each run's compact
// position record (UavRun::positions, one point per output sample), so it does not need the
// full traces.

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "run.hpp"

namespace formation::sim {

/// The first time, for one controller, that two of its UAVs came closer than safety.min_separation.
struct SeparationEvent {
  std::string controller;
  int uav_a = 0, uav_b = 0;  ///< from 1, uav_a < uav_b
  double t = 0;              ///< [s]
  double distance = 0;       ///< [m]
};

/// Sets metrics.min_separation of every run: the smallest distance from that UAV to any other
/// UAV of the same controller over the samples both have (NaN when it flies alone).
void fillMinSeparation(const Scenario& s, std::vector<UavRun>& runs);

/// One event per controller whose UAVs came closer than s.safety_min_separation (none when 0).
std::vector<SeparationEvent> separationViolations(const Scenario& s,
                                                  const std::vector<UavRun>& runs);

/// separation.csv: `controller,uav_a,uav_b,t,distance`, every pair at every common sample.
std::string separationCsv(const Scenario& s, const std::vector<UavRun>& runs);

/// The same text in pieces of about `chunk` bytes, each passed to `emit` in order (the file is
/// streamed: memory does not grow with the number of pairs).
void separationCsv(const Scenario& s, const std::vector<UavRun>& runs,
                   const std::function<void(const std::string&)>& emit,
                   std::size_t chunk = 1 << 20);

}  // namespace formation::sim
