// The safety filter in the closed loop of every controller (controller.hpp's positionControl,
// the program's safety.filter): a head-on pair kept apart, a UAV driven at a wall stopping at
// the margin, the estimators not learning the filter's correction, and the filter off changing
// nothing.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <formation/formation.hpp>

#include "output.hpp"
#include "scenario.hpp"
#include "simulation.hpp"

using namespace formation;
using namespace formation::sim;

namespace {

Scenario fromText(const std::string& text, std::vector<Warning>* warnings = nullptr) {
  std::vector<Warning> w;
  return loadScenarioFromString(text, "test.yaml", warnings ? *warnings : w);
}

// Two UAVs 6 m apart swap places head-on (their straight references cross at t = 3.5 s), with
// the attitude loop closed at 1 kHz; FILTER is the safety.filter mapping.
std::string headOnPair(const std::string& filter) {
  return "name: pair\nduration: 10.0\ndt: 0.01\nattitude_substeps: 10\noutput_dt: 0.01\n"
         "controllers: [rbf_bsmc, bsmc, smc, mpc, rbf_bsmc_robust, bsmc_dob]\n"
         "leader: {type: hover, position: [0, 0, 2]}\n"
         "formation:\n  offsets: [[-3, 0, 0], [3, 0, 0]]\n  initial_positions: [[-3, 0, 2], [3, 0, 2]]\n"
         "  schedule:\n    - {start: 1.0, transition: 5.0, offsets: [[3, 0, 0], [-3, 0, 0]]}\n"
         "safety:\n  filter: " + filter + "\n";
}

// One UAV whose reference moves 6 m along x, through a wall at x in [3, 3.5] m.
std::string wall(const std::string& controllers, const std::string& extra = "") {
  return "name: wall\nduration: 12.0\ndt: 0.01\nattitude_substeps: 10\noutput_dt: 0.01\n"
         "controllers: " + controllers + "\n"
         "leader: {type: hover, position: [0, 0, 2]}\n"
         "formation:\n  offsets: [[0, 0, 0]]\n  initial_positions: [[0, 0, 2]]\n"
         "  schedule:\n    - {start: 1.0, transition: 4.0, offsets: [[6, 0, 0]]}\n"
         "scene:\n  boxes:\n    - {name: wall, min: [3, -5, 0], max: [3.5, 5, 6]}\n"
         "safety:\n  filter: {obstacle_margin: 0.2}\n" + extra;
}

}  // namespace

TEST_CASE("the safety filter keeps a head-on pair at least min_separation apart, for every controller",
          "[safety][closed_loop]") {
  const Scenario on = fromText(headOnPair("{min_separation: 0.6, tie_break_angle: 0.05}"));
  const Scenario off = fromText(headOnPair("{type: none}"));
  REQUIRE(on.has_safety_filter);
  REQUIRE(!off.has_safety_filter);
  RunOptions opt;
  opt.threads = 2;
  const auto with = runScenario(on, opt), without = runScenario(off, opt);
  REQUIRE(with.size() == 12);
  for (std::size_t k = 0; k < with.size(); ++k) {
    INFO(with[k].controller << " UAV " << with[k].uav);
    CHECK(!with[k].diverged());
    // Closest approach over every output sample (each step: output_dt = dt).
    double closest = 1e300;
    const auto& other = with[k % 2 == 0 ? k + 1 : k - 1];
    for (std::size_t j = 0; j < with[k].positions.size() && j < other.positions.size(); ++j)
      closest = std::min(closest, (with[k].positions[j] - other.positions[j]).norm());
    CHECK(closest >= 0.6);
    CHECK(with[k].metrics.min_separation == closest);
    CHECK(with[k].metrics.safety_active_time > 0);
    CHECK(with[k].metrics.safety_infeasible_steps == 0);
    // Without the filter the two vehicles' spheres (vehicle.radius 0.27 m) overlap (the paper's
    // rbf_bsmc diverges before they meet).
    if (with[k].controller != "rbf_bsmc") CHECK(without[k].metrics.min_separation < 2 * on.vehicleRadius());
    CHECK(without[k].metrics.safety_active_time == 0);
    // The pair still swaps: each ends near its new slot (the paper's rbf_bsmc keeps its bias).
    REQUIRE(!with[k].samples.empty());
    if (with[k].controller != "rbf_bsmc") CHECK(with[k].samples.back().error.norm() < 0.05);
  }
}

TEST_CASE("a UAV driven at a wall stops at obstacle_margin from it, for every controller",
          "[safety][closed_loop]") {
  const Scenario s = fromText(wall("[bsmc, smc, mpc, rbf_bsmc_robust, bsmc_dob]"));
  const double margin = s.safety_filter.obstacle_margin;
  const auto runs = runScenario(s);
  for (const auto& r : runs) {
    INFO(r.controller);
    REQUIRE(!r.diverged());
    REQUIRE(r.clearance.size() == 1);
    // Clearance of the vehicle's sphere at every substep: never inside the margin (1 mm of slack
    // for the attitude loop's lag), and at rest against it at the end (the reference is beyond).
    CHECK(r.clearance[0].min_clearance >= margin - 1e-3);
    const double x_end = r.samples.back().state.position.x();
    const double rest = 3.0 - x_end - s.vehicleRadius();
    CHECK(rest >= margin - 1e-3);
    CHECK(rest <= margin + 0.02);
    CHECK(r.samples.back().state.velocity.norm() < 0.01);
    CHECK(r.metrics.safety_max_correction > 1.0);
  }
}

TEST_CASE("the estimators do not learn the safety filter's correction as a disturbance",
          "[safety][closed_loop][estimator]") {
  // No wind: the true disturbance is zero. The filter holds the UAV at the wall for 6 s while
  // the law asks for several m/s^2 into it; the robust RBF learns from the tracking error too
  // (composite), which the correction keeps large. Told the correction as a saturation (its
  // anti-windup) and given the thrust the vehicle got (which includes the correction), each
  // estimate stays within 0.1 m/s^2 of zero, far inside its bound (g = 9.81 m/s^2 per axis).
  const Scenario s = fromText(wall("[rbf_bsmc_robust, bsmc_dob]", "gains:\n  rbf_robust: {learning: composite}\n"));
  const auto runs = runScenario(s);
  for (const auto& r : runs) {
    INFO(r.controller);
    REQUIRE(!r.diverged());
    double worst = 0, held_error = 0;
    for (const auto& smp : r.samples) {
      if (smp.t < 6.0) continue;  // at the wall from here on
      worst = std::max(worst, (smp.estimate / s.vehicle.mass).cwiseAbs().maxCoeff());
      held_error = std::max(held_error, smp.error.norm());
    }
    CHECK(held_error > 2.0);  // the reference is metres beyond the wall: the law pushes hard
    CHECK(worst < 0.1);
  }
}

TEST_CASE("safety.filter with type none gives the run without it, bit for bit", "[safety]") {
  const std::string base = "name: pair\nduration: 3.0\ndt: 0.01\ncontrollers: [bsmc, rbf_bsmc_robust]\n"
                           "leader: {type: hover, position: [0, 0, 2]}\n"
                           "formation:\n  offsets: [[-1, 0, 0], [1, 0, 0]]\n  initial_positions: [[-1, 0, 2], [1, 0, 2]]\n";
  const Scenario plain = fromText(base), none = fromText(base + "safety:\n  filter: {type: none, min_separation: 0.8}\n");
  const auto a = runScenario(plain), b = runScenario(none);
  CHECK(summaryCsv(a) == summaryCsv(b));
  CHECK(scenarioToYaml(plain) == scenarioToYaml(none));
  REQUIRE(a.size() == b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    REQUIRE(a[k].samples.size() == b[k].samples.size());
    for (std::size_t j = 0; j < a[k].samples.size(); ++j)
      CHECK(std::memcmp(a[k].samples[j].state.position.data(), b[k].samples[j].state.position.data(), 24) == 0);
  }
}

TEST_CASE("the echo of safety.filter reloads to the same filter", "[safety]") {
  const Scenario s = fromText(headOnPair("{min_separation: 0.7, obstacle_margin: 0.3, alpha: [3, 5], "
                                         "max_acceleration: 6, horizon: 2.5, tie_break_angle: -0.1, responsibility: 1}"));
  const Scenario again = fromText(scenarioToYaml(s));
  REQUIRE(again.has_safety_filter);
  const SafetyModel<double>& a = s.safety_filter;
  const SafetyModel<double>& b = again.safety_filter;
  CHECK(a.min_separation == 0.7);
  CHECK(b.min_separation == a.min_separation);
  CHECK(b.obstacle_margin == a.obstacle_margin);
  CHECK(b.alpha == a.alpha);
  CHECK(b.alpha[1] == 5);
  CHECK(b.max_acceleration == a.max_acceleration);
  CHECK(b.horizon == a.horizon);
  CHECK(b.tie_break_angle == a.tie_break_angle);
  CHECK(b.responsibility == 1);
  CHECK(b.vehicle_radius == a.vehicle_radius);
  CHECK(scenarioToYaml(again) == scenarioToYaml(s));
}
