#pragma once
/// \file quadrotor.hpp
/// Quadrotor rigid-body model, paper eq. 2, and fixed-step integrators (RK4, explicit Euler).
///
/// Translational (world frame, z up):  xi_dd = R(phi, theta, psi) e3 ft/m - g e3 + d/m
/// Rotational (as printed in eq. 2, Euler-angle accelerations driven by the torques):
///   phi_dd   = (theta_d psi_d (Iy - Iz) + tau_phi)   / Ix
///   theta_dd = (phi_d   psi_d (Iz - Ix) + tau_theta) / Iy
///   psi_dd   = (phi_d theta_d (Ix - Iy) + tau_psi)   / Iz

#include <algorithm>
#include <cmath>
#include <limits>

#include "formation/fields.hpp"
#include "formation/rotors.hpp"
#include "formation/types.hpp"

namespace formation {

/// Vehicle parameters. Defaults: paper Table 1 (AscTec Hummingbird).
template <class Scalar> struct QuadrotorParams {
  Scalar mass = Scalar(0.68);     ///< m [kg]
  Scalar gravity = Scalar(9.81);  ///< g [m/s^2]
  Vec3<Scalar> inertia =
      Vec3<Scalar>(Scalar(0.007), Scalar(0.007), Scalar(0.012));  ///< Ix, Iy, Iz [kg m^2]
  Scalar arm_length = Scalar(0.17);  ///< l [m] (not used by eq. 2; the rotors' arm, plant.rotors)
  /// Tilt limit [rad] every converter keeps the commanded attitude within (converter.hpp,
  /// convertToAttitudeTiltLimited); infinity: none.
  Scalar max_tilt = std::numeric_limits<Scalar>::infinity();

  bool hasTiltLimit() const { return max_tilt < std::numeric_limits<Scalar>::infinity(); }
};

/// `vehicle`: the keys of QuadrotorParams (fields.hpp). max_tilt (absent: none, infinity) is
/// read, written and checked by hand; `vehicle.radius` is the scenario's, not this struct's.
template <class Scalar> constexpr auto fields(Tag<QuadrotorParams<Scalar>>) {
  using S = QuadrotorParams<Scalar>;
  return std::make_tuple(
      field("mass", &S::mass, rules::positive, "kg", "m"),
      field("gravity", &S::gravity, rules::positive, "m/s^2", "g"),
      field("inertia", &S::inertia, rules::positive, "kg m^2", "Ix, Iy, Iz")
          .expecting("3 numbers > 0"),
      field("arm_length", &S::arm_length, rules::positive, "m",
            "l (not used by eq. 2; the rotors' arm)"),
      field("max_tilt", &S::max_tilt, rules::tilt, "rad",
            "the tilt every converter keeps the commanded attitude within; absent: none")
          .byHand());
}

/// State of one vehicle: position, velocity, Euler angles (roll, pitch, yaw) and their rates.
template <class Scalar> struct QuadrotorState {
  Vec3<Scalar> position = Vec3<Scalar>::Zero();    ///< xi = [x, y, z] [m]
  Vec3<Scalar> velocity = Vec3<Scalar>::Zero();    ///< xi_dot [m/s]
  Vec3<Scalar> euler = Vec3<Scalar>::Zero();       ///< Xi = [phi, theta, psi] [rad]
  Vec3<Scalar> euler_rate = Vec3<Scalar>::Zero();  ///< Xi_dot [rad/s]

  bool allFinite() const {
    return position.allFinite() && velocity.allFinite() && euler.allFinite() &&
           euler_rate.allFinite();
  }
};

/// Control inputs of eq. 1: total thrust and body torques.
template <class Scalar> struct QuadrotorInput {
  Scalar thrust = 0;                           ///< ft [N]
  Vec3<Scalar> torque = Vec3<Scalar>::Zero();  ///< tau_phi, tau_theta, tau_psi [N m]
};

/// Body z axis in the world frame, R(phi, theta, psi) e3 (ZYX Euler angles), as in eq. 2.
template <class Scalar> Vec3<Scalar> thrustDirection(const Vec3<Scalar>& euler) {
  const Scalar cphi = std::cos(euler.x()), sphi = std::sin(euler.x());
  const Scalar cth = std::cos(euler.y()), sth = std::sin(euler.y());
  const Scalar cpsi = std::cos(euler.z()), spsi = std::sin(euler.z());
  return Vec3<Scalar>(cphi * sth * cpsi + sphi * spsi, cphi * sth * spsi - sphi * cpsi, cphi * cth);
}

/// Translational acceleration of eq. 2 from the thrust term R e3 ft/m already computed
/// (`thrust_acceleration`) [m/s^2].
template <class Scalar> Vec3<Scalar> translationalAccelerationFromThrust(
    const QuadrotorParams<Scalar>& p, const NonDeducedT<Vec3<Scalar>>& thrust_acceleration,
    const NonDeducedT<Vec3<Scalar>>& disturbance_force) {
  Vec3<Scalar> a = thrust_acceleration + disturbance_force / p.mass;
  a.z() -= p.gravity;
  return a;
}

/// Translational acceleration of eq. 2 for thrust direction given by `euler` [m/s^2].
template <class Scalar>
Vec3<Scalar> translationalAcceleration(const QuadrotorParams<Scalar>& p,
                                       const NonDeducedT<Vec3<Scalar>>& euler,
                                       NonDeducedT<Scalar> thrust,
                                       const NonDeducedT<Vec3<Scalar>>& disturbance_force) {
  return translationalAccelerationFromThrust(
      p, Vec3<Scalar>(thrustDirection(euler) * (thrust / p.mass)), disturbance_force);
}

/// Rotational acceleration of eq. 2 [rad/s^2].
template <class Scalar>
Vec3<Scalar> rotationalAcceleration(const QuadrotorParams<Scalar>& p,
                                    const NonDeducedT<Vec3<Scalar>>& euler_rate,
                                    const NonDeducedT<Vec3<Scalar>>& torque) {
  const Scalar Ix = p.inertia.x(), Iy = p.inertia.y(), Iz = p.inertia.z();
  const Scalar dphi = euler_rate.x(), dth = euler_rate.y(), dpsi = euler_rate.z();
  return Vec3<Scalar>((dth * dpsi * (Iy - Iz) + torque.x()) / Ix,
                      (dphi * dpsi * (Iz - Ix) + torque.y()) / Iy,
                      (dphi * dth * (Ix - Iy) + torque.z()) / Iz);
}

/// How the simulated vehicle is closed around the controller (INTERFACES.md `plant`).
enum class AttitudeCoupling {
  actual,  ///< eq. 2 as is: the translational dynamics see the simulated attitude
  commanded,  ///< translational dynamics driven by the converter's commanded angles (ideal inner loop),
              ///< as the authors' Simulink model that produced the paper's figures is wired
};

enum class Integrator { rk4, euler };

/// Rotational dynamics of the simulated vehicle (INTERFACES.md `plant.rotational`).
enum class RotationalModel {
  euler,       ///< eq. 2 as printed: Euler-angle accelerations driven by the torques
  rigid_body,  ///< quaternion attitude, body rates, I w_dot = tau - w x I w (rigid_body.hpp)
};

namespace detail {
/// The largest total thrust [N] under the limits of `p` (PlantOptions, ActuatorLimits): thrust
/// limits, rotors; infinity if none.
template <class Scalar, class Limits> Scalar thrustCeilingOf(const Limits& p) {
  Scalar c = std::numeric_limits<Scalar>::infinity();
  if (p.limit_thrust) c = std::min(c, p.thrust_max);
  if (p.has_rotors) c = std::min(c, p.rotors.maxCollective());
  return c;
}
}  // namespace detail

/// The attitude substep h = dt / attitude_substeps [s], NaN when the count is below 1: the one
/// place it is computed (the closed loop, the controller, the vehicle, the checks, the program).
template <class Scalar> Scalar substepOf(Scalar dt, int attitude_substeps) {
  return attitude_substeps >= 1 ? dt / Scalar(attitude_substeps)
                                : std::numeric_limits<Scalar>::quiet_NaN();
}

/// Plant options. Thrust limits are off unless `limit_thrust`.
template <class Scalar> struct PlantOptions {
  AttitudeCoupling attitude_coupling = AttitudeCoupling::actual;
  bool limit_thrust = false;
  Scalar thrust_min = 0;           ///< [N], used when limit_thrust
  Scalar thrust_max = Scalar(20);  ///< [N], used when limit_thrust
  int attitude_substeps = 1;       ///< attitude loop + plant run at dt / attitude_substeps
  Integrator integrator = Integrator::rk4;
  // The physical plant (physical_plant.hpp); every member's default keeps eq. 2 as today.
  RotationalModel rotational = RotationalModel::euler;
  bool has_rotors = false;     ///< rotors with limits and lag (plant.rotors)
  RotorParams<Scalar> rotors;  ///< used when has_rotors
  Vec3<Scalar> drag =
      Vec3<Scalar>::Zero();  ///< linear drag [N s/m], world frame: F = drag * (v_air - v)
  Scalar mass = 0;           ///< true mass [kg] when it differs from the vehicle's; 0: the same
  Vec3<Scalar> inertia = Vec3<Scalar>::Zero();  ///< true Ix, Iy, Iz [kg m^2]; 0: the vehicle's

  /// Whether any physical-plant feature is set (otherwise the plant is eq. 2 as printed).
  bool physical() const {
    return rotational != RotationalModel::euler || has_rotors || drag.any() || mass > 0 ||
           inertia.any();
  }
  /// The simulated vehicle: `vehicle` with the true mass and inertia where they are set.
  QuadrotorParams<Scalar> trueVehicle(const QuadrotorParams<Scalar>& vehicle) const {
    QuadrotorParams<Scalar> v = vehicle;
    if (mass > 0) v.mass = mass;
    if (inertia.any()) v.inertia = inertia;
    return v;
  }
  /// The largest total thrust the plant can give [N] (thrust limits, rotors), infinity if none.
  Scalar thrustCeiling() const { return detail::thrustCeilingOf<Scalar>(*this); }

  Scalar clampThrust(Scalar ft) const {
    return limit_thrust ? std::clamp(ft, thrust_min, thrust_max) : ft;
  }
};

/// `plant`: the keys of PlantOptions in that section (fields.hpp; attitude_substeps and
/// integrator are top-level keys, the scenario's top-level table). The choices, thrust_limits
/// (a pair whose order, min < max, ties its two numbers) and the rotors (their own table,
/// RotorParams) are read, written and checked by hand beside the table (src/scenario.cpp,
/// validatePlant); drag, mass and inertia are unset at 0 (the vehicle's, no drag).
template <class Scalar> constexpr auto fields(Tag<PlantOptions<Scalar>>) {
  using S = PlantOptions<Scalar>;
  return std::make_tuple(
      field("attitude_coupling", &S::attitude_coupling, "",
            "actual or commanded (the converter's angles drive the translation)")
          .byHand(),
      field("thrust_limits", &S::limit_thrust, "N",
            "[min, max]: the collective thrust clamped to it; absent: no limits")
          .expecting("[min, max] finite, min < max (N)")
          .byHand(),
      field("rotational", &S::rotational, "", "euler (eq. 2 as printed) or rigid_body").byHand(),
      field("rotors", &S::has_rotors, "", "the rotors (plant.rotors); absent: none")
          .expecting("a mapping")
          .byHand(),
      field("drag", &S::drag, rules::nonnegative, "N s/m",
            "linear drag, world frame: F = drag * (v_air - v); 0: none")
          .expecting("3 numbers >= 0 (N s/m)")
          .unsetByDefault(),
      field("mass", &S::mass, rules::positive, "kg",
            "true mass when it differs from the vehicle's; 0: the same")
          .expecting("a number > 0 (0: the vehicle's)")
          .unsetByDefault(),
      field("inertia", &S::inertia, rules::positive, "kg m^2", "true Ix, Iy, Iz; 0: the vehicle's")
          .expecting("3 numbers > 0")
          .unsetByDefault());
}

/// Time derivative of the state. `translational_euler` is the attitude that drives the
/// translational dynamics: the state's own angles (actual coupling) or the commanded ones.
template <class Scalar>
QuadrotorState<Scalar> stateDerivative(const QuadrotorParams<Scalar>& p,
                                       const QuadrotorState<Scalar>& x,
                                       const QuadrotorInput<Scalar>& u,
                                       const Vec3<Scalar>& translational_euler,
                                       const Vec3<Scalar>& disturbance_force) {
  QuadrotorState<Scalar> dx;
  dx.position = x.velocity;
  dx.velocity = translationalAcceleration(p, translational_euler, u.thrust, disturbance_force);
  dx.euler = x.euler_rate;
  dx.euler_rate = rotationalAcceleration(p, x.euler_rate, u.torque);
  return dx;
}

/// x + h * dx, component by component.
template <class Scalar> QuadrotorState<Scalar> addScaled(const QuadrotorState<Scalar>& x, Scalar h,
                                                         const QuadrotorState<Scalar>& dx) {
  QuadrotorState<Scalar> y;
  y.position = x.position + h * dx.position;
  y.velocity = x.velocity + h * dx.velocity;
  y.euler = x.euler + h * dx.euler;
  y.euler_rate = x.euler_rate + h * dx.euler_rate;
  return y;
}

/// Advances the plant by h with the input held (zero-order hold) and the disturbance force
/// evaluated at each integrator stage: `wind(t)` returns a force [N] in the world frame.
/// `commanded_euler` is used for the translational dynamics when the coupling is `commanded`.
///
/// What does not change between the stages is computed once (the same numbers, bit for bit,
/// as evaluating stateDerivative at every stage): with commanded coupling the thrust term
/// R(commanded) e3 ft/m (six trigonometric functions), and RK4's two midpoint stages share
/// one wind evaluation at t + h/2 (`wind` is a function of time).
namespace detail {
/// What integratePlantFrom reads of a model, as references (integratePlant's arguments).
template <class Scalar> struct PlantModelRef {
  const QuadrotorParams<Scalar>& vehicle;
  const PlantOptions<Scalar>& plant;
};
/// What integratePlantFrom advances and reads of a vehicle's data, as references.
template <class Scalar> struct PlantDataRef {
  QuadrotorState<Scalar>& state;
  const QuadrotorInput<Scalar>& input;
  Vec3<Scalar> disturbance;
};

/// integratePlant on a vehicle's `model` (a VehicleModel or a UavModel: its `vehicle` and
/// `plant`) and `data` (a VehicleData: its `state` advanced under its `input`), with the wind
/// at t, `data.disturbance` = wind(t), already evaluated by the caller.
template <class Scalar, class M, class D, class WindFn>
void integratePlantFrom(const M& model, D& data, const Vec3<Scalar>& commanded_euler,
                        const WindFn& wind, Scalar t, Scalar h) {
  const QuadrotorParams<Scalar>& p = model.vehicle;
  QuadrotorState<Scalar>& x = data.state;
  const QuadrotorInput<Scalar>& u = data.input;
  const bool commanded = model.plant.attitude_coupling == AttitudeCoupling::commanded;
  const Vec3<Scalar> commanded_thrust =
      commanded ? Vec3<Scalar>(thrustDirection(commanded_euler) * (u.thrust / p.mass))
                : Vec3<Scalar>::Zero();
  auto f = [&](const QuadrotorState<Scalar>& s, const Vec3<Scalar>& force) {
    QuadrotorState<Scalar> dx;
    dx.position = s.velocity;
    dx.velocity = commanded ? translationalAccelerationFromThrust(p, commanded_thrust, force)
                            : translationalAcceleration(p, s.euler, u.thrust, force);
    dx.euler = s.euler_rate;
    dx.euler_rate = rotationalAcceleration(p, s.euler_rate, u.torque);
    return dx;
  };
  if (model.plant.integrator == Integrator::euler) {
    x = addScaled(x, h, f(x, data.disturbance));
    return;
  }
  const Scalar half = h / 2;
  const Vec3<Scalar> wind_half(wind(t + half));
  const QuadrotorState<Scalar> k1 = f(x, data.disturbance);
  const QuadrotorState<Scalar> k2 = f(addScaled(x, half, k1), wind_half);
  const QuadrotorState<Scalar> k3 = f(addScaled(x, half, k2), wind_half);
  const QuadrotorState<Scalar> k4 = f(addScaled(x, h, k3), Vec3<Scalar>(wind(t + h)));
  const Scalar w = h / 6;
  x.position += w * (k1.position + 2 * k2.position + 2 * k3.position + k4.position);
  x.velocity += w * (k1.velocity + 2 * k2.velocity + 2 * k3.velocity + k4.velocity);
  x.euler += w * (k1.euler + 2 * k2.euler + 2 * k3.euler + k4.euler);
  x.euler_rate += w * (k1.euler_rate + 2 * k2.euler_rate + 2 * k3.euler_rate + k4.euler_rate);
}
}  // namespace detail

/// Advances the plant by h (see above).
template <class Scalar, class WindFn>
void integratePlant(const QuadrotorParams<Scalar>& p, const PlantOptions<Scalar>& options,
                    QuadrotorState<Scalar>& x, const QuadrotorInput<Scalar>& u,
                    const NonDeducedT<Vec3<Scalar>>& commanded_euler, const WindFn& wind,
                    NonDeducedT<Scalar> t, NonDeducedT<Scalar> h) {
  const detail::PlantModelRef<Scalar> m{p, options};
  detail::PlantDataRef<Scalar> d{x, u, Vec3<Scalar>(wind(t))};
  detail::integratePlantFrom(m, d, Vec3<Scalar>(commanded_euler), wind, Scalar(t), Scalar(h));
}

using QuadrotorParamsd = QuadrotorParams<double>;
using QuadrotorStated = QuadrotorState<double>;

using QuadrotorParamsf = QuadrotorParams<float>;
using QuadrotorStatef = QuadrotorState<float>;

}  // namespace formation
