#pragma once
// The scenario's safety filter (`safety.filter`, include/formation/safety_filter.hpp): its keys'
// reader and their echo, called by the loader and the echo of scenario.cpp. Part of the
// scenario layer.

#include <ostream>
#include <vector>

#include "diagnostics.hpp"
#include "scenario.hpp"
#include "yaml_reader.hpp"

namespace formation::sim {

/// Reads `safety.filter` (the node `filter`) into s.has_safety_filter and s.safety_filter, each
/// key checked at its place (FILE:LINE:COLUMN): positive gains and margins, min_separation at
/// least 2 vehicle.radius, horizon above min_separation. Call it once the UAVs, vehicle.radius and
/// scene.boxes are read. A filter with one UAV and no boxes has nothing to avoid: a warning.
/// `type: none` turns it off (the keys still checked; the run and the echo as without it).
void readSafetyFilter(const YamlReader& r, const YAML::Node& filter, Scenario& s,
                      std::vector<Warning>& warnings);

/// The echo of `safety.filter` (every key, defaults filled in), under an already written `safety:`;
/// nothing without a filter.
void echoSafetyFilter(std::ostream& o, const Scenario& s);

}  // namespace formation::sim
