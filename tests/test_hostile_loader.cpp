// Hostile inputs to the loaders: one number rule for YAML and series files, messages that keep
// every byte of a quoted value, derived quantities checked at their key, a clearance that does
// not overflow, and the batch's checks of what it changes after loading (wind scale, jitter)
// and of its identity (the content of the files a scenario reads).
#ifdef FORMATION_HAVE_SIM_CORE
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <formation/formation.hpp>

#include "batch.hpp"
#include "scenario.hpp"
#include "text.hpp"
#include "sim_test_files.hpp"

using namespace formation;
using namespace formation::sim;
namespace fs = std::filesystem;

namespace {

using formation::testing::scratch;

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

/// `text` with `from` replaced by `to` (which must occur).
std::string sub(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

/// One UAV hovering for 1 s; `extra` is appended (top-level keys).
std::string hover(const std::string& extra) {
  return "name: h\nduration: 2.0\nsettle_time: 0.5\ndt: 0.01\n"
         "vehicle: {mass: 1.0, gravity: 9.81, inertia: [0.01, 0.01, 0.02], arm_length: 0.17}\n"
         "leader: {type: hover, position: [0, 0, 5], yaw: 0}\n"
         "formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 5]]}\n"
         "controllers: [bsmc]\n" +
         extra;
}

Scenario loadText(const std::string& text, const fs::path& file) {
  std::vector<Warning> w;
  return loadScenarioFromString(text, file.string(), w);
}

/// The InputError of loading `text` as `file`; fails the test when it loads.
InputError errorOf(const std::string& text, const fs::path& file) {
  try {
    loadText(text, file);
  } catch (const InputError& e) {
    return e;
  }
  FAIL("loaded without an error: " << text);
  return InputError("", 0, 0, "");
}

}  // namespace

TEST_CASE("numbers: one rule for the YAML keys and the series files; an underflow reads as its double",
          "[hostile][numbers]") {
  double v = -1;
  CHECK(parseNumber("1.5", v) == NumberText::ok);
  CHECK(v == 1.5);
  CHECK(parseNumber("+2e3", v) == NumberText::ok);
  CHECK(v == 2000);
  CHECK(parseNumber(".5", v) == NumberText::ok);
  CHECK(v == 0.5);
  CHECK(parseNumber("5e-324", v) == NumberText::ok);
  CHECK(v == std::numeric_limits<double>::denorm_min());
  // Below the smallest subnormal: the double it rounds to, 0 (with its sign), as IEEE 754 does.
  CHECK(parseNumber("1e-400", v) == NumberText::ok);
  CHECK(v == 0.0);
  CHECK_FALSE(std::signbit(v));
  CHECK(parseNumber("-1e-400", v) == NumberText::ok);
  CHECK(v == 0.0);
  CHECK(std::signbit(v));
  for (const char* t : {"1e400", "-1e400", "inf", "nan", ".inf", "-.inf", ".nan", "+.inf"}) {
    INFO(t);
    CHECK(parseNumber(t, v) == NumberText::not_finite);
  }
  for (const char* t : {"", " 1", "1 ", "abc", "0x10", "1e", "++1", "+-1", "1,5", "1.0.0"}) {
    INFO("'" << t << "'");
    CHECK(parseNumber(t, v) == NumberText::not_a_number);
  }

  // The same value in a series file and in the YAML: both read as 0 (the series file refused it
  // as "not a finite number").
  const fs::path dir = scratch("underflow");
  write(dir / "w.csv", "t,x,y,z\n0,1e-400,-1e-400,5e-324\n1,2,3,4\n");
  const Scenario series = loadText(hover("wind:\n  - {type: series, file: w.csv, kind: force}\n"), dir / "s.yaml");
  REQUIRE(series.wind.size() == 1);
  const V3 first = series.wind[0].series->value[0];
  CHECK(first.x() == 0.0);
  CHECK(first.y() == 0.0);
  CHECK(std::signbit(first.y()));
  CHECK(first.z() == std::numeric_limits<double>::denorm_min());
  const Scenario yaml = loadText(hover("wind:\n  - {type: constant, amplitude: [1e-400, -1e-400, 5e-324]}\n"), dir / "c.yaml");
  CHECK(yaml.wind[0].amplitude == first);
  // Beyond the range: refused in both, with the same words.
  write(dir / "big.csv", "t,x,y,z\n0,1e400,0,0\n1,2,3,4\n");
  CHECK_THAT(errorOf(hover("wind:\n  - {type: series, file: big.csv, kind: force}\n"), dir / "s.yaml").what(),
             Catch::Contains("column x: expected a finite number, got '1e400'"));
  CHECK_THAT(errorOf(hover("wind:\n  - {type: constant, amplitude: [1e400, 0, 0]}\n"), dir / "c.yaml").what(),
             Catch::Contains("wind[0].amplitude[0]: expected a finite number, got '1e400'"));
  fs::remove_all(dir);
}

TEST_CASE("an input error keeps every byte of a quoted value: a NUL is escaped, not the end", "[hostile][messages]") {
  const InputError e("f.yaml", 3, 4, std::string("name: got 'a\0b\x07" "c' (the rest)", 28));
  CHECK(std::string(e.what()) == "name: got 'a\\x00b\\x07c' (the rest)");
  CHECK(e.format() == "f.yaml:3:4: error: name: got 'a\\x00b\\x07c' (the rest)");
  // From a series file's field and from a YAML value.
  const fs::path dir = scratch("nul");
  write(dir / "w.csv", std::string("t,x,y,z\n0,1\0,2,3\n1,2,3,4\n", 26));
  const InputError csv = errorOf(hover("wind:\n  - {type: series, file: w.csv, kind: force}\n"), dir / "s.yaml");
  CHECK_THAT(csv.format(), Catch::EndsWith("column x: expected a number, got '1\\x00'"));
  std::string text = hover("");
  text.replace(0, 8, "name: \"a\\0b\"\n");
  const InputError yaml = errorOf(text, dir / "n.yaml");
  CHECK_THAT(yaml.format(), Catch::EndsWith("got 'a\\x00b'"));
  fs::remove_all(dir);
}

TEST_CASE("the clearance to a box beyond 1.3e154 m is a number (the sum of squares does not overflow)",
          "[hostile][clearance]") {
  const AxisBox<double> far{V3(2e154, 0, 0), V3(2.1e154, 1, 1)};
  CHECK(signedDistance(far, V3(0, 0, 5)) == Approx(2e154).epsilon(1e-15));
  CHECK(sphereClearance(far, V3(0, 0, 5), 0.3) == Approx(2e154).epsilon(1e-15));
  const AxisBox<double> corner{V3(1e300, 1e300, 1e300), V3(2e300, 2e300, 2e300)};
  CHECK(signedDistance(corner, V3(0, 0, 0)) == Approx(std::sqrt(3.0) * 1e300).epsilon(1e-15));
  // Where the sum of squares is finite, the digits are those of sqrt(squaredNorm()).
  const AxisBox<double> near{V3(3, -1, 0), V3(4, 1, 10)};
  const V3 p(0.1, 2.5, 11);
  CHECK(signedDistance(near, p) == std::sqrt(V3(2.9, 1.5, 1).squaredNorm()));
}

TEST_CASE("derived quantities that overflow or underflow are refused at the key that gives them",
          "[hostile][derived]") {
  const fs::path dir = scratch("derived");
  struct Case {
    std::string text;
    const char* message;
  };
  write(dir / "v.csv", "t,x,y,z\n0,1e308,0,0\n1,1e308,0,0\n");
  const Case cases[] = {
      // The reference acceleration A w^2 and jerk A w^3 of a harmonic term.
      {sub(hover(""), "leader: {type: hover, position: [0, 0, 5], yaw: 0}",
           "leader: {type: harmonic, offset: [0, 0, 5], x: [{amplitude: 4, angular_frequency: 1e308}]}"),
       "leader.x[0].angular_frequency: expected a term whose path derivatives"},
      {sub(hover(""), "leader: {type: hover, position: [0, 0, 5], yaw: 0}",
           "leader: {type: harmonic, offset: [0, 0, 5], yaw: 0, x: [{amplitude: 1e300, angular_frequency: 1e3}]}"),
       "leader.x[0].angular_frequency: expected a term whose path derivatives (amplitude x angular_frequency^k up to "
       "the jerk) are finite, got 1e3"},
      // The mixer's 2 l^2.
      {sub(hover(""), "arm_length: 0.17", "arm_length: 5e-324"),
       "vehicle.arm_length: expected a number > 0 whose 2 arm_length^2 (the mixer divides by it) is > 0 and finite, got 5e-324"},
      // drag x a kind: velocity series of 1e308 m/s.
      {hover("plant: {drag: [2, 2, 2]}\nwind:\n  - {type: series, file: v.csv, kind: velocity}\n"),
       "wind[0].scale: expected a scale whose air velocity (scale x the largest sample) times plant.drag is a finite force"},
      {hover("plant: {drag: [2, 2, 2]}\nwind:\n  - {type: constant, kind: velocity, amplitude: [1e308, 0, 0]}\n"),
       "wind[0].amplitude: expected an air velocity whose force through plant.drag (drag x speed) is finite"},
      // The downwash's disk area, 2 rho A and jet scale.
      {hover("plant: {downwash: {rotor_radius: 5e-324}}\n"),
       "plant.downwash.rotor_radius: expected a number in (0, 10] m whose disk area 4 pi rotor_radius^2 is > 0, got 5e-324"},
      {hover("plant: {downwash: {rotor_radius: 1e-160, air_density: 1e-10}}\n"),
       "plant.downwash.rotor_radius: expected a number in (0, 10] m whose 2 air_density x disk area"},
      {hover("plant: {downwash: {decay: 1e-300, spread: 1e-30}}\n"),
       "plant.downwash.decay: expected a number in (0, 100] whose jet scale decay x spread x sqrt(2 disk area / pi) is > 0, got 1e-300"},
  };
  for (const Case& c : cases) {
    INFO(c.text);
    CHECK_THAT(errorOf(c.text, dir / "s.yaml").what(), Catch::Contains(c.message));
  }
  // Just inside: a fast but finite harmonic term, a small arm, a slow velocity series with drag.
  CHECK_NOTHROW(loadText(sub(hover(""), "leader: {type: hover, position: [0, 0, 5], yaw: 0}",
                             "leader: {type: harmonic, offset: [0, 0, 5], x: [{amplitude: 4, angular_frequency: 1e20}]}"),
                         dir / "s.yaml"));
  CHECK_NOTHROW(loadText(sub(hover(""), "arm_length: 0.17", "arm_length: 1e-100"), dir / "s.yaml"));
  write(dir / "slow.csv", "t,x,y,z\n0,1e100,0,0\n1,1e100,0,0\n");
  CHECK_NOTHROW(loadText(hover("plant: {drag: [2, 2, 2]}\nwind:\n  - {type: series, file: slow.csv, kind: velocity}\n"),
                         dir / "s.yaml"));
  fs::remove_all(dir);
}

TEST_CASE("validateWind holds a series' scale to finite scaled samples, whoever sets it", "[hostile][derived]") {
  auto samples = std::make_shared<Series3<double>>();
  samples->t = {0, 1};
  samples->value = {V3(100, 0, 0), V3(0, -50, 0)};
  WindComponent<double> c;
  c.type = WindType::series;
  c.series = samples;
  Wind<double> w{{c}};
  CHECK(validateWind(w, 0.01).ok());
  w.components[0].scale = 1e306;  // 100 x 1e306 = 1e308: finite
  CHECK(validateWind(w, 0.01).ok());
  w.components[0].scale = 1e307;  // 100 x 1e307 overflows
  ParamError e = validateWind(w, 0.01);
  REQUIRE_FALSE(e.ok());
  CHECK(std::string(e.key) == "scale");
  CHECK(e.index == 0);
  w.components[0].scale = 1e298;  // kind acceleration: times the mass
  w.components[0].kind = WindKind::acceleration;
  w.components[0].mass = 1e10;
  CHECK_FALSE(validateWind(w, 0.01).ok());
  w.components[0].mass = 1;
  CHECK(validateWind(w, 0.01).ok());
}

TEST_CASE("a batch holds what it changes after loading to the loader's checks", "[hostile][batch]") {
  const fs::path dir = scratch("batch_checks");
  // Jittered starts with scene.solid: a start inside the box is refused before anything runs.
  write(dir / "solid.yaml",
        "name: solid\nduration: 2.0\nsettle_time: 0.5\ndt: 0.01\n"
        "leader: {type: hover, position: [0, 0, 5], yaw: 0}\n"
        "formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 5]]}\n"
        "controllers: [bsmc]\n"
        "scene: {solid: true, boxes: [{name: pillar, min: [1, -1, 0], max: [2, 1, 10]}]}\n");
  const std::string jitter = "name: j\nscenario: solid.yaml\nmonte_carlo:\n  runs: 200\n  initial_position_jitter: {normal: 3}\n";
  std::vector<Warning> warnings;
  const BatchSpec spec = loadBatchFromText(jitter, (dir / "j.yaml").string(), warnings);
  try {
    checkDrawnRuns(spec, 0, 1);
    FAIL("no run was refused");
  } catch (const InputError& e) {
    CHECK(e.line == 5);
    CHECK(e.column == 28);
    CHECK_THAT(e.what(), Catch::Contains("monte_carlo.initial_position_jitter: run ") &&
                             Catch::Contains("starts touching the box pillar") && Catch::Contains("scene.solid: true"));
  }
  // A jitter that keeps clear of the box is accepted.
  const BatchSpec clear = loadBatchFromText(
      "name: j\nscenario: solid.yaml\nmonte_carlo:\n  runs: 40\n  initial_position_jitter: {uniform: 0.2}\n",
      (dir / "j.yaml").string(), warnings);
  CHECK_NOTHROW(checkDrawnRuns(clear, 0, 1));

  // A wind scale on a series wind: the scaled samples overflow, as on a constant wind.
  write(dir / "w.csv", "t,x,y,z\n0,100,0,0\n1,100,0,0\n");
  write(dir / "series.yaml", hover("wind:\n  - {type: series, file: w.csv, kind: force}\n"));
  write(dir / "constant.yaml", hover("wind:\n  - {type: constant, amplitude: [100, 0, 0]}\n"));
  for (const char* base : {"series.yaml", "constant.yaml"}) {
    INFO(base);
    const BatchSpec s = loadBatchFromText(std::string("name: ws\nscenario: ") + base +
                                              "\nmonte_carlo:\n  runs: 4\n  wind_scale: {uniform: [1e306, 1e307]}\n",
                                          (dir / "ws.yaml").string(), warnings);
    try {
      checkDrawnRuns(s, 0, 1);
      FAIL("no run was refused");
    } catch (const InputError& e) {
      CHECK(e.line == 5);
      CHECK_THAT(e.what(), Catch::Contains("monte_carlo.wind_scale: run 0 draws") && Catch::Contains("(narrow the distribution)"));
    }
  }
  fs::remove_all(dir);
}

TEST_CASE("a batch's identity covers the bytes of every file its scenarios read", "[hostile][batch]") {
  const fs::path dir = scratch("batch_identity");
  const std::string base = hover("wind:\n  - {type: series, file: w.csv, kind: force}\n");
  const std::string batch = "name: mix\nscenario: base.yaml\nmonte_carlo:\n  runs: 6\n  wind_scale: {uniform: [0.5, 1.5]}\n";
  write(dir / "base.yaml", base);
  std::vector<Warning> warnings;
  auto hashOf = [&] { return loadBatchFromText(batch, (dir / "b.yaml").string(), warnings).hash; };
  write(dir / "w.csv", "t,x,y,z\n0,0.1,0.2,0.3\n1,0.2,0.1,0\n2,0,0,0\n");
  const std::string before = hashOf();
  CHECK(hashOf() == before);  // the same bytes, the same batch
  write(dir / "w.csv", "t,x,y,z\n0,3,2,1\n1,2,1,0\n2,0,0,0\n");
  const std::string after = hashOf();
  CHECK(after != before);
  write(dir / "w.csv", "t,x,y,z\n0,0.1,0.2,0.3\n1,0.2,0.1,0\n2,0,0,0\n");
  CHECK(hashOf() == before);
  // The same bytes elsewhere: the same identity (the path is not part of it).
  write(dir / "moved" / "base.yaml", base);
  write(dir / "moved" / "w.csv", "t,x,y,z\n0,0.1,0.2,0.3\n1,0.2,0.1,0\n2,0,0,0\n");
  CHECK(loadBatchFromText(batch, (dir / "moved" / "b.yaml").string(), warnings).hash == before);
  // A batch that reads no other file keeps the hash of its two files.
  const std::string plain = hover("wind:\n  - {type: constant, amplitude: [1, 0, 0]}\n");
  write(dir / "base.yaml", plain);
  CHECK(hashOf() == fnv1a64Hex(batch + '\0' + plain));
  fs::remove_all(dir);
}

#endif  // FORMATION_HAVE_SIM_CORE
