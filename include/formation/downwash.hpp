#pragma once
/// \file downwash.hpp
/// The downwash of one multirotor on the multirotors below it (docs/downwash.md: the model,
/// its sources and what their coefficients were fitted on).
///
/// Vehicle i, of realised collective thrust T_i [N], has four rotors of radius R, disk area
/// A = 4 pi R^2. Momentum theory gives the induced velocity at its rotors and, far below them,
/// the fully developed slipstream's speed:
///   v_i = sqrt(T_i / (2 rho A)),   slipstream 2 v_i, equivalent diameter d_w = sqrt(2 A / pi).
/// Below the rotor plane the wake is a self-similar turbulent round jet carrying the momentum
/// flux T_i (its speed at dz [m] below and r [m] off its axis, the axis vertical):
///   b(dz)   = b0 + S dz                                   (half-width: b0 at the rotor plane)
///   w_c(dz) = 2 v_i min(1, B S d_w / b(dz))               (centre line, = B sqrt(4 T/(pi rho)) / x)
///   w(dz,r) = w_c(dz) exp(-ln 2 r^2 / b(dz)^2)            (Gaussian: w = w_c / 2 at r = b)
/// where x = b / S = dz + b0 / S is the distance from the jet's virtual origin, B the jet's
/// centre-line decay constant and S its spreading rate. The wake is zero at and above the
/// rotor plane (dz <= 0), beyond `range` below it, and from r >= 3 b (where the Gaussian is
/// 1/512 of its centre value) outwards.
///
/// Vehicle j in the summed wake speed w_j = sum_i w_ij loses thrust: a rotor in an axial inflow
/// w at the power it hovers with loses dT / T = -w / (3 v) to first order (momentum theory:
/// P = T (w + v_i) held), so with thrust_loss kappa (1/3 by default)
///   dT_j = min(T_j, kappa w_j sqrt(2 rho A T_j))     (= kappa T_j w_j / v_j, v_j its own induced velocity)
/// and the force on j is -dT_j along its thrust axis (its attitude), world frame [N].
///
/// Model: DownwashParams (constant). DownwashField holds the n vehicles' inputs and outputs of
/// one evaluation, sized once; compute() allocates nothing. Every vehicle's force comes from
/// the inputs as they are when compute() is called (the states and realised thrusts at a
/// substep's start), so it does not depend on the order in which the vehicles are then advanced.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "formation/fields.hpp"
#include "formation/quadrotor.hpp"
#include "formation/spatial_grid.hpp"
#include "formation/types.hpp"

namespace formation {

/// The downwash model's parameters. Defaults: RotorS Hummingbird rotors (radius_rotor 0.1 m),
/// sea-level air, the round-jet constants of Hussein, Capp & George (1994) as given by Pope
/// (2000, sec. 5.2), the wake's half-width at the rotor plane equal to the Hummingbird's
/// arm plus rotor radius (0.17 + 0.1 m), momentum theory's thrust loss at constant power.
template <class Scalar> struct DownwashParams {
  Scalar rotor_radius = Scalar(0.1);   ///< R [m]: the disk area is 4 pi R^2
  Scalar air_density = Scalar(1.225);  ///< rho [kg/m^3]
  Scalar decay = Scalar(5.8);          ///< B: the jet's centre-line decay constant
  Scalar spread = Scalar(0.094);       ///< S: the half-width's growth per metre below the rotors
  Scalar wake_radius = Scalar(0.27);   ///< b0 [m]: the half-width at the rotor plane
  Scalar thrust_loss = Scalar(1) / 3;  ///< kappa: dT / T per (w / v) of the vehicle below
  Scalar range = Scalar(10);           ///< [m]: no wake further than this below the rotors

  static constexpr int rotors = 4;                    ///< rotors per vehicle
  static constexpr Scalar radial_cutoff = Scalar(3);  ///< the wake ends at this many half-widths

  /// A = 4 pi R^2 [m^2].
  Scalar diskArea() const { return Scalar(rotors) * Scalar(M_PI) * rotor_radius * rotor_radius; }

  /// Momentum theory's induced velocity at the rotors, sqrt(T / (2 rho A)) [m/s]; 0 when the
  /// thrust is not positive (or not finite).
  Scalar inducedVelocity(Scalar thrust) const {
    if (!(thrust > 0) || !std::isfinite(thrust)) return 0;
    return std::sqrt(thrust / (Scalar(2) * air_density * diskArea()));
  }

  /// The wake's half-width dz below the rotor plane, b0 + S dz [m].
  Scalar halfWidth(Scalar dz) const { return wake_radius + spread * dz; }

  /// B S d_w [m]: the centre-line speed is 2 v_i min(1, this / b).
  Scalar jetScale() const {
    return decay * spread * std::sqrt(Scalar(2) * diskArea() / Scalar(M_PI));
  }

  /// The centre-line speed dz > 0 below a vehicle of thrust T [m/s] (range not applied).
  Scalar centreSpeed(Scalar thrust, Scalar dz) const {
    return Scalar(2) * inducedVelocity(thrust) * std::min(Scalar(1), jetScale() / halfWidth(dz));
  }

  /// Whether a point dz below the rotor plane and r off the wake's axis is inside the wake.
  bool inWake(Scalar dz, Scalar r) const {
    return dz > 0 && dz <= range && r < radial_cutoff * halfWidth(dz);
  }

  /// The wake's speed dz below the rotor plane of a vehicle of thrust T, r off its axis [m/s];
  /// 0 outside the wake.
  Scalar wakeSpeed(Scalar thrust, Scalar dz, Scalar r) const {
    if (!inWake(dz, r)) return 0;
    const Scalar b = halfWidth(dz);
    return centreSpeed(thrust, dz) * std::exp(-Scalar(M_LN2) * (r * r) / (b * b));
  }

  /// The thrust [N] a vehicle of thrust T (> 0) loses in a wake of speed w: kappa w sqrt(2 rho A T),
  /// at most T; 0 when T is not positive.
  Scalar thrustLost(Scalar w, Scalar thrust) const {
    if (!(thrust > 0) || !std::isfinite(thrust) || !(w > 0)) return 0;
    return std::min(thrust,
                    thrust_loss * w * std::sqrt(Scalar(2) * air_density * diskArea() * thrust));
  }
};

namespace rules {
inline bool isRotorRadius(double v) { return v > 0 && v <= 10; }
inline bool isAirDensity(double v) { return v > 0 && v <= 100; }
inline bool isJetDecay(double v) { return v > 0 && v <= 100; }
inline bool isJetSpread(double v) { return v > 0 && v <= 10; }
inline bool isWakeRadius(double v) { return v > 0 && v <= 100; }
inline bool isThrustLoss(double v) { return v > 0 && v <= 1; }
inline bool isWakeRange(double v) { return v > 0 && v <= 1e6; }
inline constexpr NumberRule rotor_radius{"in (0, 10] m", &isRotorRadius, "a number in (0, 10] m"};
inline constexpr NumberRule air_density{"in (0, 100] kg/m^3", &isAirDensity,
                                        "a number in (0, 100] kg/m^3"};
inline constexpr NumberRule jet_decay{"in (0, 100]", &isJetDecay, "a number in (0, 100]"};
inline constexpr NumberRule jet_spread{"in (0, 10]", &isJetSpread, "a number in (0, 10]"};
inline constexpr NumberRule wake_radius{"in (0, 100] m", &isWakeRadius, "a number in (0, 100] m"};
inline constexpr NumberRule thrust_loss{"in (0, 1]", &isThrustLoss, "a number in (0, 1]"};
inline constexpr NumberRule wake_range{"in (0, 1e6] m", &isWakeRange, "a number in (0, 1e6] m"};
}  // namespace rules

/// `plant.downwash`: the keys of DownwashParams (fields.hpp). The scenario's wake_radius
/// defaults to vehicle.arm_length + rotor_radius.
template <class Scalar> constexpr auto fields(Tag<DownwashParams<Scalar>>) {
  using S = DownwashParams<Scalar>;
  return std::make_tuple(
      field("rotor_radius", &S::rotor_radius, rules::rotor_radius, "m",
            "R: the disk area is 4 pi R^2"),
      field("air_density", &S::air_density, rules::air_density, "kg/m^3", "rho"),
      field("decay", &S::decay, rules::jet_decay, "", "B: the jet's centre-line decay constant"),
      field("spread", &S::spread, rules::jet_spread, "",
            "S: the half-width's growth per metre below the rotors"),
      field("wake_radius", &S::wake_radius, rules::wake_radius, "m",
            "b0: the half-width at the rotor plane"),
      field("thrust_loss", &S::thrust_loss, rules::thrust_loss, "",
            "kappa: dT / T per (w / v) of the vehicle below"),
      field("range", &S::range, rules::wake_range, "m",
            "no wake further than this below the rotors"));
}

/// The field of n vehicles at one instant: set position, euler (ZYX, for the thrust axis),
/// thrust (the realised collective thrust [N]) and active (a vehicle that is not active
/// neither casts nor feels a wake), call compute(), read force [N, world] and speed [m/s, the
/// summed wake speed each vehicle sits in].
///
/// compute() takes, from `grid_from` vehicles on, only the vehicles whose wake can reach a
/// vehicle from a uniform grid (spatial_grid.hpp) over the casting vehicles instead of all pairs
/// (computeGrid(); computeAllPairs() is the all-pairs loop, kept callable): the same terms summed
/// in the same order, so the same bits. The wake of i reaches j only when dz in (0, range] and
/// r < radial_cutoff b(dz) <= reach = radial_cutoff max(b(0), b(range)). When the casting
/// vehicles span at most 3 ranges in height (a formation), the grid holds their positions
/// projected on the ground, scaled by reach: columns of about reach a side; j's candidates are
/// the vehicles within (17 / 16) reach of its vertical, of which those whose wake is at j.
/// Taller, it holds them scaled by reach across and range / 2 along z, where a point of the
/// wake's cylinder lies within sqrt(2) of the middle of its axis, range / 2 above j; the grid's
/// range there is sqrt(2) x 17 / 16. Either margin is far above the rounding of the scaled
/// coordinates (at most 2^28 cells x 2^-52), so the grid finds every vehicle the test below
/// accepts; the all-pairs test picks those whose wake is at j, sorted by index, and their terms
/// are summed in that order.
/// Nothing allocated per call; the storage is sized by resize().
template <class Scalar> struct DownwashField {
  std::vector<Vec3<Scalar>> position, euler;
  std::vector<Scalar> thrust;
  std::vector<char> active;
  std::vector<Vec3<Scalar>> force;
  std::vector<Scalar> speed;
  std::vector<Scalar> slipstream;  ///< 2 v_i per vehicle (work space)
  /// compute() searches the grid from this many vehicles on, all pairs below (where all pairs is
  /// the faster: bench/bench_downwash.cpp).
  std::size_t grid_from = 32;

  explicit DownwashField(std::size_t n = 0) { resize(n); }

  void resize(std::size_t n) {
    position.assign(n, Vec3<Scalar>::Zero());
    euler.assign(n, Vec3<Scalar>::Zero());
    thrust.assign(n, Scalar(0));
    active.assign(n, 1);
    force.assign(n, Vec3<Scalar>::Zero());
    speed.assign(n, Scalar(0));
    slipstream.assign(n, Scalar(0));
    grid_.reserve(n);
    scaled_.assign(n, Vec3<double>::Zero());
    caster_.assign(n, 0);
    candidates_.assign(n, 0);
  }

  std::size_t size() const { return position.size(); }

  /// Fills force and speed from the inputs (nothing allocated). The wake speeds of the vehicles
  /// above j are summed in index order. The grid from grid_from vehicles on, else all pairs:
  /// the same bits either way.
  void compute(const DownwashParams<Scalar>& p) {
    if (size() >= grid_from && computeGrid(p)) return;
    computeAllPairs(p);
  }

  /// compute() over all pairs: O(n^2).
  void computeAllPairs(const DownwashParams<Scalar>& p) {
    const std::size_t n = size();
    const Scalar scale = p.jetScale();
    castSlipstreams(p);
    for (std::size_t j = 0; j < n; ++j) {
      force[j].setZero();
      speed[j] = 0;
      if (!active[j] || !position[j].allFinite()) continue;
      Scalar w = 0;
      for (std::size_t i = 0; i < n; ++i) addWake(p, scale, i, j, w);
      finish(p, j, w);
    }
  }

  /// compute() with the grid over the casting vehicles: O(n) for a formation whose vehicles each
  /// have a bounded number within the wake's reach. False, and nothing computed, when the grid
  /// cannot hold them (a parameter that gives no finite reach, or a vehicle beyond 2^28 cells:
  /// the caller then calls computeAllPairs()).
  bool computeGrid(const DownwashParams<Scalar>& p) {
    const std::size_t n = size();
    const double range = static_cast<double>(p.range);
    const double reach = static_cast<double>(
        p.radial_cutoff * std::max(p.halfWidth(Scalar(0)), p.halfWidth(p.range)));
    if (!(range > 0 && reach > 0 && std::isfinite(range) && std::isfinite(reach))) return false;
    const double half = range / 2;
    const Scalar scale = p.jetScale();
    castSlipstreams(p);
    double z_lo = std::numeric_limits<double>::infinity(), z_hi = -z_lo;
    for (std::size_t i = 0; i < n; ++i)
      if (slipstream[i] > 0) {
        z_lo = std::min(z_lo, static_cast<double>(position[i].z()));
        z_hi = std::max(z_hi, static_cast<double>(position[i].z()));
      }
    const bool flat = !(z_hi - z_lo > 3 * range);  // a formation's height: columns
    columns_ = flat;
    std::size_t m = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!(slipstream[i] > 0)) continue;
      const Vec3<double> q = position[i].template cast<double>();
      scaled_[m] = Vec3<double>(q.x() / reach, q.y() / reach, flat ? 0.0 : q.z() / half);
      caster_[m++] = i;
    }
    if (!grid_.build(scaled_.data(), m, flat ? kColumnRange : kGridRange)) return false;
    for (std::size_t j = 0; j < n; ++j) {
      force[j].setZero();
      speed[j] = 0;
      if (!active[j] || !position[j].allFinite()) continue;
      const Vec3<double> q = position[j].template cast<double>();
      // j's vertical on the ground, or the middle of the wake's reach above j
      const Vec3<double> at(q.x() / reach, q.y() / reach, flat ? 0.0 : q.z() / half + 1);
      std::size_t c = 0;
      const bool in = grid_.forEachWithin(at, [&](std::size_t k) {
        Scalar dz, r;
        if (reaches(p, caster_[k], j, dz, r)) candidates_[c++] = k;  // the few whose wake is at j
      });
      Scalar w = 0;
      if (in) {
        std::sort(candidates_.begin(), candidates_.begin() + static_cast<std::ptrdiff_t>(c));
        for (std::size_t s = 0; s < c; ++s) addWake(p, scale, caster_[candidates_[s]], j, w);
      } else {  // j beyond the grid's cells: all of them (the same order)
        for (std::size_t i = 0; i < n; ++i) addWake(p, scale, i, j, w);
      }
      finish(p, j, w);
    }
    return true;
  }

  /// Whether the last computeGrid() searched columns (the casting vehicles at most 3 ranges
  /// high) rather than the wake's cylinders in 3-D.
  bool columns() const { return columns_; }

 private:
  /// The grid's range in the scaled coordinates: sqrt(2) x 17 / 16.
  static constexpr double kGridRange = 1.4142135623730951 * 17.0 / 16.0;
  /// The grid's range in the columns' coordinates: 17 / 16.
  static constexpr double kColumnRange = 17.0 / 16.0;

  void castSlipstreams(const DownwashParams<Scalar>& p) {
    for (std::size_t i = 0; i < size(); ++i) {
      const bool casts = active[i] && position[i].allFinite();
      slipstream[i] = casts ? Scalar(2) * p.inducedVelocity(thrust[i]) : Scalar(0);
    }
  }
  // Whether i's wake is at j: dz below i's rotors, r off its axis.
  bool reaches(const DownwashParams<Scalar>& p, std::size_t i, std::size_t j, Scalar& dz,
               Scalar& r) const {
    if (i == j || !(slipstream[i] > 0)) return false;
    dz = position[i].z() - position[j].z();
    const Scalar dx = position[i].x() - position[j].x(), dy = position[i].y() - position[j].y();
    r = std::sqrt(dx * dx + dy * dy);
    return p.inWake(dz, r);
  }
  // i's wake speed at j added to w (nothing when j is not in it).
  void addWake(const DownwashParams<Scalar>& p, Scalar scale, std::size_t i, std::size_t j,
               Scalar& w) const {
    Scalar dz = 0, r = 0;
    if (!reaches(p, i, j, dz, r)) return;
    const Scalar b = p.halfWidth(dz);
    w += slipstream[i] * std::min(Scalar(1), scale / b) *
         std::exp(-Scalar(M_LN2) * (r * r) / (b * b));
  }
  void finish(const DownwashParams<Scalar>& p, std::size_t j, Scalar w) {
    speed[j] = w;
    const Scalar lost = p.thrustLost(w, thrust[j]);
    if (lost > 0 && euler[j].allFinite()) force[j] = -lost * thrustDirection(euler[j]);
  }

  SpatialGrid<double> grid_;
  std::vector<Vec3<double>> scaled_;     // the casting vehicles in the grid's coordinates
  std::vector<std::size_t> caster_;      // grid point -> vehicle (increasing)
  std::vector<std::size_t> candidates_;  // one vehicle's grid points within the grid's range
  bool columns_ = false;
};

using DownwashParamsd = DownwashParams<double>;
using DownwashFieldd = DownwashField<double>;

}  // namespace formation
