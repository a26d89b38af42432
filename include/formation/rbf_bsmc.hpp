#pragma once
/// \file rbf_bsmc.hpp
/// RBF-BSMC, the paper's controller: the BSMC position loop (bsmc_position.hpp) with the RBF
/// network's disturbance estimate (rbf_estimator.hpp) fed into eq. 13. Each control step:
/// the surface s from the current state, one Algorithm 1 update at (xi, xi_dot, s), then U.

#include "formation/bsmc_position.hpp"
#include "formation/rbf_estimator.hpp"

namespace formation {

template <class Scalar> struct RbfBsmcParams {
  BsmcPositionGains<Scalar> position;
  RbfParams<Scalar> rbf;
};

template <class Scalar_, int Neurons = Eigen::Dynamic> struct RbfBsmcController {
  using Scalar = Scalar_;
  using Params = RbfBsmcParams<Scalar>;
  using State = RbfState<Scalar, Neurons>;
  static constexpr bool has_estimator = true;
  static constexpr const char* name = "rbf_bsmc";

  /// Draws the initial weights from `seed` (uniform mode).
  static State init(const Params& p, std::uint64_t seed) { return rbfInit<Scalar, Neurons>(p.rbf, seed); }

  static void update(const Params& p, State& st, const PositionLoopInput<Scalar>& in,
                     PositionLoopOutput<Scalar>& out) {
    out.s = bsmcSurface(p.position, in);
    out.D_hat = rbfUpdate(p.rbf, st, in.position, in.velocity, out.s);
    out.U = bsmcControl(p.position, in, out.s, out.D_hat);
    out.status = ControlStatus::ok;
    out.iterations = 0;
  }
};

using RbfBsmcd = RbfBsmcController<double>;
using RbfBsmcf = RbfBsmcController<float>;

}  // namespace formation
