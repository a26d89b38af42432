// Every module is a template over the scalar: the paper's loop in single precision, as an
// embedded flight stack would run it, tracks like the double one.
#include <catch2/catch.hpp>

#include <formation/formation.hpp>

using namespace formation;

namespace {
template <class C> float settledErrorFloat() {
  using V3f = Vec3<float>;
  UavModel<C> model;
  model.vehicle.mass = 1.0f;
  model.vehicle.inertia = V3f(0.01f, 0.01f, 0.02f);
  model.plant.attitude_coupling = AttitudeCoupling::commanded;
  QuadrotorState<float> x0;
  x0.position = V3f(3, 2, 4);
  auto data = makeUavData(model, x0, 1);
  SpiralTrajectory<float> leader;
  leader.yaw_offset = float(M_PI / 2);
  WindComponent<float> gust;
  gust.type = WindType::step;
  gust.amplitude = V3f(4, 5, 3);
  gust.start = 2.0f;
  const Wind<float> wind{{gust}};
  float max_tail = 0;
  for (int k = 0; k < 1000; ++k) {
    const float t = float(k) * model.dt;
    const auto ref = followerReference(leader(t), V3f(2, 0, 0));
    if (t >= 8.0f) max_tail = std::max(max_tail, (data.state.position - ref.translation.position).norm());
    step(model, data, ref, wind, t);
  }
  return max_tail;
}
}  // namespace

TEST_CASE("single precision: RBF-BSMC, BSMC, SMC and MPC instantiate and track", "[float]") {
  const float rbf = settledErrorFloat<RbfBsmcController<float>>();
  const float bsmc = settledErrorFloat<BsmcPositionController<float>>();
  const float smc = settledErrorFloat<SmcPositionController<float>>();
  const float mpc = settledErrorFloat<MpcPositionController<float>>();
  INFO("max |e| over 8-10 s: rbf " << rbf << ", bsmc " << bsmc << ", smc " << smc << ", mpc " << mpc);
  CHECK(rbf < 0.01f);
  // Under D = (4, 5, 3) N on 1 kg: BSMC's offset (D - 2)/10 = (0.2, 0.3, 0.1), |e| = 0.374 m.
  CHECK(bsmc == Approx(0.374f).epsilon(0.05));
  CHECK(smc == Approx(0.374f).epsilon(0.05));
  CHECK(mpc > 0.3f);
}
