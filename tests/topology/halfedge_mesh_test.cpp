// Half-edge mesh construction and traversal on small procedural fixtures.
#include <gtest/gtest.h>

#include <type_traits>

#include "tests/topology/mesh_invariants.hpp"
#include "malha/topology/error.hpp"
#include "malha/topology/halfedge_mesh.hpp"

namespace malha {
namespace {

// Two quads side by side:
//   3---4---5
//   |   |   |
//   0---1---2
PolygonSoup two_quads() {
  PolygonSoup s;
  s.positions.resize(6, 3);
  s.positions << 0, 0, 0, 1, 0, 0, 2, 0, 0, 0, 1, 0, 1, 1, 0, 2, 1, 0;
  s.add_face({0, 1, 4, 3});
  s.add_face({1, 2, 5, 4});
  return s;
}

TEST(HalfedgeMesh, HandlesAreDistinctTypes) {
  static_assert(!std::is_convertible_v<Vertex, Face>);
  static_assert(!std::is_convertible_v<std::uint32_t, Vertex>);
  static_assert(!std::is_same_v<Vertex, Halfedge>);
  EXPECT_FALSE(Vertex().valid());
  EXPECT_EQ(Vertex(3).idx(), 3u);
}

TEST(HalfedgeMesh, TwoQuadsCountsAndInvariants) {
  const HalfedgeMesh m = HalfedgeMesh::from_soup(two_quads());
  EXPECT_EQ(m.num_vertices(), 6u);
  EXPECT_EQ(m.num_edges(), 7u);
  EXPECT_EQ(m.num_faces(), 2u);
  testing::expect_halfedge_invariants(m);
  EXPECT_EQ(m.boundary_loops().size(), 1u);
  EXPECT_EQ(m.valence(Vertex(1)), 3u);
  EXPECT_EQ(m.valence(Vertex(0)), 2u);
  EXPECT_TRUE(m.is_boundary(Vertex(1)));
  const Halfedge h = m.find_halfedge(Vertex(1), Vertex(4));
  ASSERT_TRUE(h.valid());
  EXPECT_FALSE(m.is_boundary(m.edge(h)));
  EXPECT_EQ(m.tip(h), Vertex(4));
  EXPECT_FALSE(m.find_halfedge(Vertex(0), Vertex(2)).valid());
  // The boundary loop visits all six vertices.
  std::size_t n = 0;
  Halfedge b = m.boundary_loops()[0];
  Halfedge g = b;
  do {
    ++n;
    g = m.next(g);
  } while (g != b);
  EXPECT_EQ(n, 6u);
}

TEST(HalfedgeMesh, FaceTraversalFollowsSoupOrder) {
  const HalfedgeMesh m = HalfedgeMesh::from_soup(two_quads());
  const std::vector<Vertex> vs = m.vertices(Face(1));
  ASSERT_EQ(vs.size(), 4u);
  // Starting vertex is the face's first corner.
  EXPECT_EQ(vs[0], Vertex(1));
  EXPECT_EQ(vs[1], Vertex(2));
  EXPECT_EQ(vs[2], Vertex(5));
  EXPECT_EQ(vs[3], Vertex(4));
}

TEST(HalfedgeMesh, SameDirectionEdgeIsRejected) {
  PolygonSoup s = two_quads();
  s.face_vertices = {0, 1, 4, 3, 1, 4, 5, 2};  // both traverse 1 -> 4
  EXPECT_THROW(HalfedgeMesh::from_soup(s), TopologyError);
}

TEST(HalfedgeMesh, NonManifoldVertexIsSplitIntoFans) {
  // Bowtie: two triangles meeting at vertex 0 only.
  PolygonSoup s;
  s.positions.resize(5, 3);
  s.positions << 0, 0, 0, 1, 1, 0, -1, 1, 0, 1, -1, 0, -1, -1, 0;
  s.add_face({0, 1, 2});
  s.add_face({0, 4, 3});
  BuildLog log;
  const HalfedgeMesh m = HalfedgeMesh::from_soup(s, &log);
  EXPECT_EQ(log.nonmanifold_vertices, 1u);
  ASSERT_EQ(log.split_vertex_source.size(), 1u);
  EXPECT_EQ(log.split_vertex_source[0], 0u);
  EXPECT_EQ(m.num_vertices(), 6u);
  testing::expect_halfedge_invariants(m);
  EXPECT_EQ(m.boundary_loops().size(), 2u);
}

TEST(HalfedgeMesh, NonManifoldEdgeKeepsOnePairAndCutsTheRest) {
  PolygonSoup s;
  s.positions.resize(5, 3);
  s.positions << 0, 0, 0, 1, 0, 0, 0.5, 1, 0, 0.5, -1, 0, 0.5, 0, 1;
  s.add_face({0, 1, 2});
  s.add_face({1, 0, 3});
  s.add_face({0, 1, 4});
  BuildLog log;
  const HalfedgeMesh m = HalfedgeMesh::from_soup(s, &log);
  EXPECT_EQ(log.nonmanifold_edges, 1u);
  EXPECT_EQ(log.nonmanifold_vertices, 2u);  // the cut-off face hangs on at both ends
  testing::expect_halfedge_invariants(m);
  EXPECT_EQ(m.num_edges(), 3u * 3u - 2u + 1u);  // 9 corners, one pair shared: 8 edges
}

TEST(HalfedgeMesh, IsolatedVerticesStay) {
  PolygonSoup s = two_quads();
  s.positions.conservativeResize(7, 3);
  s.positions.row(6) << 5, 5, 5;
  const HalfedgeMesh m = HalfedgeMesh::from_soup(s);
  EXPECT_EQ(m.num_vertices(), 7u);
  EXPECT_TRUE(m.is_isolated(Vertex(6)));
  VertexData<std::uint32_t> comp;
  EXPECT_EQ(m.connected_components(comp), 2u);
  testing::expect_halfedge_invariants(m);
}

}  // namespace
}  // namespace malha
