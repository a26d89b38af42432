#pragma once
/// \file position_loop.hpp
/// The interface every position controller implements (RBF-BSMC, BSMC, SMC, MPC).
///
/// A position controller is a type `C` with
///   - `C::Scalar`, `C::Params` (constant, set once) and `C::State` (mutable workspace);
///   - `static typename C::State C::init(const Params&, std::uint64_t seed)`: may allocate;
///   - `static void C::update(const Params&, State&, const PositionLoopInput<Scalar>&,
///                            PositionLoopOutput<Scalar>&)`: one control step, allocates nothing;
///   - `static constexpr bool C::has_estimator`: whether `output.D_hat` is an estimate;
///   - `static constexpr const char* C::name`: the name used in scenario files and CSVs.
/// The closed loop (closed_loop.hpp) then feeds `output.U` (eq. 8: xi_dd = U + D) to the
/// converter (eq. 19) and the attitude loop (eqs. 20-29).

#include <cstdint>

#include "formation/types.hpp"

namespace formation {

/// Desired translational motion of one UAV at one instant (world frame, SI units).
template <class Scalar> struct TranslationalReference {
  Vec3<Scalar> position = Vec3<Scalar>::Zero();      ///< xi_d [m]
  Vec3<Scalar> velocity = Vec3<Scalar>::Zero();      ///< xi_d_dot [m/s]
  Vec3<Scalar> acceleration = Vec3<Scalar>::Zero();  ///< xi_d_ddot [m/s^2]
};

/// What a position loop sees at one control step.
template <class Scalar> struct PositionLoopInput {
  Scalar t = 0;                                  ///< time [s]
  Scalar dt = 0;                                 ///< position-loop step [s]
  Vec3<Scalar> position = Vec3<Scalar>::Zero();  ///< xi [m]
  Vec3<Scalar> velocity = Vec3<Scalar>::Zero();  ///< xi_dot [m/s]
  TranslationalReference<Scalar> reference;
  /// Feedback from the plant side, for estimators that need it (estimator.hpp); the closed
  /// loop fills it, a user calling update() by hand may leave it (then applied_valid = false):
  /// the acceleration the vehicle was given over the last step (thrust along the body z axis
  /// over the nominal mass, minus g), and U minus what the vehicle could give (zero unless
  /// the thrust was clamped) [m/s^2].
  Vec3<Scalar> applied_acceleration = Vec3<Scalar>::Zero();
  Vec3<Scalar> saturation = Vec3<Scalar>::Zero();
  bool applied_valid = false;
};

enum class ControlStatus {
  ok = 0,
  solver_max_iterations,  ///< an iterative solver stopped at its cap; U is its best iterate
  solver_failed,          ///< an iterative solver failed; U is a safe fallback
};

/// What a position loop returns.
template <class Scalar> struct PositionLoopOutput {
  Vec3<Scalar> U = Vec3<Scalar>::Zero();      ///< commanded acceleration (eq. 8) [m/s^2]
  Vec3<Scalar> D_hat = Vec3<Scalar>::Zero();  ///< disturbance estimate as acceleration [m/s^2]
  Vec3<Scalar> s = Vec3<Scalar>::Zero();      ///< sliding variable (or zero) for logging
  ControlStatus status = ControlStatus::ok;
  int iterations = 0;  ///< solver iterations (0 for closed-form laws)
};

}  // namespace formation
