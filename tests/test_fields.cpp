// formation/fields.hpp: the field tables, and what is built on them: validate.hpp's checks and
// (with the program's code) the loader's reader and the echo's writer of a table.
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>
#include <string>
#include <tuple>
#include <vector>

#include <formation/formation.hpp>

#include "param_error_text.hpp"

#ifdef FORMATION_HAVE_SIM_CORE
#include "scenario.hpp"
#include "yaml_reader.hpp"
#endif

using namespace formation;

namespace {
using testing::message;

/// A struct with one field of each kind the tables hold.
struct Sample {
  double gain = 2;
  long long count = 4;
  Vec3<double> spread = Vec3<double>(1, 2, 3);
  bool on = false;
  int mode = 0;  // read by hand
  double extra = 0;  // a key added later: echoed only when set
};
constexpr IntegerRule sample_count{1, 1000, "an integer from 1 to 1000"};
constexpr auto fields(Tag<Sample>) {
  return std::make_tuple(field("gain", &Sample::gain, rules::positive, "1/s", "a gain"),
                         field("count", &Sample::count, sample_count, "", "a count"),
                         field("spread", &Sample::spread, rules::nonnegative, "m", "a spread").expecting("3 numbers >= 0 (m)"),
                         field("on", &Sample::on, "", "a flag"), field("mode", &Sample::mode, "", "a mode").byHand(),
                         field("extra", &Sample::extra, rules::nonnegative, "", "an added key").echoWhenSet());
}

constexpr bool same(const char* a, const char* b) {
  for (; *a && *a == *b; ++a, ++b) {
  }
  return *a == *b;
}
}  // namespace

// The table is a constant expression: its keys, units and rules are known at compile time.
static_assert(fieldCount<BsmcPositionGains<double>>() == 5);
static_assert(same(std::get<2>(fields(Tag<BsmcPositionGains<double>>{})).key, "c1"));
static_assert(same(std::get<2>(fields(Tag<BsmcPositionGains<double>>{})).unit, "m/s^2"));
static_assert(fieldCount<Sample>() == 6);

TEST_CASE("fields: the position gains' table lists each key once, in the scenario file's order, with its member") {
  std::vector<std::string> keys;
  forEachField(Tag<BsmcPositionGains<double>>{}, [&](const auto& f) { keys.emplace_back(f.key); });
  CHECK(keys == std::vector<std::string>{"lambda", "gamma", "c1", "c2", "epsilon"});
  // Each entry's member is the field of that name: writing through the table sets it.
  BsmcPositionGains<double> g;
  double k = 10;
  visitFields(g, [&](const auto&, double& value) { value = k++; });
  CHECK(g.lambda == 10);
  CHECK(g.gamma == 11);
  CHECK(g.c1 == 12);
  CHECK(g.c2 == 13);
  CHECK(g.epsilon == 14);
}

TEST_CASE("fields: validatePositionGains checks every gain from the table, first bad field in table order") {
  CHECK(validatePositionGains(BsmcPositionGains<double>{}).ok());
  BsmcPositionGains<double> g;
  g.c1 = -1;
  CHECK(message(validatePositionGains(g)) == "gains.position.c1: expected a number > 0, got -1");
  g.epsilon = std::nan("");
  CHECK(message(validatePositionGains(g)) == "gains.position.c1: expected a number > 0, got -1");
  g.c1 = 2;
  CHECK(message(validatePositionGains(g)) == "gains.position.epsilon: expected a number > 0, got nan");
  g.epsilon = 0.05;
  g.lambda = 0;
  CHECK(message(validatePositionGains(g)) == "gains.position.lambda: expected a number > 0, got 0");
}

TEST_CASE("fields: validateFields checks numbers, 64-bit integers and each component of a vector, not flags or hand-checked fields") {
  Sample s;
  CHECK(validateFields("sample", s).ok());
  s.mode = -7;  // checked by hand beside the table, not here
  CHECK(validateFields("sample", s).ok());
  s.count = (1LL << 40) + 1;  // out of range only as a 64-bit value (narrowed to 32 bits it is 1)
  CHECK(message(validateFields("sample", s)) == "sample.count: expected an integer from 1 to 1000, got 1099511627777");
  s.count = 4;
  s.spread[2] = -0.5;
  CHECK(message(validateFields("sample", s)) == "sample.spread: expected 3 numbers >= 0 (m), got -0.5");
  CHECK(message(validateFields("wind", s, 2)) == "wind[2].spread: expected 3 numbers >= 0 (m), got -0.5");
}

TEST_CASE("fields: validatePlant and validateGround check drag, mass, inertia and the crash speed from their tables") {
  PlantOptions<double> p;
  CHECK(validatePlant(p).ok());  // drag, mass and inertia unset at 0
  p.drag = Vec3<double>(0.1, -1, 0);
  CHECK(message(validatePlant(p)) == "plant.drag: expected 3 numbers >= 0 (N s/m), got -1");
  p.drag = Vec3<double>(0.1, 0.1, 0.2);
  p.mass = -1;
  CHECK(message(validatePlant(p)) == "plant.mass: expected a number > 0 (0: the vehicle's), got -1");
  p.mass = std::nan("");
  CHECK(message(validatePlant(p)) == "plant.mass: expected a number > 0 (0: the vehicle's), got nan");
  p.mass = 0.7;
  p.inertia = Vec3<double>(0.01, 0, 0.01);  // 0 only as a whole: the vehicle's
  CHECK(message(validatePlant(p)) == "plant.inertia: expected 3 numbers > 0, got 0");
  p.inertia = Vec3<double>(0.01, 0.01, 0.02);
  CHECK(validatePlant(p).ok());
  GroundParams<double> g;
  g.crash_speed = 0;
  CHECK(validateGround(g).ok());  // checked only with the ground on
  g.enabled = true;
  CHECK(message(validateGround(g)) == "plant.ground_crash_speed: expected a number > 0, got 0");
  g.crash_speed = 2;
  CHECK(validateGround(g).ok());
}

#ifdef FORMATION_HAVE_SIM_CORE
namespace {
std::string loadError(const std::string& text) {
  sim::YamlReader r("f.yaml");
  const YAML::Node n = YAML::Load(text);
  try {
    r.checkMap(n, "sample", sim::fieldKeys<Sample>());
    Sample s;
    sim::readFields(r, n, "sample", s);
  } catch (const sim::InputError& e) {
    return std::to_string(e.line) + ":" + std::to_string(e.column) + ": " + e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("fields: the loader reads a table's keys with their rules and suggests the nearest for an unknown key") {
  sim::YamlReader r("f.yaml");
  const YAML::Node n = YAML::Load("{gain: 0.5, count: 7, spread: [0, 1, 2.5], on: true}");
  Sample s;
  s.mode = 3;
  sim::readFields(r, n, "sample", s);
  CHECK(s.gain == 0.5);
  CHECK(s.count == 7);
  CHECK(s.spread == Vec3<double>(0, 1, 2.5));
  CHECK(s.on);
  CHECK(s.mode == 3);  // by hand: left as it was
  Sample d;
  sim::readFields(r, YAML::Load("{}"), "sample", d);  // absent keys keep the struct's defaults
  CHECK(d.gain == 2);
  CHECK(d.count == 4);

  CHECK(loadError("{gian: 1}") == "1:2: unknown key 'sample.gian' (did you mean 'gain'?); expected one of: gain, count, spread, on, mode, extra");
  CHECK(loadError("{gain: -1}") == "1:8: sample.gain: expected a number > 0, got -1");
  CHECK(loadError("{count: 4294967297}") == "1:9: sample.count: expected an integer from 1 to 1000, got 4294967297");
  CHECK(loadError("{spread: [1, -2, 3]}") == "1:10: sample.spread: expected 3 numbers >= 0 (m)");
  CHECK(loadError("{on: maybe}") == "1:6: sample.on: expected true or false, got 'maybe'");
}

TEST_CASE("fields: the echo writes a table's keys in table order, in the loader's forms, and they read back") {
  Sample s;
  s.gain = 0.1;
  s.spread = Vec3<double>(0, 1e-300, 2.5);
  CHECK(sim::flowFields(s) == "gain: 0.1, count: 4, spread: [0.0, 1e-300, 2.5], on: false");
  CHECK(sim::blockFields(s, "    ") == "    gain: 0.1\n    count: 4\n    spread: [0.0, 1e-300, 2.5]\n    on: false\n");
  Sample back;
  back.gain = 9;
  sim::readFields(sim::YamlReader("echo.yaml"), YAML::Load("{" + sim::flowFields(s) + "}"), "sample", back);
  CHECK(back.gain == s.gain);
  CHECK(back.count == s.count);
  CHECK(back.spread == s.spread);
  CHECK(back.on == s.on);
  // An echoWhenSet() field is written once it differs from the default, and reads back.
  s.extra = 0.5;
  CHECK(sim::flowFields(s) == "gain: 0.1, count: 4, spread: [0.0, 1e-300, 2.5], on: false, extra: 0.5");
  sim::readFields(sim::YamlReader("echo.yaml"), YAML::Load("{" + sim::flowFields(s) + "}"), "sample", back);
  CHECK(back.extra == 0.5);
}
namespace {
/// A small hover scenario; `top` replaces or adds top-level lines ("duration: 0"; a bare key
/// removes it), `plant` is the plant section's lines, `leader` replaces the leader.
std::string tableScenario(const std::string& top, const std::string& plant, const std::string& leader) {
  std::vector<std::pair<std::string, std::string>> base = {{"duration", "4"}, {"dt", "0.01"}};
  std::string extra;
  std::size_t pos = 0;
  while (pos < top.size()) {
    const std::size_t end = top.find('\n', pos);
    const std::string line = top.substr(pos, end - pos);
    pos = end + 1;
    const std::size_t colon = line.find(": ");
    const std::string key = colon == std::string::npos ? line : line.substr(0, colon);
    bool replaced = false;
    for (auto it = base.begin(); it != base.end(); ++it)
      if (it->first == key) {
        if (colon == std::string::npos) base.erase(it);
        else it->second = line.substr(colon + 2);
        replaced = true;
        break;
      }
    if (!replaced) extra += line + "\n";
  }
  std::string text = "name: t\n";
  for (const auto& [k, v] : base) text += k + ": " + v + "\n";
  text += extra + (leader.empty() ? "leader: {type: hover, position: [0, 0, 1]}\n" : leader) +
          "formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 1]]}\n" + (plant.empty() ? "" : "plant:\n" + plant) +
          "controllers: [bsmc]\n";
  return text;
}
}  // namespace

TEST_CASE("fields: the top-level, plant, ground and leader tables' rules refuse what the loader refused, with the same messages") {
  struct Case {
    const char* top;
    const char* plant;
    const char* leader;
    const char* message;
  };
  const Case cases[] = {
      {"duration: 0\n", "", "",
       "t.yaml:2:11: error: duration: expected a number > 0, got 0"},
      {"duration\n", "", "",
       "t.yaml:1:1: error: missing required key 'duration'"},
      {"dt: -1\n", "", "",
       "t.yaml:3:5: error: dt: expected a number > 0, got -1"},
      {"output_dt: 0\n", "", "",
       "t.yaml:4:12: error: output_dt: expected a number > 0, got 0"},
      {"seed: -1\n", "", "",
       "t.yaml:4:7: error: seed: expected an integer from 0 to 9223372036854775807, got -1"},
      {"seed: 9223372036854775808\n", "", "",
       "t.yaml:4:7: error: seed: expected an integer from 0 to 9223372036854775807, got 9223372036854775808"},
      {"settle_time: -1\n", "", "",
       "t.yaml:4:14: error: settle_time: expected a number >= 0, got -1"},
      {"divergence_limit: 0\n", "", "",
       "t.yaml:4:19: error: divergence_limit: expected a number > 0, got 0"},
      {"durations: 3\n", "", "",
       "t.yaml:4:1: error: unknown key 'durations' (did you mean 'duration'?); expected one of: name, description, duration, dt, attitude_substeps, output_dt, seed, settle_time, divergence_limit, integrator, vehicle, plant, leader, formation, wind, controllers, gains, safety, sensors, scene, network, faults"},
      {"", "  drag: [0, -1, 0]\n", "",
       "t.yaml:7:9: error: plant.drag: expected 3 numbers >= 0 (N s/m)"},
      {"", "  mass: 0\n", "",
       "t.yaml:7:9: error: plant.mass: expected a number > 0, got 0"},
      {"", "  inertia: [0.01, 0, 0.01]\n", "",
       "t.yaml:7:12: error: plant.inertia: expected 3 numbers > 0"},
      {"", "  ground: maybe\n", "",
       "t.yaml:7:11: error: plant.ground: expected true or false, got 'maybe'"},
      {"", "  ground: true\n  ground_crash_speed: 0\n", "",
       "t.yaml:8:23: error: plant.ground_crash_speed: expected a number > 0, got 0"},
      {"", "  ground_crash_speed: 2\n", "",
       "t.yaml:7:23: error: plant.ground_crash_speed: has no effect without plant.ground: true"},
      {"", "  dragg: [1, 1, 1]\n", "",
       "t.yaml:7:3: error: unknown key 'plant.dragg' (did you mean 'drag'?); expected one of: attitude_coupling, thrust_limits, rotational, rotors, drag, mass, inertia, ground, ground_crash_speed, downwash"},
      {"", "", "leader: {type: spiral, center: [0, 0, 1], radius: -1, period: 20, climb_rate: 0}\n",
       "t.yaml:4:51: error: leader.radius: expected a number >= 0, got -1"},
      {"", "", "leader: {type: spiral, center: [0, 0, 1], radius: 1, period: 0, climb_rate: 0}\n",
       "t.yaml:4:62: error: leader.period: expected a number > 0, got 0"},
      {"", "", "leader: {type: spiral, radius: 1, period: 20, climb_rate: 0}\n",
       "t.yaml:4:9: error: missing required key 'leader.center'"},
      {"", "", "leader: {type: harmonic, offset: [0, 0, 1], x: [{angular_frequency: 1}]}\n",
       "t.yaml:4:49: error: missing required key 'leader.x[0].amplitude'"},
      {"", "", "leader: {type: harmonic, offset: [0, 0, 1], x: [{amplitude: 1, angular_frequncy: 1}]}\n",
       "t.yaml:4:64: error: unknown key 'leader.x[0].angular_frequncy' (did you mean 'angular_frequency'?); expected one of: amplitude, angular_frequency, phase"},
      {"", "", "leader: {type: hover, yaw: 0}\n",
       "t.yaml:4:9: error: missing required key 'leader.position'"},
      {"", "", "leader: {type: waypoints, points: [[0, 0, 1], [1, 0, 1]], speed: 0}\n",
       "t.yaml:4:66: error: leader.speed: expected a number > 0, got 0"},
      {"", "", "leader: {type: waypoints, points: [[0, 0, 1], [1, 0, 1]], speed: 1, turn_rate: -1}\n",
       "t.yaml:4:80: error: leader.turn_rate: expected a number > 0, got -1"},
      {"", "", "leader: {type: waypoints, points: [[0, 0, 1], [1, 0, 1]], sped: 1}\n",
       "t.yaml:4:59: error: unknown key 'leader.sped' (did you mean 'speed'?); expected one of: type, points, speed, yaw, turn_rate"},
  };
  for (const Case& c : cases) {
    const std::string text = tableScenario(c.top, c.plant, c.leader);
    std::vector<sim::Warning> warnings;
    std::string got = "OK";
    try {
      sim::loadScenarioFromString(text, "t.yaml", warnings);
    } catch (const sim::InputError& e) {
      got = e.format();
    }
    INFO(text);
    CHECK(got == c.message);
  }
}

TEST_CASE("fields: the top-level, plant, ground and leader tables list the loader's keys in its order") {
  CHECK(sim::fieldKeys<sim::Scenario>() ==
        std::vector<std::string>{"name", "description", "duration", "dt", "attitude_substeps", "output_dt", "seed",
                                 "settle_time", "divergence_limit", "integrator"});
  CHECK(sim::fieldKeys<PlantOptions<double>>(sim::fieldKeys<GroundParams<double>>({"downwash"})) ==
        std::vector<std::string>{"attitude_coupling", "thrust_limits", "rotational", "rotors", "drag", "mass", "inertia",
                                 "ground", "ground_crash_speed", "downwash"});
  CHECK(sim::fieldKeys<SpiralTrajectory<double>>({"type"}, true) ==
        std::vector<std::string>{"type", "center", "radius", "period", "climb_rate", "phase", "yaw_offset"});
  CHECK(sim::fieldKeys<HarmonicTrajectory<double>>({"type"}, true) ==
        std::vector<std::string>{"type", "offset", "x", "y", "z", "yaw"});
  CHECK(sim::fieldKeys<sim::LeaderSpec>({"type"}, true) ==
        std::vector<std::string>{"type", "points", "speed", "yaw", "turn_rate"});
  CHECK(sim::fieldKeys<HoverTrajectory<double>>({"type"}, true) == std::vector<std::string>{"type", "position", "yaw"});
}

TEST_CASE("fields: an echoAfter() field is written after its key, a nested block after `key:`") {
  RobustRbfParams<double> rr;
  const std::string echo = sim::blockFields(rr, "  ", [](const std::string& key) { return key == "bound" ? "\n    - 1" : "H"; });
  CHECK(echo.find("  dead_zone: 0.0\n  boundary_layer: H\n  bound:\n    - 1\n  use_bound: true\n") != std::string::npos);
  ObserverParams<double> d;
  CHECK(sim::flowFields(d, [](const std::string& key) { return key; }) ==
        "bandwidth: bandwidth, boundary_layer: boundary_layer, bound: bound, use_bound: true");
}
#endif
