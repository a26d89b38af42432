#pragma once
// Bit-for-bit equality of doubles, 3-vectors and quadrotor states (memcmp: -0.0 differs from
// 0.0 and a NaN equals the same NaN), for the tests that compare two ways of computing a step.
#include <cstring>

#include <formation/quadrotor.hpp>

namespace formation::testing {

inline bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

inline bool sameBits(const Vec3<double>& a, const Vec3<double>& b) {
  return std::memcmp(a.data(), b.data(), 3 * sizeof(double)) == 0;
}

inline bool sameBits(const QuadrotorState<double>& a, const QuadrotorState<double>& b) {
  return sameBits(a.position, b.position) && sameBits(a.velocity, b.velocity) && sameBits(a.euler, b.euler) &&
         sameBits(a.euler_rate, b.euler_rate);
}

}  // namespace formation::testing
