#pragma once
/// \file series.hpp
/// Sampled time series: measured disturbances (a wind component of `type: series`, wind.hpp)
/// and measured reference paths (`leader: {type: series}`, trajectory.hpp).
///
/// - `Series3<Scalar>`: samples (t_k, v_k) of a 3-vector, t strictly increasing, at least 2,
///   read between the samples by linear interpolation or a zero-order hold, and outside
///   [t_first, t_last] held, zero or repeated.
/// - `CubicSpline<Scalar>`: the C2 cubic spline through samples of D coordinates with the
///   not-a-knot end conditions (the third derivative is continuous at the second and the
///   second-to-last knot, so that the first two and the last two pieces are one cubic each):
///   any cubic is reproduced exactly (up to rounding) from 4 or more samples; 3 samples give
///   the parabola through them, 2 the straight line. Value, first, second and third
///   derivatives are analytic. Before the first sample it holds the first value, after the
///   last the last one, at rest (derivatives 0).
///
/// Both are built once (they own their samples; the program shares one instance between
/// every thread and UAV through a std::shared_ptr<const ...>); evaluation does a binary search
/// and allocates nothing.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "formation/types.hpp"

namespace formation {

/// Between two samples: linear interpolation, or the earlier sample's value (zero-order hold).
enum class SeriesInterpolation { linear, hold };

/// Outside [t_first, t_last]: the first / last value held, zero, or the samples repeated with
/// period P = t_last - t_first (the value at t_first + ((t - t_first) mod P), the mod in [0, P):
/// just after t_last the first sample's value again).
enum class SeriesOutside { hold, zero, repeat };

/// Samples of a 3-vector over time. `t` strictly increasing, `t.size() == value.size() >= 2`.
template <class Scalar> struct Series3 {
  std::vector<Scalar> t;  ///< [s]
  std::vector<Vec3<Scalar>> value;
  std::string source;  ///< where the samples came from (a file path), for messages and echoes

  Scalar firstTime() const { return t.front(); }
  Scalar lastTime() const { return t.back(); }

  /// The value at time `time` (the series' own time axis).
  Vec3<Scalar> operator()(Scalar time, SeriesInterpolation interpolation,
                          SeriesOutside outside) const {
    const Scalar t0 = t.front(), t1 = t.back();
    if (!(time >= t0 && time <= t1)) {
      if (outside == SeriesOutside::zero || !(time == time)) return Vec3<Scalar>::Zero();
      if (outside == SeriesOutside::hold) return time < t0 ? value.front() : value.back();
      // repeat: t0 + ((time - t0) mod period), the mod in [0, period)
      const Scalar period = t1 - t0;
      Scalar tau = std::fmod(time - t0, period);
      if (tau < 0) tau += period;
      time = t0 + tau;
      if (!(time >= t0)) time = t0;  // rounding of tau + period
      if (!(time < t1)) time = t0;
    }
    if (time >= t1) return value.back();
    // The last sample k with t_k <= time (k <= n - 2 here).
    const auto it = std::upper_bound(t.begin(), t.end(), time);
    const std::size_t k = static_cast<std::size_t>(it - t.begin()) - 1;
    if (interpolation == SeriesInterpolation::hold) return value[k];
    const Scalar w = (time - t[k]) / (t[k + 1] - t[k]);
    return value[k] + w * (value[k + 1] - value[k]);
  }
};

/// The C2 cubic spline through (t_k, y_k), y_k of `dims` coordinates, not-a-knot ends (file
/// comment). Piece k on [t_k, t_{k+1}]: y = c0 + c1 u + c2 u^2 + c3 u^3, u = t - t_k.
template <class Scalar> struct CubicSpline {
  std::vector<Scalar> t;  ///< knots [s], strictly increasing, at least 2
  int dims = 0;           ///< coordinates per sample
  std::vector<Scalar>
      coef;  ///< (t.size() - 1) x dims x 4: c0, c1, c2, c3 of each piece and coordinate

  /// Builds the spline. `y` holds the samples row by row (t.size() x dims). Requires
  /// t.size() >= 2, t strictly increasing, dims >= 1, y.size() == t.size() * dims.
  static CubicSpline notAKnot(const std::vector<Scalar>& t, const std::vector<Scalar>& y,
                              int dims) {
    CubicSpline s;
    s.t = t;
    s.dims = dims;
    const std::size_t n = t.size(), D = static_cast<std::size_t>(dims);
    s.coef.assign((n - 1) * D * 4, Scalar(0));
    std::vector<Scalar> h(n - 1), m(n), diag, upper, lower, rhs;
    for (std::size_t i = 0; i + 1 < n; ++i) h[i] = t[i + 1] - t[i];
    for (std::size_t d = 0; d < D; ++d) {
      auto Y = [&](std::size_t i) { return y[i * D + d]; };
      auto slope = [&](std::size_t i) { return (Y(i + 1) - Y(i)) / h[i]; };
      // m: second derivatives at the knots.
      std::fill(m.begin(), m.end(), Scalar(0));
      if (n == 3) {  // not-a-knot at the only interior knot: the parabola through the 3 points
        const Scalar c = 2 * (slope(1) - slope(0)) / (h[0] + h[1]);
        m[0] = m[1] = m[2] = c;
      } else if (n >= 4) {
        // Unknowns m_1 .. m_{n-2}; rows i = 1 .. n-2 of
        //   h_{i-1} m_{i-1} + 2 (h_{i-1} + h_i) m_i + h_i m_{i+1} = 6 (slope_i - slope_{i-1}),
        // with m_0 and m_{n-1} eliminated by the not-a-knot conditions
        //   m_0 = ((h_0 + h_1) m_1 - h_0 m_2) / h_1,
        //   m_{n-1} = ((h_{n-3} + h_{n-2}) m_{n-2} - h_{n-2} m_{n-3}) / h_{n-3}.
        // The system is strictly diagonally dominant: solved without pivoting (Thomas).
        const std::size_t N = n - 2;
        diag.assign(N, 0);
        upper.assign(N, 0);
        lower.assign(N, 0);
        rhs.assign(N, 0);
        for (std::size_t r = 0; r < N; ++r) {
          const std::size_t i = r + 1;
          lower[r] = h[i - 1];
          diag[r] = 2 * (h[i - 1] + h[i]);
          upper[r] = h[i];
          rhs[r] = 6 * (slope(i) - slope(i - 1));
        }
        const Scalar h0 = h[0], h1 = h[1], ha = h[n - 3], hb = h[n - 2];
        // first row: h0 m0 + 2 (h0 + h1) m1 + h1 m2, m0 substituted
        diag[0] = (h0 + h1) * (h0 + 2 * h1) / h1;
        upper[0] = (h1 - h0) * (h1 + h0) / h1;
        // last row: ha m_{n-3} + 2 (ha + hb) m_{n-2} + hb m_{n-1}, m_{n-1} substituted
        lower[N - 1] = (ha - hb) * (ha + hb) / ha;
        diag[N - 1] = (ha + hb) * (2 * ha + hb) / ha;
        // (With n = 4 the two substitutions change the only two rows, one each.)
        for (std::size_t r = 1; r < N; ++r) {  // forward elimination
          const Scalar f = lower[r] / diag[r - 1];
          diag[r] -= f * upper[r - 1];
          rhs[r] -= f * rhs[r - 1];
        }
        m[N] = rhs[N - 1] / diag[N - 1];
        for (std::size_t r = N - 1; r-- > 0;) m[r + 1] = (rhs[r] - upper[r] * m[r + 2]) / diag[r];
        m[0] = ((h0 + h1) * m[1] - h0 * m[2]) / h1;
        m[n - 1] = ((ha + hb) * m[n - 2] - hb * m[n - 3]) / ha;
      }
      for (std::size_t i = 0; i + 1 < n; ++i) {
        Scalar* c = &s.coef[(i * D + d) * 4];
        c[0] = Y(i);
        c[1] = slope(i) - h[i] * (2 * m[i] + m[i + 1]) / 6;
        c[2] = m[i] / 2;
        c[3] = (m[i + 1] - m[i]) / (6 * h[i]);
      }
    }
    return s;
  }

  Scalar firstTime() const { return t.front(); }
  Scalar lastTime() const { return t.back(); }

  /// Value and first three derivatives of coordinate `d` at time `time`: out[0..3]. On
  /// [t_first, t_last] the spline's; before t_first the first value at rest, after t_last the
  /// value at t_last at rest (derivatives 0).
  void evaluate(int d, Scalar time, Scalar out[4]) const {
    const std::size_t n = t.size(), D = static_cast<std::size_t>(dims);
    const bool before = !(time >= t.front()), after = time > t.back();  // NaN: before
    std::size_t k = 0;
    if (after) {
      k = n - 2;
      time = t.back();
    } else if (!before) {
      k = std::min(
          n - 2,
          static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), time) - t.begin()) - 1);
    }
    const Scalar* c = &coef[(k * D + static_cast<std::size_t>(d)) * 4];
    if (before) {
      out[0] = c[0];
      out[1] = out[2] = out[3] = 0;
      return;
    }
    const Scalar u = time - t[k];
    out[0] = c[0] + u * (c[1] + u * (c[2] + u * c[3]));
    if (after) {
      out[1] = out[2] = out[3] = 0;
      return;
    }
    out[1] = c[1] + u * (2 * c[2] + 3 * c[3] * u);
    out[2] = 2 * c[2] + 6 * c[3] * u;
    out[3] = 6 * c[3];
  }

  /// Whether every coefficient is finite (samples very close in time can overflow them).
  bool allFinite() const {
    for (const Scalar c : coef)
      if (!std::isfinite(c)) return false;
    return true;
  }
};

}  // namespace formation
