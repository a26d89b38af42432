#pragma once
// formation_sim --view: flight.html, the 3-D replay of a run's outputs (docs/viewer.md). The page
// is the committed template share/formation/viewer/viewer.html with three.js (Debian's
// libjs-three) embedded at build time, filled with the data of the output folder read back from
// its files, in the schema scripts/flight_view.py writes (the same JSON, tested).
#include <filesystem>
#include <string>

namespace formation::sim {

/// The most output samples (controllers x UAVs x samples) --view takes: flightViewHtml reads
/// them all into memory, and a browser opens a page of about 45 bytes a sample (90 MB here).
constexpr long long kFlightViewMaxSamples = 2000000;

/// This program was built with three.js (libjs-three found at configure time): --view works.
bool flightViewAvailable();

/// The page of the output folder `folder` (states.csv or states.npy, errors.csv or errors.npy,
/// scenario.yaml, summary.csv and, when present, clearance.csv and downwash.csv); throws
/// std::runtime_error saying what is missing or unreadable, or that three.js was not built in.
std::string flightViewHtml(const std::filesystem::path& folder);

/// The data of that page alone (the JSON text; for the tests).
std::string flightViewData(const std::filesystem::path& folder);

}  // namespace formation::sim
