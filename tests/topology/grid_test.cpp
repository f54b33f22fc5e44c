// Parametric generators: Euler characteristic, closedness, orientation, seam records.
#include <gtest/gtest.h>

#include "tests/fixtures.hpp"

#include <Eigen/Geometry>

#include "tests/topology/mesh_invariants.hpp"
#include "malha/topology/error.hpp"
#include "malha/topology/grid.hpp"
#include "malha/topology/surface.hpp"

namespace malha {
namespace {

GridSurface grid(GridKind kind, SeamTreatment seams, int rows = 7, int cols = 8) {
  return testing::make_test_grid(kind, seams, rows, cols);
}

// Signed volume enclosed by the faces (fan-triangulated): positive when normals point out.
double signed_volume(const GridSurface& g) {
  double v = 0;
  for (Face f : g.mesh.faces()) {
    const std::vector<Vertex> vs = g.mesh.vertices(f);
    for (std::size_t i = 1; i + 1 < vs.size(); ++i)
      v += g.positions.row(vs[0].idx()).dot(
               g.positions.row(vs[i].idx()).cross(g.positions.row(vs[i + 1].idx()))) / 6.0;
  }
  return v;
}

struct Expect {
  GridKind kind;
  long chi_welded;
  bool closed_welded;
};

class GridKinds : public ::testing::TestWithParam<Expect> {};

TEST_P(GridKinds, EulerCharacteristicAndClosedness) {
  const Expect e = GetParam();
  for (SeamTreatment seams : {SeamTreatment::welded, SeamTreatment::terzopoulos}) {
    SCOPED_TRACE(to_string(e.kind) + " " + to_string(seams));
    const GridSurface g = grid(e.kind, seams);
    testing::expect_halfedge_invariants(g.mesh);
    const TopologyReport r = build_surface(g.soup).report;
    const bool welded = seams == SeamTreatment::welded;
    // Unwelded every surface is a disc in parameter space (Terzopoulos's cut domain).
    EXPECT_EQ(r.euler_characteristic, welded ? e.chi_welded : 1);
    EXPECT_EQ(r.closed, welded && e.closed_welded);
    EXPECT_TRUE(r.manifold);
    EXPECT_EQ(r.components, 1u);
    EXPECT_EQ(r.boundary_loops, welded ? (e.kind == GridKind::cylinder ? 2u : (e.closed_welded ? 0u : 1u)) : 1u);
    if (welded && e.closed_welded) {
      ASSERT_TRUE(r.genus.has_value());
      EXPECT_EQ(*r.genus, (2 - e.chi_welded) / 2);
    }
    // Every node maps to a vertex at the node's place; the grid index is kept.
    EXPECT_EQ(g.num_nodes(), static_cast<std::size_t>(g.node_rows) * g.node_cols);
    for (std::size_t k = 0; k < g.num_nodes(); ++k) ASSERT_LT(g.node_vertex[k], g.mesh.num_vertices());
    for (std::uint32_t v = 0; v < g.mesh.num_vertices(); ++v)
      EXPECT_EQ(g.node_vertex[g.vertex_node[v]], v);
  }
}

INSTANTIATE_TEST_SUITE_P(All, GridKinds,
                         ::testing::Values(Expect{GridKind::plane, 1, false},
                                           Expect{GridKind::cylinder, 0, false},
                                           Expect{GridKind::sphere, 2, true},
                                           Expect{GridKind::torus, 0, true}),
                         [](const auto& p) { return to_string(p.param.kind); });

TEST(Grid, ClosedSurfacesFaceOutward) {
  for (GridKind k : {GridKind::sphere, GridKind::torus}) {
    const GridSurface g = grid(k, SeamTreatment::welded, 9, 12);
    EXPECT_GT(signed_volume(g), 0.0) << to_string(k);
  }
  const GridSurface s = grid(GridKind::sphere, SeamTreatment::welded, 41, 80);
  const double pi = 3.14159265358979323846;
  EXPECT_NEAR(signed_volume(s), 4.0 / 3.0 * pi * 0.125, 0.01);
}

TEST(Grid, WeldedSphereHasOneVertexPerPole) {
  const GridSurface g = grid(GridKind::sphere, SeamTreatment::welded, 7, 8);
  EXPECT_EQ(g.mesh.num_vertices(), 5u * 8u + 2u);
  for (int n = 0; n < g.node_cols; ++n) {
    EXPECT_EQ(g.vertex(0, n), g.vertex(0, 0));
    EXPECT_EQ(g.vertex(6, n), g.vertex(6, 0));
  }
  EXPECT_NE(g.vertex(0, 0), g.vertex(6, 0));
  EXPECT_EQ(g.mesh.valence(g.vertex(0, 0)), 8u);
  // Welded, the closing column is not a quadrature point; the pole nodes are.
  EXPECT_FALSE(g.node_is_quadrature[g.node(3, 8)]);
  EXPECT_TRUE(g.node_is_quadrature[g.node(0, 3)]);
}

TEST(Grid, UnweldedKeepsSeamNodesApartButCoincident) {
  const GridSurface g = grid(GridKind::cylinder, SeamTreatment::terzopoulos, 4, 6);
  EXPECT_EQ(g.mesh.num_vertices(), 4u * 7u);
  for (int m = 0; m < 4; ++m) {
    EXPECT_NE(g.vertex(m, 0), g.vertex(m, 6));
    EXPECT_LT((g.positions.row(g.vertex(m, 0).idx()) - g.positions.row(g.vertex(m, 6).idx())).norm(), 1e-12);
  }
  for (char q : g.node_is_quadrature) EXPECT_TRUE(q);
}

TEST(Grid, SeamRecordListsExactlyTheCoincidentVertexPairs) {
  // The generator's own record of its seams against a geometric oracle: every pair of
  // distinct vertices that coincide at rest. Welded grids have none.
  for (GridKind kind : {GridKind::plane, GridKind::cylinder, GridKind::sphere, GridKind::torus}) {
    SCOPED_TRACE(to_string(kind));
    const GridSurface open = grid(kind, SeamTreatment::terzopoulos, 5, 8);
    EXPECT_EQ(open.seam_pairs, coincident_pairs(open.positions, 1e-9));
    EXPECT_EQ(open.seam_pairs.empty(), kind == GridKind::plane);
    EXPECT_TRUE(grid(kind, SeamTreatment::welded, 5, 8).seam_pairs.empty());
  }
  // A sphere's pole row is one point: 8 columns + the closing one give 8 pairs per pole, and
  // each of the 3 interior rows closes with one pair.
  EXPECT_EQ(grid(GridKind::sphere, SeamTreatment::terzopoulos, 5, 8).seam_pairs.size(), 2u * 8u + 3u);
}

TEST(Grid, SpacingIsRestArcLength) {
  GridSpec s;
  s.kind = GridKind::plane;
  s.rows = 11;
  s.cols = 21;
  s.width = 2.0;
  s.length = 1.0;
  const GridSurface g = make_grid(s);
  EXPECT_DOUBLE_EQ(g.h1, 0.1);
  EXPECT_DOUBLE_EQ(g.h2, 0.1);
  EXPECT_NEAR((g.positions.row(g.vertex(1, 0).idx()) - g.positions.row(g.vertex(0, 0).idx())).norm(), 0.1, 1e-15);
}

TEST(Grid, BadSizesAreErrors) {
  GridSpec s;
  s.kind = GridKind::sphere;
  s.rows = 5;
  s.cols = 7;  // odd: no opposite meridian at the poles
  EXPECT_THROW(make_grid(s), Error);
  s.kind = GridKind::plane;
  s.rows = 1;
  EXPECT_THROW(make_grid(s), Error);
  s.kind = GridKind::torus;
  s.rows = s.cols = 4;
  s.tube = 2.0;
  EXPECT_THROW(make_grid(s), Error);
}

}  // namespace
}  // namespace malha
