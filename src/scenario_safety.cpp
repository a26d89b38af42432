#include "scenario_safety.hpp"

#include <cmath>
#include <string>

#include <yaml-cpp/yaml.h>

namespace formation::sim {

void readSafetyFilter(const YamlReader& r, const YAML::Node& n, Scenario& s,
                      std::vector<Warning>& warnings) {
  const std::string path = "safety.filter";
  if (!n.IsMap()) r.fail(n, path + ": expected a mapping");
  // The keys of SafetyModel's field table (safety_filter.hpp), then type and alpha, read here.
  r.checkMap(n, path, fieldKeys<SafetyModel<double>>({"type", "alpha"}));
  // type: none turns the filter off (the run is as without safety.filter; the keys are still checked).
  const bool on = !n["type"] || r.choice(n["type"], path + ".type", {"cbf", "none"}) == "cbf";
  SafetyModel<double> m;
  m.vehicle_radius = s.vehicleRadius();
  if (!(m.vehicle_radius > 0))
    r.fail(n, path + ": needs vehicle.radius > 0 (the vehicle's sphere), got " +
                  formatDouble(m.vehicle_radius));
  m.responsibility =
      0.5;  // every UAV of a controller runs the filter: each takes half of each pair's condition
  readFields(r, n, path, m);
  const double least = 2 * m.vehicle_radius;
  if (m.min_separation < least) {
    if (n["min_separation"])
      r.fail(n["min_separation"], path +
                                      ".min_separation: expected a number >= 2 * vehicle.radius (" +
                                      formatDouble(least) + " m), got " +
                                      YamlReader::shortText(n["min_separation"].Scalar()));
    r.fail(n, path + ".min_separation: the default " + formatDouble(m.min_separation) +
                  " m is below 2 * vehicle.radius (" + formatDouble(least) +
                  " m); give a min_separation of at least that");
  }
  if (const YAML::Node a = n["alpha"]) {
    if (!a.IsSequence() || a.size() != 2)
      r.fail(a, path + ".alpha: expected a list of 2 numbers > 0 [alpha_1, alpha_2] (1/s)");
    for (std::size_t i = 0; i < 2; ++i) {
      const std::string key = path + ".alpha[" + std::to_string(i) + "]";
      m.alpha[i] = r.checked(a[i], key, r.number(a[i], key), rules::positive.range,
                             [](double v) { return rules::isPositive(v); });
    }
  }
  if (!(m.horizon > m.min_separation)) {
    const std::string what = path + ".horizon: expected a number > min_separation (" +
                             formatDouble(m.min_separation) + " m), ";
    if (n["horizon"])
      r.fail(n["horizon"], what + "got " + YamlReader::shortText(n["horizon"].Scalar()));
    r.fail(n, path + ".horizon: the default " + formatDouble(m.horizon) +
                  " m is not above min_separation (" + formatDouble(m.min_separation) +
                  " m); give a larger horizon");
  }
  if (const char* bad = safetyModelError(m))  // the library's own check: the rules above cover it
    r.fail(n, path + ": invalid " + bad);
  if (!on) return;
  if (s.uavCount() < 2 && s.scene.empty())
    r.warn(n,
           path +
               ": one UAV and no scene.boxes: the filter has nothing to avoid (it only keeps the "
               "command within max_acceleration)",
           warnings);
  s.has_safety_filter = true;
  s.safety_filter = m;
}

void echoSafetyFilter(std::ostream& o, const Scenario& s) {
  if (!s.has_safety_filter) return;
  const SafetyModel<double>& m = s.safety_filter;
  o << "  filter:\n    type: cbf\n    alpha: [" << formatDouble(m.alpha[0]) << ", "
    << formatDouble(m.alpha[1]) << "]\n"
    << blockFields(m, "    ");
}

}  // namespace formation::sim
