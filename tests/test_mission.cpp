// Missions: the formation schedule's blend and references, ground contact, phase metrics and
// the separation between UAVs.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <functional>
#include <vector>

#include <formation/formation.hpp>

using namespace formation;

namespace {

// Central differences of a scalar function.
template <class F> double diff1(F f, double x, double h) { return (f(x + h) - f(x - h)) / (2 * h); }

Vec3<double> centralDiff(const std::function<Vec3<double>(double)>& f, double t, double h) {
  return (f(t + h) - f(t - h)) / (2 * h);
}

FormationScheduled twoChanges() {
  FormationScheduled f;
  f.initial = {Vec3<double>(2, 0, 0), Vec3<double>(0, 0, 2)};
  FormationChange<double> a;
  a.start = 1.0;
  a.transition = 2.0;
  a.offsets = {Vec3<double>(0, 1, 0), Vec3<double>(0, -1, 1)};
  FormationChange<double> b;
  b.start = 4.0;
  b.transition = 0.5;
  b.offsets = {Vec3<double>(-1, 0, 3), Vec3<double>(1, 0, -1)};
  f.changes = {a, b};
  return f;
}

}  // namespace

TEST_CASE("smoothstep7: endpoints, vanishing first three derivatives, derivatives against finite differences",
          "[schedule]") {
  const Blend<double> b0 = smoothstep7(0.0), b1 = smoothstep7(1.0);
  CHECK(b0.s == 0.0);
  CHECK(b1.s == 1.0);
  for (const Blend<double>& b : {b0, b1}) {
    CHECK(b.ds == 0.0);
    CHECK(b.dds == 0.0);
    CHECK(b.ddds == 0.0);
  }
  // Just inside the ends the derivatives tend to zero (continuity with the held offsets).
  for (double u : {1e-4, 1 - 1e-4}) {
    const Blend<double> b = smoothstep7(u);
    CHECK(std::abs(b.ds) < 1e-9);
    CHECK(std::abs(b.dds) < 1e-5);
    CHECK(std::abs(b.ddds) < 0.1);
  }
  CHECK(smoothstep7(0.5).s == Approx(0.5).margin(1e-15));  // symmetric: s(1-u) = 1 - s(u)
  CHECK(smoothstep7(0.5).ds == Approx(140.0 / 64.0));       // peak rate 35/16
  const double h = 1e-5;
  for (double u : {0.05, 0.2, 0.37, 0.5, 0.81, 0.96}) {
    INFO("u = " << u);
    CHECK(smoothstep7(u).s + smoothstep7(1 - u).s == Approx(1.0).margin(1e-14));
    CHECK(smoothstep7(u).ds == Approx(diff1([](double x) { return smoothstep7(x).s; }, u, h)).epsilon(1e-7));
    CHECK(smoothstep7(u).dds == Approx(diff1([](double x) { return smoothstep7(x).ds; }, u, h)).epsilon(1e-6).margin(1e-8));
    CHECK(smoothstep7(u).ddds == Approx(diff1([](double x) { return smoothstep7(x).dds; }, u, h)).epsilon(1e-6));
    CHECK(smoothstep7(u).s >= 0.0);
    CHECK(smoothstep7(u).s <= 1.0);
    CHECK(smoothstep7(u).ds > 0.0);  // monotone: no overshoot of the new offsets
  }
}

TEST_CASE("formation schedule: held sets, blend endpoints, analytic offset rates against finite differences",
          "[schedule]") {
  const FormationScheduled f = twoChanges();
  REQUIRE(f.valid());
  for (std::size_t i = 0; i < 2; ++i) {
    INFO("UAV " << i);
    // Held before, between and after the changes: exactly the sets, zero rates.
    for (double t : {0.0, 0.999, 3.0, 3.5, 4.5, 10.0}) {
      const OffsetSample<double> o = f.offset(i, t);
      const auto& want = t < 1 ? f.initial[i] : t < 4 ? f.changes[0].offsets[i] : f.changes[1].offsets[i];
      CHECK(o.delta == want);
      CHECK(!o.moving);
      CHECK(o.velocity == Vec3<double>::Zero());
      CHECK(o.acceleration == Vec3<double>::Zero());
    }
    // Continuous at both ends of each transition.
    for (const auto& c : f.changes) {
      CHECK((f.offset(i, c.start + 1e-9).delta - f.offset(i, c.start - 1e-9).delta).norm() < 1e-12);
      const double end = c.start + c.transition;
      CHECK((f.offset(i, end - 1e-9).delta - f.offset(i, end + 1e-9).delta).norm() < 1e-12);
      CHECK(f.offset(i, end - 1e-6).velocity.norm() < 1e-9);
    }
    // Inside: the rates are the derivatives of the offset.
    for (double t : {1.1, 1.7, 2.0, 2.9, 4.05, 4.3, 4.45}) {
      INFO("t = " << t);
      const OffsetSample<double> o = f.offset(i, t);
      CHECK(o.moving);
      const double h = 1e-5;
      const Vec3<double> v = centralDiff([&](double x) { return f.offset(i, x).delta; }, t, h);
      const Vec3<double> a = centralDiff([&](double x) { return f.offset(i, x).velocity; }, t, h);
      CHECK((o.velocity - v).norm() < 1e-7 * (1 + v.norm()));
      CHECK((o.acceleration - a).norm() < 1e-5 * (1 + a.norm()));
    }
  }
  // Invalid schedules.
  FormationScheduled bad = f;
  bad.changes[1].start = 2.5;  // inside the first transition
  CHECK(!bad.valid());
  bad = f;
  bad.changes[0].offsets.pop_back();
  CHECK(!bad.valid());
  bad = f;
  bad.changes[0].transition = 0;
  CHECK(!bad.valid());
}

TEST_CASE("formation schedule and ground in single precision agree with double", "[schedule][ground]") {
  const FormationScheduled d = twoChanges();
  FormationSchedulef f;
  for (const auto& v : d.initial) f.initial.push_back(v.cast<float>());
  for (const auto& c : d.changes) {
    FormationChange<float> cf;
    cf.start = static_cast<float>(c.start);
    cf.transition = static_cast<float>(c.transition);
    for (const auto& v : c.offsets) cf.offsets.push_back(v.cast<float>());
    f.changes.push_back(cf);
  }
  for (float t : {0.5f, 1.7f, 4.2f, 6.0f}) {
    const OffsetSample<float> of = f.offset(1, t);
    const OffsetSample<double> od = d.offset(1, static_cast<double>(t));
    CHECK((of.delta.cast<double>() - od.delta).norm() < 1e-5);
    CHECK((of.velocity.cast<double>() - od.velocity).norm() < 1e-4);
    CHECK((of.acceleration.cast<double>() - od.acceleration).norm() < 1e-3);
  }
  GroundParamsf g;
  g.enabled = true;
  Vec3<float> p(0, 0, -0.01f), v(0.5f, 0, -2.0f);
  const GroundContact<float> c = applyGround(g, p, v);
  CHECK(c.crash);
  CHECK(c.impact_speed == 2.0f);
  CHECK(p.z() == 0.0f);
}

TEST_CASE("follower reference with a moving offset under a turning leader: eq. 3's derivatives are analytic",
          "[schedule]") {
  const FormationScheduled f = twoChanges();
  SpiralTrajectory<double> spiral;
  spiral.center = Vec3<double>(0, 0, 5);
  spiral.radius = 5;
  spiral.period = 20;
  spiral.climb_rate = 0.5;
  spiral.yaw_offset = M_PI / 2;
  const LeaderTrajectory<double> leader = spiral;
  auto ref = [&](std::size_t i, double t) { return followerReference(evaluate(leader, t), f.offset(i, t)); };
  for (std::size_t i = 0; i < 2; ++i)
    for (double t : {0.5, 1.3, 2.2, 2.8, 4.2, 6.0}) {
      INFO("UAV " << i << ", t = " << t);
      const double h = 1e-5;
      const FollowerReference<double> r = ref(i, t);
      const Vec3<double> v = centralDiff([&](double x) { return ref(i, x).translation.position; }, t, h);
      const Vec3<double> a = centralDiff([&](double x) { return ref(i, x).translation.velocity; }, t, h);
      CHECK((r.translation.velocity - v).norm() < 1e-6 * (1 + v.norm()));
      CHECK((r.translation.acceleration - a).norm() < 1e-5 * (1 + a.norm()));
      // A held offset gives eq. 3 with the constant Delta, bit for bit.
      const OffsetSample<double> o = f.offset(i, t);
      if (!o.moving) {
        const FollowerReference<double> r0 = followerReference(evaluate(leader, t), o.delta);
        CHECK(std::memcmp(&r0, &r, sizeof r) == 0);
      }
    }
}

TEST_CASE("ground: a vehicle rests on it, lifts off with thrust, and a fast touch-down is a crash", "[ground]") {
  GroundParamsd g;
  g.enabled = true;
  g.crash_speed = 1.0;
  QuadrotorParamsd p;
  PlantOptions<double> opt;
  auto fall = [&](double height, double thrust, double seconds, double& impact, bool& crashed) {
    QuadrotorStated x;
    x.position = Vec3<double>(0.5, -0.3, height);
    QuadrotorInput<double> u;
    u.thrust = thrust;
    impact = 0;
    crashed = false;
    const double h = 1e-3;
    for (int k = 0; k < static_cast<int>(seconds / h); ++k) {
      integratePlant(p, opt, x, u, Vec3<double>::Zero(), [](double) { return Vec3<double>::Zero(); }, k * h, h);
      const GroundContact<double> c = applyGround(g, x.position, x.velocity);
      if (c.contact && c.impact_speed > impact) impact = c.impact_speed;
      crashed = crashed || c.crash;
      REQUIRE(x.position.z() >= 0.0);
    }
    return x;
  };
  double impact = 0;
  bool crashed = false;
  // On the ground with half the weight as thrust: it stays exactly where it is.
  QuadrotorStated x = fall(0.0, 0.5 * p.mass * p.gravity, 2.0, impact, crashed);
  CHECK(x.position == Vec3<double>(0.5, -0.3, 0));
  CHECK(x.velocity == Vec3<double>::Zero());
  CHECK(!crashed);
  // With 1.5 times the weight it lifts off: z = a t^2 / 2, a = g / 2.
  x = fall(0.0, 1.5 * p.mass * p.gravity, 1.0, impact, crashed);
  CHECK(x.position.z() == Approx(0.25 * p.gravity).epsilon(1e-2));
  // Free fall from 2 m: touches down at sqrt(2 g h) (within a substep), a crash.
  x = fall(2.0, 0.0, 1.0, impact, crashed);
  CHECK(crashed);
  CHECK(impact == Approx(std::sqrt(2 * p.gravity * 2.0)).epsilon(2e-3));
  CHECK(x.position.z() == 0.0);
  // From 4 cm: 0.89 m/s, below the crash speed; it then rests.
  x = fall(0.04, 0.0, 1.0, impact, crashed);
  CHECK(!crashed);
  CHECK(impact == Approx(std::sqrt(2 * p.gravity * 0.04)).epsilon(2e-2));
  CHECK(x.velocity == Vec3<double>::Zero());
  // Disabled: nothing happens.
  GroundParamsd off;
  Vec3<double> pos(0, 0, -1), vel(0, 0, -3);
  CHECK(!applyGround(off, pos, vel).contact);
  CHECK(pos.z() == -1.0);
}

#ifdef FORMATION_HAVE_SIM_CORE
#include "output.hpp"
#include "scenario.hpp"
#include "simulation.hpp"

namespace {
formation::sim::Scenario load(const std::string& relative) {
  std::vector<formation::sim::Warning> warnings;
  return formation::sim::loadScenario(std::string(FORMATION_SOURCE_DIR) + "/" + relative, warnings);
}
bool sameBits(const formation::sim::Sample& a, const formation::sim::Sample& b) {
  const auto v = [](const Vec3<double>& x, const Vec3<double>& y) { return std::memcmp(x.data(), y.data(), 24) == 0; };
  return a.t == b.t && v(a.error, b.error) && v(a.estimate, b.estimate) && v(a.state.position, b.state.position) &&
         v(a.state.velocity, b.state.velocity) && v(a.state.euler, b.state.euler) &&
         v(a.state.euler_rate, b.state.euler_rate) && v(a.reference, b.reference) &&
         std::memcmp(&a.thrust, &b.thrust, sizeof a.thrust) == 0 && v(a.torque, b.torque);
}
}  // namespace

TEST_CASE("a schedule whose only change starts after the run gives today's numbers, bit for bit", "[schedule]") {
  using namespace formation::sim;
  const Scenario base = load("config/scenario1.yaml");
  Scenario later = base;
  ScheduleEntry e;
  e.name = "never";
  e.change.start = base.duration + 1.0;
  e.change.transition = 2.0;
  e.change.offsets = {V3(0, 1, 0), V3(0, 2, 0), V3(0, 3, 0)};
  later.schedule = {e};
  RunOptions opt;
  opt.threads = 2;
  const auto a = runScenario(base, opt), b = runScenario(later, opt);
  REQUIRE(a.size() == b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    INFO(a[k].controller << " UAV " << a[k].uav);
    REQUIRE(a[k].samples.size() == b[k].samples.size());
    bool same = true;
    for (std::size_t j = 0; j < a[k].samples.size(); ++j) same = same && sameBits(a[k].samples[j], b[k].samples[j]);
    CHECK(same);
  }
  CHECK(summaryCsv(a) == summaryCsv(b));
}

TEST_CASE("phases tile the run and their errors recombine into the run's RMS; min_separation is the closest pair",
          "[phases][separation]") {
  using namespace formation::sim;
  std::vector<Warning> warnings;
  const Scenario s = loadScenario(std::string(FORMATION_SOURCE_DIR) + "/tests/cli/scenarios/schedule_takeoff.yaml", warnings);
  const std::vector<PhaseSpec> phases = s.phases();
  REQUIRE(phases.size() == 6);  // takeoff, line, to_triangle, triangle, to_column, column
  CHECK(phases[0].kind == "takeoff");
  CHECK(phases[2].name == "to_triangle");
  CHECK(phases[2].kind == "transition");
  CHECK(phases[2].start == 1.5);
  CHECK(phases[2].end == 2.5);
  CHECK(phases.back().end == s.duration);
  for (std::size_t k = 1; k < phases.size(); ++k) CHECK(phases[k].start == phases[k - 1].end);
  const auto runs = runScenario(s);
  for (const auto& r : runs) {
    INFO(r.controller << " UAV " << r.uav);
    REQUIRE(!r.diverged());
    long n = 0;
    double e2 = 0, mx = 0;
    for (const auto& pm : r.metrics.phases) {
      n += pm.samples;
      e2 += pm.sum_e2;
      mx = std::max(mx, pm.max());
    }
    CHECK(n == r.metrics.samples);
    CHECK(std::sqrt(e2 / static_cast<double>(n)) == Approx(r.metrics.rmse).epsilon(1e-12));
    double brute = 1e300, brute_max = 0;
    for (const auto& q : runs) {
      if (q.controller != r.controller || q.uav == r.uav) continue;
      for (std::size_t j = 0; j < r.samples.size(); ++j)
        brute = std::min(brute, (r.samples[j].state.position - q.samples[j].state.position).norm());
    }
    for (const auto& smp : r.samples) brute_max = std::max(brute_max, smp.error.norm());
    CHECK(mx == Approx(brute_max).epsilon(1e-12));
    CHECK(r.metrics.min_separation == Approx(brute).epsilon(1e-12));
    // Started on the ground at rest: the first samples are at z = 0 or above, never below.
    for (const auto& smp : r.samples) CHECK(smp.state.position.z() >= 0.0);
  }
}
#endif
