#pragma once
/// \file rbf_estimator.hpp
/// The RBF neural-network disturbance estimator of the paper (eqs. 11-14, Algorithm 1).
///
///   h_j   = exp(-(|xi - mu1_j|^2 + |xi_dot - mu2_j|^2) / b^2)          (eq. 11)
///   D_hat = W_hat^T h                                                 (eq. 13)
///   W_dot = a (h s^T - eta |s| W_hat)                                 (eq. 14)
///   W = W1 + W_dot + beta (W1 - W2),  W2 = W1,  W1 = W                (Algorithm 1, momentum)
///
/// One update per position-loop step, no dt factor (a discrete update, as Algorithm 1), unless
/// `update` is RbfUpdate::per_stage (see there): three updates a step, as the authors' Simulink
/// model applies one at each stage of its third-order fixed-step solver.
/// Centres: neuron j sits at (c_j, c_j, c_j) for both position and velocity, with
/// c = linspace(-center_range, center_range, neurons) (Table 2: mu2 = mu1).
/// D_hat is an acceleration [m/s^2]; the force estimate is m D_hat.
///
/// The weights live in RbfState, owned by the caller: no global state (the authors' MATLAB
/// keeps them in globals). `Neurons` may be fixed at compile time; with Eigen::Dynamic the
/// matrices are sized once by rbfInit and update() allocates nothing.

#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "formation/fields.hpp"
#include "formation/random.hpp"
#include "formation/types.hpp"

namespace formation {

enum class RbfInitialWeights { uniform, zero };

/// How often the weights are updated (`gains.rbf.update`).
///
/// - `per_step`: once per position-loop step, Algorithm 1 as printed.
/// - `per_stage`: three updates per position-loop step, as the authors' Simulink model does. Its
///   RBF block runs at every stage of the fixed-step third-order solver (ode3, Bogacki-Shampine:
///   stages at t, t + dt/2 and t + 3 dt/4, weights 2/9, 1/3 and 4/9 in the step's increment) and
///   each run applies the weight update; the estimate of each stage enters that stage's
///   derivative. This project's position loop samples the state once per dt and holds its output
///   over the step (the plant integrates underneath, with its own integrator and substeps), so the
///   three updates all see the step's sample: the same hidden layer h and sliding variable s,
///   the weight update and its momentum applied three times in a row. The estimate used over the
///   step is the solver's weighted mean of the three stage estimates,
///     D_hat = 2/9 W(1)^T h + 1/3 W(2)^T h + 4/9 W(3)^T h,
///   which is what ode3's step applies to the velocity when U is linear in D_hat and the stage
///   states are the step's sample (the ideal inner loop, xi_dd = U + d/m). What is reproduced: the
///   number of updates per step, their order, their momentum and the solver's weighting of the
///   stage estimates. What is not: the states the Simulink stages see (the half- and
///   three-quarter-step predictions), since the controller here is not integrated with the plant.
enum class RbfUpdate { per_step, per_stage };

/// RBF parameters. Defaults: the authors' code, the values behind the published figures
/// (Table 2 prints a = 0.1 and b = 10; see config/as_printed/).
template <class Scalar> struct RbfParams {
  int neurons = 50;                       ///< m, hidden neurons
  Scalar a = Scalar(0.2);                 ///< learning rate (Table 2: 0.1)
  Scalar b = Scalar(28.284271247461902);  ///< width, paper form exp(-(..)/b^2); code: 2*20^2 = b^2
  Scalar eta = Scalar(0.2);               ///< leakage (e-modification) gain
  Scalar beta = Scalar(0.3);              ///< momentum factor (code; not given in the paper)
  Scalar center_range = 15;               ///< r: centres linspace(-r, r, m) [m and m/s]
  RbfInitialWeights initial_weights =
      RbfInitialWeights::uniform;  ///< uniform in [0, 1), as the code
  RbfUpdate update =
      RbfUpdate::per_step;  ///< updates per step: Algorithm 1's one, or one per solver stage
};

/// `gains.rbf`: the keys of RbfParams (fields.hpp); the choices initial_weights and update are
/// read and written by hand.
template <class Scalar> constexpr auto fields(Tag<RbfParams<Scalar>>) {
  using S = RbfParams<Scalar>;
  return std::make_tuple(
      field("neurons", &S::neurons, rules::rbf_neurons, "", "m, hidden neurons"),
      field("a", &S::a, rules::positive, "", "learning rate, eq. 14 (Table 2: 0.1)"),
      field("b", &S::b, rules::positive, "",
            "width, eq. 11 exp(-(..)/b^2) (the authors' code: 20 sqrt 2)"),
      field("eta", &S::eta, rules::nonnegative, "", "leakage (e-modification) gain, eq. 14"),
      field("beta", &S::beta, rules::momentum, "",
            "momentum factor, Algorithm 1 (the authors' code; not in the paper)"),
      field("center_range", &S::center_range, rules::positive, "m and m/s",
            "r: centres linspace(-r, r, m)"),
      field("initial_weights", &S::initial_weights, "",
            "uniform (in [0, 1), as the authors' code) or zero")
          .byHand(),
      field("update", &S::update, "",
            "per_step (Algorithm 1) or per_stage (one update per solver stage)")
          .byHand());
}

template <class Scalar, int Neurons = Eigen::Dynamic> struct RbfState {
  using Weights = Eigen::Matrix<Scalar, Neurons, 3>;
  using Column = Eigen::Matrix<Scalar, Neurons, 1>;
  Weights W1;      ///< current weights W_hat (Algorithm 1's W1)
  Weights W2;      ///< previous weights (Algorithm 1's W2)
  Column h;        ///< hidden layer output of the last update
  Column centers;  ///< c_j
};

/// Sizes the state and draws the initial weights (W1 = W2 = W0, Algorithm 1 lines 3-4).
template <class Scalar, int Neurons = Eigen::Dynamic>
RbfState<Scalar, Neurons> rbfInit(const RbfParams<Scalar>& p, std::uint64_t seed) {
  RbfState<Scalar, Neurons> st;
  const Eigen::Index m = p.neurons;
  st.W1.resize(m, 3);
  st.h.setZero(m);
  st.centers.resize(m);
  for (Eigen::Index j = 0; j < m; ++j)
    st.centers[j] = m == 1
                        ? Scalar(0)
                        : -p.center_range + Scalar(2) * p.center_range * Scalar(j) / Scalar(m - 1);
  if (p.initial_weights == RbfInitialWeights::zero) {
    st.W1.setZero();
  } else {
    Random rng(seed);
    // Column-major fill, like MATLAB's rand(m, 3).
    for (Eigen::Index c = 0; c < 3; ++c)
      for (Eigen::Index j = 0; j < m; ++j) st.W1(j, c) = Scalar(rng.uniform());
  }
  st.W2 = st.W1;
  return st;
}

namespace detail {
/// The order in which Eigen sums a 3-vector, `v.sum()`, for this scalar type and build: with a
/// two-wide packet (double on SSE2 or AVX) it adds (v0 + v1) + v2, otherwise (float, or no
/// vectorisation) v0 + (v1 + v2). The vectorised hidden layer follows the same order.
template <class Scalar> constexpr bool kSum3PairFirst =
    Eigen::internal::unpacket_traits<
        typename Eigen::internal::find_best_packet<Scalar, 3>::type>::size == 2;
}  // namespace detail

/// Hidden layer, eq. 11, written into st.h.
///
/// Vectorised over the neurons: the squared distances are one Eigen array expression over
/// the centres (packed subtract/multiply/add), then one std::exp per neuron. Every neuron's
/// value is computed with the same operations in the same order as the scalar form
///   d2_j = |xi - c_j|^2 + |xi_dot - c_j|^2  (each a 3-term sum in Eigen's order, see
///   detail::kSum3PairFirst),  h_j = exp(-d2_j / b^2)
/// so the result is bit-identical to it (tests/test_rbf_vectorised.cpp keeps that form as the
/// reference). The exponentials stay the C library's: a vectorised exp (Eigen's, libmvec)
/// rounds differently, which would move every published number.
template <class Scalar, int Neurons>
void rbfHiddenLayer(const RbfParams<Scalar>& p, RbfState<Scalar, Neurons>& st,
                    const NonDeducedT<Vec3<Scalar>>& xi, const NonDeducedT<Vec3<Scalar>>& xi_dot) {
  const Scalar inv_b2 = Scalar(1) / (p.b * p.b);
  const auto c = st.centers.array();
  if constexpr (detail::kSum3PairFirst<Scalar>) {
    st.h.array() =
        -((((xi.x() - c).square() + (xi.y() - c).square()) + (xi.z() - c).square()) +
          (((xi_dot.x() - c).square() + (xi_dot.y() - c).square()) + (xi_dot.z() - c).square())) *
        inv_b2;
  } else {
    st.h.array() =
        -(((xi.x() - c).square() + ((xi.y() - c).square() + (xi.z() - c).square())) +
          ((xi_dot.x() - c).square() + ((xi_dot.y() - c).square() + (xi_dot.z() - c).square()))) *
        inv_b2;
  }
  Scalar* h = st.h.data();
  for (Eigen::Index j = 0, m = st.h.size(); j < m; ++j) h[j] = std::exp(h[j]);
}

/// Current estimate D_hat = W1^T h (eq. 13) for the hidden layer in st.h [m/s^2]. Each
/// component is accumulated over the neurons in order (j = 0, 1, ...), as the scalar form.
template <class Scalar, int Neurons> Vec3<Scalar> rbfOutput(const RbfState<Scalar, Neurons>& st) {
  const Eigen::Index m = st.h.size();
  const Scalar* h = st.h.data();
  const Scalar* w0 = st.W1.data();  // column-major: column c starts at c * m
  const Scalar* w1 = w0 + m;
  const Scalar* w2 = w1 + m;
  Scalar d0 = 0, d1 = 0, d2 = 0;
  for (Eigen::Index j = 0; j < m; ++j) {
    d0 += h[j] * w0[j];
    d1 += h[j] * w1[j];
    d2 += h[j] * w2[j];
  }
  return Vec3<Scalar>(d0, d1, d2);
}

namespace detail {
/// Eq. 14 and the momentum step, once, on the hidden layer already in st.h. One pass over the 3m
/// weights, which the compiler turns into packed arithmetic (no dependence between weights):
///   W_new = W1 + a (h s_c - eta |s| W1) + beta (W1 - W2),  W2 = W1,  W1 = W_new.
template <class Scalar, int Neurons> void rbfWeightStep(const RbfParams<Scalar>& p,
                                                        RbfState<Scalar, Neurons>& st,
                                                        const Vec3<Scalar>& s, Scalar leak) {
  const Scalar a = p.a, beta = p.beta;
  const Eigen::Index m = st.h.size();
  const Scalar* h = st.h.data();
  for (Eigen::Index c = 0; c < 3; ++c) {
    Scalar* __restrict w1 = st.W1.data() + c * m;  // column-major: column c
    Scalar* __restrict w2 = st.W2.data() + c * m;
    const Scalar sc = s[c];
    for (Eigen::Index j = 0; j < m; ++j) {
      const Scalar w = w1[j];
      const Scalar w_dot = a * (h[j] * sc - leak * w);  // eq. 14
      w1[j] = w + w_dot + beta * (w - w2[j]);           // momentum step
      w2[j] = w;
    }
  }
}
}  // namespace detail

/// One Algorithm 1 step: hidden layer at (xi, xi_dot), the weight update with the sliding
/// variable s, then the estimate with the new weights [m/s^2].
///
/// With `p.update == RbfUpdate::per_stage` the weight update runs three times on the same
/// hidden layer and s, and the estimate is the ode3 solver's weighted mean of the estimates
/// after each (2/9, 1/3, 4/9; RbfUpdate). Nothing is allocated in either mode.
template <class Scalar, int Neurons>
Vec3<Scalar> rbfUpdate(const RbfParams<Scalar>& p, RbfState<Scalar, Neurons>& st,
                       const NonDeducedT<Vec3<Scalar>>& xi, const NonDeducedT<Vec3<Scalar>>& xi_dot,
                       const NonDeducedT<Vec3<Scalar>>& s) {
  rbfHiddenLayer(p, st, xi, xi_dot);
  const Scalar leak = p.eta * s.norm();
  detail::rbfWeightStep(p, st, Vec3<Scalar>(s), leak);
  if (p.update != RbfUpdate::per_stage) return rbfOutput(st);
  const Vec3<Scalar> d1 = rbfOutput(st);
  detail::rbfWeightStep(p, st, Vec3<Scalar>(s), leak);
  const Vec3<Scalar> d2 = rbfOutput(st);
  detail::rbfWeightStep(p, st, Vec3<Scalar>(s), leak);
  const Vec3<Scalar> d3 = rbfOutput(st);
  return (Scalar(2) / Scalar(9)) * d1 + (Scalar(1) / Scalar(3)) * d2 + (Scalar(4) / Scalar(9)) * d3;
}

}  // namespace formation
