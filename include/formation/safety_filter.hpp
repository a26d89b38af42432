#pragma once
/// \file safety_filter.hpp
/// A safety filter on a vehicle's commanded acceleration: the command U closest to the nominal
/// U_nom that keeps the vehicle's centre at least `min_separation` from every neighbour's centre
/// and its sphere (radius `vehicle_radius`) at least `obstacle_margin` from every axis-aligned
/// box, within the acceleration box |U_i| <= max_acceleration. One small QP (qp_dense.hpp) per
/// call; nothing allocates.
///
/// ## The vehicle model and the barriers
/// The filter sees the vehicle as a double integrator, p'' = U (world frame, U the translational
/// acceleration the position law commands, gravity excluded). A safe set is {h >= 0} for a
/// barrier h of the position; h has relative degree 2 in U, so the filter uses the high-order
/// control barrier function of Xiao & Belta ("Control barrier functions for systems with high
/// relative degree", IEEE CDC 2019), the exponential CBF form of Ames et al. ("Control Barrier
/// Functions: Theory and Applications", ECC 2019, Sec. III-B): with psi_1 = h' + alpha_1 h, the
/// condition psi_1' + alpha_2 psi_1 >= 0, i.e.
///
///     h'' + (alpha_1 + alpha_2) h' + alpha_1 alpha_2 h >= 0,            alpha_1, alpha_2 > 0.
///
/// It keeps h >= 0 for all time when it holds at every instant and h(0) >= 0, psi_1(0) >= 0
/// (Xiao & Belta, Theorem 1); the condition is linear in U, one row a' U <= b of the QP.
///
/// **Neighbour j** (positions p_i, p_j, velocities v_i, v_j; p = p_i - p_j, v = v_i - v_j;
/// d = min_separation): the pairwise barrier of Wang, Ames & Egerstedt ("Safety barrier
/// certificates for collisions-free multirobot systems", IEEE T-RO 33(3), 2017) in its squared
/// form, h = |p|^2 - d^2, h' = 2 p'v, h'' = 2 |v|^2 + 2 p'(U - a_j), which gives the row
///
///     a = -2 p,   b = 2 |v|^2 - 2 p' a_j + (alpha_1 + alpha_2) 2 p'v + alpha_1 alpha_2 h.
///
/// a_j is the neighbour's acceleration as the caller gives it (`SafetyAgent::acceleration`):
/// its last commanded value if known, zero otherwise (the default). By default each vehicle takes
/// the whole responsibility for the pair (`responsibility` = 1): safe against a neighbour that
/// does not run the filter and does not accelerate. When both run it with a_j = 0, each may
/// spend the whole margin, and the pair's h'' only satisfies the condition with the margin
/// counted twice: with `responsibility` = r the row's b (without its a_j term) is scaled by r,
/// and r = 1/2 on both (Wang et al.'s split) makes the two rows add up to the barrier's exact
/// condition, whatever each vehicle's command:
///
///     a = -2 p,   b = r (2 |v|^2 + (alpha_1 + alpha_2) 2 p'v + alpha_1 alpha_2 h) - 2 p' a_j.
///
/// **Box B** (axis-aligned, [min, max]; R = vehicle_radius + obstacle_margin): with c the point of
/// B closest to the centre p (c = clamp(p, min, max)) and n = p - c, the barrier h = |n|^2 - R^2
/// (the squared distance to a convex set: continuously differentiable). Its derivatives:
/// h' = 2 n'v (c moves only along the box's faces, orthogonally to n), and, while the set C of
/// the axes on which p lies outside B's slab does not change, h'' = 2 sum_{i in C} v_i^2 + 2 n'U
/// (on the axes outside C, n_i = 0 and c_i follows p_i). The row:
///
///     a = -2 n,   b = 2 sum_{i in C} v_i^2 + (alpha_1 + alpha_2) 2 n'v + alpha_1 alpha_2 h.
///
/// A centre inside a box (n = 0) makes no row: the call reports it in `SafetyResult::inside`
/// and as infeasible.
///
/// Only neighbours with |p| <= horizon and boxes with |n| <= horizon make a row. The guarantee
/// needs psi_1 = h' + alpha_1 h >= 0 when a row appears: at the horizon H, a closing speed s
/// (h' = -2 H s) is allowed up to alpha_1 (H^2 - d^2) / (2 H) (5.76 m/s for the defaults, H = 3 m,
/// d = 0.6 m, alpha_1 = 4/s); a faster encounter enters the horizon already unsafe for the barrier.
/// The acceleration box is not part of the barrier's condition either: a vehicle that needs more
/// braking than max_acceleration gets the least-violating command (below) and the call counts as
/// infeasible. When more rows
/// are due than the workspace holds (SafetyData's MaxConstraints), the first ones (neighbours in
/// the order given, then boxes) are kept and the others counted in `SafetyResult::dropped`.
///
/// ## The QP and the infeasible rule
///     minimize |U - U_nom|^2  subject to the rows above and -max_acceleration <= U_i <= max_acceleration,
/// solved by DenseQp (the Goldfarb-Idnani dual method, exact up to round-off). When no U in the
/// acceleration box satisfies every row, U is DenseQp's least-violating command: the smallest
/// common violation t* of the unit-scaled rows over the box, then the U closest to U_nom among
/// those violating no row by more than t* (qp_dense.hpp); the call is counted as infeasible.
///
/// ## Tie-break for symmetric encounters
/// In a head-on encounter U_nom is anti-parallel to the pairwise row's normal, the projection has
/// no lateral component, and two (or more, symmetrically placed) vehicles brake to a standstill
/// facing each other: a deadlock. With `tie_break_angle` = theta != 0, each pairwise row's normal
/// a is rotated by theta about the vertical axis (z) before it enters the QP, a_rot = Rz(theta) a,
/// and b is lowered to b_rot = b - |a_rot - a| sqrt(2) max_acceleration, so that
/// a_rot' U <= b_rot implies a' U <= b for every U of the acceleration box ((a_rot - a) is
/// horizontal and |U_h| <= sqrt(2) max_acceleration): the barrier's condition still holds, at the
/// price of a slightly larger standstill distance. The rotation has the same sense for every
/// vehicle, so the two rows of a pair stay opposite (Rz(theta)(-a) = -Rz(theta) a): each
/// vehicle is pushed to its own side (theta > 0: counter-clockwise seen from above, so each
/// vehicle steers to its right) and the pair passes; the rule depends on nothing but the
/// geometry, so it is deterministic and the same on every vehicle. theta = 0 (the default)
/// leaves the rows unrotated; small angles (a few degrees: the tests use 0.05 rad) suffice.
/// Boxes are not rotated.
///
/// ## Memory
/// SafetyData holds the QP's fixed-size workspace; neighbours and boxes are passed as
/// ConstSpan views (pointer and size) of the caller's arrays. Nothing allocates.

#include <array>
#include <cmath>
#include <cstddef>

#include "formation/clearance.hpp"
#include "formation/fields.hpp"
#include "formation/qp_dense.hpp"
#include "formation/types.hpp"

namespace formation {

/// A read-only view of `size` consecutive objects (the caller's array); no ownership.
template <class T> struct ConstSpan {
  const T* data = nullptr;
  int size = 0;
  ConstSpan() = default;
  ConstSpan(const T* d, int n) : data(d), size(n) {}
  template <std::size_t N> ConstSpan(const std::array<T, N>& a) : data(a.data()), size(int(N)) {}
  template <std::size_t N> ConstSpan(const T (&a)[N]) : data(a), size(int(N)) {}
  const T& operator[](int i) const { return data[i]; }
};

/// The filter's parameters (SI units). Check them with `safetyModelError`.
template <class Scalar> struct SafetyModel {
  Scalar min_separation = Scalar(0.6);   ///< m between vehicle centres (>= 2 vehicle_radius)
  Scalar obstacle_margin = Scalar(0.2);  ///< m between the vehicle's sphere and a box (> 0)
  std::array<Scalar, 2> alpha{{Scalar(4), Scalar(4)}};  ///< alpha_1, alpha_2 (1/s, > 0)
  Scalar max_acceleration = Scalar(8);                  ///< m/s^2 per axis (> 0)
  Scalar horizon = Scalar(3);  ///< m: nearer neighbours and boxes make a row (> min_separation)
  Scalar vehicle_radius = Scalar(0.15);  ///< m, the vehicle's bounding sphere (> 0)
  Scalar tie_break_angle = Scalar(0);    ///< rad, rotation of the pairwise rows about z; |.| < pi/4
  /// The share of each pairwise condition this vehicle takes, in (0, 1]: 1 (the default) the
  /// whole of it (a neighbour that does not run the filter), 0.5 when every vehicle runs it
  /// (Wang, Ames & Egerstedt's split: the two rows of a pair then add up to the barrier's condition).
  Scalar responsibility = Scalar(1);
};

namespace rules {
inline bool isTieBreakAngle(double v) {
  return std::isfinite(v) && std::abs(v) < 0.7853981633974483;
}
inline bool isShare(double v) { return std::isfinite(v) && v > 0 && v <= 1; }
inline constexpr NumberRule tie_break_angle{"in (-pi/4, pi/4) rad", &isTieBreakAngle,
                                            "a number in (-pi/4, pi/4) rad"};
inline constexpr NumberRule share{"in (0, 1]", &isShare,
                                  "a number in (0, 1]"};  ///< safety.filter.responsibility
}  // namespace rules

/// The scenario keys of SafetyModel (`safety.filter`, fields.hpp). Not in the table:
/// `vehicle_radius` (the scenario's vehicle.radius), `alpha` (a pair, [alpha_1, alpha_2], read
/// and written beside the table, each > 0), and the rules that tie keys together
/// (min_separation >= 2 vehicle_radius, horizon > min_separation), written by hand.
template <class Scalar> constexpr auto fields(Tag<SafetyModel<Scalar>>) {
  using S = SafetyModel<Scalar>;
  return std::make_tuple(
      field("min_separation", &S::min_separation, rules::positive, "m",
            "between vehicle centres, at least 2 vehicle.radius"),
      field("obstacle_margin", &S::obstacle_margin, rules::positive, "m",
            "between the vehicle's sphere and a box"),
      field("max_acceleration", &S::max_acceleration, rules::positive, "m/s^2",
            "per axis, the box the corrected command stays in"),
      field("horizon", &S::horizon, rules::positive, "m",
            "nearer neighbours and boxes make a constraint; above min_separation"),
      field("tie_break_angle", &S::tie_break_angle, rules::tie_break_angle, "rad",
            "rotation of the pairwise constraints about z (the deadlock tie-break)"),
      field("responsibility", &S::responsibility, rules::share, "",
            "the share of each pair's condition a vehicle takes"));
}

/// nullptr if the model is valid, else the name of the first invalid parameter.
template <class Scalar> const char* safetyModelError(const SafetyModel<Scalar>& m) {
  auto positive = [](Scalar v) { return std::isfinite(v) && v > 0; };
  if (!positive(m.vehicle_radius)) return "vehicle_radius";
  if (!positive(m.min_separation) || m.min_separation < Scalar(2) * m.vehicle_radius)
    return "min_separation";
  if (!positive(m.obstacle_margin)) return "obstacle_margin";
  if (!positive(m.alpha[0]) || !positive(m.alpha[1])) return "alpha";
  if (!positive(m.max_acceleration)) return "max_acceleration";
  if (!std::isfinite(m.horizon) || !(m.horizon > m.min_separation)) return "horizon";
  if (!std::isfinite(m.tie_break_angle) ||
      !(std::abs(m.tie_break_angle) < Scalar(0.7853981633974483)))
    return "tie_break_angle";
  if (!(m.responsibility > 0 && m.responsibility <= 1)) return "responsibility";
  return nullptr;
}

/// A vehicle as the filter sees it: position and velocity (world frame); `acceleration` is used
/// for neighbours only (their last commanded acceleration if known, else zero).
template <class Scalar> struct SafetyAgent {
  Vec3<Scalar> position = Vec3<Scalar>::Zero();
  Vec3<Scalar> velocity = Vec3<Scalar>::Zero();
  Vec3<Scalar> acceleration = Vec3<Scalar>::Zero();
};

/// The outcome of one call.
template <class Scalar> struct SafetyResult {
  Vec3<Scalar> U = Vec3<Scalar>::Zero();  ///< the corrected command
  bool active = false;                    ///< U differs from U_nom
  bool infeasible =
      false;  ///< no U satisfied every row (least-violating U), a centre inside a box, or the QP failed
  int constraints = 0;  ///< rows in the QP (neighbours and boxes within the horizon)
  int dropped = 0;      ///< rows due but beyond the workspace's capacity
  int inside = 0;       ///< boxes containing the vehicle's centre
  DenseQpStatus status = DenseQpStatus::solved;  ///< the QP's status
};

/// The filter's workspace and counters (one per vehicle). MaxConstraints: rows per call.
template <class Scalar, int MaxConstraints = 32> struct SafetyData {
  DenseQp<Scalar, MaxConstraints> qp;
  long calls = 0;             ///< calls of safetyFilter
  long active_calls = 0;      ///< calls with U != U_nom
  long infeasible_calls = 0;  ///< calls with SafetyResult::infeasible
  long dropped_rows = 0;      ///< rows dropped for capacity, over all calls
  Scalar max_correction = 0;  ///< largest |U - U_nom| seen
};

/// The pairwise row (see the file comment) of `self` against neighbour `other`, the normal
/// rotated by the model's tie-break angle. Returns false when the neighbour is beyond the horizon.
template <class Scalar>
bool neighbourRow(const SafetyModel<Scalar>& m, const SafetyAgent<Scalar>& self,
                  const SafetyAgent<Scalar>& other, Vec3<Scalar>& a, Scalar& b) {
  const Vec3<Scalar> p = self.position - other.position;
  const Vec3<Scalar> v = self.velocity - other.velocity;
  const Scalar dist2 = p.squaredNorm();
  if (dist2 > m.horizon * m.horizon) return false;
  const Scalar h = dist2 - m.min_separation * m.min_separation;
  const Scalar hdot = Scalar(2) * p.dot(v);
  b = Scalar(2) * v.squaredNorm() + (m.alpha[0] + m.alpha[1]) * hdot + m.alpha[0] * m.alpha[1] * h;
  if (m.responsibility != 1) b *= m.responsibility;
  b -= Scalar(2) * p.dot(other.acceleration);
  a = -(Scalar(2) * p);
  if (m.tie_break_angle != 0) {
    const Scalar c = std::cos(m.tie_break_angle), s = std::sin(m.tie_break_angle);
    const Scalar x = a.x(), y = a.y();
    a.x() = c * x - s * y;
    a.y() = s * x + c * y;
    // (a - a_rot) is horizontal and |U_h| <= sqrt(2) max_acceleration in the box: this margin
    // makes a_rot' U <= b imply a' U <= b for every U of the acceleration box.
    const Scalar dx = a.x() - x, dy = a.y() - y;
    b -= std::sqrt(dx * dx + dy * dy) * std::sqrt(Scalar(2)) * m.max_acceleration;
  }
  return true;
}

/// The row of a box (see the file comment). Returns 0 beyond the horizon, 1 with a row,
/// -1 when the centre is inside the box (no row).
template <class Scalar> int boxRow(const SafetyModel<Scalar>& m, const SafetyAgent<Scalar>& self,
                                   const AxisBox<Scalar>& box, Vec3<Scalar>& a, Scalar& b) {
  const Vec3<Scalar>& p = self.position;
  const Vec3<Scalar> c = p.cwiseMax(box.min).cwiseMin(box.max);
  const Vec3<Scalar> n = p - c;
  const Scalar dist2 = n.squaredNorm();
  if (dist2 > m.horizon * m.horizon) return 0;
  if (!(dist2 > 0)) return -1;
  Scalar vc2 = 0;  // sum of v_i^2 over the axes where p is outside the box's slab
  for (int i = 0; i < 3; ++i)
    if (n(i) != 0) vc2 += self.velocity(i) * self.velocity(i);
  const Scalar R = m.vehicle_radius + m.obstacle_margin;
  const Scalar h = dist2 - R * R;
  const Scalar hdot = Scalar(2) * n.dot(self.velocity);
  b = Scalar(2) * vc2 + (m.alpha[0] + m.alpha[1]) * hdot + m.alpha[0] * m.alpha[1] * h;
  a = -(Scalar(2) * n);
  return 1;
}

/// The filtered command for `self` (see the file comment); updates data's counters.
template <class Scalar, int MaxConstraints> SafetyResult<Scalar> safetyFilter(
    const SafetyModel<Scalar>& model, SafetyData<Scalar, MaxConstraints>& data,
    const SafetyAgent<Scalar>& self, ConstSpan<SafetyAgent<Scalar>> neighbours,
    ConstSpan<AxisBox<Scalar>> obstacles, const NonDeducedT<Vec3<Scalar>>& U_nom) {
  SafetyResult<Scalar> r;
  auto& qp = data.qp;
  qp.clear();
  qp.setBounds(Vec3<Scalar>::Constant(-model.max_acceleration),
               Vec3<Scalar>::Constant(model.max_acceleration));
  Vec3<Scalar> a;
  Scalar b = 0;
  for (int j = 0; j < neighbours.size; ++j) {
    if (!neighbourRow(model, self, neighbours[j], a, b)) continue;
    if (qp.addConstraint(a, b))
      ++r.constraints;
    else
      ++r.dropped;
  }
  for (int k = 0; k < obstacles.size; ++k) {
    const int made = boxRow(model, self, obstacles[k], a, b);
    if (made < 0) ++r.inside;
    if (made <= 0) continue;
    if (qp.addConstraint(a, b))
      ++r.constraints;
    else
      ++r.dropped;
  }
  r.status = qp.solve(U_nom);
  if (r.status == DenseQpStatus::invalid_input) {
    for (int i = 0; i < 3; ++i)
      r.U(i) = std::isfinite(U_nom(i))
                   ? std::min(std::max(U_nom(i), -model.max_acceleration), model.max_acceleration)
                   : Scalar(0);
  } else {
    r.U = qp.solution();
  }
  r.infeasible = r.status != DenseQpStatus::solved || r.inside > 0;
  const Scalar correction = (r.U - U_nom).norm();
  r.active = !(r.U == U_nom);
  ++data.calls;
  if (r.active) ++data.active_calls;
  if (r.infeasible) ++data.infeasible_calls;
  data.dropped_rows += r.dropped;
  if (correction > data.max_correction) data.max_correction = correction;
  return r;
}

}  // namespace formation
