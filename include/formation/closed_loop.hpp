#pragma once
/// \file closed_loop.hpp
/// One UAV in closed loop: position controller -> converter (eq. 19) -> attitude loop
/// (eqs. 20-29) -> plant (eq. 2). Model (constant) and Data (mutable) are kept apart, as in
/// Pinocchio: `UavModel<C>` holds every parameter, `UavData<C>` the vehicle's state, the
/// controller's state and the last step's signals; `step(model, data, reference, wind, t)`
/// advances by one position-loop step dt and allocates nothing.
///
/// Within a step the position loop, the estimator and the converter run once; the attitude
/// loop and the plant run `plant.attitude_substeps` times at dt / attitude_substeps, the
/// thrust and desired angles held (zero-order hold), the wind evaluated at every integrator
/// stage. With `AttitudeCoupling::commanded` the translational dynamics are driven by the
/// converter's commanded angles and thrust (the authors' wiring): xi_dd = U + d/m exactly
/// when thrust is unlimited; the attitude loop then runs beside it without touching position.
///
/// The physical plant (physical_plant.hpp: rigid body, rotors, drag, air-velocity wind and
/// turbulence, model mismatch), the sensors (sensors.hpp: noise, delay) and the tilt limit
/// (converter.hpp) join in only when set; with none set the step is the one above, bit for bit.

#include <cmath>
#include <cstdint>

#include "formation/attitude_control.hpp"
#include "formation/converter.hpp"
#include "formation/estimator.hpp"
#include "formation/ground.hpp"
#include "formation/physical_plant.hpp"
#include "formation/position_loop.hpp"
#include "formation/quadrotor.hpp"
#include "formation/robust_attitude.hpp"
#include "formation/virtual_leader.hpp"

namespace formation {

template <class Controller> struct UavModel {
  using Scalar = typename Controller::Scalar;
  QuadrotorParams<Scalar> vehicle;            ///< defaults: paper Table 1
  PlantOptions<Scalar> plant;                 ///< coupling, thrust limits, substeps, integrator
  AttitudeGains<Scalar> attitude;             ///< defaults: paper Table 2
  typename Controller::Params position;       ///< the position controller's parameters
  GroundParams<Scalar> ground;                ///< ground contact (off by default), ground.hpp
  Scalar dt = Scalar(0.01);                   ///< position-loop step [s]
  SensorParams<Scalar> sensors;               ///< default: the exact state, no delay
  Wind<Scalar> air;                           ///< air-velocity wind and turbulence (`kind: velocity`, dryden)

  /// Whether the physical plant (rather than eq. 2 as is) is simulated.
  bool physical() const { return plant.physical() || !air.components.empty(); }
};

template <class Controller> struct UavData {
  using Scalar = typename Controller::Scalar;
  QuadrotorState<Scalar> state;               ///< the simulated vehicle
  typename Controller::State controller;      ///< e.g. the RBF weights
  CommandFilterModel<Scalar> filter_model;    ///< derived from model.attitude and the substep
  CommandFilterState<Scalar> filter_phi, filter_theta;
  // Signals of the last step, for logging:
  PositionLoopInput<Scalar> position_input;
  PositionLoopOutput<Scalar> position_output;
  AttitudeCommand<Scalar> command;            ///< converter output
  AttitudeReference<Scalar> attitude_reference;  ///< at the last substep
  QuadrotorInput<Scalar> input;               ///< thrust (after limits) and torques, last substep (realised, with rotors)
  PlantData<Scalar> plant;                    ///< physical plant and sensors (unused when not set)
};

/// Result of one closed-loop step.
struct StepReport {
  bool finite = true;  ///< the state and every signal of the step (U, D_hat, thrust, torques) are finite
  ConverterStatus converter = ConverterStatus::ok;
  ControlStatus control = ControlStatus::ok;
  bool thrust_limited = false;                           ///< thrust was clamped at some substep
  bool tilt_limited = false;                             ///< the converter's tilt limit changed the demand
  bool rotor_saturated = false;                          ///< a rotor saturated at some substep
  bool ground_crash = false;   ///< reached the ground faster than model.ground.crash_speed
  double impact_speed = 0;     ///< [m/s] the crash's touch-down speed (when ground_crash)
};

/// The lag around the attitude loop [s]: the rotors' time constant (when modelled) plus the
/// sensor delay (when set); robustAttitudeBandwidth's `lag`.
template <class Controller> typename Controller::Scalar attitudeLag(const UavModel<Controller>& model) {
  using Scalar = typename Controller::Scalar;
  Scalar lag = 0;
  if (model.plant.has_rotors) lag += model.plant.rotors.time_constant;
  if (model.sensors.enabled()) lag += model.sensors.delay;
  return lag;
}

/// What an estimator derives its defaults from, for this model (estimator.hpp).
template <class Controller> LoopContext<typename Controller::Scalar> loopContext(const UavModel<Controller>& model) {
  using Scalar = typename Controller::Scalar;
  LoopContext<Scalar> c;
  c.dt = model.dt;
  c.attitude_bandwidth =
      attitudeBandwidth(model.attitude, model.dt / Scalar(model.plant.attitude_substeps), attitudeLag(model));
  c.gravity = model.vehicle.gravity;
  c.mass = model.vehicle.mass;
  c.limit_thrust = model.plant.limit_thrust || model.plant.has_rotors;
  c.thrust_min = model.plant.limit_thrust ? model.plant.thrust_min : Scalar(0);
  c.thrust_max = model.plant.thrustCeiling();
  c.max_tilt = model.vehicle.hasTiltLimit() ? model.vehicle.max_tilt : Scalar(0);
  return c;
}

namespace detail {
template <class P> auto applyBoundaryLayer(P& p, int) -> decltype(p.estimator.boundary_layer, void()) {
  p.position.epsilon = p.estimator.boundary_layer;
}
template <class P> void applyBoundaryLayer(P&, long) {}
template <class P, class C> auto deriveParams(P& p, C c, int) -> decltype(p.estimator.derive(c), void()) {
  c.c1 = p.position.c1;
  c.c2 = p.position.c2;
  p.estimator.derive(c);
  applyBoundaryLayer(p, 0);
}
template <class P, class C> void deriveParams(P&, const C&, long) {}
}  // namespace detail

/// Fills the parameters that a controller derives from the loops and the vehicle (the
/// robust inner loop's w_att when `model.attitude.bandwidth` is 0; the
/// robust RBF's and the observer's bandwidth, bound, leakage and boundary layer: every value
/// left at its "derive" default; an estimator's `boundary_layer` replaces the position loop's
/// epsilon). A no-op for controllers that derive nothing. Call it after setting
/// the vehicle, plant, attitude gains and dt, before makeUavData.
template <class Controller> void deriveDefaults(UavModel<Controller>& model) {
  using Scalar = typename Controller::Scalar;
  if (model.attitude.design == AttitudeDesign::robust && !(model.attitude.bandwidth > 0))
    model.attitude.bandwidth =
        robustAttitudeBandwidth(model.dt / Scalar(model.plant.attitude_substeps), attitudeLag(model));
  detail::deriveParams(model.position, loopContext(model), 0);
}

/// Sets up the data for `initial` state; `seed` feeds the controller's random choices and,
/// unless `plant_seed` is given, the turbulence and the sensor noise (the simulation passes
/// the UAV's seed for both, so every controller meets the same gusts and noise).
template <class Controller>
UavData<Controller> makeUavData(const UavModel<Controller>& model,
                                const QuadrotorState<typename Controller::Scalar>& initial, std::uint64_t seed) {
  return makeUavData(model, initial, seed, seed);
}

template <class Controller>
UavData<Controller> makeUavData(const UavModel<Controller>& model,
                                const QuadrotorState<typename Controller::Scalar>& initial, std::uint64_t seed,
                                std::uint64_t plant_seed) {
  using Scalar = typename Controller::Scalar;
  UavData<Controller> data;
  data.state = initial;
  data.controller = Controller::init(model.position, seed);
  const Scalar h = model.dt / Scalar(model.plant.attitude_substeps);
  data.filter_model = CommandFilterModel<Scalar>::make(model.attitude.filter_frequency, h);
  if (model.physical() || model.sensors.enabled())
    resetPlantData(data.plant, model.vehicle, model.plant, model.air, model.sensors, h, initial, plant_seed);
  return data;
}

/// Advances one UAV by one position-loop step from time t. `wind(t)` gives the disturbance
/// force [N] (world frame) and is evaluated at integrator stages inside [t, t + dt].
template <class Controller, class WindFn>
StepReport step(const UavModel<Controller>& model, UavData<Controller>& data,
                const FollowerReference<typename Controller::Scalar>& reference, const WindFn& wind,
                typename Controller::Scalar t) {
  using Scalar = typename Controller::Scalar;
  StepReport report;

  // Position loop (eqs. 5-15) with its estimator.
  PositionLoopInput<Scalar>& in = data.position_input;
  const bool sensing = model.sensors.enabled();
  if (sensing) {
    data.plant.sensors.push(data.state);
    data.plant.sensors.measureTranslation(model.sensors);
  }
  const QuadrotorState<Scalar>& seen = sensing ? data.plant.sensors.measured : data.state;
  in.t = t;
  in.dt = model.dt;
  in.position = seen.position;
  in.velocity = seen.velocity;
  in.reference = reference.translation;
  Controller::update(model.position, data.controller, in, data.position_output);
  report.control = data.position_output.status;

  // Converter (eq. 19).
  // The robust design converts at the vehicle's own (measured) heading (tilt first, yaw
  // second: the thrust direction is right even while the yaw, which has the least torque, lags
  // its reference; robust_attitude.hpp), and tracks the reference yaw beside it.
  const bool robust = model.attitude.design == AttitudeDesign::robust;
  const Scalar heading = robust ? Scalar(seen.euler.z()) : reference.yaw;
  if (model.vehicle.hasTiltLimit())
    data.command = convertToAttitudeTiltLimited(model.vehicle.mass, model.vehicle.gravity, data.position_output.U,
                                                heading, model.vehicle.max_tilt, model.plant.thrustCeiling(),
                                                report.tilt_limited);
  else
    data.command = convertToAttitude(model.vehicle.mass, model.vehicle.gravity, data.position_output.U, heading);
  report.converter = data.command.status;
  const Scalar thrust = model.plant.clampThrust(data.command.thrust);
  report.thrust_limited = thrust != data.command.thrust;
  const Vec3<Scalar> commanded_euler(data.command.phi, data.command.theta, data.command.psi);

  // Attitude loop (eqs. 20-29) and plant (eq. 2) at the substep.
  const int n = model.plant.attitude_substeps;
  const Scalar h = model.dt / Scalar(n);
  const bool physical = model.physical();
  AttitudeReference<Scalar>& ref = data.attitude_reference;
  const TorqueAuthority<Scalar> authority =
      robust ? torqueAuthority(model.vehicle, model.plant, thrust) : TorqueAuthority<Scalar>{};
  for (int k = 0; k < n; ++k) {
    const Scalar tau = h * Scalar(k);
    commandFilterStep(data.filter_model, data.filter_phi, data.command.phi, ref.angle.x(), ref.rate.x(),
                      ref.acceleration.x());
    commandFilterStep(data.filter_model, data.filter_theta, data.command.theta, ref.angle.y(), ref.rate.y(),
                      ref.acceleration.y());
    // Yaw: the analytic reference, carried across the step by its own derivatives.
    ref.angle.z() = reference.yaw + reference.yaw_rate * tau + Scalar(0.5) * reference.yaw_acceleration * tau * tau;
    ref.rate.z() = reference.yaw_rate + reference.yaw_acceleration * tau;
    ref.acceleration.z() = reference.yaw_acceleration;

    if (sensing) {
      if (k > 0) data.plant.sensors.push(data.state);
      data.plant.sensors.measureAttitude(model.sensors);
    }
    data.input.thrust = thrust;
    data.input.torque =
        robust ? robustAttitudeTorque(model.attitude, authority, h, model.vehicle.inertia, seen.euler, seen.euler_rate,
                                      ref)
               : bsmcAttitudeTorque(model.attitude, model.vehicle.inertia, seen.euler, seen.euler_rate, ref);
    if (physical)
      report.rotor_saturated |= physicalPlantSubstep(model.vehicle, model.plant, model.air, data.plant, data.state,
                                                     data.input, commanded_euler, wind, t + tau, h, k == 0);
    else
      integratePlant(model.vehicle, model.plant, data.state, data.input, commanded_euler, wind, t + tau, h);
    const GroundContact<Scalar> contact = applyGround(model.ground, data.state.position, data.state.velocity);
    if (contact.crash && !report.ground_crash) {
      report.ground_crash = true;
      report.impact_speed = static_cast<double>(contact.impact_speed);
    }
  }
  // Feedback for the next step's estimator (PositionLoopInput): the acceleration the thrust
  // gave along the body z axis that drives the translation, and the clamped part of U.
  {
    const bool commanded = model.plant.attitude_coupling == AttitudeCoupling::commanded;
    Vec3<Scalar> a = thrustDirection(commanded ? commanded_euler : Vec3<Scalar>(seen.euler)) *
                     (data.input.thrust / model.vehicle.mass);
    a.z() -= model.vehicle.gravity;
    in.applied_acceleration = a;
    in.applied_valid = true;
    if (report.thrust_limited || report.tilt_limited) {
      Vec3<Scalar> achievable = thrustDirection(commanded_euler) * (thrust / model.vehicle.mass);
      achievable.z() -= model.vehicle.gravity;
      in.saturation = data.position_output.U - achievable;
    } else {
      in.saturation.setZero();
    }
  }
  report.finite = data.state.allFinite() && data.position_output.U.allFinite() &&
                  data.position_output.D_hat.allFinite() && std::isfinite(data.input.thrust) &&
                  data.input.torque.allFinite();
  return report;
}

}  // namespace formation
