#pragma once
/// \file qp_box.hpp
/// A small dense solver for strictly convex quadratic programs with box constraints:
///
///     minimize    f(x) = 1/2 x' H x + g' x
///     subject to  lb <= x <= ub            (component-wise; lb_i may be -inf, ub_i +inf)
///
/// Used by the MPC position loop (mpc_position.hpp), whose condensed QP has exactly this form.
///
/// ## Optimality (KKT) conditions
/// H is symmetric positive definite, so f is strictly convex, the feasible box is convex and
/// non-empty, and the minimiser x* is unique. With grad = H x + g, x* is optimal if and only if
/// it is feasible and, for every i,
///   - lb_i < x_i < ub_i  (free):           grad_i  = 0,
///   - x_i = lb_i < ub_i  (at lower bound):  grad_i >= 0  (the multiplier of x_i >= lb_i is grad_i),
///   - lb_i < x_i = ub_i  (at upper bound):  grad_i <= 0  (the multiplier of x_i <= ub_i is -grad_i),
///   - lb_i = ub_i        (fixed):           no condition.
/// The solver measures the violation of these conditions with a *strict* classification, in
/// the units of the gradient:
///     r_i = |grad_i| (free),  max(0, -grad_i) (x_i == lb_i),  max(0, grad_i) (x_i == ub_i),  0 (fixed),
/// and reports `kkt_residual = max_i r_i`. "At a bound" means bit-for-bit equal to the bound: an
/// iterate is always primal feasible exactly (every iterate is a projection onto the box), and the
/// solver keeps iterating until the components it holds at a bound are exactly there. It stops
/// with `QpStatus::solved` when kkt_residual <= settings.tolerance.
///
/// ## Algorithm: Bertsekas' projected Newton method, accelerated by active-set rounds
/// D. P. Bertsekas, "Projected Newton methods for optimization problems with simple
/// constraints", SIAM J. Control Optim. 20(2), 1982, specialised to a quadratic. From the
/// warm start x (non-finite components replaced by 0, then projected onto the box), repeat:
///  1. grad = H x + g; stop if kkt_residual <= tolerance, or if the iteration cap is reached.
///  2. w = ||x - P(x - grad)||_inf (the natural residual, P the projection onto the box),
///     eps_k = min(active_set_epsilon, w). The eps-active set is
///         I = { i : x_i <= lb_i + eps_k and grad_i > 0 } U { i : x_i >= ub_i - eps_k and grad_i < 0 }
///     (plus the fixed components), i.e. the components that are at or near a bound and that the
///     gradient pushes outward; F is the rest.
///  3. Direction d: on F the Newton step of the face, d_F = -H_FF^{-1} grad_F, from a Cholesky
///     factorisation of the free block H_FF; on I a diagonally scaled gradient step,
///     d_i = -grad_i / H_ii (0 for fixed components). The Armijo model of a step a is
///         m(a) = a * sum_{i in F} grad_i (-d_i) + sum_{i in I} grad_i (x_i - x_i(a)),  x(a) = P(x + a d).
///  4. (a) Only if the Newton step leaves the box on F (x_F + d_F is not in the box): up to
///     settings.max_refinements rounds of the primal-dual active-set method (Hintermueller, Ito
///     & Kunisch, SIAM J. Optim. 13(3), 2003: a semismooth Newton method on the KKT conditions),
///     started with the bounds that x + d reaches or crosses held. A round minimises f on the face
///     with the held components at their bounds (one Cholesky factorisation), then holds every
///     free component that left the box at the bound it crossed and releases every held one whose
///     multiplier has the wrong sign; when nothing changes the face minimiser is the solution.
///     The last point y, projected onto the box, is taken if f(x) - f(y) >= sigma * m(1), i.e. if
///     it decreases f at least as much as (b) demands of a unit step.
///     (b) Otherwise: Armijo search along the projection arc, a = 1, beta, beta^2, ...: take the
///     first a with f(x) - f(x(a)) >= sigma * m(a), and set x = x(a).
///     Decreases f(y) - f(x) = grad' dy + 1/2 dy' H dy are computed from the step dy, not as a
///     difference of objective values, so they are accurate down to round-off.
/// One *iteration* (BoxQpInfo::iterations, capped by settings.max_iterations) is one Newton
/// system solved: a direction of step 3 or a round of step 4a.
///
/// ## Convergence
/// The right-hand side of the Armijo test is positive at any non-stationary x and the test holds
/// for all small enough a (Bertsekas 1982, Prop. 1), so f decreases strictly at every step.
/// Every limit point is stationary (Prop. 2); for a strictly convex f the iterates converge to
/// x*. A step (4a) is taken only if it decreases f by at least sigma m(1) >= sigma m(a) for every
/// a <= 1 (m is non-decreasing in a), more than any Armijo step must, so the argument of Prop. 2
/// (the decreases are summable, hence m -> 0, hence grad_F -> 0 and the I components approach
/// stationarity) is unchanged. The eps-active set with eps_k -> 0 identifies the optimal
/// active set in finitely many steps (Prop. 3); from then on the step on F is the exact
/// minimiser of f on the optimal face, the unit step is accepted and, for a quadratic, the method
/// terminates one step later, up to round-off.
/// Step (b) alone changes many bounds per step only where the projected unit step is accepted;
/// where the Newton step overshoots the box far and backtracking is needed (an ill-conditioned
/// H, a bang-bang MPC plan) it adds about one bound per step. The active-set rounds of (a) change
/// many bounds per round and typically reach the exact solution in a few rounds (the MPC's
/// cold-started bang-bang QP of size 40: 12 iterations instead of 29); they can cycle on a
/// general H, which is why they are only an accelerator of the globally convergent (b).
/// Warm-started from the solution of a nearby problem (the MPC's shifted plan), a solve
/// typically takes one iteration (0 if the warm start is optimal).
///
/// Cost: O(n^2) per iteration for the gradient and per line-search trial, plus O(n_F^3 / 3) for
/// each Cholesky factorisation of a free block (none when the block is the one factorised last).
/// The factorisation, and the certificate of the convexity check, are kept across solves while
/// H is bit-for-bit the H of the previous solve (a stored copy is compared, O(n^2)): the MPC's
/// constant Hessian is factorised once for all the steps whose active set does not change.
///
/// If the iteration cap is reached, or no step passes the Armijo test (round-off floor: the
/// tolerance is below what floating point can resolve for this problem), the solver returns
/// `QpStatus::max_iterations` with the last iterate, which is feasible and has the smallest
/// objective seen so far.
///
/// ## Input checks and failures
///   - `invalid_input`: H not square; g, lb, ub or x of another size than H; H of another size
///     than the workspace (`resize(n)`); a non-finite entry of H or g; a NaN in lb or ub,
///     lb_i > ub_i, lb_i = +inf or ub_i = -inf; H not symmetric within
///     settings.symmetry_tolerance * max(1, max|H_ij|); an invalid setting. x is left unchanged.
///   - `not_convex`: a diagonal entry H_ii <= 0, or a Cholesky pivot that is not positive
///     (relative to n * machine epsilon * H_jj) in the full H (when settings.check_convexity, the
///     default: one full factorisation per new H) or in a free block. x is then the current
///     (feasible) iterate. With check_convexity off, an indefinite H whose negative curvature lies
///     only in bounded directions may go undetected: switch it off only for a Hessian already
///     checked (the MPC checks its constant Hessian once, in init).
///
/// ## Memory
/// All workspace is allocated by the constructor or `resize(n)`; `solve` allocates nothing on the
/// heap provided H, g, lb, ub and x are (or bind without a copy to) column-major dense objects
/// with unit inner stride, e.g. `Eigen::MatrixXd`, `Eigen::VectorXd`, fixed-size matrices,
/// segments or columns. An expression such as `VectorXd::Constant(n, 1)` passed as lb would be
/// evaluated into a temporary by `Eigen::Ref`, which allocates.

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>

namespace formation {

/// Outcome of `BoxQp::solve`.
enum class QpStatus {
  solved = 0,      ///< KKT residual <= tolerance
  max_iterations,  ///< stopped before the tolerance (iteration cap or no further progress); x feasible
  not_convex,      ///< H is not (numerically) positive definite
  invalid_input,  ///< sizes, non-finite data, lb > ub, H not symmetric, bad settings
};

/// Human-readable name of a QpStatus.
inline const char* toString(QpStatus s) {
  switch (s) {
    case QpStatus::solved:
      return "solved";
    case QpStatus::max_iterations:
      return "max_iterations";
    case QpStatus::not_convex:
      return "not_convex";
    case QpStatus::invalid_input:
      return "invalid_input";
  }
  return "unknown";
}

/// Tuning of BoxQp. The defaults suit well-scaled problems (entries of H and g of order 1e-3..1e3).
template <class Scalar> struct BoxQpSettings {
  /// Maximum number of iterations per solve (see BoxQpInfo::iterations); >= 0.
  int max_iterations = 100;
  /// Stop when the KKT residual (see the file comment; units of the gradient) is <= this; >= 0.
  Scalar tolerance = Scalar(1e-9);
  /// H is symmetric if max|H_ij - H_ji| <= symmetry_tolerance * max(1, max|H_ij|); >= 0.
  Scalar symmetry_tolerance = Scalar(1e-10);
  /// Bertsekas' epsilon (units of x): a component within min(this, natural residual) of a bound,
  /// with the gradient pushing outward, is treated as active for the step; > 0.
  Scalar active_set_epsilon = Scalar(1e-3);
  /// Armijo sufficient-decrease fraction sigma, in (0, 1/2).
  Scalar armijo_sigma = Scalar(1e-4);
  /// Armijo step reduction factor beta, in (0, 1).
  Scalar armijo_beta = Scalar(0.5);
  /// Maximum number of step reductions per line search; >= 1.
  int max_line_search = 60;
  /// Rounds of the active-set refinement of the unit step (step 4a; 0 switches it off); >= 0.
  int max_refinements = 8;
  /// Factorise the full H to certify positive definiteness (once per new H: the certificate is
  /// kept while H is unchanged). Switch off only for a Hessian already known to be positive
  /// definite (see the file comment).
  bool check_convexity = true;
};

/// Diagnostics of the last `BoxQp::solve`.
template <class Scalar> struct BoxQpInfo {
  QpStatus status = QpStatus::invalid_input;
  /// Newton systems solved: projected-Newton directions plus active-set refinement rounds (each
  /// minimises f on one face); 0 if the warm start was already optimal. Capped by max_iterations.
  int iterations = 0;
  int factorizations = 0;     ///< Cholesky factorisations (of the full H or of free blocks)
  int line_search_steps = 0;  ///< total Armijo step reductions
  int refined_steps = 0;      ///< steps that took the active-set refinement (4a)
  Scalar kkt_residual = std::numeric_limits<Scalar>::infinity();  ///< max_i r_i at the returned x
  Scalar objective = std::numeric_limits<Scalar>::quiet_NaN();    ///< f(x) at the returned x
  int active_lower = 0;  ///< components with x_i == lb_i < ub_i at the returned x
  int active_upper = 0;  ///< components with lb_i < x_i == ub_i at the returned x
};

/// Dense box-constrained QP solver (Bertsekas' projected Newton with active-set acceleration);
/// `solve` is allocation-free. See the file comment.
template <class Scalar_> class BoxQp {
 public:
  using Scalar = Scalar_;
  using Index = Eigen::Index;
  using Matrix = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using Vector = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Settings = BoxQpSettings<Scalar>;
  using Info = BoxQpInfo<Scalar>;

  BoxQp() = default;
  /// Allocates the workspace for problems of size n.
  explicit BoxQp(Index n, const Settings& s = Settings()) : settings(s) { resize(n); }

  /// (Re)allocates the workspace for problems of size n >= 0. The only allocating member.
  void resize(Index n) {
    n_ = n < 0 ? 0 : n;
    factor_.resize(n_, n_);
    hessian_.resize(n_, n_);
    grad_.resize(n_);
    dir_.resize(n_);
    trial_.resize(n_);
    step_.resize(n_);
    h_step_.resize(n_);
    rhs_.resize(n_);
    free_idx_.resize(n_);
    free_mask_.resize(n_);
    sub_mask_.resize(n_);
    factored_mask_.resize(n_);
    factor_valid_ = false;
    certified_ = false;
    have_hessian_ = false;
  }

  /// Problem size the workspace is allocated for.
  Index size() const { return n_; }

  /// Solves the QP, warm-started from x (projected onto the box), and leaves the result in x.
  /// See the file comment for the algorithm, the stopping test and the failure modes.
  /// Allocates nothing on the heap.
  QpStatus solve(const Eigen::Ref<const Matrix>& H, const Eigen::Ref<const Vector>& g,
                 const Eigen::Ref<const Vector>& lb, const Eigen::Ref<const Vector>& ub,
                 Eigen::Ref<Vector> x) {
    info_ = Info();
    const Index n = H.rows();
    if (H.cols() != n || g.size() != n || lb.size() != n || ub.size() != n || x.size() != n ||
        n != n_ || !settingsValid())
      return finish(QpStatus::invalid_input);

    // ---- data checks: is H the one of the previous solve (then it passed them)? finiteness,
    // symmetry, the box ----
    const bool same_hessian = have_hessian_ && (H.array() == hessian_.array()).all();
    if (!same_hessian) {
      have_hessian_ = factor_valid_ = certified_ = false;  // the cache belongs to another H
      Scalar h_max = 0;
      for (Index j = 0; j < n; ++j)
        for (Index i = 0; i < n; ++i) {
          const Scalar v = H(i, j);
          if (!std::isfinite(v)) return finish(QpStatus::invalid_input);
          h_max = std::max(h_max, std::abs(v));
        }
      const Scalar sym_tol = settings.symmetry_tolerance * std::max(Scalar(1), h_max);
      for (Index j = 0; j < n; ++j)
        for (Index i = 0; i < j; ++i)
          if (std::abs(H(i, j) - H(j, i)) > sym_tol) return finish(QpStatus::invalid_input);
      hessian_ = H;
      have_hessian_ = true;
    }
    const Scalar inf = std::numeric_limits<Scalar>::infinity();
    for (Index i = 0; i < n; ++i) {
      if (!std::isfinite(g(i)) || std::isnan(lb(i)) || std::isnan(ub(i)) || lb(i) > ub(i) ||
          lb(i) == inf || ub(i) == -inf)
        return finish(QpStatus::invalid_input);
    }

    // Warm start: non-finite components -> 0, then project onto the box (exactly feasible).
    for (Index i = 0; i < n; ++i) {
      Scalar v = std::isfinite(x(i)) ? x(i) : Scalar(0);
      x(i) = std::min(std::max(v, lb(i)), ub(i));
    }

    for (Index i = 0; i < n; ++i)
      if (!(H(i, i) > 0)) return finish(QpStatus::not_convex, H, g, lb, ub, x);

    if (settings.check_convexity && !certified_) {
      sub_mask_.setOnes();
      if (!factorFree(H, sub_mask_)) return finish(QpStatus::not_convex, H, g, lb, ub, x);
      certified_ = true;
    }

    // ---- projected Newton iterations ----
    for (;;) {
      grad_.noalias() = H * x;
      grad_ += g;
      info_.kkt_residual = kktResidual(lb, ub, x);
      if (info_.kkt_residual <= settings.tolerance)
        return finish(QpStatus::solved, H, g, lb, ub, x, true);
      if (info_.iterations >= settings.max_iterations)
        return finish(QpStatus::max_iterations, H, g, lb, ub, x, true);
      ++info_.iterations;

      // Step 2: natural residual and the eps-active set.
      Scalar w = 0;
      for (Index i = 0; i < n; ++i) {
        const Scalar p = std::min(std::max(x(i) - grad_(i), lb(i)), ub(i));
        w = std::max(w, std::abs(x(i) - p));
      }
      const Scalar eps_k = std::min(settings.active_set_epsilon, w);
      for (Index i = 0; i < n; ++i) {
        const bool fixed = lb(i) == ub(i);
        const bool near_lower = x(i) - lb(i) <= eps_k && grad_(i) > 0;
        const bool near_upper = ub(i) - x(i) <= eps_k && grad_(i) < 0;
        free_mask_(i) = (fixed || near_lower || near_upper) ? 0 : 1;
      }

      // Step 3: direction. Newton on F (factor re-used while F is unchanged), scaled gradient on I.
      if (!factorFree(H, free_mask_)) return finish(QpStatus::not_convex, H, g, lb, ub, x);
      const Index nf = nfree_;
      for (Index k = 0; k < nf; ++k) rhs_(k) = -grad_(free_idx_(k));
      solveFactored(nf);
      Scalar model_free = 0;  // sum_{F} grad_i (-d_i) = grad_F' H_FF^{-1} grad_F > 0
      for (Index i = 0; i < n; ++i) {
        if (free_mask_(i)) continue;
        dir_(i) = lb(i) == ub(i) ? Scalar(0) : -grad_(i) / H(i, i);
      }
      for (Index k = 0; k < nf; ++k) {
        const Index i = free_idx_(k);
        dir_(i) = rhs_(k);
        model_free -= grad_(i) * rhs_(k);
      }
      Scalar model_unit = model_free;  // the Armijo model of the unit step
      bool overshoot = false;          // the Newton step leaves the box on F
      for (Index i = 0; i < n; ++i) {
        const Scalar v = x(i) + dir_(i);
        if (free_mask_(i))
          overshoot = overshoot || v < lb(i) || v > ub(i);
        else
          model_unit -= grad_(i) * (std::min(std::max(v, lb(i)), ub(i)) - x(i));
      }

      // Step 4a: active-set refinement of the unit step, accepted on sufficient decrease.
      if (overshoot && settings.max_refinements > 0 && info_.iterations < settings.max_iterations) {
        const int found = refine(H, g, lb, ub, x);
        if (found > 0) {
          for (Index i = 0; i < n; ++i) step_(i) = trial_(i) - x(i);
          h_step_.noalias() = H * step_;
          const Scalar df = grad_.dot(step_) + Scalar(0.5) * step_.dot(h_step_);
          if (df < 0 && -df >= settings.armijo_sigma * model_unit) {
            x = trial_;
            ++info_.refined_steps;
            continue;
          }
        } else if (found < 0) {
          return finish(QpStatus::not_convex, H, g, lb, ub, x);
        }
      }

      // Step 4b: Armijo search along the projection arc.
      Scalar alpha = 1;
      bool accepted = false;
      for (int ls = 0; ls <= settings.max_line_search; ++ls) {
        Scalar model_active = 0;
        for (Index i = 0; i < n; ++i) {
          trial_(i) = std::min(std::max(x(i) + alpha * dir_(i), lb(i)), ub(i));
          step_(i) = trial_(i) - x(i);
          if (!free_mask_(i)) model_active -= grad_(i) * step_(i);
        }
        h_step_.noalias() = H * step_;
        const Scalar df = grad_.dot(step_) + Scalar(0.5) * step_.dot(h_step_);
        const Scalar model = alpha * model_free + model_active;
        if (df < 0 && -df >= settings.armijo_sigma * model) {
          accepted = true;
          break;
        }
        alpha *= settings.armijo_beta;
        ++info_.line_search_steps;
      }
      if (!accepted) return finish(QpStatus::max_iterations, H, g, lb, ub, x);
      x = trial_;
    }
  }

  /// Diagnostics of the last solve.
  const Info& info() const { return info_; }

  /// Settings used by `solve`; may be changed between solves.
  Settings settings;

 private:
  bool settingsValid() const {
    const Settings& s = settings;
    return s.max_iterations >= 0 && s.tolerance >= 0 && std::isfinite(s.tolerance) &&
           s.symmetry_tolerance >= 0 && std::isfinite(s.symmetry_tolerance) &&
           s.active_set_epsilon > 0 && s.armijo_sigma > 0 && s.armijo_sigma < Scalar(0.5) &&
           s.armijo_beta > 0 && s.armijo_beta < 1 && s.max_line_search >= 1 &&
           s.max_refinements >= 0;
  }

  /// Strict-classification KKT residual (file comment) at x, from grad_.
  Scalar kktResidual(const Eigen::Ref<const Vector>& lb, const Eigen::Ref<const Vector>& ub,
                     const Eigen::Ref<Vector>& x) const {
    Scalar r = 0;
    for (Index i = 0; i < n_; ++i) {
      Scalar ri;
      if (lb(i) == ub(i))
        ri = 0;
      else if (x(i) == lb(i))
        ri = std::max(Scalar(0), -grad_(i));
      else if (x(i) == ub(i))
        ri = std::max(Scalar(0), grad_(i));
      else
        ri = std::abs(grad_(i));
      r = std::max(r, ri);
    }
    return r;
  }

  /// Upper Cholesky factor U (U'U = H_FF) of the free block selected by `mask`, in the top-left
  /// corner of factor_, its index list in free_idx_ and its size in nfree_. Re-uses the factor
  /// when the mask is the one already factorised (same H). Returns false on a non-positive pivot.
  bool factorFree(const Eigen::Ref<const Matrix>& H,
                  const Eigen::Matrix<int, Eigen::Dynamic, 1>& mask) {
    Index nf = 0;
    for (Index i = 0; i < n_; ++i)
      if (mask(i)) free_idx_(nf++) = i;
    nfree_ = nf;
    if (factor_valid_ && mask == factored_mask_) return true;
    ++info_.factorizations;
    factor_valid_ = false;
    const Scalar pivot_tol = std::numeric_limits<Scalar>::epsilon() * static_cast<Scalar>(nf);
    for (Index j = 0; j < nf; ++j) {
      const Index fj = free_idx_(j);
      for (Index k = 0; k < j; ++k) {
        const Scalar s = H(free_idx_(k), fj) - factor_.col(k).head(k).dot(factor_.col(j).head(k));
        factor_(k, j) = s / factor_(k, k);
      }
      const Scalar hjj = H(fj, fj);
      const Scalar d = hjj - factor_.col(j).head(j).squaredNorm();
      if (!(d > pivot_tol * hjj)) return false;
      factor_(j, j) = std::sqrt(d);
    }
    factored_mask_ = mask;
    factor_valid_ = true;
    return true;
  }

  /// Active-set refinement (file comment, step 4a): primal-dual active-set rounds started from
  /// the bounds the unit step x + d crosses. Leaves a feasible candidate in trial_ and returns 1,
  /// or returns -1 on a non-positive pivot. Overwrites step_, h_step_, rhs_, sub_mask_.
  int refine(const Eigen::Ref<const Matrix>& H, const Eigen::Ref<const Vector>& g,
             const Eigen::Ref<const Vector>& lb, const Eigen::Ref<const Vector>& ub,
             const Eigen::Ref<Vector>& x) {
    // Initial sets: the components the unit step takes to or past a bound are held there.
    for (Index i = 0; i < n_; ++i) {
      const Scalar v = x(i) + dir_(i);
      sub_mask_(i) = 0;
      if (lb(i) == ub(i) || v <= lb(i))
        trial_(i) = lb(i);
      else if (v >= ub(i))
        trial_(i) = ub(i);
      else
        trial_(i) = x(i), sub_mask_(i) = 1;
    }
    for (int round = 0; round < settings.max_refinements; ++round) {
      if (info_.iterations >= settings.max_iterations) break;
      ++info_.iterations;
      // Minimiser z of f on the face: the held components fixed, the free ones unconstrained.
      if (!factorFree(H, sub_mask_)) return -1;
      const Index nf = nfree_;
      step_.noalias() = H * trial_;
      step_ += g;
      for (Index k = 0; k < nf; ++k) rhs_(k) = -step_(free_idx_(k));
      solveFactored(nf);
      for (Index k = 0; k < nf; ++k) trial_(free_idx_(k)) += rhs_(k);
      h_step_.noalias() = H * trial_;  // gradient at z
      h_step_ += g;
      // New sets: free components outside the box are held at the bound they cross; held ones
      // whose multiplier has the wrong sign are released.
      bool changed = false;
      for (Index i = 0; i < n_; ++i) {
        if (lb(i) == ub(i)) continue;
        if (sub_mask_(i)) {
          if (trial_(i) < lb(i))
            sub_mask_(i) = 0, trial_(i) = lb(i), changed = true;
          else if (trial_(i) > ub(i))
            sub_mask_(i) = 0, trial_(i) = ub(i), changed = true;
        } else if ((trial_(i) == lb(i) && h_step_(i) < 0) ||
                   (trial_(i) == ub(i) && h_step_(i) > 0)) {
          sub_mask_(i) = 1, changed = true;
        }
      }
      if (!changed) break;  // z is feasible with multipliers of the right sign: the optimum
    }
    for (Index i = 0; i < n_; ++i) trial_(i) = std::min(std::max(trial_(i), lb(i)), ub(i));
    return 1;
  }

  /// rhs_.head(nf) <- H_FF^{-1} rhs_.head(nf) with the factor of factorFree.
  void solveFactored(Index nf) {
    for (Index k = 0; k < nf; ++k)  // U' y = b
      rhs_(k) = (rhs_(k) - factor_.col(k).head(k).dot(rhs_.head(k))) / factor_(k, k);
    for (Index k = nf - 1; k >= 0; --k) {  // U d = y
      rhs_(k) /= factor_(k, k);
      rhs_.head(k) -= rhs_(k) * factor_.col(k).head(k);
    }
  }

  QpStatus finish(QpStatus s) {
    info_.status = s;
    return s;
  }

  QpStatus finish(QpStatus s, const Eigen::Ref<const Matrix>& H, const Eigen::Ref<const Vector>& g,
                  const Eigen::Ref<const Vector>& lb, const Eigen::Ref<const Vector>& ub,
                  const Eigen::Ref<Vector>& x, bool gradient_current = false) {
    if (!gradient_current) {
      grad_.noalias() = H * x;
      grad_ += g;
      info_.kkt_residual = kktResidual(lb, ub, x);
    }
    info_.objective = Scalar(0.5) * x.dot(grad_ + g);
    info_.active_lower = info_.active_upper = 0;
    for (Index i = 0; i < n_; ++i) {
      if (lb(i) == ub(i)) continue;
      if (x(i) == lb(i)) ++info_.active_lower;
      if (x(i) == ub(i)) ++info_.active_upper;
    }
    info_.status = s;
    return s;
  }

  Index n_ = 0;
  Matrix factor_;   // upper Cholesky factor of the current free block (top-left nf x nf)
  Matrix hessian_;  // copy of the H of the last solve: the factor cache is valid only for it
  Vector grad_, dir_, trial_, step_, h_step_, rhs_;
  Eigen::Matrix<Index, Eigen::Dynamic, 1> free_idx_;
  Eigen::Matrix<int, Eigen::Dynamic, 1> free_mask_, sub_mask_, factored_mask_;
  Index nfree_ = 0;
  bool factor_valid_ = false;  // factor_ holds the factor of the block factored_mask_ of hessian_
  bool certified_ = false;     // hessian_ passed the full positive-definiteness check
  bool have_hessian_ = false;
  Info info_;
};

using BoxQpd = BoxQp<double>;
using BoxQpf = BoxQp<float>;

}  // namespace formation
