// Timing of the MPC position loop (mpc_position.hpp) and of its QP solver (qp_box.hpp).
//
//   BM_MpcStep/N       one control step (three warm-started QPs of size N) along a tracking run;
//   BM_BoxQpMpc/N      one BoxQp solve of the MPC's condensed QP, cold-started, bounds active;
//   BM_BoxQpRandom/n   one BoxQp solve of a random dense strictly convex box QP, cold-started.
//
// Counters: qp_iterations = projected-Newton iterations per benchmark iteration (for MpcStep the
// sum over the three axes), active = bounds active at the solution.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "formation/mpc_position.hpp"
#include "formation/qp_box.hpp"

namespace {

using Mpc = formation::MpcPositionController<double>;
using V3 = formation::Vec3<double>;

// The scenario-1 leader (radius 5 m, period 20 s, climbing 0.5 m/s) as a moving reference.
struct Spiral {
  double radius = 5, w = 2 * M_PI / 20, climb = 0.5;
  void at(double t, V3& p, V3& v, V3& a) const {
    const double c = std::cos(w * t), s = std::sin(w * t);
    p = V3(radius * c, radius * s, 5 + climb * t);
    v = V3(-radius * w * s, radius * w * c, climb);
    a = V3(-radius * w * w * c, -radius * w * w * s, 0);
  }
};

// A realistic tracking sequence: the ideal translational plant xi_dd = U + D (exact ZOH, 100 Hz)
// with a wind-like disturbance (sum of sines, m/s^2), started 2-3 m off the reference as in
// scenario 1; every 20 s of simulated time it restarts, so that the saturated transient of the
// first second (default bounds) is part of the sample (about 5% of the steps).
void BM_MpcStep(benchmark::State& state) {
  Mpc::Params prm;
  prm.horizon = static_cast<int>(state.range(0));
  Mpc::State st = Mpc::init(prm, 0);
  const double dt = 0.01;
  const Spiral ref;
  V3 p(3, 2, 4), v = V3::Zero();
  double t = 0;
  formation::PositionLoopInput<double> in;
  formation::PositionLoopOutput<double> out;
  in.dt = dt;
  long iterations = 0, failures = 0;
  for (auto _ : state) {
    ref.at(t, in.reference.position, in.reference.velocity, in.reference.acceleration);
    in.t = t;
    in.position = p;
    in.velocity = v;
    Mpc::update(prm, st, in, out);
    benchmark::DoNotOptimize(out.U.data());
    iterations += out.iterations;
    failures += out.status != formation::ControlStatus::ok;
    const V3 D(1.5 * std::sin(M_PI * t / 3), -1.0 * std::sin(2 * M_PI * t / 3), 0.8 * std::sin(t));
    const V3 acc = out.U + D;
    p += v * dt + 0.5 * acc * dt * dt;
    v += acc * dt;
    t += dt;
    if (t >= 20) {
      t = 0;
      p = V3(3, 2, 4);
      v.setZero();
    }
  }
  state.counters["qp_iterations"] =
      benchmark::Counter(static_cast<double>(iterations), benchmark::Counter::kAvgIterations);
  state.counters["not_ok"] = static_cast<double>(failures);
}
BENCHMARK(BM_MpcStep)->Arg(10)->Arg(20)->Arg(40)->Unit(benchmark::kMicrosecond);

// The condensed QP of one axis, 8 m off a hover reference: the first inputs sit on the bound.
void BM_BoxQpMpc(benchmark::State& state) {
  Mpc::Params prm;
  prm.horizon = static_cast<int>(state.range(0));
  const Mpc::State st = Mpc::init(prm, 0);
  const Eigen::Index N = prm.horizon;
  const Eigen::VectorXd g = st.G.col(0) * 8.0 + st.G.col(1) * 1.0;
  const Eigen::VectorXd lb = Eigen::VectorXd::Constant(N, prm.u_min.x());
  const Eigen::VectorXd ub = Eigen::VectorXd::Constant(N, prm.u_max.x());
  formation::BoxQp<double> qp(N);
  qp.settings.check_convexity = false;  // as the MPC uses it
  Eigen::VectorXd x(N);
  for (auto _ : state) {
    x.setZero();
    qp.solve(st.H, g, lb, ub, x);
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["qp_iterations"] = qp.info().iterations;
  state.counters["active"] = qp.info().active_lower + qp.info().active_upper;
  if (qp.info().status != formation::QpStatus::solved) state.SkipWithError("not solved");
}
BENCHMARK(BM_BoxQpMpc)->Arg(10)->Arg(20)->Arg(40)->Unit(benchmark::kMicrosecond);

// Random dense problems (as in the unit tests), 16 of each size solved in turn, cold-started,
// with the default full convexity check.
void BM_BoxQpRandom(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::mt19937 rng(42u);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  struct Problem {
    Eigen::MatrixXd H;
    Eigen::VectorXd g, lb, ub;
  };
  std::vector<Problem> problems(16);
  for (Problem& p : problems) {
    Eigen::MatrixXd M(n, n);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) M(i, j) = normal(rng);
    p.H = M * M.transpose() / double(n) + 0.1 * Eigen::MatrixXd::Identity(n, n);
    p.H = (0.5 * (p.H + p.H.transpose())).eval();
    p.g.resize(n);
    p.lb.resize(n);
    p.ub.resize(n);
    for (int i = 0; i < n; ++i) {
      p.g(i) = 2 * normal(rng);
      const double c = normal(rng), w = 2 * uniform(rng) + 1e-3;
      p.lb(i) = c - w / 2;
      p.ub(i) = c + w / 2;
    }
  }
  formation::BoxQp<double> qp(n);
  Eigen::VectorXd x(n);
  std::size_t k = 0;
  long iterations = 0, active = 0;
  for (auto _ : state) {
    const Problem& p = problems[k++ % problems.size()];
    x.setZero();
    qp.solve(p.H, p.g, p.lb, p.ub, x);
    benchmark::DoNotOptimize(x.data());
    iterations += qp.info().iterations;
    active += qp.info().active_lower + qp.info().active_upper;
  }
  state.counters["qp_iterations"] =
      benchmark::Counter(static_cast<double>(iterations), benchmark::Counter::kAvgIterations);
  state.counters["active"] =
      benchmark::Counter(static_cast<double>(active), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_BoxQpRandom)->Arg(10)->Arg(20)->Arg(40)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
