#include "solver/terms/hinge_bending.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>

#include "solver/linear/sparse_slots.hpp"
#include "topology/error.hpp"

namespace malha {

namespace {
Eigen::Vector3d area_vector(const FaceList& f, std::uint32_t face, const Points& R) {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  const std::uint32_t s = f.face_start[face], e = f.face_start[face + 1];
  for (std::uint32_t k = s; k < e; ++k) {
    const std::uint32_t next = k + 1 < e ? k + 1 : s;
    a += 0.5 * Eigen::Vector3d(R.row(f.face_vertices[k]).transpose()).cross(R.row(f.face_vertices[next]).transpose());
  }
  return a;
}
}  // namespace

HingeBendingTerm::HingeBendingTerm(FaceList faces, const Points& rest, const Eigen::VectorXd& xi)
    : faces_(std::move(faces)), rest_(rest) {
  // Edges by their endpoints: (face, the edge runs a -> b in it).
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::pair<std::uint32_t, bool>>> edges;
  for (std::uint32_t f = 0; f < faces_.num_faces(); ++f) {
    const std::uint32_t s = faces_.face_start[f], e = faces_.face_start[f + 1];
    for (std::uint32_t k = s; k < e; ++k) {
      const std::uint32_t a = faces_.face_vertices[k], b = faces_.face_vertices[k + 1 < e ? k + 1 : s];
      edges[{std::min(a, b), std::max(a, b)}].push_back({f, a < b});
    }
  }
  for (const auto& [key, sides] : edges) {
    if (sides.size() != 2 || sides[0].second == sides[1].second) continue;  // boundary, non-manifold or unoriented
    Hinge h;
    const bool first_forward = sides[0].second;
    h.face[0] = first_forward ? sides[0].first : sides[1].first;
    h.face[1] = first_forward ? sides[1].first : sides[0].first;
    h.tail = key.first;
    h.tip = key.second;
    for (std::uint32_t f : h.face)
      for (std::uint32_t k = faces_.face_start[f]; k < faces_.face_start[f + 1]; ++k) h.dofs.push_back(faces_.face_vertices[k]);
    std::sort(h.dofs.begin(), h.dofs.end());
    h.dofs.erase(std::unique(h.dofs.begin(), h.dofs.end()), h.dofs.end());
    const double areas = area_vector(faces_, h.face[0], rest).norm() + area_vector(faces_, h.face[1], rest).norm();
    if (!(areas > 0)) continue;
    const double length2 = (rest.row(h.tip) - rest.row(h.tail)).squaredNorm();
    h.stiffness = 0.5 * (xi[h.tail] + xi[h.tip]) * 3.0 * length2 / areas;
    h.rest_angle = 0;
    hinges_.push_back(h);
    hinges_.back().rest_angle = angle(hinges_.back(), rest, nullptr);
  }
}

double HingeBendingTerm::angle(const Hinge& h, const Points& R, std::vector<Eigen::Vector3d>* gradient) const {
  const Eigen::Vector3d a0 = area_vector(faces_, h.face[0], R), a1 = area_vector(faces_, h.face[1], R);
  const Eigen::Vector3d edge = (R.row(h.tip) - R.row(h.tail)).transpose();
  const double la0 = a0.norm(), la1 = a1.norm(), le = edge.norm();
  if (!(la0 > 0) || !(la1 > 0) || !(le > 0)) {
    if (gradient) gradient->assign(h.dofs.size(), Eigen::Vector3d::Zero());
    return h.rest_angle;
  }
  const Eigen::Vector3d n0 = a0 / la0, n1 = a1 / la1, e = edge / le;
  const double s = n0.cross(n1).dot(e), c = n0.dot(n1), q = s * s + c * c;
  const double theta = std::atan2(s, c);
  if (!gradient) return theta;
  if (!(q > 1e-12)) {  // a non-planar polygon whose mean normal lies along the edge: no angle to turn
    gradient->assign(h.dofs.size(), Eigen::Vector3d::Zero());
    return theta;
  }
  // d theta = (c ds - s dc) / (s^2 + c^2), s = n0 . (n1 x e) = n1 . (e x n0), c = n0 . n1.
  const Eigen::Vector3d g_n0 = (c * n1.cross(e) - s * n1) / q;
  const Eigen::Vector3d g_n1 = (c * e.cross(n0) - s * n0) / q;
  const Eigen::Vector3d g_e = (c / q) * n0.cross(n1);
  // Through the unit normals into the vector areas, and through the areas into the vertices:
  // d a = 1/2 (p_prev - p_next) x d p_j for corner j of the face.
  const Eigen::Vector3d g_a[2] = {(g_n0 - n0.dot(g_n0) * n0) / la0, (g_n1 - n1.dot(g_n1) * n1) / la1};
  gradient->assign(h.dofs.size(), Eigen::Vector3d::Zero());
  auto at = [&](std::uint32_t dof) -> Eigen::Vector3d& {
    return (*gradient)[static_cast<std::size_t>(std::lower_bound(h.dofs.begin(), h.dofs.end(), dof) - h.dofs.begin())];
  };
  for (int side = 0; side < 2; ++side) {
    const std::uint32_t f = h.face[side], s0 = faces_.face_start[f], s1 = faces_.face_start[f + 1];
    for (std::uint32_t k = s0; k < s1; ++k) {
      const std::uint32_t prev = faces_.face_vertices[k > s0 ? k - 1 : s1 - 1], next = faces_.face_vertices[k + 1 < s1 ? k + 1 : s0];
      const Eigen::Vector3d u = (R.row(prev) - R.row(next)).transpose();
      at(faces_.face_vertices[k]) += 0.5 * g_a[side].cross(u);
    }
  }
  const Eigen::Vector3d g_tip = (g_e - e.dot(g_e) * e) / le;
  at(h.tip) += g_tip;
  at(h.tail) -= g_tip;
  return theta;
}

Eigen::VectorXd HingeBendingTerm::angles(const Points& R) const {
  Eigen::VectorXd out(static_cast<Eigen::Index>(hinges_.size()));
  for (std::size_t k = 0; k < hinges_.size(); ++k) out[static_cast<Eigen::Index>(k)] = angle(hinges_[k], R, nullptr);
  return out;
}

// theta - theta0 on (-pi, pi]: a hinge folded through +-pi has turned a little, not 2 pi.
double HingeBendingTerm::turn(const Hinge& h, double theta) { return std::remainder(theta - h.rest_angle, 2 * M_PI); }

double HingeBendingTerm::energy(const Points& R) const {
  double e = 0;
  for (const Hinge& h : hinges_) {
    const double d = turn(h, angle(h, R, nullptr));
    e += h.stiffness * d * d;
  }
  return e;
}

void HingeBendingTerm::add_force(const Points& R, Points& F) const {
  std::vector<Eigen::Vector3d> g;
  for (const Hinge& h : hinges_) {
    const double d = turn(h, angle(h, R, &g));
    for (std::size_t k = 0; k < h.dofs.size(); ++k) F.row(h.dofs[k]) -= 2 * h.stiffness * d * g[k].transpose();
  }
}

void HingeBendingTerm::pattern_entries(std::vector<std::pair<int, int>>& entries) const {
  for (const Hinge& h : hinges_)
    for (std::uint32_t a : h.dofs)
      for (std::uint32_t b : h.dofs) entries.emplace_back(static_cast<int>(a), static_cast<int>(b));
}

void HingeBendingTerm::bind(const SparseMatrix& pattern) {
  pattern_ = pattern;
  slots_.clear();
  for (const Hinge& h : hinges_) {
    std::vector<int> s;
    for (std::uint32_t a : h.dofs)
      for (std::uint32_t b : h.dofs) s.push_back(slot_of(pattern, static_cast<int>(a), static_cast<int>(b)));
    slots_.push_back(std::move(s));
  }
  // The rest hinges' scalar stiffness: 2 k w w^T with w the component of grad(theta) at rest
  // along the mean rest normal of the two faces.
  constant_values_.assign(static_cast<std::size_t>(pattern.nonZeros()), 0.0);
  std::vector<Eigen::Vector3d> g;
  for (std::size_t k = 0; k < hinges_.size(); ++k) {
    const Hinge& h = hinges_[k];
    angle(h, rest_, &g);
    const Eigen::Vector3d normal =
        (area_vector(faces_, h.face[0], rest_).normalized() + area_vector(faces_, h.face[1], rest_).normalized()).normalized();
    const std::size_t m = h.dofs.size();
    for (std::size_t a = 0; a < m; ++a)
      for (std::size_t b = 0; b < m; ++b)
        constant_values_[static_cast<std::size_t>(slots_[k][a * m + b])] += 2 * h.stiffness * normal.dot(g[a]) * normal.dot(g[b]);
  }
  // The lagged load multiplies by it every step: kept as a matrix, not rebuilt per step.
  constant_matrix_ = pattern;
  std::copy(constant_values_.begin(), constant_values_.end(), constant_matrix_.valuePtr());
}

void HingeBendingTerm::add_lagged_stiffness(const Points&, double* values) const {
  for (std::size_t k = 0; k < constant_values_.size(); ++k) values[k] += constant_values_[k];
}

void HingeBendingTerm::add_lagged_load(const Points& R, Points& b) const {
  b += constant_matrix_ * R;
  add_force(R, b);
}

void HingeBendingTerm::add_hessian(const Points& R, const Points&, BlockHessian& H) const {
  std::vector<Eigen::Vector3d> g;
  for (std::size_t k = 0; k < hinges_.size(); ++k) {
    const Hinge& h = hinges_[k];
    angle(h, R, &g);
    const std::size_t m = h.dofs.size();
    for (std::size_t a = 0; a < m; ++a)
      for (std::size_t b = 0; b < m; ++b) H.add(slots_[k][a * m + b], (2 * h.stiffness) * g[a] * g[b].transpose());
  }
}

}  // namespace malha
