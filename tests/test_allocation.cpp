// The per-step loop allocates nothing: neither operator new (std containers) nor Eigen's
// malloc (checked with EIGEN_RUNTIME_NO_MALLOC, defined for the test program).
#include <catch2/catch.hpp>

#include <atomic>
#include <cstdlib>
#include <new>

#include <formation/formation.hpp>

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace formation;
using V3 = Vec3<double>;

namespace {
template <class C> long allocationsIn1000Steps(AttitudeCoupling coupling, bool robust = false) {
  UavModel<C> model;
  model.plant.attitude_coupling = coupling;
  model.plant.attitude_substeps = 2;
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
    CHECK(allocationsIn1000Steps<RbfBsmcRobustController<double>>(coupling, true) == 0);
    CHECK(allocationsIn1000Steps<BsmcDobController<double>>(coupling, true) == 0);
    CHECK(allocationsIn1000Steps<SmcPositionController<double>>(coupling, true) == 0);
  }
}

TEST_CASE("the allocation counter does count", "[allocation]") {
  g_allocations = 0;
  g_counting = true;
  auto* p = new std::vector<int>(10);
  g_counting = false;
  delete p;
  CHECK(g_allocations.load() >= 2);
}
