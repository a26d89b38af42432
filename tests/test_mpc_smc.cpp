// Tests of the baseline position loops: SMC (smc_position.hpp) and MPC (mpc_position.hpp).
#include <catch2/catch.hpp>

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <type_traits>

#include "formation/mpc_position.hpp"
#include "formation/position_loop.hpp"
#include "formation/smc_position.hpp"
#if __has_include("formation/bsmc_position.hpp")
#include "formation/bsmc_position.hpp"
#endif

using formation::ControlStatus;
using formation::PositionLoopInput;
using formation::PositionLoopOutput;
using Smc = formation::SmcPositionController<double>;
using Mpc = formation::MpcPositionController<double>;
using V3 = formation::Vec3<double>;

namespace {

// The position-loop concept of position_loop.hpp, checked at compile time.
template <class C> constexpr bool satisfiesConcept() {
  using S = typename C::Scalar;
  static_assert(std::is_same<decltype(C::init(std::declval<const typename C::Params&>(),
                                              std::uint64_t{0})),
                             typename C::State>::value,
                "init(Params, seed) -> State");
  static_assert(std::is_same<decltype(C::update(std::declval<const typename C::Params&>(),
                                                std::declval<typename C::State&>(),
                                                std::declval<const PositionLoopInput<S>&>(),
                                                std::declval<PositionLoopOutput<S>&>())),
                             void>::value,
                "update(Params, State&, Input, Output&)");
  static_assert(!C::has_estimator, "baselines have no estimator");
  return true;
}
static_assert(satisfiesConcept<Smc>(), "");
static_assert(satisfiesConcept<Mpc>(), "");

// The ideal translational plant xi_dd = U + D with U and D held over the step: exact ZOH.
struct DoubleIntegrator {
  V3 p = V3::Zero(), v = V3::Zero();
  void step(const V3& U, const V3& D, double dt) {
    const V3 a = U + D;
    p += v * dt + 0.5 * a * dt * dt;
    v += a * dt;
  }
};

PositionLoopInput<double> makeInput(double t, double dt, const DoubleIntegrator& x, const V3& rp,
                                    const V3& rv, const V3& ra) {
  PositionLoopInput<double> in;
  in.t = t;
  in.dt = dt;
  in.position = x.p;
  in.velocity = x.v;
  in.reference.position = rp;
  in.reference.velocity = rv;
  in.reference.acceleration = ra;
  return in;
}

// The paper's BSMC position law (eqs. 6-10) with D_hat = 0, written out independently.
V3 bsmcLaw(const PositionLoopInput<double>& in, double lambda, double gamma, double c1, double c2,
           double eps) {
  const V3 e = in.position - in.reference.position;
  const V3 e_dot = in.velocity - in.reference.velocity;
  const V3 v = in.reference.velocity - lambda * e;
  const V3 v_dot = in.reference.acceleration - lambda * e_dot;
  const V3 s = gamma * e + in.velocity - v;
  return v_dot - gamma * (in.velocity - in.reference.velocity) -
         (c1 * formation::sg(s, eps) + c2 * s);
}

// The MPC's per-axis cost, computed by forward simulation (independent of the condensed QP):
// J = sum_{k=1}^{N-1} e_k' Q e_k + e_N' P e_N + r sum_k (u_k - a_d)^2, reference extrapolated with
// constant acceleration.
double mpcCost(const Mpc::Params& prm, const Mpc::State& st, const Eigen::VectorXd& u, double p0,
               double v0, double rp, double rv, double ra) {
  const int N = prm.horizon;
  const double h = prm.prediction_dt;
  double p = p0, v = v0, J = 0;
  for (int k = 0; k < N; ++k) {
    p += v * h + 0.5 * u(k) * h * h;
    v += u(k) * h;
    J += prm.r_input * (u(k) - ra) * (u(k) - ra);
    const double t = (k + 1) * h;
    Eigen::Vector2d e(p - (rp + rv * t + 0.5 * ra * t * t), v - (rv + ra * t));
    J += (k + 1 < N) ? e.dot(st.Q * e) : e.dot(st.P * e);
  }
  return J;
}

}  // namespace

// ------------------------------------------------------------------------------------------------
// SMC
// ------------------------------------------------------------------------------------------------

TEST_CASE("SMC law at a hand-computed point", "[smc]") {
  const Smc::Params prm;  // lambda 2, k_p 5, k_s 2, epsilon 0.05
  REQUIRE(prm.lambda == 2.0);
  REQUIRE(prm.k_p == 5.0);
  REQUIRE(prm.k_s == 2.0);
  REQUIRE(prm.epsilon == 0.05);
  Smc::State st = Smc::init(prm, 1);
  PositionLoopInput<double> in;
  in.position = V3(1.0, 0.0, -0.01);
  in.velocity = V3(0.5, 0.2, 0.0);
  in.reference.position = V3(0.5, 0.0, 0.0);
  in.reference.velocity = V3(0.0, 1.0, 0.0);
  in.reference.acceleration = V3(0.1, -0.2, 0.3);
  PositionLoopOutput<double> out;
  out.iterations = 7;
  out.D_hat = V3::Ones();
  Smc::update(prm, st, in, out);
  // x: e = 0.5, e_dot = 0.5, s = 1.5 (sg = 1):     U = 0.1 - 1.0 - 2 - 7.5 = -10.4
  // y: e = 0, e_dot = -0.8, s = -0.8 (sg = -1):    U = -0.2 + 1.6 + 2 + 4 = 7.4
  // z: e = -0.01, e_dot = 0, s = -0.02 (sg = -0.4): U = 0.3 + 0.8 + 0.1 = 1.2
  CHECK(out.U.x() == Approx(-10.4).epsilon(1e-14));
  CHECK(out.U.y() == Approx(7.4).epsilon(1e-14));
  CHECK(out.U.z() == Approx(1.2).epsilon(1e-14));
  CHECK(out.s.x() == Approx(1.5));
  CHECK(out.s.y() == Approx(-0.8));
  CHECK(out.s.z() == Approx(-0.02));
  CHECK(out.D_hat.isZero(0));
  CHECK(out.iterations == 0);
  CHECK(out.status == ControlStatus::ok);
  CHECK(std::string(Smc::name) == "smc");
}

TEST_CASE("SMC with lambda = lambda+gamma and k_p = c2 and k_s = c1 is the BSMC law without estimator",
          "[smc]") {
  // The equivalence that made the defaults take the other pole assignment (smc_position.hpp).
  Smc::Params prm;
  prm.lambda = 5;
  prm.k_p = 2;
  prm.k_s = 2;
  Smc::State st = Smc::init(prm, 0);
  std::mt19937 rng(1u);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int k = 0; k < 100; ++k) {
    PositionLoopInput<double> in;
    const double scale = (k % 2) ? 0.01 : 1.0;  // half of the points inside the boundary layer
    for (int i = 0; i < 3; ++i) {
      in.position(i) = scale * n01(rng);
      in.velocity(i) = scale * n01(rng);
      in.reference.position(i) = scale * n01(rng);
      in.reference.velocity(i) = scale * n01(rng);
      in.reference.acceleration(i) = n01(rng);
    }
    PositionLoopOutput<double> out;
    Smc::update(prm, st, in, out);
    const V3 expected = bsmcLaw(in, 3, 2, 2, 2, 0.05);
    CHECK((out.U - expected).cwiseAbs().maxCoeff() <= 1e-12);
  }
#if __has_include("formation/bsmc_position.hpp")
  // ... and to the project's BSMC controller itself.
  {
    using Bsmc = formation::BsmcPositionController<double>;
    const Bsmc::Params bsmc;  // the paper's gains
    Bsmc::State bs = Bsmc::init(bsmc, 0);
    for (int k = 0; k < 50; ++k) {
      PositionLoopInput<double> in;
      const double scale = (k % 2) ? 0.01 : 1.0;
      for (int i = 0; i < 3; ++i) {
        in.position(i) = scale * n01(rng);
        in.velocity(i) = scale * n01(rng);
        in.reference.position(i) = scale * n01(rng);
        in.reference.velocity(i) = scale * n01(rng);
        in.reference.acceleration(i) = n01(rng);
      }
      PositionLoopOutput<double> a, b;
      Smc::update(prm, st, in, a);
      Bsmc::update(bsmc, bs, in, b);
      CHECK((a.U - b.U).cwiseAbs().maxCoeff() <= 1e-12);
      CHECK((a.s - b.s).cwiseAbs().maxCoeff() <= 1e-12);
    }
  }
#endif
  // ... whereas the defaults (lambda 2, k_p 5) differ from it.
  PositionLoopInput<double> in;
  in.position = V3(0.3, -0.2, 0.1);
  in.velocity = V3(0.1, 0.4, -0.3);
  PositionLoopOutput<double> out;
  Smc::update(Smc::Params(), st, in, out);
  CHECK((out.U - bsmcLaw(in, 3, 2, 2, 2, 0.05)).norm() > 0.1);
}

TEST_CASE("SMC closed loop on the ideal double integrator", "[smc]") {
  const Smc::Params prm;
  const double dt = 0.01;

  SECTION("converges to a hover reference") {
    Smc::State st = Smc::init(prm, 0);
    DoubleIntegrator x;
    x.p = V3(0.0, 0.0, 0.0);
    x.v = V3(1.0, -0.5, 0.0);
    const V3 target(1.0, -2.0, 3.0);
    PositionLoopOutput<double> out;
    double max_err_late = 0;
    for (int k = 0; k < 1500; ++k) {
      const auto in = makeInput(k * dt, dt, x, target, V3::Zero(), V3::Zero());
      Smc::update(prm, st, in, out);
      REQUIRE(out.U.allFinite());
      x.step(out.U, V3::Zero(), dt);
      if (k * dt >= 10.0) max_err_late = std::max(max_err_late, (x.p - target).norm());
    }
    CHECK(max_err_late < 1e-4);
    CHECK((x.p - target).norm() < 1e-6);
    CHECK(x.v.norm() < 1e-6);
  }

  SECTION("settles at e = (D - k_s)/(k_p lambda) under a constant disturbance D > k_s") {
    Smc::State st = Smc::init(prm, 0);
    DoubleIntegrator x;
    const V3 target(2.0, 1.0, 5.0);
    x.p = target;
    // Per axis D > k_s + k_p epsilon = 2.25 (or < -2.25): outside the boundary layer.
    const V3 D(5.0, -8.0, 3.0);
    PositionLoopOutput<double> out;
    for (int k = 0; k < 3000; ++k) {
      const auto in = makeInput(k * dt, dt, x, target, V3::Zero(), V3::Zero());
      Smc::update(prm, st, in, out);
      x.step(out.U, D, dt);
    }
    const V3 e = x.p - target;
    for (int i = 0; i < 3; ++i) {
      const double expected = (D(i) - prm.k_s * (D(i) > 0 ? 1 : -1)) / (prm.k_p * prm.lambda);
      INFO("axis " << i << ": e = " << e(i) << ", expected " << expected);
      CHECK(e(i) == Approx(expected).epsilon(0.02));
    }
    // 0.3, -0.6 and 0.1 m for these values: far from zero, so the 2% check is meaningful.
    CHECK(e(0) == Approx(0.3).epsilon(0.02));
    CHECK(e(1) == Approx(-0.6).epsilon(0.02));
    CHECK(e(2) == Approx(0.1).epsilon(0.02));
  }

  SECTION("inside the boundary layer: e = D / (lambda (k_p + k_s / epsilon))") {
    Smc::State st = Smc::init(prm, 0);
    DoubleIntegrator x;
    const V3 D(1.0, -2.0, 0.5);  // |D| <= k_s + k_p epsilon
    PositionLoopOutput<double> out;
    for (int k = 0; k < 2000; ++k) {
      Smc::update(prm, st, makeInput(k * dt, dt, x, V3::Zero(), V3::Zero(), V3::Zero()), out);
      x.step(out.U, D, dt);
    }
    for (int i = 0; i < 3; ++i)
      CHECK(x.p(i) == Approx(D(i) / (prm.lambda * (prm.k_p + prm.k_s / prm.epsilon))).epsilon(0.02));
  }
}

// ------------------------------------------------------------------------------------------------
// MPC
// ------------------------------------------------------------------------------------------------

TEST_CASE("MPC init: the condensed QP and the default weights", "[mpc]") {
  const Mpc::Params prm;
  const Mpc::State st = Mpc::init(prm, 0);
  CHECK(std::string(Mpc::name) == "mpc");
  REQUIRE(st.H.rows() == prm.horizon);
  REQUIRE(st.H.cols() == prm.horizon);
  CHECK((st.H - st.H.transpose()).cwiseAbs().maxCoeff() == 0.0);
  CHECK(st.H.llt().info() == Eigen::Success);
  // The terminal weight solves the Riccati equation.
  const Eigen::Matrix2d& P = st.P;
  const Eigen::Vector2d PB = P * st.B;
  const Eigen::Matrix2d res = st.Q + st.A.transpose() * P * st.A -
                              (st.A.transpose() * PB) * (PB.transpose() * st.A) /
                                  (prm.r_input + st.B.dot(PB)) -
                              P;
  CHECK(res.cwiseAbs().maxCoeff() <= 1e-9 * P.cwiseAbs().maxCoeff());
  // The documented property of the defaults: the unconstrained law is a_d - 10 e - 7 e_dot,
  // the linear part of BSMC with the paper's gains (poles -2, -5).
  CHECK(st.k_position == Approx(10.0).epsilon(1e-9));
  CHECK(st.k_velocity == Approx(7.0).epsilon(1e-9));
  // The default bounds: 35 deg of tilt at hover thrust, thrust between 0.2 and 2 times the weight.
  CHECK(prm.u_max.x() == Approx(9.81 * std::tan(35.0 * M_PI / 180.0)));
  CHECK(prm.u_min.y() == Approx(-6.869).margin(1e-3));
  CHECK(prm.u_min.z() == Approx(-0.8 * 9.81));
  CHECK(prm.u_max.z() == Approx(9.81));
}

TEST_CASE("MPC rejects invalid parameters", "[mpc]") {
  auto throwsWith = [](auto modify) {
    Mpc::Params p;
    modify(p);
    CHECK_THROWS_AS(Mpc::init(p, 0), std::invalid_argument);
  };
  throwsWith([](Mpc::Params& p) { p.horizon = 0; });
  throwsWith([](Mpc::Params& p) { p.prediction_dt = 0; });
  throwsWith([](Mpc::Params& p) { p.prediction_dt = std::numeric_limits<double>::quiet_NaN(); });
  throwsWith([](Mpc::Params& p) { p.q_position = -1; });
  throwsWith([](Mpc::Params& p) { p.q_velocity = -1; });
  throwsWith([](Mpc::Params& p) { p.r_input = 0; });
  throwsWith([](Mpc::Params& p) { p.terminal_weight = -0.5; });
  throwsWith([](Mpc::Params& p) { p.u_min.z() = 20; });
  throwsWith([](Mpc::Params& p) { p.u_max.x() = std::numeric_limits<double>::quiet_NaN(); });
  throwsWith([](Mpc::Params& p) { p.max_iterations = -1; });
  throwsWith([](Mpc::Params& p) { p.tolerance = 0; });
  Mpc::Params ok;
  ok.u_min = V3::Constant(-std::numeric_limits<double>::infinity());
  ok.u_max = V3::Constant(std::numeric_limits<double>::infinity());
  CHECK_NOTHROW(Mpc::init(ok, 0));
}

TEST_CASE("MPC solution is optimal for the cost computed by simulation", "[mpc]") {
  Mpc::Params prm;
  prm.horizon = 15;
  Mpc::State st = Mpc::init(prm, 0);
  // A large error, so that several inputs of the plan sit on their bounds.
  DoubleIntegrator x;
  x.p = V3(6.0, -4.0, 3.0);
  x.v = V3(0.0, 2.0, -1.0);
  const V3 rp(0.0, 0.0, 1.0), rv(1.0, 0.5, 0.0), ra(0.2, 0.0, -0.1);
  PositionLoopOutput<double> out;
  Mpc::update(prm, st, makeInput(0.0, 0.01, x, rp, rv, ra), out);
  REQUIRE(out.status == ControlStatus::ok);

  std::mt19937 rng(4u);
  std::normal_distribution<double> n01(0.0, 1.0);
  int active_total = 0;
  for (int a = 0; a < 3; ++a) {
    const Eigen::VectorXd& u = st.plan[a];
    const double lo = prm.u_min(a), hi = prm.u_max(a);
    const auto J = [&](const Eigen::VectorXd& w) {
      return mpcCost(prm, st, w, x.p(a), x.v(a), rp(a), rv(a), ra(a));
    };
    CHECK(out.U(a) == u(0));
    // The condensed QP is the simulated cost: 1/2 u'Hu + g'u - J/2 is the same for any u.
    const Eigen::VectorXd u2 = Eigen::VectorXd::Constant(prm.horizon, 0.3);
    const double c1 = 0.5 * u.dot(st.H * u) + st.gradient[a].dot(u) - 0.5 * J(u);
    const double c2 = 0.5 * u2.dot(st.H * u2) + st.gradient[a].dot(u2) - 0.5 * J(u2);
    CHECK(c1 == Approx(c2).epsilon(1e-10).margin(1e-8));
    // KKT from the outside: central differences of the (quadratic) simulated cost.
    const double J0 = J(u);
    for (int k = 0; k < prm.horizon; ++k) {
      REQUIRE(u(k) >= lo);
      REQUIRE(u(k) <= hi);
      Eigen::VectorXd up = u, um = u;
      up(k) += 1e-3;
      um(k) -= 1e-3;
      const double grad = 0.5 * (J(up) - J(um)) / 2e-3;  // gradient of J/2, the QP objective
      INFO("axis " << a << ", k = " << k << ", u = " << u(k) << ", grad = " << grad);
      if (u(k) == lo) {
        CHECK(grad >= -1e-6);
        ++active_total;
      } else if (u(k) == hi) {
        CHECK(grad <= 1e-6);
        ++active_total;
      } else {
        CHECK(std::abs(grad) <= 1e-6);
      }
    }
    // And no feasible perturbation does better.
    for (int trial = 0; trial < 200; ++trial) {
      Eigen::VectorXd w = u;
      for (int k = 0; k < prm.horizon; ++k)
        w(k) = std::min(std::max(w(k) + 0.2 * n01(rng), lo), hi);
      CHECK(J(w) >= J0 - 1e-9 * (1 + J0));
    }
  }
  CHECK(active_total >= 3);  // the bounds matter in this test
}

TEST_CASE("MPC without active bounds tracks a constant-velocity reference exactly", "[mpc]") {
  Mpc::Params prm;
  prm.horizon = 40;
  prm.u_min = V3::Constant(-1e3);
  prm.u_max = V3::Constant(1e3);
  Mpc::State st = Mpc::init(prm, 0);
  const double dt = 0.01;
  DoubleIntegrator x;
  x.p = V3(1.0, -1.0, 0.5);
  const V3 r0(0.0, 0.0, 2.0), rv(1.0, -0.5, 0.25);
  PositionLoopOutput<double> out;
  double max_law_error = 0;
  for (int k = 0; k <= 1000; ++k) {
    const double t = k * dt;
    const auto in = makeInput(t, dt, x, r0 + rv * t, rv, V3::Zero());
    Mpc::update(prm, st, in, out);
    REQUIRE(out.status == ControlStatus::ok);
    // Unconstrained: the first input is the LQR law a_d - k_p e - k_v e_dot.
    const V3 law = -st.k_position * (x.p - in.reference.position) - st.k_velocity * (x.v - rv);
    max_law_error = std::max(max_law_error, (out.U - law).cwiseAbs().maxCoeff());
    x.step(out.U, V3::Zero(), dt);
  }
  const double t_end = 1001 * dt;
  CHECK(max_law_error <= 1e-8);
  CHECK((x.p - (r0 + rv * t_end)).norm() < 1e-6);
  CHECK((x.v - rv).norm() < 1e-6);
}

TEST_CASE("MPC closed loop respects the input bounds while saturated", "[mpc]") {
  const Mpc::Params prm;  // default bounds
  const double dt = 0.01;
  Mpc::State st = Mpc::init(prm, 0);
  DoubleIntegrator x;
  x.p = V3(-25.0, 18.0, -12.0);  // a large initial error: saturates for seconds
  const V3 target(0.0, 0.0, 5.0);
  PositionLoopOutput<double> out;
  int saturated_steps = 0, total_iterations = 0;
  bool all_ok = true, within = true;
  for (int k = 0; k < 2000; ++k) {
    Mpc::update(prm, st, makeInput(k * dt, dt, x, target, V3::Zero(), V3::Zero()), out);
    all_ok = all_ok && out.status == ControlStatus::ok;
    for (int i = 0; i < 3; ++i) within = within && out.U(i) >= prm.u_min(i) && out.U(i) <= prm.u_max(i);
    if ((out.U.array() == prm.u_min.array()).any() || (out.U.array() == prm.u_max.array()).any())
      ++saturated_steps;
    total_iterations += out.iterations;
    x.step(out.U, V3::Zero(), dt);
  }
  CHECK(all_ok);
  CHECK(within);
  CHECK(saturated_steps > 100);
  CHECK(total_iterations > 0);
  CHECK((x.p - target).norm() < 1e-3);  // and it still gets there
}

TEST_CASE("MPC warm start reduces the QP iterations", "[mpc]") {
  const double dt = 0.01;
  struct Count {
    long total = 0, constrained = 0;  // all steps; steps where some bound is active
    int constrained_steps = 0;
  };
  auto run = [&](bool warm) {
    Mpc::Params prm;
    prm.warm_start = warm;
    Mpc::State st = Mpc::init(prm, 0);
    DoubleIntegrator x;
    x.p = V3(8.0, -6.0, 2.0);
    PositionLoopOutput<double> out;
    Count c;
    for (int k = 0; k < 800; ++k) {
      const double t = k * dt;
      // A moving reference: a circle of radius 3 m, period 10 s, climbing.
      const double w = 2 * M_PI / 10;
      const V3 rp(3 * std::cos(w * t), 3 * std::sin(w * t), 1 + 0.2 * t);
      const V3 rv(-3 * w * std::sin(w * t), 3 * w * std::cos(w * t), 0.2);
      const V3 ra(-3 * w * w * std::cos(w * t), -3 * w * w * std::sin(w * t), 0);
      Mpc::update(prm, st, makeInput(t, dt, x, rp, rv, ra), out);
      REQUIRE(out.status == ControlStatus::ok);
      c.total += out.iterations;
      bool constrained = false;
      for (int a = 0; a < 3; ++a)
        constrained = constrained || st.qp_info[a].active_lower + st.qp_info[a].active_upper > 0;
      if (constrained) {
        c.constrained += out.iterations;
        ++c.constrained_steps;
      }
      x.step(out.U, V3::Zero(), dt);
    }
    return c;
  };
  const Count warm = run(true), cold = run(false);
  INFO("iterations over 800 steps: warm " << warm.total << ", cold " << cold.total
       << "; in the " << warm.constrained_steps << " steps with active bounds: warm "
       << warm.constrained << ", cold " << cold.constrained);
  // Both runs follow the same trajectory (the QPs are solved to the same tolerance).
  REQUIRE(warm.constrained_steps == cold.constrained_steps);
  REQUIRE(warm.constrained_steps > 50);
  CHECK(warm.total < cold.total);
  // Without active bounds one Newton step is exact from any start (1 iteration per axis either
  // way); where bounds are active the shifted plan already holds most of the active set.
  CHECK(4 * warm.constrained < 3 * cold.constrained);
}

TEST_CASE("MPC warm start is the previous plan shifted by one control step", "[mpc]") {
  Mpc::Params prm;
  prm.horizon = 12;
  Mpc::State st = Mpc::init(prm, 0);
  DoubleIntegrator x;
  x.p = V3(9.0, -7.0, 4.0);
  PositionLoopOutput<double> out;
  const double h = prm.prediction_dt;
  Mpc::update(prm, st, makeInput(0, h, x, V3::Zero(), V3::Zero(), V3::Zero()), out);
  const std::array<Eigen::VectorXd, 3> previous = st.plan;
  for (int a = 0; a < 3; ++a) REQUIRE(previous[a].maxCoeff() - previous[a].minCoeff() > 0.1);

  // With no iterations allowed the QP returns its (projected) warm start: the shifted plan.
  st.qp.settings.max_iterations = 0;
  Mpc::update(prm, st, makeInput(h, h, x, V3::Zero(), V3::Zero(), V3::Zero()), out);
  for (int a = 0; a < 3; ++a) {
    const Eigen::VectorXd& u = st.plan[a];
    const int N = prm.horizon;
    for (int k = 0; k + 1 < N; ++k) CHECK(u(k) == previous[a](k + 1));  // dt == h: shift by one
    CHECK(u(N - 1) == previous[a](N - 1));                               // the last input held
  }
  // A quarter of a prediction step: linear interpolation.
  const std::array<Eigen::VectorXd, 3> before = st.plan;
  Mpc::update(prm, st, makeInput(2 * h, 0.25 * h, x, V3::Zero(), V3::Zero(), V3::Zero()), out);
  for (int a = 0; a < 3; ++a)
    for (int k = 0; k + 1 < prm.horizon; ++k)
      CHECK(st.plan[a](k) == Approx(0.75 * before[a](k) + 0.25 * before[a](k + 1)).margin(1e-12));
}

TEST_CASE("MPC update does not allocate on the heap", "[mpc][no_malloc]") {
  const Mpc::Params prm;
  Mpc::State st = Mpc::init(prm, 0);
  const double dt = 0.01;
  DoubleIntegrator x;
  x.p = V3(10.0, -3.0, 1.0);
  PositionLoopOutput<double> out;
  PositionLoopInput<double> in = makeInput(0, dt, x, V3::Zero(), V3::Zero(), V3::Zero());
  bool all_ok = true;
  Eigen::internal::set_is_malloc_allowed(false);
  for (int k = 0; k < 300; ++k) {
    in.t = k * dt;
    in.position = x.p;
    in.velocity = x.v;
    Mpc::update(prm, st, in, out);
    all_ok = all_ok && out.status == ControlStatus::ok;
    x.step(out.U, V3::Zero(), dt);
  }
  // The failure path too: a NaN state makes the QP data invalid.
  in.position.x() = std::numeric_limits<double>::quiet_NaN();
  Mpc::update(prm, st, in, out);
  Eigen::internal::set_is_malloc_allowed(true);
  CHECK(all_ok);
  CHECK(out.status == ControlStatus::solver_failed);
#ifdef NDEBUG
  WARN("NDEBUG is defined: Eigen's runtime no-malloc check (an eigen_assert) is compiled out; "
       "build the tests without NDEBUG for this test to be able to fail");
#endif
}

TEST_CASE("MPC reports solver status and keeps U within the bounds on failure", "[mpc]") {
  const double dt = 0.01;
  DoubleIntegrator x;
  x.p = V3(-25.0, 18.0, -12.0);
  const auto in = makeInput(0, dt, x, V3::Zero(), V3::Zero(), V3::Zero());

  SECTION("iteration cap: the best (feasible) iterate") {
    Mpc::Params prm;
    prm.max_iterations = 1;
    Mpc::State st = Mpc::init(prm, 0);
    PositionLoopOutput<double> out;
    Mpc::update(prm, st, in, out);
    CHECK(out.status == ControlStatus::solver_max_iterations);
    CHECK(out.iterations == 3);
    for (int i = 0; i < 3; ++i) {
      CHECK(out.U(i) >= prm.u_min(i));
      CHECK(out.U(i) <= prm.u_max(i));
    }
  }
  SECTION("invalid data: the clamped unconstrained law") {
    const Mpc::Params prm;
    Mpc::State st = Mpc::init(prm, 0);
    PositionLoopInput<double> bad = in;
    bad.velocity.y() = std::numeric_limits<double>::infinity();
    PositionLoopOutput<double> out;
    Mpc::update(prm, st, bad, out);
    CHECK(out.status == ControlStatus::solver_failed);
    CHECK(out.U.allFinite());
    // x and z are unaffected (solved); y falls back to a clamped value.
    CHECK(out.U.x() == prm.u_max.x());
    CHECK(out.U.z() == prm.u_max.z());
    CHECK(out.U.y() >= prm.u_min.y());
    CHECK(out.U.y() <= prm.u_max.y());
  }
}
