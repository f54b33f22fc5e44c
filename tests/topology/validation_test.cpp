// Validation and the topology report on the shared meshes in data/.
#include <gtest/gtest.h>

#include "malha/io/mesh_io.hpp"
#include "tests/topology/mesh_invariants.hpp"
#include "malha/topology/error.hpp"
#include "malha/topology/surface.hpp"

namespace malha {
namespace {

std::string data(const std::string& name) { return std::string(MALHA_DATA_DIR) + "/" + name; }

TEST(Validation, CubeIsClosedGenusZero) {
  const Surface s = build_surface(io::read_mesh(data("cube.off")));
  testing::expect_halfedge_invariants(s.mesh);
  const TopologyReport& r = s.report;
  EXPECT_EQ(r.vertices, 8u);
  EXPECT_EQ(r.edges, 12u);
  EXPECT_EQ(r.faces, 6u);
  EXPECT_EQ(r.euler_characteristic, 2);
  ASSERT_TRUE(r.genus.has_value());
  EXPECT_EQ(*r.genus, 0);
  EXPECT_TRUE(r.closed);
  EXPECT_TRUE(r.manifold);
  EXPECT_TRUE(r.orientable);
  EXPECT_EQ(r.reoriented_faces, 0u);
  EXPECT_TRUE(r.problems.empty());
}

// A caller's arrays make the same surface as the file they came from: a tetrahedron as an
// F x 3 array, and the cube's quads as an F x 4 one.
TEST(Validation, SoupFromArraysIsTheFilesSurface) {
  Eigen::MatrixX3d tet(4, 3);
  tet << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  FaceArray tris(4, 3);
  tris << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  const Surface t = build_surface(soup_from_arrays(tet, tris));
  EXPECT_EQ(t.report.euler_characteristic, 2);
  EXPECT_TRUE(t.report.closed);
  EXPECT_EQ(t.report.reoriented_faces, 0u);

  const PolygonSoup cube = io::read_mesh(data("cube.off"));
  FaceArray quads(static_cast<Eigen::Index>(cube.num_faces()), 4);
  for (std::size_t f = 0; f < cube.num_faces(); ++f)
    for (int c = 0; c < 4; ++c) quads(static_cast<Eigen::Index>(f), c) = static_cast<int>(cube.face_begin(f)[c]);
  const PolygonSoup again = soup_from_arrays(cube.positions, quads);
  EXPECT_EQ(again.face_vertices, cube.face_vertices);
  EXPECT_EQ(again.face_start, cube.face_start);
  EXPECT_EQ(build_surface(again).report.edges, 12u);

  tris(2, 1) = 4;  // one past the last vertex
  try {
    soup_from_arrays(tet, tris);
    FAIL() << "an index outside the positions was taken";
  } catch (const TopologyError& e) {
    EXPECT_STREQ(e.what(), "faces[2][1]: vertex 4 is outside 0..3");
  }
  EXPECT_THROW(soup_from_arrays(tet, FaceArray::Zero(1, 2)), TopologyError);
}

TEST(Validation, TorusHasGenusOne) {
  const Surface s = build_surface(io::read_mesh(data("torus.off")));
  testing::expect_halfedge_invariants(s.mesh);
  EXPECT_EQ(s.report.euler_characteristic, 0);
  ASSERT_TRUE(s.report.genus.has_value());
  EXPECT_EQ(*s.report.genus, 1);
  EXPECT_TRUE(s.report.closed);
}

TEST(Validation, OpenSheetHasOneBoundaryLoop) {
  const Surface s = build_surface(io::read_mesh(data("sheet.obj")));
  testing::expect_halfedge_invariants(s.mesh);
  EXPECT_EQ(s.report.boundary_loops, 1u);
  EXPECT_EQ(s.report.euler_characteristic, 1);
  EXPECT_FALSE(s.report.closed);
  EXPECT_FALSE(s.report.genus.has_value());
}

TEST(Validation, FlippedFaceIsReoriented) {
  const Surface s = build_surface(io::read_mesh(data("flipped_face.off")));
  testing::expect_halfedge_invariants(s.mesh);
  EXPECT_EQ(s.report.reoriented_faces, 1u);
  EXPECT_TRUE(s.report.closed);
  ASSERT_FALSE(s.report.problems.empty());
  // The flipped face now agrees with the cube as written correctly: the same directed edges.
  const Surface good = build_surface(io::read_mesh(data("cube.off")));
  for (Halfedge h : good.mesh.halfedges()) {
    if (good.mesh.is_boundary(h)) continue;
    const Halfedge g = s.mesh.find_halfedge(good.mesh.tail(h), good.mesh.tip(h));
    ASSERT_TRUE(g.valid());
    EXPECT_FALSE(s.mesh.is_boundary(g));
  }
}

TEST(Validation, MoebiusStripIsRefusedButDiagnosed) {
  const PolygonSoup soup = io::read_mesh(data("mobius.off"));
  try {
    build_surface(soup);
    FAIL() << "a non-orientable surface must be refused";
  } catch (const TopologyError& e) {
    EXPECT_NE(std::string(e.what()).find("not orientable"), std::string::npos) << e.what();
  }
  const TopologyReport r = diagnose_surface(soup);
  EXPECT_FALSE(r.orientable);
  EXPECT_EQ(r.boundary_loops, 1u);  // a Moebius strip has a single boundary curve
  EXPECT_EQ(r.euler_characteristic, 0);
  EXPECT_FALSE(r.genus.has_value());
}

TEST(Validation, NonManifoldEdgeIsReported) {
  const TopologyReport r = diagnose_surface(io::read_mesh(data("nonmanifold_edge.off")));
  EXPECT_FALSE(r.manifold);
  EXPECT_EQ(r.nonmanifold_edges, 1u);
  // One report, one mesh: the built one, its third face cut off along the shared edge (7 edges in
  // the file, 8 after the cut): a two-triangle disk and a triangle, chi = 2 C - B = 2.
  EXPECT_EQ(r.edges, 8u);
  EXPECT_EQ(r.euler_characteristic, static_cast<long>(r.vertices) - static_cast<long>(r.edges) + static_cast<long>(r.faces));
  EXPECT_EQ(r.components, 2u);
  EXPECT_EQ(r.boundary_loops, 2u);
  EXPECT_EQ(r.euler_characteristic, 2 * static_cast<long>(r.components) - static_cast<long>(r.boundary_loops));
}

TEST(Validation, NonManifoldVertexIsReported) {
  const Surface s = build_surface(io::read_mesh(data("bowtie.off")));
  EXPECT_FALSE(s.report.manifold);
  EXPECT_EQ(s.report.nonmanifold_vertices, 1u);
  // Counted on the mesh as built: the shared vertex split in two, two separate triangles
  // (two disks: chi = 2 C - B = 2; counting the file's 5 vertices gave chi = 1, which no pair
  // of disks has).
  EXPECT_EQ(s.report.vertices, 6u);
  EXPECT_EQ(s.report.euler_characteristic, 2);
  EXPECT_EQ(s.report.euler_characteristic, 2 * static_cast<long>(s.report.components) - static_cast<long>(s.report.boundary_loops));
  // The split copy sits where the original vertex is.
  ASSERT_EQ(s.positions.rows(), 6);
  EXPECT_EQ(s.positions.row(5), s.positions.row(0));
  testing::expect_halfedge_invariants(s.mesh);
}

TEST(Validation, DegenerateRepeatedAndUnreferenced) {
  PolygonSoup soup;
  soup.positions.resize(6, 3);
  soup.positions << 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 3, 3, 3, 2, 2, 2;
  soup.add_face({0, 1, 2});
  soup.add_face({2, 1, 0});     // same vertex set: repeated
  soup.add_face({1, 3, 3, 2});  // consecutive repeat: collapsed to a triangle
  soup.add_face({0, 1, 0});     // degenerate
  const Surface s = build_surface(soup);
  EXPECT_EQ(s.report.repeated_faces, 1u);
  EXPECT_EQ(s.report.degenerate_faces, 1u);
  EXPECT_EQ(s.report.collapsed_corners, 1u);
  EXPECT_EQ(s.report.unreferenced_vertices, 2u);
  EXPECT_EQ(s.report.faces, 2u);
  testing::expect_halfedge_invariants(s.mesh);
  // Each problem names its first instance, in the file's numbering.
  auto said = [&](const std::string& text) {
    for (const std::string& p : s.report.problems)
      if (p.find(text) != std::string::npos) return true;
    return false;
  };
  EXPECT_TRUE(said("repeated faces dropped, first face 1 ")) << ::testing::PrintToString(s.report.problems);
  EXPECT_TRUE(said("degenerate faces dropped (fewer than 3 distinct vertices), first face 3 "));
  EXPECT_TRUE(said("vertices used by no face, first vertex 4"));
}

bool mentions(const TopologyReport& r, const std::string& text) {
  for (const std::string& p : r.problems)
    if (p.find(text) != std::string::npos) return true;
  return false;
}

TEST(Validation, NonManifoldProblemsNameTheirFirstInstance) {
  const TopologyReport e = diagnose_surface(io::read_mesh(data("nonmanifold_edge.off")));
  EXPECT_TRUE(mentions(e, "non-manifold edges (more than two faces), first edge (0, 1) with 3 faces"))
      << ::testing::PrintToString(e.problems);
  const TopologyReport v = diagnose_surface(io::read_mesh(data("bowtie.off")));
  EXPECT_TRUE(mentions(v, "non-manifold vertices (several face fans) split, first vertex 0"));
  const TopologyReport f = diagnose_surface(io::read_mesh(data("flipped_face.off")));
  EXPECT_TRUE(mentions(f, "faces re-oriented to agree with their neighbours, first face 1 "));
}

TEST(Validation, IndexOutOfRangeThrows) {
  PolygonSoup soup;
  soup.positions.resize(3, 3);
  soup.positions.setZero();
  soup.add_face({0, 1, 7});
  EXPECT_THROW(build_surface(soup), TopologyError);
  PolygonSoup small;
  small.positions.resize(3, 3);
  small.add_face({0, 1});
  EXPECT_THROW(build_surface(small), TopologyError);
}

}  // namespace
}  // namespace malha
