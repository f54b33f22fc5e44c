// The mesh generators behind data/meshes: the topology each promises (closed, manifold,
// Euler characteristic), faces counter-clockwise from outside, the irregular sphere's spread
// of valences, an exported grid that welds back into the generator's grid, and the same file
// for the same arguments.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include <Eigen/Geometry>

#include "malha/solver/discretization/geometry.hpp"
#include "malha/topology/error.hpp"
#include "malha/topology/mesh_generators.hpp"
#include "malha/topology/surface.hpp"

namespace malha {
namespace {

Surface welded(const PolygonSoup& soup) {
  BuildOptions b;
  b.weld_tolerance = -1.0;
  return build_surface(soup, b);
}

// Signed volume of the soup's faces as written: positive when they face outward.
double signed_volume(const PolygonSoup& s) { return enclosed_volume(s, s.positions); }

std::vector<int> valences(const Surface& s) {
  std::vector<std::set<std::uint32_t>> nb(s.mesh.num_vertices());
  for (Face f : s.mesh.faces()) {
    const std::vector<Vertex> vs = s.mesh.vertices(f);
    for (std::size_t i = 0; i < vs.size(); ++i) {
      nb[vs[i].idx()].insert(vs[(i + 1) % vs.size()].idx());
      nb[vs[(i + 1) % vs.size()].idx()].insert(vs[i].idx());
    }
  }
  std::vector<int> out;
  for (const auto& n : nb) out.push_back(static_cast<int>(n.size()));
  return out;
}

void expect_closed_outward(const PolygonSoup& soup, int euler) {
  const Surface s = welded(soup);
  EXPECT_TRUE(s.report.closed);
  EXPECT_TRUE(s.report.manifold);
  EXPECT_EQ(s.report.euler_characteristic, euler);
  EXPECT_EQ(s.report.reoriented_faces, 0u) << "written consistently";
  EXPECT_EQ(s.report.degenerate_faces, 0u);
  EXPECT_GT(signed_volume(soup), 0) << "faces counter-clockwise from outside";
}

TEST(MeshGenerators, IrregularSphereIsClosedOnTheSphereWithValencesThreeToElevenAndMore) {
  for (int rings : {4, 5, 10, 40}) {
    SCOPED_TRACE(rings);
    const PolygonSoup soup = irregular_sphere(rings, 0.7, 3);
    expect_closed_outward(soup, 2);
    EXPECT_LT((soup.positions.rowwise().norm().array() - 0.7).abs().maxCoeff(), 1e-12);
    const std::vector<int> v = valences(welded(soup));
    EXPECT_EQ(*std::min_element(v.begin(), v.end()), 3);
    EXPECT_GE(*std::max_element(v.begin(), v.end()), 11);
    if (rings >= 10) {  // irregular throughout, not only at the poles
      std::set<int> kinds(v.begin(), v.end());
      EXPECT_GE(kinds.size(), 6u);
    }
  }
  // Every triangle faces outward, for many seeds at the fewest rings (where a short polar ring
  // fanned onto a long one could fold a strip inward).
  for (int rings : {4, 5, 8})
    for (unsigned seed = 1; seed <= 40; ++seed) {
      const PolygonSoup soup = irregular_sphere(rings, 0.5, seed);
      for (std::size_t f = 0; f < soup.num_faces(); ++f) {
        const std::uint32_t* v = soup.face_begin(f);
        const Eigen::Vector3d a = soup.positions.row(v[0]), b = soup.positions.row(v[1]), c = soup.positions.row(v[2]);
        ASSERT_GT((b - a).cross(c - a).dot(a + b + c), 0) << rings << " rings, seed " << seed << ", face " << f;
      }
    }
  // The volume converges to the ball's as the rings multiply: the same shape refined.
  const double ball = 4.0 / 3.0 * 3.14159265358979 * 0.7 * 0.7 * 0.7;
  EXPECT_LT(std::abs(signed_volume(irregular_sphere(40, 0.7, 3)) - ball), 0.01 * ball);
}

TEST(MeshGenerators, GenusTwoSurfaceHasEulerCharacteristicMinusTwo) {
  for (int level : {1, 2, 3}) {
    SCOPED_TRACE(level);
    const PolygonSoup soup = genus2(level);
    expect_closed_outward(soup, -2);
    EXPECT_EQ(*welded(soup).report.genus, 2);
    const Eigen::RowVector3d extent = soup.positions.colwise().maxCoeff() - soup.positions.colwise().minCoeff();
    EXPECT_NEAR(extent.y(), 1.0, 0.1);  // 5 units long, size 1, the rounding takes a little
  }
}

TEST(MeshGenerators, QuadSphereIsQuadDominantWithTheAskedShareOfTriangles) {
  const PolygonSoup soup = quad_sphere(12, 0.5, 0.2, 5);
  expect_closed_outward(soup, 2);
  std::size_t quads = 0, triangles = 0;
  for (std::size_t f = 0; f < soup.num_faces(); ++f) (soup.face_size(f) == 4 ? quads : triangles) += 1;
  const double split = static_cast<double>(triangles) / 2 / (6 * 12 * 12);
  EXPECT_NEAR(split, 0.2, 0.03);
  EXPECT_GT(quads, triangles);
  const std::vector<int> v = valences(welded(soup));
  EXPECT_EQ(std::count(v.begin(), v.end(), 3), 8) << "the cube's corners";
  expect_closed_outward(quad_sphere(1, 0.5, 0.0, 1), 2);  // the cube itself
}

TEST(MeshGenerators, ExportedGridWeldsBackIntoTheGeneratorsGrid) {
  for (GridKind kind : {GridKind::plane, GridKind::cylinder, GridKind::sphere, GridKind::torus}) {
    SCOPED_TRACE(name_of(kind));
    GridSpec spec;
    spec.kind = kind;
    spec.rows = 7, spec.cols = 10;
    const ExportedGrid e = exported_grid(spec);
    const GridSurface g = make_grid(spec);
    const Surface s = welded(e.soup);
    EXPECT_EQ(s.mesh.num_vertices(), g.mesh.num_vertices()) << "seams and poles welded closed";
    EXPECT_EQ(s.report.euler_characteristic, g.mesh.num_vertices() - g.mesh.num_edges() + g.mesh.num_faces());
    EXPECT_EQ(e.soup.corner_uv.size(), e.soup.face_vertices.size());
    for (int m = 0; m < e.node_rows; ++m)
      for (int n = 0; n < e.node_cols; ++n) {
        const long v = e.node_vertex[static_cast<std::size_t>(m * e.node_cols + n)];
        if (v < 0) {
          EXPECT_TRUE(kind == GridKind::sphere && (m == 0 || m == e.node_rows - 1) && n == e.node_cols - 1);
          continue;
        }
        EXPECT_EQ((e.soup.positions.row(v) - g.positions.row(g.vertex(m, n).idx())).norm(), 0.0);
        EXPECT_DOUBLE_EQ(e.soup.uv(v, 0), static_cast<double>(m) / (e.node_rows - 1));
        EXPECT_DOUBLE_EQ(e.soup.uv(v, 1), static_cast<double>(n) / (e.node_cols - 1));
      }
    if (kind == GridKind::sphere || kind == GridKind::torus) {
      EXPECT_GT(signed_volume(e.soup), 0);
    }
  }
  GridSpec plane;
  EXPECT_EQ(exported_grid(plane, false).soup.uv.rows(), 0);
}

TEST(MeshGenerators, SameArgumentsSameFileOtherSeedOtherFile) {
  const PolygonSoup a = irregular_sphere(8, 0.5, 11), b = irregular_sphere(8, 0.5, 11), c = irregular_sphere(8, 0.5, 12);
  EXPECT_EQ(a.face_vertices, b.face_vertices);
  EXPECT_EQ((a.positions - b.positions).norm(), 0.0);
  EXPECT_TRUE(a.face_vertices != c.face_vertices || a.positions.rows() != c.positions.rows() ||
              (a.positions - c.positions).norm() > 0);
  const PolygonSoup q1 = quad_sphere(5, 0.5, 0.3, 2), q2 = quad_sphere(5, 0.5, 0.3, 2), q3 = quad_sphere(5, 0.5, 0.3, 3);
  EXPECT_EQ(q1.face_start, q2.face_start);
  EXPECT_EQ(q1.face_vertices, q2.face_vertices);
  EXPECT_EQ((q1.positions - q2.positions).norm(), 0.0);
  EXPECT_NE(q1.face_vertices, q3.face_vertices) << "another seed splits other quads";
}

TEST(MeshGenerators, BadArgumentsAreRefused) {
  EXPECT_THROW(irregular_sphere(3), Error);
  EXPECT_THROW(irregular_sphere(1001), Error);
  EXPECT_THROW(irregular_sphere(5, -1.0), Error);
  EXPECT_THROW(irregular_sphere(5, std::nan("")), Error);
  EXPECT_THROW(genus2(61), Error);
  EXPECT_THROW(quad_sphere(301), Error);
  EXPECT_THROW(quad_sphere(3, 0.5, std::nan("")), Error);
  EXPECT_THROW(genus2(0), Error);
  EXPECT_THROW(quad_sphere(0), Error);
  EXPECT_THROW(quad_sphere(3, 0.5, 1.5), Error);
  GridSpec bad;
  bad.kind = GridKind::sphere;
  bad.cols = 5;
  EXPECT_THROW(exported_grid(bad), Error);
}

}  // namespace
}  // namespace malha
