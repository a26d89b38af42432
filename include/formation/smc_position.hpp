#pragma once
/// \file smc_position.hpp
/// Classic first-order sliding-mode position loop ("smc"), a baseline for the paper's RBF-BSMC.
///
/// ## Law (per axis, world frame)
///     e = xi - xi_d,   s = e_dot + lambda e,
///     U = xi_d_ddot - lambda e_dot - k_s sg(s, epsilon) - k_p s,
/// a constant-plus-proportional reaching law with a boundary layer of half-width epsilon (sg is
/// the saturation of types.hpp, as in the paper after eq. 8). No disturbance estimate.
///
/// ## Closed loop (nominal plant xi_dd = U + D, eq. 8)
/// e_dd = U + D - xi_d_ddot = -lambda e_dot - k_s sg(s) - k_p (e_dot + lambda e) + D, so
///     s_dot = -k_p s - k_s sg(s) + D,
///     e_dd + (lambda + k_p) e_dot + lambda k_p e = -k_s sg(s) + D:
/// linear error dynamics with poles -lambda and -k_p outside the switching term.
/// Constant D (per axis): the equilibrium has e_dot = 0, s = lambda e. Outside the boundary
/// layer (lambda e > epsilon, sg = 1) lambda k_p e = D - k_s, so for D > k_s + k_p epsilon
///     e_ss = (D - k_s) / (k_p lambda)
/// (symmetrically for D < -(k_s + k_p epsilon)). For |D| <= k_s + k_p epsilon the equilibrium is
/// inside the layer (sg(s) = s / epsilon): e_ss = D / (lambda (k_p + k_s / epsilon)).
///
/// ## Defaults: a like-for-like comparison with the paper's BSMC
/// The BSMC position loop (bsmc_position.hpp; eq. 6: v = xi_d_dot - lambda e, eq. 9:
/// s = gamma e + xi_dot - v, eqs. 13-15: U = v_dot - gamma (xi_dot - xi_d_dot) - D_hat -
/// (c1 sg(s) + c2 s)) has, with D_hat = 0,
///     s = e_dot + (lambda + gamma) e,   U = xi_d_ddot - (lambda + gamma) e_dot - c1 sg(s) - c2 s,
///     e_dd + (lambda + gamma + c2) e_dot + c2 (lambda + gamma) e = -c1 sg(s) + D,
/// with the paper's lambda = 3, gamma = 2, c1 = c2 = 2, eps = 0.05: e_dd + 7 e_dot + 10 e, poles
/// -2 and -5, and e_ss = (D - c1) / (c2 (lambda + gamma)) = (D - 2) / 10.
/// Matching it: the SMC polynomial is (p + lambda)(p + k_p), so {lambda, k_p} = {2, 5}, and the
/// switching gain k_s = c1 = 2 with the same epsilon = 0.05. Both assignments give the same
/// polynomial and the same steady state e_ss = (D - 2) / 10. But lambda = 5, k_p = 2 makes the SMC
/// law *identical* to BSMC without its estimator (the BSMC loop is an SMC on the surface
/// e_dot + (lambda + gamma) e with reaching gains c1, c2), so "smc" would only repeat "bsmc".
/// The defaults therefore take the other assignment:
///     lambda = 2 (sliding surface s = e_dot + 2 e),  k_p = 5,  k_s = 2,  epsilon = 0.05:
/// the same linear poles, switching gain, boundary layer and (outside the layer) steady-state
/// offset as BSMC, with the slow pole on the sliding surface and the fast one in the reaching
/// phase. They differ inside the boundary layer (SMC: e_ss = D / 90, BSMC: D / 210 for small D)
/// and in when s changes sign during transients.
///
/// Closed form: State is empty, `iterations` is 0, `s` is logged, `D_hat` is zero.

#include <cstdint>

#include "formation/fields.hpp"
#include "formation/position_loop.hpp"
#include "formation/types.hpp"

namespace formation {

template <class Scalar_> struct SmcPositionController {
  using Scalar = Scalar_;
  static constexpr bool has_estimator = false;
  static constexpr const char* name = "smc";

  /// Gains (same for the three axes); see the file comment for the defaults.
  struct Params {
    Scalar lambda = Scalar(2);      ///< sliding-surface slope: s = e_dot + lambda e [1/s] (> 0)
    Scalar k_p = Scalar(5);         ///< proportional reaching gain [1/s] (>= 0)
    Scalar k_s = Scalar(2);         ///< switching (constant-rate reaching) gain [m/s^2] (>= 0)
    Scalar epsilon = Scalar(0.05);  ///< boundary-layer half-width of sg [m/s] (> 0)

    /// `gains.smc`: the keys (fields.hpp).
    friend constexpr auto fields(Tag<Params>) {
      return std::make_tuple(
          field("lambda", &Params::lambda, rules::positive, "1/s", "sliding-surface slope"),
          field("k_p", &Params::k_p, rules::nonnegative, "1/s", "proportional reaching gain"),
          field("k_s", &Params::k_s, rules::nonnegative, "m/s^2", "switching gain"),
          field("epsilon", &Params::epsilon, rules::positive, "m/s",
                "boundary-layer half-width of sg"));
    }
  };

  /// No memory.
  struct State {};

  static State init(const Params& /*params*/, std::uint64_t /*seed*/ = 0) { return State{}; }

  /// U = xi_d_ddot - lambda e_dot - k_s sg(s, epsilon) - k_p s, per axis.
  static void update(const Params& p, State& /*state*/, const PositionLoopInput<Scalar>& in,
                     PositionLoopOutput<Scalar>& out) {
    const Vec3<Scalar> e = in.position - in.reference.position;
    const Vec3<Scalar> e_dot = in.velocity - in.reference.velocity;
    const Vec3<Scalar> s = e_dot + p.lambda * e;
    out.U = in.reference.acceleration - p.lambda * e_dot - p.k_s * sg(s, p.epsilon) - p.k_p * s;
    out.s = s;
    out.D_hat.setZero();
    out.status = ControlStatus::ok;
    out.iterations = 0;
  }
};

using Smcd = SmcPositionController<double>;
using Smcf = SmcPositionController<float>;

}  // namespace formation
