#pragma once
/// \file spatial_grid.hpp
/// A uniform spatial grid over n points for the neighbours within a range r (docs/network.md
/// "Neighbours at scale"): the neighbour link's range, the downwash's range, the clearance to
/// scene boxes, instead of all pairs.
///
/// Cells are cubes of side r (1 + 2^-20) (a little more than r, so that two points within r of
/// each other are always in the same or adjacent cells even after the rounding of p / side);
/// cell (ix, iy, iz) = floor(p / side) per axis. The cells are not stored as a box of cells
/// but hashed into 2^b buckets (2^b >= 2 n, a fixed table: the points may spread over any
/// volume); build() sorts the points' indices by bucket with a counting sort. A query visits
/// the buckets of the 27 cells around a point (each bucket once) and keeps the points whose
/// squared distance is <= r^2, the same test an all-pairs loop makes, so the sets are the same.
///
/// Coordinates: |p / side| must stay below 2^28 on every axis, so that the rounding of p / side
/// (at most 2^28 x 2 x 2^-53 = 6e-8 cells per point) stays inside the side's margin (2^-20 =
/// 9.5e-7 cells): r = 1 m covers 2.7e8 m. build() refuses (returns false, first_bad the
/// point) a point outside that or not finite, and a range that is not a finite number > 0.
///
/// Storage: SpatialGrid(capacity) allocates once for up to `capacity` points; build() and the
/// queries allocate nothing. Points are read where the caller keeps them (a pointer and a
/// stride-free array of Vec3), valid from build() to the queries.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "formation/types.hpp"

namespace formation {

template <class Scalar> class SpatialGrid {
 public:
  /// The largest |p / cell side| on an axis.
  static constexpr double max_cell_index = 268435456.0;  // 2^28
  /// The cell side is the range times this.
  static constexpr double side_margin = 1.0 + 1.0 / 1048576.0;  // 1 + 2^-20

  explicit SpatialGrid(std::size_t capacity = 0) { reserve(capacity); }

  /// Sizes the storage for up to `capacity` points (allocates).
  void reserve(std::size_t capacity) {
    capacity_ = capacity;
    std::size_t buckets = 16;
    while (buckets < 2 * capacity) buckets *= 2;
    mask_ = buckets - 1;
    start_.assign(buckets + 1, 0);
    order_.assign(capacity, 0);
    bucket_.assign(capacity, 0);
    cell_.assign(3 * capacity, 0);
  }
  std::size_t capacity() const { return capacity_; }
  std::size_t size() const { return n_; }
  double range() const { return range_; }

  /// Sorts the n points (n <= capacity) into the cells of a range r. Allocates nothing. False
  /// (and the grid empty) when n > capacity, r is not a finite number > 0, or a point is not
  /// finite or beyond 2^28 cells on an axis (first_bad() its index; n for the others).
  bool build(const Vec3<Scalar>* points, std::size_t n, double r) {
    n_ = 0;
    first_bad_ = n;
    points_ = points;
    if (n > capacity_ || !(std::isfinite(r) && r > 0)) return false;
    range_ = r;
    r2_ = r * r;
    inv_side_ = 1.0 / (r * side_margin);
    if (!(std::isfinite(inv_side_) && inv_side_ > 0 && std::isfinite(r2_))) return false;
    std::fill(start_.begin(), start_.end(), 0);
    for (std::size_t i = 0; i < n; ++i) {
      std::int64_t c[3];
      if (!cellOf(points[i], c)) {
        first_bad_ = i;
        return false;
      }
      for (int k = 0; k < 3; ++k) cell_[3 * i + k] = c[k];
      const std::size_t b = bucketOf(c);
      bucket_[i] = b;
      ++start_[b + 1];
    }
    for (std::size_t b = 0; b <= mask_; ++b) start_[b + 1] += start_[b];
    // place, keeping the index order within a bucket (a stable counting sort): the cursor of a
    // bucket is its start, advanced; start_ is restored after
    for (std::size_t i = 0; i < n; ++i) order_[start_[bucket_[i]]++] = i;
    for (std::size_t b = mask_ + 1; b > 0; --b) start_[b] = start_[b - 1];
    start_[0] = 0;
    n_ = n;
    return true;
  }

  /// The point build() refused (size of the input when none).
  std::size_t firstBad() const { return first_bad_; }

  /// Calls f(j) for every point j != i within range of point i (|p_j - p_i|^2 <= r^2), in no
  /// particular order. Allocates nothing.
  template <class F> void forEachNeighbour(std::size_t i, F&& f) const {
    const std::int64_t* c = &cell_[3 * i];
    visit(c, points_[i], [&](std::size_t j) {
      if (j != i) f(j);
    });
  }

  /// Calls f(j) for every point j within range of q (any point of the covered volume).
  template <class F> bool forEachWithin(const Vec3<Scalar>& q, F&& f) const {
    std::int64_t c[3];
    if (!cellOf(q, c)) return false;
    visit(c, q, f);
    return true;
  }

  /// Calls f(i, j) once for every pair i < j within range.
  template <class F> void forEachPair(F&& f) const {
    for (std::size_t i = 0; i < n_; ++i)
      forEachNeighbour(i, [&](std::size_t j) {
        if (i < j) f(i, j);
      });
  }

 private:
  bool cellOf(const Vec3<Scalar>& p, std::int64_t* c) const {
    for (int k = 0; k < 3; ++k) {
      const double x = static_cast<double>(p[k]) * inv_side_;
      if (!(std::abs(x) < max_cell_index)) return false;
      c[k] = static_cast<std::int64_t>(std::floor(x));
    }
    return true;
  }
  std::size_t bucketOf(const std::int64_t* c) const {
    std::uint64_t h = static_cast<std::uint64_t>(c[0]) * 0x9E3779B97F4A7C15ull;
    h ^= static_cast<std::uint64_t>(c[1]) * 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2);
    h ^= static_cast<std::uint64_t>(c[2]) * 0x165667B19E3779F9ull + (h << 6) + (h >> 2);
    h ^= h >> 31;
    h *= 0xBF58476D1CE4E5B9ull;
    h ^= h >> 29;
    return static_cast<std::size_t>(h) & mask_;
  }
  template <class F> void visit(const std::int64_t* c, const Vec3<Scalar>& q, F&& f) const {
    std::size_t buckets[27];
    int m = 0;
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const std::int64_t d[3] = {c[0] + dx, c[1] + dy, c[2] + dz};
          buckets[m++] = bucketOf(d);
        }
    std::sort(buckets, buckets + m);
    const Vec3<double> qd = q.template cast<double>();
    for (int k = 0; k < m; ++k) {
      if (k > 0 && buckets[k] == buckets[k - 1]) continue;
      for (std::size_t s = start_[buckets[k]]; s < start_[buckets[k] + 1]; ++s) {
        const std::size_t j = order_[s];
        if ((points_[j].template cast<double>() - qd).squaredNorm() <= r2_) f(j);
      }
    }
  }

  std::size_t capacity_ = 0, n_ = 0, mask_ = 15, first_bad_ = 0;
  double range_ = 0, r2_ = 0, inv_side_ = 0;
  const Vec3<Scalar>* points_ = nullptr;
  std::vector<std::size_t> start_, order_, bucket_;
  std::vector<std::int64_t> cell_;
};

/// The same neighbour test over all pairs (the reference the grid is checked against, and the
/// better choice for a handful of points): f(j) for every j != i with |p_j - p_i|^2 <= r^2.
template <class Scalar, class F> void forEachNeighbourAllPairs(const Vec3<Scalar>* points, std::size_t n, std::size_t i, double r, F&& f) {
  const double r2 = r * r;
  const Vec3<double> pi = points[i].template cast<double>();
  for (std::size_t j = 0; j < n; ++j)
    if (j != i && (points[j].template cast<double>() - pi).squaredNorm() <= r2) f(j);
}

}  // namespace formation
