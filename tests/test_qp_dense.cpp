// Tests of the dense projection QP in R^3 (qp_dense.hpp).
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "formation/qp_dense.hpp"

using formation::DenseQp;
using formation::DenseQpStatus;
using V3 = Eigen::Vector3d;

namespace {

const double kInf = std::numeric_limits<double>::infinity();

struct Problem {
  std::vector<V3> a;
  std::vector<double> b;
  V3 lb = V3::Constant(-kInf), ub = V3::Constant(kInf);
  V3 u_nom = V3::Zero();
};

// Every row of the problem, the bounds as +-e_i rows.
void allRows(const Problem& p, std::vector<V3>& A, std::vector<double>& B) {
  A = p.a;
  B = p.b;
  for (int i = 0; i < 3; ++i) {
    if (std::isfinite(p.ub(i))) A.push_back(V3::Unit(i)), B.push_back(p.ub(i));
    if (std::isfinite(p.lb(i))) A.push_back(-V3::Unit(i)), B.push_back(-p.lb(i));
  }
}

// A random problem: m rows with random normals (norms 0.1..10), a random box, and the rows placed
// so that a point c of the box satisfies all of them (feasible) and about half are active at
// the projection of u_nom.
Problem randomFeasible(std::mt19937& rng, int m) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  Problem p;
  const V3 c(normal(rng), normal(rng), normal(rng));
  for (int i = 0; i < 3; ++i) {
    const double kind = uniform(rng);
    if (kind < 0.7) p.lb(i) = c(i) - 3 * uniform(rng) - 0.1, p.ub(i) = c(i) + 3 * uniform(rng) + 0.1;
    else if (kind < 0.85) p.lb(i) = c(i) - 2 * uniform(rng);
  }
  for (int k = 0; k < m; ++k) {
    V3 a(normal(rng), normal(rng), normal(rng));
    a *= std::pow(10.0, -1.0 + 2.0 * uniform(rng)) / a.norm();
    p.a.push_back(a);
    p.b.push_back(a.dot(c) + a.norm() * 2.0 * uniform(rng));
  }
  p.u_nom = c + 4.0 * V3(normal(rng), normal(rng), normal(rng));
  return p;
}

template <class Qp> void load(Qp& qp, const Problem& p) {
  using S = typename Qp::Scalar;
  using Vs = Eigen::Matrix<S, 3, 1>;
  qp.clear();
  for (size_t k = 0; k < p.a.size(); ++k) REQUIRE(qp.addConstraint(p.a[k].cast<S>(), S(p.b[k])));
  qp.setBounds(p.lb.cast<S>(), p.ub.cast<S>());
  (void)sizeof(Vs);
}

struct Kkt {
  double primal = 0;        // largest violation of a row or bound
  double dual = 0;          // most negative multiplier (as a positive number)
  double slackness = 0;     // largest |mu_k (a_k' U - b_k)| (rows scaled to unit norm)
  double stationarity = 0;  // |U - u_nom + sum mu a + nu+ - nu-|_inf
};

template <class Qp> Kkt kkt(const Qp& qp, const Problem& p) {
  Kkt r;
  const V3 u = qp.solution().template cast<double>();
  V3 grad = u - p.u_nom;
  for (size_t k = 0; k < p.a.size(); ++k) {
    const double mu = double(qp.multiplier(int(k)));
    const double s = p.a[k].dot(u) - p.b[k];
    r.primal = std::max(r.primal, s / p.a[k].norm());
    r.dual = std::max(r.dual, -mu);
    r.slackness = std::max(r.slackness, std::abs(mu * s));
    grad += mu * p.a[k];
  }
  for (int i = 0; i < 3; ++i) {
    const double lo = double(qp.lowerMultiplier(i)), up = double(qp.upperMultiplier(i));
    r.primal = std::max({r.primal, p.lb(i) - u(i), u(i) - p.ub(i)});
    r.dual = std::max({r.dual, -lo, -up});
    if (std::isfinite(p.lb(i))) r.slackness = std::max(r.slackness, std::abs(lo * (p.lb(i) - u(i))));
    if (std::isfinite(p.ub(i))) r.slackness = std::max(r.slackness, std::abs(up * (u(i) - p.ub(i))));
    grad(i) += up - lo;
  }
  r.stationarity = grad.cwiseAbs().maxCoeff();
  return r;
}

// Brute force: the projection of u_nom onto every face given by up to 3 linearly independent
// rows held as equalities; the closest feasible one is the minimiser (the optimal active set
// always contains an independent subset of at most 3 rows with the same solution).
// Returns false when no candidate is feasible.
bool bruteForce(const Problem& p, V3& best, double shift = 0, double tol = 1e-9) {
  std::vector<V3> A;
  std::vector<double> B;
  allRows(p, A, B);
  for (size_t k = 0; k < p.a.size(); ++k) B[k] += shift * p.a[k].norm();
  const int n = int(A.size());
  double best_d = kInf;
  auto consider = [&](const std::vector<int>& set) {
    V3 u = p.u_nom;
    if (!set.empty()) {
      Eigen::MatrixXd N(3, set.size());
      Eigen::VectorXd c(set.size());
      for (size_t j = 0; j < set.size(); ++j) N.col(j) = A[set[j]], c(j) = B[set[j]];
      const Eigen::MatrixXd G = N.transpose() * N;
      Eigen::FullPivLU<Eigen::MatrixXd> lu(G);
      if (lu.rank() < int(set.size())) return;
      u = p.u_nom - N * lu.solve(N.transpose() * p.u_nom - c);
    }
    for (int k = 0; k < n; ++k)
      if (A[k].dot(u) - B[k] > tol * (1 + std::abs(B[k]) + u.cwiseAbs().maxCoeff()) * A[k].norm()) return;
    const double d = (u - p.u_nom).norm();
    if (d < best_d) best_d = d, best = u;
  };
  consider({});
  for (int i = 0; i < n; ++i) {
    consider({i});
    for (int j = i + 1; j < n; ++j) {
      consider({i, j});
      for (int k = j + 1; k < n; ++k) consider({i, j, k});
    }
  }
  return best_d < kInf;
}

}  // namespace

TEST_CASE("dense QP: KKT conditions on random feasible problems", "[qp_dense]") {
  std::mt19937 rng(20240517);
  DenseQp<double, 32> qp;
  int with_active = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int m = int(rng() % 33);
    const Problem p = randomFeasible(rng, m);
    load(qp, p);
    REQUIRE(qp.solve(p.u_nom) == DenseQpStatus::solved);
    const Kkt r = kkt(qp, p);
    const double scale = 1 + p.u_nom.cwiseAbs().maxCoeff();
    CHECK(r.primal <= 1e-11 * scale);
    CHECK(r.dual == 0.0);  // multipliers are never negative
    CHECK(r.slackness <= 1e-9 * scale);
    CHECK(r.stationarity <= 1e-10 * scale);
    with_active += qp.activeCount() > 0;
  }
  CHECK(with_active > 300);  // the test exercises the constrained case
}

TEST_CASE("dense QP: agrees with brute-force enumeration of active sets", "[qp_dense]") {
  std::mt19937 rng(7);
  DenseQp<double, 8> qp;
  int counts[4] = {0, 0, 0, 0};
  for (int trial = 0; trial < 300; ++trial) {
    const Problem p = randomFeasible(rng, 1 + int(rng() % 8));
    load(qp, p);
    REQUIRE(qp.solve(p.u_nom) == DenseQpStatus::solved);
    V3 ref;
    REQUIRE(bruteForce(p, ref));
    CHECK((qp.solution() - ref).norm() <= 1e-9 * (1 + ref.norm()));
    ++counts[std::min(qp.activeCount(), 3)];
  }
  // every size of optimal active set occurs
  for (int c : counts) CHECK(c > 3);
}

TEST_CASE("dense QP: degenerate rows", "[qp_dense]") {
  DenseQp<double, 8> qp;
  const V3 u_nom(2, 1, 0);
  SECTION("duplicate rows: the solution of one, the multipliers share its multiplier") {
    qp.addConstraint(V3(1, 0, 0), 1);
    qp.addConstraint(V3(1, 0, 0), 1);
    qp.addConstraint(V3(2, 0, 0), 2);
    REQUIRE(qp.solve(u_nom) == DenseQpStatus::solved);
    CHECK((qp.solution() - V3(1, 1, 0)).norm() <= 1e-14);
    const double total = qp.multiplier(0) + qp.multiplier(1) + 2 * qp.multiplier(2);
    CHECK(total == Approx(1.0).epsilon(1e-12));
    CHECK(qp.multiplier(0) >= 0);
    CHECK(qp.multiplier(1) >= 0);
    CHECK(qp.multiplier(2) >= 0);
  }
  SECTION("parallel rows: the tighter one holds, the other has no multiplier") {
    qp.addConstraint(V3(0, 1, 0), 0.5);
    qp.addConstraint(V3(0, 3, 0), 0.3);  // y <= 0.1
    REQUIRE(qp.solve(u_nom) == DenseQpStatus::solved);
    CHECK((qp.solution() - V3(2, 0.1, 0)).norm() <= 1e-14);
    CHECK(qp.multiplier(0) == 0.0);
    CHECK(qp.multiplier(1) * 3 == Approx(0.9));
  }
  SECTION("redundant rows through the optimal vertex") {
    // x <= 0, y <= 0, z <= 0 and x + y + z <= 0, (x + y) <= 0, all through the origin.
    qp.addConstraint(V3(1, 0, 0), 0);
    qp.addConstraint(V3(1, 1, 1), 0);
    qp.addConstraint(V3(0, 1, 0), 0);
    qp.addConstraint(V3(1, 1, 0), 0);
    qp.addConstraint(V3(0, 0, 1), 0);
    const V3 u(1, 2, 3);
    REQUIRE(qp.solve(u) == DenseQpStatus::solved);
    CHECK(qp.solution().norm() <= 1e-14);
    Problem p;
    p.u_nom = u;
    p.a = {V3(1, 0, 0), V3(1, 1, 1), V3(0, 1, 0), V3(1, 1, 0), V3(0, 0, 1)};
    p.b = {0, 0, 0, 0, 0};
    const Kkt r = kkt(qp, p);
    CHECK(r.stationarity <= 1e-13);
    CHECK(r.dual == 0.0);
    CHECK(qp.activeCount() <= 3);
  }
  SECTION("a zero row that holds is ignored; one that cannot hold makes the status infeasible") {
    qp.addConstraint(V3(1, 0, 0), 1);
    qp.addConstraint(V3::Zero(), 0.5);
    REQUIRE(qp.solve(u_nom) == DenseQpStatus::solved);
    CHECK((qp.solution() - V3(1, 1, 0)).norm() <= 1e-14);
    qp.addConstraint(V3::Zero(), -0.5);
    REQUIRE(qp.solve(u_nom) == DenseQpStatus::infeasible);
    CHECK((qp.solution() - V3(1, 1, 0)).norm() <= 1e-14);  // the other rows still hold
    CHECK(qp.multiplier(2) == 0.0);
  }
  SECTION("rows only tangent to the box") {
    qp.setBounds(V3(-1, -1, -1), V3(1, 1, 1));
    qp.addConstraint(V3(1, 0, 0), 1);  // the upper x bound again
    REQUIRE(qp.solve(V3(5, 5, 5)) == DenseQpStatus::solved);
    CHECK((qp.solution() - V3(1, 1, 1)).norm() <= 1e-14);
  }
}

TEST_CASE("dense QP: an infeasible problem gives the least-violating U closest to the nominal", "[qp_dense]") {
  SECTION("known values: x <= -1 and x >= 1 meet halfway") {
    DenseQp<double, 4> qp;
    qp.addConstraint(V3(1, 0, 0), -1);
    qp.addConstraint(V3(-2, 0, 0), -2);  // x >= 1, scaled
    const V3 u_nom(3, 0.5, -0.25);
    REQUIRE(qp.solve(u_nom) == DenseQpStatus::infeasible);
    CHECK(qp.shift() == Approx(1.0).epsilon(1e-12));
    CHECK((qp.solution() - V3(0, 0.5, -0.25)).norm() <= 1e-12);
  }
  SECTION("the bounds stay hard") {
    DenseQp<double, 4> qp;
    qp.setBounds(V3(-1, -1, -1), V3(1, 1, 1));
    qp.addConstraint(V3(1, 0, 0), -3);  // x <= -3: best is x = -1, violation 2
    REQUIRE(qp.solve(V3(0.5, 0.5, 0.5)) == DenseQpStatus::infeasible);
    CHECK(qp.shift() == Approx(2.0).epsilon(1e-12));
    CHECK((qp.solution() - V3(-1, 0.5, 0.5)).norm() <= 1e-12);
  }
  SECTION("random infeasible problems: no point of the box violates less; the projection for that shift") {
    std::mt19937 rng(99);
    std::normal_distribution<double> normal(0.0, 1.0);
    std::uniform_real_distribution<double> uniform(-1.0, 1.0);
    DenseQp<double, 8> qp;
    int infeasible = 0;
    for (int trial = 0; trial < 60; ++trial) {
      Problem p;
      p.lb = V3::Constant(-2);
      p.ub = V3::Constant(2);
      p.u_nom = 3 * V3(normal(rng), normal(rng), normal(rng));
      for (int k = 0; k < 6; ++k) {
        V3 a(normal(rng), normal(rng), normal(rng));
        p.a.push_back(a);
        p.b.push_back(a.norm() * (uniform(rng) - 0.6));  // each row cuts off the centre region
      }
      load(qp, p);
      const DenseQpStatus s = qp.solve(p.u_nom);
      V3 ref;
      if (s == DenseQpStatus::solved) {
        CHECK(bruteForce(p, ref));
        continue;
      }
      REQUIRE(s == DenseQpStatus::infeasible);
      ++infeasible;
      CHECK_FALSE(bruteForce(p, ref));
      const V3 u = qp.solution();
      double worst = 0;
      for (size_t k = 0; k < p.a.size(); ++k) worst = std::max(worst, (p.a[k].dot(u) - p.b[k]) / p.a[k].norm());
      CHECK(worst <= qp.shift() + 1e-12);
      CHECK((u.array() >= p.lb.array() - 1e-12).all());
      CHECK((u.array() <= p.ub.array() + 1e-12).all());
      // no point of a fine sample of the box does better
      for (int s2 = 0; s2 < 4000; ++s2) {
        const V3 x = 2 * V3(uniform(rng), uniform(rng), uniform(rng));
        double w = -kInf;
        for (size_t k = 0; k < p.a.size(); ++k) w = std::max(w, (p.a[k].dot(x) - p.b[k]) / p.a[k].norm());
        if (w < qp.shift() - 1e-9) FAIL("a sampled point violates less than the solver's shift");
      }
      // the closest point to u_nom among those of that largest violation
      REQUIRE(bruteForce(p, ref, qp.shift() + 1e-13, 1e-9));
      CHECK((u - ref).norm() <= 1e-6);
    }
    CHECK(infeasible > 10);
  }
}

TEST_CASE("dense QP: float agrees with double", "[qp_dense][float]") {
  std::mt19937 rng(3);
  DenseQp<double, 16> qd;
  DenseQp<float, 16> qf;
  for (int trial = 0; trial < 200; ++trial) {
    const Problem p = randomFeasible(rng, int(rng() % 17));
    load(qd, p);
    load(qf, p);
    REQUIRE(qd.solve(p.u_nom) == DenseQpStatus::solved);
    const DenseQpStatus sf = qf.solve(p.u_nom.cast<float>());
    REQUIRE(sf == DenseQpStatus::solved);
    const double scale = 1 + p.u_nom.cwiseAbs().maxCoeff();
    CHECK((qf.solution().cast<double>() - qd.solution()).norm() <= 2e-4 * scale);
    const Kkt r = kkt(qf, p);
    CHECK(r.primal <= 2e-5 * scale);
    CHECK(r.dual == 0.0);
  }
}

TEST_CASE("dense QP: iteration limit, capacity and invalid input", "[qp_dense]") {
  DenseQp<double, 2> qp;
  REQUIRE(qp.addConstraint(V3(1, 0, 0), 0));
  REQUIRE(qp.addConstraint(V3(0, 1, 0), 0));
  CHECK_FALSE(qp.addConstraint(V3(0, 0, 1), 0));  // full
  CHECK(qp.constraints() == 2);
  qp.settings.max_iterations = 1;
  CHECK(qp.solve(V3(1, 1, 1)) == DenseQpStatus::iteration_limit);
  qp.settings.max_iterations = 100;
  CHECK(qp.solve(V3(1, 1, 1)) == DenseQpStatus::solved);
  CHECK(qp.iterations() == 2);
  CHECK((qp.solution() - V3(0, 0, 1)).norm() == 0.0);
  CHECK(qp.solve(V3(std::nan(""), 0, 0)) == DenseQpStatus::invalid_input);
  qp.setBounds(V3(1, 0, 0), V3(0, 1, 1));
  CHECK(qp.solve(V3(0, 0, 0)) == DenseQpStatus::invalid_input);
  qp.setBounds(V3(-1, -1, -1), V3(1, 1, 1));
  qp.settings.max_iterations = 0;
  CHECK(qp.solve(V3(0, 0, 0)) == DenseQpStatus::invalid_input);
}
