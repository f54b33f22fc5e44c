// The physical metric makes a curved grid one material everywhere (solver/MODEL.md section 6): a free
// sphere under uniform pressure inflates into a sphere of the radius the membrane's tension
// law predicts; the paper's parametric sums do not.
#include <gtest/gtest.h>

#include <cmath>

#include "malha/solver/simulation.hpp"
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

#include "malha/solver/discretization/geometry.hpp"

namespace malha {
namespace {

TEST(Membrane, ImportedTorusInflatesWhicheverWayItsFileFaces) {
  // data/torus.off lists its faces clockwise seen from outside (signed volume -2.08).
  auto run = [](const std::string& file) {
    const auto p = testing::problem_from_json(R"({"surface": {"mesh": ")" + file + R"("}, "gravity": [0, 0, 0],
      "pressure": 0.1, "material": {"damping": 2.0}, "dt": 0.01})", std::string(MALHA_DATA_DIR) + "/t.json");
    Simulation sim(p);
    State x = p->initial_state();
    for (int k = 0; k < 200; ++k) sim.advance(x);
    return std::make_pair(p, x);
  };
  const auto [p, x] = run("torus.off");
  EXPECT_EQ(p->reoriented_components, 1u);
  const double v0 = enclosed_volume(p->faces, p->rest), v1 = enclosed_volume(p->faces, x.R);
  EXPECT_GT(v0, 2.0);
  EXPECT_GT(v1, 1.05 * v0) << "a positive pressure inflates";
  const auto [q, y] = run(testing::flipped_copy("torus.off"));
  EXPECT_EQ(q->reoriented_components, 0u);
  EXPECT_LT((x.R - y.R).cwiseAbs().maxCoeff(), 1e-12) << "the flipped file gives the same run";
  // The torus is mirror-symmetric in x, y and z; its quads are integrated along both
  // diagonals, so the inflated torus is too (one diagonal per quad gave 0.2 of asymmetry).
  for (int axis = 0; axis < 3; ++axis) {
    double worst = 0;
    for (Eigen::Index i = 0; i < p->rest.rows(); ++i) {
      Eigen::RowVector3d m = p->rest.row(i);
      m[axis] = -m[axis];
      Eigen::Index j = 0;
      const double d = (p->rest.rowwise() - m).rowwise().norm().minCoeff(&j);
      ASSERT_LT(d, 1e-6) << "vertex " << i << " has a mirror image";
      Eigen::RowVector3d image = x.R.row(j);
      image[axis] = -image[axis];
      worst = std::max(worst, (x.R.row(i) - image).norm());
    }
    EXPECT_LT(worst, 1e-9) << "mirror " << axis;
  }
}

}  // namespace
}  // namespace malha

namespace malha {
namespace {

TEST(Membrane, ImportedUvSphereOpensUnweldedAndStaysClosedWelded) {
  // Terzopoulos's seam treatment from a file: left unwelded, the exporter's duplicated seam and
  // pole vertices are separate DOFs (pole triangles of no rest area carry no strain) and the
  // sphere hung from one vertex opens; welded it stays closed.
  auto gap = [](const char* weld) {
    const auto p = testing::problem_from_json(std::string(R"({"surface": {"mesh": "uv_sphere_seams.obj", "weld": )") + weld +
                                                  R"(}, "material": {"density": 0.02, "damping": 0.04}, "dt": 0.005, "fixed": [{"vertex": 0}]})",
                                              std::string(MALHA_DATA_DIR) + "/t.json");
    Simulation sim(p);
    State x = p->initial_state();
    double worst = 0;
    for (int k = 0; k < 300; ++k) {
      sim.advance(x);
      worst = std::max(worst, p->max_seam_gap(x.R));
    }
    return std::make_tuple(p->seam_pairs.size(), worst, p->closed);
  };
  const auto [open_pairs, open_gap, open_closed] = gap("false");
  EXPECT_EQ(open_pairs, 31u);
  EXPECT_GT(open_gap, 0.5);
  EXPECT_FALSE(open_closed) << "cut along its seam";
  const auto [closed_pairs, closed_gap, closed_closed] = gap("\"auto\"");
  EXPECT_EQ(closed_pairs, 0u) << "no coincident vertices left apart";
  EXPECT_TRUE(closed_closed) << "welded, the mesh has no boundary";
}

}  // namespace
}  // namespace malha
