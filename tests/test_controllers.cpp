// RBF estimator (eqs. 11-14, Algorithm 1), BSMC position law (eqs. 5-15), attitude loop
// (eqs. 20-29) and its command filter.
#include <catch2/catch.hpp>

#include <formation/attitude_control.hpp>
#include <formation/bsmc_position.hpp>
#include <formation/rbf_bsmc.hpp>
#include <formation/rbf_estimator.hpp>

using namespace formation;
using V3 = Vec3<double>;

namespace {

/// The hand tests' network: 3 neurons (centres -15, 0, 15), b = 10, a = 0.2, eta = 0.2,
/// beta = 0.3, zero initial weights.
RbfParams<double> handRbf() {
  RbfParams<double> p;
  p.neurons = 3;
  p.b = 10;
  p.a = 0.2;
  p.eta = 0.2;
  p.beta = 0.3;
  p.initial_weights = RbfInitialWeights::zero;
  return p;
}

/// eq. 11's hidden layer of handRbf() at (xi, xi_dot), by hand.
Eigen::Vector3d handHiddenLayer(const V3& xi, const V3& xi_dot) {
  Eigen::Vector3d h;
  for (int j = 0; j < 3; ++j) {
    const double c = -15.0 + 15.0 * j;
    h[j] = std::exp(-((xi.array() - c).square().sum() + (xi_dot.array() - c).square().sum()) / 100.0);
  }
  return h;
}

}  // namespace

TEST_CASE("RBF centres are linspace(-r, r, m) on the diagonal", "[rbf]") {
  RbfParams<double> p;
  const auto st = rbfInit<double>(p, 1);
  REQUIRE(st.centers.size() == 50);
  CHECK(st.centers[0] == -15.0);
  CHECK(st.centers[49] == 15.0);
  CHECK(st.centers[1] - st.centers[0] == Approx(30.0 / 49));
  // Uniform initial weights in [0, 1), W2 = W1, reproducible per seed.
  CHECK(st.W1.minCoeff() >= 0.0);
  CHECK(st.W1.maxCoeff() < 1.0);
  CHECK(st.W1 == st.W2);
  CHECK(rbfInit<double>(p, 1).W1 == st.W1);
  CHECK(rbfInit<double>(p, 2).W1 != st.W1);
  p.initial_weights = RbfInitialWeights::zero;
  CHECK(rbfInit<double>(p, 1).W1.isZero());
}

TEST_CASE("RBF hidden layer (eq. 11) at hand-computed values", "[rbf]") {
  RbfParams<double> p;
  p.neurons = 3;  // centres -15, 0, 15
  p.b = 10;
  auto st = rbfInit<double>(p, 1);
  rbfHiddenLayer(p, st, V3(1, 2, 3), V3::Zero());
  CHECK(st.h[1] == Approx(std::exp(-0.14)));
  CHECK(st.h[2] == Approx(std::exp(-11.84)));
  CHECK(st.h[0] == Approx(std::exp(-15.44)));
  // The same values with a compile-time neuron count.
  RbfState<double, 3> fixed = rbfInit<double, 3>(p, 1);
  rbfHiddenLayer(p, fixed, V3(1, 2, 3), V3::Zero());
  CHECK((fixed.h - st.h).norm() < 1e-15);
}

TEST_CASE("RBF update (eq. 14 + momentum) matches Algorithm 1 by hand for two steps", "[rbf]") {
  RbfParams<double> p = handRbf();
  auto st = rbfInit<double>(p, 1);
  const V3 xi(1, 2, 3), xi_dot(0.5, -0.5, 0), s(0.3, -0.1, 0.2);
  const V3 d1 = rbfUpdate(p, st, xi, xi_dot, s);
  // Hand: h from eq. 11, W = 0 + a h s^T + beta (0 - 0).
  const Eigen::Vector3d h = handHiddenLayer(xi, xi_dot);
  const Eigen::Matrix3d W_1 = p.a * h * s.transpose();
  CHECK((st.W1 - W_1).norm() < 1e-15);
  CHECK((d1 - W_1.transpose() * h).norm() < 1e-15);
  // Second step: W = W1 + a (h s^T - eta |s| W1) + beta (W1 - W2), W2 = 0.
  const V3 d2 = rbfUpdate(p, st, xi, xi_dot, s);
  const Eigen::Matrix3d W_2 = W_1 + p.a * (h * s.transpose() - p.eta * s.norm() * W_1) + p.beta * W_1;
  CHECK((st.W1 - W_2).norm() < 1e-15);
  CHECK((st.W2 - W_1).norm() < 1e-15);
  CHECK((d2 - W_2.transpose() * h).norm() < 1e-15);
}

TEST_CASE("RBF per-stage update: three Algorithm 1 updates a step, ode3's weighted estimate", "[rbf]") {
  RbfParams<double> p = handRbf();
  p.update = RbfUpdate::per_stage;
  auto st = rbfInit<double>(p, 1);
  const V3 xi(1, 2, 3), xi_dot(0.5, -0.5, 0), s(0.3, -0.1, 0.2);
  const Eigen::Vector3d h = handHiddenLayer(xi, xi_dot);
  // One step: three stages of W = W1 + a (h s^T - eta |s| W1) + beta (W1 - W2) from W1 = W2 = 0.
  const auto stage = [&](const Eigen::Matrix3d& w1, const Eigen::Matrix3d& w2) -> Eigen::Matrix3d {
    return w1 + p.a * (h * s.transpose() - p.eta * s.norm() * w1) + p.beta * (w1 - w2);
  };
  const Eigen::Matrix3d Z = Eigen::Matrix3d::Zero();
  const Eigen::Matrix3d W_1 = stage(Z, Z), W_2 = stage(W_1, Z), W_3 = stage(W_2, W_1);
  const V3 d = rbfUpdate(p, st, xi, xi_dot, s);
  CHECK((st.W1 - W_3).norm() < 1e-15);
  CHECK((st.W2 - W_2).norm() < 1e-15);
  const V3 expected = (2.0 / 9) * (W_1.transpose() * h) + (1.0 / 3) * (W_2.transpose() * h) +
                      (4.0 / 9) * (W_3.transpose() * h);
  CHECK((d - expected).norm() < 1e-15);
  // The second step continues from the third stage's weights (W1 = W_3, W2 = W_2).
  rbfUpdate(p, st, xi, xi_dot, s);
  const Eigen::Matrix3d W_4 = stage(W_3, W_2), W_5 = stage(W_4, W_3), W_6 = stage(W_5, W_4);
  CHECK((st.W1 - W_6).norm() < 1e-14);
  CHECK((st.W2 - W_5).norm() < 1e-14);
  // per_step from the same start takes one of those stages per step.
  p.update = RbfUpdate::per_step;
  auto once = rbfInit<double>(p, 1);
  rbfUpdate(p, once, xi, xi_dot, s);
  CHECK((once.W1 - W_1).norm() < 1e-15);
  CHECK((st.W1 - once.W1).norm() > 1e-3);
}

TEST_CASE("BSMC position law (eqs. 5-15) at a hand-computed point", "[bsmc]") {
  BsmcPositionGains<double> g;  // lambda 3, gamma 2, c1 2, c2 2
  PositionLoopInput<double> in;
  in.position = V3(1, 0, -0.01);
  const V3 s = bsmcSurface(g, in);
  // e = (1, 0, -0.01), v = -3 e, s = 2 e + 3 e = 5 e.
  CHECK((s - V3(5, 0, -0.05)).norm() < 1e-12);
  const V3 U = bsmcControl(g, in, s, V3(0.5, 0, 0));
  // U = v_dot - gamma e_dot - D_hat - (c1 sg(s) + c2 s), e_dot = 0: x: -0.5 - (2 + 10); z: -(2 (-1) + 2 (-0.05)).
  CHECK(U.x() == Approx(-12.5));
  CHECK(U.y() == Approx(0.0).margin(1e-15));
  CHECK(U.z() == Approx(2.1));
  // With a moving reference and velocity error.
  in.position = V3::Zero();
  in.velocity = V3(1, 0, 0);
  in.reference.velocity = V3(0.5, 0, 0);
  in.reference.acceleration = V3(0, 0, 1);
  const V3 s2 = bsmcSurface(g, in);  // e = 0: s = xi_dot - xi_d_dot = 0.5
  CHECK(s2.x() == Approx(0.5));
  const V3 U2 = bsmcControl(g, in, s2, V3::Zero());
  // v_dot = a_d - lambda e_dot = -1.5; - gamma e_dot = -1; - (2 * 1 + 2 * 0.5) = -3.
  CHECK(U2.x() == Approx(-5.5));
  CHECK(U2.z() == Approx(1.0));
}

TEST_CASE("BSMC controller holds the estimate at zero, RBF-BSMC feeds its estimate", "[bsmc]") {
  PositionLoopInput<double> in;
  in.position = V3(0.2, -0.1, 0.3);
  PositionLoopOutput<double> out_b, out_r;
  BsmcPositionController<double>::State sb;
  BsmcPositionController<double>::update({}, sb, in, out_b);
  CHECK(out_b.D_hat.isZero());
  RbfBsmcParams<double> rp;
  auto sr = RbfBsmcController<double>::init(rp, 3);
  RbfBsmcController<double>::update(rp, sr, in, out_r);
  CHECK(!out_r.D_hat.isZero());
  CHECK((out_r.U - (out_b.U - out_r.D_hat)).norm() < 1e-12);
}

TEST_CASE("attitude loop (eqs. 20-29) at a hand-computed point", "[attitude]") {
  AttitudeGains<double> g;  // lambda 5, gamma 5, c1 2, c2 2
  const V3 inertia(0.01, 0.01, 0.02);
  AttitudeReference<double> ref;
  const V3 tau = bsmcAttitudeTorque(g, inertia, V3(0.1, 0, 0), V3::Zero(), ref);
  // e = 0.1, v = -0.5, s = 0.5 + 0.5 = 1, tau = I (0 - 0 - (2 sg(1) + 2 * 1)) = -0.04.
  CHECK(tau.x() == Approx(-0.04));
  CHECK(tau.y() == Approx(0.0).margin(1e-15));
  // The gyroscopic term is cancelled: rates (0, 2, 3) on target give tau_x = -theta_dot psi_dot (Iy - Iz).
  ref.rate = V3(0, 2, 3);
  const V3 tau2 = bsmcAttitudeTorque(g, inertia, V3::Zero(), V3(0, 2, 3), ref);
  CHECK(tau2.x() == Approx(-2.0 * 3.0 * (0.01 - 0.02)));
  // Yaw error is wrapped: psi = pi - 0.01 against psi_d = -pi + 0.01 is an error of -0.02.
  AttitudeReference<double> ry;
  ry.angle.z() = -M_PI + 0.01;
  const V3 tau3 = bsmcAttitudeTorque(g, inertia, V3(0, 0, M_PI - 0.01), V3::Zero(), ry);
  // e = -0.02, s = 10 e = -0.2 -> tau_z = -Iz (2 sg(-0.2) + 2 (-0.2)) = 0.02 * 2.4.
  CHECK(tau3.z() == Approx(0.02 * 2.4));
}

TEST_CASE("command filter: exact step response, no first-step spike, holds a constant", "[attitude]") {
  const double wn = 50, h = 0.01;
  const auto m = CommandFilterModel<double>::make(wn, h);
  CommandFilterState<double> st;
  double v, r, a;
  commandFilterStep(m, st, 0.3, v, r, a);
  CHECK(v == 0.3);
  CHECK(r == 0.0);
  CHECK(a == 0.0);
  for (int k = 0; k < 10; ++k) commandFilterStep(m, st, 0.3, v, r, a);
  CHECK(v == Approx(0.3).epsilon(1e-14));
  CHECK(std::abs(r) < 1e-12);
  // Step to 1.3: x1(t) = 1.3 - e^{-wn t} (1 + wn t) at the samples.
  for (int k = 0; k < 20; ++k) {
    commandFilterStep(m, st, 1.3, v, r, a);
    const double t = k * h;
    CHECK(v == Approx(1.3 - std::exp(-wn * t) * (1 + wn * t)).epsilon(1e-12));
    CHECK(r == Approx(wn * wn * t * std::exp(-wn * t)).margin(1e-10));
    CHECK(v <= 1.3 + 1e-12);  // critically damped: no overshoot
  }
}
