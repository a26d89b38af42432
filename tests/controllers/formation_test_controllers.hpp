#pragma once
/// \file formation_test_controllers.hpp
/// The controllers of a test build (CMake -DFORMATION_TEST_CONTROLLERS=ON, the default with the
/// tests): include/formation/registry.hpp includes this file and appends `TestControllers` to
/// the library's list, so that the program, the batch, the Python module and the tests fly them
/// as any other controller. A production build (without the option) never sees them.
///
/// ## pd_test: a plain PD position law
///     e = xi - xi_d,   U = xi_d_ddot - kp e - kd e_dot   (per axis, world frame),
/// its gains made from `gains.position` so that its poles are those of the linear part of the
/// paper's BSMC (bsmc_position.hpp: e_dd + (lambda + gamma + c2) e_dot + c2 (lambda + gamma) e):
///     kp = c2 (lambda + gamma),   kd = lambda + gamma + c2
/// (the paper's gains: kp = 10, kd = 7, poles -2 and -5). On the ideal model (xi_dd = U + D) the
/// error obeys e_dd + kd e_dot + kp e = D: a constant D leaves e = D / kp, and since the impulse
/// response (e^{-2t} - e^{-5t}) / 3 is nonnegative, |e| <= sup |D| / kp once the start has
/// decayed. No estimate, no memory, no switching term.

#include <array>
#include <cstdint>

#include "formation/bsmc_position.hpp"
#include "formation/position_loop.hpp"
#include "formation/validate.hpp"

namespace formation {

/// pd_test's gains.
template <class Scalar> struct PdTestParams {
  Scalar kp = Scalar(10);  ///< position gain [1/s^2] (> 0)
  Scalar kd = Scalar(7);   ///< velocity gain [1/s] (> 0)
};

/// Both gains finite and > 0 (they are made from gains.position, whose rule makes them so
/// unless the products overflow).
template <class Scalar> ParamError validateControllerParams(const PdTestParams<Scalar>& p) {
  if (!rules::positive(static_cast<double>(p.kp)))
    return detail::paramError("gains.position", "c2 (pd_test's kp = c2 (lambda + gamma))", "a number > 0",
                              static_cast<double>(p.kp));
  if (!rules::positive(static_cast<double>(p.kd)))
    return detail::paramError("gains.position", "c2 (pd_test's kd = lambda + gamma + c2)", "a number > 0",
                              static_cast<double>(p.kd));
  return {};
}

template <class Scalar_> struct PdTestController {
  using Scalar = Scalar_;
  using Params = PdTestParams<Scalar>;
  struct State {};
  static constexpr bool has_estimator = false;
  static constexpr const char* name = "pd_test";

  /// The registry's traits (registry.hpp): the gains sections, and the gains made from them.
  static constexpr std::array<const char*, 1> gains{"position"};
  template <class G> static Params params(const G& g) {
    const auto& p = g.position_gains;
    return {p.c2 * (p.lambda + p.gamma), p.lambda + p.gamma + p.c2};
  }

  static State init(const Params& /*params*/, std::uint64_t /*seed*/ = 0) { return State{}; }

  static void update(const Params& p, State& /*state*/, const PositionLoopInput<Scalar>& in,
                     PositionLoopOutput<Scalar>& out) {
    const Vec3<Scalar> e = in.position - in.reference.position;
    const Vec3<Scalar> e_dot = in.velocity - in.reference.velocity;
    out.U = in.reference.acceleration - p.kp * e - p.kd * e_dot;
    out.s.setZero();
    out.D_hat.setZero();
    out.status = ControlStatus::ok;
    out.iterations = 0;
  }
};

/// The test build's controllers, after the library's in AllControllers.
template <class Scalar> using TestControllers = ControllerList<PdTestController<Scalar>>;

}  // namespace formation
