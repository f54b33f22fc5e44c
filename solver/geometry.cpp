#include "solver/geometry.hpp"

#include <Eigen/Geometry>

namespace malha {

FaceList face_list(const HalfedgeMesh& mesh) {
  FaceList f;
  for (Face face : mesh.faces()) {
    for (Vertex v : mesh.vertices(face)) f.vertices.push_back(v.idx());
    f.start.push_back(static_cast<std::uint32_t>(f.vertices.size()));
  }
  return f;
}

namespace {
// The vector area of a polygon (half the sum of corner cross products): normal times area.
Eigen::RowVector3d area_vector(const FaceList& f, std::size_t face, const Points& R) {
  Eigen::RowVector3d a = Eigen::RowVector3d::Zero();
  const std::uint32_t s = f.start[face], e = f.start[face + 1];
  const Eigen::RowVector3d p0 = R.row(f.vertices[s]);
  for (std::uint32_t k = s + 1; k + 1 < e; ++k)
    a += 0.5 * (R.row(f.vertices[k]) - p0).cross(R.row(f.vertices[k + 1]) - p0);
  return a;
}
}  // namespace

Points vertex_area_vectors(const FaceList& f, const Points& R) {
  Points out = Points::Zero(R.rows(), 3);
  for (std::size_t face = 0; face < f.num_faces(); ++face) {
    const Eigen::RowVector3d a = area_vector(f, face, R);
    const double share = 1.0 / (f.start[face + 1] - f.start[face]);
    for (std::uint32_t k = f.start[face]; k < f.start[face + 1]; ++k) out.row(f.vertices[k]) += share * a;
  }
  return out;
}

Points vertex_normals(const FaceList& f, const Points& R) {
  Points n = vertex_area_vectors(f, R);
  for (Eigen::Index i = 0; i < n.rows(); ++i) {
    const double len = n.row(i).norm();
    if (len > 0) n.row(i) /= len;
  }
  return n;
}

Eigen::VectorXd vertex_areas(const FaceList& f, const Points& R) {
  Eigen::VectorXd out = Eigen::VectorXd::Zero(R.rows());
  for (std::size_t face = 0; face < f.num_faces(); ++face) {
    const double a = area_vector(f, face, R).norm() / (f.start[face + 1] - f.start[face]);
    for (std::uint32_t k = f.start[face]; k < f.start[face + 1]; ++k) out[f.vertices[k]] += a;
  }
  return out;
}

double enclosed_volume(const FaceList& f, const Points& R) {
  double v = 0;
  for (std::size_t face = 0; face < f.num_faces(); ++face) {
    const std::uint32_t s = f.start[face], e = f.start[face + 1];
    const Eigen::RowVector3d p0 = R.row(f.vertices[s]);
    for (std::uint32_t k = s + 1; k + 1 < e; ++k)
      v += p0.dot(Eigen::RowVector3d(R.row(f.vertices[k])).cross(Eigen::RowVector3d(R.row(f.vertices[k + 1])))) / 6.0;
  }
  return v;
}

}  // namespace malha
