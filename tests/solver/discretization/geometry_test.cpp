// The per-step geometry (vertex area vectors, normals, areas) against the Eigen-row form it
// replaced, kept here as the reference: bit for bit on triangles, quads and mixed polygons, and
// against properties that do not share its code (a closed surface's vector area is zero, its
// areas sum to the sphere's, normals are unit and point outward).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "malha/solver/discretization/geometry.hpp"
#include "malha/topology/error.hpp"
#include "malha/topology/mesh_generators.hpp"

namespace malha {
namespace {

Eigen::RowVector3d reference_area_vector(const FaceList& f, std::size_t face, const Points& R) {
  Eigen::RowVector3d a = Eigen::RowVector3d::Zero();
  const std::uint32_t s = f.face_start[face], e = f.face_start[face + 1];
  const Eigen::RowVector3d p0 = R.row(f.face_vertices[s]);
  for (std::uint32_t k = s + 1; k + 1 < e; ++k)
    a += 0.5 * (R.row(f.face_vertices[k]) - p0).cross(R.row(f.face_vertices[k + 1]) - p0);
  return a;
}

Points reference_vertex_normals(const FaceList& f, const Points& R) {
  Points n = Points::Zero(R.rows(), 3);
  for (std::size_t face = 0; face < f.num_faces(); ++face) {
    const Eigen::RowVector3d a = reference_area_vector(f, face, R);
    const double share = 1.0 / (f.face_start[face + 1] - f.face_start[face]);
    for (std::uint32_t k = f.face_start[face]; k < f.face_start[face + 1]; ++k) n.row(f.face_vertices[k]) += share * a;
  }
  for (Eigen::Index i = 0; i < n.rows(); ++i) {
    const double len = n.row(i).norm();
    if (len > 0) n.row(i) /= len;
  }
  return n;
}

// Quads and triangles in one mesh (15% of the quad sphere's quads split).
PolygonSoup mixed_sphere() { return quad_sphere(6, 0.5, 0.15, 3); }

TEST(Geometry, NormalsAreTheEigenFormsBitForBit) {
  for (const PolygonSoup& soup : {irregular_sphere(12), mixed_sphere(), genus2(2)}) {
    Points R = soup.positions;
    R += 0.01 * Points::Random(R.rows(), 3);  // off the sphere: no symmetry to hide an index slip
    const Points n = vertex_normals(soup, R), ref = reference_vertex_normals(soup, R);
    EXPECT_EQ((n - ref).cwiseAbs().maxCoeff(), 0.0);
    const Points gathered = vertex_normals(soup, vertex_faces(soup, soup.num_vertices()), R);
    EXPECT_EQ((gathered - ref).cwiseAbs().maxCoeff(), 0.0);
    Eigen::VectorXd areas = Eigen::VectorXd::Zero(R.rows());
    for (std::size_t face = 0; face < soup.num_faces(); ++face)
      for (std::uint32_t k = soup.face_start[face]; k < soup.face_start[face + 1]; ++k)
        areas[soup.face_vertices[k]] += reference_area_vector(soup, face, R).norm() / static_cast<double>(soup.face_size(face));
    EXPECT_EQ((vertex_areas(soup, R) - areas).cwiseAbs().maxCoeff(), 0.0);
    for (Eigen::Index i = 0; i < n.rows(); ++i) EXPECT_NEAR(n.row(i).norm(), 1.0, 1e-15);
  }
}

TEST(Geometry, AClosedSurfacesVectorAreaVanishesAndItsAreasSumToTheSpheres) {
  const PolygonSoup soup = quad_sphere(24, 0.5, 0.15, 1);
  const Points& R = soup.positions;
  const Points a = vertex_area_vectors(soup, R);
  EXPECT_LT(a.colwise().sum().norm(), 1e-14);
  // Inscribed polygons: the area approaches 4 pi r^2 from below, within the chords' sag.
  const double area = vertex_areas(soup, R).sum(), sphere = 4 * M_PI * 0.25;
  EXPECT_LT(area, sphere);
  EXPECT_GT(area, 0.995 * sphere);
  const Points n = vertex_normals(soup, R);
  for (Eigen::Index i = 0; i < n.rows(); ++i) EXPECT_GT(n.row(i).dot(R.row(i).normalized()), 0.99);
  EXPECT_NEAR(enclosed_volume(soup, R), 4.0 / 3.0 * M_PI * 0.125, 0.006);
}

TEST(Geometry, AVertexWithoutFacesHasAZeroNormal) {
  FaceList f;
  f.add_face({0, 1, 2});
  Points R(4, 3);
  R << 0, 0, 0, 1, 0, 0, 0, 1, 0, 5, 5, 5;
  const Points n = vertex_normals(f, R);
  EXPECT_EQ(n.row(3).norm(), 0.0);
  EXPECT_EQ(vertex_normals(f, vertex_faces(f, 4), R), n);
  EXPECT_THROW(vertex_faces(f, 2), Error);
  EXPECT_EQ(n(0, 2), 1.0);
  EXPECT_DOUBLE_EQ(vertex_areas(f, R).sum(), 0.5);
}

}  // namespace
}  // namespace malha
