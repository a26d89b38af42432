#pragma once
/// \file closed_loop.hpp
/// One UAV in closed loop: position controller -> converter (eq. 19) -> attitude loop
/// (eqs. 20-29) -> plant (eq. 2). Model (constant) and Data (mutable) are kept apart, as in
/// Pinocchio: `UavModel<C>` holds every parameter, `UavData<C>` the vehicle's state, the
/// controller's state and the last step's signals; `step(model, data, reference, wind, t)`
/// advances by one position-loop step dt and allocates nothing.
///
/// The closed loop is the controller of controller.hpp composed with the vehicle of
/// vehicle.hpp: `controllerModel(model)` and `vehicleModel(model)` are its two halves, and
/// `UavData<C>` is a `ControllerData<C>` and a `VehicleData<Scalar>` (`controllerData(data)`,
/// `vehicleData(data)`). One step is the canonical loop
///
///   const QuadrotorState& y = measure(vm, vd);
///   positionControl(cm, cd, y, reference, t);
///   for k = 0 .. attitude_substeps - 1:
///     const QuadrotorState& yk = k == 0 ? y : measure(vm, vd);
///     u = attitudeControl(cm, cd, yk, t + k h);
///     vehicleStep(vm, vd, u, cd.setpoint.commandedEuler(), wind, t + k h);
///     setAppliedThrust(cd, vd.input.thrust);
///
/// with h = dt / attitude_substeps (tests/test_split.cpp runs it by hand on every file of
/// config/ and compares it with `step` bit for bit). Within a step the position loop, the
/// estimator and the converter run once; the attitude loop and the plant run
/// `plant.attitude_substeps` times, the thrust and desired angles held (zero-order hold), the
/// wind evaluated at every integrator stage. With `AttitudeCoupling::commanded` the
/// translational dynamics are driven by the converter's commanded angles and thrust (the
/// authors' wiring): xi_dd = U + d/m exactly when thrust is unlimited; the attitude loop then
/// runs beside it without touching position.
///
/// The physical plant (physical_plant.hpp: rigid body, rotors, drag, air-velocity wind and
/// turbulence, model mismatch), the sensors (sensors.hpp: noise, delay) and the tilt limit
/// (converter.hpp) join in only when set; with none set the step is the one above, bit for bit.

#include <cmath>
#include <cstdint>

#include "formation/controller.hpp"
#include "formation/ground.hpp"
#include "formation/physical_plant.hpp"
#include "formation/position_loop.hpp"
#include "formation/quadrotor.hpp"
#include "formation/vehicle.hpp"
#include "formation/virtual_leader.hpp"

namespace formation {

template <class Controller> struct UavModel {
  using Scalar = typename Controller::Scalar;
  QuadrotorParams<Scalar> vehicle;       ///< defaults: paper Table 1
  PlantOptions<Scalar> plant;            ///< coupling, thrust limits, substeps, integrator
  AttitudeGains<Scalar> attitude;        ///< defaults: paper Table 2
  typename Controller::Params position;  ///< the position controller's parameters
  GroundParams<Scalar> ground;           ///< ground contact (off by default), ground.hpp
  Scalar dt = Scalar(0.01);              ///< position-loop step [s]
  SensorParams<Scalar> sensors;          ///< default: the exact state, no delay
  Wind<Scalar> air;            ///< air-velocity wind and turbulence (`kind: velocity`, dryden)
  bool has_safety = false;     ///< the safety filter between the position law and the converter
  SafetyModel<Scalar> safety;  ///< its parameters (used when has_safety; controller.hpp)

  /// Whether the physical plant (rather than eq. 2 as is) is simulated (as VehicleModel's).
  bool physical() const { return detail::simulatesPhysicalPlant(*this); }
};

/// One UAV's mutable data: the vehicle's (`state`, `plant`, `input`: the realised thrust and
/// torques of the last substep) and the controller's (`controller`, e.g. the RBF weights, the
/// command filters, `position_input`, `position_output`, `command`, `setpoint`,
/// `attitude_reference`).
template <class Controller> struct UavData : VehicleData<typename Controller::Scalar>,
                                             ControllerData<Controller> {
  using Scalar = typename Controller::Scalar;
};

/// The two halves of a UavData.
template <class C> VehicleData<typename C::Scalar>& vehicleData(UavData<C>& data) { return data; }
template <class C> const VehicleData<typename C::Scalar>& vehicleData(const UavData<C>& data) {
  return data;
}
template <class C> ControllerData<C>& controllerData(UavData<C>& data) { return data; }
template <class C> const ControllerData<C>& controllerData(const UavData<C>& data) { return data; }

/// Result of one closed-loop step.
struct StepReport {
  bool finite =
      true;  ///< the state and every signal of the step (U, D_hat, thrust, torques) are finite
  ConverterStatus converter = ConverterStatus::ok;
  ControlStatus control = ControlStatus::ok;
  bool thrust_limited = false;   ///< thrust was clamped at some substep
  bool tilt_limited = false;     ///< the converter's tilt limit changed the demand
  bool rotor_saturated = false;  ///< a rotor saturated at some substep
  bool ground_crash = false;     ///< reached the ground faster than model.ground.crash_speed
  double impact_speed = 0;       ///< [m/s] the crash's touch-down speed (when ground_crash)
};

namespace detail {
/// How the controller functions read a UavModel (controller.hpp).
template <class C> struct ControllerModelTraits<UavModel<C>> {
  using Scalar = typename C::Scalar;
  static int attitudeSubsteps(const UavModel<C>& m) { return m.plant.attitude_substeps; }
  static const PlantOptions<Scalar>& limits(const UavModel<C>& m) { return m.plant; }
  static AttitudeCoupling coupling(const UavModel<C>& m) { return m.plant.attitude_coupling; }
  /// With sensors the closed loop samples the attitude at the substep, after the position loop.
  static AttitudeSource positionAttitude(const UavModel<C>& m) {
    return m.sensors.enabled() ? AttitudeSource::attitude_loop : AttitudeSource::measured;
  }
  static const SafetyModel<Scalar>* safety(const UavModel<C>& m) {
    return m.has_safety ? &m.safety : nullptr;
  }
  static Scalar lag(const UavModel<C>& m) {
    Scalar lag = 0;
    if (m.plant.has_rotors) lag += m.plant.rotors.time_constant;
    if (m.sensors.enabled()) lag += m.sensors.delay;
    return lag;
  }
};
}  // namespace detail

/// The attitude substep dt / plant.attitude_substeps [s].
template <class Controller> typename Controller::Scalar substep(const UavModel<Controller>& model) {
  return substepOf(model.dt, model.plant.attitude_substeps);
}

/// The lag around the attitude loop [s]: the rotors' time constant (when modelled) plus the
/// sensor delay (when set); robustAttitudeBandwidth's `lag`.
template <class Controller>
typename Controller::Scalar attitudeLag(const UavModel<Controller>& model) {
  return detail::ControllerModelTraits<UavModel<Controller>>::lag(model);
}

/// What an estimator derives its defaults from, for this model (estimator.hpp).
template <class Controller>
LoopContext<typename Controller::Scalar> loopContext(const UavModel<Controller>& model) {
  return detail::loopContext(model);
}

/// Fills the parameters that a controller derives from the loops and the vehicle (the
/// robust inner loop's w_att when `model.attitude.bandwidth` is 0; the
/// robust RBF's and the observer's bandwidth, bound, leakage and boundary layer: every value
/// left at its "derive" default; an estimator's `boundary_layer` replaces the position loop's
/// epsilon). A no-op for controllers that derive nothing. Call it after setting
/// the vehicle, plant, attitude gains and dt, before makeUavData.
template <class Controller> void deriveDefaults(UavModel<Controller>& model) {
  detail::deriveDefaults(model);
}

/// The controller's half of the model: the nominal vehicle, the gains, the rates and what the
/// controller knows of the plant (its thrust limits and rotors, the motors' lag, the sensors'
/// delay; the closed loop's attitude timing). positionControl and attitudeControl on it, with
/// makeControllerData(cm, seed, initial), do what `step` does.
template <class Controller>
ControllerModel<Controller> controllerModel(const UavModel<Controller>& model) {
  using T = detail::ControllerModelTraits<UavModel<Controller>>;
  ControllerModel<Controller> c;
  c.vehicle = model.vehicle;
  c.position = model.position;
  c.attitude = model.attitude;
  c.dt = model.dt;
  c.attitude_substeps = model.plant.attitude_substeps;
  c.limits.limit_thrust = model.plant.limit_thrust;
  c.limits.thrust_min = model.plant.thrust_min;
  c.limits.thrust_max = model.plant.thrust_max;
  c.limits.has_rotors = model.plant.has_rotors;
  c.limits.rotors = model.plant.rotors;
  c.limits.actuator_time_constant = model.plant.has_rotors ? model.plant.rotors.time_constant : 0;
  c.limits.estimate_delay = model.sensors.enabled() ? model.sensors.delay : 0;
  c.coupling = model.plant.attitude_coupling;
  c.position_attitude = T::positionAttitude(model);
  c.has_safety = model.has_safety;
  c.safety = model.safety;
  return c;
}

/// The vehicle's half of the model: the true vehicle (`vehicle` with `plant.mass` and
/// `plant.inertia`), the plant, the air, the ground, the sensors and the substep.
template <class Controller>
VehicleModel<typename Controller::Scalar> vehicleModel(const UavModel<Controller>& model) {
  VehicleModel<typename Controller::Scalar> v;
  v.vehicle = model.plant.trueVehicle(model.vehicle);
  v.plant = model.plant;
  v.air = model.air;
  v.ground = model.ground;
  v.sensors = model.sensors;
  v.h = substep(model);
  v.position_sample_substeps = model.plant.attitude_substeps;
  return v;
}

/// Sets up the data for `initial` state; `seed` feeds the controller's random choices and,
/// unless `plant_seed` is given, the turbulence and the sensor noise (the simulation passes
/// the UAV's seed for both, so every controller meets the same gusts and noise).
template <class Controller>
UavData<Controller> makeUavData(const UavModel<Controller>& model,
                                const QuadrotorState<typename Controller::Scalar>& initial,
                                std::uint64_t seed) {
  return makeUavData(model, initial, seed, seed);
}

template <class Controller>
UavData<Controller> makeUavData(const UavModel<Controller>& model,
                                const QuadrotorState<typename Controller::Scalar>& initial,
                                std::uint64_t seed, std::uint64_t plant_seed) {
  UavData<Controller> data;
  const typename Controller::Scalar h = substep(model);
  detail::initControllerData(model, controllerData(data), seed, h);
  // The heading the closed loop converts at before its first attitude sample (AttitudeSource).
  data.attitude_seen = initial.euler;
  data.has_attitude = true;
  detail::resetVehicleData(model, vehicleData(data), initial, plant_seed, h);
  return data;
}

namespace detail {
/// Substep k of n of the closed loop, from time t over h (step's, and the lockstep runner's in
/// formation_sim): the attitude loop on what the sensors give (`measured`, the position loop's
/// measurement, at k = 0; a new one after), the vehicle advanced under `wind` following
/// `commanded_euler`, the realised thrust handed to the controller, and what happened in
/// `report`. `cm` is the controller's side of the model (a UavModel or a ControllerModel), `vm`
/// the vehicle's (a UavModel or a VehicleModel). The state's finiteness is checked once per
/// step, by the caller.
template <class C, class CM, class VM, class WindFn>
void closedLoopSubstep(const CM& cm, const VM& vm, VehicleData<typename C::Scalar>& vd,
                       ControllerData<C>& cd, const QuadrotorState<typename C::Scalar>& measured,
                       const Vec3<typename C::Scalar>& commanded_euler, const WindFn& wind,
                       typename C::Scalar t, typename C::Scalar h, int k, int n,
                       StepReport& report) {
  using Scalar = typename C::Scalar;
  const QuadrotorState<Scalar>& seen = k == 0 ? measured : detail::measure(vm, vd, n);
  const QuadrotorInput<Scalar>& u = detail::attitudeControl(cm, cd, seen, h);
  const VehicleReport v = detail::vehicleStep<false>(vm, vd, u, commanded_euler, wind, t, h);
  if (k == 0) vd.plant.disturbance = vd.disturbance;  // the force felt at the step's start
  setAppliedThrust(cd, vd.input.thrust);
  report.rotor_saturated |= v.rotor_saturated;
  if (v.ground_crash && !report.ground_crash) {
    report.ground_crash = true;
    report.impact_speed = v.impact_speed;
  }
}
}  // namespace detail

/// Advances one UAV by one position-loop step from time t. `wind(t)` gives the disturbance
/// force [N] (world frame) and is evaluated at integrator stages inside [t, t + dt].
/// `after_substep(vehicle_data, t_end)` is called after every substep with the vehicle's data
/// at its end, t_end = t + (k + 1) h: for what must see every substep (a clearance to
/// obstacles); it must leave the data as it is.
template <class Controller, class WindFn, class SubstepFn>
StepReport step(const UavModel<Controller>& model, UavData<Controller>& data,
                const FollowerReference<typename Controller::Scalar>& reference, const WindFn& wind,
                typename Controller::Scalar t, const SubstepFn& after_substep) {
  using Scalar = typename Controller::Scalar;
  StepReport report;
  VehicleData<Scalar>& vd = vehicleData(data);
  ControllerData<Controller>& cd = controllerData(data);
  const int n = model.plant.attitude_substeps;
  const Scalar h = substep(model);

  const QuadrotorState<Scalar>& measured = detail::measure(model, vd, n);
  const AttitudeSetpoint<Scalar>& sp = detail::positionControl(model, cd, measured, reference, t);
  report.control = sp.control;
  report.converter = sp.converter;
  report.tilt_limited = sp.tilt_limited;
  report.thrust_limited = sp.thrust_limited;
  const Vec3<Scalar> commanded_euler = sp.commandedEuler();
  for (int k = 0; k < n; ++k) {
    const Scalar tau = h * Scalar(k);
    detail::closedLoopSubstep(model, model, vd, cd, measured, commanded_euler, wind, t + tau, h, k,
                              n, report);
    after_substep(static_cast<const VehicleData<Scalar>&>(vd), t + h * Scalar(k + 1));
  }
  report.finite = vd.state.allFinite() && cd.position_output.U.allFinite() &&
                  cd.position_output.D_hat.allFinite() && std::isfinite(vd.input.thrust) &&
                  vd.input.torque.allFinite();
  return report;
}

/// Advances one UAV by one position-loop step from time t (the step above, nothing called
/// between the substeps).
template <class Controller, class WindFn>
StepReport step(const UavModel<Controller>& model, UavData<Controller>& data,
                const FollowerReference<typename Controller::Scalar>& reference, const WindFn& wind,
                typename Controller::Scalar t) {
  using Scalar = typename Controller::Scalar;
  return step(model, data, reference, wind, t, [](const VehicleData<Scalar>&, Scalar) {});
}

}  // namespace formation
