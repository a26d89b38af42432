#pragma once
/// \file sensors.hpp
/// What the controllers see (INTERFACES.md `sensors`): the true state `delay` seconds old
/// (a whole number of substeps), plus independent Gaussian noise on position, velocity, Euler
/// angles and Euler-angle rates (standard deviations per axis). Position and velocity are
/// sampled once per position-loop step (when the position loop reads them), the angles and
/// rates at every attitude substep. Metrics and traces keep using the true state.
///
/// Model (SensorParams, constant) and data (SensorData: the history ring and the random
/// stream). The ring is sized once, by reset(); push() and delayed() allocate nothing.

#include <cstdint>
#include <vector>

#include "formation/fields.hpp"
#include "formation/quadrotor.hpp"
#include "formation/random.hpp"
#include "formation/types.hpp"

namespace formation {

template <class Scalar> struct SensorParams {
  Vec3<Scalar> position_noise = Vec3<Scalar>::Zero();  ///< [m]
  Vec3<Scalar> velocity_noise = Vec3<Scalar>::Zero();  ///< [m/s]
  Vec3<Scalar> euler_noise = Vec3<Scalar>::Zero();     ///< [rad]
  Vec3<Scalar> rate_noise = Vec3<Scalar>::Zero();      ///< [rad/s]
  Scalar delay = 0;                                    ///< [s], a multiple of the substep

  bool enabled() const {
    return delay > 0 || position_noise.any() || velocity_noise.any() || euler_noise.any() ||
           rate_noise.any();
  }
};

/// `sensors`: the keys of SensorParams (fields.hpp); each noise is one number (every axis) or
/// [x, y, z]. The delay's own rule (a whole multiple of the substep) is checked beside it.
template <class Scalar> constexpr auto fields(Tag<SensorParams<Scalar>>) {
  using S = SensorParams<Scalar>;
  constexpr const char* sigma = "standard deviations >= 0";
  return std::make_tuple(
      field("position_noise", &S::position_noise, rules::nonnegative, "m", "standard deviation")
          .expecting(sigma)
          .perAxis(),
      field("velocity_noise", &S::velocity_noise, rules::nonnegative, "m/s", "standard deviation")
          .expecting(sigma)
          .perAxis(),
      field("euler_noise", &S::euler_noise, rules::nonnegative, "rad", "standard deviation")
          .expecting(sigma)
          .perAxis(),
      field("rate_noise", &S::rate_noise, rules::nonnegative, "rad/s", "standard deviation")
          .expecting(sigma)
          .perAxis(),
      field("delay", &S::delay, rules::nonnegative, "s",
            "measurement delay, a whole multiple of dt / attitude_substeps"));
}

template <class Scalar> struct SensorData {
  std::vector<QuadrotorState<Scalar>> history;  ///< ring of true states, one per substep
  int head = 0;                                 ///< index of the newest entry
  int count = 0;                                ///< entries pushed so far (up to history.size())
  NormalStream rng;
  QuadrotorState<Scalar> measured;  ///< what the controllers saw last

  /// Sizes the ring for `delay` at substep h and seeds the noise.
  void reset(const SensorParams<Scalar>& p, Scalar h, std::uint64_t seed) {
    const long samples = std::lround(static_cast<double>(p.delay) / static_cast<double>(h));
    history.assign(static_cast<std::size_t>(samples + 1), QuadrotorState<Scalar>());
    head = 0;
    count = 0;
    rng = NormalStream(seed);
  }

  /// Records the true state at the start of a substep.
  void push(const QuadrotorState<Scalar>& x) {
    const int n = static_cast<int>(history.size());
    head = count == 0 ? 0 : (head + 1) % n;
    history[static_cast<std::size_t>(head)] = x;
    if (count < n) ++count;
  }

  /// The state `delay` old (the oldest recorded one while the history is shorter than that).
  const QuadrotorState<Scalar>& delayed() const {
    const int n = static_cast<int>(history.size());
    const int back = count - 1;  // the oldest available, at most n - 1 behind
    return history[static_cast<std::size_t>((head - back + n) % n)];
  }

  Vec3<Scalar> noise(const Vec3<Scalar>& sigma) {
    Vec3<Scalar> v;
    for (int k = 0; k < 3; ++k) v[k] = sigma[k] > 0 ? sigma[k] * Scalar(rng()) : Scalar(0);
    return v;
  }

  /// Position and velocity as measured now (after push()).
  void measureTranslation(const SensorParams<Scalar>& p) {
    const QuadrotorState<Scalar>& x = delayed();
    measured.position = x.position + noise(p.position_noise);
    measured.velocity = x.velocity + noise(p.velocity_noise);
  }

  /// Euler angles and rates as measured now (after push()).
  void measureAttitude(const SensorParams<Scalar>& p) {
    const QuadrotorState<Scalar>& x = delayed();
    measured.euler = x.euler + noise(p.euler_noise);
    measured.euler_rate = x.euler_rate + noise(p.rate_noise);
  }
};

using SensorParamsd = SensorParams<double>;
using SensorParamsf = SensorParams<float>;

}  // namespace formation
