// The physical metric makes a curved grid one material everywhere (MODEL.md section 6): a free
// sphere under uniform pressure inflates into a sphere of the radius the membrane's tension
// law predicts; the paper's parametric sums do not.
#include <gtest/gtest.h>

#include <cmath>

#include "solver/simulation.hpp"
#include "tests/solver/problems.hpp"

namespace malha {
namespace {

struct Inflated {
  double spread, mean;  // (max - min) / mean of the node radii, and their mean
};

Inflated inflate(int rows, int cols, const char* metric) {
  const std::string json = R"({"surface": {"kind": "sphere", "rows": )" + std::to_string(rows) + R"(, "cols": )" +
                           std::to_string(cols) + R"(, "radius": 0.5},
    "material": {"eta": 1.0, "density": 1.0, "damping": 4.0, "metric": ")" + metric + R"("},
    "gravity": [0, 0, 0], "pressure": 1.0, "dt": 0.004})";
  const auto p = testing::problem_from_json(json);
  Simulation sim(p);
  State x = p->initial_state();
  for (int k = 0; k < 2000; ++k) sim.advance(x);  // 8 s: settled to 1e-6
  const Eigen::VectorXd r = x.R.rowwise().norm();
  return {(r.maxCoeff() - r.minCoeff()) / r.mean(), r.mean()};
}

TEST(Membrane, PressurisedSphereStaysASphereOfThePredictedRadius) {
  // Uniform inflation r0 -> lambda r0 strains the orthonormal rest frame by G - I =
  // (lambda^2 - 1) I, so the energy per unit rest area is 1/4 (eta11 + eta22)(lambda^2 - 1)^2 =
  // 1/2 eta (lambda^2 - 1)^2, and E = 4 pi r0^2 * that. Equilibrium with the pressure's work
  // p V = p 4/3 pi r0^3 lambda^3: dE/dlambda = p dV/dlambda gives 2 eta (lambda^2 - 1) = p r0 lambda,
  //   lambda = (p r0 + sqrt(p^2 r0^2 + 16 eta^2)) / (4 eta).
  const double p = 1.0, r0 = 0.5, eta = 1.0;
  const double predicted = r0 * (p * r0 + std::sqrt(p * p * r0 * r0 + 16 * eta * eta)) / (4 * eta);
  const Inflated coarse = inflate(17, 24, "physical"), fine = inflate(25, 36, "physical");
  RecordProperty("spread_17x24", std::to_string(coarse.spread));
  RecordProperty("spread_25x36", std::to_string(fine.spread));
  // Measured: 1.04% and 0.63%, the bulge at the poles (valence-24 vertices) shrinking with h.
  EXPECT_NEAR(coarse.spread, 0.0104, 0.0005);
  EXPECT_NEAR(fine.spread, 0.0063, 0.0005);
  // Mean radius: 0.079% and 0.024% below the prediction, converging (about third order here).
  EXPECT_NEAR(coarse.mean, predicted, 1e-3 * predicted) << "predicted radius " << predicted;
  EXPECT_NEAR(fine.mean, predicted, 3e-4 * predicted);
  EXPECT_LT(std::abs(fine.mean - predicted), 0.4 * std::abs(coarse.mean - predicted));
  // The paper's parametric sums: latitude-dependent stiffness, a non-sphere that refinement
  // does not cure.
  const Inflated paper = inflate(17, 24, "paper");
  EXPECT_GT(paper.spread, 0.1);
}

}  // namespace
}  // namespace malha
