#pragma once
/// \file virtual_leader.hpp
/// The virtual leader-follower formation, paper eq. 3:
///   xi_i^d = Rot_z(psi_L) Delta_i + xi_L,   psi_i^d = psi_L,
/// with the follower's velocity and acceleration differentiated analytically.

#include "formation/position_loop.hpp"
#include "formation/trajectory.hpp"

namespace formation {

/// The desired motion of one follower: translation for the position loop, yaw for the attitude loop.
template <class Scalar> struct FollowerReference {
  TranslationalReference<Scalar> translation;
  Scalar yaw = 0;               ///< psi_d [rad]
  Scalar yaw_rate = 0;          ///< [rad/s]
  Scalar yaw_acceleration = 0;  ///< [rad/s^2]
};

/// eq. 3 and its first two time derivatives, for offset `delta` (Delta_i, leader frame) [m].
template <class Scalar>
FollowerReference<Scalar> followerReference(const LeaderSample<Scalar>& leader,
                                            const NonDeducedT<Vec3<Scalar>>& delta) {
  const Scalar c = std::cos(leader.yaw), s = std::sin(leader.yaw);
  const Scalar w = leader.yaw_rate, dw = leader.yaw_acceleration;
  // Rot_z(psi) delta, and its derivatives d/dpsi (r1) and d^2/dpsi^2 (r2); z is unchanged.
  const Vec3<Scalar> r0(c * delta.x() - s * delta.y(), s * delta.x() + c * delta.y(), delta.z());
  const Vec3<Scalar> r1(-s * delta.x() - c * delta.y(), c * delta.x() - s * delta.y(), 0);
  const Vec3<Scalar> r2(-r0.x(), -r0.y(), 0);
  FollowerReference<Scalar> out;
  out.translation.position = leader.position + r0;
  out.translation.velocity = leader.velocity + w * r1;
  out.translation.acceleration = leader.acceleration + dw * r1 + w * w * r2;
  out.yaw = leader.yaw;
  out.yaw_rate = w;
  out.yaw_acceleration = dw;
  return out;
}

}  // namespace formation
