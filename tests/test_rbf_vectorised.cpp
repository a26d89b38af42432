// The vectorised RBF estimator (rbf_estimator.hpp) against the straightforward scalar form
// it replaced, kept here as the reference: the hidden layer, the weight update and the
// estimate must be bit-identical (not merely close), in double and float, with a run-time
// and a compile-time neuron count, over long update sequences (the momentum path).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <random>

#include <formation/rbf_estimator.hpp>

using namespace formation;

namespace {

// The scalar reference: eqs. 11, 13, 14 and Algorithm 1's momentum, one neuron and one weight
// at a time, exactly as the library computed them before the vectorised form.
template <class Scalar, int N> void refHiddenLayer(const RbfParams<Scalar>& p, RbfState<Scalar, N>& st,
                                                   const Vec3<Scalar>& xi, const Vec3<Scalar>& xi_dot) {
  const Scalar inv_b2 = Scalar(1) / (p.b * p.b);
  for (Eigen::Index j = 0; j < st.h.size(); ++j) {
    const Scalar c = st.centers[j];
    const Scalar d2 = (xi.array() - c).square().sum() + (xi_dot.array() - c).square().sum();
    st.h[j] = std::exp(-d2 * inv_b2);
  }
}

template <class Scalar, int N> Vec3<Scalar> refOutput(const RbfState<Scalar, N>& st) {
  Vec3<Scalar> d = Vec3<Scalar>::Zero();
  for (Eigen::Index j = 0; j < st.h.size(); ++j) d += st.h[j] * st.W1.row(j).transpose();
  return d;
}

template <class Scalar, int N>
Vec3<Scalar> refUpdate(const RbfParams<Scalar>& p, RbfState<Scalar, N>& st, const Vec3<Scalar>& xi,
                       const Vec3<Scalar>& xi_dot, const Vec3<Scalar>& s) {
  refHiddenLayer(p, st, xi, xi_dot);
  const Scalar leak = p.eta * s.norm();
  for (Eigen::Index j = 0; j < st.h.size(); ++j) {
    for (Eigen::Index c = 0; c < 3; ++c) {
      const Scalar w1 = st.W1(j, c);
      const Scalar w_dot = p.a * (st.h[j] * s[c] - leak * w1);
      st.W1(j, c) = w1 + w_dot + p.beta * (w1 - st.W2(j, c));
      st.W2(j, c) = w1;
    }
  }
  return refOutput(st);
}

// Bitwise equality (so that -0 vs +0 or a NaN payload would count as a difference too).
template <class A, class B> bool sameBits(const A& a, const B& b) {
  if (a.size() != b.size()) return false;
  for (Eigen::Index k = 0; k < a.size(); ++k) {
    const auto x = a.data()[k], y = b.data()[k];
    if (std::memcmp(&x, &y, sizeof x) != 0) return false;
  }
  return true;
}

// Drives both forms with the same random states and sliding variables for `steps` updates,
// comparing every intermediate bit for bit. Returns the number of compared updates.
template <class Scalar, int N> int compareSequence(RbfParams<Scalar> p, std::uint32_t seed, int steps) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> pos(-20, 20), vel(-8, 8), surf(-3, 3);
  auto draw = [&](std::uniform_real_distribution<double>& d) {
    return Vec3<Scalar>(Scalar(d(gen)), Scalar(d(gen)), Scalar(d(gen)));
  };
  RbfState<Scalar, N> vec = rbfInit<Scalar, N>(p, seed), ref = rbfInit<Scalar, N>(p, seed);
  int compared = 0;
  for (int k = 0; k < steps; ++k) {
    // A slowly moving state, as in flight, with a jump now and then.
    const Vec3<Scalar> xi = k % 97 == 0 ? draw(pos) : Vec3<Scalar>(draw(pos) * Scalar(0.05));
    const Vec3<Scalar> xi_dot = draw(vel), s = draw(surf);
    const Vec3<Scalar> d_vec = rbfUpdate(p, vec, xi, xi_dot, s);
    const Vec3<Scalar> d_ref = refUpdate(p, ref, xi, xi_dot, s);
    if (!sameBits(vec.h, ref.h) || !sameBits(vec.W1, ref.W1) || !sameBits(vec.W2, ref.W2) || !sameBits(d_vec, d_ref)) {
      FAIL_CHECK("first difference at update " << k << ": D_hat " << d_vec.transpose() << " vs " << d_ref.transpose());
      return compared;
    }
    ++compared;
  }
  return compared;
}

}  // namespace

TEST_CASE("Vectorised RBF hidden layer, update and estimate are bit-identical to the scalar form", "[rbf][vectorised]") {
  RbfParams<double> pd;  // the published values: 50 neurons, a 0.2, b 20 sqrt(2), eta 0.2, beta 0.3
  CHECK(compareSequence<double, Eigen::Dynamic>(pd, 1, 3000) == 3000);
  CHECK(compareSequence<double, 50>(pd, 2, 3000) == 3000);
  RbfParams<float> pf;
  CHECK(compareSequence<float, Eigen::Dynamic>(pf, 3, 3000) == 3000);
  CHECK(compareSequence<float, 50>(pf, 4, 3000) == 3000);

  // Other sizes: odd counts (a packet tail), one neuron, Table 2's printed a and b.
  RbfParams<double> other;
  other.a = 0.1;
  other.b = 10;
  for (int m : {1, 3, 7, 49, 64, 101}) {
    other.neurons = m;
    CHECK(compareSequence<double, Eigen::Dynamic>(other, 10 + static_cast<std::uint32_t>(m), 500) == 500);
  }
  RbfParams<float> otherf;
  otherf.neurons = 13;
  CHECK(compareSequence<float, Eigen::Dynamic>(otherf, 5, 500) == 500);
  other.neurons = 7;
  CHECK(compareSequence<double, 7>(other, 6, 500) == 500);
}

TEST_CASE("Vectorised RBF update allocates nothing with a run-time neuron count", "[rbf][vectorised][alloc]") {
  RbfParams<double> p;
  auto st = rbfInit<double>(p, 1);
  const Vec3<double> xi(1, 2, 3), xi_dot(0.1, 0.2, 0.3), s(0.3, -0.2, 0.1);
  Eigen::internal::set_is_malloc_allowed(false);
  Vec3<double> d = Vec3<double>::Zero();
  for (int k = 0; k < 10; ++k) d += rbfUpdate(p, st, xi, xi_dot, s);
  Eigen::internal::set_is_malloc_allowed(true);
  CHECK(d.allFinite());
  // W2 holds the weights before the last update: one more update from (W1, W2) by hand.
  const Eigen::MatrixXd W1 = st.W1, W2 = st.W2;
  rbfUpdate(p, st, xi, xi_dot, s);
  CHECK(sameBits(st.W2, W1));
  CHECK_FALSE(sameBits(st.W1, W2));
}
