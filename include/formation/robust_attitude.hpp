#pragma once
/// \file robust_attitude.hpp
/// The saturation-aware attitude loop, `gains.attitude.design: robust`: the BSMC law of
/// eqs. 20-29 with
///   - gains from the substep h, the motor lag and the sensor delay instead of Table 2:
///     lambda + gamma = c2 = w_att with
///       w_att = min(30 rad/s, 0.1 / h, 0.35 / tau),  tau = T_motor + T_delay + h / 2
///     (both poles of the error dynamics at -w_att; 25 rad/s at 250 Hz without lag, 5x the
///     position loop's fastest pole lambda + gamma = 5 rad/s; the paper's loop has a pole at
///     -c2 = -2 rad/s, as slow as the position loop it should serve). The lag term: the
///     angle-rate cascade with both poles at w_att has the open loop (2 w s + w^2) / s^2,
///     crossing over at sqrt(2 + sqrt(5)) w_att = 2.06 w_att with 76 deg of phase; a pure
///     delay tau (the rotors' first-order lag counted as its time constant, the zero-order
///     hold as h / 2) takes 2.06 w_att tau rad of it, so w_att tau = 0.35 leaves about 35 deg
///     of phase margin (14.9 rad/s with the realistic files' 12.5 ms motors and 10 ms sensors
///     at 500 Hz). Measured there with 30 rad/s, past the margin: the position and velocity
///     noise excite the undamped mode, the torque saturates and the tilt reaches 60-85 deg
///     (robust RBF-BSMC settled RMS error 67-121 mm against 31-39 mm with the rule, on
///     config/realistic/scenario1.yaml). `gains.attitude.bandwidth` sets w_att instead. c1 and
///     epsilon stay.
///   - a bounded virtual rate: the angle error asks for the rate -w_att e, but never more than
///     sqrt(2 rho alpha_max |e|), the rate from which half the available angular acceleration
///     (rho = 1/2) stops the vehicle at the reference (the "square-root" controller of
///     time-optimal attitude control; Lupashin et al. 2014, Mellinger & Kumar 2011 use such
///     saturated angle loops), so a large error never builds a rate the rotors cannot take back;
///   - the torque clipped per axis to what the rotors can give (TorqueAuthority);
///   - tilt before yaw: the closed loop converts U (eq. 19) at the vehicle's measured heading,
///     not the reference's, so the thrust points where U asks while the yaw, the axis with the
///     least torque, still turns (tilt-prioritised control: Brescianini & D'Andrea 2018; PX4
///     weights yaw down in its attitude controller for the same reason).
/// With no thrust limit and no rotors the authority is unbounded and the law is eqs. 20-29 with
/// the derived gains.
///
///   e = angle - ref,  e_dot = rate - ref_rate
///   w_v = -w_att e, limited to |w_v| <= sqrt(2 rho alpha_max |e|)      (virtual rate, eq. 21's role)
///   s = e_dot - w_v                                                    (eq. 24's role)
///   tau = I (ref_acc + w_v_dot - c1 sg(s) - w_att s) - gyro,  |tau_i| <= tau_max_i   (eqs. 26-29)

#include <algorithm>
#include <cmath>
#include <limits>

#include "formation/attitude_control.hpp"
#include "formation/quadrotor.hpp"
#include "formation/types.hpp"

namespace formation {

/// Largest torque magnitude per body axis [N m] (infinity: unbounded).
template <class Scalar> struct TorqueAuthority {
  Vec3<Scalar> max = Vec3<Scalar>::Constant(std::numeric_limits<Scalar>::infinity());
};

/// Yaw torque per unit rotor thrust when the rotors are not modelled [m]: the Hummingbird's
/// moment constant of RotorS (rotors_description, hummingbird.xacro: 0.016).
template <class Scalar> constexpr Scalar kDefaultYawTorqueRatio = Scalar(0.016);

/// What the rotors can give around `thrust` [N]: from `plant.rotors` when present (its
/// torqueAuthority, floored at a quarter of each rotor's range), else, when only the total
/// thrust limits and the arm length are known, from four equal rotors (plus configuration, the conservative one: roll and pitch torque
/// 2 l d, yaw 4 kappa d for a differential rotor thrust d). d is the room each rotor has
/// around its share of the thrust, never less than a quarter of its range: near the thrust
/// limits attitude keeps authority and the collective thrust gives way (flight stacks'
/// priority). Unbounded without thrust limits.
/// `p` is the plant's options (PlantOptions) or what a controller knows of them (ActuatorLimits,
/// controller.hpp): `has_rotors`, `rotors`, `limit_thrust`, `thrust_min`, `thrust_max`.
template <class Scalar, class Limits>
TorqueAuthority<Scalar> torqueAuthority(const QuadrotorParams<Scalar>& v, const Limits& p,
                                        NonDeducedT<Scalar> thrust) {
  TorqueAuthority<Scalar> a;
  if (p.has_rotors) {  // the rotors' own geometry and limits (rotors.hpp), with the same floor
    a.max =
        p.rotors.torqueAuthority(thrust).cwiseMax(p.rotors.torqueAuthority(p.rotors.max_thrust));
    return a;
  }
  if (!p.limit_thrust) return a;
  const Scalar f_max = p.thrust_max / 4, f_min = std::max(p.thrust_min, Scalar(0)) / 4;
  const Scalar f0 = std::clamp(thrust / 4, f_min, f_max);
  const Scalar d = std::max(std::min(f0 - f_min, f_max - f0), (f_max - f_min) / 4);
  a.max = Vec3<Scalar>(2 * v.arm_length * d, 2 * v.arm_length * d,
                       4 * kDefaultYawTorqueRatio<Scalar> * d);
  return a;
}

/// w_att of the robust design [rad/s] for the attitude substep h [s] and the lag around the loop
/// [s] (motor time constant plus sensor delay; file comment): min(30, 0.1 / h, 0.35 / (lag + h / 2)).
/// Without lag the last term (0.7 / h) never binds.
template <class Scalar>
Scalar robustAttitudeBandwidth(Scalar h, NonDeducedT<Scalar> lag = Scalar(0)) {
  const Scalar by_rate = std::min(Scalar(30), Scalar(0.1) / h);
  const Scalar by_lag = Scalar(0.35) / (lag + h / 2);
  return std::min(by_rate, by_lag);
}

/// The robust design's w_att: `g.bandwidth` when set (> 0), else the rule for h and lag.
template <class Scalar> Scalar robustAttitudeBandwidth(const AttitudeGains<Scalar>& g,
                                                       NonDeducedT<Scalar> h,
                                                       NonDeducedT<Scalar> lag = Scalar(0)) {
  return g.bandwidth > 0 ? g.bandwidth : robustAttitudeBandwidth(h, lag);
}

/// The slowest pole of the attitude loop [rad/s]: min(c2, lambda + gamma) for the paper's law
/// (its error dynamics s_dot = -c2 s, e_dot = -(lambda + gamma) e + s), w_att for the robust one.
template <class Scalar> Scalar attitudeBandwidth(const AttitudeGains<Scalar>& g,
                                                 NonDeducedT<Scalar> h,
                                                 NonDeducedT<Scalar> lag = Scalar(0)) {
  return g.design == AttitudeDesign::robust ? robustAttitudeBandwidth(g, h, lag)
                                            : std::min(g.c2, g.lambda + g.gamma);
}

/// The robust law (file comment): body torques [N m] for substep h.
template <class Scalar> Vec3<Scalar> robustAttitudeTorque(
    const AttitudeGains<Scalar>& g, const TorqueAuthority<Scalar>& authority, NonDeducedT<Scalar> h,
    const NonDeducedT<Vec3<Scalar>>& inertia, const NonDeducedT<Vec3<Scalar>>& euler,
    const NonDeducedT<Vec3<Scalar>>& euler_rate, const AttitudeReference<Scalar>& ref) {
  const Scalar w = robustAttitudeBandwidth(g, h);  // g.bandwidth once deriveDefaults has run
  const Scalar rho = Scalar(0.5);
  Vec3<Scalar> e = euler - ref.angle;
  e.z() = wrapAngle(e.z());
  const Vec3<Scalar> e_dot = euler_rate - ref.rate;
  Vec3<Scalar> acc;
  for (int i = 0; i < 3; ++i) {
    Scalar wv = -w * e[i], wv_dot = -w * e_dot[i];
    const Scalar alpha = authority.max[i] / inertia[i];
    if (std::isfinite(alpha)) {
      const Scalar cap = std::sqrt(2 * rho * alpha * std::abs(e[i]));
      if (std::abs(wv) > cap) {
        wv = e[i] > 0 ? -cap : cap;
        wv_dot = -(rho * alpha / cap) * e_dot[i];
      }
    }
    const Scalar s = e_dot[i] - wv;
    acc[i] = ref.acceleration[i] + wv_dot - (g.c1 * sg(s, g.epsilon) + w * s);
  }
  const Scalar Ix = inertia.x(), Iy = inertia.y(), Iz = inertia.z();
  const Scalar dphi = euler_rate.x(), dth = euler_rate.y(), dpsi = euler_rate.z();
  const Vec3<Scalar> gyro(dth * dpsi * (Iy - Iz), dphi * dpsi * (Iz - Ix), dphi * dth * (Ix - Iy));
  Vec3<Scalar> tau = inertia.cwiseProduct(acc) - gyro;
  return tau.cwiseMax(-authority.max).cwiseMin(authority.max);
}

}  // namespace formation
