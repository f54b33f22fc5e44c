#include "malha/solver/terms/hinge_set.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>

namespace malha {

namespace {

// A polygon's triangulations without a preferred diagonal, each with its weight.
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

HingeSet::HingeSet(const FaceList& polygons, const Points& rest) {
  // Why every triangulation: a quad bends along either diagonal at half weight, and cannot
  // fold flat along a diagonal for free (where hinges only at its edges would let its vector
  // area, and so its normal, vanish). A triangle mesh is its own and only triangulation.
  std::vector<std::uint32_t> polygon, split;  // each triangle's polygon, and which of its triangulations
  std::vector<double> weight;                 // and that triangulation's weight
  for (std::uint32_t f = 0; f < polygons.num_faces(); ++f) {
    const auto splits = triangulations(polygons.face_begin(f), polygons.face_size(f));
    for (std::uint32_t a = 0; a < splits.size(); ++a)
      for (const auto& t : splits[a].second) {
        triangles_.add_face({t[0], t[1], t[2]});
        polygon.push_back(f);
        weight.push_back(splits[a].first);
        split.push_back(a);
      }
  }
  // Edges by their endpoints: (triangle, the edge runs a -> b in it).
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::pair<std::uint32_t, bool>>> edges;
  for (std::uint32_t t = 0; t < triangles_.num_faces(); ++t) {
    const std::uint32_t* v = triangles_.face_begin(t);
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = v[k], b = v[(k + 1) % 3];
      edges[{std::min(a, b), std::max(a, b)}].push_back({t, a < b});
    }
  }
  for (const auto& [key, sides] : edges) {
    // Not a hinge: an edge of more than two polygons (non-manifold), or sides that run the
    // same way (unoriented); a boundary edge has no pair.
    std::vector<std::uint32_t> owners;
    for (const auto& s : sides) owners.push_back(polygon[s.first]);
    std::sort(owners.begin(), owners.end());
    owners.erase(std::unique(owners.begin(), owners.end()), owners.end());
    if (owners.size() > 2) continue;
    for (std::size_t i = 0; i < sides.size(); ++i)
      for (std::size_t j = i + 1; j < sides.size(); ++j) {
        const std::uint32_t ti = sides[i].first, tj = sides[j].first;
        if (sides[i].second == sides[j].second) continue;
        if (polygon[ti] == polygon[tj] && split[ti] != split[tj]) continue;  // two ways of one polygon
        Hinge h;
        h.weight = polygon[ti] == polygon[tj] ? weight[ti] : weight[ti] * weight[tj];
        h.face[0] = sides[i].second ? ti : tj;
        h.face[1] = sides[i].second ? tj : ti;
        h.tail = key.first;
        h.tip = key.second;
        for (std::uint32_t f : h.face) h.dofs.insert(h.dofs.end(), triangles_.face_begin(f), triangles_.face_end(f));
        std::sort(h.dofs.begin(), h.dofs.end());
        h.dofs.erase(std::unique(h.dofs.begin(), h.dofs.end()), h.dofs.end());
        if (!(area_vector(h.face[0], rest).norm() > 0 && area_vector(h.face[1], rest).norm() > 0)) continue;
        h.rest_angle = 0;
        h.rest_angle = angle(h, rest, nullptr);
        hinges_.push_back(std::move(h));
      }
  }
}

Eigen::Vector3d HingeSet::area_vector(std::uint32_t triangle, const Points& R) const {
  const std::uint32_t* v = triangles_.face_begin(triangle);
  const Eigen::Vector3d p0 = R.row(v[0]).transpose(), p1 = R.row(v[1]).transpose(), p2 = R.row(v[2]).transpose();
  return 0.5 * (p1 - p0).cross(p2 - p0);
}

std::size_t HingeSet::slot(const Hinge& h, std::uint32_t dof) {
  return static_cast<std::size_t>(std::lower_bound(h.dofs.begin(), h.dofs.end(), dof) - h.dofs.begin());
}

double HingeSet::turn(const Hinge& h, double theta) { return std::remainder(theta - h.rest_angle, 2 * M_PI); }

double HingeSet::angle(const Hinge& h, const Points& R, std::vector<Eigen::Vector3d>* gradient) const {
  const Eigen::Vector3d a0 = area_vector(h.face[0], R), a1 = area_vector(h.face[1], R);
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
  gradient->assign(h.dofs.size(), Eigen::Vector3d::Zero());
  if (!(q > 1e-12)) return theta;  // normals along the edge: no angle to turn
  // d theta = (c ds - s dc) / (s^2 + c^2), s = n0 . (n1 x e) = n1 . (e x n0), c = n0 . n1.
  const Eigen::Vector3d g_n0 = (c * n1.cross(e) - s * n1) / q;
  const Eigen::Vector3d g_n1 = (c * e.cross(n0) - s * n0) / q;
  const Eigen::Vector3d g_e = (c / q) * n0.cross(n1);
  // Through the unit normals into the vector areas, and through the areas into the vertices:
  // d a = 1/2 (p_prev - p_next) x d p_j for corner j of the triangle.
  const Eigen::Vector3d g_a[2] = {(g_n0 - n0.dot(g_n0) * n0) / la0, (g_n1 - n1.dot(g_n1) * n1) / la1};
  for (int side = 0; side < 2; ++side) {
    const std::uint32_t* v = triangles_.face_begin(h.face[side]);
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d u = (R.row(v[(k + 2) % 3]) - R.row(v[(k + 1) % 3])).transpose();
      (*gradient)[slot(h, v[k])] += 0.5 * g_a[side].cross(u);
    }
  }
  const Eigen::Vector3d g_tip = (g_e - e.dot(g_e) * e) / le;
  (*gradient)[slot(h, h.tip)] += g_tip;
  (*gradient)[slot(h, h.tail)] -= g_tip;
  return theta;
}

}  // namespace malha
