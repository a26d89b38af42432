#pragma once
/// \file rigid_body.hpp
/// Rigid-body attitude (INTERFACES.md `plant.rotational: rigid_body`): a unit quaternion q
/// (body to world) and the body angular rates w, with
///   q_dot = q (x) (0, w) / 2,    I w_dot = tau - w x (I w)     (Euler's equations)
/// No gimbal lock at any attitude. The controllers still read ZYX Euler angles (roll phi,
/// pitch theta, yaw psi) and their rates, computed from (q, w); at theta = +-pi/2 exactly the
/// Euler rates are singular and are computed with |cos theta| floored at 1e-9 (finite, large).
///
/// ZYX convention, as thrustDirection() in quadrotor.hpp: R = Rz(psi) Ry(theta) Rx(phi), and
///   w = [phi_d - psi_d s_theta,
///        theta_d c_phi + psi_d s_phi c_theta,
///        -theta_d s_phi + psi_d c_phi c_theta].

#include <cmath>

#include <Eigen/Geometry>

#include "formation/types.hpp"

namespace formation {

template <class Scalar> using Quat = Eigen::Quaternion<Scalar>;

/// q = Rz(psi) Ry(theta) Rx(phi).
template <class Scalar> Quat<Scalar> quaternionFromEuler(const Vec3<Scalar>& euler) {
  using AA = Eigen::AngleAxis<Scalar>;
  return Quat<Scalar>(AA(euler.z(), Vec3<Scalar>::UnitZ()) * AA(euler.y(), Vec3<Scalar>::UnitY()) *
                      AA(euler.x(), Vec3<Scalar>::UnitX()));
}

/// ZYX Euler angles of q: phi, psi in (-pi, pi], theta in [-pi/2, pi/2].
template <class Scalar> Vec3<Scalar> eulerFromQuaternion(const Quat<Scalar>& q) {
  const Mat3<Scalar> R = q.toRotationMatrix();
  const Scalar s = std::max(Scalar(-1), std::min(Scalar(1), -R(2, 0)));
  return Vec3<Scalar>(std::atan2(R(2, 1), R(2, 2)), std::asin(s), std::atan2(R(1, 0), R(0, 0)));
}

/// Body rates from Euler-angle rates.
template <class Scalar>
Vec3<Scalar> bodyRatesFromEulerRates(const Vec3<Scalar>& euler, const Vec3<Scalar>& rate) {
  const Scalar cp = std::cos(euler.x()), sp = std::sin(euler.x());
  const Scalar ct = std::cos(euler.y()), st = std::sin(euler.y());
  return Vec3<Scalar>(rate.x() - rate.z() * st, rate.y() * cp + rate.z() * sp * ct,
                      -rate.y() * sp + rate.z() * cp * ct);
}

/// Euler-angle rates from body rates (the inverse of bodyRatesFromEulerRates).
template <class Scalar>
Vec3<Scalar> eulerRatesFromBodyRates(const Vec3<Scalar>& euler, const Vec3<Scalar>& w) {
  const Scalar cp = std::cos(euler.x()), sp = std::sin(euler.x());
  Scalar ct = std::cos(euler.y());
  const Scalar st = std::sin(euler.y());
  const Scalar floor = Scalar(1e-9);
  if (std::abs(ct) < floor) ct = ct < 0 ? -floor : floor;
  const Scalar a = w.y() * sp + w.z() * cp;
  return Vec3<Scalar>(w.x() + a * st / ct, w.y() * cp - w.z() * sp, a / ct);
}

/// ZYX angles of q and their rates for body rates w in one pass, the sines and cosines taken
/// from the rotation matrix (what eulerFromQuaternion and eulerRatesFromBodyRates give, with
/// four trigonometric calls fewer; |cos theta| floored at 1e-9 likewise).
template <class Scalar> void eulerAndRatesFromAttitude(const Quat<Scalar>& q, const Vec3<Scalar>& w,
                                                       Vec3<Scalar>& euler, Vec3<Scalar>& rate) {
  const Mat3<Scalar> R = q.toRotationMatrix();
  const Scalar st = std::max(Scalar(-1), std::min(Scalar(1), -R(2, 0)));
  Scalar ct = std::sqrt(R(2, 1) * R(2, 1) + R(2, 2) * R(2, 2));  // >= 0: theta in [-pi/2, pi/2]
  euler =
      Vec3<Scalar>(std::atan2(R(2, 1), R(2, 2)), std::atan2(st, ct), std::atan2(R(1, 0), R(0, 0)));
  Scalar sp, cp;
  if (ct > Scalar(1e-6)) {
    sp = R(2, 1) / ct;
    cp = R(2, 2) / ct;
  } else {
    sp = std::sin(euler.x());
    cp = std::cos(euler.x());
  }
  const Scalar floor = Scalar(1e-9);
  if (ct < floor) ct = floor;
  const Scalar a = w.y() * sp + w.z() * cp;
  rate = Vec3<Scalar>(w.x() + a * st / ct, w.y() * cp - w.z() * sp, a / ct);
}

/// Euler's equations: w_dot = I^-1 (tau - w x I w), I = diag(inertia).
template <class Scalar> Vec3<Scalar> rigidBodyAngularAcceleration(const Vec3<Scalar>& inertia,
                                                                  const Vec3<Scalar>& w,
                                                                  const Vec3<Scalar>& tau) {
  const Vec3<Scalar> Iw = inertia.cwiseProduct(w);
  return (tau - w.cross(Iw)).cwiseQuotient(inertia);
}

/// q_dot = q (x) (0, w) / 2 as 4 coefficients (x, y, z, w: Eigen's storage order).
template <class Scalar>
Eigen::Matrix<Scalar, 4, 1> quaternionDerivative(const Quat<Scalar>& q, const Vec3<Scalar>& w) {
  const Quat<Scalar> d = q * Quat<Scalar>(Scalar(0), w.x(), w.y(), w.z());
  return Scalar(0.5) * d.coeffs();
}

/// Rotational kinetic energy w . I w / 2 [J].
template <class Scalar>
Scalar rotationalEnergy(const Vec3<Scalar>& inertia, const Vec3<Scalar>& w) {
  return Scalar(0.5) * w.dot(inertia.cwiseProduct(w));
}

/// Angular momentum in the world frame, R(q) I w [N m s].
template <class Scalar> Vec3<Scalar> worldAngularMomentum(const Quat<Scalar>& q,
                                                          const Vec3<Scalar>& inertia,
                                                          const Vec3<Scalar>& w) {
  return q * Vec3<Scalar>(inertia.cwiseProduct(w));
}

}  // namespace formation
