#pragma once
/// \file ground.hpp
/// Ground contact: the plane z = 0 stops a vehicle (INTERFACES.md `plant.ground`).
///
/// Applied to the vehicle's position and velocity after every plant substep, so it works with
/// any attitude representation. A vehicle below the plane is put back on it, its downward
/// velocity removed and, while it rests there, its horizontal velocity too (the landing gear
/// does not slide): a vehicle that starts on the ground rests there until its thrust lifts it.
/// Reaching the plane faster than `crash_speed` is a crash: reported, and the run stops there
/// as on a divergence.

#include "formation/fields.hpp"
#include "formation/types.hpp"

namespace formation {

template <class Scalar> struct GroundParams {
  bool enabled = false;            ///< off: no ground, as in the paper's model
  Scalar crash_speed = Scalar(1);  ///< [m/s] a touch-down faster than this is a crash
};

/// `plant.ground` and `plant.ground_crash_speed`: the keys of GroundParams (fields.hpp), in the
/// `plant` section beside PlantOptions'. Written by hand beside the table (src/scenario.cpp):
/// ground_crash_speed is refused without ground: true, and checked only when the ground is on.
template <class Scalar> constexpr auto fields(Tag<GroundParams<Scalar>>) {
  using S = GroundParams<Scalar>;
  return std::make_tuple(
      field("ground", &S::enabled, "",
            "the plane z = 0 stops a UAV; off: no ground, as in the paper's model")
          .named("enabled"),
      field("ground_crash_speed", &S::crash_speed, rules::positive, "m/s",
            "a touch-down faster than this is a crash (only with ground: true)")
          .named("crash_speed"));
}

/// What the ground did in one substep.
template <class Scalar> struct GroundContact {
  bool contact = false;     ///< the vehicle is on the ground after the substep
  bool crash = false;       ///< it reached the ground faster than crash_speed
  Scalar impact_speed = 0;  ///< downward speed when it reached the ground [m/s]
};

/// Enforces z >= 0 on `position`/`velocity` (world frame, z up). Returns what happened.
template <class Scalar> GroundContact<Scalar> applyGround(const GroundParams<Scalar>& ground,
                                                          Vec3<Scalar>& position,
                                                          Vec3<Scalar>& velocity) {
  GroundContact<Scalar> out;
  if (!ground.enabled || position.z() > Scalar(0)) return out;
  out.contact = true;
  out.impact_speed = velocity.z() < Scalar(0) ? -velocity.z() : Scalar(0);
  out.crash = out.impact_speed > ground.crash_speed;
  position.z() = Scalar(0);
  if (velocity.z() <= Scalar(0)) {  // resting or landing: stopped; lifting off: left free
    velocity.setZero();
  }
  return out;
}

using GroundParamsd = GroundParams<double>;
using GroundParamsf = GroundParams<float>;

}  // namespace formation
