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
#endif
