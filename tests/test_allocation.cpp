// The per-step loop allocates nothing: neither operator new (std containers) nor Eigen's
// malloc (checked with EIGEN_RUNTIME_NO_MALLOC, defined for the test program).
#include <catch2/catch.hpp>

#include <array>
#include <atomic>
#include <cstdlib>
#include <new>

#include <formation/assignment.hpp>
#include <formation/coupling.hpp>
#include <formation/formation.hpp>
#include <formation/network.hpp>
#include <formation/safety_filter.hpp>
#include <formation/spatial_grid.hpp>

#include "all_features.hpp"

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

// Every replaceable form of operator new and delete goes through malloc/free, so that each
// pair matches whatever the sanitizers intercept (under ASan a nothrow new, which the standard
// library uses for temporary buffers, freed by a replaced delete was an alloc-dealloc mismatch).
namespace {
void* counted(std::size_t n) noexcept {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n ? n : 1);
}
void* countedAligned(std::size_t n, std::align_val_t al) noexcept {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  const auto a = static_cast<std::size_t>(al);
  return std::aligned_alloc(a, ((n ? n : 1) + a - 1) / a * a);
}
void* orThrow(void* p) {
  if (!p) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t n) { return orThrow(counted(n)); }
void* operator new[](std::size_t n) { return orThrow(counted(n)); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return counted(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return counted(n); }
void* operator new(std::size_t n, std::align_val_t a) { return orThrow(countedAligned(n, a)); }
void* operator new[](std::size_t n, std::align_val_t a) { return orThrow(countedAligned(n, a)); }
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept { return countedAligned(n, a); }
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept { return countedAligned(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept { std::free(p); }

using namespace formation;
using V3 = Vec3<double>;

namespace {
using formation::testing::setAllFeatures;

template <class C>
long allocationsIn1000Steps(AttitudeCoupling coupling, bool all_features = false, bool robust = false,
                            void (*edit)(UavModel<C>&) = nullptr) {
  UavModel<C> model;
  model.plant.attitude_coupling = coupling;
  if (edit) edit(model);
  model.plant.attitude_substeps = 2;
  if (all_features) setAllFeatures(model);
  if (robust) {  // the saturation-aware inner loop, thrust limits, derived estimator values
    model.attitude.design = AttitudeDesign::robust;
    model.plant.limit_thrust = true;
    model.plant.thrust_max = 2 * model.vehicle.mass * model.vehicle.gravity;
    deriveDefaults(model);
  }
  QuadrotorState<double> x0;
  x0.position = V3(1, 2, 3);
  auto data = makeUavData(model, x0, 7);
  SpiralTrajectory<double> spiral;
  Wind<double> wind;
  WindComponent<double> c;
  c.type = WindType::sine;
  c.amplitude = V3(1, 1, 1);
  c.angular_frequency = 1;
  wind.components = {c, c, c};
  const LeaderTrajectory<double> leader = HarmonicTrajectory<double>::inspectionPath();
  g_allocations = 0;
  g_counting = true;
  Eigen::internal::set_is_malloc_allowed(false);
  for (int k = 0; k < 1000; ++k) {
    const double t = k * model.dt;
    const auto ref = followerReference(evaluate(leader, t), V3(2, 0, 0));
    (void)spiral(t);
    step(model, data, ref, wind, t);
  }
  Eigen::internal::set_is_malloc_allowed(true);
  g_counting = false;
  return g_allocations.load();
}
}  // namespace

TEST_CASE("closed-loop step allocates nothing", "[allocation]") {
  for (auto coupling : {AttitudeCoupling::commanded, AttitudeCoupling::actual}) {
    CHECK(allocationsIn1000Steps<RbfBsmcController<double>>(coupling) == 0);
    CHECK(allocationsIn1000Steps<BsmcPositionController<double>>(coupling) == 0);
    CHECK(allocationsIn1000Steps<RbfBsmcRobustController<double>>(coupling) == 0);
    CHECK(allocationsIn1000Steps<BsmcDobController<double>>(coupling) == 0);
    CHECK(allocationsIn1000Steps<RbfBsmcRobustController<double>>(coupling, false, true) == 0);
    CHECK(allocationsIn1000Steps<BsmcDobController<double>>(coupling, false, true) == 0);
    CHECK(allocationsIn1000Steps<SmcPositionController<double>>(coupling, false, true) == 0);
  }
}

TEST_CASE("RBF-BSMC with the weights updated per solver stage allocates nothing", "[allocation][rbf]") {
  for (auto coupling : {AttitudeCoupling::commanded, AttitudeCoupling::actual})
    CHECK(allocationsIn1000Steps<RbfBsmcController<double>>(coupling, false, false, [](UavModel<RbfBsmcController<double>>& m) {
            m.position.rbf.update = RbfUpdate::per_stage;
          }) == 0);
}

TEST_CASE("closed-loop step with every physical-plant feature allocates nothing", "[allocation][physical]") {
  for (auto coupling : {AttitudeCoupling::commanded, AttitudeCoupling::actual}) {
    CHECK(allocationsIn1000Steps<RbfBsmcController<double>>(coupling, true) == 0);
    CHECK(allocationsIn1000Steps<BsmcPositionController<double>>(coupling, true) == 0);
    CHECK(allocationsIn1000Steps<MpcPositionController<double>>(coupling, true) == 0);
    // with the saturation-aware inner loop and the robust estimators
    CHECK(allocationsIn1000Steps<RbfBsmcRobustController<double>>(coupling, true, true) == 0);
    CHECK(allocationsIn1000Steps<BsmcDobController<double>>(coupling, true, true) == 0);
  }
}

TEST_CASE("the allocation counter does count", "[allocation]") {
  g_allocations = 0;
  g_counting = true;
  auto* p = new std::vector<int>(10);
  auto* q = new (std::nothrow) int[4];
  g_counting = false;
  delete p;
  delete[] q;
  CHECK(g_allocations.load() >= 3);
}

// The safety filter (safety_filter.hpp): one call per vehicle with 8 neighbours and 6 boxes
// within the horizon, in double and float, feasible and infeasible.
template <class S> long safetyFilterAllocations() {
  using Vs = Vec3<S>;
  SafetyModel<S> model;
  model.tie_break_angle = S(0.05);
  SafetyData<S, 32> data;
  std::array<SafetyAgent<S>, 8> neighbours;
  for (int j = 0; j < 8; ++j) {
    neighbours[j].position = Vs(S(1.5) * std::cos(S(0.8) * S(j)), S(1.5) * std::sin(S(0.8) * S(j)), S(0.1) * S(j));
    neighbours[j].velocity = Vs(S(-0.5), S(0.2), S(0));
  }
  std::array<AxisBox<S>, 6> boxes;
  for (int k = 0; k < 6; ++k) {
    boxes[k].min = Vs(S(1) + S(k), S(-2), S(-1));
    boxes[k].max = Vs(S(1.5) + S(k), S(-1), S(3));
  }
  SafetyAgent<S> self;
  g_allocations = 0;
  g_counting = true;
  Eigen::internal::set_is_malloc_allowed(false);
  long infeasible = 0;
  for (int step = 0; step < 1000; ++step) {
    self.velocity = Vs(S(2) * std::sin(S(0.01) * S(step)), S(1), S(0));
    // every other step two neighbours already too close on either side: no command is safe
    const S squeeze = step % 2 == 0 ? S(0.2) : S(1.5);
    neighbours[0].position = Vs(squeeze, S(0), S(0));
    neighbours[1].position = Vs(-squeeze, S(0), S(0));
    const auto r = safetyFilter(model, data, self, ConstSpan<SafetyAgent<S>>(neighbours),
                                ConstSpan<AxisBox<S>>(boxes), Vs(S(6), S(-3), S(1)));
    infeasible += r.infeasible;
  }
  Eigen::internal::set_is_malloc_allowed(true);
  g_counting = false;
  CHECK(data.calls == 1000);
  CHECK(data.active_calls > 0);
  CHECK(infeasible > 100);  // the least-violating path (bisection) is exercised too
  return g_allocations.load();
}

TEST_CASE("the safety filter allocates nothing per call, double and float", "[allocation][safety]") {
  CHECK(safetyFilterAllocations<double>() == 0);
  CHECK(safetyFilterAllocations<float>() == 0);
}

TEST_CASE("a formation schedule and the ground allocate nothing per step", "[allocation][schedule][ground]") {
  UavModel<BsmcPositionController<double>> model;
  model.ground.enabled = true;
  QuadrotorState<double> x0;  // on the ground
  auto data = makeUavData(model, x0, 7);
  FormationSchedule<double> schedule;
  schedule.initial = {V3(0, 0, 0), V3(1, 0, 0)};
  FormationChange<double> change;
  change.start = 2.0;
  change.transition = 3.0;
  change.offsets = {V3(0, 1, 1), V3(-1, 0, 2)};
  schedule.changes = {change};
  const LeaderTrajectory<double> leader = HarmonicTrajectory<double>::inspectionPath();
  const Wind<double> wind;
  g_allocations = 0;
  g_counting = true;
  Eigen::internal::set_is_malloc_allowed(false);
  for (int k = 0; k < 1000; ++k) {
    const double t = k * model.dt;
    step(model, data, followerReference(evaluate(leader, t), schedule.offset(0, t)), wind, t);
  }
  Eigen::internal::set_is_malloc_allowed(true);
  g_counting = false;
  CHECK(g_allocations.load() == 0);
}

TEST_CASE("a replayed series wind and a sampled leader path allocate nothing per step", "[allocation][series]") {
  UavModel<RbfBsmcController<double>> model;
  setAllFeatures(model);  // the physical plant: the series is read at every integrator stage
  QuadrotorState<double> x0;
  x0.position = V3(0, 0, 2);
  auto data = makeUavData(model, x0, 7);
  auto samples = std::make_shared<Series3<double>>();
  std::vector<double> t, path;
  for (int k = 0; k < 2000; ++k) {  // 20 s at 100 Hz, read across its end too (repeat)
    samples->t.push_back(k * 0.01);
    samples->value.push_back(V3(std::sin(k * 0.01), 0.1, -0.2));
    t.push_back(k * 0.013);
    path.insert(path.end(), {std::cos(k * 0.013), std::sin(k * 0.013), 2.0, 0.01 * k});
  }
  Wind<double> wind;
  WindComponent<double> c;
  c.type = WindType::series;
  c.series = samples;
  c.outside = SeriesOutside::repeat;
  c.kind = WindKind::acceleration;
  c.mass = 0.7;
  wind.components = {c};
  c.kind = WindKind::velocity;
  model.air.components.push_back(c);
  SeriesTrajectory<double> sampled;
  sampled.spline = std::make_shared<CubicSpline<double>>(CubicSpline<double>::notAKnot(t, path, 4));
  const LeaderTrajectory<double> leader = sampled;
  g_allocations = 0;
  g_counting = true;
  Eigen::internal::set_is_malloc_allowed(false);
  for (int k = 0; k < 3000; ++k) {
    const double time = k * model.dt;
    step(model, data, followerReference(evaluate(leader, time), V3(1, 0, 0)), wind, time);
  }
  Eigen::internal::set_is_malloc_allowed(true);
  g_counting = false;
  CHECK(g_allocations.load() == 0);
}

TEST_CASE("the downwash field allocates nothing", "[allocation][downwash]") {
  DownwashField<double> f(50);
  for (std::size_t i = 0; i < 50; ++i) {
    f.position[i] = V3(0.1 * static_cast<double>(i % 7), 0.05 * static_cast<double>(i % 3), 0.3 * static_cast<double>(i));
    f.thrust[i] = 7.0;
  }
  const DownwashParams<double> p;
  g_allocations = 0;
  g_counting = true;
  Eigen::internal::set_is_malloc_allowed(false);
  for (int k = 0; k < 100; ++k) {
    f.position[0].z() = 0.01 * k;
    f.compute(p);
  }
  Eigen::internal::set_is_malloc_allowed(true);
  g_counting = false;
  CHECK(g_allocations.load() == 0);
  CHECK(f.force[0].z() < 0);
}

#ifdef FORMATION_HAVE_SIM_CORE
#include <unistd.h>

#include <filesystem>

#include "output.hpp"
#include "simulation.hpp"

// The runner that flies the UAVs of a controller together (plant.downwash): what it allocates
// is set up before the first step, so 3 s of flight cost as many allocations as 1 s.
TEST_CASE("the runner under downwash allocates nothing per step", "[allocation][downwash]") {
  std::vector<formation::sim::Warning> warnings;
  const std::string text = R"(name: stack
duration: 1.0
dt: 0.01
attitude_substeps: 2
settle_time: 0.5
plant: {downwash: true, rotors: {configuration: plus, thrust_coefficient: 8.54858e-06,
        torque_coefficient: 1.367773e-07, max_speed: 838, time_constant: 0.0125}, drag: [0.1, 0.1, 0.15]}
sensors: {position_noise: 0.002, delay: 0.01}
leader: {type: hover, position: [0, 0, 3], yaw: 0}
formation:
  offsets: [[0, 0, 1.5], [0, 0, 0], [0, 0, -1.5]]
  initial_positions: [[0, 0, 4.5], [0, 0, 3], [0, 0, 1.5]]
controllers: [bsmc, rbf_bsmc_robust, mpc]
)";
  formation::sim::Scenario s = formation::sim::loadScenarioFromString(text, "stack.yaml", warnings);
  for (const auto& c : s.controllers) {
    INFO(c);
    long counts[2];
    for (int k = 0; k < 2; ++k) {
      s.duration = k == 0 ? 1.0 : 3.0;
      g_allocations = 0;
      g_counting = true;
      const formation::sim::UavRun run = formation::sim::runUav(s, c, 1, false);
      g_counting = false;
      counts[k] = g_allocations.load();
      CHECK_FALSE(run.diverged());
      CHECK(run.metrics.wake_time > 0);
    }
    CHECK(counts[1] == counts[0]);
  }
}

// The trace writers the per-step loop feeds (formation_sim's streaming outputs): a row of the
// CSV files is formatted, an npy record copied, into buffers reserved up front and written out
// in blocks; neither allocates, across the block flushes too.
TEST_CASE("the trace sinks allocate nothing per sample, csv and npy", "[allocation][npy]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("formation_test_sink_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  formation::sim::Sample s;
  s.state.position = V3(1.0 / 3, -2.5e-17, 12345.678);
  s.error = V3(0.1, 0.2, 0.3);
  s.thrust = 9.81;
  for (auto format : {formation::sim::TraceFormat::csv, formation::sim::TraceFormat::npy}) {
    auto sink = formation::sim::makeTraceSink(dir, 0, "rbf_bsmc", 8, 1, format);
    s.t = 0;
    sink->sample(s);  // the FILE buffers of the first write (malloc, not operator new)
    g_allocations = 0;
    g_counting = true;
    for (int k = 1; k < 30000; ++k) {  // past two 1 MiB flushes of states.csv (~100 bytes a row) and .npy (156)
      s.t = k * 0.01;
      s.state.velocity[0] = std::sqrt(k);
      sink->sample(s);
    }
    g_counting = false;
    CHECK(g_allocations.load() == 0);
    sink->end(formation::sim::UavRun{});
    const auto names = formation::sim::traceFileNames(format);
    CHECK(fs::file_size(dir / (".0." + names[2] + ".part")) > (2u << 20));
  }
  fs::remove_all(dir);
}
#endif

// The network's per-step calls allocate nothing once their storage is sized: a leader link and
// the neighbour links (send, receive, the use counted, the prediction), the coupling law on a
// nearest graph rebuilt from the positions, the spatial grid's build and queries, and closing ranks.
TEST_CASE("the network links, the coupling, the spatial grid and the assignment allocate nothing per step",
          "[allocation][network]") {
  const int n = 12;
  LinkModel leader_link;
  leader_link.rate = 50;
  leader_link.latency = 0.04;
  leader_link.jitter = 0.02;
  leader_link.has_burst = true;
  leader_link.burst = BurstChannel{0.05, 0.3, 0.8};
  LinkModel neighbour_link;
  neighbour_link.rate = 20;
  neighbour_link.latency = 0.02;
  neighbour_link.loss = 0.1;
  neighbour_link.range = 6;
  std::vector<LinkData<LeaderSample<double>>> leader;
  std::vector<LinkData<NeighbourState<double>>> nlinks;  // n x n, [receiver * n + sender]
  for (int i = 0; i < n; ++i) leader.push_back(makeLinkData<LeaderSample<double>>(leader_link, 0.01, linkSeed(3, LinkKind::leader, 0, i)));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      nlinks.push_back(makeLinkData<NeighbourState<double>>(neighbour_link, 0.01, linkSeed(3, LinkKind::neighbour, j, i)));
  std::vector<V3> offsets(n), zero(n, V3::Zero()), positions(n);
  for (int i = 0; i < n; ++i) offsets[i] = V3(2.0 * (i % 4), 2.0 * (i / 4), 0);
  GraphSpec spec;
  spec.kind = GraphKind::nearest;
  spec.nearest = 3;
  spec.by = NearestBy::positions;
  Adjacency graph = makeAdjacency<double>(spec, n, offsets.data());
  CouplingParams<double> coupling;
  coupling.gain = 0.3;
  coupling.velocity_gain = 0.1;
  coupling.max_correction = 0.5;
  SpatialGrid<double> grid(n);
  AssignmentSolver solver(n);
  std::vector<int> slot_of(n);
  std::vector<NeighbourState<double>> state(n);
  const LeaderTrajectory<double> path = HarmonicTrajectory<double>::inspectionPath();
  g_allocations = 0;
  g_counting = true;
  Eigen::internal::set_is_malloc_allowed(false);
  double checksum = 0;
  for (int k = 0; k < 2000; ++k) {
    const double t = k * 0.01;
    const LeaderSample<double> s = evaluate(path, t);
    for (int i = 0; i < n; ++i) {
      state[i].position = s.position + offsets[i] + V3(0.01 * std::sin(t + i), 0, 0);
      state[i].velocity = s.velocity;
      positions[i] = state[i].position;
    }
    grid.build(positions.data(), n, neighbour_link.range);
    for (int i = 0; i < n; ++i) {
      if (sendDue(leader_link, leader[i], t)) send(leader_link, leader[i], t, s, leaderDistance(leader_link, positions[i]));
      receive(leader[i], t);
      if (recordUse(leader[i], t)) checksum += heard(leader[i].rx, t, Prediction::extrapolate).position.x();
      for (int j = 0; j < n; ++j) {
        auto& l = nlinks[i * n + j];
        if (j != i && sendDue(neighbour_link, l, t)) send(neighbour_link, l, t, state[j], (positions[j] - positions[i]).norm());
        receive(l, t);
      }
      grid.forEachNeighbour(i, [&](std::size_t j) { checksum += static_cast<double>(j); });
    }
    buildNearest(graph, positions.data());
    for (int i = 0; i < n; ++i) {
      const auto c = couplingCorrection(coupling, graph, i, state[i], offsets.data(), zero.data(), [&](int j) {
        const auto& l = nlinks[i * n + j];
        return l.rx.valid ? &l.rx.msg : nullptr;
      });
      checksum += c.position.x();
    }
    if (k % 500 == 0) checksum += closeRanks(solver, positions.data(), n, offsets.data(), n, slot_of.data()).total;
  }
  Eigen::internal::set_is_malloc_allowed(true);
  g_counting = false;
  CHECK(g_allocations.load() == 0);
  CHECK(std::isfinite(checksum));
  CHECK(leader[0].counters.received > 0);
  CHECK(nlinks[1].counters.received > 0);
}
