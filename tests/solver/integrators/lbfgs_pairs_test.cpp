// L-BFGS's two-loop recursion against the dense BFGS update it stands for: with the last m
// pairs, H = V_k^T H V_k + rho_k s_k s_k^T, V_k = I - rho_k y_k s_k^T, from H0 (Nocedal and
// Wright, (7.19)), applied in order oldest to newest.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "malha/solver/integrators/lbfgs_pairs.hpp"

namespace malha {
namespace {

constexpr int kRows = 7;  // vectors are kRows x 3, as the free rows of a surface
constexpr int kSize = 3 * kRows;

Eigen::VectorXd flat(const Eigen::MatrixXd& m) { return Eigen::Map<const Eigen::VectorXd>(m.data(), m.size()); }

struct Quadratic {
  Eigen::MatrixXd A;       // the Hessian the pairs sample, SPD
  Eigen::VectorXd h0_diag;  // H0 = diag(h0_diag)^-1
  std::mt19937 rng{11};

  Quadratic() {
    std::normal_distribution<double> n;
    Eigen::MatrixXd B(kSize, kSize);
    for (Eigen::Index i = 0; i < B.size(); ++i) B.data()[i] = n(rng);
    A = B * B.transpose() + kSize * Eigen::MatrixXd::Identity(kSize, kSize);
    h0_diag = A.diagonal();
  }
  Eigen::MatrixXd random() {
    std::normal_distribution<double> n;
    Eigen::MatrixXd v(kRows, 3);
    for (Eigen::Index i = 0; i < v.size(); ++i) v.data()[i] = n(rng);
    return v;
  }
  Eigen::MatrixXd times_A(const Eigen::MatrixXd& s) const {
    const Eigen::VectorXd y = A * flat(s);
    return Eigen::Map<const Eigen::MatrixXd>(y.data(), kRows, 3);
  }
};

// H q by the dense update over `s`, `y` (oldest first).
Eigen::VectorXd dense_bfgs(const Quadratic& f, const std::vector<Eigen::MatrixXd>& s, const std::vector<Eigen::MatrixXd>& y,
                           const Eigen::VectorXd& q) {
  Eigen::MatrixXd H = f.h0_diag.cwiseInverse().asDiagonal();
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(kSize, kSize);
  for (std::size_t k = 0; k < s.size(); ++k) {
    const Eigen::VectorXd sk = flat(s[k]), yk = flat(y[k]);
    const double rho = 1.0 / sk.dot(yk);
    const Eigen::MatrixXd V = I - rho * yk * sk.transpose();
    H = V.transpose() * H * V + rho * sk * sk.transpose();
  }
  return H * q;
}

Eigen::VectorXd two_loop(LbfgsPairs& pairs, const Quadratic& f, const Eigen::MatrixXd& g) {
  Eigen::MatrixXd q = g, r;
  const bool ok = pairs.apply_inverse(q, r, [&](const Eigen::MatrixXd& in, Eigen::MatrixXd& out) {
    out = in;
    for (Eigen::Index i = 0; i < out.size(); ++i) out.data()[i] /= f.h0_diag[i];
    return true;
  });
  EXPECT_TRUE(ok);
  return flat(r);
}

TEST(LbfgsPairs, TwoLoopEqualsTheDenseUpdateOverTheLastPairsAsTheRingWraps) {
  Quadratic f;
  constexpr int memory = 5;
  LbfgsPairs pairs(memory);
  std::vector<Eigen::MatrixXd> s, y;
  const Eigen::MatrixXd g = f.random();
  for (int k = 0; k < 12; ++k) {  // wraps the ring twice
    const Eigen::MatrixXd d = f.random(), g0 = f.random();
    const double step = 0.5 + 0.1 * k;
    // A pair from a step `step * d` between gradients g0 and g0 + A step d.
    ASSERT_TRUE(pairs.add(step, d, g0 + f.times_A(step * d), g0));
    s.push_back(step * d);
    y.push_back(f.times_A(step * d));
    if (s.size() > memory) {
      s.erase(s.begin());
      y.erase(y.begin());
    }
    ASSERT_EQ(pairs.size(), static_cast<int>(s.size()));
    const Eigen::VectorXd want = dense_bfgs(f, s, y, flat(g)), got = two_loop(pairs, f, g);
    EXPECT_LT((got - want).norm(), 1e-12 * want.norm()) << "after " << k + 1 << " pairs";
    // The secant condition of the newest pair: H y = s.
    const Eigen::VectorXd secant = two_loop(pairs, f, y.back());
    EXPECT_LT((secant - flat(s.back())).norm(), 1e-12 * flat(s.back()).norm());
  }
}

TEST(LbfgsPairs, APairOfNegativeCurvatureIsRefusedAndTheOthersStay) {
  Quadratic f;
  LbfgsPairs pairs(3);
  for (int k = 0; k < 3; ++k) {
    const Eigen::MatrixXd d = f.random();
    ASSERT_TRUE(pairs.add(1.0, d, f.times_A(d), Eigen::MatrixXd::Zero(kRows, 3)));
  }
  const Eigen::MatrixXd g = f.random();
  const Eigen::VectorXd before = two_loop(pairs, f, g);
  const Eigen::MatrixXd d = f.random();
  EXPECT_FALSE(pairs.add(1.0, d, -f.times_A(d), Eigen::MatrixXd::Zero(kRows, 3)));  // s.y < 0
  EXPECT_FALSE(pairs.add(1.0, d, Eigen::MatrixXd::Zero(kRows, 3), Eigen::MatrixXd::Zero(kRows, 3)));  // y = 0
  EXPECT_EQ(pairs.size(), 3);
  EXPECT_EQ(two_loop(pairs, f, g), before);  // bit for bit: the oldest pair was not overwritten
  pairs.clear();
  EXPECT_EQ(pairs.size(), 0);
  const Eigen::VectorXd plain = two_loop(pairs, f, g);
  EXPECT_LT((plain - flat(g).cwiseQuotient(f.h0_diag)).norm(), 1e-15 * plain.norm());
}

}  // namespace
}  // namespace malha
