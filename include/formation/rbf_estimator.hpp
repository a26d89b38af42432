#pragma once
/// \file rbf_estimator.hpp
/// The RBF neural-network disturbance estimator of the paper (eqs. 11-14, Algorithm 1).
///
///   h_j   = exp(-(|xi - mu1_j|^2 + |xi_dot - mu2_j|^2) / b^2)          (eq. 11)
///   D_hat = W_hat^T h                                                 (eq. 13)
///   W_dot = a (h s^T - eta |s| W_hat)                                 (eq. 14)
///   W = W1 + W_dot + beta (W1 - W2),  W2 = W1,  W1 = W                (Algorithm 1, momentum)
///
/// One update per position-loop step, no dt factor (a discrete update, as Algorithm 1).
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

#include "formation/random.hpp"
#include "formation/types.hpp"

namespace formation {

enum class RbfInitialWeights { uniform, zero };

/// RBF parameters. Defaults: the authors' code, the values behind the published figures
/// (Table 2 prints a = 0.1 and b = 10; see config/as_printed/).
template <class Scalar> struct RbfParams {
  int neurons = 50;                                 ///< m, hidden neurons
  Scalar a = Scalar(0.2);                           ///< learning rate (Table 2: 0.1)
  Scalar b = Scalar(28.284271247461902);            ///< width, paper form exp(-(..)/b^2); code: 2*20^2 = b^2
  Scalar eta = Scalar(0.2);                         ///< leakage (e-modification) gain
  Scalar beta = Scalar(0.3);                        ///< momentum factor (code; not given in the paper)
  Scalar center_range = 15;                         ///< r: centres linspace(-r, r, m) [m and m/s]
  RbfInitialWeights initial_weights = RbfInitialWeights::uniform;  ///< uniform in [0, 1), as the code
};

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
    st.centers[j] = m == 1 ? Scalar(0) : -p.center_range + Scalar(2) * p.center_range * Scalar(j) / Scalar(m - 1);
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
template <class Scalar>
constexpr bool kSum3PairFirst =
    Eigen::internal::unpacket_traits<typename Eigen::internal::find_best_packet<Scalar, 3>::type>::size == 2;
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
void rbfHiddenLayer(const RbfParams<Scalar>& p, RbfState<Scalar, Neurons>& st, const NonDeducedT<Vec3<Scalar>>& xi,
                    const NonDeducedT<Vec3<Scalar>>& xi_dot) {
  const Scalar inv_b2 = Scalar(1) / (p.b * p.b);
  const auto c = st.centers.array();
  if constexpr (detail::kSum3PairFirst<Scalar>) {
    st.h.array() = -((((xi.x() - c).square() + (xi.y() - c).square()) + (xi.z() - c).square()) +
                     (((xi_dot.x() - c).square() + (xi_dot.y() - c).square()) + (xi_dot.z() - c).square())) *
                   inv_b2;
  } else {
    st.h.array() = -(((xi.x() - c).square() + ((xi.y() - c).square() + (xi.z() - c).square())) +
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

/// One Algorithm 1 step: hidden layer at (xi, xi_dot), the weight update with the sliding
/// variable s, then the estimate with the new weights [m/s^2].
///
/// The update (eq. 14 and the momentum step) is one pass over the 3m weights, which the
/// compiler turns into packed arithmetic (no dependence between weights):
///   W_new = W1 + a (h s_c - eta |s| W1) + beta (W1 - W2),  W2 = W1,  W1 = W_new.
template <class Scalar, int Neurons>
Vec3<Scalar> rbfUpdate(const RbfParams<Scalar>& p, RbfState<Scalar, Neurons>& st, const NonDeducedT<Vec3<Scalar>>& xi,
                       const NonDeducedT<Vec3<Scalar>>& xi_dot, const NonDeducedT<Vec3<Scalar>>& s) {
  rbfHiddenLayer(p, st, xi, xi_dot);
  const Scalar leak = p.eta * s.norm();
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
      w1[j] = w + w_dot + beta * (w - w2[j]);          // momentum step
      w2[j] = w;
    }
  }
  return rbfOutput(st);
}

}  // namespace formation
