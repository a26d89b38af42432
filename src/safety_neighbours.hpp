#pragma once
// What the safety filter (safety.filter) of each UAV flown together avoids: the other UAVs still
// flying, exact (their true states at the step's start, zero acceleration assumed), those within
// the filter's horizon, in increasing index order, and the scene's boxes.
//
// From grid_from UAVs on, locate() (once per position step, before the scene() calls of that
// step) sorts the UAVs' positions into a uniform grid of the horizon's cells
// (formation/spatial_grid.hpp); scene() then takes UAV i's neighbours from the 27 cells around it
// instead of all UAVs, with the same squared-distance test, and sorts them by index: the same
// list, in the same order, as all pairs (sceneAllPairs()). A step whose positions the grid cannot
// hold (one not finite, or beyond 2^28 cells) is searched by all pairs. Sized once; locate() and
// scene() allocate nothing.

#include <algorithm>
#include <cstddef>
#include <utility>
#include <vector>

#include <formation/clearance.hpp>
#include <formation/controller.hpp>
#include <formation/safety_filter.hpp>
#include <formation/spatial_grid.hpp>

#include "scenario.hpp"

namespace formation::sim {

class SafetyNeighbours {
 public:
  /// scene() takes the grid from this many UAVs on (all pairs below: faster for a handful).
  std::size_t grid_from = 32;

  explicit SafetyNeighbours(const Scenario& s)
      : SafetyNeighbours(s.has_safety_filter, s.safety_filter.horizon, s.uavCount(), boxesOf(s)) {}

  /// on: safety.filter set (else scene() is empty); horizon [m]; n UAVs; the scene's boxes.
  SafetyNeighbours(bool on, double horizon, std::size_t n, std::vector<AxisBox<double>> boxes)
      : on_(on), horizon_(horizon), boxes_(std::move(boxes)) {
    if (!on_) return;
    others_.resize(n);
    points_.assign(n, Vec3<double>::Zero());
    near_.assign(n, 0);
    grid_.reserve(n);
  }

  /// The UAVs' positions at this step's start into the grid (from grid_from UAVs on); the
  /// positions must not change until this step's last scene().
  template <class Data> void locate(const std::vector<Data>& data) {
    located_ = false;
    if (!on_ || data.size() < grid_from || data.size() > points_.size()) return;
    for (std::size_t j = 0; j < data.size(); ++j) {
      points_[j] = data[j].state.position;
      if (!points_[j].allFinite()) return;  // the test below keeps a NaN neighbour: all pairs
    }
    located_ = grid_.build(points_.data(), data.size(), horizon_);
  }

  /// UAV i's scene: the grid after locate(), else all pairs.
  template <class Data> SafetyScene<double> scene(const std::vector<Data>& data,
                                                  const std::vector<char>& flying, std::size_t i) {
    if (!on_ || !located_) return sceneAllPairs(data, flying, i);
    std::size_t c = 0;
    grid_.forEachNeighbour(i, [&](std::size_t j) {
      if (flying[j]) near_[c++] = j;
    });
    std::sort(near_.begin(), near_.begin() + static_cast<std::ptrdiff_t>(c));
    for (std::size_t m = 0; m < c; ++m) {
      others_[m].position = data[near_[m]].state.position;
      others_[m].velocity = data[near_[m]].state.velocity;
    }
    return make(static_cast<int>(c));
  }

  /// UAV i's scene in a run with a network (FormationNetwork, formation_network.hpp): with
  /// network.neighbours what it heard of the others (held or extrapolated to t) within the
  /// horizon, in the order the network gives them; without, scene(data, flying, i).
  template <class Data, class Net> SafetyScene<double> scene(const std::vector<Data>& data,
                                                             const std::vector<char>& flying,
                                                             std::size_t i, Net& net, double t) {
    if (!on_ || !net.neighbours()) return scene(data, flying, i);
    const V3& p = data[i].state.position;
    int m = 0;
    net.forEachHeard(i, t, flying, [&](const V3& q, const V3& v) {
      if ((q - p).squaredNorm() > horizon_ * horizon_) return;
      others_[m].position = q;
      others_[m].velocity = v;
      ++m;
    });
    return make(m);
  }

  /// UAV i's scene over all UAVs: every other one still flying within the horizon.
  template <class Data> SafetyScene<double> sceneAllPairs(const std::vector<Data>& data,
                                                          const std::vector<char>& flying,
                                                          std::size_t i) {
    if (!on_) return SafetyScene<double>{};
    const V3& p = data[i].state.position;
    int m = 0;
    for (std::size_t j = 0; j < data.size(); ++j) {
      if (j == i || !flying[j] || (data[j].state.position - p).squaredNorm() > horizon_ * horizon_)
        continue;
      others_[m].position = data[j].state.position;
      others_[m].velocity = data[j].state.velocity;
      ++m;
    }
    return make(m);
  }

  /// Whether the last locate() filled the grid (scene() searches it).
  bool located() const { return located_; }

 private:
  static std::vector<AxisBox<double>> boxesOf(const Scenario& s) {
    std::vector<AxisBox<double>> b;
    if (!s.has_safety_filter) return b;
    for (const SceneBox& box : s.scene) b.push_back(AxisBox<double>{box.min, box.max});
    return b;
  }
  SafetyScene<double> make(int m) const {
    SafetyScene<double> sc;
    sc.neighbours = ConstSpan<SafetyAgent<double>>(others_.data(), m);
    sc.obstacles = ConstSpan<AxisBox<double>>(boxes_.data(), static_cast<int>(boxes_.size()));
    return sc;
  }

  bool on_;
  double horizon_;
  bool located_ = false;
  std::vector<AxisBox<double>> boxes_;
  std::vector<SafetyAgent<double>> others_;
  std::vector<Vec3<double>> points_;
  std::vector<std::size_t> near_;
  SpatialGrid<double> grid_;
};

}  // namespace formation::sim
