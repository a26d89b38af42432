#pragma once
/// \file physical_plant.hpp
/// The physical plant: what a real quadrotor adds to eq. 2 (INTERFACES.md `plant`, `wind`,
/// `sensors`). Every feature is optional; closed_loop.hpp uses this file only when one is set
/// (PlantOptions::physical(), an air-velocity wind or SensorParams::enabled()), otherwise the
/// plant is quadrotor.hpp's eq. 2 as printed, bit for bit.
///
/// One substep of length h, the commanded thrust and torques held:
///   1. rotors (rotors.hpp): mixed with the documented priority, clipped per rotor, lagged;
///      the realised thrust and torques come from the lagged rotors (and are what the input
///      reports afterwards, so states.csv's ft and tau_* are the realised ones);
///   2. the air velocity v_air(t) = sum of the `kind: velocity` components at each integrator
///      stage + the Dryden gusts (dryden.hpp) held over the substep; the aerodynamic force is
///      drag * (v_air - v), linear, world frame (element-wise with plant.drag), added to the
///      force wind;
///   3. translational dynamics with the true mass (plant.mass), thrust along R e3 (actual
///      coupling) or along the commanded attitude (commanded coupling, as eq. 2's option);
///   4. rotational dynamics with the true inertia (plant.inertia): eq. 2 as printed
///      (`rotational: euler`) or Euler's equations on a unit quaternion (`rigid_body`,
///      rigid_body.hpp), whose ZYX angles and rates then fill QuadrotorState's euler and
///      euler_rate (yaw kept continuous, as the Euler model's is);
///   5. RK4 (or explicit Euler) over the stacked state, the quaternion renormalised after.
/// Model: PlantOptions, the air Wind, SensorParams (constant). Data: PlantData (mutable).

#include <cmath>
#include <cstdint>
#include <vector>

#include "formation/dryden.hpp"
#include "formation/quadrotor.hpp"
#include "formation/random.hpp"
#include "formation/rigid_body.hpp"
#include "formation/rotors.hpp"
#include "formation/sensors.hpp"
#include "formation/wind.hpp"

namespace formation {

/// Mutable state of the physical plant of one UAV (sized once by resetPlantData).
template <class Scalar> struct PlantData {
  Quat<Scalar> q = Quat<Scalar>::Identity();         ///< attitude, body to world (rigid_body)
  Vec3<Scalar> omega = Vec3<Scalar>::Zero();         ///< body rates [rad/s] (rigid_body)
  Vec4<Scalar> rotor_thrust = Vec4<Scalar>::Zero();  ///< lagged rotor thrusts [N]
  Scalar rotor_lag = 1;                              ///< exact lag factor for the substep
  std::vector<DrydenModel<Scalar>> dryden_models;    ///< one per Dryden component (for the substep)
  std::vector<DrydenState<Scalar>> dryden;
  SensorData<Scalar> sensors;
  QuadrotorInput<Scalar> commanded;  ///< thrust and torques asked of the rotors, last substep
  Vec3<Scalar> gust = Vec3<Scalar>::Zero();  ///< Dryden air velocity of the last substep [m/s]
  Vec3<Scalar> disturbance =
      Vec3<Scalar>::Zero();  ///< force wind + aerodynamic force at the step's start [N]
};

/// Seeds for a UAV's random streams, from the UAV's seed (every controller gets the same).
constexpr std::uint64_t turbulenceSeed(std::uint64_t uav_seed, int component) {
  return deriveSeed(uav_seed ^ 0x7475726275ull, static_cast<std::uint64_t>(component));
}
constexpr std::uint64_t sensorSeed(std::uint64_t uav_seed) {
  return deriveSeed(uav_seed ^ 0x73656e736full, 0);
}

/// Sets the physical plant's data up for `initial` at substep h: attitude from the initial
/// angles, rotors at the true vehicle's hover thrust, turbulence at its stationary state,
/// an empty sensor history. `uav_seed` is the UAV's own seed (not the controller's).
template <class Scalar>
void resetPlantData(PlantData<Scalar>& pd, const QuadrotorParams<Scalar>& vehicle,
                    const PlantOptions<Scalar>& options, const Wind<Scalar>& air,
                    const SensorParams<Scalar>& sensors, Scalar h,
                    const QuadrotorState<Scalar>& initial, std::uint64_t uav_seed) {
  const QuadrotorParams<Scalar> truth = options.trueVehicle(vehicle);
  pd.q = quaternionFromEuler(initial.euler);
  pd.omega = bodyRatesFromEulerRates(initial.euler, initial.euler_rate);
  pd.rotor_thrust.setConstant(std::min(truth.mass * truth.gravity / 4, options.rotors.max_thrust));
  pd.rotor_lag = options.rotors.lagFactor(h);
  pd.dryden_models.clear();
  pd.dryden.clear();
  int j = 0;
  for (const auto& c : air.components) {
    if (c.type != WindType::dryden) continue;
    pd.dryden_models.push_back(DrydenModel<Scalar>::make(c.dryden, h));
    DrydenState<Scalar> st;
    st.reset(pd.dryden_models.back(), turbulenceSeed(uav_seed, j++));
    pd.dryden.push_back(st);
  }
  pd.sensors.reset(sensors, h, sensorSeed(uav_seed));
  pd.sensors.measured = initial;
}

namespace detail {
/// One RK4 (or explicit Euler) step of y' = f(y, t), the first stage's derivative `k1` = f(y, t)
/// already computed by the caller.
template <int N, class Scalar, class F> void rk4Step(Eigen::Matrix<Scalar, N, 1>& y, const F& f,
                                                     const Eigen::Matrix<Scalar, N, 1>& k1,
                                                     Scalar t, Scalar h, Integrator integrator) {
  using V = Eigen::Matrix<Scalar, N, 1>;
  if (integrator == Integrator::euler) {
    y += h * k1;
    return;
  }
  const Scalar half = h / 2;
  const V k2 = f(V(y + half * k1), t + half);
  const V k3 = f(V(y + half * k2), t + half);
  const V k4 = f(V(y + h * k3), t + h);
  y += (h / 6) * (k1 + 2 * k2 + 2 * k3 + k4);
}
}  // namespace detail

namespace detail {
/// What physicalSubstep reads of a model, as references (physicalPlantSubstep's arguments).
template <class Scalar> struct PhysicalModelRef {
  const QuadrotorParams<Scalar>& vehicle;
  const PlantOptions<Scalar>& plant;
  const Wind<Scalar>& air;
};
/// What physicalSubstep advances of a vehicle's data, as references, and the force it felt.
template <class Scalar> struct PhysicalDataRef {
  PlantData<Scalar>& plant;
  QuadrotorState<Scalar>& state;
  QuadrotorInput<Scalar>& input;
  Vec3<Scalar> disturbance;
};

/// physicalPlantSubstep's work on a vehicle's `model` (a VehicleModel or a UavModel: its
/// `vehicle`, `plant` and `air`) and `data` (a VehicleData: its `plant`, `state`, `input` and
/// `disturbance`). `data.input` holds the commanded thrust and torques on entry and the realised
/// ones on return; `data.disturbance` receives the force felt at the substep's start (force wind +
/// aerodynamic force at t) [N], which is also the first integrator stage's.
template <class Scalar, class M, class D, class WindFn>
bool physicalSubstep(const M& model, D& data, const Vec3<Scalar>& commanded_euler,
                     const WindFn& wind, Scalar t, Scalar h) {
  const QuadrotorParams<Scalar>& vehicle = model.vehicle;
  const PlantOptions<Scalar>& options = model.plant;
  const Wind<Scalar>& air = model.air;
  PlantData<Scalar>& pd = data.plant;
  QuadrotorState<Scalar>& x = data.state;
  QuadrotorInput<Scalar>& u = data.input;
  Vec3<Scalar>& disturbance = data.disturbance;
  const QuadrotorParams<Scalar> truth = options.trueVehicle(vehicle);
  pd.commanded = u;
  bool saturated = false;
  if (options.has_rotors) {
    const Vec4<Scalar> f_cmd = options.rotors.mix(u.thrust, u.torque, saturated);
    pd.rotor_thrust += pd.rotor_lag * (f_cmd - pd.rotor_thrust);
    const Vec4<Scalar> w = options.rotors.wrench(pd.rotor_thrust);
    u.thrust = w[0];
    u.torque = w.template tail<3>();
  }
  Vec3<Scalar> gust = Vec3<Scalar>::Zero();
  for (std::size_t j = 0; j < pd.dryden.size(); ++j)
    gust += pd.dryden[j].output(pd.dryden_models[j]);
  pd.gust = gust;
  const bool has_air = !air.components.empty();
  auto force = [&](const Vec3<Scalar>& v, Scalar ts) -> Vec3<Scalar> {
    Vec3<Scalar> f = Vec3<Scalar>(wind(ts));
    if (options.drag.any()) {
      const Vec3<Scalar> v_air =
          has_air ? Vec3<Scalar>(air.airVelocity(ts) + gust) : Vec3<Scalar>::Zero();
      f += options.drag.cwiseProduct(v_air - v);
    }
    return f;
  };
  disturbance = force(x.velocity, t);
  const bool commanded = options.attitude_coupling == AttitudeCoupling::commanded;
  const Vec3<Scalar> commanded_dir =
      commanded ? thrustDirection(Vec3<Scalar>(commanded_euler)) : Vec3<Scalar>::UnitZ();
  const Scalar thrust = u.thrust;
  const Vec3<Scalar> torque = u.torque;

  if (options.rotational == RotationalModel::euler) {
    using V = Eigen::Matrix<Scalar, 12, 1>;
    V y;
    y << x.position, x.velocity, x.euler, x.euler_rate;
    auto derivative = [&](const V& s, const Vec3<Scalar>& f_ext) {
      V d;
      const Vec3<Scalar> vel = s.template segment<3>(3), eul = s.template segment<3>(6),
                         rate = s.template segment<3>(9);
      const Vec3<Scalar> dir = commanded ? commanded_dir : thrustDirection(eul);
      Vec3<Scalar> a = dir * (thrust / truth.mass) + f_ext / truth.mass;
      a.z() -= truth.gravity;
      // Segment assignments, not a comma initialiser: the same values, without GCC 12's false
      // -Warray-bounds on the float instantiation (a 16-byte load reported past a Vec3f).
      d.template segment<3>(0) = vel;
      d.template segment<3>(3) = a;
      d.template segment<3>(6) = rate;
      d.template segment<3>(9) = rotationalAcceleration(truth, rate, torque);
      return d;
    };
    auto f = [&](const V& s, Scalar ts) {
      return derivative(s, force(Vec3<Scalar>(s.template segment<3>(3)), ts));
    };
    detail::rk4Step<12>(y, f, derivative(y, disturbance), t, h, options.integrator);
    x.position = y.template segment<3>(0);
    x.velocity = y.template segment<3>(3);
    x.euler = y.template segment<3>(6);
    x.euler_rate = y.template segment<3>(9);
  } else {
    using V = Eigen::Matrix<Scalar, 13, 1>;
    V y;
    y << x.position, x.velocity, pd.q.coeffs(), pd.omega;
    auto derivative = [&](const V& s, const Vec3<Scalar>& f_ext) {
      V d;
      const Vec3<Scalar> vel = s.template segment<3>(3), w = s.template segment<3>(10);
      Quat<Scalar> q(s.template segment<4>(6));
      q.normalize();
      const Vec3<Scalar> dir = commanded ? commanded_dir : Vec3<Scalar>(q * Vec3<Scalar>::UnitZ());
      Vec3<Scalar> a = dir * (thrust / truth.mass) + f_ext / truth.mass;
      a.z() -= truth.gravity;
      d.template segment<3>(0) = vel;  // segments, as above
      d.template segment<3>(3) = a;
      d.template segment<4>(6) = quaternionDerivative(q, w);
      d.template segment<3>(10) = rigidBodyAngularAcceleration(truth.inertia, w, torque);
      return d;
    };
    auto f = [&](const V& s, Scalar ts) {
      return derivative(s, force(Vec3<Scalar>(s.template segment<3>(3)), ts));
    };
    detail::rk4Step<13>(y, f, derivative(y, disturbance), t, h, options.integrator);
    x.position = y.template segment<3>(0);
    x.velocity = y.template segment<3>(3);
    pd.q = Quat<Scalar>(Eigen::Matrix<Scalar, 4, 1>(y.template segment<4>(6)));
    pd.q.normalize();
    pd.omega = y.template segment<3>(10);
    Vec3<Scalar> e, rate;
    eulerAndRatesFromAttitude(pd.q, pd.omega, e, rate);
    e.z() = x.euler.z() + wrapAngle(e.z() - x.euler.z());  // continuous yaw
    x.euler = e;
    x.euler_rate = rate;
  }
  for (std::size_t j = 0; j < pd.dryden.size(); ++j) pd.dryden[j].advance(pd.dryden_models[j]);
  return saturated;
}
}  // namespace detail

/// One substep of the physical plant (file comment). `u` holds the commanded thrust and
/// torques on entry and the realised ones on return. Returns whether a rotor saturated.
/// `first` marks the step's first substep (then pd.disturbance is recorded at time t).
template <class Scalar, class WindFn>
bool physicalPlantSubstep(const QuadrotorParams<Scalar>& vehicle,
                          const PlantOptions<Scalar>& options, const Wind<Scalar>& air,
                          PlantData<Scalar>& pd, QuadrotorState<Scalar>& x,
                          QuadrotorInput<Scalar>& u,
                          const NonDeducedT<Vec3<Scalar>>& commanded_euler, const WindFn& wind,
                          NonDeducedT<Scalar> t, NonDeducedT<Scalar> h, bool first) {
  const detail::PhysicalModelRef<Scalar> m{vehicle, options, air};
  detail::PhysicalDataRef<Scalar> d{pd, x, u, Vec3<Scalar>::Zero()};
  const bool saturated =
      detail::physicalSubstep(m, d, Vec3<Scalar>(commanded_euler), wind, Scalar(t), Scalar(h));
  if (first) pd.disturbance = d.disturbance;
  return saturated;
}

}  // namespace formation
