#pragma once
/// \file types.hpp
/// Fixed-size Eigen aliases and small helpers shared by every module.

#include <Eigen/Core>
#include <cmath>

namespace formation {

template <class Scalar> using Vec3 = Eigen::Matrix<Scalar, 3, 1>;
template <class Scalar> using Mat3 = Eigen::Matrix<Scalar, 3, 3>;

/// Non-deduced context: lets Eigen expressions (e.g. Vec3::Zero()) bind to Vec3<Scalar>
/// parameters whose Scalar is deduced from another argument.
template <class T> struct NonDeduced { using type = T; };
template <class T> using NonDeducedT = typename NonDeduced<T>::type;

/// Saturation used by every sliding-mode law in the paper ("sg", after eq. 8):
/// `x/epsilon` for |x| <= epsilon, sign(x) outside. Requires epsilon > 0.
template <class Scalar> constexpr Scalar sg(Scalar x, Scalar epsilon) {
  return x > epsilon ? Scalar(1) : (x < -epsilon ? Scalar(-1) : x / epsilon);
}

/// Element-wise sg of a 3-vector.
template <class Scalar> Vec3<Scalar> sg(const Vec3<Scalar>& x, Scalar epsilon) {
  return Vec3<Scalar>(sg(x.x(), epsilon), sg(x.y(), epsilon), sg(x.z(), epsilon));
}

/// Wraps an angle to (-pi, pi].
template <class Scalar> Scalar wrapAngle(Scalar a) {
  const Scalar two_pi = Scalar(2 * M_PI);
  a = std::fmod(a + Scalar(M_PI), two_pi);
  if (a <= Scalar(0)) a += two_pi;
  return a - Scalar(M_PI);
}

/// Rotation about z by psi (eq. 3's Rot_z).
template <class Scalar> Mat3<Scalar> rotZ(Scalar psi) {
  const Scalar c = std::cos(psi), s = std::sin(psi);
  Mat3<Scalar> r;
  r << c, -s, 0, s, c, 0, 0, 0, 1;
  return r;
}

}  // namespace formation
