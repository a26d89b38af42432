#pragma once
/// \file dryden.hpp
/// Dryden turbulence, MIL-F-8785C (sec. 3.7.2), as an air velocity [m/s] (INTERFACES.md wind
/// `type: dryden`). With beta = V / L (V the mean airspeed, L the axis's length scale) the
/// spec's spectra have the autocorrelations
///   u:    R(tau) = sigma_u^2 exp(-beta tau)                       (first order)
///   v, w: R(tau) = sigma^2 (1 - beta tau / 2) exp(-beta tau)      (second order)
/// realised here as linear systems driven by unit white noise:
///   u:    x_dot = -beta x + sigma sqrt(2 beta) n,           y = x
///   v, w: x1_dot = x2, x2_dot = -beta^2 x1 - 2 beta x2 + n,  y = sigma / sqrt(beta) (beta^2 x1 + sqrt(3) beta x2)
/// (the second is the spec's H(s) = sigma sqrt(L/(pi V)) (1 + sqrt(3) L s / V) / (1 + L s / V)^2 up to
/// the spectral-density convention: its stationary variance is sigma^2 exactly). They are
/// discretised exactly for the substep h: x_{k+1} = Phi x_k + chol(Qd) n_k with Phi = e^{A h}
/// and Qd = int_0^h e^{A s} B B^T e^{A^T s} ds in closed form, and start from the stationary
/// distribution, so the sampled sequence has the continuous process's statistics at every h.
/// The gust is held over each substep and carried across steps.
///
/// Axes: u along world x, v along world y, w along world z: the mean wind is taken along x.
/// Low-altitude intensity form (h < 1000 ft, MIL-F-8785C figs. 10-11): h in ft, clipped at
/// 10 ft below (as JSBSim's FGWinds.cpp does), W20 the wind at 20 ft (light 15 kt, moderate
/// 30 kt, severe 45 kt):
///   L_w = h, L_u = L_v = h / (0.177 + 0.000823 h)^1.2,
///   sigma_w = 0.1 W20, sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4.
/// Where the anchors differ: JSBSim's FGWinds.cpp (ttMilspec) follows MIL-HDBK-1797 through a
/// forward-Euler recursion (x_k = (1 - T/tau) x_{k-1} + sigma sqrt(2T/tau) n), whose statistics
/// depend on the step; its ttTustin option uses the bilinear transform. RotorPy's
/// wind/dryden_utils.py uses a Tustin second-order filter for every axis (also u), driven by
/// uniform noise not scaled with the step (so sigma changes with dt), with V fixed at 1 m/s.

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "formation/fields.hpp"
#include "formation/random.hpp"
#include "formation/types.hpp"

namespace formation {

template <class Scalar> using Mat2 = Eigen::Matrix<Scalar, 2, 2>;
template <class Scalar> using Vec2 = Eigen::Matrix<Scalar, 2, 1>;

enum class TurbulenceIntensity { light, moderate, severe };

/// Dryden parameters of one turbulence component.
template <class Scalar> struct DrydenParams {
  Vec3<Scalar> sigma = Vec3<Scalar>::Ones();                ///< [su, sv, sw] [m/s]
  Vec3<Scalar> length_scale = Vec3<Scalar>::Constant(100);  ///< [Lu, Lv, Lw] [m]
  Scalar airspeed = 5;                                      ///< V [m/s]
};

/// A Dryden wind component's keys (`wind[i]`, type: dryden; fields.hpp).
template <class Scalar> constexpr auto fields(Tag<DrydenParams<Scalar>>) {
  using S = DrydenParams<Scalar>;
  return std::make_tuple(field("sigma", &S::sigma, rules::nonnegative, "m/s", "su, sv, sw")
                             .expecting("3 numbers >= 0 (m/s)"),
                         field("length_scale", &S::length_scale, rules::positive, "m", "Lu, Lv, Lw")
                             .expecting("3 numbers > 0 (m)"),
                         field("airspeed", &S::airspeed, rules::positive, "m/s", "V"));
}

/// MIL-F-8785C low-altitude sigma and length scales at `altitude` [m] (clipped to [10, 1000] ft).
template <class Scalar> void drydenLowAltitude(TurbulenceIntensity intensity, Scalar altitude,
                                               Vec3<Scalar>& sigma, Vec3<Scalar>& length_scale) {
  const double ft = 0.3048, knot = 1852.0 / 3600.0;
  const double h = std::min(1000.0, std::max(10.0, static_cast<double>(altitude) / ft));
  const double w20 = (intensity == TurbulenceIntensity::light      ? 15
                      : intensity == TurbulenceIntensity::moderate ? 30
                                                                   : 45) *
                     knot;
  const double k = 0.177 + 0.000823 * h;
  const double Lu = h / std::pow(k, 1.2) * ft, Lw = h * ft;
  const double sw = 0.1 * w20, su = sw / std::pow(k, 0.4);
  sigma = Vec3<Scalar>(Scalar(su), Scalar(su), Scalar(sw));
  length_scale = Vec3<Scalar>(Scalar(Lu), Scalar(Lu), Scalar(Lw));
}

namespace detail {
/// int_0^h t^n e^{-s t} dt for n = 0, 1, 2, accurate also for small s h (series of the tail).
inline double gammaIntegral(int n, double s, double h) {
  const double x = s * h;
  double fact = 1;
  for (int k = 2; k <= n; ++k) fact *= k;
  if (x < 1) {  // n!/s^{n+1} e^{-x} sum_{k > n} x^k / k!
    double term = 1, sum = 0;
    for (int k = 1; k <= n; ++k) term *= x / k;
    for (int k = n + 1; k < n + 40; ++k) {
      term *= x / k;
      sum += term;
    }
    return fact / std::pow(s, n + 1) * std::exp(-x) * sum;
  }
  double partial = 0, term = 1;
  for (int k = 0; k <= n; ++k) {
    partial += term;
    term *= x / (k + 1);
  }
  return fact / std::pow(s, n + 1) * (1 - std::exp(-x) * partial);
}
}  // namespace detail

/// The discretised filters of one component for the substep h (constant once built).
template <class Scalar> struct DrydenModel {
  Scalar a_u = 0, b_u = 0, sigma_u = 0;       ///< u: x' = a x + b n, stationary sigma
  Mat2<Scalar> phi[2], chol_q[2], chol_p[2];  ///< v, w: e^{Ah}, chol(Qd), chol(P)
  Vec2<Scalar> c[2];                          ///< v, w output rows

  static DrydenModel make(const DrydenParams<Scalar>& p, Scalar h) {
    DrydenModel m;
    const double V = p.airspeed, dh = h;
    const double bu = V / p.length_scale.x();
    m.a_u = Scalar(std::exp(-bu * dh));
    m.b_u = Scalar(p.sigma.x() * std::sqrt(-std::expm1(-2 * bu * dh)));
    m.sigma_u = p.sigma.x();
    for (int j = 0; j < 2; ++j) {
      const double L = p.length_scale[j + 1], sigma = p.sigma[j + 1], b = V / L;
      const double e = std::exp(-b * dh);
      Eigen::Matrix2d phi;
      phi << e * (1 + b * dh), e * dh, -b * b * dh * e, e * (1 - b * dh);
      const double s = 2 * b;
      const double I0 = detail::gammaIntegral(0, s, dh), I1 = detail::gammaIntegral(1, s, dh),
                   I2 = detail::gammaIntegral(2, s, dh);
      // e^{A t} B = e^{-bt} [t, 1 - b t]
      const double q11 = I2, q12 = I1 - b * I2, q22 = I0 - 2 * b * I1 + b * b * I2;
      const double l11 = std::sqrt(q11), l21 = q12 / l11,
                   l22 = std::sqrt(std::max(0.0, q22 - l21 * l21));
      Eigen::Matrix2d cq;
      cq << l11, 0, l21, l22;
      Eigen::Matrix2d cp;  // stationary covariance diag(1/(4 b^3), 1/(4 b))
      cp << std::sqrt(1 / (4 * b * b * b)), 0, 0, std::sqrt(1 / (4 * b));
      m.phi[j] = phi.cast<Scalar>();
      m.chol_q[j] = cq.cast<Scalar>();
      m.chol_p[j] = cp.cast<Scalar>();
      const double k = sigma / std::sqrt(b);
      m.c[j] = Vec2<Scalar>(Scalar(k * b * b), Scalar(k * std::sqrt(3.0) * b));
    }
    return m;
  }
};

/// The filters' state and the component's own random stream.
template <class Scalar> struct DrydenState {
  Scalar u = 0;
  Vec2<Scalar> x[2] = {Vec2<Scalar>::Zero(), Vec2<Scalar>::Zero()};
  NormalStream rng;

  /// Starts from the stationary distribution.
  void reset(const DrydenModel<Scalar>& m, std::uint64_t seed) {
    rng = NormalStream(seed);
    u = m.sigma_u * Scalar(rng());
    for (int j = 0; j < 2; ++j) x[j] = m.chol_p[j] * draw2();
  }

  /// Two draws in a fixed order (not as two arguments of one call, whose order is unspecified).
  Vec2<Scalar> draw2() {
    const Scalar a = Scalar(rng());
    const Scalar b = Scalar(rng());
    return Vec2<Scalar>(a, b);
  }

  /// Gust velocity now [m/s], world frame.
  Vec3<Scalar> output(const DrydenModel<Scalar>& m) const {
    return Vec3<Scalar>(u, m.c[0].dot(x[0]), m.c[1].dot(x[1]));
  }

  /// One substep.
  void advance(const DrydenModel<Scalar>& m) {
    u = m.a_u * u + m.b_u * Scalar(rng());
    for (int j = 0; j < 2; ++j) {
      x[j] = m.phi[j] * x[j] + m.chol_q[j] * draw2();
    }
  }
};

using DrydenParamsd = DrydenParams<double>;
using DrydenParamsf = DrydenParams<float>;

}  // namespace formation
