#pragma once
/// \file mpc_position.hpp
/// Receding-horizon linear MPC position loop ("mpc"), a baseline for the paper's RBF-BSMC.
///
/// ## Prediction model
/// The nominal translational dynamics of eq. 8 with the disturbance unknown (taken as zero, as
/// the paper's controllers do without an estimator): xi_dd = U. Per axis a double integrator,
/// state z = [p; v], discretised exactly with a zero-order hold of the input over the
/// prediction step h = `prediction_dt`:
///     z_{k+1} = A z_k + B u_k,   A = [1 h; 0 1],   B = [h^2/2; h].
/// Condensed (the states eliminated), for k = 1..N (N = `horizon`):
///     p_k = p_0 + k h v_0 + sum_{j<k} h^2 (k - j - 1/2) u_j,   v_k = v_0 + h sum_{j<k} u_j.
///
/// ## Reference over the horizon
/// The loop sees only the current xi_d, xi_d_dot, xi_d_ddot, so the reference is extrapolated
/// with constant acceleration a_d: r_p(k) = xi_d + k h xi_d_dot + (k h)^2 a_d / 2,
/// r_v(k) = xi_d_dot + k h a_d. Because the model is exact for a constant input, the input
/// sequence u_j = a_d reproduces this reference exactly; writing u = a_d 1 + w, the predicted
/// errors are e_k = A^k [e_p; e_v] + Gamma_k w, with e_p = xi - xi_d, e_v = xi_dot - xi_d_dot.
///
/// ## Cost and constraints (per axis)
///     J = sum_{k=1}^{N-1} e_k' Q e_k + e_N' P e_N + r sum_{k=0}^{N-1} (u_k - a_d)^2,
///     Q = diag(q_position, q_velocity),   P = terminal_weight * P_inf,
///     u_min <= u_k <= u_max   (every step of the horizon).
/// The input is penalised relative to the reference acceleration, the usual tracking choice: a
/// reference moving with any constant acceleration is then tracked without offset (on the
/// nominal model). P_inf is the stabilising solution of the discrete algebraic Riccati equation
/// of (A, B, Q, r), computed in `init`; with terminal_weight = 1 the *unconstrained* MPC equals
/// the infinite-horizon LQR for every horizon, so the horizon matters only through the bounds.
///
/// ## The QP
/// The weights are the same for the three axes and the axes do not interact (the bounds are a
/// box on each component), so the problem splits into three independent QPs of size N in the
/// inputs of one axis:
///     minimize 1/2 u' H u + g' u  s.t. u_min(a) <= u <= u_max(a),
///     H = sum_k Gamma_k' W_k Gamma_k + r I       (W_k = Q for k < N, P for k = N),
///     g = G [e_p; e_v] - a_d H 1,   G = sum_k Gamma_k' W_k A^k.
/// H and G are constant (built in `init`); each step only forms g (O(N)) and runs BoxQp
/// (qp_box.hpp), warm-started from the previous plan shifted by one control step (by
/// dt / prediction_dt prediction steps, linearly interpolated; for dt == prediction_dt this is
/// the classic shift by one). The output is the first input of each axis' plan.
///
/// ## Default weights: the same linear loop as the paper's BSMC
/// With h = 0.1 s, q_position = 100, q_velocity = 29, r_input = 0.35 and terminal_weight = 1,
/// the LQR gain (= the unconstrained MPC's first input) is exactly (to round-off; P_inf is then
/// [700 65; 65 56.75])
///     u_0 = a_d - 10 e_p - 7 e_v,
/// i.e. the closed loop on the nominal plant is e_dd + 7 e_d + 10 e = 0, poles -2 and -5: the same
/// as the linear part of the BSMC position loop with the paper's gains (lambda = 3, gamma = 2,
/// c2 = 2; see smc_position.hpp). (100 and 29 are the continuous-time LQR weights giving these
/// gains with r = 1; r = 0.35 gives them exactly for the 0.1 s discretisation. Another
/// prediction_dt changes the gains: re-tune r_input.) Applied every control step (0.01 s), the
/// closed loop is the continuous one above. The MPC then differs from BSMC by the bounds and the
/// missing switching term: under a constant disturbance D (as acceleration) its steady-state
/// error is D / 10 per axis while unsaturated (BSMC: (D - c1) / 10).
/// The gains of the unconstrained law are kept in State (k_position, k_velocity).
///
/// ## Default bounds: a real ~1 kg quadrotor
/// U is the acceleration command before gravity compensation: the thrust is m |U + g e3| and
/// the tilt atan(|U_xy| / (U_z + g)) (converter, eq. 19). Defaults, with
/// g = 9.81 m/s^2 (fixed; not the scenario's gravity):
///   - vertical: U_z in [-0.8 g, +1.0 g] = [-7.848, 9.81] m/s^2, i.e. the thrust stays between
///     0.2 and 2 times the weight (a thrust-to-weight ratio of 2 is typical of small quadrotors;
///     the lower limit keeps the rotors spinning and the attitude controllable);
///   - horizontal: |U_x|, |U_y| <= g tan(35 deg) = 6.869 m/s^2, the acceleration of a 35 deg
///     tilt at hover thrust.
/// A box cannot express the coupling (tilt and total thrust depend on all three components);
/// these bounds keep the tilt <= 35 deg at hover thrust and the thrust <= ~2.2 times the weight at
/// the corners. Disturbances larger than the bounds (the paper's scenarios reach 15 m/s^2 on a
/// 1 kg vehicle) cannot be rejected by a controller that respects them; widen the bounds in the
/// scenario (gains.mpc) for a comparison with the unbounded controllers.
///
/// ## Status
/// `ok` when all three QPs are solved; `solver_max_iterations` when one stops at its cap (U is
/// then its best iterate, which is feasible); `solver_failed` when one fails (with valid
/// parameters only for non-finite inputs: the QP data are then invalid; U is the unconstrained
/// law clamped to the bounds, or the clamped reference acceleration, or the clamped 0, whichever
/// is first finite). `iterations` is the sum over the three axes of the BoxQp iterations.
/// U is within [u_min, u_max] in every case. `update` allocates nothing; BoxQp keeps the
/// factorisation of the constant H across steps while the active set does not change, so an
/// unconstrained step costs O(N^2) per axis.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include "formation/fields.hpp"
#include "formation/position_loop.hpp"
#include "formation/qp_box.hpp"
#include "formation/types.hpp"

namespace formation {

template <class Scalar_> struct MpcPositionController {
  using Scalar = Scalar_;
  using MatrixX = Eigen::Matrix<Scalar, Eigen::Dynamic, Eigen::Dynamic>;
  using VectorX = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
  using Mat2 = Eigen::Matrix<Scalar, 2, 2>;
  using Vec2 = Eigen::Matrix<Scalar, 2, 1>;

  static constexpr bool has_estimator = false;
  static constexpr const char* name = "mpc";

  /// g tan(35 deg) [m/s^2]: the horizontal acceleration of a 35 deg tilt at hover thrust.
  static Scalar horizontalLimit() {
    return Scalar(9.81) * std::tan(Scalar(35) * Scalar(M_PI) / Scalar(180));
  }

  /// Tuning. See the file comment for the defaults' justification.
  struct Params {
    int horizon = 20;                    ///< N, prediction steps (>= 1)
    Scalar prediction_dt = Scalar(0.1);  ///< h, prediction step [s] (> 0); look-ahead N h = 2 s
    /// Weight on the squared position error [(m/s^2)^2 / m^2 = 1/s^4, relative to r_input] (>= 0).
    Scalar q_position = Scalar(100);
    /// Weight on the squared velocity error [(m/s^2)^2 / (m/s)^2 = 1/s^2, relative] (>= 0).
    Scalar q_velocity = Scalar(29);
    /// Weight on the squared input deviation (u - xi_d_ddot)^2 [1] (> 0: makes H positive definite).
    Scalar r_input = Scalar(0.35);
    /// Terminal weight P = terminal_weight * P_inf (P_inf: LQR cost-to-go of the stage cost) [1]
    /// (>= 0). 1: the unconstrained MPC is the infinite-horizon LQR; 0: no terminal cost.
    Scalar terminal_weight = Scalar(1);
    /// Lower bound on each component of U [m/s^2] (may be -inf).
    Vec3<Scalar> u_min = Vec3<Scalar>(-horizontalLimit(), -horizontalLimit(), Scalar(-0.8 * 9.81));
    /// Upper bound on each component of U [m/s^2] (may be +inf).
    Vec3<Scalar> u_max = Vec3<Scalar>(horizontalLimit(), horizontalLimit(), Scalar(1.0 * 9.81));
    int max_iterations = 50;          ///< BoxQp iteration cap per axis and step (>= 0)
    Scalar tolerance = Scalar(1e-9);  ///< BoxQp KKT tolerance [units of the QP gradient] (> 0)
    bool warm_start = true;           ///< start each QP from the shifted previous plan

    /// `gains.mpc`: the keys (fields.hpp); u_min and u_max (u_min below u_max on every axis)
    /// are read and checked by hand.
    friend constexpr auto fields(Tag<Params>) {
      using S = Params;
      return std::make_tuple(
          field("horizon", &S::horizon, rules::mpc_horizon, "", "N, prediction steps"),
          field("prediction_dt", &S::prediction_dt, rules::positive, "s", "h, prediction step"),
          field("q_position", &S::q_position, rules::nonnegative, "1/s^4",
                "weight on the squared position error"),
          field("q_velocity", &S::q_velocity, rules::nonnegative, "1/s^2",
                "weight on the squared velocity error"),
          field("r_input", &S::r_input, rules::positive, "",
                "weight on the squared input deviation"),
          field("terminal_weight", &S::terminal_weight, rules::nonnegative, "",
                "P = terminal_weight * P_inf"),
          field("u_min", &S::u_min, rules::finite, "m/s^2", "lower bound on each component of U")
              .byHand(),
          field("u_max", &S::u_max, rules::finite, "m/s^2", "upper bound on each component of U")
              .byHand(),
          field("max_iterations", &S::max_iterations, rules::mpc_max_iterations, "",
                "QP iteration cap per axis and step"),
          field("tolerance", &S::tolerance, rules::positive, "", "QP KKT tolerance"),
          field("warm_start", &S::warm_start, "", "start each QP from the shifted previous plan"));
    }
  };

  /// Precomputed matrices, workspace and warm start. Everything is sized in `init`.
  struct State {
    int horizon = 0;                             ///< N
    Scalar prediction_dt = 0;                    ///< h [s]
    Mat2 A = Mat2::Identity();                   ///< ZOH transition
    Vec2 B = Vec2::Zero();                       ///< ZOH input
    Mat2 Q = Mat2::Zero();                       ///< stage weight on [e_p; e_v]
    Mat2 P = Mat2::Zero();                       ///< terminal weight (terminal_weight * P_inf)
    MatrixX H;                                   ///< N x N condensed Hessian (all axes)
    Eigen::Matrix<Scalar, Eigen::Dynamic, 2> G;  ///< g = G [e_p; e_v] - a_d H 1
    VectorX H_ones;                              ///< H 1
    Scalar k_position =
        0;  ///< unconstrained law u_0 = a_d - k_position e_p - k_velocity e_v [1/s^2]
    Scalar k_velocity = 0;            ///< [1/s]
    std::array<VectorX, 3> plan;      ///< current input plan per axis [m/s^2] (the warm start)
    std::array<VectorX, 3> gradient;  ///< linear term g of the last QP per axis
    std::array<VectorX, 3> lower;     ///< box of each axis' QP (constant u_min(a))
    std::array<VectorX, 3> upper;     ///< (constant u_max(a))
    std::array<BoxQpInfo<Scalar>, 3> qp_info;  ///< diagnostics of the last QP per axis
    BoxQp<Scalar> qp;                          ///< solver workspace (shared by the axes)
    bool has_plan = false;  ///< a previous plan exists (false until the first update)
  };

  /// Builds the condensed QP. Throws std::invalid_argument on invalid parameters. Allocates.
  static State init(const Params& p, std::uint64_t /*seed*/ = 0) {
    validate(p);
    State st;
    const int N = p.horizon;
    const Scalar h = p.prediction_dt;
    st.horizon = N;
    st.prediction_dt = h;
    st.A << 1, h, 0, 1;
    st.B << h * h / 2, h;
    st.Q << p.q_position, 0, 0, p.q_velocity;
    st.P = p.terminal_weight * riccati(st.A, st.B, st.Q, p.r_input);

    // Gamma_k (2 x N) maps w to the predicted error at step k; accumulate H and G.
    st.H = MatrixX::Identity(N, N) * p.r_input;
    st.G.setZero(N, 2);
    Eigen::Matrix<Scalar, 2, Eigen::Dynamic> gamma(2, N);
    Mat2 Ak = Mat2::Identity();
    for (int k = 1; k <= N; ++k) {
      gamma.setZero();
      for (int j = 0; j < k; ++j) {
        gamma(0, j) = h * h * (Scalar(k - j) - Scalar(0.5));
        gamma(1, j) = h;
      }
      Ak = st.A * Ak;  // A^k
      const Mat2& W = k < N ? st.Q : st.P;
      st.H.noalias() += gamma.transpose() * W * gamma;
      st.G.noalias() += gamma.transpose() * W * Ak;
    }
    st.H = Scalar(0.5) * (st.H + st.H.transpose()).eval();  // exactly symmetric
    st.H_ones = st.H * VectorX::Ones(N);

    Eigen::LLT<MatrixX> llt(st.H);
    if (llt.info() != Eigen::Success)
      throw std::invalid_argument("mpc: the condensed Hessian is not positive definite");
    const Eigen::Matrix<Scalar, Eigen::Dynamic, 2> K = llt.solve(st.G);
    st.k_position = K(0, 0);
    st.k_velocity = K(0, 1);

    st.qp.resize(N);
    st.qp.settings.max_iterations = p.max_iterations;
    st.qp.settings.tolerance = p.tolerance;
    st.qp.settings.check_convexity = false;  // H is constant and certified by the LLT above
    for (int a = 0; a < 3; ++a) {
      st.lower[a] = VectorX::Constant(N, p.u_min(a));
      st.upper[a] = VectorX::Constant(N, p.u_max(a));
      st.gradient[a] = VectorX::Zero(N);
      st.plan[a] = VectorX::Constant(N, clamp(Scalar(0), p.u_min(a), p.u_max(a)));
    }
    st.has_plan = false;
    return st;
  }

  /// One control step: solves the three QPs and returns the first input. Allocates nothing.
  static void update(const Params& p, State& st, const PositionLoopInput<Scalar>& in,
                     PositionLoopOutput<Scalar>& out) {
    const Eigen::Index N = st.horizon;
    out.D_hat.setZero();
    out.s.setZero();
    out.status = ControlStatus::ok;
    out.iterations = 0;

    // Warm start: shift the previous plan by dt / h prediction steps (linear interpolation,
    // the last input held), or restart from the reference acceleration.
    Scalar shift = 0;
    if (std::isfinite(in.dt) && in.dt > 0) shift = in.dt / st.prediction_dt;
    const bool warm = p.warm_start && st.has_plan;
    const Scalar whole = std::floor(shift);
    const Eigen::Index m = whole < Scalar(N) ? static_cast<Eigen::Index>(whole) : N;
    const Scalar frac = shift - whole;

    for (int a = 0; a < 3; ++a) {
      const Scalar e_p = in.position(a) - in.reference.position(a);
      const Scalar e_v = in.velocity(a) - in.reference.velocity(a);
      const Scalar a_d = in.reference.acceleration(a);
      VectorX& u = st.plan[a];
      if (warm) {
        for (Eigen::Index k = 0; k < N; ++k) {
          const Eigen::Index i0 = std::min(k + m, N - 1), i1 = std::min(k + m + 1, N - 1);
          u(k) = (1 - frac) * u(i0) + frac * u(i1);  // reads indices >= k: in place is safe
        }
      } else {
        u.setConstant(std::isfinite(a_d) ? a_d : Scalar(0));
      }
      st.gradient[a] = st.G.col(0) * e_p + st.G.col(1) * e_v - a_d * st.H_ones;

      const QpStatus qs = st.qp.solve(st.H, st.gradient[a], st.lower[a], st.upper[a], u);
      st.qp_info[a] = st.qp.info();
      out.iterations += st.qp.info().iterations;
      if (qs == QpStatus::solved || qs == QpStatus::max_iterations) {
        out.U(a) = clamp(u(0), p.u_min(a), p.u_max(a));  // feasible already: a no-op guard
        if (qs == QpStatus::max_iterations && out.status == ControlStatus::ok)
          out.status = ControlStatus::solver_max_iterations;
      } else {
        // Fallback: the unconstrained law, clamped (NaN-safe), and a constant plan.
        Scalar u0 = a_d - st.k_position * e_p - st.k_velocity * e_v;
        if (!std::isfinite(u0)) u0 = std::isfinite(a_d) ? a_d : Scalar(0);
        out.U(a) = clamp(u0, p.u_min(a), p.u_max(a));
        u.setConstant(out.U(a));
        out.status = ControlStatus::solver_failed;
      }
    }
    st.has_plan = true;
  }

  /// The stabilising solution of the discrete algebraic Riccati equation
  /// P = Q + A'PA - A'PB (r + B'PB)^{-1} B'PA, by fixed-point iteration from P = Q (monotone and
  /// convergent for the controllable double integrator with r > 0).
  static Mat2 riccati(const Mat2& A, const Vec2& B, const Mat2& Q, Scalar r) {
    Mat2 P = Q;
    for (int it = 0; it < 100000; ++it) {
      const Vec2 PB = P * B;
      const Scalar s = r + B.dot(PB);
      const Vec2 BtPA = A.transpose() * PB;  // (B'PA)'
      Mat2 next = Q + A.transpose() * P * A - BtPA * BtPA.transpose() / s;
      next = Scalar(0.5) * (next + next.transpose()).eval();
      const Scalar change = (next - P).cwiseAbs().maxCoeff();
      P = next;
      if (change <= Scalar(64) * std::numeric_limits<Scalar>::epsilon() * P.cwiseAbs().maxCoeff())
        break;
    }
    return P;
  }

 private:
  static Scalar clamp(Scalar v, Scalar lo, Scalar hi) { return std::min(std::max(v, lo), hi); }

  static void validate(const Params& p) {
    auto fail = [](const std::string& what) { throw std::invalid_argument("mpc: " + what); };
    if (p.horizon < 1) fail("horizon must be an integer >= 1");
    if (!(std::isfinite(p.prediction_dt) && p.prediction_dt > 0)) fail("prediction_dt must be > 0");
    if (!(std::isfinite(p.q_position) && p.q_position >= 0)) fail("q_position must be >= 0");
    if (!(std::isfinite(p.q_velocity) && p.q_velocity >= 0)) fail("q_velocity must be >= 0");
    if (!(std::isfinite(p.r_input) && p.r_input > 0)) fail("r_input must be > 0");
    if (!(std::isfinite(p.terminal_weight) && p.terminal_weight >= 0))
      fail("terminal_weight must be >= 0");
    for (int a = 0; a < 3; ++a) {
      const Scalar lo = p.u_min(a), hi = p.u_max(a);
      if (std::isnan(lo) || std::isnan(hi) || !(lo <= hi) ||
          lo == std::numeric_limits<Scalar>::infinity() ||
          hi == -std::numeric_limits<Scalar>::infinity())
        fail("u_min must be <= u_max (component " + std::to_string(a) + ")");
    }
    if (p.max_iterations < 0) fail("max_iterations must be >= 0");
    if (!(std::isfinite(p.tolerance) && p.tolerance > 0)) fail("tolerance must be > 0");
  }
};

using Mpcd = MpcPositionController<double>;
using Mpcf = MpcPositionController<float>;

}  // namespace formation
