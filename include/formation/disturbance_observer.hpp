#pragma once
/// \file disturbance_observer.hpp
/// A linear extended-state observer (ESO) as a disturbance estimator, and `bsmc_dob`, BSMC
/// with it: the baseline a practitioner would put in the RBF network's slot.
///
/// Choice: the reduced-order ESO of active disturbance rejection control (Han 2009; the
/// bandwidth parameterisation of Gao 2003, "Scaling and bandwidth-parameterization based
/// controller tuning", ACC), per axis, on the measured velocity v with the model
///   v_dot = a + D,  D_dot = 0   (a: the acceleration the vehicle was given)
/// and both observer poles at -bandwidth:
///   r = v - v_hat
///   D_hat  <- D_hat + dt bandwidth^2 r
///   v_hat  <- v_hat + dt (a + D_hat + 2 bandwidth r)       (predicts the next velocity)
/// mav_control_rw's KFDisturbanceObserver (Kamel et al., ETH ASL) estimates the same lumped
/// force with a Kalman filter over position, velocity, attitude and a random-walk force; its
/// steady-state gain is such a second-order observer with the bandwidth set by the noise
/// covariances. The ESO states the bandwidth directly, so it takes the same rule as the
/// robust RBF (estimator.hpp: attitude bandwidth / 5, at most 0.1 / dt).
///
/// `a` is PositionLoopInput::applied_acceleration when the closed loop gives it (the thrust
/// the vehicle got, along its measured body z axis, over the nominal mass, minus g; so
/// thrust clamping is in the model and the observer does not wind up), else the last U.
/// The estimate is bounded like the robust RBF's (rejectableDisturbance), clamped per axis.

#include <cmath>
#include <cstdint>

#include "formation/bsmc_position.hpp"
#include "formation/estimator.hpp"

namespace formation {

template <class Scalar> struct ObserverParams {
  Scalar bandwidth = 0;  ///< [rad/s]; 0: the rule of estimator.hpp
  Vec3<Scalar> bound =
      Vec3<Scalar>::Constant(-1);  ///< [m/s^2] per axis; < 0: rejectable disturbance
  bool use_bound = true;
  Scalar boundary_layer = 0;  ///< the position loop's epsilon [m/s]; 0: the rule
                              ///< (estimator.hpp), as rbf_bsmc_robust's

  void derive(const LoopContext<Scalar>& c) {
    if (!(bandwidth > 0)) bandwidth = estimatorBandwidthRule(c);
    if (!(boundary_layer > 0)) boundary_layer = boundaryLayerRule(c);
    const Vec3<Scalar> r = rejectableDisturbance(c);
    for (int k = 0; k < 3; ++k)
      if (bound[k] < 0) bound[k] = r[k];
  }
};

/// `gains.dob`: the keys of ObserverParams (fields.hpp); the `auto` values are read, written
/// and checked by hand. The echo writes boundary_layer after bandwidth.
template <class Scalar> constexpr auto fields(Tag<ObserverParams<Scalar>>) {
  using S = ObserverParams<Scalar>;
  return std::make_tuple(
      field("bandwidth", &S::bandwidth, rules::nonnegative, "rad/s",
            "auto: min(attitude bandwidth / 5, 0.1 / dt)")
          .byHand(),
      field("bound", &S::bound, rules::positive, "m/s^2",
            "per axis (one number: every axis); auto: the disturbance the vehicle can reject")
          .byHand(),
      field("use_bound", &S::use_bound, "", "clamp the estimate to the bound"),
      field("boundary_layer", &S::boundary_layer, rules::nonnegative, "m/s",
            "the position loop's epsilon, replaces gains.position.epsilon; auto: the rule")
          .byHand()
          .echoAfter("bandwidth"));
}

template <class Scalar> struct ObserverState {
  Vec3<Scalar> v_hat = Vec3<Scalar>::Zero();   ///< predicted velocity [m/s]
  Vec3<Scalar> D_hat = Vec3<Scalar>::Zero();   ///< [m/s^2]
  Vec3<Scalar> last_U = Vec3<Scalar>::Zero();  ///< used when the applied acceleration is not given
  bool started = false;
};

template <class Scalar_> struct ExtendedStateObserver {
  using Scalar = Scalar_;
  using Params = ObserverParams<Scalar>;
  using State = ObserverState<Scalar>;
  static constexpr bool has_estimate = true;
  static constexpr const char* controller_name = "bsmc_dob";

  static State init(const Params&, std::uint64_t) { return {}; }

  static Vec3<Scalar> update(const Params& p, State& st, const EstimatorInput<Scalar>& in) {
    if (!st.started) {  // start on the measurement, with no estimate
      st.v_hat = in.velocity;
      st.started = true;
      return st.D_hat;
    }
    const Scalar w = p.bandwidth, dt = in.dt;
    const Vec3<Scalar> a = in.applied_valid ? in.applied_acceleration : st.last_U;
    // v_hat was predicted at the last step with the input not yet known: complete it now.
    const Vec3<Scalar> v_pred = st.v_hat + dt * a;
    const Vec3<Scalar> r = in.velocity - v_pred;
    st.D_hat += (dt * w * w) * r;
    if (p.use_bound) st.D_hat = st.D_hat.cwiseMax(-p.bound).cwiseMin(p.bound);
    st.v_hat = in.velocity - r + dt * (st.D_hat + (2 * w) * r);  // = v_pred + dt (D_hat + 2 w r)
    return st.D_hat;
  }
  static void commit(const Params&, State& st, const Vec3<Scalar>& U) { st.last_U = U; }
};

/// bsmc_dob: the paper's BSMC position loop with the extended-state observer's estimate.
template <class Scalar> using BsmcDobController =
    BsmcWithEstimator<Scalar, ExtendedStateObserver<Scalar>>;

using BsmcDobd = BsmcDobController<double>;
using BsmcDobf = BsmcDobController<float>;

}  // namespace formation
