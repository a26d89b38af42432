#pragma once
/// \file converter.hpp
/// The converter of eq. 19 (with the mass, as the authors' code has it): from the position
/// loop's U and the desired yaw to the desired roll, pitch and total thrust,
///   theta_d = atan((ux cos psi_d + uy sin psi_d) / (uz + g))
///   phi_d   = atan(cos theta_d (ux sin psi_d - uy cos psi_d) / (uz + g))
///   ft      = m (uz + g) / (cos phi_d cos theta_d)
/// It inverts eq. 18 exactly: R(phi_d, theta_d, psi_d) e3 ft/m - g e3 = U, also when
/// uz + g < 0 (then ft < 0, which the paper's model allows). At uz + g = 0 it does not
/// divide: it reports ConverterStatus::vertical_singular (see convertToAttitude).

#include <cmath>
#include <limits>

#include "formation/types.hpp"

namespace formation {

enum class ConverterStatus {
  ok = 0,
  vertical_singular,  ///< |uz + g| below the threshold: no thrust direction realises U
  non_finite_input,   ///< U or psi_d is not finite: the outputs are NaN
};

template <class Scalar> struct AttitudeCommand {
  Scalar phi = 0;     ///< phi_d [rad]
  Scalar theta = 0;   ///< theta_d [rad]
  Scalar psi = 0;     ///< psi_d [rad] (passed through)
  Scalar thrust = 0;  ///< ft [N]
  ConverterStatus status = ConverterStatus::ok;
};

/// eq. 19. `singular_threshold` [m/s^2]: below |uz + g| of this the command is singular; then
/// theta_d and phi_d take their limits (+-pi/2 towards the horizontal demand, 0 where there
/// is none) and ft = 0, and the status says so.
template <class Scalar>
AttitudeCommand<Scalar> convertToAttitude(Scalar mass, NonDeducedT<Scalar> gravity,
                                          const NonDeducedT<Vec3<Scalar>>& U,
                                          NonDeducedT<Scalar> psi_d,
                                          NonDeducedT<Scalar> singular_threshold = Scalar(1e-9)) {
  AttitudeCommand<Scalar> cmd;
  cmd.psi = psi_d;
  const Scalar cpsi = std::cos(psi_d), spsi = std::sin(psi_d);
  const Scalar a = U.x() * cpsi + U.y() * spsi;  // demand along the heading
  const Scalar b = U.x() * spsi - U.y() * cpsi;  // demand across it
  const Scalar w = U.z() + gravity;
  if (!U.allFinite() || !std::isfinite(psi_d)) {
    cmd.phi = cmd.theta = cmd.thrust = std::numeric_limits<Scalar>::quiet_NaN();
    cmd.status = ConverterStatus::non_finite_input;
    return cmd;
  }
  if (!(std::abs(w) > singular_threshold)) {
    const Scalar half_pi = Scalar(M_PI / 2);
    cmd.theta = a > 0 ? half_pi : (a < 0 ? -half_pi : Scalar(0));
    cmd.phi = a == 0 ? (b > 0 ? half_pi : (b < 0 ? -half_pi : Scalar(0))) : Scalar(0);
    cmd.thrust = 0;
    cmd.status = ConverterStatus::vertical_singular;
    return cmd;
  }
  cmd.theta = std::atan(a / w);
  cmd.phi = std::atan(std::cos(cmd.theta) * b / w);
  cmd.thrust = mass * w / (std::cos(cmd.phi) * std::cos(cmd.theta));
  return cmd;
}

/// eq. 19 with a tilt limit (INTERFACES.md `vehicle.max_tilt`), after PX4's position
/// controller (PositionControl.cpp: limitTilt, then "prioritize vertical control" with
/// thrust_max_xy = sqrt(thr_max^2 - thr_z^2)): the desired force F = m (U + g e3) keeps its
/// vertical component first, capped at `thrust_max` (and floored at 0: a tilt-limited vehicle
/// never points its thrust down), and its horizontal part is scaled down to at most
/// Fz tan(max_tilt) and at most sqrt(thrust_max^2 - Fz^2), then eq. 19 runs on the result.
/// `limited` says whether the demand was changed. thrust_max = infinity: no thrust cap.
template <class Scalar> AttitudeCommand<Scalar> convertToAttitudeTiltLimited(
    Scalar mass, NonDeducedT<Scalar> gravity, const NonDeducedT<Vec3<Scalar>>& U,
    NonDeducedT<Scalar> psi_d, NonDeducedT<Scalar> max_tilt, NonDeducedT<Scalar> thrust_max,
    bool& limited) {
  limited = false;
  if (!U.allFinite() || !std::isfinite(psi_d)) return convertToAttitude(mass, gravity, U, psi_d);
  Scalar fz = mass * (U.z() + gravity);
  Scalar fx = mass * U.x(), fy = mass * U.y();
  if (fz > thrust_max) {
    fz = thrust_max;
    limited = true;
  }
  if (fz < 0) {
    fz = 0;
    limited = true;
  }
  Scalar max_xy = fz * std::tan(max_tilt);
  if (thrust_max < std::numeric_limits<Scalar>::infinity())
    max_xy = std::min(max_xy, std::sqrt(std::max(Scalar(0), thrust_max * thrust_max - fz * fz)));
  const Scalar xy = std::sqrt(fx * fx + fy * fy);
  if (xy > max_xy) {
    const Scalar k = xy > 0 ? max_xy / xy : Scalar(0);
    fx *= k;
    fy *= k;
    limited = true;
  }
  if (!limited) return convertToAttitude(mass, gravity, U, psi_d);
  const Vec3<Scalar> U_limited(fx / mass, fy / mass, fz / mass - gravity);
  return convertToAttitude(mass, gravity, U_limited, psi_d);
}

}  // namespace formation
