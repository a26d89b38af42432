#pragma once
/// \file bsmc_position.hpp
/// The paper's backstepping sliding-mode position loop (eqs. 5-15), with the disturbance
/// estimate as an input: the RBF network's for RBF-BSMC (rbf_bsmc.hpp), zero for plain BSMC.
///
///   e   = xi - xi_d                                  (tracking error)
///   v   = xi_d_dot - lambda e                        (eq. 6, virtual velocity)
///   s   = gamma e + (xi_dot - v)                     (eq. 9, sliding surface)
///   U   = v_dot - gamma (xi_dot - xi_d_dot) - D_hat - (c1 sg(s) + c2 s)   (eqs. 13-15)
/// with v_dot = xi_d_ddot - lambda (xi_dot - xi_d_dot) from the reference's analytic
/// derivatives (the authors' Simulink model differentiates numerically instead).
///
/// With D_hat = 0 and a constant disturbance D (an acceleration), the closed loop
/// e_dd + (lambda + gamma + c2) e_dot + c2 (gamma + lambda) e = D - c1 sg(s) settles at
/// e = (D - c1) / (c2 (gamma + lambda)) per axis when D > c1 (REFERENCE_NOTES.md).

#include "formation/position_loop.hpp"

namespace formation {

/// Position-loop gains. Defaults: paper Table 2; epsilon from the authors' code.
template <class Scalar> struct BsmcPositionGains {
  Scalar lambda = 3;                ///< lambda_xi, eq. 6 [1/s]
  Scalar gamma = 2;                 ///< gamma_xi, eq. 9 [1/s]
  Scalar c1 = 2;                    ///< switching gain, eq. 13 [m/s^2]
  Scalar c2 = 2;                    ///< proportional reaching gain, eq. 13 [1/s]
  Scalar epsilon = Scalar(0.05);    ///< boundary layer of sg [m/s]
};

/// Sliding surface s (eq. 9) for the input's state and reference.
template <class Scalar>
Vec3<Scalar> bsmcSurface(const BsmcPositionGains<Scalar>& g, const PositionLoopInput<Scalar>& in) {
  const Vec3<Scalar> e = in.position - in.reference.position;
  const Vec3<Scalar> v = in.reference.velocity - g.lambda * e;  // eq. 6
  return g.gamma * e + (in.velocity - v);                       // eq. 9
}

/// Control law U (eqs. 13-15) for the surface s and estimate D_hat [m/s^2].
template <class Scalar>
Vec3<Scalar> bsmcControl(const BsmcPositionGains<Scalar>& g, const PositionLoopInput<Scalar>& in,
                         const NonDeducedT<Vec3<Scalar>>& s, const NonDeducedT<Vec3<Scalar>>& D_hat) {
  const Vec3<Scalar> e_dot = in.velocity - in.reference.velocity;
  const Vec3<Scalar> v_dot = in.reference.acceleration - g.lambda * e_dot;
  const Vec3<Scalar> U_eq = v_dot - g.gamma * e_dot - D_hat;          // eq. 13, equivalent part
  const Vec3<Scalar> U_sw = -(g.c1 * sg(s, g.epsilon) + g.c2 * s);     // eq. 13, switching part
  return U_eq + U_sw;                                                  // eq. 15
}

/// Plain BSMC: the paper's position loop with the estimate held at zero.
template <class Scalar_> struct BsmcPositionController {
  using Scalar = Scalar_;
  using Params = BsmcPositionGains<Scalar>;
  struct State {};
  static constexpr bool has_estimator = false;
  static constexpr const char* name = "bsmc";

  static State init(const Params&, std::uint64_t) { return {}; }
  static void update(const Params& p, State&, const PositionLoopInput<Scalar>& in, PositionLoopOutput<Scalar>& out) {
    out.s = bsmcSurface(p, in);
    out.D_hat.setZero();
    out.U = bsmcControl(p, in, out.s, out.D_hat);
    out.status = ControlStatus::ok;
    out.iterations = 0;
  }
};

using Bsmcd = BsmcPositionController<double>;
using Bsmcf = BsmcPositionController<float>;

}  // namespace formation
