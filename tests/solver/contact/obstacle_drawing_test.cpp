// An obstacle is drawn as what it models: a sphere's triangles lie on the sphere and enclose
// nearly its volume, a box's enclose exactly its volume, a plate is its square facing its
// normal, and a closed mesh is drawn outward whichever way its file lists the faces.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "malha/solver/contact/obstacle.hpp"
#include "malha/topology/halfedge_mesh.hpp"
#include "malha/topology/mesh_generators.hpp"

namespace malha {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Vector3d vertex(const ObstacleDrawing& d, std::uint32_t v) { return d.vertices.row(v).transpose(); }

// The enclosed volume by the divergence theorem (positive for outward triangles), and the
// least of (normal . (centroid - inside)) / |normal| over the triangles.
struct Measure {
  double volume = 0, least_outwardness = 1e300;
};
Measure measure(const ObstacleDrawing& d, const Eigen::Vector3d& inside) {
  Measure m;
  for (std::size_t t = 0; t < d.triangles.size(); t += 3) {
    const Eigen::Vector3d a = vertex(d, d.triangles[t]), b = vertex(d, d.triangles[t + 1]), c = vertex(d, d.triangles[t + 2]);
    m.volume += a.dot(b.cross(c)) / 6;
    const Eigen::Vector3d n = (b - a).cross(c - a);
    m.least_outwardness = std::min(m.least_outwardness, n.normalized().dot((a + b + c) / 3 - inside));
  }
  return m;
}

ContactParameters contact() {
  ContactParameters p;
  p.epsilon = 0.02;
  return p;
}

TEST(ObstacleDrawing, ASphereIsDrawnOnItselfOutwardWithNearlyItsVolume) {
  const Eigen::Vector3d c(0.3, -0.2, 0.1);
  const Obstacle o = Obstacle::sphere(c, 0.4, contact());
  const ObstacleDrawing& d = o.drawing();
  for (Eigen::Index v = 0; v < d.vertices.rows(); ++v) EXPECT_NEAR((d.vertices.row(v).transpose() - c).norm(), 0.4, 1e-12);
  const Measure m = measure(d, c);
  // An inscribed polyhedron of 24 x 48 quads: 0.71% short of 4/3 pi r^3.
  const double ball = 4.0 / 3 * kPi * 0.4 * 0.4 * 0.4;
  EXPECT_NEAR(m.volume / ball, 0.99288, 1e-5);
  EXPECT_GT(m.least_outwardness, 0.39);
}

TEST(ObstacleDrawing, ABoxEnclosesExactlyItsVolumeFacingOutward) {
  const Eigen::Vector3d c(1, 2, 3), size(0.5, 0.2, 0.8);
  const Measure m = measure(Obstacle::box(c, size, contact()).drawing(), c);
  EXPECT_NEAR(m.volume, 0.5 * 0.2 * 0.8, 1e-14);
  EXPECT_NEAR(m.least_outwardness, 0.1, 1e-12);  // the nearest faces are 0.2 / 2 from the centre
}

TEST(ObstacleDrawing, APlateIsItsSquareFacingItsNormal) {
  const Eigen::Vector3d point(0, -0.05, 0.2), normal = Eigen::Vector3d(1, 2, 0.5).normalized();
  const Obstacle plate = Obstacle::plane(point, normal, 3, contact());
  const ObstacleDrawing& d = plate.drawing();
  ASSERT_EQ(d.triangles.size(), 6u);
  double area = 0;
  for (std::size_t t = 0; t < 6; t += 3) {
    const Eigen::Vector3d a = vertex(d, d.triangles[t]), b = vertex(d, d.triangles[t + 1]), c = vertex(d, d.triangles[t + 2]);
    const Eigen::Vector3d n = (b - a).cross(c - a);
    area += n.norm() / 2;
    EXPECT_NEAR(n.normalized().dot(normal), 1, 1e-12);
  }
  EXPECT_NEAR(area, 9, 1e-12);
  const Eigen::Vector3d mean = d.vertices.colwise().mean().transpose();
  EXPECT_NEAR((mean - point).norm(), 0, 1e-12);
}

TEST(ObstacleDrawing, AClosedMeshIsDrawnOutwardEitherWayItsFileRuns) {
  PolygonSoup soup = irregular_sphere(8, 0.5);
  const double outward = measure(Obstacle::mesh(HalfedgeMesh::from_soup(soup), soup.positions, contact()).drawing(),
                                 Eigen::Vector3d::Zero()).volume;
  for (std::size_t f = 0; f < soup.num_faces(); ++f)
    std::reverse(soup.face_vertices.begin() + soup.face_start[f], soup.face_vertices.begin() + soup.face_start[f + 1]);
  const Obstacle flipped = Obstacle::mesh(HalfedgeMesh::from_soup(soup), soup.positions, contact());
  const Measure m = measure(flipped.drawing(), Eigen::Vector3d::Zero());
  EXPECT_GT(outward, 0.9 * 4.0 / 3 * kPi * 0.125);
  EXPECT_NEAR(m.volume, outward, 1e-12);
  EXPECT_GT(m.least_outwardness, 0);
}

}  // namespace
}  // namespace malha
