#include "solver/terms/hinge_bending.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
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

namespace {

// A polygon's triangulations without a preferred diagonal, each with its weight: a triangle
// itself; a quad's two (1/2 each); an n-gon's n fans, one from each corner (1/n each).
std::vector<std::pair<double, std::vector<std::array<std::uint32_t, 3>>>> triangulations(const std::uint32_t* v, std::size_t n) {
  std::vector<std::pair<double, std::vector<std::array<std::uint32_t, 3>>>> out;
  const std::size_t fans = n == 3 ? 1 : n == 4 ? 2 : n;
  for (std::size_t r = 0; r < fans; ++r) {
    std::vector<std::array<std::uint32_t, 3>> tris;
    for (std::size_t k = 1; k + 1 < n; ++k) tris.push_back({v[r], v[(r + k) % n], v[(r + k + 1) % n]});
    out.emplace_back(1.0 / static_cast<double>(fans), std::move(tris));
  }
  return out;
}

}  // namespace

HingeBendingTerm::HingeBendingTerm(FaceList faces, const Points& rest, const Eigen::VectorXd& xi) : rest_(rest) {
  // The energy of a polygon mesh is the mean of its triangulations' discrete-shell energies:
  // every way of splitting each polygon, weighted as above. A quad then bends along either
  // diagonal at half weight (no preferred one), and cannot fold flat along a diagonal for free
  // (where hinges only at its edges would let its vector area, and so its normal, vanish). A
  // triangle mesh is its own and only triangulation.
  struct Triangle {
    std::uint32_t face, split;  // the polygon, and which of its triangulations
    double weight;
  };
  std::vector<Triangle> tris;
  for (std::uint32_t f = 0; f < faces.num_faces(); ++f) {
    const auto splits = triangulations(faces.face_begin(f), faces.face_size(f));
    for (std::uint32_t a = 0; a < splits.size(); ++a)
      for (const auto& t : splits[a].second) {
        faces_.add_face({t[0], t[1], t[2]});
        tris.push_back({f, a, splits[a].first});
      }
  }
  // Edges by their endpoints: (triangle, the edge runs a -> b in it).
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::pair<std::uint32_t, bool>>> edges;
  for (std::uint32_t t = 0; t < faces_.num_faces(); ++t) {
    const std::uint32_t* v = faces_.face_begin(t);
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = v[k], b = v[(k + 1) % 3];
      edges[{std::min(a, b), std::max(a, b)}].push_back({t, a < b});
    }
  }
  for (const auto& [key, sides] : edges) {
    // A polygon edge is a hinge when exactly two polygons share it, oriented alike (not on a
    // boundary, not non-manifold); a diagonal is one inside its own triangulation.
    std::vector<std::uint32_t> polygons;
    for (const auto& s : sides) polygons.push_back(tris[s.first].face);
    std::sort(polygons.begin(), polygons.end());
    polygons.erase(std::unique(polygons.begin(), polygons.end()), polygons.end());
    if (polygons.size() > 2) continue;
    for (std::size_t i = 0; i < sides.size(); ++i)
      for (std::size_t j = i + 1; j < sides.size(); ++j) {
        const Triangle &ti = tris[sides[i].first], &tj = tris[sides[j].first];
        if (sides[i].second == sides[j].second) continue;  // unoriented
        double weight = 0;
        if (ti.face == tj.face) {
          if (ti.split != tj.split) continue;
          weight = ti.weight;
        } else {
          weight = ti.weight * tj.weight;
        }
        Hinge h;
        const auto& forward = sides[i].second ? sides[i] : sides[j];
        const auto& backward = sides[i].second ? sides[j] : sides[i];
        h.face[0] = forward.first;
        h.face[1] = backward.first;
        h.tail = key.first;
        h.tip = key.second;
        for (std::uint32_t f : h.face)
          for (std::uint32_t k = faces_.face_start[f]; k < faces_.face_start[f + 1]; ++k) h.dofs.push_back(faces_.face_vertices[k]);
        std::sort(h.dofs.begin(), h.dofs.end());
        h.dofs.erase(std::unique(h.dofs.begin(), h.dofs.end()), h.dofs.end());
        const double areas = area_vector(faces_, h.face[0], rest).norm() + area_vector(faces_, h.face[1], rest).norm();
        if (!(areas > 0)) continue;
        const double length2 = (rest.row(h.tip) - rest.row(h.tail)).squaredNorm();
        h.stiffness = weight * 0.5 * (xi[h.tail] + xi[h.tip]) * 3.0 * length2 / areas;
        h.rest_angle = 0;
        for (int side = 0; side < 2; ++side) h.rest_area2[side] = area_vector(faces_, h.face[side], rest).squaredNorm();
        hinges_.push_back(h);
        hinges_.back().rest_angle = angle(hinges_.back(), rest, nullptr);
      }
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

// The fade Phi = phi(a0) phi(a1) / (phi(a0_rest) phi(a1_rest)), phi(a) = |a|^2 / (|a|^2 + d^2),
// d = kFade |a_rest|: 1 at rest and within 0.3% of it down to half a triangle's rest area, and
// to 0 as a triangle's area does. A hinge's angle turns infinitely fast as one of its
// triangles passes through zero area (a soft membrane crumpled in compression does that), so
// the faded energy k Phi (theta - theta0)^2 keeps its force bounded where the plain one's
// is not. Adds d Phi / dx to `gradient` (per dof) when given.
constexpr double kFade = 0.03;
double HingeBendingTerm::fade(const Hinge& h, const Points& R, std::vector<Eigen::Vector3d>* gradient) const {
  double phi[2], dphi[2];
  Eigen::Vector3d a[2];
  for (int side = 0; side < 2; ++side) {
    a[side] = area_vector(faces_, h.face[side], R);
    const double s = a[side].squaredNorm(), d2 = kFade * kFade * h.rest_area2[side], s0 = h.rest_area2[side];
    const double rest = s0 / (s0 + d2);
    phi[side] = s / (s + d2) / rest;
    dphi[side] = d2 / ((s + d2) * (s + d2)) / rest;  // d phi / d |a|^2
  }
  if (gradient) {
    gradient->assign(h.dofs.size(), Eigen::Vector3d::Zero());
    auto at = [&](std::uint32_t dof) -> Eigen::Vector3d& {
      return (*gradient)[static_cast<std::size_t>(std::lower_bound(h.dofs.begin(), h.dofs.end(), dof) - h.dofs.begin())];
    };
    for (int side = 0; side < 2; ++side) {
      // d |a|^2 / d p_j = a x (p_prev - p_next) for corner j.
      const double scale = dphi[side] * phi[1 - side];
      const std::uint32_t f = h.face[side], s0 = faces_.face_start[f], s1 = faces_.face_start[f + 1];
      for (std::uint32_t k = s0; k < s1; ++k) {
        const std::uint32_t prev = faces_.face_vertices[k > s0 ? k - 1 : s1 - 1], next = faces_.face_vertices[k + 1 < s1 ? k + 1 : s0];
        const Eigen::Vector3d u = (R.row(prev) - R.row(next)).transpose();
        at(faces_.face_vertices[k]) += scale * a[side].cross(u);
      }
    }
  }
  return phi[0] * phi[1];
}

double HingeBendingTerm::energy(const Points& R) const {
  double e = 0;
  for (const Hinge& h : hinges_) {
    const double d = turn(h, angle(h, R, nullptr));
    e += h.stiffness * fade(h, R, nullptr) * d * d;
  }
  return e;
}

void HingeBendingTerm::add_force(const Points& R, Points& F) const {
  std::vector<Eigen::Vector3d> g, gf;
  for (const Hinge& h : hinges_) {
    const double d = turn(h, angle(h, R, &g));
    const double phi = fade(h, R, &gf);
    for (std::size_t k = 0; k < h.dofs.size(); ++k)
      F.row(h.dofs[k]) -= h.stiffness * (2 * phi * d * g[k] + d * d * gf[k]).transpose();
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
    const double w = 2 * h.stiffness * fade(h, R, nullptr);
    const std::size_t m = h.dofs.size();
    for (std::size_t a = 0; a < m; ++a)
      for (std::size_t b = 0; b < m; ++b) H.add(slots_[k][a * m + b], w * g[a] * g[b].transpose());
  }
}

}  // namespace malha
