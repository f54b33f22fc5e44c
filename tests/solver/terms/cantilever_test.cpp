// One bending stiffness on every surface kind: a plate clamped along one edge (two rows of
// nodes fixed, so that the slope is held too; the clamp line is midway between them) sags
// under its weight as an Euler-Bernoulli cantilever of rigidity D = xi, as a grid, and as
// quads, right triangles and an irregular triangulation imported as meshes, and a cap stores
// the same energy on each.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "malha/io/scene.hpp"
#include "malha/solver/discretization/operators.hpp"
#include "malha/solver/simulation.hpp"
#include "malha/topology/surface.hpp"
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

// The irregular n x n plate's second differences, and its vertices lifted out of the plane by
// y = f(x, z): per row, its r_11, r_12, r_22's y components.
struct LiftedPlate {
  Surface surface;
  DifferenceOperators ops;
  Eigen::MatrixX3d hessian;  // rows x (r_11, r_12, r_22) . y
};
template <class F>
LiftedPlate lifted_plate(int n, F f) {
  LiftedPlate p{build_surface(plate_soup(n, Plate::irregular)), {}, {}};
  p.ops = mesh_operators(p.surface.mesh, p.surface.positions, nullptr, true);
  Eigen::VectorXd y(p.surface.positions.rows());
  for (Eigen::Index v = 0; v < y.size(); ++v) y[v] = f(p.surface.positions(v, 0), p.surface.positions(v, 2));
  p.hessian.resize(static_cast<Eigen::Index>(p.ops.num_rows()), 3);
  p.hessian << p.ops.H11 * y, p.ops.H12 * y, p.ops.H22 * y;
  return p;
}
// Whether every vertex row q's second differences use lies at least `margin` inside the plate.
bool well_inside(const LiftedPlate& p, Eigen::Index q, double margin) {
  for (const RowSparseMatrix* H : {&p.ops.H11, &p.ops.H12, &p.ops.H22})
    for (RowSparseMatrix::InnerIterator it(*H, q); it; ++it) {
      const double x = p.surface.positions(it.col(), 0), z = p.surface.positions(it.col(), 2);
      if (std::min({x, z, 1 - x, 1 - z}) < margin) return false;
    }
  return true;
}

TEST(Cantilever, SecondDifferencesAreExactForQuadraticsOnAnIrregularTriangulation) {
  // y = 1/2 (3 x^2 + 2 (-0.8) x z + 1.7 z^2): in any row's frame the trace of its second
  // derivatives is 4.7 and their squared norm 3^2 + 2 (0.8)^2 + 1.7^2, on every row whose
  // stencil (its triangle's, its neighbours' and theirs) does not reach the boundary. (A
  // quadratic is where the edges' shared slopes change nothing: the cantilever below is what
  // tests that they are consistent.)
  const LiftedPlate p = lifted_plate(17, [](double x, double z) { return 0.5 * (3 * x * x - 1.6 * x * z + 1.7 * z * z); });
  int inside = 0;
  for (Eigen::Index q = 0; q < p.hessian.rows(); ++q) {
    if (p.ops.H11.row(q).nonZeros() == 0 || !well_inside(p, q, 1e-9)) continue;
    ++inside;
    const Eigen::RowVector3d h = p.hessian.row(q);
    EXPECT_NEAR(h[0] + h[2], 4.7, 1e-9) << "row " << q;
    EXPECT_NEAR(h[0] * h[0] + 2 * h[1] * h[1] + h[2] * h[2], 9 + 2 * 0.64 + 1.7 * 1.7, 1e-8) << "row " << q;
  }
  EXPECT_GT(inside, 200);  // of 512 rows
}

// How the plate's end is held: rows n-1 and n-2 fixed, row n-1 clamped (the same nodes, by
// the scene's "clamp"), or row n-1 fixed alone (a hinge).
enum class Hold { two_rows, clamp, one_row };

// The plate after `steps` steps of 0.02 s: its problem and state.
struct Sagged {
  std::shared_ptr<const Problem> problem;
  State state;
};
Sagged sag(int n, Plate kind, const char* bending, Hold hold, int steps) {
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
  for (int k = 0; k < steps; ++k) sim.advance(x);
  return {p, x};
}

// Tip deflection over Euler-Bernoulli's q L^4 / (8 D) after the plate settles.
double tip_over_euler_bernoulli(int n, Plate kind, const char* bending = "energy", Hold hold = Hold::two_rows) {
  const double xi = 0.25, q = 0.02 * 9.8, h = 1.0 / (n - 1), L = 1.0 - h / 2;
  const auto [p, x] = sag(n, kind, bending, hold, 400);  // 8 s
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

TEST(Cantilever, OneXiIsOneRigidityOnEverySurfaceKind) {
  // Tip over q L^4 / (8 D), D = xi, L from the clamp line midway between the fixed rows, at 9
  // and 17 nodes a side, and for the grid and the irregular triangulation at 33 with the
  // order at which the ratio settles (measured at 33 and 65: grid 1.0150, 1.0181; quads
  // 1.0136, 1.0172; triangles 1.0138, 1.0173; irregular 1.0160, 1.0208). Every kind bends as
  // the grid does within 0.3% at every resolution (the irregular one -0.29, -0.13, +0.10 and
  // +0.27% off it). The irregular triangulation, which hung 8-11% low before its second
  // differences shared their edges' slopes, settles more slowly (order 0.8, the grid 1.1 here
  // and 0.98 from 17 to 65 nodes) and extrapolates to a limit 0.6% above the grid's. The limit
  // is about 1.02, not 1: the plate's 10% sag and its stretch are not Euler-Bernoulli's small
  // deflection.
  struct Case {
    Plate kind;
    std::vector<double> ratio;
    double order;
  };
  for (const Case& c : {Case{Plate::grid, {0.9962, 1.0090, 1.0150}, 1.09}, Case{Plate::quads, {0.9943, 1.0070}, 0},
                        Case{Plate::triangles, {0.9968, 1.0077}, 0}, Case{Plate::irregular, {0.9933, 1.0077, 1.0160}, 0.80}}) {
    SCOPED_TRACE(static_cast<int>(c.kind));
    std::vector<double> ratio;
    for (std::size_t k = 0; k < c.ratio.size(); ++k) {
      ratio.push_back(tip_over_euler_bernoulli(8 * (1 << k) + 1, c.kind));
      EXPECT_NEAR(ratio[k], c.ratio[k], 0.001);
    }
    if (ratio.size() == 3) {
      EXPECT_NEAR(std::log2((ratio[1] - ratio[0]) / (ratio[2] - ratio[1])), c.order, 0.15);
    }
  }
  // The hinges on the irregular plate (at 9 nodes; 1.039 at 17, 1.12-1.14 with random
  // diagonals alone, since no constant in their weight is every mesh's rigidity).
  EXPECT_NEAR(tip_over_euler_bernoulli(9, Plate::irregular, "hinges"), 1.0193, 0.002);
}

// The RMS distance between the grid's nodes and the same nodes of the plate as right triangles
// or as quads, 0.5 s after both are let go (still swinging, 0.06 m down at the tip).
double grid_to_mesh_gap(int n, Plate kind) {
  const Sagged grid = sag(n, Plate::grid, "energy", Hold::two_rows, 25), mesh = sag(n, kind, "energy", Hold::two_rows, 25);
  // The grid is centred on the origin, the mesh starts there.
  const Eigen::RowVector3d shift = mesh.problem->rest.row(0) - grid.problem->rest.row(grid.problem->grid->vertex(0, 0).idx());
  double sum = 0;
  for (int m = 0; m < n; ++m)
    for (int c = 0; c < n; ++c) {
      const Eigen::Index g = grid.problem->grid->vertex(m, c).idx(), v = m * n + c;
      EXPECT_LT((grid.problem->rest.row(g) + shift - mesh.problem->rest.row(v)).norm(), 1e-12) << "the same node at rest";
      sum += (grid.state.R.row(g) + shift - mesh.state.R.row(v)).squaredNorm();
    }
  return std::sqrt(sum / (n * n));
}

TEST(Cantilever, ASheetAsAGridAndAsAMeshComeTogetherAsTheyRefine) {
  // The same sheet and xi, moving: the gap, under 1% of the tip's travel, closes slowly
  // (measured 0.515, 0.403, 0.268 mm as triangles, 0.442, 0.398, 0.269 mm as quads, at 9, 17
  // and 33 nodes: orders 0.15 to 0.6); both meshes' stencils differ from the grid's, not only
  // in their error's constant.
  struct Case {
    Plate kind;
    double gap[3];
  };
  for (const Case& c : {Case{Plate::triangles, {0.515e-3, 0.403e-3, 0.268e-3}}, Case{Plate::quads, {0.442e-3, 0.398e-3, 0.269e-3}}}) {
    SCOPED_TRACE(static_cast<int>(c.kind));
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(grid_to_mesh_gap(8 * (1 << k) + 1, c.kind), c.gap[k], 0.01e-3);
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
