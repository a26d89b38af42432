#pragma once
/// \file attitude_control.hpp
/// The backstepping sliding-mode attitude loop (eqs. 20-29) and the command filter that
/// gives the desired roll and pitch their first two derivatives.
///
/// Per axis (roll shown; pitch and yaw alike, eqs. 28-29):
///   e = phi - phi_d,  v = phi_d_dot - lambda e                       (eq. 21)
///   s = gamma e + (phi_dot - v)                                      (eq. 24; the paper prints
///                                                                    "phi_dot - e", a typo)
///   tau = I_x (v_dot - gamma (phi_dot - phi_d_dot)) - theta_dot psi_dot (I_y - I_z)
///         - I_x (c1 sg(s) + c2 s)                                    (eqs. 26-27)
///   v_dot = phi_d_ddot - lambda (phi_dot - phi_d_dot)
/// The yaw error is wrapped to (-pi, pi], so a heading reference that wraps does not jump.
///
/// Derivatives of phi_d, theta_d: the converter gives only the angles. The authors' Simulink
/// model differentiates them numerically (Derivative blocks), which spikes at the first step
/// and at every jump. Here they pass through a critically damped second-order command filter
///   x1_dot = x2,  x2_dot = wn^2 (u - x1) - 2 wn x2
/// (command-filtered backstepping, Farrell et al. 2009), discretised exactly for a held input,
/// started at rest on the first command (x1 = u, x2 = 0: no spike at the first step). The
/// loop tracks (x1, x2, x2_dot): a consistent smooth reference with a lag of about 2/wn.
/// The yaw reference comes analytically from the trajectory.

#include <cmath>

#include "formation/fields.hpp"
#include "formation/quadrotor.hpp"
#include "formation/types.hpp"

namespace formation {

/// Which attitude law the closed loop uses: the paper's eqs. 20-29 with these gains, or the
/// saturation-aware design of robust_attitude.hpp (its gains derived from the substep and
/// the vehicle; c1 and epsilon taken from here).
enum class AttitudeDesign { paper, robust };

/// Attitude gains, shared by roll, pitch and yaw. Defaults: paper Table 2; epsilon as the
/// position loop's (authors' code); filter_frequency is this project's (see file comment).
template <class Scalar> struct AttitudeGains {
  Scalar lambda = 5;                              ///< eq. 21 [1/s]
  Scalar gamma = 5;                               ///< eq. 24 [1/s]
  Scalar c1 = 2;                                  ///< switching gain [rad/s^2]
  Scalar c2 = 2;                                  ///< proportional reaching gain [1/s]
  Scalar epsilon = Scalar(0.05);                  ///< boundary layer of sg [rad/s]
  Scalar filter_frequency = 50;                   ///< wn of the command filter [rad/s]
  AttitudeDesign design = AttitudeDesign::paper;  ///< `gains.attitude.design`
  /// The robust design's w_att [rad/s] (`gains.attitude.bandwidth`); 0: derived from the substep,
  /// the motor lag and the sensor delay (robustAttitudeBandwidth, filled in by deriveDefaults).
  Scalar bandwidth = 0;
};

/// `gains.attitude`: the keys of AttitudeGains (fields.hpp). design (a choice) and bandwidth
/// (`auto`, and only with design: robust) are read and written by hand beside the table.
template <class Scalar> constexpr auto fields(Tag<AttitudeGains<Scalar>>) {
  using S = AttitudeGains<Scalar>;
  return std::make_tuple(
      field("lambda", &S::lambda, rules::positive, "1/s", "lambda, eq. 21"),
      field("gamma", &S::gamma, rules::positive, "1/s", "gamma, eq. 24"),
      field("c1", &S::c1, rules::positive, "rad/s^2", "switching gain"),
      field("c2", &S::c2, rules::positive, "1/s", "proportional reaching gain"),
      field("epsilon", &S::epsilon, rules::positive, "rad/s", "boundary layer of sg"),
      field("filter_frequency", &S::filter_frequency, rules::positive, "rad/s",
            "wn of the command filter"),
      field("design", &S::design, "", "paper or robust (the robust inner loop)").byHand(),
      field("bandwidth", &S::bandwidth, rules::nonnegative, "rad/s",
            "the robust design's w_att; auto: derived from the substep, the motor lag and the "
            "sensor delay")
          .byHand());
}

/// Desired angles with their first two derivatives.
template <class Scalar> struct AttitudeReference {
  Vec3<Scalar> angle = Vec3<Scalar>::Zero();         ///< [rad]
  Vec3<Scalar> rate = Vec3<Scalar>::Zero();          ///< [rad/s]
  Vec3<Scalar> acceleration = Vec3<Scalar>::Zero();  ///< [rad/s^2]
};

/// eqs. 20-29: body torques [N m] to track `ref`.
template <class Scalar> Vec3<Scalar> bsmcAttitudeTorque(const AttitudeGains<Scalar>& g,
                                                        const NonDeducedT<Vec3<Scalar>>& inertia,
                                                        const NonDeducedT<Vec3<Scalar>>& euler,
                                                        const NonDeducedT<Vec3<Scalar>>& euler_rate,
                                                        const AttitudeReference<Scalar>& ref) {
  Vec3<Scalar> e = euler - ref.angle;
  e.z() = wrapAngle(e.z());
  const Vec3<Scalar> e_dot = euler_rate - ref.rate;
  const Vec3<Scalar> v = ref.rate - g.lambda * e;         // eq. 21
  const Vec3<Scalar> s = g.gamma * e + (euler_rate - v);  // eq. 24
  const Vec3<Scalar> v_dot = ref.acceleration - g.lambda * e_dot;
  const Scalar Ix = inertia.x(), Iy = inertia.y(), Iz = inertia.z();
  const Scalar dphi = euler_rate.x(), dth = euler_rate.y(), dpsi = euler_rate.z();
  const Vec3<Scalar> gyro(dth * dpsi * (Iy - Iz), dphi * dpsi * (Iz - Ix), dphi * dth * (Ix - Iy));
  const Vec3<Scalar> reach = g.c1 * sg(s, g.epsilon) + g.c2 * s;
  return inertia.cwiseProduct(v_dot - g.gamma * e_dot - reach) - gyro;  // eqs. 26-29
}

/// Coefficients of the exactly discretised command filter for step h (ZOH input).
template <class Scalar> struct CommandFilterModel {
  Scalar phi11 = 1, phi12 = 0, phi21 = 0, phi22 = 1, gamma1 = 0, gamma2 = 0, wn = 0;

  static CommandFilterModel make(Scalar wn, Scalar h) {
    CommandFilterModel m;
    const Scalar e = std::exp(-wn * h);
    // e^{A h} for A = [0 1; -wn^2 -2 wn] (critically damped), and the input column.
    m.phi11 = e * (1 + wn * h);
    m.phi12 = e * h;
    m.phi21 = -wn * wn * h * e;
    m.phi22 = e * (1 - wn * h);
    m.gamma1 = 1 - e * (1 + wn * h);
    m.gamma2 = wn * wn * h * e;
    m.wn = wn;
    return m;
  }
};

/// State of one command filter (value, rate).
template <class Scalar> struct CommandFilterState {
  Scalar x1 = 0, x2 = 0;
  bool started = false;
};

/// Outputs the filtered value, rate and acceleration for the held input u, then advances
/// the filter by one step. The first call starts the filter at rest on u.
template <class Scalar> void commandFilterStep(const CommandFilterModel<Scalar>& m,
                                               CommandFilterState<Scalar>& st, Scalar u,
                                               Scalar& value, Scalar& rate, Scalar& acceleration) {
  if (!st.started) {
    st.x1 = u;
    st.x2 = 0;
    st.started = true;
  }
  value = st.x1;
  rate = st.x2;
  acceleration = m.wn * m.wn * (u - st.x1) - 2 * m.wn * st.x2;
  const Scalar x1 = m.phi11 * st.x1 + m.phi12 * st.x2 + m.gamma1 * u;
  const Scalar x2 = m.phi21 * st.x1 + m.phi22 * st.x2 + m.gamma2 * u;
  st.x1 = x1;
  st.x2 = x2;
}

}  // namespace formation
