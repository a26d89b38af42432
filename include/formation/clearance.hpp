#pragma once
/// \file clearance.hpp
/// Clearance from a vehicle to the structure around it: the exact signed distance from a
/// point to an axis-aligned box, and from a sphere (the vehicle's bounding sphere) to a box.
/// Nothing here allocates.

#include <cmath>

#include "formation/types.hpp"

namespace formation {

/// An axis-aligned box [min, max] (world frame, m); valid when min < max on every axis.
template <class Scalar> struct AxisBox {
  Vec3<Scalar> min = Vec3<Scalar>::Zero();
  Vec3<Scalar> max = Vec3<Scalar>::Zero();
};

/// The signed Euclidean distance from the point p to the box [m]: outside, the distance to the
/// nearest point of the box (to a face, an edge or a corner, whichever is nearest); on the
/// surface, 0; inside, minus the distance to the nearest face (the depth of penetration).
template <class Scalar> Scalar signedDistance(const AxisBox<Scalar>& box, const Vec3<Scalar>& p) {
  // Per axis: how far p lies beyond the box's slab on that axis (< 0: within the slab).
  const Vec3<Scalar> q = (box.min - p).cwiseMax(p - box.max);
  const Vec3<Scalar> o = q.cwiseMax(Scalar(0));
  Scalar outside = o.norm();
  // A distance beyond sqrt(max) ~ 1.3e154 overflows the sum of squares: scaled by its largest
  // component instead (the same digits where the sum is finite: norm() is sqrt(squaredNorm())).
  if (std::isinf(outside)) {
    const Scalar m = o.maxCoeff();
    outside = m * (o / m).norm();
  }
  // Inside every slab (outside == 0): the least negative q is the nearest face. A distance
  // whose square underflows gives the largest q > 0 instead, so the sign is right either way.
  return outside > Scalar(0) ? outside : q.maxCoeff();
}

/// The clearance of a sphere of radius r centred at p to the box [m]: signedDistance - r.
/// Positive: the gap between the sphere and the box; zero: touching; negative: overlapping by
/// that much.
template <class Scalar>
Scalar sphereClearance(const AxisBox<Scalar>& box, const Vec3<Scalar>& p, Scalar r) {
  return signedDistance(box, p) - r;
}

}  // namespace formation
