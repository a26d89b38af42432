#pragma once
/// \file schedule.hpp
/// Formation changes in flight: the offsets Delta_i of eq. 3 as functions of time.
///
/// A schedule starts from an initial set of offsets and holds a list of changes, each
/// `{start, transition, offsets}`: from `start` the offsets move from the previous set to the
/// new one over `transition` seconds along the 7th-order smoothstep
///   s(u) = 35 u^4 - 84 u^5 + 70 u^6 - 20 u^7,   u = (t - start) / transition in [0, 1],
/// whose first, second and third derivatives vanish at both ends, so the follower's reference
/// position, velocity, acceleration and jerk stay continuous, and the velocity and
/// acceleration that the position loops use are analytic (followerReference below).
/// Evaluating it allocates nothing; building it (the offset lists) does.

#include <cstddef>
#include <vector>

#include "formation/virtual_leader.hpp"

namespace formation {

/// The 7th-order smoothstep and its first three derivatives with respect to u.
template <class Scalar> struct Blend { Scalar s = 0, ds = 0, dds = 0, ddds = 0; };

/// s(u) = 35 u^4 - 84 u^5 + 70 u^6 - 20 u^7 for u in [0, 1] (clamped outside).
template <class Scalar> Blend<Scalar> smoothstep7(Scalar u) {
  Blend<Scalar> b;
  if (u <= Scalar(0)) return b;
  if (u >= Scalar(1)) {
    b.s = Scalar(1);
    return b;
  }
  const Scalar u2 = u * u, u3 = u2 * u, v = Scalar(1) - u, v2 = v * v, v3 = v2 * v;
  b.s = u2 * u2 * (Scalar(35) - Scalar(84) * u + Scalar(70) * u2 - Scalar(20) * u3);
  b.ds = Scalar(140) * u3 * v3;                                 // 140 u^3 (1-u)^3
  b.dds = Scalar(420) * u2 * v2 * (Scalar(1) - Scalar(2) * u);  // 420 u^2 (1-u)^2 (1-2u)
  b.ddds = Scalar(840) * u * v *
           (Scalar(1) - Scalar(5) * u + Scalar(5) * u2);  // 840 u (1-u) (5u^2-5u+1)
  return b;
}

/// One offset and its time derivatives [m, m/s, m/s^2]. `moving` is false while the offset is
/// held (the derivatives are then exactly zero).
template <class Scalar> struct OffsetSample {
  Vec3<Scalar> delta = Vec3<Scalar>::Zero();
  Vec3<Scalar> velocity = Vec3<Scalar>::Zero();
  Vec3<Scalar> acceleration = Vec3<Scalar>::Zero();
  bool moving = false;
};

/// One formation change.
template <class Scalar> struct FormationChange {
  Scalar start = 0;                   ///< [s]
  Scalar transition = 1;              ///< [s], > 0
  std::vector<Vec3<Scalar>> offsets;  ///< the new Delta_i, one per UAV [m]
};

/// The offsets over time. Valid when the changes' starts increase, each transition is > 0 and
/// ends no later than the next start, and every set has one offset per UAV (see valid()).
template <class Scalar> struct FormationSchedule {
  std::vector<Vec3<Scalar>> initial;  ///< offsets before the first change
  std::vector<FormationChange<Scalar>> changes;

  std::size_t uavCount() const { return initial.size(); }

  bool valid() const {
    for (std::size_t k = 0; k < changes.size(); ++k) {
      const auto& c = changes[k];
      if (c.offsets.size() != initial.size() || !(c.transition > Scalar(0))) return false;
      if (k + 1 < changes.size() && !(c.start + c.transition <= changes[k + 1].start)) return false;
    }
    return true;
  }

  /// The offsets in force from change k (k = 0: the initial set; k = j + 1: change j's).
  const std::vector<Vec3<Scalar>>& set(std::size_t k) const {
    return k == 0 ? initial : changes[k - 1].offsets;
  }

  /// Offset of UAV `uav` (0-based) at time t, with its derivatives.
  OffsetSample<Scalar> offset(std::size_t uav, Scalar t) const {
    OffsetSample<Scalar> out;
    std::size_t k = 0;  // number of changes that have started
    while (k < changes.size() && t >= changes[k].start) ++k;
    if (k == 0) {
      out.delta = initial[uav];
      return out;
    }
    const FormationChange<Scalar>& c = changes[k - 1];
    const Scalar T = c.transition;
    if (t >= c.start + T) {
      out.delta = c.offsets[uav];
      return out;
    }
    const Vec3<Scalar>& from = set(k - 1)[uav];
    const Vec3<Scalar> d = c.offsets[uav] - from;
    const Blend<Scalar> b = smoothstep7((t - c.start) / T);
    out.delta = from + b.s * d;
    out.velocity = (b.ds / T) * d;
    out.acceleration = (b.dds / (T * T)) * d;
    out.moving = true;
    return out;
  }
};

/// eq. 3 with a moving offset: xi_d = Rot_z(psi_L) Delta(t) + xi_L and its first two time
/// derivatives (product rule on Rot_z(psi_L(t)) Delta(t)). A held offset (`moving` false) gives
/// exactly followerReference(leader, delta), bit for bit.
template <class Scalar>
FollowerReference<Scalar> followerReference(const LeaderSample<Scalar>& leader,
                                            const OffsetSample<Scalar>& offset) {
  FollowerReference<Scalar> out = followerReference(leader, offset.delta);
  if (!offset.moving) return out;
  const Scalar c = std::cos(leader.yaw), s = std::sin(leader.yaw);
  const Scalar w = leader.yaw_rate;
  const Vec3<Scalar>& v = offset.velocity;
  const Vec3<Scalar>& a = offset.acceleration;
  // Rot_z(psi) v and its derivative d/dpsi (times w).
  const Vec3<Scalar> rv(c * v.x() - s * v.y(), s * v.x() + c * v.y(), v.z());
  const Vec3<Scalar> r1v(-s * v.x() - c * v.y(), c * v.x() - s * v.y(), 0);
  const Vec3<Scalar> ra(c * a.x() - s * a.y(), s * a.x() + c * a.y(), a.z());
  out.translation.velocity += rv;
  out.translation.acceleration += ra + Scalar(2) * w * r1v;
  return out;
}

using FormationScheduled = FormationSchedule<double>;
using FormationSchedulef = FormationSchedule<float>;

}  // namespace formation
