#pragma once
/// \file rbf_bsmc.hpp
/// RBF-BSMC, the paper's controller: the BSMC position loop (bsmc_position.hpp) with the RBF
/// network's disturbance estimate (rbf_estimator.hpp) fed into eq. 13. Each control step:
/// the surface s from the current state, one Algorithm 1 update at (xi, xi_dot, s) (three with
/// `rbf.update == RbfUpdate::per_stage`, rbf_estimator.hpp), then U.

#include "formation/bsmc_position.hpp"
#include "formation/rbf_estimator.hpp"

namespace formation {

template <class Scalar> struct RbfBsmcParams {
  BsmcPositionGains<Scalar> position;
  RbfParams<Scalar> rbf;
};

/// The paper's RBF network as an estimator (estimator.hpp): Algorithm 1 exactly as
/// rbf_estimator.hpp implements it.
template <class Scalar_, int Neurons = Eigen::Dynamic> struct PaperRbfEstimator {
  using Scalar = Scalar_;
  using Params = RbfParams<Scalar>;
  using State = RbfState<Scalar, Neurons>;
  static constexpr bool has_estimate = true;
  static constexpr const char* controller_name = "rbf_bsmc";

  /// Draws the initial weights from `seed` (uniform mode).
  static State init(const Params& p, std::uint64_t seed) {
    return rbfInit<Scalar, Neurons>(p, seed);
  }
  static Vec3<Scalar> update(const Params& p, State& st, const EstimatorInput<Scalar>& in) {
    return rbfUpdate(p, st, in.position, in.velocity, in.s);
  }
  static void commit(const Params&, State&, const Vec3<Scalar>&) {}
};

template <class Scalar>
const RbfParams<Scalar>& bsmcEstimatorParams(const RbfBsmcParams<Scalar>& p) {
  return p.rbf;
}

/// RBF-BSMC: BSMC with the paper's RBF estimate.
template <class Scalar, int Neurons = Eigen::Dynamic> using RbfBsmcController =
    BsmcWithEstimator<Scalar, PaperRbfEstimator<Scalar, Neurons>, RbfBsmcParams<Scalar>>;

using RbfBsmcd = RbfBsmcController<double>;
using RbfBsmcf = RbfBsmcController<float>;

}  // namespace formation
