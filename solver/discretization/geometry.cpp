#include "malha/solver/discretization/geometry.hpp"

#include <Eigen/Geometry>
#include <algorithm>

namespace malha {

namespace {
// The vector area of a polygon (half the sum of corner cross products): normal times area.
Eigen::RowVector3d area_vector(const FaceList& f, std::size_t face, const Points& R) {
  Eigen::RowVector3d a = Eigen::RowVector3d::Zero();
  const std::uint32_t s = f.face_start[face], e = f.face_start[face + 1];
  const Eigen::RowVector3d p0 = R.row(f.face_vertices[s]);
  for (std::uint32_t k = s + 1; k + 1 < e; ++k)
    a += 0.5 * (R.row(f.face_vertices[k]) - p0).cross(R.row(f.face_vertices[k + 1]) - p0);
  return a;
}
}  // namespace

Points vertex_area_vectors(const FaceList& f, const Points& R) {
  Points out = Points::Zero(R.rows(), 3);
  for (std::size_t face = 0; face < f.num_faces(); ++face) {
    const Eigen::RowVector3d a = area_vector(f, face, R);
    const double share = 1.0 / (f.face_start[face + 1] - f.face_start[face]);
    for (std::uint32_t k = f.face_start[face]; k < f.face_start[face + 1]; ++k) out.row(f.face_vertices[k]) += share * a;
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
    const double a = area_vector(f, face, R).norm() / (f.face_start[face + 1] - f.face_start[face]);
    for (std::uint32_t k = f.face_start[face]; k < f.face_start[face + 1]; ++k) out[f.face_vertices[k]] += a;
  }
  return out;
}

double enclosed_volume(const FaceList& f, const Points& R) {
  double v = 0;
  for (std::size_t face = 0; face < f.num_faces(); ++face) {
    const std::uint32_t s = f.face_start[face], e = f.face_start[face + 1];
    const Eigen::RowVector3d p0 = R.row(f.face_vertices[s]);
    for (std::uint32_t k = s + 1; k + 1 < e; ++k)
      v += p0.dot(Eigen::RowVector3d(R.row(f.face_vertices[k])).cross(Eigen::RowVector3d(R.row(f.face_vertices[k + 1])))) / 6.0;
  }
  return v;
}

std::size_t orient_outward(const HalfedgeMesh& mesh, const Points& R, FaceList& f) {
  VertexData<std::uint32_t> component;
  const std::size_t n = mesh.connected_components(component);
  std::vector<double> volume(n, 0.0);
  std::vector<char> open(n, 0);
  for (Halfedge h : mesh.halfedges())
    if (mesh.is_boundary(h)) open[component[mesh.tip(h)]] = 1;
  for (std::size_t face = 0; face < f.num_faces(); ++face) {
    const std::uint32_t s = f.face_start[face], e = f.face_start[face + 1];
    const Eigen::RowVector3d p0 = R.row(f.face_vertices[s]);
    double v = 0;
    for (std::uint32_t k = s + 1; k + 1 < e; ++k)
      v += p0.dot(Eigen::RowVector3d(R.row(f.face_vertices[k])).cross(Eigen::RowVector3d(R.row(f.face_vertices[k + 1])))) / 6.0;
    volume[component[Vertex(f.face_vertices[s])]] += v;
  }
  std::size_t turned = 0;
  for (std::size_t c = 0; c < n; ++c) turned += !open[c] && volume[c] < 0;
  if (!turned) return 0;
  for (std::size_t face = 0; face < f.num_faces(); ++face) {
    const std::uint32_t c = component[Vertex(f.face_vertices[f.face_start[face]])];
    if (!open[c] && volume[c] < 0)
      std::reverse(f.face_vertices.begin() + f.face_start[face], f.face_vertices.begin() + f.face_start[face + 1]);
  }
  return turned;
}

}  // namespace malha
