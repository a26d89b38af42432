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

/// Hidden layer, eq. 11, written into st.h.
template <class Scalar, int Neurons>
void rbfHiddenLayer(const RbfParams<Scalar>& p, RbfState<Scalar, Neurons>& st, const NonDeducedT<Vec3<Scalar>>& xi,
                    const NonDeducedT<Vec3<Scalar>>& xi_dot) {
  const Scalar inv_b2 = Scalar(1) / (p.b * p.b);
  for (Eigen::Index j = 0; j < st.h.size(); ++j) {
    const Scalar c = st.centers[j];
    const Scalar d2 = (xi.array() - c).square().sum() + (xi_dot.array() - c).square().sum();
    st.h[j] = std::exp(-d2 * inv_b2);
  }
}

/// Current estimate D_hat = W1^T h (eq. 13) for the hidden layer in st.h [m/s^2].
template <class Scalar, int Neurons> Vec3<Scalar> rbfOutput(const RbfState<Scalar, Neurons>& st) {
  Vec3<Scalar> d = Vec3<Scalar>::Zero();
  for (Eigen::Index j = 0; j < st.h.size(); ++j) d += st.h[j] * st.W1.row(j).transpose();
  return d;
}

/// One Algorithm 1 step: hidden layer at (xi, xi_dot), the weight update with the sliding
/// variable s, then the estimate with the new weights [m/s^2].
template <class Scalar, int Neurons>
Vec3<Scalar> rbfUpdate(const RbfParams<Scalar>& p, RbfState<Scalar, Neurons>& st, const NonDeducedT<Vec3<Scalar>>& xi,
                       const NonDeducedT<Vec3<Scalar>>& xi_dot, const NonDeducedT<Vec3<Scalar>>& s) {
  rbfHiddenLayer(p, st, xi, xi_dot);
  const Scalar leak = p.eta * s.norm();
  for (Eigen::Index j = 0; j < st.h.size(); ++j) {
    for (Eigen::Index c = 0; c < 3; ++c) {
      const Scalar w1 = st.W1(j, c);
      const Scalar w_dot = p.a * (st.h[j] * s[c] - leak * w1);  // eq. 14
      st.W1(j, c) = w1 + w_dot + p.beta * (w1 - st.W2(j, c));  // momentum step
      st.W2(j, c) = w1;
    }
  }
  return rbfOutput(st);
}

}  // namespace formation
