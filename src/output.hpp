#pragma once
// Output files (INTERFACES.md "Output files"): errors.csv, disturbance.csv, states.csv,
// summary.csv and scenario.yaml, each written aside and renamed into place.

#include <filesystem>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "simulation.hpp"

namespace formation::sim {

/// Writes every output file into `dir` (created if needed). All files are first written to
/// temporary names in `dir`, then renamed; on failure the temporaries are removed and a
/// std::runtime_error says what failed.
/// phases.csv is always written; separation.csv when `separation` (the --separation option).
void writeOutputs(const std::filesystem::path& dir, const Scenario& s, const std::vector<UavRun>& runs,
                  bool separation = false);

/// The phases.csv text: per controller, UAV and phase (Scenario::phases()), its times and the
/// RMS, mean and maximum tracking error over its output samples.
std::string phasesCsv(const Scenario& s, const std::vector<UavRun>& runs);

/// The summary.csv text (also used by the batch runner and the golden tests).
std::string summaryCsv(const std::vector<UavRun>& runs);

/// The trace files as writeOutputs writes them: (file name, text) for errors.csv,
/// disturbance.csv and states.csv, in that order (the Python module reads its columns here).
std::vector<std::pair<std::string, std::string>> traceCsvs(const std::vector<UavRun>& runs);

/// The summary as an aligned table for a terminal.
void printSummary(std::ostream& out, const Scenario& s, const std::vector<UavRun>& runs);

/// Writes `content` to `path` atomically (temporary file in the same folder, then rename).
void writeFileAtomically(const std::filesystem::path& path, const std::string& content);

/// Appends `x` in shortest round-trip form (empty for NaN when `nan_empty`).
void appendNumber(std::string& out, double x, bool nan_empty = false);

}  // namespace formation::sim
