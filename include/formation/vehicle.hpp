#pragma once
/// \file vehicle.hpp
/// The vehicle on its own: the truth a controller never sees. A constant `VehicleModel` (the
/// true vehicle, the plant options, the air-velocity wind and turbulence, the ground, the
/// sensors, the substep h) apart from a mutable `VehicleData` (the true state, the rotors',
/// turbulence's and sensors' states); free functions in the Pinocchio style:
///
///   VehicleData<double> vd = makeVehicleData(vm, initial, seed);
///   per substep:  const QuadrotorState<double>& y = measure(vm, vd);   // what the sensors give
///                 ... a controller computes a thrust [N] and body torques [N m] from y ...
///                 VehicleReport r = vehicleStep(vm, vd, input, wind, t);  // advances by vm.h
///
/// vehicleStep clamps the thrust to `plant.thrust_limits` (when set), mixes, clips and lags it
/// through the rotors (when `plant.rotors` is set), integrates the plant (eq. 2 or the physical
/// plant of physical_plant.hpp) with the force wind `wind(t)` [N] evaluated at every integrator
/// stage, and applies the ground (ground.hpp). With `plant.attitude_coupling: commanded` (the
/// authors' wiring: an ideal inner loop) the translation follows a commanded attitude, which the
/// overload vehicleStep(vm, vd, input, commanded_euler, wind, t) takes; the overload without it
/// treats the vehicle's own attitude at the substep's start as the commanded one. With
/// `actual` coupling the thrust and torques alone drive the vehicle.
///
/// Nothing here allocates after makeVehicleData. closed_loop.hpp's `step` is this vehicle
/// composed with controller.hpp's controller, bit for bit the closed loop it always was.

#include <cmath>
#include <cstdint>

#include "formation/ground.hpp"
#include "formation/physical_plant.hpp"
#include "formation/quadrotor.hpp"
#include "formation/sensors.hpp"
#include "formation/wind.hpp"

namespace formation {

namespace detail {
/// Whether a model (a VehicleModel or a UavModel) asks for the physical plant rather than eq. 2
/// as is: a physical-plant feature of `plant`, or wind of its own in `air`.
template <class M> bool simulatesPhysicalPlant(const M& m) {
  return m.plant.physical() || !m.air.components.empty();
}
}  // namespace detail

/// The vehicle's constant parameters. Defaults: those of `UavModel` (paper Table 1, eq. 2 as
/// printed, no wind of its own, no ground, exact sensors, h = 0.01 s).
template <class Scalar> struct VehicleModel {
  /// The true vehicle. `plant.mass` and `plant.inertia`, when set, override its mass and
  /// inertia (as in UavModel, where `vehicle` is the controllers' nominal model).
  QuadrotorParams<Scalar> vehicle;
  PlantOptions<Scalar>
      plant;         ///< coupling, thrust limits, integrator, rotors, drag, rotational model
  Wind<Scalar> air;  ///< air-velocity wind and turbulence (`kind: velocity`, dryden)
  GroundParams<Scalar> ground;   ///< ground contact (off by default)
  SensorParams<Scalar> sensors;  ///< default: the exact state, no delay
  Scalar h = Scalar(0.01);       ///< the substep [s]: one vehicleStep
  /// Position and velocity are sampled every this many substeps (the position loop's period, in
  /// substeps), the attitude and its rates at every one (sensors.hpp). `plant.attitude_substeps`
  /// is not used here: this is its place on the vehicle's side.
  int position_sample_substeps = 1;

  /// Whether the physical plant (rather than eq. 2 as is) is simulated.
  bool physical() const { return detail::simulatesPhysicalPlant(*this); }
};

/// The vehicle's mutable state.
template <class Scalar> struct VehicleData {
  QuadrotorState<Scalar> state;  ///< the true state
  PlantData<Scalar> plant;       ///< rotors, turbulence, sensors (unused when none is set)
  /// The thrust (after the limits) and torques the vehicle realised over the last substep (with
  /// rotors: the lagged, clipped rotors' wrench).
  QuadrotorInput<Scalar> input;
  /// The force felt at the last substep's start [N, world frame]: the force wind and, with drag,
  /// drag * (v_air - v).
  Vec3<Scalar> disturbance = Vec3<Scalar>::Zero();
  long substep = 0;            ///< substeps taken since makeVehicleData
  long measured_substep = -1;  ///< the substep of the last measurement (measure())
};

/// What one vehicleStep did.
struct VehicleReport {
  bool finite = true;            ///< the state and the realised input are finite
  bool thrust_limited = false;   ///< `plant.thrust_limits` clamped the thrust asked for
  bool rotor_saturated = false;  ///< a rotor saturated (plant.rotors)
  bool ground_contact = false;   ///< the vehicle is on the ground after the substep
  bool ground_crash = false;     ///< it reached the ground faster than `ground.crash_speed`
  double impact_speed = 0;       ///< [m/s] the touch-down speed (when ground_contact)
};

namespace detail {

template <class M, class Scalar> void resetVehicleData(const M& m, VehicleData<Scalar>& d,
                                                       const QuadrotorState<Scalar>& initial,
                                                       std::uint64_t seed, Scalar h) {
  d.state = initial;
  d.input = QuadrotorInput<Scalar>{};
  d.disturbance.setZero();
  d.substep = 0;
  d.measured_substep = -1;
  if (m.physical() || m.sensors.enabled())
    resetPlantData(d.plant, m.vehicle, m.plant, m.air, m.sensors, h, initial, seed);
}

template <class M, class Scalar>
const QuadrotorState<Scalar>& measure(const M& m, VehicleData<Scalar>& d, int position_every) {
  if (!m.sensors.enabled()) return d.state;
  SensorData<Scalar>& s = d.plant.sensors;
  if (d.measured_substep == d.substep) return s.measured;  // once per substep
  d.measured_substep = d.substep;
  s.push(d.state);
  if (position_every <= 1 || d.substep % position_every == 0) s.measureTranslation(m.sensors);
  s.measureAttitude(m.sensors);
  return s.measured;
}

/// The substep. `report_finite`: fill VehicleReport::finite (the public vehicleStep does; the
/// closed loop's step checks the state once per step instead, and saves the per-substep check).
template <bool report_finite = true, class M, class Scalar, class WindFn>
VehicleReport vehicleStep(const M& m, VehicleData<Scalar>& d, const QuadrotorInput<Scalar>& input,
                          const Vec3<Scalar>& commanded_euler, const WindFn& wind, Scalar t,
                          Scalar h) {
  VehicleReport r;
  d.input.thrust = m.plant.clampThrust(input.thrust);
  d.input.torque = input.torque;
  r.thrust_limited = d.input.thrust != input.thrust;
  if (m.physical()) {
    r.rotor_saturated = detail::physicalSubstep(m, d, commanded_euler, wind, t, h);
  } else {
    d.disturbance = Vec3<Scalar>(wind(t));
    detail::integratePlantFrom(m, d, commanded_euler, wind, t, h);
  }
  const GroundContact<Scalar> contact = applyGround(m.ground, d.state.position, d.state.velocity);
  r.ground_contact = contact.contact;
  r.ground_crash = contact.crash;
  r.impact_speed = static_cast<double>(contact.impact_speed);
  ++d.substep;
  if constexpr (report_finite)
    r.finite = d.state.allFinite() && std::isfinite(d.input.thrust) && d.input.torque.allFinite();
  return r;
}

}  // namespace detail

/// Sets the vehicle up at `initial`; `seed` feeds its random streams (turbulence, sensor noise).
/// Allocates (the turbulence filters, the sensors' delay line); nothing after it does.
template <class Scalar> VehicleData<Scalar> makeVehicleData(const VehicleModel<Scalar>& model,
                                                            const QuadrotorState<Scalar>& initial,
                                                            std::uint64_t seed) {
  VehicleData<Scalar> data;
  detail::resetVehicleData(model, data, initial, seed, model.h);
  return data;
}

/// What the sensors give now (sensors.hpp: the state `sensors.delay` old, plus noise); without
/// sensors, the true state itself. Call it once per substep, before the controls of that substep:
/// it records the true state in the delay line and draws the substep's noise (position and
/// velocity every `position_sample_substeps` substeps, counted from the first, the attitude and
/// rates at every one); a second call within the same substep returns the same measurement.
template <class Scalar> const QuadrotorState<Scalar>& measure(const VehicleModel<Scalar>& model,
                                                              VehicleData<Scalar>& data) {
  return detail::measure(model, data, model.position_sample_substeps);
}

/// Advances the vehicle by `model.h` from time t under a collective thrust [N] and body torques
/// [N m], the translation following `commanded_euler` [rad] when the coupling is `commanded`
/// (file comment). `wind(t)` gives the force wind [N, world frame].
template <class Scalar, class WindFn>
VehicleReport vehicleStep(const VehicleModel<Scalar>& model, VehicleData<Scalar>& data,
                          const QuadrotorInput<Scalar>& input,
                          const NonDeducedT<Vec3<Scalar>>& commanded_euler, const WindFn& wind,
                          NonDeducedT<Scalar> t) {
  return detail::vehicleStep(model, data, input, Vec3<Scalar>(commanded_euler), wind, Scalar(t),
                             model.h);
}

/// As above; under `commanded` coupling the vehicle's own attitude at the substep's start stands
/// for the commanded one.
template <class Scalar, class WindFn>
VehicleReport vehicleStep(const VehicleModel<Scalar>& model, VehicleData<Scalar>& data,
                          const QuadrotorInput<Scalar>& input, const WindFn& wind,
                          NonDeducedT<Scalar> t) {
  return detail::vehicleStep(model, data, input, Vec3<Scalar>(data.state.euler), wind, Scalar(t),
                             model.h);
}

using VehicleModeld = VehicleModel<double>;
using VehicleDatad = VehicleData<double>;
using VehicleModelf = VehicleModel<float>;
using VehicleDataf = VehicleData<float>;

}  // namespace formation
