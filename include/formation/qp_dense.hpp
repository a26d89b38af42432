#pragma once
/// \file qp_dense.hpp
/// A small dense solver for the projection of a point onto a polyhedron in R^3:
///
///     minimize    f(U) = 1/2 |U - U_nom|^2
///     subject to  a_k' U <= b_k              (k < m, m <= MaxConstraints)
///                 lb_i <= U_i <= ub_i        (i < 3; lb_i may be -inf, ub_i +inf)
///
/// Used by the safety filter (safety_filter.hpp), whose corrected acceleration command has
/// exactly this form. The Hessian is the identity: the filter's objective is the Euclidean
/// distance to the nominal command, and a general Hessian would cost a factorisation per solve.
///
/// ## Optimality (KKT) conditions
/// f is strictly convex, so a minimiser U* is unique when the feasible set is not empty. U* is
/// optimal if and only if there are multipliers mu_k >= 0 (one per row) and nu_i^- , nu_i^+ >= 0
/// (one per bound) with
///   - primal feasibility:       a_k' U* <= b_k, lb <= U* <= ub,
///   - dual feasibility:         mu >= 0, nu^- >= 0, nu^+ >= 0,
///   - complementary slackness:  mu_k (a_k' U* - b_k) = 0, nu_i^- (lb_i - U*_i) = 0,
///                               nu_i^+ (U*_i - ub_i) = 0,
///   - stationarity:             U* - U_nom + sum_k mu_k a_k + nu^+ - nu^- = 0.
/// `multiplier(k)`, `lowerMultiplier(i)` and `upperMultiplier(i)` return them for the rows as
/// given (not normalised).
///
/// ## Algorithm: the dual active-set method of Goldfarb and Idnani
/// D. Goldfarb and A. Idnani, "A numerically stable dual method for solving strictly convex
/// quadratic programs", Math. Programming 27, 1983, specialised to the identity Hessian. Rows
/// are scaled to unit norm first (a_k / |a_k|, b_k / |a_k|), so a row's violation is a distance
/// in the units of U; the bounds are the rows +-e_i. A row whose norm is below the smallest
/// normal number is a *zero row*: it does not depend on U, is left out of the iterations, and
/// makes the problem infeasible when b_k < -tolerance. From U = U_nom (the unconstrained
/// minimiser) and an empty active set, repeat:
///  1. Take the most violated row p (largest a_p' U - b_p beyond the tolerance); none: solved.
///  2. With N the normals of the active rows (at most 3, linearly independent; a thin QR by
///     modified Gram-Schmidt, recomputed each step), the primal direction z = (I - Q Q') a_p and
///     the dual direction r = R^-1 Q' a_p.
///  3. If |z| <= sqrt(epsilon) (a_p depends on the active rows): if no r_j > 0 the problem is
///     infeasible (the Farkas certificate of Goldfarb & Idnani); otherwise a dual step
///     t = min_{r_j > 0} mu_j / r_j, mu_j -= t r_j, mu_p += t, and the row that reached
///     mu_j = 0 leaves the active set; back to 2.
///  4. Otherwise the full step t2 = (a_p' U - b_p) / (z' a_p) and the partial step
///     t1 = min_{r_j > 0} mu_j / r_j: with t = min(t1, t2), U -= t z, mu -= t r, mu_p += t; if
///     t = t2, p joins the active set (back to 1); otherwise the blocking row leaves (back to 2).
/// The dual objective increases strictly at every step that moves U, so no active set repeats
/// and the method terminates in finitely many steps (Goldfarb & Idnani, Theorem 3). One
/// *iteration* (DenseQp::iterations, capped by settings.max_iterations) is one pass of step 2.
/// Every iterate is dual feasible (mu >= 0) and satisfies stationarity and complementary
/// slackness on its active set exactly; primal feasibility holds at the end within
/// `tolerance * (1 + |b_k| + |U|_inf)` per unit row.
///
/// ## No U satisfies every row: the least-violating U
/// The bounds are kept hard (they must satisfy lb <= ub, a box the vehicle can fly) and the
/// general rows are relaxed by a common shift t >= 0 of their unit-scaled right-hand sides:
///   t* = min { t >= 0 : some U in the box has a_k' U / |a_k| <= b_k / |a_k| + t for every k }
/// (the smallest achievable largest violation, as a distance), and the solver returns the U
/// closest to U_nom among those whose largest violation is t*, i.e. the solution of the QP
/// with every unit row shifted by t*. t* is found by bisection on [0, t0], t0 the largest
/// violation at clamp(U_nom, lb, ub) (feasible for t0), with settings.bisection_steps halvings
/// (the returned shift is the upper end, feasible, within t0 * 2^-bisection_steps of t*); each
/// trial is one run of the dual method. The status is then `infeasible` and `shift()` gives the
/// shift used. Zero rows with b_k < 0 cannot be relaxed by any U: they are left out of this
/// minimisation and also make the status `infeasible`.
///
/// ## Memory
/// Fixed-size storage (templates over Scalar and MaxConstraints): nothing allocates.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

namespace formation {

/// Outcome of `DenseQp::solve`.
enum class DenseQpStatus {
  solved = 0,       ///< U is the minimiser, feasible within the tolerance
  infeasible,       ///< no U satisfies every row: U is the least-violating one (file comment)
  iteration_limit,  ///< settings.max_iterations reached: U is the last (dual feasible) iterate
  invalid_input,    ///< a non-finite entry, lb > ub, a NaN bound, or a bad setting; U = U_nom
};

/// Human-readable name of a DenseQpStatus.
inline const char* toString(DenseQpStatus s) {
  switch (s) {
    case DenseQpStatus::solved:
      return "solved";
    case DenseQpStatus::infeasible:
      return "infeasible";
    case DenseQpStatus::iteration_limit:
      return "iteration_limit";
    case DenseQpStatus::invalid_input:
      return "invalid_input";
  }
  return "unknown";
}

/// Tuning of DenseQp.
template <class Scalar> struct DenseQpSettings {
  /// Maximum number of iterations (passes of step 2 of the file comment) per run of the dual
  /// method; >= 1.
  int max_iterations = 100;
  /// A unit row is violated when a' U - b > tolerance * (1 + |b| + |U|_inf); >= 0.
  Scalar tolerance = Scalar(64) * std::numeric_limits<Scalar>::epsilon();
  /// Halvings of the bisection for the least-violating shift (infeasible problems only); >= 0.
  int bisection_steps = std::numeric_limits<Scalar>::digits;
};

/// Projection onto at most MaxConstraints half-spaces and a box in R^3 (Goldfarb-Idnani dual
/// active-set method); allocation-free. See the file comment.
template <class Scalar_, int MaxConstraints> class DenseQp {
 public:
  using Scalar = Scalar_;
  using Vec = Eigen::Matrix<Scalar, 3, 1>;
  static constexpr int kMaxConstraints = MaxConstraints;
  static constexpr int kMaxRows = MaxConstraints + 6;  // the rows and the six bounds
  static_assert(MaxConstraints >= 0, "MaxConstraints must be >= 0");

  DenseQp() { clear(); }

  /// Removes every row and every bound.
  void clear() {
    m_ = 0;
    lb_.setConstant(-std::numeric_limits<Scalar>::infinity());
    ub_.setConstant(std::numeric_limits<Scalar>::infinity());
  }

  /// Appends the row a' U <= b. Returns false (and adds nothing) when MaxConstraints rows are
  /// already there.
  bool addConstraint(const Vec& a, Scalar b) {
    if (m_ >= MaxConstraints) return false;
    a_raw_[m_] = a;
    b_raw_[m_] = b;
    ++m_;
    return true;
  }

  /// Sets the bounds lb <= U <= ub (components may be infinite).
  void setBounds(const Vec& lb, const Vec& ub) {
    lb_ = lb;
    ub_ = ub;
  }

  int constraints() const { return m_; }

  /// Solves the QP for the nominal point u_nom; the result is `solution()`.
  DenseQpStatus solve(const Vec& u_nom) {
    iterations_ = 0;
    shift_ = 0;
    u_ = u_nom;
    mu_.setZero();
    if (!prepare(u_nom)) return status_ = DenseQpStatus::invalid_input;
    DenseQpStatus s = run(u_nom, 0);
    if (s != DenseQpStatus::infeasible) {
      if (s == DenseQpStatus::solved && zero_infeasible_) s = DenseQpStatus::infeasible;
      return status_ = s;
    }
    // Least-violating U: bisection on the common shift of the general rows.
    Vec x0;
    for (int i = 0; i < 3; ++i) x0(i) = std::min(std::max(u_nom(i), lb_(i)), ub_(i));
    Scalar hi = 0;
    for (int k = 0; k < nrows_; ++k)
      if (!is_bound_[k]) hi = std::max(hi, a_[k].dot(x0) - b_[k]);
    Scalar lo = 0;
    for (int step = 0; step < settings.bisection_steps; ++step) {
      const Scalar mid = lo + (hi - lo) / 2;
      if (!(mid > lo && mid < hi)) break;
      if (run(u_nom, mid) == DenseQpStatus::solved)
        hi = mid;
      else
        lo = mid;
    }
    if (run(u_nom, hi) != DenseQpStatus::solved) {  // only if hi = t0 was never confirmed
      u_ = x0;
      mu_.setZero();
    }
    shift_ = hi;
    return status_ = DenseQpStatus::infeasible;
  }

  const Vec& solution() const { return u_; }
  DenseQpStatus status() const { return status_; }
  /// Iterations of the last solve, over every run of the dual method (bisection included).
  int iterations() const { return iterations_; }
  /// The shift of the unit rows used for an infeasible problem (0 otherwise).
  Scalar shift() const { return shift_; }
  /// Multiplier of row k (for the row as given) at the solution.
  Scalar multiplier(int k) const { return row_of_[k] < 0 ? Scalar(0) : mu_[row_of_[k]] / norm_[k]; }
  /// Multiplier of the lower (upper) bound of axis i at the solution.
  Scalar lowerMultiplier(int i) const { return lower_row_[i] < 0 ? Scalar(0) : mu_[lower_row_[i]]; }
  Scalar upperMultiplier(int i) const { return upper_row_[i] < 0 ? Scalar(0) : mu_[upper_row_[i]]; }
  /// Rows (bounds included) in the final active set.
  int activeCount() const { return q_; }

  DenseQpSettings<Scalar> settings;

 private:
  bool prepare(const Vec& u_nom) {
    const auto& s = settings;
    if (s.max_iterations < 1 || !(s.tolerance >= 0) || !std::isfinite(s.tolerance) ||
        s.bisection_steps < 0)
      return false;
    if (!u_nom.allFinite()) return false;
    nrows_ = 0;
    zero_infeasible_ = false;
    const Scalar tiny = std::numeric_limits<Scalar>::min();
    for (int k = 0; k < m_; ++k) {
      row_of_[k] = -1;
      norm_[k] = 1;
      if (!a_raw_[k].allFinite() || !std::isfinite(b_raw_[k])) return false;
      const Scalar n = a_raw_[k].norm();
      if (!(n >= tiny)) {  // a zero row
        if (b_raw_[k] < -s.tolerance) zero_infeasible_ = true;
        continue;
      }
      norm_[k] = n;
      a_[nrows_] = a_raw_[k] / n;
      b_[nrows_] = b_raw_[k] / n;
      is_bound_[nrows_] = false;
      row_of_[k] = nrows_++;
    }
    for (int i = 0; i < 3; ++i) {
      lower_row_[i] = upper_row_[i] = -1;
      if (std::isnan(lb_(i)) || std::isnan(ub_(i)) || lb_(i) > ub_(i) ||
          lb_(i) == std::numeric_limits<Scalar>::infinity() ||
          ub_(i) == -std::numeric_limits<Scalar>::infinity())
        return false;
      if (std::isfinite(ub_(i))) {
        a_[nrows_] = Vec::Unit(i);
        b_[nrows_] = ub_(i);
        is_bound_[nrows_] = true;
        upper_row_[i] = nrows_++;
      }
      if (std::isfinite(lb_(i))) {
        a_[nrows_] = -Vec::Unit(i);
        b_[nrows_] = -lb_(i);
        is_bound_[nrows_] = true;
        lower_row_[i] = nrows_++;
      }
    }
    return true;
  }

  Scalar rhs(int k, Scalar shift) const { return is_bound_[k] ? b_[k] : b_[k] + shift; }

  /// Thin QR of the active normals (modified Gram-Schmidt): Q in q_vec_, R in r_.
  void factorActive() {
    for (int j = 0; j < q_; ++j) {
      Vec v = a_[active_[j]];
      for (int i = 0; i < j; ++i) {
        r_(i, j) = q_vec_[i].dot(v);
        v -= r_(i, j) * q_vec_[i];
      }
      r_(j, j) = v.norm();
      q_vec_[j] = v / r_(j, j);
    }
  }

  void dropActive(int j) {
    for (int i = j; i + 1 < q_; ++i) {
      active_[i] = active_[i + 1];
      act_mu_[i] = act_mu_[i + 1];
    }
    --q_;
  }

  /// One run of the dual method from U = u_nom for the rows shifted by `shift`.
  DenseQpStatus run(const Vec& u_nom, Scalar shift) {
    const Scalar dep_tol = std::sqrt(std::numeric_limits<Scalar>::epsilon());
    const Scalar inf = std::numeric_limits<Scalar>::infinity();
    Vec x = u_nom;
    q_ = 0;
    DenseQpStatus result = DenseQpStatus::iteration_limit;
    int iter = 0;
    for (;;) {
      // 1. the most violated row
      const Scalar scale = Scalar(1) + x.cwiseAbs().maxCoeff();
      int p = -1;
      Scalar worst = 0;
      for (int k = 0; k < nrows_; ++k) {
        const Scalar b = rhs(k, shift);
        const Scalar viol = a_[k].dot(x) - b;
        if (viol > settings.tolerance * (scale + std::abs(b)) && viol > worst) {
          worst = viol;
          p = k;
        }
      }
      if (p < 0) {
        result = DenseQpStatus::solved;
        break;
      }
      Scalar mu_p = 0;
      bool added = false, stop = false;
      while (!added) {
        if (iter >= settings.max_iterations) {
          stop = true;
          break;
        }
        ++iter;
        // 2. directions
        factorActive();
        Vec z = a_[p];
        Scalar qa[3];
        for (int i = 0; i < q_; ++i) {
          qa[i] = q_vec_[i].dot(a_[p]);
          z -= qa[i] * q_vec_[i];
        }
        Scalar r[3];
        for (int i = q_ - 1; i >= 0; --i) {
          Scalar v = qa[i];
          for (int j = i + 1; j < q_; ++j) v -= r_(i, j) * r[j];
          r[i] = v / r_(i, i);
        }
        Scalar t1 = inf;
        int jdrop = -1;
        for (int j = 0; j < q_; ++j)
          if (r[j] > 0 && act_mu_[j] / r[j] < t1) t1 = act_mu_[j] / r[j], jdrop = j;
        if (q_ >= 3 || z.norm() <= dep_tol) {
          // 3. a_p depends on the active rows
          if (jdrop < 0) {
            result = DenseQpStatus::infeasible;
            stop = true;
            break;
          }
          for (int j = 0; j < q_; ++j) act_mu_[j] -= t1 * r[j];
          mu_p += t1;
          dropActive(jdrop);
          continue;
        }
        // 4. primal and dual step
        const Scalar t2 = (a_[p].dot(x) - rhs(p, shift)) / z.dot(a_[p]);
        const Scalar t = std::min(t1, t2);
        x -= t * z;
        for (int j = 0; j < q_; ++j) act_mu_[j] = std::max(Scalar(0), act_mu_[j] - t * r[j]);
        mu_p += t;
        if (t2 <= t1) {
          active_[q_] = p;
          act_mu_[q_] = mu_p;
          ++q_;
          added = true;
        } else {
          dropActive(jdrop);
        }
      }
      if (stop) break;
    }
    iterations_ += iter;
    u_ = x;
    mu_.setZero();
    for (int j = 0; j < q_; ++j) mu_[active_[j]] = act_mu_[j];
    return result;
  }

  // problem data as given
  Vec a_raw_[MaxConstraints > 0 ? MaxConstraints : 1];
  Scalar b_raw_[MaxConstraints > 0 ? MaxConstraints : 1] = {};
  Scalar norm_[MaxConstraints > 0 ? MaxConstraints : 1] = {};
  int row_of_[MaxConstraints > 0 ? MaxConstraints : 1] = {};
  int m_ = 0;
  Vec lb_, ub_;
  // unit rows (the general ones, then the bounds)
  Vec a_[kMaxRows];
  Scalar b_[kMaxRows] = {};
  bool is_bound_[kMaxRows] =
      {};  // value-initialised: a copy of a workspace never reads an indeterminate bool
  int nrows_ = 0;
  int lower_row_[3] = {-1, -1, -1}, upper_row_[3] = {-1, -1, -1};
  bool zero_infeasible_ = false;
  // active set
  int active_[3] = {0, 0, 0};
  Scalar act_mu_[3] = {0, 0, 0};
  int q_ = 0;
  Vec q_vec_[3];
  Eigen::Matrix<Scalar, 3, 3> r_ = Eigen::Matrix<Scalar, 3, 3>::Zero();
  Eigen::Matrix<Scalar, kMaxRows, 1> mu_ = Eigen::Matrix<Scalar, kMaxRows, 1>::Zero();
  // result
  Vec u_ = Vec::Zero();
  DenseQpStatus status_ = DenseQpStatus::invalid_input;
  int iterations_ = 0;
  Scalar shift_ = 0;
};

}  // namespace formation
