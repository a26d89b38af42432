#pragma once
// The Scenario 1 wind as the authors' model builds it (docs/authors_code.md "Scenario 1"), for tests and
// benchmarks that use the library without the scenario loader (config/scenario1.yaml has the
// same components): steps of [10,15,5] N at 5 s, [5,-5,6] N at 10 s, [-4,-9,-5] N at 15 s,
// plus [4,-3,3] sin(pi t/3) and [-3,2,1] sin(2 pi t/3).
#include <utility>

#include <formation/wind.hpp>

namespace formation::testing {

inline Wind<double> scenario1Wind() {
  using V3 = Vec3<double>;
  Wind<double> w;
  for (auto [a, t0] : {std::pair{V3(10, 15, 5), 5.0}, {V3(5, -5, 6), 10.0}, {V3(-4, -9, -5), 15.0}}) {
    WindComponent<double> c;
    c.type = WindType::step;
    c.amplitude = a;
    c.start = t0;
    w.components.push_back(c);
  }
  WindComponent<double> s;
  s.type = WindType::sine;
  s.amplitude = V3(4, -3, 3);
  s.angular_frequency = M_PI / 3;
  w.components.push_back(s);
  s.amplitude = V3(-3, 2, 1);
  s.angular_frequency = 2 * M_PI / 3;
  w.components.push_back(s);
  return w;
}

}  // namespace formation::testing
