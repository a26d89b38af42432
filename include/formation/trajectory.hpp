#pragma once
/// \file trajectory.hpp
/// Virtual-leader trajectories (INTERFACES.md `leader`): spiral, harmonic, waypoints, hover,
/// and a sampled path (series). Each gives the leader's position, velocity, acceleration, and
/// yaw with its first two derivatives, analytically. Evaluating a trajectory allocates nothing.

#include <algorithm>
#include <cmath>
#include <memory>
#include <variant>
#include <vector>

#include "formation/fields.hpp"
#include "formation/series.hpp"
#include "formation/types.hpp"

namespace formation {

/// The leader's pose and its derivatives at one instant (world frame, SI).
template <class Scalar> struct LeaderSample {
  Vec3<Scalar> position = Vec3<Scalar>::Zero();      ///< xi_L [m]
  Vec3<Scalar> velocity = Vec3<Scalar>::Zero();      ///< [m/s]
  Vec3<Scalar> acceleration = Vec3<Scalar>::Zero();  ///< [m/s^2]
  Scalar yaw = 0;                                    ///< psi_L [rad]
  Scalar yaw_rate = 0;                               ///< [rad/s]
  Scalar yaw_acceleration = 0;                       ///< [rad/s^2]
};

/// Scenario 1 of the paper (eq. 30): x = cx + r cos(w t + phase), y = cy + r sin(w t + phase),
/// z = cz + climb_rate t, psi = w t + phase + yaw_offset, w = 2 pi / period.
template <class Scalar> struct SpiralTrajectory {
  Vec3<Scalar> center = Vec3<Scalar>(0, 0, 5);  ///< [m]
  Scalar radius = 5;                            ///< [m]
  Scalar period = 20;                           ///< [s]
  Scalar climb_rate = Scalar(0.5);              ///< [m/s]
  Scalar phase = 0;                             ///< [rad]
  Scalar yaw_offset = 0;                        ///< [rad]

  LeaderSample<Scalar> operator()(Scalar t) const {
    const Scalar w = Scalar(2 * M_PI) / period;
    const Scalar a = w * t + phase, c = std::cos(a), s = std::sin(a);
    LeaderSample<Scalar> out;
    out.position = center + Vec3<Scalar>(radius * c, radius * s, climb_rate * t);
    out.velocity = Vec3<Scalar>(-radius * w * s, radius * w * c, climb_rate);
    out.acceleration = Vec3<Scalar>(-radius * w * w * c, -radius * w * w * s, 0);
    out.yaw = a + yaw_offset;
    out.yaw_rate = w;
    out.yaw_acceleration = 0;
    return out;
  }
};

/// `leader` (type: spiral): the keys of SpiralTrajectory (fields.hpp).
template <class Scalar> constexpr auto fields(Tag<SpiralTrajectory<Scalar>>) {
  using S = SpiralTrajectory<Scalar>;
  return std::make_tuple(
      field("center", &S::center, rules::finite, "m", "c: the spiral's axis at t = 0")
          .expecting("3 finite numbers")
          .requiredKey(),
      field("radius", &S::radius, rules::nonnegative, "m", "r").requiredKey(),
      field("period", &S::period, rules::positive, "s", "one turn: w = 2 pi / period")
          .requiredKey(),
      field("climb_rate", &S::climb_rate, rules::finite, "m/s", "z = cz + climb_rate t")
          .requiredKey(),
      field("phase", &S::phase, rules::finite, "rad", "the angle at t = 0"),
      field("yaw_offset", &S::yaw_offset, rules::finite, "rad", "psi = w t + phase + yaw_offset"));
}

/// One term `amplitude * sin(angular_frequency * t + phase)`.
template <class Scalar> struct HarmonicTerm {
  Scalar amplitude = 0;          ///< [m]
  Scalar angular_frequency = 0;  ///< [rad/s]
  Scalar phase = 0;              ///< [rad]
};

/// `leader.x[i]` (and y, z) of a harmonic leader: the keys of HarmonicTerm (fields.hpp).
template <class Scalar> constexpr auto fields(Tag<HarmonicTerm<Scalar>>) {
  using S = HarmonicTerm<Scalar>;
  return std::make_tuple(
      field("amplitude", &S::amplitude, rules::finite, "m", "A").requiredKey(),
      field("angular_frequency", &S::angular_frequency, rules::finite, "rad/s", "w").requiredKey(),
      field("phase", &S::phase, rules::finite, "rad", "A sin(w t + phase)"));
}

/// Yaw of the leader: the heading of the horizontal velocity, or a fixed angle.
template <class Scalar> struct YawMode {
  bool heading = true;  ///< psi = atan2(y_dot, x_dot) (wrapped to (-pi, pi])
  Scalar fixed = 0;     ///< [rad], when !heading
};

namespace detail {
/// psi = atan2(vy, vx) with its first two time derivatives from velocity, acceleration, jerk.
/// Below a horizontal speed of 1e-9 m/s the rate terms are zero.
template <class Scalar> void headingFromMotion(const Vec3<Scalar>& v, const Vec3<Scalar>& a,
                                               const Vec3<Scalar>& j, Scalar& psi, Scalar& psi_d,
                                               Scalar& psi_dd) {
  const Scalar q = v.x() * v.x() + v.y() * v.y();
  psi = std::atan2(v.y(), v.x());
  if (q < Scalar(1e-18)) {
    psi_d = psi_dd = 0;
    return;
  }
  const Scalar n = v.x() * a.y() - v.y() * a.x();      // numerator of psi_dot
  const Scalar n_dot = v.x() * j.y() - v.y() * j.x();  // d/dt of n
  const Scalar q_dot = 2 * (v.x() * a.x() + v.y() * a.y());
  psi_d = n / q;
  psi_dd = (n_dot * q - n * q_dot) / (q * q);
}
}  // namespace detail

/// Each axis is offset + a sum of sines; the authors' Scenario 2 inspection path is one
/// (docs/authors_code.md "Scenario 2"). Terms are set up once; evaluation does not allocate.
template <class Scalar> struct HarmonicTrajectory {
  Vec3<Scalar> offset = Vec3<Scalar>::Zero();  ///< [m]
  std::vector<HarmonicTerm<Scalar>> axis[3];   ///< terms of x, y, z
  YawMode<Scalar> yaw;

  /// Value and first three derivatives of one axis.
  void axisDerivatives(int k, Scalar t, Scalar d[4]) const {
    d[0] = offset[k];
    d[1] = d[2] = d[3] = 0;
    for (const auto& term : axis[k]) {
      const Scalar w = term.angular_frequency, arg = w * t + term.phase;
      const Scalar s = std::sin(arg), c = std::cos(arg), A = term.amplitude;
      d[0] += A * s;
      d[1] += A * w * c;
      d[2] -= A * w * w * s;
      d[3] -= A * w * w * w * c;
    }
  }

  LeaderSample<Scalar> operator()(Scalar t) const {
    LeaderSample<Scalar> out;
    Vec3<Scalar> jerk;
    for (int k = 0; k < 3; ++k) {
      Scalar d[4];
      axisDerivatives(k, t, d);
      out.position[k] = d[0];
      out.velocity[k] = d[1];
      out.acceleration[k] = d[2];
      jerk[k] = d[3];
    }
    if (yaw.heading) {
      detail::headingFromMotion(out.velocity, out.acceleration, jerk, out.yaw, out.yaw_rate,
                                out.yaw_acceleration);
    } else {
      out.yaw = yaw.fixed;
    }
    return out;
  }

  /// The authors' Scenario 2 inspection path, in their frame (docs/authors_code.md "Scenario 2"):
  /// x = 10 sin(t/20) + 2 cos(t/40), y = 15 cos(t/15) - 5 sin(t/5) - 15,
  /// z = 0.5 sin(t/2) - sin(t/2)^2 + 2 = 0.5 sin(t/2) + 0.5 cos(t) + 1.5, yaw = heading.
  static HarmonicTrajectory inspectionPath() {
    const Scalar half_pi = Scalar(M_PI / 2);
    HarmonicTrajectory h;
    h.offset = Vec3<Scalar>(0, -15, Scalar(1.5));
    h.axis[0] = {{10, Scalar(1) / 20, 0}, {2, Scalar(1) / 40, half_pi}};
    h.axis[1] = {{15, Scalar(1) / 15, half_pi}, {-5, Scalar(1) / 5, 0}};
    h.axis[2] = {{Scalar(0.5), Scalar(0.5), 0}, {Scalar(0.5), 1, half_pi}};
    return h;
  }
};

/// `leader` (type: harmonic): the keys of HarmonicTrajectory (fields.hpp). The axes' lists of
/// terms (each term HarmonicTerm's table) and the yaw (heading or a number) are read, written
/// and checked by hand beside the table.
template <class Scalar> constexpr auto fields(Tag<HarmonicTrajectory<Scalar>>) {
  using S = HarmonicTrajectory<Scalar>;
  return std::make_tuple(
      field("offset", &S::offset, rules::finite, "m", "each axis is offset + its terms")
          .expecting("3 finite numbers")
          .requiredKey(),
      field("x", &S::axis, "", "the terms of x").expecting("a list of terms").byHand(),
      field("y", &S::axis, "", "the terms of y").expecting("a list of terms").byHand(),
      field("z", &S::axis, "", "the terms of z").expecting("a list of terms").byHand(),
      field("yaw", &S::yaw, "rad", "heading: of the horizontal velocity; a number: that angle")
          .expecting("heading or a number")
          .byHand());
}

/// Piecewise path through points. Each leg moves from one point to the next along the straight
/// line with the minimum-jerk profile s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5, so the leader
/// starts and ends each leg at rest: position, velocity and acceleration are continuous
/// everywhere; the leg's peak speed is `speed`. With heading yaw the leader turns in place at
/// a point (same profile, peak yaw rate `turn_rate`) to face the next leg; a vertical leg keeps
/// the previous heading. Before t = 0 it holds the first point, after the end the last one.
template <class Scalar> struct WaypointTrajectory {
  struct Phase {
    Scalar t0 = 0, duration = 0;
    Vec3<Scalar> from = Vec3<Scalar>::Zero(), to = Vec3<Scalar>::Zero();
    Scalar yaw_from = 0, yaw_to = 0;
  };
  std::vector<Phase> phases;  ///< built by make()
  Vec3<Scalar> last_point = Vec3<Scalar>::Zero();
  Scalar last_yaw = 0;
  /// arrivals[k]: the time the leader reaches points[k] [s], from the same sums as the phases'
  /// start times (arrivals[0] = 0; a turn at a point comes after its arrival). At that time
  /// operator() gives points[k] exactly.
  std::vector<Scalar> arrivals;

  /// Builds the phases. Requires at least 2 points, speed > 0, turn_rate > 0.
  static WaypointTrajectory make(const std::vector<Vec3<Scalar>>& points, Scalar speed,
                                 YawMode<Scalar> yaw, Scalar turn_rate = 1) {
    WaypointTrajectory w;
    // Heading of each leg (unwrapped so that each turn is the short way round).
    std::vector<Scalar> heading(points.size() > 1 ? points.size() - 1 : 0, yaw.fixed);
    if (yaw.heading) {
      Scalar prev = 0;
      bool have = false;
      for (std::size_t i = 0; i + 1 < points.size(); ++i) {
        const Vec3<Scalar> d = points[i + 1] - points[i];
        if (std::hypot(d.x(), d.y()) > Scalar(1e-9)) {
          const Scalar h = std::atan2(d.y(), d.x());
          heading[i] = have ? prev + wrapAngle(h - prev) : h;
          if (!have) {
            for (std::size_t k = 0; k < i; ++k)
              heading[k] = heading[i];  // vertical legs before the first
            have = true;
          }
        } else {
          heading[i] = prev;
        }
        prev = heading[i];
      }
    }
    Scalar t = 0;
    if (!points.empty()) w.arrivals.push_back(t);
    for (std::size_t i = 0; i + 1 < points.size(); ++i) {
      if (i > 0 && std::abs(heading[i] - heading[i - 1]) > Scalar(1e-12)) {
        Phase turn;
        turn.t0 = t;
        turn.duration = Scalar(1.875) * std::abs(heading[i] - heading[i - 1]) / turn_rate;
        turn.from = turn.to = points[i];
        turn.yaw_from = heading[i - 1];
        turn.yaw_to = heading[i];
        w.phases.push_back(turn);
        t += turn.duration;
      }
      const Scalar length = (points[i + 1] - points[i]).norm();
      if (length > 0) {
        Phase leg;
        leg.t0 = t;
        leg.duration = Scalar(1.875) * length / speed;  // peak of s'(tau) is 1.875
        leg.from = points[i];
        leg.to = points[i + 1];
        leg.yaw_from = leg.yaw_to = heading[i];
        w.phases.push_back(leg);
        t += leg.duration;
      }
      w.arrivals.push_back(t);
    }
    w.last_point = points.empty() ? Vec3<Scalar>::Zero() : points.back();
    w.last_yaw = heading.empty() ? yaw.fixed : heading.back();
    if (w.phases.empty()) {  // all points equal: hover there
      Phase hold;
      hold.from = hold.to = w.last_point;
      hold.yaw_from = hold.yaw_to = w.last_yaw;
      w.phases.push_back(hold);
    }
    return w;
  }

  /// Total time of the path [s]; after it the leader holds the last point.
  Scalar endTime() const { return phases.back().t0 + phases.back().duration; }

  /// The time the leader reaches points[k] [s] (k < the number of points).
  Scalar arrivalTime(std::size_t k) const { return arrivals[k]; }

  LeaderSample<Scalar> operator()(Scalar t) const {
    LeaderSample<Scalar> out;
    if (t <= phases.front().t0) {
      out.position = phases.front().from;
      out.yaw = phases.front().yaw_from;
      return out;
    }
    if (t >= endTime()) {
      out.position = last_point;
      out.yaw = last_yaw;
      return out;
    }
    // Last phase with t0 <= t.
    auto it = std::upper_bound(phases.begin(), phases.end(), t,
                               [](Scalar value, const Phase& p) { return value < p.t0; });
    const Phase& p = *(it - 1);
    const Scalar T = p.duration;
    const Scalar tau = std::clamp((t - p.t0) / T, Scalar(0), Scalar(1));
    const Scalar tau2 = tau * tau, tau3 = tau2 * tau;
    const Scalar s = tau3 * (10 - 15 * tau + 6 * tau2);
    const Scalar ds = 30 * tau2 * (1 - 2 * tau + tau2) / T;
    const Scalar dds = 60 * tau * (1 - 3 * tau + 2 * tau2) / (T * T);
    const Vec3<Scalar> d = p.to - p.from;
    out.position = p.from + s * d;
    out.velocity = ds * d;
    out.acceleration = dds * d;
    const Scalar dy = p.yaw_to - p.yaw_from;
    out.yaw = p.yaw_from + s * dy;
    out.yaw_rate = ds * dy;
    out.yaw_acceleration = dds * dy;
    return out;
  }
};

/// A fixed pose.
template <class Scalar> struct HoverTrajectory {
  Vec3<Scalar> position = Vec3<Scalar>::Zero();
  Scalar yaw = 0;
  LeaderSample<Scalar> operator()(Scalar) const {
    LeaderSample<Scalar> out;
    out.position = position;
    out.yaw = yaw;
    return out;
  }
};

/// `leader` (type: hover): the keys of HoverTrajectory (fields.hpp).
template <class Scalar> constexpr auto fields(Tag<HoverTrajectory<Scalar>>) {
  using S = HoverTrajectory<Scalar>;
  return std::make_tuple(field("position", &S::position, rules::finite, "m", "the fixed position")
                             .expecting("3 finite numbers")
                             .requiredKey(),
                         field("yaw", &S::yaw, rules::finite, "rad", "the fixed yaw"));
}

/// A sampled path (a logged reference, a planner's output): the C2 not-a-knot cubic spline
/// through samples of x, y, z and, when given, yaw (series.hpp, CubicSpline with 3 or 4
/// coordinates); velocity and acceleration (and the yaw's rate and acceleration) are the
/// spline's derivatives. Before the first sample the leader holds the first one, after the
/// last the last one, at rest. Without a yaw coordinate, `yaw` gives it: a fixed angle or the
/// heading of the horizontal velocity. The spline is shared (copying the trajectory copies
/// no samples).
template <class Scalar> struct SeriesTrajectory {
  std::shared_ptr<const CubicSpline<Scalar>> spline;  ///< x, y, z[, yaw]
  YawMode<Scalar> yaw{false, 0};                      ///< when the spline has no yaw coordinate

  LeaderSample<Scalar> operator()(Scalar t) const {
    LeaderSample<Scalar> out;
    if (!spline) return out;
    Vec3<Scalar> jerk;
    for (int k = 0; k < 3; ++k) {
      Scalar d[4];
      spline->evaluate(k, t, d);
      out.position[k] = d[0];
      out.velocity[k] = d[1];
      out.acceleration[k] = d[2];
      jerk[k] = d[3];
    }
    if (spline->dims >= 4) {
      Scalar d[4];
      spline->evaluate(3, t, d);
      out.yaw = d[0];
      out.yaw_rate = d[1];
      out.yaw_acceleration = d[2];
    } else if (yaw.heading) {
      detail::headingFromMotion(out.velocity, out.acceleration, jerk, out.yaw, out.yaw_rate,
                                out.yaw_acceleration);
    } else {
      out.yaw = yaw.fixed;
    }
    return out;
  }
};

/// Any of the leader trajectories.
template <class Scalar> using LeaderTrajectory =
    std::variant<SpiralTrajectory<Scalar>, HarmonicTrajectory<Scalar>, WaypointTrajectory<Scalar>,
                 HoverTrajectory<Scalar>, SeriesTrajectory<Scalar>>;

template <class Scalar>
LeaderSample<Scalar> evaluate(const LeaderTrajectory<Scalar>& leader, Scalar t) {
  return std::visit([t](const auto& traj) { return traj(t); }, leader);
}

}  // namespace formation
