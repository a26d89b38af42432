#pragma once
/// \file robust_rbf.hpp
/// The robust RBF estimator and `rbf_bsmc_robust`, BSMC with it: the paper's network
/// (the same hidden layer, eq. 11, the same centres and width) with the remedies that
/// adaptive estimators need in a real loop, each an option (docs/robustness.md):
///
///  1. Normalised learning rate as a bandwidth (`bandwidth`, rad/s), and the signal that
///     drives it (`learning`):
///       W <- W + dt * bandwidth * h eps^T / (|h|^2 + delta)
///     so that, with h frozen, D_hat_dot = bandwidth * eps, whatever the number of active
///     neurons (normalised gradient, Ioannou & Sun, Robust Adaptive Control, 1996, sec. 4.3.4;
///     the paper's eq. 14 rate a |h|^2 depends on how many neurons are active).
///     `learning: prediction` (default): eps is the prediction error of the velocity model,
///       eps = (v_k - v_{k-1}) / dt - a_{k-1} - D_hat_{k-1}   (= D - D_hat up to noise),
///       with a the acceleration the vehicle was given: D_hat_dot = bandwidth (D - D_hat), a
///       first-order estimate whose pole does not depend on the position gains (the
///       prediction-error half of composite adaptation: Slotine & Li 1989; Neural-Fly,
///       O'Connell et al., Science Robotics 2022, adapts on the same residual force).
///     `learning: tracking`: eps = c1 sg(s) + c2 s, the reaching term of eq. 13 (the paper's
///       driving signal, normalised). In the loop it equals D - D_hat - s_dot, so
///       [s; D - D_hat] has the poles of l^2 + k l + bandwidth k (k the reaching slope: c2 outside
///       the boundary layer): well damped only while bandwidth < k / 4.
///     `learning: composite`: the sum of both.
///     Default bandwidth: the rule of estimator.hpp (attitude bandwidth / 5, at most 0.1 / dt).
///  2. Initial weights (`initial_weights`, default zero): the paper's uniform [0, 1) weights
///     are a bias of sum(h) ~ 10 m/s^2 per axis at the start.
///  3. Bound (`bound`, m/s^2 per axis, default the disturbance the vehicle can reject,
///     estimator.hpp rejectableDisturbance): after each update the weight column is projected
///     onto |h . W_c| <= bound_c (minimum-norm correction along h: parameter projection,
///     Ioannou & Sun sec. 8.5.4), so the estimate never leaves the bound.
///  4. Leakage (`leakage`, 1/s, default bandwidth / 100: sigma-modification, Ioannou &
///     Kokotovic 1983) and a dead zone (`dead_zone`, m/s on |s|, default 0: no adaptation while
///     |s| is within the noise, Peterson & Narendra 1982).
///  5. Anti-windup (`anti_windup`, default on): while the last U exceeded what the vehicle
///     could give (input.saturation != 0), the part of the update that would push U further
///     into the saturated direction is removed (conditional integration; the adaptive form of
///     Farrell & Polycarpou, Adaptive Approximation Based Control, 2006, sec. 6.5).
///  6. Boundary layer (`boundary_layer`, m/s, replaces gains.position.epsilon; default the rule
///     of estimator.hpp: c2 + c1 / epsilon <= attitude bandwidth / 4): the reaching law's slope
///     stays below what the attitude loop can follow (the time-scale separation of dynamic
///     surface control, Swaroop et al. 2000; boundary-layer sliding mode, Slotine 1984).
/// The last remedy, command filtering of the virtual controls, is the attitude loop's
/// command filter and saturation-aware design (attitude_control.hpp, robust_attitude.hpp).

#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "formation/bsmc_position.hpp"
#include "formation/estimator.hpp"
#include "formation/rbf_estimator.hpp"

namespace formation {

enum class RbfLearning { prediction, tracking, composite };

/// Parameters of the robust RBF estimator. A value <= 0 for `bandwidth`, `leakage` or a
/// negative `bound` means "derive it" (robustRbfDerive / deriveDefaults).
template <class Scalar> struct RobustRbfParams {
  int neurons = 50;                       ///< m, as the paper
  Scalar b = Scalar(28.284271247461902);  ///< width, as the paper's code
  Scalar center_range = 15;               ///< centres linspace(-r, r, m), as the paper
  Scalar bandwidth = 0;                   ///< [rad/s]; 0: the rule
  Scalar leakage = -1;                    ///< [1/s]; < 0: bandwidth / 100; 0: none
  Scalar dead_zone = 0;                   ///< on |s| [m/s]; 0: none
  Vec3<Scalar> bound =
      Vec3<Scalar>::Constant(-1);  ///< [m/s^2] per axis; < 0: rejectable disturbance
  bool use_bound = true;
  bool anti_windup = true;
  RbfInitialWeights initial_weights = RbfInitialWeights::zero;
  RbfLearning learning = RbfLearning::prediction;
  Scalar boundary_layer = 0;    ///< the position loop's epsilon [m/s]; 0: the rule
  Scalar delta = Scalar(1e-6);  ///< keeps the normalisation finite far from every centre

  /// Fills every derived value from the loops and the vehicle.
  void derive(const LoopContext<Scalar>& c) {
    if (!(bandwidth > 0)) bandwidth = estimatorBandwidthRule(c);
    if (!(boundary_layer > 0)) boundary_layer = boundaryLayerRule(c);
    if (leakage < 0) leakage = bandwidth / Scalar(100);
    const Vec3<Scalar> r = rejectableDisturbance(c);
    for (int k = 0; k < 3; ++k)
      if (bound[k] < 0) bound[k] = r[k];
  }
};

/// `gains.rbf_robust`: the keys of RobustRbfParams (fields.hpp). The `auto` values (bandwidth,
/// leakage, boundary_layer, bound) and the choices are read, written and checked by hand;
/// delta is no scenario key. The echo writes boundary_layer after dead_zone.
template <class Scalar> constexpr auto fields(Tag<RobustRbfParams<Scalar>>) {
  using S = RobustRbfParams<Scalar>;
  return std::make_tuple(
      field("neurons", &S::neurons, rules::rbf_neurons, "", "m, hidden neurons"),
      field("b", &S::b, rules::positive, "", "width, eq. 11 (as the paper's code)"),
      field("center_range", &S::center_range, rules::positive, "m and m/s",
            "r: centres linspace(-r, r, m)"),
      field("bandwidth", &S::bandwidth, rules::nonnegative, "rad/s",
            "auto: min(attitude bandwidth / 5, 0.1 / dt)")
          .byHand(),
      field("leakage", &S::leakage, rules::finite, "1/s", "auto: bandwidth / 100; 0: none")
          .byHand(),
      field("dead_zone", &S::dead_zone, rules::nonnegative, "m/s", "dead zone on |s|; 0: none"),
      field("bound", &S::bound, rules::positive, "m/s^2",
            "per axis (one number: every axis); auto: the disturbance the vehicle can reject")
          .byHand(),
      field("use_bound", &S::use_bound, "", "project the estimate onto the bound"),
      field("anti_windup", &S::anti_windup, "", "conditional integration while U saturates"),
      field("initial_weights", &S::initial_weights, "", "uniform or zero").byHand(),
      field("learning", &S::learning, "", "prediction, tracking or composite").byHand(),
      field("boundary_layer", &S::boundary_layer, rules::nonnegative, "m/s",
            "the position loop's epsilon, replaces gains.position.epsilon; auto: the rule")
          .byHand()
          .echoAfter("dead_zone"));
}

template <class Scalar, int Neurons = Eigen::Dynamic> struct RobustRbfState {
  RbfState<Scalar, Neurons> net;  ///< weights (net.W1; W2 unused), hidden layer, centres
  Vec3<Scalar> D_hat = Vec3<Scalar>::Zero();  ///< the last estimate [m/s^2]
  Vec3<Scalar> last_velocity = Vec3<Scalar>::Zero();
  Vec3<Scalar> last_U = Vec3<Scalar>::Zero();  ///< used when the applied acceleration is not given
  bool started = false;                        ///< a previous velocity exists
};

template <class Scalar_, int Neurons = Eigen::Dynamic> struct RobustRbfEstimator {
  using Scalar = Scalar_;
  using Params = RobustRbfParams<Scalar>;
  using State = RobustRbfState<Scalar, Neurons>;
  static constexpr bool has_estimate = true;
  static constexpr const char* controller_name = "rbf_bsmc_robust";

  static RbfParams<Scalar> network(const Params& p) {
    RbfParams<Scalar> n;
    n.neurons = p.neurons;
    n.b = p.b;
    n.center_range = p.center_range;
    n.initial_weights = p.initial_weights;
    return n;
  }

  static State init(const Params& p, std::uint64_t seed) {
    State st;
    st.net = rbfInit<Scalar, Neurons>(network(p), seed);
    return st;
  }

  static Vec3<Scalar> update(const Params& p, State& st, const EstimatorInput<Scalar>& in) {
    RbfState<Scalar, Neurons>& net = st.net;
    rbfHiddenLayer(network(p), net, in.position, in.velocity);  // eq. 11
    const Scalar hh = net.h.squaredNorm();
    // Remedy 1: the learning signal.
    Vec3<Scalar> sigma = Vec3<Scalar>::Zero();
    if (p.learning != RbfLearning::tracking && st.started) {
      const Vec3<Scalar> a = in.applied_valid ? in.applied_acceleration : st.last_U;
      sigma = (in.velocity - st.last_velocity) / in.dt - a - st.D_hat;  // prediction error
    }
    if (p.learning != RbfLearning::prediction) sigma += in.reaching;
    st.last_velocity = in.velocity;
    st.started = true;
    // Remedy 4b, dead zone; 5, anti-windup on the driving signal.
    if (p.dead_zone > 0 && in.s.norm() <= p.dead_zone) sigma.setZero();
    if (p.anti_windup) {
      const Scalar n2 = in.saturation.squaredNorm();
      if (n2 > 0) {
        // U moves by -dD_hat ~ -sigma: drop sigma's part along -saturation (further into it).
        const Scalar along = sigma.dot(in.saturation);
        if (along < 0) sigma -= (along / n2) * in.saturation;
      }
    }
    // Remedy 1: normalised update at the bandwidth; 4a: leakage.
    const Scalar gain = in.dt * p.bandwidth / (hh + p.delta);
    const Scalar keep = Scalar(1) - in.dt * p.leakage;
    Vec3<Scalar> d = Vec3<Scalar>::Zero();
    const Vec3<Scalar> g_sigma = gain * sigma;
    for (Eigen::Index j = 0; j < net.h.size(); ++j) {
      const Scalar hj = net.h[j];
      for (Eigen::Index c = 0; c < 3; ++c) {
        const Scalar w = keep * net.W1(j, c) + hj * g_sigma[c];
        net.W1(j, c) = w;
        d[c] += hj * w;
      }
    }
    // Remedy 3: projection of each column onto |h . W_c| <= bound_c.
    if (p.use_bound && hh > 0) {
      for (int c = 0; c < 3; ++c) {
        const Scalar lim = p.bound[c];
        if (std::abs(d[c]) > lim) {
          const Scalar target = d[c] > 0 ? lim : -lim;
          const Scalar k = (target - d[c]) / hh;
          for (Eigen::Index j = 0; j < net.h.size(); ++j) net.W1(j, c) += k * net.h[j];
          d[c] = target;
        }
      }
    }
    st.D_hat = d;
    return d;
  }
  static void commit(const Params&, State& st, const Vec3<Scalar>& U) { st.last_U = U; }
};

/// rbf_bsmc_robust: the paper's BSMC position loop with the robust RBF estimate.
template <class Scalar, int Neurons = Eigen::Dynamic> using RbfBsmcRobustController =
    BsmcWithEstimator<Scalar, RobustRbfEstimator<Scalar, Neurons>>;

using RbfBsmcRobustd = RbfBsmcRobustController<double>;
using RbfBsmcRobustf = RbfBsmcRobustController<float>;

}  // namespace formation
