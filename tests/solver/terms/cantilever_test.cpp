// One bending stiffness on every surface kind: a plate clamped along one edge (two rows of
// nodes fixed, so that the slope is held too; the clamp line is midway between them) sags
// under its weight as an Euler-Bernoulli cantilever of rigidity D = xi, as a grid, as quads and
// as right triangles imported as meshes (an irregular triangulation does not yet), and a cap
// stores the same energy on each.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "malha/io/scene.hpp"
#include "malha/solver/simulation.hpp"
#include "tests/solver/problems.hpp"

namespace malha {
namespace {

enum class Plate { grid, quads, triangles, irregular };

// The n x n unit plate's nodes: column c across its width (x), row m along its length (z);
// rows n-1 and n-2 are the clamp, row 0 the free tip. The irregular plate moves every node
// off the clamp, tip and side rows by up to a quarter spacing and splits each cell along a
// random diagonal.
PolygonSoup plate_soup(int n, Plate kind) {
  const double h = 1.0 / (n - 1);
  std::mt19937 random(5);
  std::uniform_real_distribution<double> jitter(-0.25 * h, 0.25 * h);
  PolygonSoup soup;
  soup.positions.resize(n * n, 3);
  for (int m = 0; m < n; ++m)
    for (int c = 0; c < n; ++c) {
      const bool inner = kind == Plate::irregular && m > 0 && m < n - 2 && c > 0 && c < n - 1;
      soup.positions.row(m * n + c) << c * h + (inner ? jitter(random) : 0.0), 0.0, m * h + (inner ? jitter(random) : 0.0);
    }
  auto at = [n](int m, int c) { return static_cast<std::uint32_t>(m * n + c); };
  for (int m = 0; m + 1 < n; ++m)
    for (int c = 0; c + 1 < n; ++c) {
      const std::uint32_t a = at(m, c), b = at(m, c + 1), d = at(m + 1, c + 1), e = at(m + 1, c);
      if (kind == Plate::quads) soup.add_face({a, e, d, b});
      else if (kind == Plate::triangles || random() % 2) soup.add_face({a, e, d}), soup.add_face({a, d, b});
      else soup.add_face({a, e, b}), soup.add_face({b, e, d});
    }
  return soup;
}

// How the plate's end is held: rows n-1 and n-2 fixed, row n-1 clamped (the same nodes, by
// the scene's "clamp"), or row n-1 fixed alone (a hinge).
enum class Hold { two_rows, clamp, one_row };

// Tip deflection over Euler-Bernoulli's q L^4 / (8 D) after the plate settles.
double tip_over_euler_bernoulli(int n, Plate kind, const char* bending = "energy", Hold hold = Hold::two_rows) {
  const double xi = 0.25, q = 0.02 * 9.8, h = 1.0 / (n - 1), L = 1.0 - h / 2;
  std::string held;
  for (int m : {n - 1, n - 2}) {
    if (m == n - 2 && hold != Hold::two_rows) continue;
    if (hold == Hold::clamp && kind == Plate::grid) {
      held = "{\"row\": " + std::to_string(m) + "}";
      continue;
    }
    for (int c = 0; c < n; ++c)
      held += std::string(held.empty() ? "" : ", ") +
              (kind == Plate::grid ? "{\"node\": [" + std::to_string(m) + ", " + std::to_string(c) + "]}"
                                   : "{\"vertex\": " + std::to_string(m * n + c) + "}");
  }
  const std::string common = R"(, "material": {"xi": 0.25, "density": 0.02, "damping": 0.2, "bending": ")" + std::string(bending) +
                             R"("}, "integrator": "implicit", "dt": 0.02, ")" + (hold == Hold::clamp ? "clamp" : "fixed") + R"(": [)" +
                             held + "]}";
  std::shared_ptr<const Problem> p;
  if (kind == Plate::grid)
    p = testing::problem_from_json(R"({"surface": {"kind": "plane", "rows": )" + std::to_string(n) + R"(, "cols": )" +
                                   std::to_string(n) + "}" + common);
  else {
    const PolygonSoup soup = plate_soup(n, kind);
    p = io::build_problem(io::parse_scene(R"({"surface": {"weld": false})" + common, "plate.json", soup));
  }
  Simulation sim(p);
  State x = p->initial_state();
  for (int k = 0; k < 400; ++k) sim.advance(x);  // 8 s
  if (hold != Hold::one_row) {
    EXPECT_LT(testing::kinetic_energy(*p, x.V), 1e-12) << "settled";
  }
  double tip = 0;
  if (kind == Plate::grid)
    for (int c = 0; c < n; ++c) tip = std::min(tip, x.R(p->grid->vertex(0, c).idx(), 1));
  else
    tip = x.R.col(1).minCoeff();
  return tip / (-q * std::pow(L, 4) / (8 * xi));
}

TEST(Cantilever, OneXiIsOneRigidityOnGridsAndRegularMeshes) {
  // Tip over q L^4 / (8 D), D = xi, L from the clamp line midway between the fixed rows,
  // at 9 x 9 and 17 x 17 nodes (and measured at 33 x 33: grid 1.0150, quads 1.0136,
  // triangles 1.0138, irregular 1.1064). The regular meshes bend as the grid does within
  // 0.3% at every resolution. The ratio's limit is about 1.02, not 1: the plate's 10% sag and
  // its stretch are not Euler-Bernoulli's small deflection.
  struct Case {
    Plate kind;
    double coarse, fine;
  };
  for (const Case& c : {Case{Plate::grid, 0.9962, 1.0090}, Case{Plate::quads, 0.9943, 1.0070}, Case{Plate::triangles, 0.9968, 1.0077}}) {
    SCOPED_TRACE(static_cast<int>(c.kind));
    const double coarse = tip_over_euler_bernoulli(9, c.kind), fine = tip_over_euler_bernoulli(17, c.kind);
    EXPECT_NEAR(coarse, c.coarse, 0.001);
    EXPECT_NEAR(fine, c.fine, 0.001);
  }
}

TEST(Cantilever, AClampHoldsTheTangentAndAFixedRowIsAHinge) {
  // "clamp" on the end row holds it and the row beside it, the same nodes as two fixed rows:
  // the same sag to the last bit, on the grid (by "row") and on a mesh (by vertices). One
  // fixed row leaves the plate free to turn about it: it swings down and hangs from it (after
  // 8 s the tip is 1.13 m down, still swinging, 14.9 times Euler-Bernoulli's sag).
  for (Plate kind : {Plate::grid, Plate::triangles}) {
    SCOPED_TRACE(static_cast<int>(kind));
    EXPECT_EQ(tip_over_euler_bernoulli(9, kind, "energy", Hold::clamp), tip_over_euler_bernoulli(9, kind));
    EXPECT_GT(tip_over_euler_bernoulli(9, kind, "energy", Hold::one_row), 10.0);
  }
}

TEST(Cantilever, IrregularTriangulationsBendSofterByEightPercent) {
  // What does not work yet: on a triangulation with random diagonals and jittered nodes, the
  // per-triangle second differences are exact for quadratic shapes (their energy of a bent
  // shape is the grid's within 0.2%) but their gradient is not consistent: the force on a
  // cubic sag, zero in the continuum's interior, is there ~200 times the nodal weight. The
  // plate hangs 8-11% lower than the grid and the gap does not close with refinement
  // (measured 1.0843, 1.0900, 1.1064 at 9, 17, 33 nodes); the hinges do no better
  // (1.019, 1.039 here, 1.12-1.14 with random diagonals alone).
  EXPECT_NEAR(tip_over_euler_bernoulli(9, Plate::irregular), 1.0843, 0.002);
  EXPECT_NEAR(tip_over_euler_bernoulli(17, Plate::irregular), 1.0900, 0.002);
  EXPECT_NEAR(tip_over_euler_bernoulli(9, Plate::irregular, "hinges"), 1.0193, 0.002);
}

// A flat n x n sheet (grid or mesh) pressed onto a sphere of radius 2 (each node lifted onto
// it, so it also stretches): its bending energy over xi kappa^2 A, the plate's 1/2 xi
// (kappa1^2 + kappa2^2) per unit area.
double cap_energy(Plate kind, const char* bending = "energy") {
  const int n = 41;
  const double R = 2.0, xi = 1e-3;
  const std::string common = R"(, "material": {"eta": 1e-9, "xi": 0.001, "bending": ")" + std::string(bending) + R"("}})";
  std::shared_ptr<const Problem> p;
  if (kind == Plate::grid)
    p = testing::problem_from_json(R"({"surface": {"kind": "plane", "rows": 41, "cols": 41})" + common);
  else {
    const PolygonSoup soup = plate_soup(n, kind);
    p = io::build_problem(io::parse_scene(R"({"surface": {"weld": false})" + common, "plate.json", soup));
  }
  Points cap = p->rest;
  const Eigen::RowVector3d centre = p->rest.colwise().mean();
  for (Eigen::Index i = 0; i < cap.rows(); ++i) {
    const double x = cap(i, 0) - centre.x(), z = cap(i, 2) - centre.z();
    cap(i, 1) = R - std::sqrt(R * R - x * x - z * z);
  }
  return p->elastic->energy(cap) / (xi / (R * R));
}

TEST(Cantilever, ACurvedCapStoresTheSameEnergyOnGridsAndMeshes) {
  // Where the two continuum forms differ (kappa1 = kappa2: the mean-curvature form would store
  // twice as much), grid, right triangles and an irregular triangulation store the same
  // |II|^2 energy: measured 1.0174, 1.0172 and 1.0185 (the continuum's, with this shape's
  // stretch in its parameter frame, 1.046; the boundary rows hold the rest). The hinges store
  // 0.998 as right triangles and 1.363 as the irregular triangulation.
  const double grid = cap_energy(Plate::grid);
  EXPECT_NEAR(grid, 1.0174, 0.001);
  EXPECT_NEAR(cap_energy(Plate::triangles), grid, 0.001);
  EXPECT_NEAR(cap_energy(Plate::irregular), 1.0185, 0.001);
  EXPECT_NEAR(cap_energy(Plate::triangles, "hinges"), 0.9975, 0.001);
  EXPECT_NEAR(cap_energy(Plate::irregular, "hinges"), 1.3627, 0.001);
}

}  // namespace
}  // namespace malha
