#pragma once
/// \file rotors.hpp
/// Four rotors: their geometry, the mixer (commanded thrust and torques -> rotor thrusts),
/// the per-rotor limits and the first-order motor lag (INTERFACES.md `plant.rotors`).
///
/// Body frame: x forward, y left, z up (the world is z up). Rotor i sits at (x_i, y_i) with
/// spin sign s_i and gives a thrust f_i >= 0 along body z and a reaction torque s_i c f_i
/// about it, c = torque_coefficient / thrust_coefficient [m]. The wrench is
///   ft = sum f_i,  tau_phi = sum y_i f_i,  tau_theta = -sum x_i f_i,  tau_psi = c sum s_i f_i.
/// `plus`: front (l, 0), left (0, l), back (-l, 0), right (0, -l), spins (+, -, +, -), as the
/// RotorS Hummingbird (rotors_description/urdf/hummingbird.xacro: front and back cw, left and
/// right ccw). `x`: the same rotated by +45 deg (front-left, back-left, back-right, front-right).
/// For both, sum x_i = sum y_i = sum x_i y_i = sum s_i x_i = sum s_i y_i = 0, so the exact
/// inverse is f_i = ft/4 + (y_i tau_phi - x_i tau_theta) / (2 l^2) + s_i tau_psi / (4 c).
///
/// Mixer priority when the command is infeasible (0 <= f_i <= max_thrust), as PX4's multirotor
/// mixer does with airmode off (MixerMultirotor mix_airmode_disabled: thrust may be reduced to
/// keep the attitude torques, never increased; yaw is desaturated last):
///   1. roll/pitch part r_i; if its spread max r - min r exceeds max_thrust, r is scaled down
///      (both torques by the same factor, so the torque direction is kept);
///   2. the collective ft/4 (floored at 0) is lowered to max_thrust - max r if a rotor would
///      exceed its maximum (thrust sacrificed for attitude); if a rotor would go below zero,
///      the collective is not raised (that would climb): r is scaled down until it fits;
///   3. the yaw part is added scaled by the largest k in [0, 1] that keeps every rotor inside.
/// So roll/pitch > collective thrust > yaw at the top of the range, and the collective thrust
/// is kept at the bottom. Any change in 1-3 marks the step as rotor-saturated.
///
/// Rotor faults: `efficiency` (default 1 for each rotor) is the fraction of its thrust rotor i
/// gives: wrench() (the forward map from the rotors' thrusts to the wrench the vehicle feels)
/// takes e_i f_i for rotor i's thrust f_i, so a rotor at 0.6 gives 60 % of its thrust and of its
/// reaction torque. The mixer does not know (it allocates for healthy rotors, as a flight
/// controller that has not detected the fault); unmix() stays the inverse of the healthy map.
/// With every efficiency 1 the products are exact (e_i f_i = f_i), every result unchanged.
///
/// Motor lag: each rotor's thrust follows its command through 1 / (time_constant s + 1),
/// discretised exactly for a held command: f += (1 - exp(-h / T)) (f_cmd - f). The lag is on
/// thrust (RotorPy and RotorS lag the rotor speed; at small signal the two agree, and on thrust
/// a step reaches 1 - 1/e = 63.2 % at one time constant exactly).

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

#include "formation/fields.hpp"
#include "formation/types.hpp"

namespace formation {

template <class Scalar> using Vec4 = Eigen::Matrix<Scalar, 4, 1>;

enum class RotorConfiguration { x, plus };

/// Rotor parameters. Defaults: RotorS Hummingbird (hummingbird.xacro: motor_constant
/// 8.54858e-6 N/(rad/s)^2, moment_constant 0.016 m, max_rot_velocity 838 rad/s,
/// time_constant_up 0.0125 s; arm 0.17 m, paper Table 1).
template <class Scalar> struct RotorParams {
  RotorConfiguration configuration = RotorConfiguration::plus;
  Scalar thrust_coefficient = Scalar(8.54858e-6);          ///< k_f [N / (rad/s)^2]
  Scalar torque_coefficient = Scalar(8.54858e-6 * 0.016);  ///< k_m [N m / (rad/s)^2]
  Scalar max_thrust = Scalar(8.54858e-6 * 838.0 * 838.0);  ///< per rotor [N] (k_f max_speed^2)
  Scalar time_constant = 0;                                ///< first-order lag [s]; 0: none
  Scalar arm_length = Scalar(0.17);                        ///< l [m]: set it to the vehicle's
  /// Each rotor's efficiency: the fraction of its thrust it gives, in [0, 1] (1: healthy).
  Vec4<Scalar> efficiency = Vec4<Scalar>::Ones();

  /// `plant.rotors`: the keys (fields.hpp). configuration (a choice) and max_thrust (or the
  /// scenario's max_speed, k_f max_speed^2) are read by hand; arm_length is vehicle.arm_length.
  friend constexpr auto fields(Tag<RotorParams>) {
    using S = RotorParams;
    return std::make_tuple(
        field("configuration", &S::configuration, "",
              "x or plus: the rotors on the diagonals or on the axes")
            .byHand(),
        field("thrust_coefficient", &S::thrust_coefficient, rules::positive, "N/(rad/s)^2", "k_f")
            .requiredKey(),
        field("torque_coefficient", &S::torque_coefficient, rules::positive, "N m/(rad/s)^2", "k_m")
            .requiredKey(),
        field("max_thrust", &S::max_thrust, rules::positive, "N",
              "per rotor (or max_speed [rad/s]: k_f max_speed^2)")
            .byHand(),
        field("time_constant", &S::time_constant, rules::nonnegative, "s",
              "first-order lag; 0: none"));
  }

  /// c = k_m / k_f [m]: reaction torque per newton of thrust.
  Scalar yawCoefficient() const { return torque_coefficient / thrust_coefficient; }

  /// Rotor i's position (x_i, y_i) [m] and spin sign s_i.
  void rotor(int i, Scalar& x, Scalar& y, Scalar& s) const {
    const Scalar l = arm_length;
    const Scalar a = l / std::sqrt(Scalar(2));
    static constexpr int px[4] = {1, 0, -1, 0}, py[4] = {0, 1, 0, -1};    // plus
    static constexpr int qx[4] = {1, -1, -1, 1}, qy[4] = {1, 1, -1, -1};  // x
    if (configuration == RotorConfiguration::plus) {
      x = l * Scalar(px[i]);
      y = l * Scalar(py[i]);
    } else {
      x = a * Scalar(qx[i]);
      y = a * Scalar(qy[i]);
    }
    s = (i % 2 == 0) ? Scalar(1) : Scalar(-1);
  }

  /// Collective thrust range [0, 4 max_thrust] [N].
  Scalar minCollective() const { return 0; }
  Scalar maxCollective() const { return 4 * max_thrust; }

  /// Per-axis torque authority [N m] at collective thrust `thrust` with the collective kept:
  /// the largest |tau| on one axis alone (the others zero) that the mixer realises without
  /// saturating. Zero outside the collective range.
  Vec3<Scalar> torqueAuthority(Scalar thrust) const {
    const Scalar base = thrust / 4;
    const Scalar margin = std::max(Scalar(0), std::min(base, max_thrust - base));  // per rotor
    return Vec3<Scalar>(rollPitchPerRotor() * margin, rollPitchPerRotor() * margin,
                        4 * yawCoefficient() * margin);
  }

  /// Largest torque per axis over every collective (the collective at half range) [N m].
  Vec3<Scalar> maxTorque() const { return torqueAuthority(2 * max_thrust); }

  /// Wrench [ft, tau_phi, tau_theta, tau_psi] of the rotor thrusts f, each rotor giving
  /// efficiency[i] f[i].
  Vec4<Scalar> wrench(const Vec4<Scalar>& f) const {
    Vec4<Scalar> w = Vec4<Scalar>::Zero();
    const Scalar c = yawCoefficient();
    for (int i = 0; i < 4; ++i) {
      Scalar x, y, s;
      rotor(i, x, y, s);
      const Scalar fi = efficiency[i] * f[i];
      w[0] += fi;
      w[1] += y * fi;
      w[2] -= x * fi;
      w[3] += s * c * fi;
    }
    return w;
  }

  /// Exact inverse of wrench() with healthy rotors (no limits).
  Vec4<Scalar> unmix(Scalar thrust, const Vec3<Scalar>& torque) const {
    Vec4<Scalar> f;
    const Scalar l2 = 2 * arm_length * arm_length, c4 = 4 * yawCoefficient();
    for (int i = 0; i < 4; ++i) {
      Scalar x, y, s;
      rotor(i, x, y, s);
      f[i] = thrust / 4 + (y * torque.x() - x * torque.y()) / l2 + s * torque.z() / c4;
    }
    return f;
  }

  /// The mixer with the priority of the file comment: rotor thrusts within [0, max_thrust].
  /// `saturated` is set when the command could not be realised exactly.
  Vec4<Scalar> mix(Scalar thrust, const Vec3<Scalar>& torque, bool& saturated) const {
    saturated = false;
    const Scalar l2 = 2 * arm_length * arm_length, c4 = 4 * yawCoefficient();
    Vec4<Scalar> r, yaw;
    for (int i = 0; i < 4; ++i) {
      Scalar x, y, s;
      rotor(i, x, y, s);
      r[i] = (y * torque.x() - x * torque.y()) / l2;
      yaw[i] = s * torque.z() / c4;
    }
    // 1. roll and pitch.
    const Scalar spread = r.maxCoeff() - r.minCoeff();
    if (spread > max_thrust) {
      r *= max_thrust / spread;
      saturated = true;
    }
    // 2. collective: lowered to fit under the maximum, never raised to fit above zero.
    Scalar base = thrust / 4;
    if (!(base >= 0)) {
      base = 0;
      saturated = true;
    }
    const Scalar hi = max_thrust - r.maxCoeff();
    if (base > hi) {
      base = hi;
      saturated = true;
    }
    const Scalar lo = -r.minCoeff();
    if (base < lo) {  // lo > 0 here; base >= 0
      r *= base / lo;
      saturated = true;
    }
    Vec4<Scalar> f = r.array() + base;
    // 3. yaw.
    Scalar k = 1;
    for (int i = 0; i < 4; ++i) {
      if (yaw[i] > 0) k = std::min(k, (max_thrust - f[i]) / yaw[i]);
      if (yaw[i] < 0) k = std::min(k, f[i] / -yaw[i]);
    }
    k = std::max(k, Scalar(0));
    if (k < 1) saturated = true;
    f += k * yaw;
    return f.cwiseMax(Scalar(0)).cwiseMin(max_thrust);  // rounding only
  }

  /// Exact lag factor for a step h: f += lagFactor(h) (f_cmd - f).
  Scalar lagFactor(Scalar h) const {
    return time_constant > 0 ? -std::expm1(-h / time_constant) : Scalar(1);
  }

 private:
  /// Roll (= pitch) torque per newton of per-rotor margin: 2 l (plus), 2 sqrt(2) l (x).
  Scalar rollPitchPerRotor() const {
    return configuration == RotorConfiguration::plus ? 2 * arm_length
                                                     : 2 * std::sqrt(Scalar(2)) * arm_length;
  }
};

using RotorParamsd = RotorParams<double>;
using RotorParamsf = RotorParams<float>;

}  // namespace formation
