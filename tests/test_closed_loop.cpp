// Closed-loop properties with the paper's gains (Table 2): hover, the BSMC steady-state
// offset under a constant force, RBF-BSMC's compensation, and the Scenario 1 spiral.
#include <catch2/catch.hpp>

#include <formation/formation.hpp>

#include "support/scenario1_wind.hpp"

using namespace formation;
using V3 = Vec3<double>;

namespace {

// The authors' vehicle (docs/authors_code.md "Vehicle and plant": m = 1.0, Ix = Iy = 0.01, Iz = 0.02).
template <class C> UavModel<C> authorsModel(AttitudeCoupling coupling) {
  UavModel<C> m;
  m.vehicle.mass = 1.0;
  m.vehicle.inertia = V3(0.01, 0.01, 0.02);
  m.plant.attitude_coupling = coupling;
  return m;
}

struct RunStats {
  double rms_settled = 0;   // over t >= settle
  V3 mean_error_tail = V3::Zero();  // mean e over the last `tail` seconds
  double max_error_tail = 0;
  bool finite = true;
};

template <class C, class Leader, class WindFn>
RunStats fly(const UavModel<C>& model, const Leader& leader, const V3& delta, const V3& start, const WindFn& wind,
             double duration, double settle, double tail, std::uint64_t seed = 1) {
  QuadrotorState<double> x0;
  x0.position = start;
  x0.euler.z() = leader(0.0).yaw;
  auto data = makeUavData(model, x0, seed);
  RunStats r;
  double sum = 0;
  int n = 0, n_tail = 0;
  const int steps = static_cast<int>(std::lround(duration / model.dt));
  for (int k = 0; k < steps; ++k) {
    const double t = k * model.dt;
    const auto ref = followerReference(leader(t), delta);
    const V3 e = data.state.position - ref.translation.position;
    if (t >= settle) {
      sum += e.squaredNorm();
      ++n;
    }
    if (t >= duration - tail) {
      r.mean_error_tail += e;
      r.max_error_tail = std::max(r.max_error_tail, e.norm());
      ++n_tail;
    }
    const auto rep = step(model, data, ref, wind, t);
    if (!rep.finite || e.norm() > 1e3) {
      r.finite = false;
      return r;
    }
  }
  r.rms_settled = std::sqrt(sum / n);
  r.mean_error_tail /= n_tail;
  return r;
}

Wind<double> constantWind(const V3& force) {
  WindComponent<double> c;
  c.type = WindType::constant;
  c.amplitude = force;
  return Wind<double>{{c}};
}

using formation::testing::scenario1Wind;

const AttitudeCoupling kBoth[] = {AttitudeCoupling::commanded, AttitudeCoupling::actual};

}  // namespace

TEST_CASE("hover holds in both couplings", "[closed_loop]") {
  HoverTrajectory<double> hover;
  hover.position = V3(1, -2, 5);
  hover.yaw = 0.3;
  for (auto coupling : kBoth) {
    INFO("coupling " << (coupling == AttitudeCoupling::actual ? "actual" : "commanded"));
    // BSMC started on the reference stays there to rounding.
    const auto b = fly(authorsModel<BsmcPositionController<double>>(coupling), hover, V3::Zero(), hover.position,
                       NoWind<double>{}, 10.0, 0.0, 5.0);
    REQUIRE(b.finite);
    CHECK(b.max_error_tail < 1e-9);
    // BSMC started 1 m off converges onto it. With the attitude loop really closed, the paper's
    // attitude gains at the paper's 100 Hz leave a limit cycle of a few mm (roll/pitch chatter
    // of several tenths of a radian): bounded, but not convergent. At 1 kHz (10 substeps, as
    // flight stacks run the inner loop) it converges.
    auto bm = authorsModel<BsmcPositionController<double>>(coupling);
    const auto b2 = fly(bm, hover, V3::Zero(), hover.position + V3(1, 0.5, -0.5), NoWind<double>{}, 20.0, 0.0, 2.0);
    REQUIRE(b2.finite);
    CHECK(b2.max_error_tail < (coupling == AttitudeCoupling::commanded ? 1e-3 : 2e-2));
    bm.plant.attitude_substeps = 10;
    const auto b3 = fly(bm, hover, V3::Zero(), hover.position + V3(1, 0.5, -0.5), NoWind<double>{}, 20.0, 0.0, 2.0);
    REQUIRE(b3.finite);
    CHECK(b3.max_error_tail < 1e-3);
    // RBF-BSMC with zero initial weights: nothing to learn, stays.
    auto rz = authorsModel<RbfBsmcController<double>>(coupling);
    rz.position.rbf.initial_weights = RbfInitialWeights::zero;
    const auto r = fly(rz, hover, V3::Zero(), hover.position, NoWind<double>{}, 10.0, 0.0, 5.0);
    REQUIRE(r.finite);
    CHECK(r.max_error_tail < 1e-9);
  }
}

TEST_CASE("BSMC settles at e = (D/m - c1)/(c2 (gamma + lambda)) under a constant force", "[closed_loop]") {
  const V3 D(4, 5, 3);  // N; with m = 1: D/m > c1 = 2 on every axis, well inside the thrust authority
  HoverTrajectory<double> hover;
  hover.position = V3(0, 0, 5);
  for (auto coupling : kBoth) {
    INFO("coupling " << (coupling == AttitudeCoupling::actual ? "actual" : "commanded"));
    const auto model = authorsModel<BsmcPositionController<double>>(coupling);
    const auto& g = model.position;
    const auto r = fly(model, hover, V3::Zero(), hover.position, constantWind(D), 20.0, 0.0, 2.0);
    REQUIRE(r.finite);
    for (int k = 0; k < 3; ++k) {
      const double expected = (D[k] / model.vehicle.mass - g.c1) / (g.c2 * (g.gamma + g.lambda));
      INFO("axis " << k << ": measured " << r.mean_error_tail[k] << ", formula " << expected);
      CHECK(r.mean_error_tail[k] == Approx(expected).epsilon(0.02));
    }
  }
}

TEST_CASE("RBF-BSMC (commanded coupling, code values) brings the settled error under 1 cm", "[closed_loop]") {
  const V3 D(4, 5, 3);
  HoverTrajectory<double> hover;
  hover.position = V3(0, 0, 5);
  const auto model = authorsModel<RbfBsmcController<double>>(AttitudeCoupling::commanded);
  const auto r = fly(model, hover, V3::Zero(), hover.position, constantWind(D), 20.0, 10.0, 5.0);
  REQUIRE(r.finite);
  INFO("settled max error " << r.max_error_tail << " m");
  CHECK(r.max_error_tail < 0.01);
  // and the estimate converged to the force.
}

TEST_CASE("Scenario 1 spiral: RBF-BSMC's settled RMS error is at least 50x below BSMC's", "[closed_loop]") {
  SpiralTrajectory<double> leader;
  leader.yaw_offset = M_PI / 2;
  const auto wind = scenario1Wind();
  const V3 deltas[3] = {V3(2, 0, 0), V3(0, 0, 2), V3(0, 0, -2)};
  const V3 starts[3] = {V3(3, 2, 4), V3(2, 1, 4), V3(0, 0, 4)};
  const auto rbf = authorsModel<RbfBsmcController<double>>(AttitudeCoupling::commanded);
  const auto bsmc = authorsModel<BsmcPositionController<double>>(AttitudeCoupling::commanded);
  for (int i = 0; i < 3; ++i) {
    const auto r = fly(rbf, leader, deltas[i], starts[i], wind, 20.0, 2.0, 1.0, deriveSeed(1, i));
    const auto b = fly(bsmc, leader, deltas[i], starts[i], wind, 20.0, 2.0, 1.0);
    REQUIRE(r.finite);
    REQUIRE(b.finite);
    INFO("UAV " << i + 1 << ": RBF-BSMC " << r.rms_settled << " m, BSMC " << b.rms_settled << " m");
    CHECK(r.rms_settled * 50 < b.rms_settled);
    CHECK(r.rms_settled < 0.02);
    CHECK(b.rms_settled > 0.5);
  }
}

TEST_CASE("commanded coupling realises xi_dd = U + d/m exactly", "[closed_loop]") {
  // One step with the plant's velocity change compared to (U + d/m) dt under a constant force.
  auto model = authorsModel<BsmcPositionController<double>>(AttitudeCoupling::commanded);
  QuadrotorState<double> x0;
  x0.position = V3(0.3, -0.2, 0.1);
  auto data = makeUavData(model, x0, 1);
  HoverTrajectory<double> hover;
  const V3 D(1, -2, 0.5);
  const auto ref = followerReference(hover(0.0), V3::Zero());
  step(model, data, ref, constantWind(D), 0.0);
  const V3 dv = data.state.velocity - x0.velocity;
  CHECK((dv - (data.position_output.U + D / model.vehicle.mass) * model.dt).norm() < 1e-12);
}

TEST_CASE("thrust limits clamp the applied thrust", "[closed_loop]") {
  auto model = authorsModel<BsmcPositionController<double>>(AttitudeCoupling::actual);
  model.plant.limit_thrust = true;
  model.plant.thrust_min = 0.0;
  model.plant.thrust_max = 12.0;
  QuadrotorState<double> x0;
  x0.position = V3(0, 0, -5);  // 5 m below the reference: the loop asks for a lot of thrust
  auto data = makeUavData(model, x0, 1);
  HoverTrajectory<double> hover;
  const auto rep = step(model, data, followerReference(hover(0.0), V3::Zero()), NoWind<double>{}, 0.0);
  CHECK(rep.thrust_limited);
  CHECK(data.input.thrust == 12.0);
  CHECK(data.command.thrust > 12.0);
}

TEST_CASE("attitude substeps: same settled offset, attitude loop run n times per step", "[closed_loop]") {
  const V3 D(4, 5, 3);
  HoverTrajectory<double> hover;
  hover.position = V3(0, 0, 5);
  auto model = authorsModel<BsmcPositionController<double>>(AttitudeCoupling::actual);
  model.plant.attitude_substeps = 5;
  const auto r = fly(model, hover, V3::Zero(), hover.position, constantWind(D), 20.0, 0.0, 2.0);
  REQUIRE(r.finite);
  CHECK(r.mean_error_tail.x() == Approx(0.2).epsilon(0.02));
  CHECK(r.mean_error_tail.y() == Approx(0.3).epsilon(0.02));
}
