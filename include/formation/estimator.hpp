#pragma once
/// \file estimator.hpp
/// The disturbance-estimator concept that the BSMC position loop (bsmc_position.hpp) plugs
/// into eq. 13's D_hat, and the trivial estimator (none: plain BSMC).
///
/// An estimator is a type `E` with
///   - `E::Scalar`, `E::Params` (constant) and `E::State` (mutable, owned by the caller);
///   - `static constexpr bool E::has_estimate`: whether its output is an estimate (false: zero);
///   - `static constexpr const char* E::controller_name`: the name of BSMC with this estimator;
///   - `static State E::init(const Params&, std::uint64_t seed)`: may allocate;
///   - `static Vec3 E::update(const Params&, State&, const EstimatorInput<Scalar>&)`: one step,
///     returns D_hat [m/s^2] (an acceleration, eq. 8's D), allocates nothing;
///   - `static void E::commit(const Params&, State&, const Vec3& U)`: told the control U that
///     was computed with that estimate (an observer that needs the input keeps it).
/// `BsmcWithEstimator<Scalar, E>` (bsmc_position.hpp) is then a position controller. The
/// library's estimators: NoEstimator (bsmc), PaperRbfEstimator (rbf_bsmc, rbf_bsmc.hpp),
/// RobustRbfEstimator (rbf_bsmc_robust, robust_rbf.hpp), ExtendedStateObserver (bsmc_dob,
/// disturbance_observer.hpp).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include "formation/position_loop.hpp"

namespace formation {

/// What an estimator sees at one position-loop step.
template <class Scalar> struct EstimatorInput {
  Scalar dt = 0;                                 ///< position-loop step [s]
  Vec3<Scalar> position = Vec3<Scalar>::Zero();  ///< xi [m]
  Vec3<Scalar> velocity = Vec3<Scalar>::Zero();  ///< xi_dot [m/s]
  Vec3<Scalar> s = Vec3<Scalar>::Zero();         ///< sliding variable (eq. 9) [m/s]
  Vec3<Scalar> reaching = Vec3<Scalar>::Zero();  ///< c1 sg(s) + c2 s (eq. 13) [m/s^2]
  /// The acceleration the vehicle was given over the last step (valid when `applied_valid`),
  /// and by how much the last U exceeded what the vehicle could give (PositionLoopInput).
  Vec3<Scalar> applied_acceleration = Vec3<Scalar>::Zero();
  Vec3<Scalar> saturation = Vec3<Scalar>::Zero();
  bool applied_valid = false;
};

/// No estimate: plain BSMC.
template <class Scalar_> struct NoEstimator {
  using Scalar = Scalar_;
  struct Params {};
  struct State {};
  static constexpr bool has_estimate = false;
  static constexpr const char* controller_name = "bsmc";
  static State init(const Params&, std::uint64_t) { return {}; }
  static Vec3<Scalar> update(const Params&, State&, const EstimatorInput<Scalar>&) {
    return Vec3<Scalar>::Zero();
  }
  static void commit(const Params&, State&, const Vec3<Scalar>&) {}
};

/// What an estimator may derive its defaults from: the loops it sits in and the vehicle
/// (filled by `loopContext(model)` in closed_loop.hpp).
template <class Scalar> struct LoopContext {
  Scalar dt = Scalar(0.01);       ///< position-loop step [s]
  Scalar attitude_bandwidth = 2;  ///< slowest pole of the attitude loop [rad/s]
  Scalar gravity = Scalar(9.81);  ///< [m/s^2]
  Scalar mass = Scalar(0.68);     ///< nominal mass [kg]
  bool limit_thrust = false;
  Scalar thrust_min = 0, thrust_max = 0;  ///< [N] when limit_thrust
  Scalar max_tilt =
      std::numeric_limits<Scalar>::infinity();  ///< [rad]; infinity: none (as QuadrotorParams)
  Scalar c1 = 2, c2 = 2;                        ///< the position loop's reaching gains (eq. 13)
};

/// The bandwidth rule shared by every estimator (docs/robustness.md): a fifth of the
/// attitude loop's bandwidth (the estimate must not chase the inner loop's lag: time-scale
/// separation of cascaded loops) and at most 0.1/dt (the discrete update stays a good
/// approximation of the continuous one) [rad/s].
template <class Scalar> Scalar estimatorBandwidthRule(const LoopContext<Scalar>& c) {
  const Scalar by_attitude = c.attitude_bandwidth / Scalar(5);
  const Scalar by_rate = Scalar(0.1) / c.dt;
  return by_attitude < by_rate ? by_attitude : by_rate;
}

/// The position loop's boundary layer for a robust controller [m/s]: inside it the reaching
/// term c1 sg(s) + c2 s has the slope c2 + c1 / epsilon, the position loop's gain on s; the
/// rule keeps it at most a quarter of the attitude bandwidth (time-scale separation: the
/// attitude loop must follow what the position loop asks) and never below 2 c2:
///   epsilon = c1 / (max(attitude_bandwidth / 4, 2 c2) - c2).
/// The paper's epsilon = 0.05 m/s gives a slope of 42 1/s, above its own attitude loop's
/// bandwidth: that is where the paper's loops fight under saturation (docs/robustness.md).
template <class Scalar> Scalar boundaryLayerRule(const LoopContext<Scalar>& c) {
  const Scalar slope = std::max(c.attitude_bandwidth / Scalar(4), Scalar(2) * c.c2);
  return c.c1 / (slope - c.c2);
}

/// The largest disturbance acceleration the vehicle can reject, per axis [m/s^2]: the
/// envelope (wind below the weight) bounds every axis by g; thrust limits bound the vertical
/// axis by what is left above or below the weight, and the horizontal one by the thrust left
/// when hovering; a tilt limit bounds the horizontal one by g tan(max_tilt).
template <class Scalar> Vec3<Scalar> rejectableDisturbance(const LoopContext<Scalar>& c) {
  using std::sqrt;
  Scalar xy = c.gravity, z = c.gravity;
  if (c.limit_thrust) {
    const Scalar a_max = c.thrust_max / c.mass;
    const Scalar spare = a_max * a_max - c.gravity * c.gravity;
    xy = spare > 0 ? std::min(xy, sqrt(spare)) : Scalar(0);
    z = std::min(z, std::max(a_max - c.gravity, c.gravity - c.thrust_min / c.mass));
  }
  if (c.max_tilt < std::numeric_limits<Scalar>::infinity())
    xy = std::min(xy, c.gravity * std::tan(c.max_tilt));
  return Vec3<Scalar>(xy, xy, z);
}

}  // namespace formation
