#pragma once
/// \file spatial_grid.hpp
/// A uniform spatial grid over n points for the neighbours within a range r (docs/network.md
/// "Neighbours at scale"): the neighbour link's range, the downwash's range, the clearance to
/// scene boxes, instead of all pairs.
///
/// Cells are cubes of side r (1 + 2^-20) (a little more than r, so that two points within r of
/// each other are always in the same or adjacent cells even after the rounding of p / side);
/// cell (ix, iy, iz) = floor(p / side) per axis. A fixed table of 2^b >= 2 n buckets holds
/// them: when the cells of the points' bounding box fit it, a cell's bucket is its index in the
/// box (dense: no two cells share a bucket); otherwise (points spread over a large volume) a
/// hash of the cell. build() sorts the points by bucket with a counting sort. A query visits the
/// 27 cells around a point (in each cell's bucket the points of that cell) and keeps the points
/// whose squared distance is <= r^2, the same test an all-pairs loop makes, so the sets are the
/// same.
///
/// Coordinates: |p / side| must stay below 2^28 on every axis, so that the rounding of p / side
/// (at most 2^28 x 2 x 2^-53 = 6e-8 cells per point) stays inside the side's margin (2^-20 =
/// 9.5e-7 cells): r = 1 m covers 2.7e8 m. build() refuses (returns false, first_bad the
/// point) a point outside that or not finite, and a range that is not a finite number > 0.
///
/// Storage: SpatialGrid(capacity) allocates once for up to `capacity` points; build() and the
/// queries allocate nothing. build() copies the points (as double, in bucket order): the caller's
/// array may change after it.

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
    rank_.assign(capacity, 0);
    cell_.assign(3 * capacity, 0);
    sorted_cell_.assign(3 * capacity, 0);
    sorted_point_.assign(capacity, Vec3<double>::Zero());
  }
  std::size_t capacity() const { return capacity_; }
  std::size_t size() const { return n_; }
  double range() const { return range_; }
  /// Whether the last build() indexed the cells of the bounding box directly (else hashed them).
  bool dense() const { return dense_; }

  /// Sorts the n points (n <= capacity) into the cells of a range r. Allocates nothing. False
  /// (and the grid empty) when n > capacity, r is not a finite number > 0, or a point is not
  /// finite or beyond 2^28 cells on an axis (first_bad() its index; n for the others).
  bool build(const Vec3<Scalar>* points, std::size_t n, double r) {
    n_ = 0;
    first_bad_ = n;
    if (n > capacity_ || !(std::isfinite(r) && r > 0)) return false;
    range_ = r;
    r2_ = r * r;
    inv_side_ = 1.0 / (r * side_margin);
    if (!(std::isfinite(inv_side_) && inv_side_ > 0 && std::isfinite(r2_))) return false;
    std::fill(start_.begin(), start_.end(), 0);
    for (int k = 0; k < 3; ++k) {
      lo_[k] = 0;
      extent_[k] = 1;
    }
    for (std::size_t i = 0; i < n; ++i) {
      std::int64_t c[3];
      if (!cellOf(points[i], c)) {
        first_bad_ = i;
        return false;
      }
      for (int k = 0; k < 3; ++k) {
        cell_[3 * i + k] = c[k];
        if (i == 0 || c[k] < lo_[k]) lo_[k] = c[k];
        if (i == 0 || c[k] > hi_[k]) hi_[k] = c[k];
      }
    }
    // dense when the cells of the points' bounding box fit the table: bucket = the cell's index
    // in the box (z fastest), no collisions; hashed otherwise
    double cells = 1;
    for (int k = 0; k < 3; ++k) cells *= static_cast<double>(n > 0 ? hi_[k] - lo_[k] + 1 : 1);
    dense_ = n > 0 && cells <= static_cast<double>(mask_ + 1);
    if (dense_)
      for (int k = 0; k < 3; ++k) extent_[k] = hi_[k] - lo_[k] + 1;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t b = bucketOf(&cell_[3 * i]);
      bucket_[i] = b;
      ++start_[b + 1];
    }
    for (std::size_t b = 0; b <= mask_; ++b) start_[b + 1] += start_[b];
    // place, keeping the index order within a bucket (a stable counting sort): the cursor of a
    // bucket is its start, advanced; start_ is restored after
    for (std::size_t i = 0; i < n; ++i) order_[start_[bucket_[i]]++] = i;
    for (std::size_t b = mask_ + 1; b > 0; --b) start_[b] = start_[b - 1];
    start_[0] = 0;
    // the points and their cells in bucket order, so that a bucket is read contiguously
    for (std::size_t s = 0; s < n; ++s) {
      const std::size_t i = order_[s];
      rank_[i] = s;
      sorted_point_[s] = points[i].template cast<double>();
      for (int k = 0; k < 3; ++k) sorted_cell_[3 * s + k] = cell_[3 * i + k];
    }
    n_ = n;
    return true;
  }

  /// The point build() refused (size of the input when none).
  std::size_t firstBad() const { return first_bad_; }

  /// Calls f(j) for every point j != i within range of point i (|p_j - p_i|^2 <= r^2), in no
  /// particular order. Allocates nothing.
  template <class F> void forEachNeighbour(std::size_t i, F&& f) const {
    const std::int64_t* c = &cell_[3 * i];
    visit(c, sorted_point_[rank_[i]], [&](std::size_t j) {
      if (j != i) f(j);
    });
  }

  /// Calls f(j) for every point j within range of q (any point of the covered volume).
  template <class F> bool forEachWithin(const Vec3<Scalar>& q, F&& f) const {
    std::int64_t c[3];
    if (!cellOf(q, c)) return false;
    visit(c, q.template cast<double>(), f);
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
  // A cell's bucket: its index in the bounding box (dense; the cell inside it), or its hash.
  std::size_t bucketOf(const std::int64_t* c) const {
    if (dense_)
      return static_cast<std::size_t>(
          ((c[0] - lo_[0]) * extent_[1] + (c[1] - lo_[1])) * extent_[2] + (c[2] - lo_[2]));
    std::uint64_t h = static_cast<std::uint64_t>(c[0]) * 0x9E3779B97F4A7C15ull;
    h ^= static_cast<std::uint64_t>(c[1]) * 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2);
    h ^= static_cast<std::uint64_t>(c[2]) * 0x165667B19E3779F9ull + (h << 6) + (h >> 2);
    h ^= h >> 31;
    h *= 0xBF58476D1CE4E5B9ull;
    h ^= h >> 29;
    return static_cast<std::size_t>(h) & mask_;
  }
  // The 27 cells around c. Dense: the three cells along z of each (x, y) column are consecutive
  // buckets, read as one range, the box's edges clamped. Hashed: each cell's bucket, and of its
  // points those whose own cell is that cell (so a bucket two of the cells share gives each
  // point once).
  template <class F> void visit(const std::int64_t* c, const Vec3<double>& qd, F&& f) const {
    if (dense_) {
      const std::int64_t z0 = std::max(c[2] - 1, lo_[2]), z1 = std::min(c[2] + 1, hi_[2]);
      if (z0 > z1) return;
      for (std::int64_t x = std::max(c[0] - 1, lo_[0]); x <= std::min(c[0] + 1, hi_[0]); ++x)
        for (std::int64_t y = std::max(c[1] - 1, lo_[1]); y <= std::min(c[1] + 1, hi_[1]); ++y) {
          const std::int64_t a[3] = {x, y, z0}, b[3] = {x, y, z1};
          const std::size_t end = start_[bucketOf(b) + 1];
          for (std::size_t s = start_[bucketOf(a)]; s < end; ++s)
            if ((sorted_point_[s] - qd).squaredNorm() <= r2_) f(order_[s]);
        }
      return;
    }
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const std::int64_t d[3] = {c[0] + dx, c[1] + dy, c[2] + dz};
          const std::size_t b = bucketOf(d);
          for (std::size_t s = start_[b]; s < start_[b + 1]; ++s) {
            const std::int64_t* cs = &sorted_cell_[3 * s];
            if (cs[0] != d[0] || cs[1] != d[1] || cs[2] != d[2]) continue;
            if ((sorted_point_[s] - qd).squaredNorm() <= r2_) f(order_[s]);
          }
        }
  }

  std::size_t capacity_ = 0, n_ = 0, mask_ = 15, first_bad_ = 0;
  bool dense_ = false;
  std::int64_t lo_[3] = {0, 0, 0}, hi_[3] = {0, 0, 0}, extent_[3] = {1, 1, 1};
  double range_ = 0, r2_ = 0, inv_side_ = 0;
  std::vector<std::size_t> start_, order_, bucket_, rank_;
  std::vector<std::int64_t> cell_, sorted_cell_;
  std::vector<Vec3<double>> sorted_point_;
};

/// The same neighbour test over all pairs (the reference the grid is checked against, and the
/// better choice for a handful of points): f(j) for every j != i with |p_j - p_i|^2 <= r^2.
template <class Scalar, class F> void forEachNeighbourAllPairs(const Vec3<Scalar>* points,
                                                               std::size_t n, std::size_t i,
                                                               double r, F&& f) {
  const double r2 = r * r;
  const Vec3<double> pi = points[i].template cast<double>();
  for (std::size_t j = 0; j < n; ++j)
    if (j != i && (points[j].template cast<double>() - pi).squaredNorm() <= r2) f(j);
}

}  // namespace formation
