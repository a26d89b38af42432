// Tests of the box-constrained QP solver (qp_box.hpp).
#include <catch2/catch.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "formation/qp_box.hpp"

using formation::BoxQp;
using formation::QpStatus;
using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

const double kInf = std::numeric_limits<double>::infinity();
const double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Problem {
  MatrixXd H;
  VectorXd g, lb, ub;
};

// A random strictly convex problem of size n: H = s (M M' / n + mu I) with mu log-uniform in
// [1e-2, 1] (condition numbers up to a few hundred), s log-uniform in [0.1, 100]; a random mix of
// two-sided, one-sided, absent and fixed bounds placed so that a good share of them is active.
Problem randomProblem(std::mt19937& rng, int n) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  Problem p;
  MatrixXd M(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) M(i, j) = normal(rng);
  const double mu = std::pow(10.0, -2.0 + 2.0 * uniform(rng));
  const double scale = std::pow(10.0, -1.0 + 3.0 * uniform(rng));
  p.H = scale * (M * M.transpose() / double(n) + mu * MatrixXd::Identity(n, n));
  p.H = (0.5 * (p.H + p.H.transpose())).eval();
  p.g.resize(n);
  p.lb.resize(n);
  p.ub.resize(n);
  for (int i = 0; i < n; ++i) {
    p.g(i) = scale * 2.0 * normal(rng);
    const double kind = uniform(rng);
    const double c = normal(rng), w = 2.0 * uniform(rng) + 1e-3;
    if (kind < 0.10) {
      p.lb(i) = -kInf, p.ub(i) = kInf;
    } else if (kind < 0.25) {
      p.lb(i) = c, p.ub(i) = kInf;
    } else if (kind < 0.40) {
      p.lb(i) = -kInf, p.ub(i) = c;
    } else if (kind < 0.95) {
      p.lb(i) = c - w / 2, p.ub(i) = c + w / 2;
    } else {
      p.lb(i) = p.ub(i) = c;
    }
  }
  return p;
}

struct KktReport {
  double stationarity = 0;  // worst violation of the sign/zero conditions on grad
  bool feasible = true;
  int free = 0, lower = 0, upper = 0;
};

// Independent KKT check: grad = Hx + g; free: |grad_i| small; at lb: grad_i >= 0; at ub: grad_i <= 0.
KktReport kkt(const Problem& p, const VectorXd& x) {
  KktReport r;
  const VectorXd grad = p.H * x + p.g;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    if (!(x(i) >= p.lb(i) && x(i) <= p.ub(i))) r.feasible = false;
    if (p.lb(i) == p.ub(i)) continue;
    double v;
    if (x(i) == p.lb(i)) {
      v = std::max(0.0, -grad(i));
      ++r.lower;
    } else if (x(i) == p.ub(i)) {
      v = std::max(0.0, grad(i));
      ++r.upper;
    } else {
      v = std::abs(grad(i));
      ++r.free;
    }
    r.stationarity = std::max(r.stationarity, v);
  }
  return r;
}

QpStatus solveCold(BoxQp<double>& qp, const Problem& p, VectorXd& x) {
  x = VectorXd::Zero(p.g.size());
  return qp.solve(p.H, p.g, p.lb, p.ub, x);
}

}  // namespace

TEST_CASE("BoxQp satisfies the KKT conditions on random strictly convex problems", "[qp_box]") {
  std::mt19937 rng(20240601u);
  std::uniform_real_distribution<double> uniform(-3.0, 3.0);
  int problems = 0, total_free = 0, total_active = 0, max_iter = 0;
  double worst = 0;
  for (int rep = 0; rep < 10; ++rep) {
    for (int n = 1; n <= 40; ++n) {
      const Problem p = randomProblem(rng, n);
      BoxQp<double> qp(n);
      VectorXd x(n);
      // Alternate cold starts (x = 0) and random, mostly infeasible, warm starts.
      if (rep % 2 == 0)
        x.setZero();
      else
        for (int i = 0; i < n; ++i) x(i) = uniform(rng);
      if (rep == 3) x(0) = kNaN;  // a non-finite warm start is replaced, not an error
      const QpStatus st = qp.solve(p.H, p.g, p.lb, p.ub, x);
      const KktReport r = kkt(p, x);
      INFO("n = " << n << ", rep = " << rep << ", iterations = " << qp.info().iterations);
      REQUIRE(st == QpStatus::solved);
      REQUIRE(r.feasible);
      CHECK(r.stationarity <= 1e-8);
      CHECK(qp.info().kkt_residual <= qp.settings.tolerance);
      CHECK(qp.info().active_lower == r.lower);
      CHECK(qp.info().active_upper == r.upper);
      CHECK(qp.info().objective == Approx(0.5 * x.dot(p.H * x) + p.g.dot(x)).margin(1e-9));
      worst = std::max(worst, r.stationarity);
      total_free += r.free;
      total_active += r.lower + r.upper;
      max_iter = std::max(max_iter, qp.info().iterations);
      ++problems;
    }
  }
  REQUIRE(problems >= 200);
  // The generator must exercise both free and active components in quantity.
  CHECK(total_free > 1000);
  CHECK(total_active > 1000);
  CHECK(max_iter < 40);
  INFO("worst stationarity " << worst);
  CHECK(worst <= 1e-8);
}

TEST_CASE("BoxQp is optimal against feasible perturbations", "[qp_box]") {
  // A weaker but solver-independent check: no random feasible point nearby does better.
  std::mt19937 rng(7u);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int n : {1, 2, 5, 12, 30}) {
    const Problem p = randomProblem(rng, n);
    BoxQp<double> qp(n);
    VectorXd x;
    REQUIRE(solveCold(qp, p, x) == QpStatus::solved);
    const double f = 0.5 * x.dot(p.H * x) + p.g.dot(x);
    for (int k = 0; k < 200; ++k) {
      VectorXd y = x;
      for (int i = 0; i < n; ++i) y(i) = std::min(std::max(y(i) + 0.1 * normal(rng), p.lb(i)), p.ub(i));
      const double fy = 0.5 * y.dot(p.H * y) + p.g.dot(y);
      REQUIRE(fy >= f - 1e-12 * (1 + std::abs(f)));
    }
  }
}

TEST_CASE("BoxQp equals the unconstrained minimiser -H^{-1} g when the box is inactive", "[qp_box]") {
  std::mt19937 rng(11u);
  for (int n : {1, 3, 8, 20, 40}) {
    Problem p = randomProblem(rng, n);
    const VectorXd x_star = p.H.llt().solve(-p.g);
    for (bool infinite : {false, true}) {
      p.lb.setConstant(infinite ? -kInf : -1e6);
      p.ub.setConstant(infinite ? kInf : 1e6);
      BoxQp<double> qp(n);
      VectorXd x;
      REQUIRE(solveCold(qp, p, x) == QpStatus::solved);
      INFO("n = " << n);
      CHECK((x - x_star).norm() <= 1e-10 * (1 + x_star.norm()));
      CHECK(qp.info().active_lower + qp.info().active_upper == 0);
      // One Newton step on the whole set: the full-H factorisation of the convexity check is re-used.
      CHECK(qp.info().iterations == 1);
      CHECK(qp.info().factorizations == 1);
    }
  }
}

TEST_CASE("BoxQp warm start from the previous solution needs no more iterations", "[qp_box]") {
  std::mt19937 rng(99u);
  std::normal_distribution<double> normal(0.0, 1.0);
  int warm_total = 0, cold_total = 0;
  for (int k = 0; k < 80; ++k) {
    const int n = 5 + (k % 36);
    const Problem p = randomProblem(rng, n);
    BoxQp<double> qp(n);
    VectorXd x_prev;
    REQUIRE(solveCold(qp, p, x_prev) == QpStatus::solved);

    // The previous solution itself: already optimal, zero iterations.
    VectorXd x_same = x_prev;
    REQUIRE(qp.solve(p.H, p.g, p.lb, p.ub, x_same) == QpStatus::solved);
    CHECK(qp.info().iterations == 0);
    CHECK(x_same == x_prev);

    // A perturbed problem (a small change of g, as between two MPC steps).
    Problem q = p;
    for (int i = 0; i < n; ++i) q.g(i) += 0.01 * normal(rng) * (1 + std::abs(p.g(i)));
    VectorXd x_warm = x_prev, x_cold;
    REQUIRE(qp.solve(q.H, q.g, q.lb, q.ub, x_warm) == QpStatus::solved);
    const int warm = qp.info().iterations;
    REQUIRE(solveCold(qp, q, x_cold) == QpStatus::solved);
    const int cold = qp.info().iterations;
    INFO("problem " << k << ", n = " << n << ": warm " << warm << ", cold " << cold);
    CHECK(warm <= cold);
    CHECK((x_warm - x_cold).norm() <= 1e-8 * (1 + x_cold.norm()));
    CHECK(kkt(q, x_warm).stationarity <= 1e-8);
    warm_total += warm;
    cold_total += cold;
  }
  INFO("warm " << warm_total << " vs cold " << cold_total);
  CHECK(2 * warm_total < cold_total);
}

TEST_CASE("BoxQp decreases the objective at every step", "[qp_box]") {
  // With the Armijo arc search only (max_refinements = 0) the run capped at k + 1 iterations
  // extends the run capped at k by one step, so the objective after k iterations must be
  // non-increasing in k. With the active-set refinement (default) the capped runs differ in their
  // refinement rounds; every accepted step still decreases f, so every capped run ends at or
  // below the objective of the projected start.
  const int refinements = GENERATE(0, 1, 8);
  std::mt19937 rng(17u);
  std::uniform_real_distribution<double> uniform(-5.0, 5.0);
  int checked = 0, with_line_search = 0, with_refinement = 0;
  for (int rep = 0; rep < 60; ++rep) {
    const int n = 10 + rep % 31;
    Problem p = randomProblem(rng, n);
    VectorXd x0(n);
    for (int i = 0; i < n; ++i) x0(i) = uniform(rng);
    BoxQp<double> qp(n);
    qp.settings.max_refinements = refinements;
    VectorXd x = x0;
    REQUIRE(qp.solve(p.H, p.g, p.lb, p.ub, x) == QpStatus::solved);
    CHECK(kkt(p, x).stationarity <= 1e-8);
    const int needed = qp.info().iterations;
    if (qp.info().line_search_steps > 0) ++with_line_search;
    if (qp.info().refined_steps > 0) ++with_refinement;
    VectorXd p0 = x0;
    for (int i = 0; i < n; ++i) p0(i) = std::min(std::max(p0(i), p.lb(i)), p.ub(i));
    const double f_start = 0.5 * p0.dot(p.H * p0) + p.g.dot(p0);
    double previous = f_start;
    for (int cap = 0; cap <= needed; ++cap) {
      qp.settings.max_iterations = cap;
      x = x0;
      qp.solve(p.H, p.g, p.lb, p.ub, x);
      const double f = 0.5 * x.dot(p.H * x) + p.g.dot(x);
      INFO("rep " << rep << ", cap " << cap << ", max_refinements " << refinements);
      CHECK(kkt(p, x).feasible);
      CHECK(f <= f_start);
      if (refinements == 0) CHECK(f <= previous);
      previous = f;
      ++checked;
    }
  }
  INFO("max_refinements " << refinements);
  CHECK(checked > 150);
  if (refinements > 0)
    CHECK(with_refinement > 30);  // refined steps are taken
  else
    CHECK(with_line_search > 0);  // the line search is exercised, not only unit steps
}

TEST_CASE("BoxQp reports not_convex for a Hessian that is not positive definite", "[qp_box]") {
  BoxQp<double> qp(2);
  VectorXd g(2), lb(2), ub(2), x(2);
  g << 1, 0;
  lb << -1, -1;
  ub << 1, 1;

  MatrixXd indefinite(2, 2);  // eigenvalues 3 and -1, positive diagonal
  indefinite << 1, 2, 2, 1;
  x << 5, -0.5;
  CHECK(qp.solve(indefinite, g, lb, ub, x) == QpStatus::not_convex);
  CHECK(qp.info().status == QpStatus::not_convex);
  CHECK(x(0) == 1.0);  // the returned iterate is the projected warm start: feasible
  CHECK(x(1) == -0.5);

  MatrixXd singular(2, 2);  // positive semidefinite only
  singular << 1, 1, 1, 1;
  x.setZero();
  CHECK(qp.solve(singular, g, lb, ub, x) == QpStatus::not_convex);

  MatrixXd negative_diagonal(2, 2);
  negative_diagonal << 1, 0, 0, -1;
  x.setZero();
  CHECK(qp.solve(negative_diagonal, g, lb, ub, x) == QpStatus::not_convex);

  // Without the full check, the failing Cholesky factorisation of the free block reports it.
  qp.settings.check_convexity = false;
  x.setZero();
  CHECK(qp.solve(indefinite, g, lb, ub, x) == QpStatus::not_convex);
  CHECK(qp.info().factorizations == 1);

  // A larger indefinite matrix with a positive diagonal, with the full check.
  qp.settings.check_convexity = true;
  const int n = 10;
  MatrixXd H = MatrixXd::Identity(n, n);
  H(3, 7) = H(7, 3) = 1.5;
  BoxQp<double> big(n);
  VectorXd gb = VectorXd::Ones(n), lbb = VectorXd::Constant(n, -1), ubb = VectorXd::Constant(n, 1),
           xb = VectorXd::Zero(n);
  CHECK(big.solve(H, gb, lbb, ubb, xb) == QpStatus::not_convex);
  H(3, 7) = H(7, 3) = 0.5;  // now positive definite
  CHECK(big.solve(H, gb, lbb, ubb, xb) == QpStatus::solved);
}

TEST_CASE("BoxQp reports invalid_input and leaves x unchanged", "[qp_box]") {
  const int n = 3;
  MatrixXd H = MatrixXd::Identity(n, n) * 2;
  VectorXd g = VectorXd::Ones(n), lb = VectorXd::Constant(n, -1), ub = VectorXd::Constant(n, 1);
  BoxQp<double> qp(n);
  const VectorXd x0 = (VectorXd(n) << 0.25, -0.5, 7).finished();

  auto expectInvalid = [&](const MatrixXd& H_, const VectorXd& g_, const VectorXd& lb_,
                           const VectorXd& ub_, VectorXd x) {
    const VectorXd before = x;
    const QpStatus st = qp.solve(H_, g_, lb_, ub_, x);
    CHECK(st == QpStatus::invalid_input);
    CHECK(qp.info().status == QpStatus::invalid_input);
    CHECK(x.size() == before.size());
    if (x.size() == before.size()) CHECK(x == before);
  };

  SECTION("lb > ub") {
    VectorXd bad = lb;
    bad(1) = 2;
    expectInvalid(H, g, bad, ub, x0);
  }
  SECTION("lb = +inf or ub = -inf") {
    VectorXd bad = lb;
    bad(0) = kInf;
    VectorXd ub_inf = ub;
    ub_inf(0) = kInf;
    expectInvalid(H, g, bad, ub_inf, x0);
    VectorXd bad_ub = ub, lb_inf = lb;
    bad_ub(2) = -kInf;
    lb_inf(2) = -kInf;
    expectInvalid(H, g, lb_inf, bad_ub, x0);
  }
  SECTION("NaN or infinity in the data") {
    VectorXd g_nan = g;
    g_nan(2) = kNaN;
    expectInvalid(H, g_nan, lb, ub, x0);
    VectorXd g_inf = g;
    g_inf(0) = kInf;
    expectInvalid(H, g_inf, lb, ub, x0);
    MatrixXd H_nan = H;
    H_nan(1, 1) = kNaN;
    expectInvalid(H_nan, g, lb, ub, x0);
    MatrixXd H_inf = H;
    H_inf(0, 2) = H_inf(2, 0) = kInf;
    expectInvalid(H_inf, g, lb, ub, x0);
    VectorXd lb_nan = lb;
    lb_nan(0) = kNaN;
    expectInvalid(H, g, lb_nan, ub, x0);
    VectorXd ub_nan = ub;
    ub_nan(1) = kNaN;
    expectInvalid(H, g, lb, ub_nan, x0);
  }
  SECTION("size mismatches") {
    expectInvalid(H, VectorXd::Ones(n - 1), lb, ub, x0);
    expectInvalid(H, g, VectorXd::Zero(n + 1), ub, x0);
    expectInvalid(H, g, lb, VectorXd::Ones(1), x0);
    expectInvalid(H, g, lb, ub, VectorXd::Zero(n + 2));
    expectInvalid(MatrixXd::Identity(n, n + 1), g, lb, ub, x0);
    // A consistent problem of another size than the workspace.
    const int m = n + 1;
    expectInvalid(MatrixXd::Identity(m, m), VectorXd::Ones(m), VectorXd::Constant(m, -1),
                  VectorXd::Constant(m, 1), VectorXd::Zero(m));
    qp.resize(m);
    VectorXd xm = VectorXd::Zero(m);
    CHECK(qp.solve(MatrixXd::Identity(m, m), VectorXd::Ones(m), VectorXd::Constant(m, -10),
                   VectorXd::Constant(m, 10), xm) == QpStatus::solved);
    CHECK(xm.isApproxToConstant(-1.0, 1e-14));
  }
  SECTION("H not symmetric") {
    MatrixXd A = H;
    A(0, 1) = 0.1;
    expectInvalid(A, g, lb, ub, x0);
    // ... but a round-off asymmetry is accepted.
    A(0, 1) = 1e-15;
    A(1, 0) = 0;
    VectorXd x = x0;
    CHECK(qp.solve(A, g, lb, ub, x) == QpStatus::solved);
  }
  SECTION("invalid settings") {
    qp.settings.tolerance = -1;
    expectInvalid(H, g, lb, ub, x0);
    qp.settings.tolerance = 1e-9;
    qp.settings.armijo_beta = 1;
    expectInvalid(H, g, lb, ub, x0);
  }
}

TEST_CASE("BoxQp stops at the iteration cap with a feasible iterate", "[qp_box]") {
  std::mt19937 rng(5u);
  int capped = 0;
  for (int k = 0; k < 20; ++k) {
    const Problem p = randomProblem(rng, 30);
    BoxQp<double> qp(30);
    VectorXd x;
    REQUIRE(solveCold(qp, p, x) == QpStatus::solved);
    const int needed = qp.info().iterations;
    const double f_opt = qp.info().objective;
    if (needed < 2) continue;
    qp.settings.max_iterations = 1;
    x.setZero();
    REQUIRE(qp.solve(p.H, p.g, p.lb, p.ub, x) == QpStatus::max_iterations);
    CHECK(qp.info().iterations == 1);
    CHECK(kkt(p, x).feasible);
    CHECK(qp.info().kkt_residual > qp.settings.tolerance);
    CHECK(qp.info().objective >= f_opt - 1e-12 * (1 + std::abs(f_opt)));
    ++capped;
  }
  CHECK(capped > 5);
}

TEST_CASE("BoxQp::solve does not allocate on the heap", "[qp_box][no_malloc]") {
  std::mt19937 rng(3u);
  std::vector<Problem> problems;
  std::vector<BoxQp<double>> solvers;
  std::vector<VectorXd> xs;
  for (int n : {1, 4, 17, 40}) {
    problems.push_back(randomProblem(rng, n));
    solvers.emplace_back(n);
    xs.emplace_back(VectorXd::Zero(n));
  }
  std::vector<VectorXd> bad_ub;  // lb > ub somewhere: an invalid_input path
  for (const Problem& p : problems) bad_ub.push_back(p.lb - VectorXd::Ones(p.lb.size()));
  std::vector<QpStatus> status(problems.size()), warm(problems.size()), bad(problems.size());
  Eigen::internal::set_is_malloc_allowed(false);
  for (std::size_t k = 0; k < problems.size(); ++k) {
    const Problem& p = problems[k];
    status[k] = solvers[k].solve(p.H, p.g, p.lb, p.ub, xs[k]);
    warm[k] = solvers[k].solve(p.H, p.g, p.lb, p.ub, xs[k]);  // warm-started from the solution
    VectorXd& x = xs[k];
    bad[k] = solvers[k].solve(p.H, p.g, p.lb, bad_ub[k], x);
  }
  Eigen::internal::set_is_malloc_allowed(true);
  for (std::size_t k = 0; k < problems.size(); ++k) {
    CHECK(status[k] == QpStatus::solved);
    CHECK(warm[k] == QpStatus::solved);
    CHECK(bad[k] == QpStatus::invalid_input);
    CHECK(kkt(problems[k], xs[k]).stationarity <= 1e-8);
  }
#ifdef NDEBUG
  WARN("NDEBUG is defined: Eigen's runtime no-malloc check (an eigen_assert) is compiled out; "
       "build the tests without NDEBUG for this test to be able to fail");
#endif
}
