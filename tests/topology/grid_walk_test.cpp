// Grid-line walks across every kind of seam: cylinder column, sphere pole, torus rows and
// columns; and that unwelded surfaces stop at the same places.
#include <gtest/gtest.h>

#include "tests/fixtures.hpp"

#include "malha/topology/grid_walk.hpp"

namespace malha {
namespace {

GridSurface grid(GridKind kind, SeamTreatment seams, int rows, int cols) {
  return testing::make_test_grid(kind, seams, rows, cols);
}

const NodeStencil& at(const std::vector<NodeStencil>& st, const GridSurface& g, int m, int n) {
  for (const auto& s : st)
    if (s.node == g.node(m, n)) return s;
  throw std::runtime_error("no stencil for that node");
}

TEST(GridWalk, RegularInteriorVertexContinuesStraight) {
  // Plane 3x3: the centre node (1,1) has valence 4.
  const GridSurface g = grid(GridKind::plane, SeamTreatment::welded, 3, 3);
  const Halfedge in = g.mesh.find_halfedge(g.vertex(0, 1), g.vertex(1, 1));
  const Halfedge out = straight_continuation(g.mesh, in);
  ASSERT_TRUE(out.valid());
  EXPECT_EQ(g.mesh.tip(out), g.vertex(2, 1));
  // Along the boundary the line goes on; across it there is nothing.
  const Halfedge along = g.mesh.find_halfedge(g.vertex(0, 0), g.vertex(0, 1));
  ASSERT_TRUE(straight_continuation(g.mesh, along).valid());
  EXPECT_EQ(g.mesh.tip(straight_continuation(g.mesh, along)), g.vertex(0, 2));
  const Halfedge across = g.mesh.find_halfedge(g.vertex(1, 1), g.vertex(0, 1));
  EXPECT_FALSE(straight_continuation(g.mesh, across).valid());
  // At a corner a line turns: no straight continuation.
  EXPECT_FALSE(straight_continuation(g.mesh, g.mesh.find_halfedge(g.vertex(0, 1), g.vertex(0, 2))).valid());
}

TEST(GridWalk, CylinderColumnSeam) {
  const int M = 4, N = 6;
  const GridSurface w = grid(GridKind::cylinder, SeamTreatment::welded, M, N);
  const auto sw = grid_stencils(w);
  EXPECT_EQ(sw.size(), static_cast<std::size_t>(M * N));  // the closing column adds none
  for (int m = 0; m < M; ++m) {
    EXPECT_EQ(at(sw, w, m, 0).prev[1], w.vertex(m, N - 1)) << "walk back across the seam";
    EXPECT_EQ(at(sw, w, m, N - 1).next[1], w.vertex(m, 0)) << "step forward across the seam";
  }
  // Axis direction ends at the rims: a real boundary.
  EXPECT_FALSE(at(sw, w, 0, 2).prev[0].valid());
  EXPECT_FALSE(at(sw, w, M - 1, 2).next[0].valid());

  const GridSurface t = grid(GridKind::cylinder, SeamTreatment::terzopoulos, M, N);
  const auto st = grid_stencils(t);
  EXPECT_EQ(st.size(), static_cast<std::size_t>(M * (N + 1)));
  for (int m = 0; m < M; ++m) {
    EXPECT_FALSE(at(st, t, m, 0).prev[1].valid()) << "unwelded: the seam is a boundary";
    EXPECT_FALSE(at(st, t, m, N).next[1].valid());
  }
}

TEST(GridWalk, ThroughTheSpherePoleToTheOppositeMeridian) {
  const int M = 7, N = 8;
  const GridSurface g = grid(GridKind::sphere, SeamTreatment::welded, M, N);
  const auto st = grid_stencils(g);
  const Vertex north = g.vertex(0, 0), south = g.vertex(M - 1, 0);
  for (int n = 0; n < N; ++n) {
    const NodeStencil& p = at(st, g, 0, n);
    EXPECT_EQ(p.center, north);
    EXPECT_EQ(p.next[0], g.vertex(1, n));
    EXPECT_EQ(p.prev[0], g.vertex(1, (n + N / 2) % N)) << "through the pole";
    const NodeStencil& s = at(st, g, M - 1, n);
    EXPECT_EQ(s.center, south);
    EXPECT_EQ(s.next[0], g.vertex(M - 2, (n + N / 2) % N));
    // The ring next to the pole steps onto the pole.
    EXPECT_EQ(at(st, g, 1, n).prev[0], north);
  }
  // The half-edge walk itself: arriving at the pole along meridian 1 leaves along meridian 5.
  const Halfedge in = g.mesh.find_halfedge(g.vertex(1, 1), north);
  const Halfedge out = straight_continuation(g.mesh, in);
  ASSERT_TRUE(out.valid());
  EXPECT_EQ(g.mesh.tip(out), g.vertex(1, 5));

  const GridSurface t = grid(GridKind::sphere, SeamTreatment::terzopoulos, M, N);
  const auto tt = grid_stencils(t);
  EXPECT_FALSE(at(tt, t, 0, 3).prev[0].valid()) << "unwelded: the pole row is a boundary";
}

TEST(GridWalk, TorusBothDirections) {
  const int M = 5, N = 6;
  const GridSurface g = grid(GridKind::torus, SeamTreatment::welded, M, N);
  const auto st = grid_stencils(g);
  EXPECT_EQ(st.size(), static_cast<std::size_t>(M * N));
  for (const NodeStencil& s : st) {
    for (int d = 0; d < 2; ++d) {
      EXPECT_TRUE(s.next[d].valid());
      EXPECT_TRUE(s.prev[d].valid());
    }
  }
  EXPECT_EQ(at(st, g, 0, 0).prev[0], g.vertex(M - 1, 0));
  EXPECT_EQ(at(st, g, 0, 0).prev[1], g.vertex(0, N - 1));
  EXPECT_EQ(at(st, g, M - 1, N - 1).next[0], g.vertex(0, N - 1));
  EXPECT_EQ(at(st, g, M - 1, N - 1).next[1], g.vertex(M - 1, 0));
}

}  // namespace
}  // namespace malha
