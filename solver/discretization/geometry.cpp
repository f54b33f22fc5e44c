#include "malha/solver/discretization/geometry.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>

#include "malha/solver/parallel.hpp"
#include "malha/solver/simd_clones_impl.hpp"
#include "malha/topology/error.hpp"

namespace malha {

namespace {
// The vector area of a polygon (half the sum of its fan's cross products): normal times area.
// Raw column reads instead of Eigen rows of a column-major matrix, which cost a gather per row
// and made the normals a sixth of an explicit step; the operations and their order are
// Eigen's: a = 0, then a += 0.5 (pk - p0) x (pk+1 - p0) for each fan triangle.
inline void area_vector(const FaceList& f, std::size_t face, const double* __restrict x, Eigen::Index n, double (&a)[3]) {
  const std::uint32_t s = f.face_start[face], e = f.face_start[face + 1];
  const std::uint32_t* v = f.face_vertices.data();
  const double p0[3] = {x[v[s]], x[v[s] + n], x[v[s] + 2 * n]};
  a[0] = a[1] = a[2] = 0;
  for (std::uint32_t k = s + 1; k + 1 < e; ++k) {
    const std::uint32_t b = v[k], c = v[k + 1];
    const double u[3] = {x[b] - p0[0], x[b + n] - p0[1], x[b + 2 * n] - p0[2]};
    const double w[3] = {x[c] - p0[0], x[c + n] - p0[1], x[c + 2 * n] - p0[2]};
    a[0] += 0.5 * (u[1] * w[2] - u[2] * w[1]);
    a[1] += 0.5 * (u[2] * w[0] - u[0] * w[2]);
    a[2] += 0.5 * (u[0] * w[1] - u[1] * w[0]);
  }
}
}  // namespace

Points vertex_area_vectors(const FaceList& f, const Points& R) {
  Points out = Points::Zero(R.rows(), 3);
  const Eigen::Index n = R.rows();
  double* o = out.data();
  for (std::size_t face = 0; face < f.num_faces(); ++face) {
    double a[3];
    area_vector(f, face, R.data(), n, a);
    const double share = 1.0 / (f.face_start[face + 1] - f.face_start[face]);
    for (std::uint32_t k = f.face_start[face]; k < f.face_start[face + 1]; ++k) {
      const std::uint32_t v = f.face_vertices[k];
      o[v] += share * a[0];
      o[v + n] += share * a[1];
      o[v + 2 * n] += share * a[2];
    }
  }
  return out;
}

namespace {
// The scratch array (malha::scratch) of the normals' per-face area vectors.
constexpr int kNormalsScratch = 4;

// Each row of A scaled to unit length, rows of zero length left zero. Branch-free, so that it
// runs on SIMD lanes (a square root and three divisions a row were a tenth of an explicit
// step); dividing by 1 where the length is 0 leaves the zeros as they were. A row holding a
// NaN becomes all NaN (its length is NaN), where a branch on len > 0 left its other entries.
MALHA_SIMD_CLONES void normalize_columns(Eigen::Index n, double* __restrict x, double* __restrict y, double* __restrict z) {
  for (Eigen::Index i = 0; i < n; ++i) {
    const double len = std::sqrt(x[i] * x[i] + (y[i] * y[i] + z[i] * z[i]));  // as Eigen sums a matrix row
    const double d = len + static_cast<double>(len == 0);  // a select GCC vectorizes; len itself when > 0
    x[i] /= d;
    y[i] /= d;
    z[i] /= d;
  }
}
void normalize_rows(Points& A) { normalize_columns(A.rows(), A.col(0).data(), A.col(1).data(), A.col(2).data()); }
}  // namespace

Points vertex_normals(const FaceList& f, const Points& R) {
  Points out = vertex_area_vectors(f, R);
  normalize_rows(out);
  return out;
}

VertexFaces vertex_faces(const FaceList& f, std::size_t num_vertices) {
  VertexFaces v;
  v.start.assign(num_vertices + 1, 0);
  for (std::uint32_t c : f.face_vertices) {
    if (c >= num_vertices)
      throw Error("vertex_faces: a face names vertex " + std::to_string(c) + " of " + std::to_string(num_vertices));
    ++v.start[c + 1];
  }
  for (std::size_t i = 0; i < num_vertices; ++i) v.start[i + 1] += v.start[i];
  v.face.resize(f.face_vertices.size());
  std::vector<std::uint32_t> next(v.start.begin(), v.start.end() - 1);
  for (std::size_t face = 0; face < f.num_faces(); ++face)
    for (std::uint32_t k = f.face_start[face]; k < f.face_start[face + 1]; ++k)
      v.face[next[f.face_vertices[k]]++] = static_cast<std::uint32_t>(face);
  return v;
}

Points vertex_normals(const FaceList& f, const VertexFaces& incident, const Points& R) {
  const Eigen::Index n = R.rows();
  if (incident.start.size() != static_cast<std::size_t>(n) + 1)
    throw Error("vertex_normals: the incidence is for another vertex count");
  // Each face's area vector over its corners, x y z arrays of F.
  const std::size_t F = f.num_faces();
  double* share = scratch(kNormalsScratch, 3 * F);
  for (std::size_t face = 0; face < F; ++face) {
    double a[3];
    area_vector(f, face, R.data(), n, a);
    const double s = 1.0 / (f.face_start[face + 1] - f.face_start[face]);
    for (std::size_t t = 0; t < 3; ++t) share[face + t * F] = s * a[t];
  }
  Points out(n, 3);
  double* o = out.data();
  for (Eigen::Index i = 0; i < n; ++i) {
    double acc[3] = {0, 0, 0};
    for (std::uint32_t k = incident.start[static_cast<std::size_t>(i)]; k < incident.start[static_cast<std::size_t>(i) + 1]; ++k)
      for (std::size_t t = 0; t < 3; ++t) acc[t] += share[incident.face[k] + t * F];
    o[i] = acc[0];
    o[i + n] = acc[1];
    o[i + 2 * n] = acc[2];
  }
  normalize_rows(out);
  return out;
}

Eigen::VectorXd vertex_areas(const FaceList& f, const Points& R) {
  Eigen::VectorXd out = Eigen::VectorXd::Zero(R.rows());
  for (std::size_t face = 0; face < f.num_faces(); ++face) {
    double v[3];
    area_vector(f, face, R.data(), R.rows(), v);
    const double a = std::sqrt((v[0] * v[0] + v[1] * v[1]) + v[2] * v[2]) / (f.face_start[face + 1] - f.face_start[face]);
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
