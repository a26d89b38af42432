// Sampled time series: measured disturbances (wind `type: series`) and measured reference paths
// (leader `type: series`, the not-a-knot cubic spline), the library's evaluation by hand, and
// the program's files: values, errors at the CSV's line and column, limits, paths, echo, uavs.
#include <catch2/catch.hpp>

#include <cmath>
#include <memory>
#include <vector>

#include <formation/formation.hpp>

using namespace formation;
using V3 = Vec3<double>;

namespace {

Series3<double> handSeries() {
  Series3<double> s;
  s.t = {0, 1, 3, 4};
  s.value = {V3(0.25, -0.5, 1), V3(0.75, 0.5, 0), V3(-0.25, 1.5, 0.5), V3(0.25, 0, 0)};
  return s;
}

/// The series read by hand: the bracketing samples found by a linear scan.
V3 byHand(const Series3<double>& s, double t, SeriesInterpolation in, SeriesOutside out) {
  const double t0 = s.t.front(), t1 = s.t.back();
  if (t < t0 || t > t1) {
    if (out == SeriesOutside::zero) return V3::Zero();
    if (out == SeriesOutside::hold) return t < t0 ? s.value.front() : s.value.back();
    const double p = t1 - t0;
    while (t > t1) t -= p;  // repeat (exact for the dyadic times used here)
    while (t < t0) t += p;
    if (t == t1) t = t0;
  }
  if (t == t1) return s.value.back();
  std::size_t k = 0;
  while (!(s.t[k] <= t && t < s.t[k + 1])) ++k;
  if (in == SeriesInterpolation::hold) return s.value[k];
  const double w = (t - s.t[k]) / (s.t[k + 1] - s.t[k]);
  return (1 - w) * s.value[k] + w * s.value[k + 1];
}

}  // namespace

TEST_CASE("series: linear and hold between samples, hold, zero and repeat outside, by hand", "[series]") {
  const Series3<double> s = handSeries();
  using I = SeriesInterpolation;
  using O = SeriesOutside;
  // Literal values.
  CHECK(s(0.5, I::linear, O::hold) == V3(0.5, 0, 0.5));
  CHECK(s(2.0, I::linear, O::hold) == V3(0.25, 1, 0.25));
  CHECK(s(2.0, I::hold, O::hold) == V3(0.75, 0.5, 0));
  CHECK(s(3.0, I::hold, O::hold) == V3(-0.25, 1.5, 0.5));
  CHECK(s(4.0, I::linear, O::zero) == V3(0.25, 0, 0));   // the last sample is inside
  CHECK(s(0.0, I::linear, O::zero) == V3(0.25, -0.5, 1));
  CHECK(s(-1.0, I::linear, O::hold) == V3(0.25, -0.5, 1));
  CHECK(s(9.0, I::linear, O::hold) == V3(0.25, 0, 0));
  CHECK(s(-0.125, I::linear, O::zero) == V3::Zero());
  CHECK(s(4.125, I::linear, O::zero) == V3::Zero());
  CHECK(s(4.5, I::linear, O::repeat) == V3(0.5, 0, 0.5));   // = s(0.5)
  CHECK(s(8.0, I::linear, O::repeat) == V3(0.25, -0.5, 1));  // = s(0): just after t_last, the first again
  CHECK(s(-3.5, I::linear, O::repeat) == V3(0.5, 0, 0.5));  // -3.5 + 4 = 0.5
  CHECK(s(6.0, I::hold, O::repeat) == V3(0.75, 0.5, 0));    // = s(2) held
  CHECK(s(std::nan(""), I::linear, O::hold) == V3::Zero());
  // Every eighth of a second from -6 to 14 s, every mode, against the linear scan.
  for (int k = -48; k <= 112; ++k) {
    const double t = k / 8.0;
    for (I in : {I::linear, I::hold})
      for (O out : {O::hold, O::zero, O::repeat}) {
        INFO("t = " << t << ", interpolation " << int(in) << ", outside " << int(out));
        CHECK(s(t, in, out) == byHand(s, t, in, out));
      }
  }
}

TEST_CASE("wind series component: time_offset, scale, acceleration times mass, uavs", "[series][wind]") {
  auto samples = std::make_shared<Series3<double>>(handSeries());
  WindComponent<double> c;
  c.type = WindType::series;
  c.series = samples;
  c.time_offset = 0.5;
  c.scale = -2;
  // The sample at the series' time tau acts at t = tau + time_offset, times the scale.
  CHECK(c(1.0) == V3(-1, 0, -1));   // -2 * s(0.5)
  CHECK(c(0.5) == V3(-0.5, 1, -2));  // -2 * s(0)
  Wind<double> wind{{c}};
  CHECK(wind(1.0) == V3(-1, 0, -1));
  CHECK(wind.airVelocity(1.0) == V3::Zero());
  wind.components[0].kind = WindKind::acceleration;
  wind.components[0].mass = 0.75;
  CHECK(wind(1.0) == V3(-0.75, 0, -0.75));  // an acceleration acts as mass x value
  wind.components[0].kind = WindKind::velocity;
  CHECK(wind(1.0) == V3::Zero());
  CHECK(wind.airVelocity(1.0) == V3(-1, 0, -1));
  CHECK(wind.airPart().components.size() == 1);
  // Copies share the samples.
  const Wind<double> copy = wind;
  CHECK(copy.components[0].series.get() == samples.get());
  CHECK(samples.use_count() == 4);  // samples, c, wind, copy
  // Wind::scale multiplies a series' scale too.
  wind.components[0].kind = WindKind::force;
  wind.scale(0.5);
  CHECK(wind(1.0) == V3(-0.5, 0, -0.5));
  // uavs: forUav keeps the components acting on that UAV, in order.
  WindComponent<double> a, b;
  a.amplitude = V3(1, 0, 0);
  b.amplitude = V3(0, 2, 0);
  b.uavs = {1, 3};
  const Wind<double> w{{a, b}};
  CHECK(w.forUav(0)(0) == V3(1, 0, 0));
  CHECK(w.forUav(1)(0) == V3(1, 2, 0));
  CHECK(w.forUav(2).components.size() == 1);
  CHECK(w.forUav(3).components.size() == 2);
  // A series without samples is zero.
  WindComponent<double> empty;
  empty.type = WindType::series;
  CHECK(empty(1.0) == V3::Zero());
}

namespace {

CubicSpline<double> spline1(const std::vector<double>& t, const std::vector<double>& y) {
  return CubicSpline<double>::notAKnot(t, y, 1);
}

void at(const CubicSpline<double>& s, double t, double out[4], int d = 0) { s.evaluate(d, t, out); }

}  // namespace

TEST_CASE("cubic spline (not-a-knot): a cubic is reproduced from 4 or more samples, derivatives too", "[series][spline]") {
  // p(t) = 2 - t + 0.5 t^2 - 0.25 t^3, on uneven knots.
  auto p = [](double t) { return 2 - t + 0.5 * t * t - 0.25 * t * t * t; };
  auto dp = [](double t) { return -1 + t - 0.75 * t * t; };
  auto ddp = [](double t) { return 1 - 1.5 * t; };
  for (const std::vector<double>& t : {std::vector<double>{-1, 0.5, 1, 2.5}, std::vector<double>{0, 0.3, 1, 1.2, 2.7, 3, 4.5}}) {
    std::vector<double> y;
    for (double x : t) y.push_back(p(x));
    const CubicSpline<double> s = spline1(t, y);
    REQUIRE(s.allFinite());
    for (double x = t.front(); x <= t.back(); x += 0.05) {
      double d[4];
      at(s, x, d);
      INFO("t = " << x << ", knots " << t.size());
      CHECK(d[0] == Approx(p(x)).margin(1e-12));
      CHECK(d[1] == Approx(dp(x)).margin(1e-11));
      CHECK(d[2] == Approx(ddp(x)).margin(1e-10));
      CHECK(d[3] == Approx(-1.5).margin(1e-9));
    }
  }
}

TEST_CASE("cubic spline (not-a-knot): values by hand - 3 samples the parabola, 2 the line", "[series][spline]") {
  // y = 0, 1, 0, 1, 0 at t = 0..4: second derivatives m = -8, -2, 4, -2, -8 (worked by hand:
  // rows m0 + 4 m1 + m2 = -12, m1 + 4 m2 + m3 = 12, m2 + 4 m3 + m4 = -12 with m0 = 2 m1 - m2,
  // m4 = 2 m3 - m2); the first piece is 4 u - 4 u^2 + u^3.
  const CubicSpline<double> s = spline1({0, 1, 2, 3, 4}, {0, 1, 0, 1, 0});
  double d[4];
  at(s, 0.5, d);
  CHECK(d[0] == Approx(1.125).margin(1e-14));
  CHECK(d[1] == Approx(0.75).margin(1e-14));
  CHECK(d[2] == Approx(-5).margin(1e-14));
  CHECK(d[3] == Approx(6).margin(1e-14));
  at(s, 2.0, d);  // the middle knot, by symmetry a maximum... of the second derivative: m2 = 4
  CHECK(d[0] == Approx(0).margin(1e-14));
  CHECK(d[1] == Approx(0).margin(1e-14));
  CHECK(d[2] == Approx(4).margin(1e-14));
  at(s, 3.5, d);  // symmetric to 0.5
  CHECK(d[0] == Approx(1.125).margin(1e-14));
  CHECK(d[1] == Approx(-0.75).margin(1e-14));
  // Three samples: the parabola through them, y = t^2 - t at t = 0, 1, 3.
  const CubicSpline<double> q = spline1({0, 1, 3}, {0, 0, 6});
  at(q, 2.0, d);
  CHECK(d[0] == Approx(2).margin(1e-14));
  CHECK(d[1] == Approx(3).margin(1e-14));
  CHECK(d[2] == Approx(2).margin(1e-14));
  CHECK(d[3] == Approx(0).margin(1e-14));
  // Two samples: the straight line.
  const CubicSpline<double> l = spline1({1, 3}, {2, 6});
  at(l, 2.5, d);
  CHECK(d[0] == Approx(5).margin(1e-14));
  CHECK(d[1] == Approx(2).margin(1e-14));
  CHECK(d[2] == 0);
  // Outside: the first value before, the last after, at rest.
  at(s, -1, d);
  CHECK((d[0] == 0 && d[1] == 0 && d[2] == 0 && d[3] == 0));
  at(l, 0.5, d);
  CHECK((d[0] == 2 && d[1] == 0 && d[2] == 0));
  at(l, 7, d);
  CHECK((d[0] == Approx(6).margin(1e-14) && d[1] == 0 && d[2] == 0 && d[3] == 0));
  at(l, 3, d);  // at the last sample itself, the spline's own derivative
  CHECK(d[1] == Approx(2).margin(1e-14));
  at(l, 1, d);  // and at the first
  CHECK(d[1] == Approx(2).margin(1e-14));
}

TEST_CASE("cubic spline: position, velocity and acceleration continuous at every knot", "[series][spline]") {
  // Uneven samples of something that is not a polynomial.
  std::vector<double> t, y;
  double x = 0;
  for (int k = 0; k < 40; ++k) {
    t.push_back(x);
    y.push_back(std::sin(1.3 * x) + 0.2 * std::cos(5 * x) + (k % 3 == 0 ? 0.1 : 0));
    x += 0.05 + 0.1 * ((k * 7) % 5);
  }
  const CubicSpline<double> s = spline1(t, y);
  REQUIRE(s.allFinite());
  for (std::size_t k = 0; k < t.size(); ++k) {
    double d[4];
    at(s, t[k], d);
    CHECK(d[0] == Approx(y[k]).margin(1e-12));  // it interpolates
  }
  // At each interior knot, the left piece's end equals the right piece's start (C2); the third
  // derivative jumps except at the second and second-to-last knots (not-a-knot).
  for (std::size_t k = 1; k + 1 < t.size(); ++k) {
    const double* L = &s.coef[(k - 1) * 4];
    const double* R = &s.coef[k * 4];
    const double h = t[k] - t[k - 1];
    const double value = L[0] + h * (L[1] + h * (L[2] + h * L[3]));
    const double slope = L[1] + h * (2 * L[2] + 3 * L[3] * h);
    const double curvature = 2 * L[2] + 6 * L[3] * h;
    INFO("knot " << k << " at t = " << t[k]);
    CHECK(value == Approx(R[0]).margin(1e-12));
    CHECK(slope == Approx(R[1]).margin(1e-10));
    CHECK(curvature == Approx(2 * R[2]).margin(1e-8));
    if (k == 1 || k + 2 == t.size()) CHECK(L[3] == Approx(R[3]).margin(1e-8));
  }
}

TEST_CASE("series trajectory: x, y, z and yaw from the spline - fixed or heading yaw without a column", "[series][leader]") {
  // x = t, y = 2 t, z = 1 + t^2 / 2 (a quadratic: exact), yaw = 0.1 t.
  std::vector<double> t = {0, 1, 2, 3, 4}, rows;
  for (double x : t) rows.insert(rows.end(), {x, 2 * x, 1 + 0.5 * x * x, 0.1 * x});
  SeriesTrajectory<double> leader;
  leader.spline = std::make_shared<CubicSpline<double>>(CubicSpline<double>::notAKnot(t, rows, 4));
  const LeaderTrajectory<double> any = leader;
  const LeaderSample<double> s = evaluate(any, 2.5);
  CHECK(s.position.isApprox(V3(2.5, 5, 1 + 0.5 * 6.25), 1e-12));
  CHECK(s.velocity.isApprox(V3(1, 2, 2.5), 1e-12));
  CHECK(s.acceleration.isApprox(V3(0, 0, 1), 1e-11));
  CHECK(s.yaw == Approx(0.25).margin(1e-13));
  CHECK(s.yaw_rate == Approx(0.1).margin(1e-13));
  CHECK(s.yaw_acceleration == Approx(0).margin(1e-12));
  // Without a yaw coordinate: fixed, or the heading of the horizontal velocity (atan2(2, 1)).
  std::vector<double> xyz;
  for (double x : t) xyz.insert(xyz.end(), {x, 2 * x, 1 + 0.5 * x * x});
  SeriesTrajectory<double> fixed;
  fixed.spline = std::make_shared<CubicSpline<double>>(CubicSpline<double>::notAKnot(t, xyz, 3));
  fixed.yaw = YawMode<double>{false, 0.3};
  CHECK(fixed(1.5).yaw == 0.3);
  SeriesTrajectory<double> heading = fixed;
  heading.yaw = YawMode<double>{};
  CHECK(heading(1.5).yaw == Approx(std::atan2(2.0, 1.0)).margin(1e-12));
  CHECK(heading(1.5).yaw_rate == Approx(0).margin(1e-11));
  // Before the first and after the last sample: held, at rest.
  const LeaderSample<double> after = fixed(10);
  CHECK(after.position.isApprox(V3(4, 8, 9), 1e-12));
  CHECK(after.velocity == V3::Zero());
  CHECK(after.acceleration == V3::Zero());
  CHECK(fixed(-1).position == V3(0, 0, 1));
}

#ifdef FORMATION_HAVE_SIM_CORE
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "scenario.hpp"
#include "series_file.hpp"
#include "simulation.hpp"
#include "sim_test_files.hpp"

namespace fs = std::filesystem;
using namespace formation::sim;
using formation::testing::scratch;

namespace {

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

const char* kHandCsv = "t,x,y,z\n0,0.25,-0.5,1\n1,0.75,0.5,0\n3,-0.25,1.5,0.5\n4,0.25,0,0\n";

/// Six UAVs hovering; UAV k (1-based) meets wind component k - 1 (UAV 6 only a constant).
std::string replayScenario(const std::string& file) {
  return "name: replay\nduration: 10.0\ndt: 0.015625\noutput_dt: 0.125\nsettle_time: 1.0\n"
         "plant: {attitude_coupling: commanded, mass: 0.75}\n"
         "leader: {type: hover, position: [0, 0, 5]}\n"
         "formation:\n  offsets: [[0, 0, 0], [2, 0, 0], [4, 0, 0], [6, 0, 0], [8, 0, 0], [10, 0, 0]]\n"
         "  initial_positions: [[0, 0, 5], [2, 0, 5], [4, 0, 5], [6, 0, 5], [8, 0, 5], [10, 0, 5]]\n"
         "wind:\n"
         "  - {type: series, file: " + file + ", kind: force, time_offset: 0.5, uavs: [1]}\n"
         "  - {type: series, file: " + file + ", kind: force, interpolation: hold, uavs: [2]}\n"
         "  - {type: series, file: " + file + ", kind: force, time_offset: 1, outside: zero, uavs: [3]}\n"
         "  - {type: series, file: " + file + ", kind: force, outside: repeat, uavs: [4]}\n"
         "  - {type: series, file: " + file + ", kind: acceleration, scale: -2, time_offset: -0.5, uavs: [5]}\n"
         "  - {type: constant, amplitude: [0.125, 0, 0], uavs: [6]}\n"
         "controllers: [bsmc]\n";
}

Scenario loadText(const std::string& text, const std::string& file) {
  std::vector<Warning> w;
  return loadScenarioFromString(text, file, w);
}

/// The InputError of loading `text` as `file` (fails the test when it loads).
/// `text` with `from` replaced by `to` (which must occur).
std::string sub(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

InputError errorOf(const std::string& text, const std::string& file) {
  try {
    loadText(text, file);
  } catch (const InputError& e) {
    return e;
  }
  FAIL("the scenario loaded");
  return InputError("", 0, 0, "");
}

std::string seriesLeaderScenario(const std::string& file, const std::string& extra = "") {
  return "name: lead\nduration: 2.0\ndt: 0.01\nsettle_time: 1.0\n"
         "leader: {type: series, file: " + file + extra + "}\n"
         "formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 1]]}\ncontrollers: [bsmc]\n";
}

}  // namespace

TEST_CASE("replayed disturbance: the sample d is the file interpolated by hand, every mode", "[series][program]") {
  const fs::path dir = scratch("series_replay");
  write(dir / "wind" / "gust.csv", kHandCsv);
  write(dir / "scenario.yaml", replayScenario("wind/gust.csv"));
  std::vector<Warning> warnings;
  const Scenario s = loadScenario((dir / "scenario.yaml").string(), warnings);
  const std::vector<UavRun> runs = runScenario(s, {});
  REQUIRE(runs.size() == 6);
  const Series3<double> h = handSeries();
  using I = SeriesInterpolation;
  using O = SeriesOutside;
  for (const UavRun& run : runs) {
    REQUIRE_FALSE(run.diverged());
    REQUIRE(run.samples.size() == 80);
    for (const Sample& smp : run.samples) {
      const double t = smp.t;
      V3 expected;
      switch (run.uav) {
        case 1: expected = byHand(h, t - 0.5, I::linear, O::hold); break;
        case 2: expected = byHand(h, t, I::hold, O::hold); break;
        case 3: expected = byHand(h, t - 1, I::linear, O::zero); break;
        case 4: expected = byHand(h, t, I::linear, O::repeat); break;
        case 5: expected = byHand(h, t + 0.5, I::linear, O::hold) * -2 * 0.75; break;  // x the true mass
        default: expected = V3(0.125, 0, 0);
      }
      INFO("UAV " << run.uav << " at t = " << t);
      CHECK(smp.disturbance == expected);
    }
  }
  // Spot values: UAV 1 at t = 1 (series time 0.5), UAV 5 at t = 1.5 (series time 2).
  CHECK(runs[0].samples[8].disturbance == V3(0.5, 0, 0.5));
  CHECK(runs[4].samples[12].disturbance == V3(-0.375, -1.5, -0.375));
  fs::remove_all(dir);
}

TEST_CASE("series files: paths relative to the scenario - the echo writes them absolute and reloads the same run",
          "[series][program]") {
  const fs::path dir = scratch("series_echo");
  write(dir / "in" / "gust.csv", kHandCsv);
  write(dir / "in" / "path.csv", "t,x,y,z\n0,0,0,5\n1,1,0,5\n2,2,1,5.5\n3,2,2,6\n");
  const std::string text = sub(replayScenario("gust.csv"), "leader: {type: hover, position: [0, 0, 5]}",
                               "leader: {type: series, file: path.csv}");
  write(dir / "in" / "scenario.yaml", text);
  std::vector<Warning> warnings;
  const Scenario first = loadScenario((dir / "in" / "scenario.yaml").string(), warnings);
  const std::string echo = scenarioToYaml(first);
  const std::string abs = fs::absolute(dir / "in").lexically_normal().string();
  CHECK(echo.find("file: \"" + abs + "/gust.csv\", kind: force, scale: 1.0, time_offset: 0.5, interpolation: linear, "
                  "outside: hold, uavs: [1]}") != std::string::npos);
  CHECK(echo.find("kind: acceleration, scale: -2.0, time_offset: -0.5, interpolation: linear, outside: hold, uavs: [5]")
        != std::string::npos);
  CHECK(echo.find("  type: series\n  file: \"" + abs + "/path.csv\"\n  yaw: 0.0\n") != std::string::npos);
  CHECK(echo.find("{type: constant, amplitude: [0.125, 0.0, 0.0], uavs: [6]}") != std::string::npos);
  // The echo in another folder (as formation_sim writes it into the output folder) reloads the
  // same scenario: the same echo and the same samples.
  write(dir / "out" / "scenario.yaml", echo);
  const Scenario second = loadScenario((dir / "out" / "scenario.yaml").string(), warnings);
  CHECK(scenarioToYaml(second) == echo);
  Scenario a = first, b = second;
  a.controllers = b.controllers = {"smc"};
  a.duration = b.duration = 1.0;
  const std::vector<UavRun> ra = runScenario(a, {}), rb = runScenario(b, {});
  REQUIRE(ra.size() == rb.size());
  for (std::size_t j = 0; j < ra.size(); ++j)
    for (std::size_t k = 0; k < ra[j].samples.size(); ++k) {
      CHECK(ra[j].samples[k].state.position == rb[j].samples[k].state.position);
      CHECK(ra[j].samples[k].disturbance == rb[j].samples[k].disturbance);
      CHECK(ra[j].samples[k].reference == rb[j].samples[k].reference);
    }
  // Relative to the scenario, not to the working directory: from a string named after a file in
  // another folder, the same name is looked up there.
  CHECK_THROWS_WITH(loadText(replayScenario("gust.csv"), (dir / "out" / "s.yaml").string()),
                    Catch::Contains("wind[0].file: cannot open the series file") && Catch::Contains("no such file"));
  fs::remove_all(dir);
}

TEST_CASE("series files: every error names the CSV's line and column", "[series][program][errors]") {
  const fs::path dir = scratch("series_errors");
  struct Case {
    const char* content;
    int line, column;
    const char* text;
  };
  const Case cases[] = {
      {"", 1, 1, "wind[0]: the file is empty; expected the header t,x,y,z"},
      {"time,x,y,z\n0,1,2,3\n1,1,2,3\n", 1, 1, "expected the header t,x,y,z, got 'time,x,y,z'"},
      {"t,x,y\n0,1,2\n", 1, 1, "expected the header t,x,y,z"},
      {"t,x,y,z\n0,1,2,3\n1,1,abc,3\n", 3, 5, "column y: expected a number, got 'abc'"},
      {"t,x,y,z\n0,1,2,3\n1,1,2,nan\n", 3, 7, "column z: expected a finite number, got 'nan'"},
      {"t,x,y,z\n0,1,2,3\n1,1,1e999,3\n", 3, 5, "column y: expected a finite number, got '1e999'"},
      {"t,x,y,z\n0,1,2,3\n1,1,2\n", 3, 6, "expected 4 values (t,x,y,z), got 3"},
      {"t,x,y,z\n0,1,2,3\n1,1,2,3,4\n", 3, 9, "expected 4 values (t,x,y,z), got 5"},
      {"t,x,y,z\n0,1,2,3\n0.5,1,2,3\n0.5,1,2,3\n", 4, 1, "column t: 0.5 s is not after the previous row's 0.5 s (line 3)"},
      {"t,x,y,z\n0,1,2,3\n -1 ,1,2,3\n", 3, 2, "column t: -1.0 s is not after the previous row's 0.0 s (line 2)"},
      {"t,x,y,z\n0,1,2,3\n", 2, 1, "expected at least 2 rows of samples, got 1"},
      {"t,x,y,z\n\n\n", 3, 1, "expected at least 2 rows of samples, got 0"},
      {"t,x,y,z\r\n0,1,2,3\r\n1,1,,3\r\n", 3, 5, "column y: expected a number, got ''"},
      {"t,x,y,z\n0,1e308,0,0\n1,-1e308,0,0\n", 3, 1, "the change from the previous row (line 2) is not a finite number"},
      {"t,x,y,z\n-1e308,0,0,0\n1e308,0,0,0\n", 3, 1, "the time span"},
  };
  for (const Case& c : cases) {
    write(dir / "bad.csv", c.content);
    const InputError e = errorOf(replayScenario("bad.csv"), (dir / "s.yaml").string());
    INFO("content: " << c.content << "\nmessage: " << e.format());
    CHECK(e.file == (dir / "bad.csv").string());
    CHECK(e.line == c.line);
    CHECK(e.column == c.column);
    CHECK_THAT(e.what(), Catch::Contains(c.text));
  }
  // Accepted: spaces around fields, a byte-order mark, CRLF, '+', blank lines, no last newline.
  write(dir / "ok.csv", "\xEF\xBB\xBFt, x ,y,z\r\n0, +1,2,3\r\n\r\n1,1,2,3");
  CHECK_NOTHROW(loadText(replayScenario("ok.csv"), (dir / "s.yaml").string()));
  // The leader's file: t,x,y,z or t,x,y,z,yaw.
  write(dir / "lead.csv", "t,x,y,z,psi\n0,0,0,1\n");
  InputError e = errorOf(seriesLeaderScenario("lead.csv"), (dir / "s.yaml").string());
  CHECK(e.file == (dir / "lead.csv").string());
  CHECK_THAT(e.what(), Catch::Contains("leader: expected the header t,x,y,z or t,x,y,z,yaw"));
  // Errors about the file as a whole, and about the keys, are at the scenario's key.
  e = errorOf(replayScenario("missing.csv"), (dir / "s.yaml").string());
  CHECK(e.file == (dir / "s.yaml").string());
  CHECK(e.line == 12);    // the first wind component's line
  CHECK(e.column == 26);  // its file's value: "  - {type: series, file: missing.csv"
  CHECK_THAT(e.what(), Catch::Contains("wind[0].file: cannot open the series file '" + (dir / "missing.csv").string() +
                                       "': no such file"));
  fs::create_directories(dir / "folder.csv");
  CHECK_THAT(errorOf(replayScenario("folder.csv"), (dir / "s.yaml").string()).what(), Catch::Contains("is a directory"));
  CHECK_THAT(errorOf(replayScenario("/dev/zero"), (dir / "s.yaml").string()).what(),
             Catch::Contains("not a regular file"));
  write(dir / "w.csv", kHandCsv);
  const std::string t = replayScenario("w.csv"), at = (dir / "s.yaml").string();
  const std::string first = "file: w.csv, kind: force, time_offset: 0.5, uavs: [1]";
  auto first_as = [&](const std::string& to) { return errorOf(sub(t, first, to), at); };
  CHECK_THAT(first_as("file: w.csv, time_offset: 0.5").what(), Catch::Contains("missing required key 'wind[0].kind'"));
  CHECK_THAT(first_as("file: w.csv, kind: force, uavs: [7]").what(),
             Catch::Contains("wind[0].uavs[0]: expected an integer from 1 to 6 (a UAV of formation.offsets), got 7"));
  CHECK_THAT(first_as("file: w.csv, kind: force, uavs: [0]").what(), Catch::Contains("got 0"));
  CHECK_THAT(first_as("file: w.csv, kind: force, uavs: [x]").what(), Catch::Contains("got x"));
  CHECK_THAT(first_as("file: w.csv, kind: force, uavs: [1, 1]").what(), Catch::Contains("wind[0].uavs[1]: UAV 1 is listed twice"));
  CHECK_THAT(first_as("file: w.csv, kind: force, uavs: []").what(), Catch::Contains("wind[0].uavs: expected a non-empty list"));
  CHECK_THAT(first_as("file: w.csv, kind: velocity").what(),
             Catch::Contains("wind[0]: an air-velocity component (kind: velocity) acts only through drag; set plant.drag"));
  CHECK_THAT(first_as("file: w.csv, kind: wind").what(), Catch::Contains("wind[0].kind: unknown value 'wind'"));
  CHECK_THAT(first_as("file: w.csv, kind: force, scale: x").what(), Catch::Contains("wind[0].scale: expected a number"));
  CHECK_THAT(first_as("file: w.csv, kind: force, time_offset: .inf").what(),
             Catch::Contains("wind[0].time_offset: expected a finite number"));
  CHECK_THAT(first_as("file: w.csv, kind: force, amplitude: [1, 0, 0]").what(),
             Catch::Contains("unknown key 'wind[0].amplitude'"));
  CHECK_THAT(first_as("file: \"\", kind: force").what(), Catch::Contains("wind[0].file: expected the path of a CSV file"));
  CHECK_THAT(first_as("file: [a.csv], kind: force").what(), Catch::Contains("wind[0].file: expected a string"));
  CHECK_THAT(first_as("kind: force").what(), Catch::Contains("missing required key 'wind[0].file'"));
  write(dir / "big.csv", "t,x,y,z\n0,10,0,0\n1,0,0,0\n");
  CHECK_THAT(first_as("file: big.csv, kind: force, scale: 1e308").what(), Catch::Contains("wind[0].scale: the scaled samples"));
  CHECK_THAT(errorOf(sub(t, "interpolation: hold", "interpolation: cubic"), at).what(),
             Catch::Contains("wind[1].interpolation: unknown value 'cubic'"));
  CHECK_THAT(errorOf(sub(t, "outside: zero", "outside: wrap"), at).what(),
             Catch::Contains("wind[2].outside: unknown value 'wrap'"));
  // leader: a yaw column and a yaw key together.
  write(dir / "yaw.csv", "t,x,y,z,yaw\n0,0,0,1,0\n1,1,0,1,0.5\n");
  CHECK_THAT(errorOf(seriesLeaderScenario("yaw.csv", ", yaw: 0.2"), (dir / "s.yaml").string()).what(),
             Catch::Contains("leader.yaw: the file has a yaw column"));
  // Samples too close in time for their values: the spline overflows.
  write(dir / "close.csv", "t,x,y,z\n0,0,0,1\n1e-300,1e10,0,1\n1,0,0,1\n2,0,0,1\n");
  CHECK_THAT(errorOf(seriesLeaderScenario("close.csv"), (dir / "s.yaml").string()).what(),
             Catch::Contains("is not finite"));
  fs::remove_all(dir);
}

TEST_CASE("series files: the size limits (64 MiB, 1,000,000 rows) are checked before the data is used",
          "[series][program][limits]") {
  const fs::path dir = scratch("series_limits");
  fs::create_directories(dir);
  {  // a sparse file one byte past 64 MiB: refused from its size, before it is read
    std::ofstream(dir / "big.csv") << "t,x,y,z\n";
    fs::resize_file(dir / "big.csv", SeriesLimits::max_bytes + 1);
  }
  InputError e = errorOf(replayScenario("big.csv"), (dir / "s.yaml").string());
  CHECK(e.file == (dir / "s.yaml").string());
  CHECK_THAT(e.what(), Catch::Contains("is 67108865 bytes, above the limit of 67108864 bytes (64 MiB for a series file)"));
  {  // one row more than the limit
    std::ofstream f(dir / "rows.csv");
    f << "t,x,y,z\n";
    for (std::size_t k = 0; k <= SeriesLimits::max_rows; ++k) f << k << ",0,0,0\n";
  }
  e = errorOf(replayScenario("rows.csv"), (dir / "s.yaml").string());
  CHECK(e.file == (dir / "rows.csv").string());
  CHECK(e.line == static_cast<int>(SeriesLimits::max_rows) + 2);
  CHECK_THAT(e.what(), Catch::Contains("more than 1000000 rows, above the limit of a series file"));
  // The leader's file: the same reader, the same limits.
  e = errorOf(seriesLeaderScenario("rows.csv"), (dir / "s.yaml").string());
  CHECK(e.file == (dir / "rows.csv").string());
  CHECK(e.line == static_cast<int>(SeriesLimits::max_rows) + 2);
  CHECK_THAT(e.what(), Catch::StartsWith("leader: more than 1000000 rows"));
  CHECK_THAT(errorOf(seriesLeaderScenario("big.csv"), (dir / "s.yaml").string()).what(),
             Catch::Contains("leader.file: the series file") && Catch::Contains("above the limit"));
  fs::remove_all(dir);
}

TEST_CASE("uavs: a component acts on the UAVs it names - without uavs on every UAV", "[series][program]") {
  const std::string base =
      "name: u\nduration: 1.0\ndt: 0.01\nsettle_time: 0.5\nleader: {type: hover, position: [0, 0, 5]}\n"
      "formation: {offsets: [[0, 0, 0], [2, 0, 0], [4, 0, 0]], initial_positions: [[0, 0, 5], [2, 0, 5], [4, 0, 5]]}\n"
      "controllers: [smc]\nwind:\n  - {type: step, start: 0.25, amplitude: [1, 0, 0]";
  const Scenario all = loadText(base + "}\n", "u.yaml");
  const Scenario some = loadText(base + ", uavs: [3, 1]}\n", "u.yaml");
  const std::vector<UavRun> ra = runScenario(all, {}), rs = runScenario(some, {});
  for (std::size_t j = 0; j < 3; ++j)
    for (std::size_t k = 0; k < ra[j].samples.size(); ++k) {
      const double t = ra[j].samples[k].t;
      CHECK(ra[j].samples[k].disturbance == (t >= 0.25 ? V3(1, 0, 0) : V3::Zero()));
      if (j == 1) {
        CHECK(rs[j].samples[k].disturbance == V3::Zero());
      } else {  // the named UAVs fly exactly as with the component on every UAV
        CHECK(rs[j].samples[k].disturbance == ra[j].samples[k].disturbance);
        CHECK(rs[j].samples[k].state.position == ra[j].samples[k].state.position);
      }
    }
  CHECK(scenarioToYaml(some).find("{type: step, start: 0.25, amplitude: [1.0, 0.0, 0.0], uavs: [3, 1]}") !=
        std::string::npos);
  CHECK(scenarioToYaml(all).find("amplitude: [1.0, 0.0, 0.0]}") != std::string::npos);
}

TEST_CASE("series leader: the reference is the spline through the file, yaw unwrapped", "[series][program][leader]") {
  const fs::path dir = scratch("series_leader");
  // x = t^3 / 8 - t, y = 1, z = 2 + t^2 / 4 at uneven times: a cubic, reproduced.
  std::ostringstream csv;
  csv.precision(17);
  csv << "t,x,y,z,yaw\n";
  const double ts[] = {0, 0.4, 0.5, 1.1, 1.25, 1.7, 2.3};
  const double yaws[] = {3.0, 3.1, -3.1, -3.0, 3.1, 3.0, 2.9};  // crosses +-pi twice
  for (int k = 0; k < 7; ++k) {
    const double t = ts[k];
    csv << t << "," << t * t * t / 8 - t << ",1," << 2 + t * t / 4 << "," << yaws[k] << "\n";
  }
  write(dir / "path.csv", csv.str());
  const Scenario s = loadText(seriesLeaderScenario("path.csv"), (dir / "s.yaml").string());
  CHECK(s.leader.series_yaw);
  const LeaderTrajectory<double> leader = s.leader.build();
  for (double t = 0; t <= 2.3; t += 0.01) {
    const LeaderSample<double> l = evaluate(leader, t);
    INFO("t = " << t);
    CHECK(l.position.isApprox(V3(t * t * t / 8 - t, 1, 2 + t * t / 4), 1e-12));
    CHECK(l.velocity.x() == Approx(3 * t * t / 8 - 1).margin(1e-11));
    CHECK(l.velocity.z() == Approx(t / 2).margin(1e-11));
    CHECK(l.acceleration.x() == Approx(6 * t / 8).margin(1e-10));
    CHECK(l.yaw > 2.8);  // unwrapped: 3.0 .. 3.1 .. 2pi - 3.1 ..., no jump through 0
    CHECK(l.yaw < 3.5);
  }
  CHECK(evaluate(leader, 0.5).yaw == Approx(2 * M_PI - 3.1).margin(1e-12));
  CHECK(evaluate(leader, 1.25).yaw == Approx(3.1).margin(1e-12));
  // The simulation flies it: x_ref is the spline's position.
  Scenario one = s;
  const std::vector<UavRun> runs = runScenario(one, {});
  for (const Sample& smp : runs[0].samples)
    CHECK(smp.reference == evaluate(leader, smp.t).position);
  // The echo keeps the file (no yaw key: the column gives it) and reloads the same spline.
  const std::string echo = scenarioToYaml(s);
  CHECK(echo.find("  type: series\n  file: \"" + fs::absolute(dir / "path.csv").lexically_normal().string() +
                  "\"\nformation:") != std::string::npos);
  const Scenario again = loadText(echo, "/elsewhere/scenario.yaml");
  CHECK(again.leader.series.spline->coef == s.leader.series.spline->coef);
  fs::remove_all(dir);
}
#endif
