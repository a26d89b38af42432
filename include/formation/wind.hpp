#pragma once
/// \file wind.hpp
/// Wind disturbance models: a force [N] in the world frame as a function of time, the sum of
/// components (INTERFACES.md `wind`). Shapes after the standard gust models the paper cites
/// (rectangle, full/half-wavelength "1-cosine") plus steps and sinusoids.
///
/// A component is a force [N] (`kind: force`, the default) or an air velocity [m/s]
/// (`kind: velocity`): then the force on the vehicle is the drag of the relative air speed,
/// drag * (v_air - v) (plant.drag, quadrotor.hpp). `dryden` components are always air
/// velocity; their stateful gusts live with each UAV (dryden.hpp), so here they evaluate to 0.
/// A component may also be an acceleration [m/s^2] (`kind: acceleration`): the force is then
/// its value times `mass` (the true vehicle's, set by whoever builds the wind).
///
/// `series` components replay samples (series.hpp), e.g. a measured aerodynamic force; the
/// samples are shared (std::shared_ptr<const Series3>), so copying a component copies no data.
/// A component may act on some UAVs only (`uavs`, Wind::forUav).

#include <cmath>
#include <cstddef>
#include <memory>
#include <vector>

#include "formation/dryden.hpp"
#include "formation/series.hpp"
#include "formation/types.hpp"

namespace formation {

enum class WindType { constant, step, rectangle, one_minus_cosine, sine, dryden, series };
enum class WindKind { force, velocity, acceleration };
enum class GustWavelength { full, half };

/// One wind component. Which fields matter depends on `type`:
/// - constant:          A for all t
/// - step:              A for t >= start, 0 before
/// - rectangle:         A on [start, start + duration), 0 elsewhere
/// - one_minus_cosine:  tau = t - start; full: A/2 (1 - cos(2 pi tau / duration)) on [0, duration], 0 elsewhere;
///                                        half: A/2 (1 - cos(pi tau / duration)) on [0, duration], A after
/// - sine:              A sin(angular_frequency t + phase)
/// - dryden:            turbulence (`dryden`), zero here (see the file comment)
/// - series:            scale * samples(t - time_offset), read with `interpolation` between the
///                      samples and `outside` beyond them (series.hpp): the sample at the series'
///                      time tau acts at t = tau + time_offset
template <class Scalar> struct WindComponent {
  WindType type = WindType::constant;
  Vec3<Scalar> amplitude = Vec3<Scalar>::Zero();  ///< A [N]
  Scalar start = 0;                               ///< [s]
  Scalar duration = 0;                            ///< [s], rectangle and 1-cosine
  GustWavelength wavelength = GustWavelength::full;
  Scalar angular_frequency = 0;  ///< [rad/s], sine
  Scalar phase = 0;              ///< [rad], sine
  WindKind kind =
      WindKind::force;  ///< force [N], air velocity [m/s] or acceleration [m/s^2] (A's unit)
  DrydenParams<Scalar> dryden;  ///< dryden
  std::shared_ptr<const Series3<Scalar>>
      series;              ///< series: the samples (shared, never copied); null = 0
  Scalar scale = 1;        ///< series: multiplies the samples
  Scalar time_offset = 0;  ///< [s] series: the samples' time axis is shifted by it
  SeriesInterpolation interpolation = SeriesInterpolation::linear;  ///< series
  SeriesOutside outside = SeriesOutside::hold;                      ///< series
  Scalar mass = 0;  ///< [kg] kind acceleration: the force is the value times this mass
  std::vector<std::size_t>
      uavs;  ///< the UAVs (0-based) it acts on; empty: every UAV (Wind::forUav)

  /// Whether it acts on UAV `i` (0-based).
  bool actsOn(std::size_t i) const {
    if (uavs.empty()) return true;
    for (const std::size_t u : uavs)
      if (u == i) return true;
    return false;
  }

  /// The component's force at time t [N].
  Vec3<Scalar> operator()(Scalar t) const {
    switch (type) {
      case WindType::constant:
        return amplitude;
      case WindType::step:
        return t >= start ? amplitude : Vec3<Scalar>::Zero();
      case WindType::rectangle:
        return (t >= start && t < start + duration) ? amplitude : Vec3<Scalar>::Zero();
      case WindType::one_minus_cosine: {
        const Scalar tau = t - start;
        if (tau < 0) return Vec3<Scalar>::Zero();
        if (tau > duration)
          return wavelength == GustWavelength::half ? amplitude : Vec3<Scalar>::Zero();
        const Scalar k = wavelength == GustWavelength::full ? Scalar(2 * M_PI) : Scalar(M_PI);
        return amplitude * (Scalar(0.5) * (Scalar(1) - std::cos(k * tau / duration)));
      }
      case WindType::sine:
        return amplitude * std::sin(angular_frequency * t + phase);
      case WindType::dryden:
        return Vec3<Scalar>::Zero();
      case WindType::series:
        return series ? Vec3<Scalar>((*series)(t - time_offset, interpolation, outside) * scale)
                      : Vec3<Scalar>::Zero();
    }
    return Vec3<Scalar>::Zero();
  }
};

/// A sum of wind components. Built once; evaluating it allocates nothing.
template <class Scalar> struct Wind {
  std::vector<WindComponent<Scalar>> components;

  /// The force components' sum at t [N], acceleration components times their mass included
  /// (air-velocity components are left out).
  Vec3<Scalar> operator()(Scalar t) const {
    Vec3<Scalar> f = Vec3<Scalar>::Zero();
    for (const auto& c : components) {
      if (c.kind == WindKind::force)
        f += c(t);
      else if (c.kind == WindKind::acceleration)
        f += c(t) * c.mass;
    }
    return f;
  }

  /// The air-velocity components' sum at t [m/s], Dryden turbulence excluded (it is per UAV).
  Vec3<Scalar> airVelocity(Scalar t) const {
    Vec3<Scalar> v = Vec3<Scalar>::Zero();
    for (const auto& c : components)
      if (c.kind == WindKind::velocity) v += c(t);
    return v;
  }

  /// The air-velocity components (Dryden included) alone.
  Wind airPart() const {
    Wind w;
    for (const auto& c : components)
      if (c.kind == WindKind::velocity) w.components.push_back(c);
    return w;
  }

  /// The components that act on UAV `i` (0-based), in their order (all when none names UAVs).
  Wind forUav(std::size_t i) const {
    Wind w;
    for (const auto& c : components)
      if (c.actsOn(i)) w.components.push_back(c);
    return w;
  }

  int drydenCount() const {
    int n = 0;
    for (const auto& c : components) n += c.type == WindType::dryden;
    return n;
  }

  /// Multiplies every component's amplitude (a Dryden component's sigma, a series' scale) by k.
  void scale(Scalar k) {
    for (auto& c : components) {
      c.amplitude *= k;
      c.dryden.sigma *= k;
      c.scale *= k;
    }
  }
};

/// No wind: a callable that always returns zero.
template <class Scalar> struct NoWind {
  Vec3<Scalar> operator()(Scalar) const { return Vec3<Scalar>::Zero(); }
};

using Windd = Wind<double>;

using Windf = Wind<float>;

}  // namespace formation
