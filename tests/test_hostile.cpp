// Hostile inputs: exceptions in worker threads, the streaming writer against the in-memory one on
// every shipped scenario, the resource estimate, and the shared reader's limits.
#ifdef FORMATION_HAVE_SIM_CORE
#include <catch2/catch.hpp>

#include <cerrno>
#include <cmath>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <limits>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include "batch.hpp"
#include "output.hpp"
#include "separation.hpp"
#include "scenario.hpp"
#include "budget.hpp"
#include "simulation.hpp"
#include "yaml_reader.hpp"
#include "sim_test_files.hpp"

using namespace formation::sim;
namespace rules = formation::rules;
namespace fs = std::filesystem;

namespace {
using formation::testing::scratch;
using formation::testing::slurp;
Scenario load(const std::string& relative) { return formation::testing::loadSourceScenario(relative); }
}  // namespace

// An exception inside a worker thread reached the thread's edge: std::terminate.
TEST_CASE("an exception in a worker thread reaches the caller, whatever the thread count", "[hostile]") {
  Scenario s = load("tests/batch/tiny_scenario.yaml");
  s.controllers = {"bsmc", "no_such_controller", "smc"};  // runUav throws std::invalid_argument
  for (unsigned threads : {1u, 2u, 4u}) {
    RunOptions options;
    options.threads = threads;
    CHECK_THROWS_AS(runScenario(s, options), std::invalid_argument);
  }
  // ... and from a sink (a failed write, bad_alloc) as well.
  struct Throwing : SampleSink {
    void sample(const Sample&) override { throw std::bad_alloc(); }
  };
  s.controllers = {"bsmc", "smc"};
  RunOptions options;
  options.threads = 3;
  options.sink_for = [](std::size_t) { return std::make_unique<Throwing>(); };
  CHECK_THROWS_AS(runScenario(s, options), std::bad_alloc);
}

// The streaming writer (traces to files as they are produced) gives the bytes of the
// in-memory one (runScenario, then writeOutputs) on every shipped scenario.
TEST_CASE("streamed outputs are byte-identical to the in-memory writer's on every config file", "[hostile][slow]") {
  std::vector<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(std::string(FORMATION_SOURCE_DIR) + "/config"))
    if (e.path().extension() == ".yaml" && e.path().parent_path().filename() != "batch" &&
        e.path().parent_path().filename() != "tune")  // batch and tune files, not scenarios
      files.push_back(e.path().string());
  REQUIRE(files.size() >= 7);
  for (const auto& f : files) {
    INFO(f);
    std::vector<Warning> warnings;
    const Scenario s = loadScenario(f, warnings);
    const fs::path a = scratch("memory"), b = scratch("stream");
    writeOutputs(a, s, runScenario(s));
    {
      OutputSet set(b);
      RunOptions options;
      options.threads = 2;
      runIntoOutputs(set, s, options);
      set.commit();
    }
    for (const auto& name : outputFileNames()) {
      if (name == "separation.csv") continue;  // only with --separation
      if (name == "flight.html") continue;     // only with --view
      if (name == "downwash.csv" && !s.has_downwash) continue;  // only with plant.downwash
      if (name == "clearance.csv" && s.scene.empty()) continue;  // only with scene.boxes
      if (name == "safety.csv" && !s.has_safety_filter) continue;  // only with safety.filter
      if ((name == "network.csv" || name == "formation.csv") && !s.hasNetworkOutputs()) continue;  // a network, coupling or faults
      if (name.size() > 4 && name.compare(name.size() - 4, 4, ".npy") == 0) continue;  // only with --format npy
      INFO(name);
      const std::string x = slurp(a / name), y = slurp(b / name);
      CHECK(x.size() > 40);
      CHECK(fs::exists(b / name));
      CHECK(x == y);
    }
    fs::remove_all(a);
    fs::remove_all(b);
  }
}

TEST_CASE("the resource estimate counts every controller and UAV; the budget refuses past it", "[hostile]") {
  Scenario s = load("tests/batch/tiny_scenario.yaml");  // 2 s / 0.01: 200 steps, 3 controllers x 2 UAVs
  ResourceEstimate e = estimateResources(s);
  CHECK(e.runs == 6);
  CHECK(e.steps == 1200);
  CHECK(e.samples == 1200);
  CHECK(e.trace_memory == 1200 * static_cast<long long>(sizeof(Sample)));
  s.output_dt = 0.03;  // samples at k = 0, 3, ..., 198: 67 per run
  e = estimateResources(s);
  CHECK(e.samples == 6 * 67);
  // The estimate is within 10 % of what is written.
  const fs::path out = scratch("estimate");
  {
    OutputSet set(out);
    runIntoOutputs(set, s);
    set.commit();
  }
  long long written = 0;
  for (const auto& name : {"errors.csv", "disturbance.csv", "states.csv"}) written += static_cast<long long>(fs::file_size(out / name));
  CHECK(std::abs(static_cast<double>(written - e.output_bytes)) <= 0.1 * static_cast<double>(written));
  fs::remove_all(out);
  // Duration 1e6 s at dt 0.01 is refused with the numbers in the message.
  s.duration = 1e6;
  s.output_dt = s.dt;
  e = estimateResources(s);
  CHECK(e.steps == 600000000LL);
  try {
    checkBudget(s, e, ResourceBudget{});
    FAIL("not refused");
  } catch (const InputError& err) {
    CHECK(std::string(err.what()).find("--max-output") != std::string::npos);
    CHECK(err.line == s.duration_line);
  }
  ResourceBudget generous;
  generous.max_output_bytes = 1LL << 50;
  CHECK_NOTHROW(checkBudget(s, e, generous));
  generous.max_steps = 1000;
  CHECK_THROWS_AS(checkBudget(s, e, generous), InputError);
  long long bytes = 0;
  CHECK(parseByteSize("512M", bytes));
  CHECK(bytes == 512LL << 20);
  CHECK_FALSE(parseByteSize("99999999999T", bytes));
  CHECK_FALSE(parseByteSize("-1", bytes));
}

// Rows 1, 3 and 6 on the shared reader (what keys other loaders add pick up).
TEST_CASE("the shared reader: stalls, aliases, depth and integer ranges", "[hostile]") {
  CHECK_THROWS_WITH(parseYamlDocument(",", "f", "a scenario file"), Catch::Contains("unexpected ','"));
  CHECK_THROWS_WITH(parseYamlDocument("a: 1\n---\n,\n", "f", "a scenario file"), Catch::Contains("unexpected ','"));
  CHECK_THROWS_WITH(parseYamlDocument("a: 1\n---\nb: 2\n", "f", "a scenario file"),
                    Catch::Contains("a second YAML document; a scenario file holds exactly one"));
  CHECK(parseYamlDocument("a: 1\n---\n", "f", "x")["a"].as<int>() == 1);
  std::string laughs = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int k = 1; k < 7; ++k)
    laughs += "a" + std::to_string(k) + ": &a" + std::to_string(k) + " [*a" + std::to_string(k - 1) + ", *a" +
              std::to_string(k - 1) + ", *a" + std::to_string(k - 1) + ", *a" + std::to_string(k - 1) + ", *a" +
              std::to_string(k - 1) + ", *a" + std::to_string(k - 1) + ", *a" + std::to_string(k - 1) + ", *a" +
              std::to_string(k - 1) + ", *a" + std::to_string(k - 1) + ", *a" + std::to_string(k - 1) + "]\n";
  CHECK_THROWS_WITH(parseYamlDocument(laughs, "f", "x"), Catch::Contains("nodes with every alias expanded"));
  CHECK_NOTHROW(parseYamlDocument("a: &a [1, 2]\nb: *a\nc: *a\n", "f", "x"));  // small aliases stay allowed
  CHECK_THROWS_WITH(parseYamlDocument("a: &a [*a]\n", "f", "x"), Catch::Contains("a cycle"));
  CHECK_THROWS_WITH(parseYamlDocument(std::string(65, '[') + std::string(65, ']'), "f", "x"), Catch::Contains("nested more than 64"));
  CHECK_NOTHROW(parseYamlDocument(std::string(64, '[') + std::string(64, ']'), "f", "x"));

  YamlReader r("f");
  const YAML::Node n = YAML::Load("a: 4294967296\nb: 99999999999999999999\nc: 7\nd: -1\ne: 4294967346\nf: 2147483648\n");
  CHECK_THROWS_WITH(r.integer(n, "", "a", 1, rules::rbf_neurons), Catch::Contains("a: expected an integer from 1 to 100000, got 4294967296"));
  CHECK_THROWS_WITH(r.integer(n, "", "b", 1, rules::rbf_neurons), Catch::Contains("from 1 to 100000"));
  CHECK_THROWS_WITH(r.integer(n, "", "d", 1, rules::rbf_neurons), Catch::Contains("from 1 to 100000, got -1"));
  CHECK_THROWS_WITH(r.integer(n, "", "e", 1, rules::rbf_neurons), Catch::Contains("got 4294967346"));  // not 50
  CHECK_THROWS_WITH(r.integer(n, "", "f", 1, rules::rbf_neurons), Catch::Contains("got 2147483648"));  // not INT_MIN
  CHECK(r.integer(n, "", "c", 1, rules::rbf_neurons) == 7);
  CHECK(r.integer(n, "", "absent", 9, rules::rbf_neurons) == 9);
}

// The one checked integer reader on its 64-bit range: both ends of the signed and the unsigned
// ranges, one past each, beyond 64 bits, and text that is not a decimal integer.
TEST_CASE("the checked integer reader: 64-bit ends, never a wrapped value", "[hostile]") {
  YamlReader r("f");
  const auto node = [](const std::string& text) { return YAML::Load("v: " + text)["v"]; };
  const long long lo = std::numeric_limits<long long>::min(), hi = std::numeric_limits<long long>::max();
  const std::uint64_t uhi = std::numeric_limits<std::uint64_t>::max();
  CHECK(r.checkedInteger<long long>(node("-9223372036854775808"), "k", lo, static_cast<std::uint64_t>(hi)) == lo);
  CHECK(r.checkedInteger<long long>(node("9223372036854775807"), "k", lo, static_cast<std::uint64_t>(hi)) == hi);
  CHECK_THROWS_WITH(r.checkedInteger<long long>(node("-9223372036854775809"), "k", lo, static_cast<std::uint64_t>(hi)),
                    Catch::Contains("got -9223372036854775809"));
  CHECK_THROWS_WITH(r.checkedInteger<long long>(node("9223372036854775808"), "k", lo, static_cast<std::uint64_t>(hi)),
                    Catch::Contains("got 9223372036854775808"));
  CHECK(r.checkedInteger<std::uint64_t>(node("18446744073709551615"), "k", 0, uhi) == uhi);
  CHECK_THROWS_WITH(r.checkedInteger<std::uint64_t>(node("18446744073709551616"), "k", 0, uhi),
                    Catch::Contains("k: expected an integer from 0 to 18446744073709551615, got 18446744073709551616"));
  CHECK_THROWS_WITH(r.checkedInteger<std::uint64_t>(node("-1"), "k", 0, uhi), Catch::Contains("got -1"));
  CHECK(r.checkedInteger<int>(node("-0"), "k", 0, 5) == 0);
  for (const char* bad : {"1.5", "1e3", "0x10", "+3", "--1", "'-'", "12a", "' 7'"})
    CHECK_THROWS_WITH(r.checkedInteger<int>(node(bad), "k", 0, 100), Catch::Contains("k: expected an integer from 0 to 100, got '"));
}

// The staging folder of a set that is not committed is removed, and
// a stale one of a writer that is gone is cleaned up by the next set on the same folder.
TEST_CASE("output sets: nothing of an uncommitted set remains; stale staging folders are cleaned", "[hostile]") {
  const fs::path out = scratch("set");
  fs::create_directories(out);
  std::ofstream(out / "summary.csv") << "old\n";
  {
    OutputSet set(out);
    set.write("summary.csv", "new\n");
    CHECK(fs::exists(set.staging()));
  }  // not committed
  CHECK(slurp(out / "summary.csv") == "old\n");
  // A stale staging folder of a dead process (pid 2^22 + 1 is above Linux's pid_max default).
  const fs::path stale = out.parent_path() / ("." + out.filename().string() + ".staging-4194305");
  fs::create_directories(stale / "notes");
  std::ofstream(stale / "summary.csv") << "stale\n";
  {
    OutputSet set(out);
    set.write("summary.csv", "new\n");
    set.commit();
  }
  CHECK_FALSE(fs::exists(stale));
  CHECK(slurp(out / "summary.csv") == "new\n");
  CHECK(fs::is_directory(out / "notes"));  // not an output file: carried back into the folder
  CHECK_THROWS_AS(OutputSet(""), std::runtime_error);
  fs::remove_all(out);
}
#endif

namespace {
long long fileBytes(const fs::path& dir, const std::vector<std::string>& names) {
  long long n = 0;
  for (const auto& name : names) n += static_cast<long long>(fs::file_size(dir / name));
  return n;
}
}  // namespace

// --max-output's estimate is within 10 % of what a run writes, for every output kind: the csv
// traces, the npy traces (exact) and separation.csv, on scenarios of different shapes (the
// paper's spiral and four controllers; a realistic plant (rotors, drag, sensors) with the estimators; take-off,
// formation changes and a scene; a waypoint mission over a bridge).
TEST_CASE("the output estimate is within 10 % of the bytes written, csv, npy and separation", "[hostile]") {
  struct Case {
    const char* file;
    std::vector<std::string> controllers;
  };
  const std::vector<Case> cases = {{"config/scenario1.yaml", {}},
                                   {"config/realistic/scenario2.yaml", {"rbf_bsmc", "rbf_bsmc_robust", "bsmc_dob"}},
                                   {"tests/cli/scenarios/schedule_takeoff.yaml", {}},
                                   {"config/missions/bridge_inspection.yaml", {"bsmc", "rbf_bsmc_robust"}}};
  for (const auto& c : cases) {
    INFO(c.file);
    Scenario s = load(c.file);
    if (!c.controllers.empty()) s.controllers = c.controllers;
    for (const TraceFormat format : {TraceFormat::csv, TraceFormat::npy}) {
      INFO(traceFormatName(format));
      const ResourceEstimate e = estimateResources(s, format, true);
      const fs::path out = scratch("estimate_kinds");
      std::vector<UavRun> runs;
      {
        OutputSet set(out);
        RunOptions options;
        options.threads = 2;
        runs = runIntoOutputs(set, s, options, true, format);
        set.commit();
      }
      bool diverged = false;
      for (const auto& r : runs) diverged = diverged || r.diverged();
      REQUIRE_FALSE(diverged);  // the cases fly every sample
      const long long traces = fileBytes(out, traceFileNames(format));
      const long long separation = fileBytes(out, {"separation.csv"});
      // clearance.csv (a scene with boxes) is counted at its largest, apart.
      CHECK((s.scene.empty() ? 0 : fileBytes(out, {"clearance.csv"})) <= e.clearance_bytes);
      CHECK((e.clearance_bytes > 0) == !s.scene.empty());
      const double trace_estimate = static_cast<double>(e.output_bytes - e.separation_bytes - e.clearance_bytes);
      CHECK(std::abs(trace_estimate - static_cast<double>(traces)) <= 0.1 * static_cast<double>(traces));
      if (format == TraceFormat::npy) CHECK(e.output_bytes - e.separation_bytes - e.clearance_bytes == traces);  // exact
      CHECK(std::abs(static_cast<double>(e.separation_bytes - separation)) <= 0.1 * static_cast<double>(separation));
      fs::remove_all(out);
    }
  }
}

// separation.csv is streamed in pieces: the same bytes as the whole string, every piece about
// the chunk size.
TEST_CASE("separation.csv in pieces is the whole file", "[hostile]") {
  Scenario s = load("tests/cli/scenarios/schedule_takeoff.yaml");
  s.controllers = {"bsmc", "smc"};
  RunOptions options;
  options.keep_traces = false;
  const std::vector<UavRun> runs = runScenario(s, options);
  const std::string whole = separationCsv(s, runs);
  std::string joined;
  std::size_t pieces = 0;
  separationCsv(s, runs, [&](const std::string& part) {
    joined += part;
    ++pieces;
  }, 1000);
  CHECK(joined == whole);
  CHECK(pieces >= whole.size() / 1100);
  CHECK(whole.size() > 5000);
}

// The sums of squares behind the RMS metrics: the plain sum while it is finite (bit for bit),
// a scaled one when it overflows (an estimate 1e243 N off: its square is inf).
TEST_CASE("RMS metrics stay finite for finite terms, and keep their bits otherwise", "[hostile]") {
  SquareSum small;
  double plain = 0;
  for (double x : {0.1, 0.2, 0.3, 1e-3, 7.0}) {
    small.add(x * x, x);
    plain += x * x;
  }
  CHECK(small.rms(5) == std::sqrt(plain / 5));  // exactly
  SquareSum big;
  big.add(1e243 * 1e243, 1e243);
  big.add(3e243 * 3e243, 3e243);
  CHECK(std::isinf(big.sum));
  CHECK(big.rms(2) == Approx(std::sqrt(5.0) * 1e243).epsilon(1e-14));  // sqrt((1 + 9) / 2) 1e243
  const V3 v(3e200, 4e200, 0);
  CHECK(magnitudeOf(v.squaredNorm(), v) == Approx(5e200).epsilon(1e-15));
  CHECK(magnitudeOf(V3(3, 4, 0).squaredNorm(), V3(3, 4, 0)) == 5.0);
  CHECK(std::isnan(SquareSum{}.rms(0)));
}

// Writers that commit into a folder that does not exist yet, all at once (forked processes
// released together): each one succeeds and the folder holds one complete set, never a mix.
// The check "absent, then rename" let a second writer fail with "Directory not empty" (about a
// third of these rounds of eight writers did).
TEST_CASE("writers committing at once into a new folder all succeed, one complete set wins", "[hostile]") {
  const fs::path root = scratch("concurrent");
  fs::create_directories(root);
  const int writers = 8, rounds = 40;
  int failures = 0;
  for (int round = 0; round < rounds; ++round) {
    const fs::path dir = root / "new";
    fs::remove_all(dir);
    int go[2];
    REQUIRE(::pipe(go) == 0);
    std::vector<pid_t> children;
    for (int w = 0; w < writers; ++w) {
      const pid_t pid = ::fork();
      REQUIRE(pid >= 0);
      if (pid == 0) {  // a writer: its set staged, then committed when released
        ::close(go[1]);
        int code = 0;
        try {
          OutputSet set(dir);
          set.write("summary.csv", "writer " + std::to_string(w) + "\n");
          set.write("scenario.yaml", "writer " + std::to_string(w) + "\n");
          char c;
          if (::read(go[0], &c, 1) != 1) ::_exit(3);
          set.commit();
        } catch (...) {
          code = 1;
        }
        ::_exit(code);
      }
      children.push_back(pid);
    }
    ::close(go[0]);
    ::usleep(3000);
    const char release[writers] = {};
    REQUIRE(::write(go[1], release, writers) == writers);
    ::close(go[1]);
    for (const pid_t child : children) {
      int status = 0;
      ::waitpid(child, &status, 0);
      if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) ++failures;
    }
    const std::string a = slurp(dir / "summary.csv"), b = slurp(dir / "scenario.yaml");
    CHECK(a.rfind("writer ", 0) == 0);
    CHECK(a == b);  // one writer's complete set
    std::size_t entries = 0;
    for (const auto& e : fs::directory_iterator(root)) entries += e.path().filename() != "new";
    CHECK(entries == 0);  // no staging folder left
  }
  CHECK(failures == 0);
  fs::remove_all(root);
}

#ifdef FORMATION_HAVE_SIM_CORE
// The boxes of scene.boxes are checked at every substep of every UAV: 10,000 boxes, 3 UAVs and
// 10,000 substeps over 1 s (300 steps) are 3e10 box checks, 78 s.
TEST_CASE("the step budget weighs scene.boxes at every substep of every UAV", "[hostile][budget]") {
  Scenario s = load("tests/batch/tiny_scenario.yaml");  // 200 steps, 3 controllers x 2 UAVs
  const ResourceEstimate bare = estimateResources(s, TraceFormat::npy);
  CHECK(bare.box_work == 0);
  CHECK(bare.work == 1200);
  for (int b = 0; b < 10000; ++b)
    s.scene.push_back(SceneBox{"b" + std::to_string(b), V3(1000.0 + 3 * (b % 100), 1000.0 + 3 * (b / 100), 0),
                               V3(1001.0 + 3 * (b % 100), 1001.0 + 3 * (b / 100), 1)});
  s.plant.attitude_substeps = 10000;
  const ResourceEstimate e = estimateResources(s, TraceFormat::npy);
  CHECK(e.steps == 1200);  // the steps themselves do not change
  CHECK(e.box_work == Approx(6.0L * 200 * 10000 * 10000 * kBoxSubstepSteps));
  CHECK(e.work == Approx(1200 + e.box_work));
  ResourceBudget b;
  b.max_output_bytes = 1LL << 50;
  b.max_steps = 1000000;  // the steps fit; the boxes' 1.2e9 do not
  try {
    checkBudget(s, e, b);
    FAIL("not refused");
  } catch (const InputError& err) {
    const std::string m = err.what();
    CHECK(m.find("for scene.boxes: 10000 boxes") != std::string::npos);
    CHECK(m.find("attitude_substeps 10000") != std::string::npos);
    CHECK(m.find("--max-steps") != std::string::npos);
    CHECK(err.line == s.duration_line);
  }
  b.max_steps = static_cast<long long>(e.work) + 1;
  CHECK_NOTHROW(checkBudget(s, e, b));
  CHECK(boxWork(s) == e.box_work);
}

// plant.downwash evaluates every pair of a controller's UAVs at every substep: 1000 UAVs over
// 10,000 s (1e9 steps, within 1e10) would take about 4 hours.
TEST_CASE("the step budget weighs the downwash's pairs of UAVs at every substep", "[hostile][budget][downwash]") {
  Scenario s = load("tests/batch/tiny_scenario.yaml");
  s.controllers = {"bsmc"};
  s.offsets.clear();
  s.initial_positions.clear();
  for (int i = 0; i < 1000; ++i) {
    s.offsets.push_back(V3(0.5 * (i % 10), 0.5 * ((i / 10) % 10), 0.5 * (i / 100)));
    s.initial_positions.push_back(s.offsets.back() + V3(0, 0, 5));
  }
  s.initial_yaws.assign(1000, 0.0);
  s.duration = 10000;
  s.output_dt = 5000;
  CHECK(estimateResources(s, TraceFormat::npy).pair_work == 0);  // without downwash
  s.has_downwash = true;
  const ResourceEstimate e = estimateResources(s, TraceFormat::npy);
  CHECK(e.steps == 1000000000LL);  // 1e9: within the default budget of 1e10
  CHECK(e.pair_work == Approx(1e6L * 1 * 999 * 1000 / 2 * kPairSubstepSteps));
  CHECK(e.work == Approx(1e9L + e.pair_work));
  ResourceBudget b;
  b.max_output_bytes = 1LL << 50;
  try {
    checkBudget(s, e, b);
    FAIL("not refused");
  } catch (const InputError& err) {
    const std::string m = err.what();
    CHECK(m.find("for plant.downwash: 5e+05 pairs of UAVs") != std::string::npos);
    CHECK(m.find("fly fewer UAVs with plant.downwash") != std::string::npos);
  }
  // The pairs grow with the square of the UAVs: 10 UAVs over 10 s are 45 pairs x 1000 steps.
  s.offsets.resize(10);
  s.initial_positions.resize(10);
  s.initial_yaws.resize(10);
  s.duration = 10;
  CHECK(pairWork(s) == Approx(45.0L * 1000 * kPairSubstepSteps));
  CHECK_NOTHROW(checkBudget(s, estimateResources(s, TraceFormat::npy), ResourceBudget{}));
}

// A batch with key draws loads each run's scenario twice, its series files included: 100,000
// runs of a 1,000,000-row series were accepted and parsed for hours before the first run.
TEST_CASE("the batch budget counts each run's series rows where key draws reload the scenario", "[hostile][budget][batch]") {
  const fs::path dir = scratch("series_budget");
  fs::create_directories(dir);
  {
    std::ofstream w(dir / "w.csv");
    w << "t,x,y,z\n";
    for (int i = 0; i < 1000; ++i) w << i * 0.001 << ",0,0,0\n";
    std::ofstream(dir / "base.yaml") << "name: base\nduration: 0.02\nsettle_time: 0.01\ndt: 0.01\n"
                                        "leader: {type: hover, position: [0, 0, 5], yaw: 0}\n"
                                        "formation: {offsets: [[0, 0, 0]], initial_positions: [[0, 0, 5]]}\n"
                                        "controllers: [bsmc]\nwind:\n  - {type: series, file: w.csv, kind: force}\n";
  }
  auto batch = [&](const std::string& draws) {
    std::vector<Warning> warnings;
    return loadBatchFromText("name: b\nscenario: base.yaml\nmonte_carlo:\n  runs: 100\n" + draws,
                             (dir / "b.yaml").string(), warnings);
  };
  const BatchSpec drawn = batch("  draws:\n    gains.position.lambda: {uniform: [2, 4]}\n");
  REQUIRE(drawn.grid_scenarios.size() == 1);
  CHECK(seriesRows(drawn.grid_scenarios[0]) == 1000);
  // Without the series: 100 runs x (2 steps + 500 + 120 per YAML node); with it 2 x 1000 rows
  // x 0.5 steps more per run.
  const long long without = 100 * (2 + 500 + 120 * drawn.base_nodes);
  CHECK_NOTHROW(checkBatchBudget(drawn, without + 100 * 1000));
  try {
    checkBatchBudget(drawn, without + 100 * 1000 - 1);
    FAIL("not refused");
  } catch (const InputError& err) {
    const std::string m = err.what();
    CHECK(m.find("record, and 1e+03 to parse its series' 1e+03 rows twice") != std::string::npos);
    CHECK(m.find("monte_carlo.runs") == 0);
  }
  // Without key draws the runs start from the scenario loaded once: the rows are not counted again.
  const BatchSpec jittered = batch("  initial_position_jitter: {normal: 0.1}\n");
  CHECK_NOTHROW(checkBatchBudget(jittered, 100 * (2 + 500)));
  fs::remove_all(dir);
}

TEST_CASE("clearance.csv in pieces is the whole file, and the file written is that text", "[hostile]") {
  Scenario s = load("tests/cli/scenarios/schedule_takeoff.yaml");
  for (int b = 0; b < 40; ++b) s.scene.push_back(SceneBox{"far" + std::to_string(b), V3(100.0 + b, 0, 0), V3(100.5 + b, 1, 1)});
  RunOptions options;
  options.keep_traces = false;
  const std::vector<UavRun> runs = runScenario(s, options);
  const std::string whole = clearanceCsv(s, runs);
  std::string joined;
  std::size_t pieces = 0, largest = 0;
  clearanceCsv(s, runs, [&](const std::string& part) {
    joined += part;
    largest = std::max(largest, part.size());
    ++pieces;
  }, 256);
  CHECK(joined == whole);
  CHECK(whole.size() > 4000);
  CHECK(pieces >= whole.size() / 400);
  CHECK(largest < 256 + 100);  // a piece is the chunk and at most one row more
  const fs::path out = scratch("clearance_streamed");
  writeOutputs(out, s, runs);
  CHECK(slurp(out / "clearance.csv") == whole);
  fs::remove_all(out);
}

// The output set's staging folder is alive while its writer holds its lock file, whatever the
// writer's PID says here (a writer on another host sharing the file system, or in another PID
// namespace, has a PID that does not exist here, or the same PID as one of ours).
TEST_CASE("a staging folder whose lock is held is never taken for a leftover, whatever its PID", "[hostile]") {
  const fs::path out = scratch("locked_staging");
  fs::remove_all(out);
  const fs::path parent = out.parent_path();
  const std::string name = out.filename().string();
  // Another host's live writer: PID 4194305 does not exist here (above pid_max's default).
  const fs::path live = parent / ("." + name + ".staging-4194305");
  fs::create_directories(live);
  std::ofstream(live / "summary.csv") << "live\n";
  const fs::path live_lock = parent / ("." + name + ".staging-4194305.lock");
  const int held = ::open(live_lock.c_str(), O_RDWR | O_CREAT, 0666);
  REQUIRE(held >= 0);
  REQUIRE(::flock(held, LOCK_EX) == 0);
  // And a writer with our own PID's name (another namespace's): our set takes another name.
  const std::string pid = std::to_string(::getpid());
  const fs::path same = parent / ("." + name + ".staging-" + pid);
  fs::create_directories(same);
  std::ofstream(same / "summary.csv") << "same pid\n";
  const int held2 = ::open((parent / ("." + name + ".staging-" + pid + ".lock")).c_str(), O_RDWR | O_CREAT, 0666);
  REQUIRE(held2 >= 0);
  REQUIRE(::flock(held2, LOCK_EX) == 0);
  {
    OutputSet set(out);
    CHECK(set.staging().filename().string() == "." + name + ".staging-" + pid + ".1");
    CHECK(fs::exists(parent / ("." + name + ".staging-" + pid + ".1.lock")));
    set.write("summary.csv", "ours\n");
    set.commit();
  }
  CHECK(slurp(out / "summary.csv") == "ours\n");
  CHECK(slurp(live / "summary.csv") == "live\n");  // untouched
  CHECK(slurp(same / "summary.csv") == "same pid\n");
  CHECK_FALSE(fs::exists(parent / ("." + name + ".staging-" + pid + ".1.lock")));  // ours released
  // The writers end (their locks released, as when a process dies): the next set cleans up.
  ::close(held);
  ::close(held2);
  {
    OutputSet set(out);
    CHECK(set.staging().filename().string() == "." + name + ".staging-" + pid);
    set.write("summary.csv", "next\n");
    set.commit();
  }
  CHECK_FALSE(fs::exists(live));
  CHECK_FALSE(fs::exists(live_lock));
  CHECK_FALSE(fs::exists(parent / ("." + name + ".staging-" + pid + ".lock")));
  CHECK(slurp(out / "summary.csv") == "next\n");
  // A lock file whose writer was killed after its swap (no folder left): removed when free.
  const fs::path lone = parent / ("." + name + ".staging-4194306.lock");
  std::ofstream(lone) << "host 4194306\n";
  {
    OutputSet set(out);
    set.commit();
  }
  CHECK_FALSE(fs::exists(lone));
  fs::remove_all(out);
}

// A writer that works inside its folder before the set is swapped in (a batch's .partial/)
// holds the folder's lock: a second one waits for it.
TEST_CASE("lockOutputFolder: a second writer waits for the first", "[hostile]") {
  const fs::path out = scratch("folder_lock");
  fs::remove_all(out);
  int go[2];
  REQUIRE(::pipe(go) == 0);
  const pid_t child = ::fork();  // before the lock is taken: the child holds no copy of it
  REQUIRE(child >= 0);
  if (child == 0) {  // the second writer: told that it waits, then takes the lock once the first is gone
    ::close(go[1]);
    char c;
    if (::read(go[0], &c, 1) != 1) ::_exit(3);
    int waited = 0;
    FileLock second;
    lockOutputFolder(out, second, [&](const fs::path&) { waited = 1; });
    const bool taken = second.held();
    second.release();  // _exit runs no destructor
    ::_exit(waited == 1 && taken ? 0 : 1);
  }
  ::close(go[0]);
  FileLock first;
  lockOutputFolder(out, first, nullptr);
  REQUIRE(first.held());
  CHECK(first.path() == out.parent_path() / ("." + out.filename().string() + ".lock"));
  REQUIRE(::write(go[1], "x", 1) == 1);
  ::close(go[1]);
  ::usleep(300000);
  int status = 0;
  CHECK(::waitpid(child, &status, WNOHANG) == 0);  // still waiting
  first.release();
  REQUIRE(::waitpid(child, &status, 0) == child);
  CHECK((WIFEXITED(status) && WEXITSTATUS(status) == 0));
  CHECK_FALSE(fs::exists(out.parent_path() / ("." + out.filename().string() + ".lock")));  // both released
}

// A full disk: every write error says why (the files written in one piece said nothing).
TEST_CASE("a write that fails says why, with its errno", "[hostile]") {
  if (!fs::exists("/dev/full")) return;  // nowhere to be full
  const fs::path dir = scratch("full_disk");
  fs::create_directories(dir);
  Scenario s = load("tests/cli/clearance_pass.yaml");
  const std::vector<UavRun> runs = runScenario(s);
  // A file of the set written in one piece, into /dev/full (every write: ENOSPC).
  OutputSet set(dir / "out");
  fs::create_symlink("/dev/full", set.staging() / "clearance.csv");
  try {
    set.write("clearance.csv", clearanceCsv(s, runs));
    FAIL("no error");
  } catch (const OutputError& e) {
    CHECK(std::string(e.what()).find("error while writing") != std::string::npos);
    CHECK(std::string(e.what()).find(std::strerror(ENOSPC)) != std::string::npos);
    CHECK(e.error_number == ENOSPC);
  }
  fs::remove_all(dir);
}
#endif
