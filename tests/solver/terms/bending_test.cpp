// The bending energy in motion: a plate clamped along one edge holds itself up as a cantilever
// (and converges to Euler-Bernoulli's tip deflection as the grid is refined), a bump on a free
// plate flattens out, and long runs stay bounded, with both integrators.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>
#include <cstdio>
#include <tuple>

#include "malha/solver/simulation.hpp"
#include "tests/solver/problems.hpp"

namespace malha {
namespace {

// Tip deflection (lowest node of the free edge m = 0) of an n x n unit plate clamped along
// rows n-1 and n-2, after `T` seconds under gravity.
double cantilever_tip(int n, double xi, const char* integrator, double dt, double T) {
  std::string fixed;
  for (int m : {n - 1, n - 2})
    for (int c = 0; c < n; ++c)
      fixed += std::string(fixed.empty() ? "" : ", ") + "{\"node\": [" + std::to_string(m) + ", " + std::to_string(c) + "]}";
  const auto p = testing::problem_from_json(R"({"surface": {"kind": "plane", "rows": )" + std::to_string(n) + R"(, "cols": )" +
                                            std::to_string(n) + R"(}, "material": {"xi": )" + std::to_string(xi) +
                                            R"(, "density": 0.02, "damping": 0.2}, "dt": )" + std::to_string(dt) +
                                            R"(, "integrator": ")" + integrator + R"(", "fixed": [)" + fixed + "]}");
  Simulation sim(p);
  State x = p->initial_state();
  const long steps = std::lround(T / dt);
  for (long k = 0; k < steps; ++k) sim.advance(x);
  if (xi > 0) {
    EXPECT_LT(testing::kinetic_energy(*p, x.V), 1e-12) << "settled";
  }
  double tip = 0;
  for (int c = 0; c < n; ++c) tip = std::min(tip, x.R(p->grid->vertex(0, c).idx(), 1));
  return tip;
}

TEST(Bending, ClampedPlateIsACantileverNearEulerBernoulli) {
  // Cylindrical bending along a1 with energy 1/2 xi B11^2 per unit area: a beam of stiffness
  // D = xi per unit width under q = density * g, clamped by two fixed rows (the clamp line
  // midway between them, L = 1 - h/2): tip deflection q L^4 / (8 D). The same plate as meshes:
  // tests/solver/terms/cantilever_test.cpp.
  const double xi = 0.25, q = 0.02 * 9.8;
  auto ratio = [&](int n, double tip) {
    const double L = 1.0 - 0.5 / (n - 1);
    return tip / (-q * std::pow(L, 4) / (8 * xi));
  };
  const double coarse = ratio(9, cantilever_tip(9, xi, "paper", 0.002, 6.0));
  const double fine = ratio(17, cantilever_tip(17, xi, "paper", 0.002, 6.0));
  RecordProperty("tip_over_euler_bernoulli", std::to_string(coarse) + " " + std::to_string(fine));
  // Measured 0.9962 and 1.0090 (1.0150 at 33 x 33), as the implicit integrator's there; the
  // limit near 1.02 is the 10% sag's and the stretch's, not the discretisation's.
  EXPECT_NEAR(coarse, 0.9962, 0.001);
  EXPECT_NEAR(fine, 1.0090, 0.001);
  // Without bending the plate hangs from its clamp like cloth, a metre down.
  EXPECT_LT(cantilever_tip(9, 0.0, "paper", 0.002, 3.0), -0.8);
  // The implicit integrator reaches the same equilibrium.
  EXPECT_NEAR(cantilever_tip(9, xi, "implicit", 0.01, 6.0), cantilever_tip(9, xi, "paper", 0.002, 6.0), 1e-8);
}

TEST(Bending, BumpFlattensAndLongRunsStayBounded) {
  for (const auto& [integrator, dt] : {std::pair<const char*, double>{"paper", 0.002}, {"implicit", 0.02}}) {
    SCOPED_TRACE(integrator);
    const auto p = testing::problem_from_json(std::string(R"({"surface": {"kind": "plane", "rows": 9, "cols": 9},
      "material": {"xi": 0.05, "density": 0.02, "damping": 0.05}, "gravity": [0, 0, 0], "dt": )") + std::to_string(dt) +
                                              R"(, "integrator": ")" + integrator + R"("})");
    Simulation sim(p);
    State x = p->initial_state();
    for (int m = 2; m <= 6; ++m)
      for (int n = 2; n <= 6; ++n) x.R(p->grid->vertex(m, n).idx(), 1) += 0.02 * std::sin(3.14159265 * (m - 1) / 6) * std::sin(3.14159265 * (n - 1) / 6);
    const double height0 = x.R.col(1).maxCoeff() - x.R.col(1).minCoeff();
    double worst = 0;
    for (long k = 0; k < std::lround(30 / dt); ++k) {  // 30 s
      sim.advance(x);
      worst = std::max(worst, x.R.col(1).maxCoeff() - x.R.col(1).minCoeff());
    }
    EXPECT_TRUE(x.R.allFinite());
    EXPECT_LT(worst, 1.05 * height0) << "a damped plate never gets much higher than the bump it started as";
    EXPECT_LT(x.R.col(1).maxCoeff() - x.R.col(1).minCoeff(), 1e-3 * height0) << "flat again";
  }
}

}  // namespace
}  // namespace malha

namespace malha {
namespace {

// Height of the imported UV sphere (radius 1) hung from its vertex 0 after 5 s.
double hung_sphere_height(double xi, const char* integrator, double dt, const char* form = "energy") {
  const auto p = testing::problem_from_json(std::string(R"({"surface": {"mesh": "uv_sphere_seams.obj"},
    "material": {"xi": )") + std::to_string(xi) + R"(, "bending": ")" + form +
                                                R"(", "eta": 1.0, "density": 0.02, "damping": 0.2}, "dt": )" +
                                                std::to_string(dt) + R"(, "integrator": ")" + integrator +
                                                R"(", "fixed": [{"vertex": 0}]})",
                                            std::string(MALHA_DATA_DIR) + "/t.json");
  Simulation sim(p);
  State x = p->initial_state();
  for (long k = 0; k < std::lround(5.0 / dt); ++k) sim.advance(x);
  EXPECT_TRUE(x.R.allFinite());
  return x.R.col(1).maxCoeff() - x.R.col(1).minCoeff();
}

TEST(Bending, ImportedMeshBendsWithBothIntegrators) {
  // Hung from one vertex the membrane sphere stretches into a 3.26 m bag; bending holds it
  // rounder, its quads bending as the mean of their triangulations: by second differences
  // (the default) 2.850 m at xi = 0.01 and 2.686 m at xi = 0.1, by hinges 2.866 m and 2.795 m.
  // The second differences settle as the sphere refines (at xi = 0.1, as 9 x 12, 17 x 24 and
  // 33 x 48 UV spheres: 2.686, 2.668, 2.676 m); the hinges do not (2.795, 2.850 m at the first
  // two), nor did the second differences before their edges shared one slope (2.793, 2.810,
  // 2.763 m). The implicit integrator comes to the same equilibrium as the paper's scheme.
  const double membrane = hung_sphere_height(0.0, "paper", 0.005);
  EXPECT_NEAR(membrane, 3.26, 0.02);
  for (const auto& [form, soft_height, stiff_height] :
       {std::tuple<const char*, double, double>{"energy", 2.850, 2.686}, {"hinges", 2.866, 2.795}}) {
    SCOPED_TRACE(form);
    const double soft = hung_sphere_height(0.01, "paper", 0.005, form), stiff = hung_sphere_height(0.1, "paper", 0.005, form);
    EXPECT_NEAR(soft, soft_height, 0.005);
    EXPECT_NEAR(stiff, stiff_height, 0.005);
    EXPECT_NEAR(hung_sphere_height(0.1, "implicit", 0.02, form), stiff, 1e-5);
  }
}

}  // namespace
}  // namespace malha

namespace malha {
namespace {

TEST(Bending, BumpOnAnImportedSheetFlattens) {
  // data/sheet.obj (a triangulated 1 x 1 sheet) with its interior vertices lifted into a bump,
  // free, no gravity: the hinges' force restores it flat with either integrator.
  for (const auto& [integrator, dt] : {std::pair<const char*, double>{"paper", 0.002}, {"implicit", 0.02}}) {
    SCOPED_TRACE(integrator);
    const auto p = testing::problem_from_json(std::string(R"({"surface": {"mesh": "sheet.obj"},
      "material": {"xi": 0.05, "density": 0.02, "damping": 0.05}, "gravity": [0, 0, 0], "dt": )") + std::to_string(dt) +
                                                  R"(, "integrator": ")" + integrator + R"("})",
                                              std::string(MALHA_DATA_DIR) + "/t.json");
    Simulation sim(p);
    State x = p->initial_state();
    const Eigen::RowVector3d lo = p->rest.colwise().minCoeff(), hi = p->rest.colwise().maxCoeff();
    for (Eigen::Index i = 0; i < x.R.rows(); ++i) {
      const double u = (x.R(i, 0) - lo.x()) / (hi.x() - lo.x()), v = (x.R(i, 2) - lo.z()) / (hi.z() - lo.z());
      x.R(i, 1) += 0.02 * std::sin(3.14159265 * u) * std::sin(3.14159265 * v);
    }
    const double height0 = x.R.col(1).maxCoeff() - x.R.col(1).minCoeff();
    ASSERT_GT(height0, 0.01);
    for (long k = 0; k < std::lround(30 / dt); ++k) sim.advance(x);
    EXPECT_TRUE(x.R.allFinite());
    // Flat again: every vertex in one plane (the sheet may have drifted and turned as a whole).
    const Eigen::RowVector3d c = x.R.colwise().mean();
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd((x.R.rowwise() - c), Eigen::ComputeThinV);
    EXPECT_LT(svd.singularValues()[2] / std::sqrt(static_cast<double>(x.R.rows())), 1e-3 * height0) << "flat again";
  }
}

}  // namespace
}  // namespace malha

namespace malha {
namespace {

TEST(Bending, ThePapersFormDivergesWhereTheEnergyRuns) {
  // Figure 1's sheet with xi = 0.01: the paper's beta = xi (B - B0) pushes one sign of
  // curvature outward and the run diverges within a few dozen steps: the energy balance's gross
  // check (energy created beyond all that flowed through the run) stops it at step 10, where
  // before it ran until a node jumped ten sizes at step 19. The bending energy's force restores
  // both signs and runs on.
  auto steps_run = [](const char* form) {
    std::string json = io::read_file(std::string(MALHA_DATA_DIR) + "/scenes/figure1_two_fixed_points.json");
    json.replace(json.find("\"material\": {"), 13, std::string("\"material\": {\"xi\": 0.01, \"bending\": \"") + form + "\", ");
    const auto p = testing::problem_from_json(json);
    Simulation sim(p);
    State x = p->initial_state();
    int k = 0;
    try {
      for (; k < 300; ++k) sim.advance(x);
    } catch (const SolverError&) {
    }
    return k;
  };
  EXPECT_EQ(steps_run("paper"), 9) << "9 steps done, diverged at the 10th";
  EXPECT_EQ(steps_run("energy"), 300);
}

}  // namespace
}  // namespace malha
