#include "separation.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "text.hpp"

namespace formation::sim {

namespace {

// Calls f(a, b) for every pair of runs a < b of the same controller (runs are grouped by controller).
template <class F> void forEachPair(const std::vector<UavRun>& runs, F&& f) {
  for (std::size_t a = 0; a < runs.size(); ++a)
    for (std::size_t b = a + 1; b < runs.size() && runs[b].controller == runs[a].controller; ++b)
      f(a, b);
}

double sampleTime(const Scenario& s, std::size_t k) {
  return static_cast<double>(static_cast<long>(k) * s.outputStride()) * s.dt;
}

}  // namespace

void fillMinSeparation(const Scenario&, std::vector<UavRun>& runs) {
  for (auto& r : runs) r.metrics.min_separation = std::numeric_limits<double>::quiet_NaN();
  forEachPair(runs, [&](std::size_t a, std::size_t b) {
    const auto& pa = runs[a].positions;
    const auto& pb = runs[b].positions;
    const std::size_t n = std::min(pa.size(), pb.size());
    double d2 = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < n; ++k) d2 = std::min(d2, (pa[k] - pb[k]).squaredNorm());
    if (n == 0) return;
    const double d = std::sqrt(d2);
    for (std::size_t r : {a, b}) {
      double& m = runs[r].metrics.min_separation;
      if (!(m <= d)) m = d;  // NaN or larger
    }
  });
}

std::vector<SeparationEvent> separationViolations(const Scenario& s,
                                                  const std::vector<UavRun>& runs) {
  std::vector<SeparationEvent> out;
  if (!(s.safety_min_separation > 0)) return out;
  const double limit2 = s.safety_min_separation * s.safety_min_separation;
  // Per controller: the earliest sample at which any pair is closer than the limit.
  std::size_t first = 0;
  while (first < runs.size()) {
    std::size_t last = first;
    while (last < runs.size() && runs[last].controller == runs[first].controller) ++last;
    std::size_t n = 0;
    for (std::size_t r = first; r < last; ++r) n = std::max(n, runs[r].positions.size());
    bool found = false;
    for (std::size_t k = 0; k < n && !found; ++k)
      for (std::size_t a = first; a < last && !found; ++a)
        for (std::size_t b = a + 1; b < last && !found; ++b) {
          const auto& pa = runs[a].positions;
          const auto& pb = runs[b].positions;
          if (k >= pa.size() || k >= pb.size()) continue;
          const double d2 = (pa[k] - pb[k]).squaredNorm();
          if (d2 < limit2) {
            out.push_back(
                {runs[a].controller, runs[a].uav, runs[b].uav, sampleTime(s, k), std::sqrt(d2)});
            found = true;
          }
        }
    first = last;
  }
  return out;
}

void separationCsv(const Scenario& s, const std::vector<UavRun>& runs,
                   const std::function<void(const std::string&)>& emit, std::size_t chunk) {
  std::string o = "controller,uav_a,uav_b,t,distance\n";
  o.reserve(chunk + 256);
  forEachPair(runs, [&](std::size_t a, std::size_t b) {
    const auto& pa = runs[a].positions;
    const auto& pb = runs[b].positions;
    const std::string prefix = runs[a].controller + "," + std::to_string(runs[a].uav) + "," +
                               std::to_string(runs[b].uav) + ",";
    const std::size_t n = std::min(pa.size(), pb.size());
    for (std::size_t k = 0; k < n; ++k) {
      o += prefix;
      appendNumber(o, sampleTime(s, k));
      o += ',';
      appendNumber(o, (pa[k] - pb[k]).norm());
      o += '\n';
      if (o.size() >= chunk) {
        emit(o);
        o.clear();
      }
    }
  });
  if (!o.empty()) emit(o);
}

std::string separationCsv(const Scenario& s, const std::vector<UavRun>& runs) {
  std::string all;
  separationCsv(s, runs, [&all](const std::string& part) { all += part; });
  return all;
}

}  // namespace formation::sim
