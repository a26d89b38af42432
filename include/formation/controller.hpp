#pragma once
/// \file controller.hpp
/// The controller on its own: what a flight stack runs. A constant `ControllerModel<C>` (the
/// nominal vehicle, the position controller C's parameters, the attitude gains, the two rates,
/// what the controller knows of the vehicle's limits) apart from a mutable `ControllerData<C>`
/// (the position controller's state such as the RBF weights, the command filters, the last
/// setpoint), and two calls at two rates, as a flight stack splits them (PX4: mc_pos_control
/// publishes vehicle_attitude_setpoint, mc_att_control turns it into vehicle_torque_setpoint):
///
///   once per dt:      AttitudeSetpoint sp = positionControl(cm, cd, measured, reference, t);
///                     position loop (eqs. 5-15) with its estimator, converter (eq. 19)
///   once per substep: QuadrotorInput u = attitudeControl(cm, cd, measured, t);
///                     attitude loop (eqs. 20-29, or the robust design) on the last setpoint
///
/// The substep is dt / attitude_substeps; attitudeControl is meant to run attitude_substeps
/// times per positionControl (it counts its calls from the setpoint: the reference yaw is
/// carried across the step by its derivatives, and the command filter steps at the substep).
///
/// What the estimator needs from the vehicle is the thrust it applied over the last step. By
/// default the controller takes its own last command; a stack that knows the realised thrust
/// (a rotor model, an ESC's telemetry) gives it with setAppliedThrust after each attitude
/// update, as closed_loop.hpp's `step` does.
///
/// The safety filter (safety_filter.hpp), when `has_safety` is set in the model, sits between the
/// position law and the converter: the converter gets the filter's U, the position law's own U
/// stays in `position_output.U`, and the difference is told to the estimator at the next update
/// as a saturation is (PositionLoopInput::saturation = U_law - U_filtered, plus any clamping of
/// the filtered U by the thrust or tilt limits), so an estimator with anti-windup does not learn
/// the correction as a disturbance; the applied acceleration the estimators see is the thrust
/// the vehicle got, which includes the correction. What the filter avoids is given per update:
/// `positionControl(model, data, measured, reference, t, SafetyScene{neighbours, obstacles})`.
/// Without `has_safety` (the default) the update is the one above, bit for bit.
///
/// Nothing here allocates after makeControllerData, and nothing throws: the header builds with
/// -fno-exceptions -fno-rtti (examples/flight_stack/).

#include <cmath>
#include <cstdint>
#include <limits>

#include "formation/attitude_control.hpp"
#include "formation/converter.hpp"
#include "formation/estimator.hpp"
#include "formation/position_loop.hpp"
#include "formation/quadrotor.hpp"
#include "formation/robust_attitude.hpp"
#include "formation/rotors.hpp"
#include "formation/safety_filter.hpp"
#include "formation/virtual_leader.hpp"

namespace formation {

/// What a controller knows of the vehicle's actuators and state estimate (nominal values; the
/// tilt limit is the nominal vehicle's `max_tilt`). The thrust members have PlantOptions' names
/// and meaning.
template <class Scalar> struct ActuatorLimits {
  bool limit_thrust = false;       ///< the collective thrust is limited to [thrust_min, thrust_max]
  Scalar thrust_min = 0;           ///< [N], used when limit_thrust
  Scalar thrust_max = Scalar(20);  ///< [N], used when limit_thrust
  bool has_rotors = false;  ///< the rotors below are known (collective maximum, torque authority)
  RotorParams<Scalar> rotors;         ///< used when has_rotors
  Scalar actuator_time_constant = 0;  ///< the motors' lag [s] (robust attitude bandwidth)
  Scalar estimate_delay = 0;  ///< the state estimate's delay [s] (robust attitude bandwidth)

  /// The largest collective thrust [N] (thrust limits, rotors); infinity if none.
  Scalar thrustCeiling() const { return detail::thrustCeilingOf<Scalar>(*this); }
  Scalar clampThrust(Scalar ft) const {
    return limit_thrust ? std::clamp(ft, thrust_min, thrust_max) : ft;
  }
};

/// What the safety filter avoids at one position update: the neighbours as the vehicle knows them
/// and the obstacles (views of the caller's arrays, read during the call only).
template <class Scalar> struct SafetyScene {
  ConstSpan<SafetyAgent<Scalar>> neighbours;
  ConstSpan<AxisBox<Scalar>> obstacles;
};

/// Which attitude the position controller works with (the robust design's conversion heading;
/// the thrust direction of the estimator's feedback under `actual` coupling).
enum class AttitudeSource {
  measured,       ///< the attitude of the state given to positionControl
  attitude_loop,  ///< the attitude given to the last attitudeControl (before the first one, the
                  ///< initial estimate of makeControllerData): a position loop that runs before
                  ///< the substep's attitude sample, as the closed loop with sensors does
};

/// What positionControl hands the attitude loop: the collective thrust and the desired
/// attitude, with the statuses of the step.
template <class Scalar> struct AttitudeSetpoint {
  Scalar thrust = 0;    ///< collective thrust [N], within the thrust limits the controller knows
  Scalar phi = 0;       ///< desired roll phi_d [rad] (eq. 19)
  Scalar theta = 0;     ///< desired pitch theta_d [rad] (eq. 19)
  Scalar psi = 0;       ///< desired yaw psi_d [rad]: the reference heading the attitude loop tracks
  Scalar yaw_rate = 0;  ///< psi_d's rate [rad/s]
  Scalar yaw_acceleration = 0;  ///< psi_d's acceleration [rad/s^2]
  /// The yaw eq. 19 converted at [rad]: psi for the paper's design, the vehicle's yaw for the
  /// robust one (tilt before yaw). With phi and theta, the attitude that realises U; under
  /// `commanded` coupling, the attitude that drives the translation.
  Scalar heading = 0;
  ConverterStatus converter =
      ConverterStatus::ok;                    ///< vertical_singular: no thrust direction realises U
  ControlStatus control = ControlStatus::ok;  ///< the position controller's solver status
  bool tilt_limited = false;                  ///< the converter's tilt limit changed the demand
  bool thrust_limited = false;                ///< the thrust was clamped to the limits

  Vec3<Scalar> commandedEuler() const { return Vec3<Scalar>(phi, theta, heading); }
};

/// The controller's constant parameters: the loops of RBF-BSMC (C = RbfBsmcController) or of
/// any position controller of position_loop.hpp's concept, with the paper's attitude loop.
template <class C> struct ControllerModel {
  using Controller = C;
  using Scalar = typename C::Scalar;
  QuadrotorParams<Scalar> vehicle;  ///< the nominal vehicle (mass, inertia, arm length, max_tilt)
  typename C::Params position;      ///< the position controller's parameters
  AttitudeGains<Scalar> attitude;   ///< defaults: paper Table 2
  Scalar dt = Scalar(0.01);         ///< position-loop period [s]
  int attitude_substeps = 1;        ///< attitude updates per position update
  ActuatorLimits<Scalar> limits;    ///< what the controller knows of the actuators and the estimate
  /// What drives the translation in the controller's model of the vehicle (the estimator's
  /// feedback): the vehicle's attitude (`actual`) or the commanded one (`commanded`, an ideal
  /// inner loop, as the authors' model is wired).
  AttitudeCoupling coupling = AttitudeCoupling::actual;
  AttitudeSource position_attitude = AttitudeSource::measured;
  bool has_safety = false;  ///< the safety filter runs between the position law and the converter
  SafetyModel<Scalar> safety;  ///< its parameters (used when has_safety)

  /// The attitude loop's period, dt / attitude_substeps [s].
  Scalar substep() const { return substepOf(dt, attitude_substeps); }
};

/// The controller's mutable state.
template <class C> struct ControllerData {
  using Scalar = typename C::Scalar;
  typename C::State controller;             ///< e.g. the RBF weights
  CommandFilterModel<Scalar> filter_model;  ///< derived from the attitude gains and the substep
  CommandFilterState<Scalar> filter_phi, filter_theta;
  PositionLoopInput<Scalar> position_input;    ///< what the position controller saw last
  PositionLoopOutput<Scalar> position_output;  ///< U, D_hat, s of the last position update
  AttitudeCommand<Scalar> command;    ///< the converter's output (before the thrust limits)
  AttitudeSetpoint<Scalar> setpoint;  ///< the last setpoint
  AttitudeReference<Scalar> attitude_reference;  ///< at the last attitude update
  TorqueAuthority<Scalar> authority;             ///< for the setpoint's thrust (robust design)
  QuadrotorInput<Scalar> output;                 ///< the last attitude update's thrust and torques
  Scalar applied_thrust = 0;  ///< [N] taken as applied over the last step (setAppliedThrust)
  Vec3<Scalar> attitude_seen =
      Vec3<Scalar>::Zero();            ///< attitude of the last attitude update (AttitudeSource)
  bool has_attitude = false;           ///< attitude_seen is set
  bool has_setpoint = false;           ///< a position update has run
  int attitude_updates = 0;            ///< attitude updates since the setpoint
  SafetyData<Scalar> safety;           ///< the safety filter's workspace and counters
  SafetyResult<Scalar> safety_result;  ///< the last update's filter outcome (has_safety)
  Vec3<Scalar> safe_U =
      Vec3<Scalar>::Zero();  ///< the U the converter got (has_safety: the filter's)
};

namespace detail {

/// How the controller functions read a model: ControllerModel here, UavModel in closed_loop.hpp.
template <class M> struct ControllerModelTraits;

template <class C> struct ControllerModelTraits<ControllerModel<C>> {
  using Scalar = typename C::Scalar;
  static int attitudeSubsteps(const ControllerModel<C>& m) { return m.attitude_substeps; }
  static const ActuatorLimits<Scalar>& limits(const ControllerModel<C>& m) { return m.limits; }
  static AttitudeCoupling coupling(const ControllerModel<C>& m) { return m.coupling; }
  static AttitudeSource positionAttitude(const ControllerModel<C>& m) {
    return m.position_attitude;
  }
  static const SafetyModel<Scalar>* safety(const ControllerModel<C>& m) {
    return m.has_safety ? &m.safety : nullptr;
  }
  /// The lag around the attitude loop [s]: motors plus estimate.
  static Scalar lag(const ControllerModel<C>& m) {
    return m.limits.actuator_time_constant + m.limits.estimate_delay;
  }
};

template <class M> LoopContext<typename M::Scalar> loopContext(const M& model) {
  using Scalar = typename M::Scalar;
  using T = ControllerModelTraits<M>;
  const auto& limits = T::limits(model);
  LoopContext<Scalar> c;
  c.dt = model.dt;
  c.attitude_bandwidth = attitudeBandwidth(
      model.attitude, substepOf(model.dt, T::attitudeSubsteps(model)), T::lag(model));
  c.gravity = model.vehicle.gravity;
  c.mass = model.vehicle.mass;
  c.limit_thrust = limits.limit_thrust || limits.has_rotors;
  c.thrust_min = limits.limit_thrust ? limits.thrust_min : Scalar(0);
  c.thrust_max = limits.thrustCeiling();
  c.max_tilt = model.vehicle.max_tilt;
  return c;
}

template <class P> auto applyBoundaryLayer(P& p, int)
    -> decltype(p.estimator.boundary_layer, void()) {
  p.position.epsilon = p.estimator.boundary_layer;
}
template <class P> void applyBoundaryLayer(P&, long) {}
template <class P, class Ctx> auto deriveParams(P& p, Ctx c, int)
    -> decltype(p.estimator.derive(c), void()) {
  c.c1 = p.position.c1;
  c.c2 = p.position.c2;
  p.estimator.derive(c);
  applyBoundaryLayer(p, 0);
}
template <class P, class Ctx> void deriveParams(P&, const Ctx&, long) {}

template <class M> void deriveDefaults(M& model) {
  using T = ControllerModelTraits<M>;
  if (model.attitude.design == AttitudeDesign::robust && !(model.attitude.bandwidth > 0))
    model.attitude.bandwidth =
        robustAttitudeBandwidth(substepOf(model.dt, T::attitudeSubsteps(model)), T::lag(model));
  deriveParams(model.position, loopContext(model), 0);
}

/// Fills a freshly made ControllerData (every other member at its default).
template <class C, class M> void initControllerData(const M& model, ControllerData<C>& d,
                                                    std::uint64_t seed, typename C::Scalar h) {
  d.controller = C::init(model.position, seed);
  d.filter_model = CommandFilterModel<typename C::Scalar>::make(model.attitude.filter_frequency, h);
}

template <class C, class M> const AttitudeSetpoint<typename C::Scalar>& positionControl(
    const M& model, ControllerData<C>& d, const QuadrotorState<typename C::Scalar>& measured,
    const FollowerReference<typename C::Scalar>& reference, typename C::Scalar t,
    const SafetyScene<typename C::Scalar>& scene = {}) {
  using Scalar = typename C::Scalar;
  using T = ControllerModelTraits<M>;
  const auto& limits = T::limits(model);
  const SafetyModel<Scalar>* safety = T::safety(model);
  const QuadrotorParams<Scalar>& vehicle = model.vehicle;
  PositionLoopInput<Scalar>& in = d.position_input;
  const bool from_attitude_loop =
      T::positionAttitude(model) == AttitudeSource::attitude_loop && d.has_attitude;
  const Vec3<Scalar>& attitude = from_attitude_loop ? d.attitude_seen : measured.euler;

  // Feedback for the estimator (PositionLoopInput): the acceleration the thrust applied over the
  // last step gave along the body z axis that drives the translation, and the clamped part of U.
  if (d.has_setpoint) {
    const AttitudeSetpoint<Scalar>& last = d.setpoint;
    const Vec3<Scalar> commanded_euler = last.commandedEuler();
    const bool commanded = T::coupling(model) == AttitudeCoupling::commanded;
    Vec3<Scalar> a = thrustDirection(commanded ? commanded_euler : Vec3<Scalar>(attitude)) *
                     (d.applied_thrust / vehicle.mass);
    a.z() -= vehicle.gravity;
    in.applied_acceleration = a;
    in.applied_valid = true;
    if (last.thrust_limited || last.tilt_limited) {
      Vec3<Scalar> achievable = thrustDirection(commanded_euler) * (last.thrust / vehicle.mass);
      achievable.z() -= vehicle.gravity;
      in.saturation = d.position_output.U - achievable;
    } else if (safety) {
      in.saturation = d.position_output.U - d.safe_U;  // the filter's correction, as a saturation
    } else {
      in.saturation.setZero();
    }
  }

  // Position loop (eqs. 5-15) with its estimator.
  in.t = t;
  in.dt = model.dt;
  in.position = measured.position;
  in.velocity = measured.velocity;
  in.reference = reference.translation;
  C::update(model.position, d.controller, in, d.position_output);

  // Safety filter (safety_filter.hpp): the U closest to the law's that keeps clear of the scene.
  const Vec3<Scalar>* U = &d.position_output.U;
  if (safety) {
    SafetyAgent<Scalar> self;
    self.position = measured.position;
    self.velocity = measured.velocity;
    d.safety_result = safetyFilter(*safety, d.safety, self, scene.neighbours, scene.obstacles,
                                   d.position_output.U);
    d.safe_U = d.safety_result.U;
    U = &d.safe_U;
  }

  // Converter (eq. 19). The robust design converts at the vehicle's own heading (tilt first, yaw
  // second: the thrust direction is right even while the yaw, which has the least torque, lags
  // its reference; robust_attitude.hpp), and tracks the reference yaw beside it.
  const bool robust = model.attitude.design == AttitudeDesign::robust;
  const Scalar heading = robust ? Scalar(attitude.z()) : reference.yaw;
  AttitudeSetpoint<Scalar>& sp = d.setpoint;
  sp.tilt_limited = false;
  if (vehicle.hasTiltLimit())
    d.command =
        convertToAttitudeTiltLimited(vehicle.mass, vehicle.gravity, *U, heading, vehicle.max_tilt,
                                     limits.thrustCeiling(), sp.tilt_limited);
  else
    d.command = convertToAttitude(vehicle.mass, vehicle.gravity, *U, heading);
  sp.thrust = limits.clampThrust(d.command.thrust);
  sp.thrust_limited = sp.thrust != d.command.thrust;
  sp.phi = d.command.phi;
  sp.theta = d.command.theta;
  sp.heading = d.command.psi;
  sp.psi = reference.yaw;
  sp.yaw_rate = reference.yaw_rate;
  sp.yaw_acceleration = reference.yaw_acceleration;
  sp.converter = d.command.status;
  sp.control = d.position_output.status;
  d.authority = robust ? torqueAuthority(vehicle, limits, sp.thrust) : TorqueAuthority<Scalar>{};
  d.attitude_updates = 0;
  d.has_setpoint = true;
  return sp;
}

template <class C, class M> const QuadrotorInput<typename C::Scalar>& attitudeControl(
    const M& model, ControllerData<C>& d, const QuadrotorState<typename C::Scalar>& measured,
    typename C::Scalar h) {
  using Scalar = typename C::Scalar;
  const AttitudeSetpoint<Scalar>& sp = d.setpoint;
  AttitudeReference<Scalar>& ref = d.attitude_reference;
  const Scalar tau = h * Scalar(d.attitude_updates);
  commandFilterStep(d.filter_model, d.filter_phi, sp.phi, ref.angle.x(), ref.rate.x(),
                    ref.acceleration.x());
  commandFilterStep(d.filter_model, d.filter_theta, sp.theta, ref.angle.y(), ref.rate.y(),
                    ref.acceleration.y());
  // Yaw: the analytic reference, carried across the step by its own derivatives.
  ref.angle.z() = sp.psi + sp.yaw_rate * tau + Scalar(0.5) * sp.yaw_acceleration * tau * tau;
  ref.rate.z() = sp.yaw_rate + sp.yaw_acceleration * tau;
  ref.acceleration.z() = sp.yaw_acceleration;

  d.output.thrust = sp.thrust;
  d.output.torque =
      model.attitude.design == AttitudeDesign::robust
          ? robustAttitudeTorque(model.attitude, d.authority, h, model.vehicle.inertia,
                                 measured.euler, measured.euler_rate, ref)
          : bsmcAttitudeTorque(model.attitude, model.vehicle.inertia, measured.euler,
                               measured.euler_rate, ref);
  d.applied_thrust = d.output.thrust;
  d.attitude_seen = measured.euler;
  d.has_attitude = true;
  ++d.attitude_updates;
  return d.output;
}

}  // namespace detail

/// The lag around the attitude loop that the controller knows [s]: the motors' time constant
/// plus the estimate's delay (robustAttitudeBandwidth's `lag`).
template <class C> typename C::Scalar attitudeLag(const ControllerModel<C>& model) {
  return detail::ControllerModelTraits<ControllerModel<C>>::lag(model);
}

/// What an estimator derives its defaults from, for this controller (estimator.hpp).
template <class C> LoopContext<typename C::Scalar> loopContext(const ControllerModel<C>& model) {
  return detail::loopContext(model);
}

/// Fills the parameters the controller derives from its loops and the vehicle it knows (the
/// robust attitude loop's w_att when `attitude.bandwidth` is 0; the robust RBF's and the
/// observer's "derive" values; an estimator's boundary layer replaces the position loop's
/// epsilon). A no-op for controllers that derive nothing. Call it after setting the model,
/// before makeControllerData.
template <class C> void deriveDefaults(ControllerModel<C>& model) { detail::deriveDefaults(model); }

/// Sets the controller up; `seed` feeds its random choices (the RBF's initial weights).
/// Allocates only what the position controller's init does (the MPC's matrices).
template <class C>
ControllerData<C> makeControllerData(const ControllerModel<C>& model, std::uint64_t seed) {
  ControllerData<C> d;
  detail::initControllerData(model, d, seed, model.substep());
  return d;
}

/// As above, with the state estimate at start: its attitude stands for the last attitude update
/// until the first one (AttitudeSource::attitude_loop).
template <class C>
ControllerData<C> makeControllerData(const ControllerModel<C>& model, std::uint64_t seed,
                                     const QuadrotorState<typename C::Scalar>& initial) {
  ControllerData<C> d = makeControllerData(model, seed);
  d.attitude_seen = initial.euler;
  d.has_attitude = true;
  return d;
}

/// The position update, once per dt: the position loop (eqs. 5-15) and its estimator on the
/// measured position and velocity, then the converter (eq. 19). Returns the new setpoint (also
/// in `data.setpoint`).
template <class C> AttitudeSetpoint<typename C::Scalar> positionControl(
    const ControllerModel<C>& model, ControllerData<C>& data,
    const QuadrotorState<typename C::Scalar>& measured,
    const FollowerReference<typename C::Scalar>& reference, typename C::Scalar t) {
  return detail::positionControl(model, data, measured, reference, t);
}

/// The position update with the safety filter (model.has_safety) keeping clear of `scene`: the
/// neighbours as the vehicle knows them and the obstacles. The filter's outcome is in
/// `data.safety_result`, its counters in `data.safety`; `data.position_output.U` stays the law's.
template <class C> AttitudeSetpoint<typename C::Scalar> positionControl(
    const ControllerModel<C>& model, ControllerData<C>& data,
    const QuadrotorState<typename C::Scalar>& measured,
    const FollowerReference<typename C::Scalar>& reference, typename C::Scalar t,
    const SafetyScene<typename C::Scalar>& scene) {
  return detail::positionControl(model, data, measured, reference, t, scene);
}

/// The attitude update, once per substep from the last setpoint: thrust [N] and body torques
/// [N m] from the measured attitude and rates (eqs. 20-29, or the robust design). `t` is the
/// substep's time; the law itself counts its updates from the setpoint.
template <class C> QuadrotorInput<typename C::Scalar> attitudeControl(
    const ControllerModel<C>& model, ControllerData<C>& data,
    const QuadrotorState<typename C::Scalar>& measured, typename C::Scalar t) {
  (void)t;
  return detail::attitudeControl(model, data, measured, model.substep());
}

/// The thrust the vehicle realised [N] (e.g. a rotor model's or an ESC's), for the estimator's
/// feedback at the next position update; call it after the attitude update it belongs to.
template <class C> void setAppliedThrust(ControllerData<C>& data, typename C::Scalar thrust) {
  data.applied_thrust = thrust;
}

}  // namespace formation
