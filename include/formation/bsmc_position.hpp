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
/// e = (D - c1) / (c2 (gamma + lambda)) per axis when D > c1 (docs/authors_code.md "What the published figures show").

#include "formation/estimator.hpp"
#include "formation/fields.hpp"
#include "formation/position_loop.hpp"

namespace formation {

/// Position-loop gains. Defaults: paper Table 2; epsilon from the authors' code.
template <class Scalar> struct BsmcPositionGains {
  Scalar lambda = 3;              ///< lambda_xi, eq. 6 [1/s]
  Scalar gamma = 2;               ///< gamma_xi, eq. 9 [1/s]
  Scalar c1 = 2;                  ///< switching gain, eq. 13 [m/s^2]
  Scalar c2 = 2;                  ///< proportional reaching gain, eq. 13 [1/s]
  Scalar epsilon = Scalar(0.05);  ///< boundary layer of sg [m/s]
};

/// `gains.position`: the keys of BsmcPositionGains (fields.hpp).
template <class Scalar> constexpr auto fields(Tag<BsmcPositionGains<Scalar>>) {
  using S = BsmcPositionGains<Scalar>;
  return std::make_tuple(
      field("lambda", &S::lambda, rules::positive, "1/s", "lambda_xi, eq. 6"),
      field("gamma", &S::gamma, rules::positive, "1/s", "gamma_xi, eq. 9"),
      field("c1", &S::c1, rules::positive, "m/s^2", "switching gain, eq. 13"),
      field("c2", &S::c2, rules::positive, "1/s", "proportional reaching gain, eq. 13"),
      field("epsilon", &S::epsilon, rules::positive, "m/s", "boundary layer of sg"));
}

/// Sliding surface s (eq. 9) for the input's state and reference.
template <class Scalar>
Vec3<Scalar> bsmcSurface(const BsmcPositionGains<Scalar>& g, const PositionLoopInput<Scalar>& in) {
  const Vec3<Scalar> e = in.position - in.reference.position;
  const Vec3<Scalar> v = in.reference.velocity - g.lambda * e;  // eq. 6
  return g.gamma * e + (in.velocity - v);                       // eq. 9
}

/// Control law U (eqs. 13-15) for the surface s and estimate D_hat [m/s^2].
template <class Scalar> Vec3<Scalar> bsmcControl(const BsmcPositionGains<Scalar>& g,
                                                 const PositionLoopInput<Scalar>& in,
                                                 const NonDeducedT<Vec3<Scalar>>& s,
                                                 const NonDeducedT<Vec3<Scalar>>& D_hat) {
  const Vec3<Scalar> e_dot = in.velocity - in.reference.velocity;
  const Vec3<Scalar> v_dot = in.reference.acceleration - g.lambda * e_dot;
  const Vec3<Scalar> U_eq = v_dot - g.gamma * e_dot - D_hat;        // eq. 13, equivalent part
  const Vec3<Scalar> U_sw = -(g.c1 * sg(s, g.epsilon) + g.c2 * s);  // eq. 13, switching part
  return U_eq + U_sw;                                               // eq. 15
}

/// Where a BSMC-with-estimator controller finds its gains and its estimator's parameters:
/// `p.position` and `p.estimator` by default; the paper's types keep their own layout
/// (BsmcPositionGains for bsmc, RbfBsmcParams's `rbf` for rbf_bsmc) through overloads.
template <class Scalar, class EstimatorParams> struct BsmcEstimatorParams {
  BsmcPositionGains<Scalar> position;
  EstimatorParams estimator;
};
template <class P> const auto& bsmcGains(const P& p) { return p.position; }
template <class Scalar>
const BsmcPositionGains<Scalar>& bsmcGains(const BsmcPositionGains<Scalar>& p) {
  return p;
}
template <class P> const auto& bsmcEstimatorParams(const P& p) { return p.estimator; }
template <class Scalar>
typename NoEstimator<Scalar>::Params bsmcEstimatorParams(const BsmcPositionGains<Scalar>&) {
  return {};
}

/// The BSMC position loop (eqs. 5-15) with a disturbance estimate from `Estimator`
/// (estimator.hpp). Each control step: the surface s from the current state, one estimator
/// update at (xi, xi_dot, s), then U with that estimate. bsmc, rbf_bsmc, rbf_bsmc_robust and
/// bsmc_dob are this template with four estimators; a user's estimator plugs in the same way.
template <class Scalar_, class Estimator,
          class Params_ = BsmcEstimatorParams<Scalar_, typename Estimator::Params>>
struct BsmcWithEstimator {
  using Scalar = Scalar_;
  using Params = Params_;
  using State = typename Estimator::State;
  using EstimatorType = Estimator;
  static constexpr bool has_estimator = Estimator::has_estimate;
  static constexpr const char* name = Estimator::controller_name;

  static State init(const Params& p, std::uint64_t seed) {
    return Estimator::init(bsmcEstimatorParams(p), seed);
  }

  static void update(const Params& p, State& st, const PositionLoopInput<Scalar>& in,
                     PositionLoopOutput<Scalar>& out) {
    const BsmcPositionGains<Scalar>& g = bsmcGains(p);
    const auto& ep = bsmcEstimatorParams(p);
    out.s = bsmcSurface(g, in);
    EstimatorInput<Scalar> ei;
    ei.dt = in.dt;
    ei.position = in.position;
    ei.velocity = in.velocity;
    ei.s = out.s;
    if (Estimator::has_estimate)
      ei.reaching = g.c1 * sg(out.s, g.epsilon) + g.c2 * out.s;  // eq. 13
    ei.applied_acceleration = in.applied_acceleration;
    ei.saturation = in.saturation;
    ei.applied_valid = in.applied_valid;
    out.D_hat = Estimator::update(ep, st, ei);
    out.U = bsmcControl(g, in, out.s, out.D_hat);
    Estimator::commit(ep, st, out.U);
    out.status = ControlStatus::ok;
    out.iterations = 0;
  }
};

/// Plain BSMC: the paper's position loop with the estimate held at zero.
template <class Scalar> using BsmcPositionController =
    BsmcWithEstimator<Scalar, NoEstimator<Scalar>, BsmcPositionGains<Scalar>>;

using Bsmcd = BsmcPositionController<double>;
using Bsmcf = BsmcPositionController<float>;

}  // namespace formation
