#pragma once
// Clearance from each vehicle to the scene's boxes (INTERFACES.md "Clearance to the scene"):
// a per-run tracker fed with the vehicle's position at every substep (the closed loop's
// after_substep hook), its minima per box (clearance.csv), the first time it came closer than
// safety.min_clearance (a warning), and with scene.solid the first contact (a crash).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <formation/clearance.hpp>

#include "scenario.hpp"

namespace formation::sim {

/// The smallest clearance of one vehicle to one box over a run (clearance.csv's row).
struct BoxClearance {
  double min_clearance =
      std::numeric_limits<double>::infinity();  ///< [m]; < 0: penetration; inf: no sample
  double t_min =
      std::numeric_limits<double>::quiet_NaN();  ///< [s] the first time it was that close
};

/// One moment a vehicle came near a box: the first one closer than safety.min_clearance, or the
/// contact with a solid box.
struct ClearanceEvent {
  int box = -1;                                         ///< index into Scenario::scene; -1: none
  double t = std::numeric_limits<double>::quiet_NaN();  ///< [s]
  double clearance = std::numeric_limits<double>::quiet_NaN();  ///< [m]
  double speed = std::numeric_limits<double>::quiet_NaN();      ///< |v| then [m/s]
  bool happened() const { return box >= 0; }
};

/// The clearance bookkeeping of one (controller, UAV) run, whatever flies it: construct it
/// from the scenario (allocates), then call observe() with the true state after every substep
/// (and once with the initial state at t = 0); observe() allocates nothing. After a contact
/// with a solid box it ignores what follows (the run is over).
///
/// The same numbers as the loop over every box at every sample (observeEveryBox()), bit for
/// bit, without looking at every box at every sample:
/// - the minima: the samples are kept in blocks of kBlock; at a block's end (or when the minima
///   are read, or at a contact) a box is looked at sample by sample only when the block's
///   bounding box may come nearer to it than its minimum so far. The bound is the clearance of the
///   bounding box, computed with the same operations as a sample's (each one monotone: no sample
///   in it computes a smaller clearance), so a box it skips would not have changed. The samples
///   are looked at in time order, so the first time of a minimum is the same.
/// - the warning (safety.min_clearance) and the contact (scene.solid), at the sample itself: a
///   box is looked at again only once the vehicle may have come within the threshold of it: the
///   clearance changes by at most the distance travelled (the signed distance is 1-Lipschitz), so
///   after a look with clearance c the box waits until the path flown since exceeds c less the
///   threshold (less a margin far above the rounding: 1e-9 of the coordinates' size and 1e-6 of
///   the path's). The due boxes of a sample are looked at in index order (the first box wins).
/// - a position that is not finite: every box, as the loop does (its numbers are the loop's).
/// So the cost per sample is that of the boxes the vehicle approaches, plus 1 / kBlock of the
/// others, instead of every box.
class ClearanceTracker {
 public:
  /// Samples per block of the minima.
  static constexpr std::size_t kBlock = 32;

  explicit ClearanceTracker(const Scenario& s)
      : ClearanceTracker(boxesOf(s), s.vehicleRadius(), s.safety_min_clearance, s.scene_solid) {}

  /// The boxes, vehicle.radius, safety.min_clearance (<= 0: none) and scene.solid.
  ClearanceTracker(std::vector<AxisBox<double>> boxes, double radius, double warn_below, bool solid)
      : radius_(radius),
        warn_below_(warn_below),
        solid_(solid),
        boxes_(std::move(boxes)),
        minima_(boxes_.size()),
        size_(boxes_.size(), 0.0),
        due_(boxes_.size()),
        looked_(boxes_.size(), 0),
        block_(kBlock) {
    for (std::size_t k = 0; k < boxes_.size(); ++k) {
      size_[k] = std::max(boxes_[k].min.cwiseAbs().maxCoeff(), boxes_[k].max.cwiseAbs().maxCoeff());
      due_[k] = {-std::numeric_limits<double>::infinity(), k};  // every box at the first sample
    }
  }

  /// The vehicle at `position` with `velocity` at time t. False when it touches a solid box
  /// (now or before).
  bool observe(const V3& position, const V3& velocity, double t) {
    if (contact_.happened()) return false;
    if (!position.allFinite()) {  // what the loop computes for it (NaN, inf: its own numbers)
      flush();
      return observeEveryBox(position, velocity, t);
    }
    if (moved_) path_ += (position - last_).norm();
    last_ = position;
    moved_ = true;
    events(position, velocity, t);
    if (pending_ == 0) lo_ = hi_ = position;
    lo_ = lo_.cwiseMin(position);
    hi_ = hi_.cwiseMax(position);
    block_[pending_++] = {position, t};
    if (pending_ == kBlock || contact_.happened()) flush();
    return !contact_.happened();
  }

  /// observe() by looking at every box (the reference the bounds are checked against).
  bool observeEveryBox(const V3& position, const V3& velocity, double t) {
    if (contact_.happened()) return false;
    flush();
    looks_ += static_cast<long>(boxes_.size());
    for (std::size_t k = 0; k < boxes_.size(); ++k) {
      const double c = sphereClearance(boxes_[k], position, radius_);
      BoxClearance& m = minima_[k];
      if (c < m.min_clearance) {  // NaN (a non-finite state) never counts
        m.min_clearance = c;
        m.t_min = t;
      }
      if (warn_below_ > 0 && c < warn_below_ && !warning_.happened())
        warning_ = {static_cast<int>(k), t, c, velocity.norm()};
      if (solid_ && c <= 0 && !contact_.happened())
        contact_ = {static_cast<int>(k), t, c, velocity.norm()};
    }
    return !contact_.happened();
  }

  const std::vector<BoxClearance>& minima() const {
    flush();
    return minima_;
  }
  const ClearanceEvent& warning() const {
    return warning_;
  }  ///< first closer than safety.min_clearance
  const ClearanceEvent& contact() const { return contact_; }  ///< first touch of a solid box
  /// The clearances computed so far (a box at a sample; the loop computes boxes x samples).
  long looks() const {
    flush();
    return looks_;
  }

 private:
  struct Due {
    double path;  // the path length from which the box may be within the threshold
    std::size_t box;
    bool operator>(const Due& o) const { return path > o.path || (path == o.path && box > o.box); }
  };
  struct Sample {
    V3 position;
    double t;
  };

  static std::vector<AxisBox<double>> boxesOf(const Scenario& s) {
    std::vector<AxisBox<double>> b;
    b.reserve(s.scene.size());
    for (const SceneBox& box : s.scene) b.push_back(AxisBox<double>{box.min, box.max});
    return b;
  }

  // The warning and the contact at this sample: the boxes due, in index order.
  void events(const V3& p, const V3& v, double t) {
    const bool warn = warn_below_ > 0 && !warning_.happened();
    if (!warn && !solid_) return;
    const double threshold = warn ? std::max(warn_below_, 0.0) : 0.0;  // warn_below_ > 0 when warn
    std::size_t n = 0;
    // due_ is a min-heap on the path length (std::greater): pop every box due by now
    while (!due_.empty() && due_.front().path <= path_) {
      std::pop_heap(due_.begin(), due_.end(), std::greater<Due>());
      looked_[n++] = due_.back().box;
      due_.pop_back();
    }
    std::sort(looked_.begin(), looked_.begin() + static_cast<std::ptrdiff_t>(n));
    const double scale = p.cwiseAbs().maxCoeff();
    looks_ += static_cast<long>(n);
    for (std::size_t s = 0; s < n; ++s) {
      const std::size_t k = looked_[s];
      const double c = sphereClearance(boxes_[k], p, radius_);
      if (warn && c < warn_below_ && !warning_.happened())
        warning_ = {static_cast<int>(k), t, c, v.norm()};
      if (solid_ && c <= 0 && !contact_.happened())
        contact_ = {static_cast<int>(k), t, c, v.norm()};
      // the path the vehicle may fly before it can be within the threshold of box k
      const double margin = 1e-9 * (1 + scale + size_[k] + std::abs(c)) + 1e-6 * path_;
      const double slack = (c - threshold) * (1 - 1e-6) - margin;
      due_.push_back(
          {slack > 0 ? path_ + slack : path_, k});  // near (or NaN): due at the next sample
      std::push_heap(due_.begin(), due_.end(), std::greater<Due>());
    }
  }

  // The block's samples into the minima: each box, unless the block's bounding box is farther
  // from it than its minimum so far.
  void flush() const {
    if (pending_ == 0) return;
    for (std::size_t k = 0; k < boxes_.size(); ++k) {
      BoxClearance& m = minima_[k];
      const AxisBox<double>& b = boxes_[k];
      // the bounding box's per-axis gaps, as signedDistance computes a point's: no point of it
      // computes a smaller one on any axis
      const V3 gap = (b.min - hi_).cwiseMax(lo_ - b.max).cwiseMax(0.0);
      const double outside = gap.norm();
      if (outside > 0 && outside <= 1e150 && !(outside - radius_ < m.min_clearance)) continue;
      looks_ += static_cast<long>(pending_);
      for (std::size_t s = 0; s < pending_; ++s) {
        const double c = sphereClearance(b, block_[s].position, radius_);
        if (c < m.min_clearance) {
          m.min_clearance = c;
          m.t_min = block_[s].t;
        }
      }
    }
    pending_ = 0;
  }

  double radius_, warn_below_;
  bool solid_;
  std::vector<AxisBox<double>> boxes_;
  mutable std::vector<BoxClearance> minima_;
  std::vector<double> size_;         // each box's largest coordinate (the rounding's scale)
  std::vector<Due> due_;             // the warning's and contact's boxes by the path they wait for
  std::vector<std::size_t> looked_;  // the boxes due at a sample
  mutable std::vector<Sample> block_;  // the samples not yet in the minima
  mutable std::size_t pending_ = 0;
  mutable long looks_ = 0;
  V3 lo_ = V3::Zero(), hi_ = V3::Zero(), last_ = V3::Zero();
  double path_ = 0;  // the path flown since the first sample [m]
  bool moved_ = false;
  ClearanceEvent warning_, contact_;
};

}  // namespace formation::sim
