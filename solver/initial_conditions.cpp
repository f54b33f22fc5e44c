#include "malha/solver/initial_conditions.hpp"

#include <algorithm>
#include <cmath>

#include "malha/solver/problem.hpp"

namespace malha {

namespace {

// Values given per entry of a layout, gathered onto DOFs: entries that are copies of one DOF
// must agree (to `tolerance`), or the field cannot be meant.
Points on_dofs(const Points& given, const std::vector<std::uint32_t>& layout_dof, std::size_t dofs, double tolerance,
               const std::string& key, const std::string& unit, const std::string& of) {
  if (static_cast<std::size_t>(given.rows()) != layout_dof.size())
    throw OptionError(key, "has " + std::to_string(given.rows()) + " " + unit + " for " + std::to_string(layout_dof.size()) + " " + of);
  Points out = Points::Zero(static_cast<Eigen::Index>(dofs), 3);
  std::vector<long> first(dofs, -1);
  for (std::size_t k = 0; k < layout_dof.size(); ++k) {
    const std::uint32_t d = layout_dof[k];
    const auto row = static_cast<Eigen::Index>(k);
    if (!given.row(row).allFinite()) throw OptionError(key, "entry " + std::to_string(k) + " is not finite");
    if (first[d] < 0) {
      first[d] = static_cast<long>(k);
      out.row(d) = given.row(row);
    } else if ((out.row(d) - given.row(row)).norm() > tolerance) {
      throw OptionError(key, "entries " + std::to_string(first[d]) + " and " + std::to_string(k) +
                                 " are one node (a welded seam) and differ");
    }
  }
  return out;
}

}  // namespace

void set_initial_conditions(const InitialOptions& o, const std::vector<std::uint32_t>& node_dof, Problem& s) {
  const std::size_t n = static_cast<std::size_t>(s.rest.rows());
  const double size = (s.rest.colwise().maxCoeff() - s.rest.colwise().minCoeff()).norm();
  const double tolerance = 1e-9 * std::max(size, 1e-300);
  s.initial_positions = s.rest;
  if (o.shape.rows() > 0) {
    s.initial_positions = on_dofs(o.shape, s.output_dof, n, tolerance, "initial.shape", "vertices (" + o.shape_file + ")",
                                  "in the surface's frame layout");
    for (const FixedPoint& p : s.fixed.points())
      if ((s.initial_positions.row(p.dof) - p.path.at(0.0)).norm() > tolerance)
        throw OptionError("initial.shape", "moves vertex " + std::to_string(p.dof) + ", which is fixed, from where its path starts");
  }
  const Eigen::RowVector3d v(o.velocity[0], o.velocity[1], o.velocity[2]);
  const Eigen::RowVector3d w(o.angular_velocity[0], o.angular_velocity[1], o.angular_velocity[2]);
  Eigen::RowVector3d centre = (s.mass.transpose() * s.initial_positions) / s.mass.sum();
  if (o.about) centre = Eigen::RowVector3d((*o.about)[0], (*o.about)[1], (*o.about)[2]);
  s.initial_velocities = Points(static_cast<Eigen::Index>(n), 3);
  for (Eigen::Index i = 0; i < s.initial_velocities.rows(); ++i)
    s.initial_velocities.row(i) = v + w.cross(s.initial_positions.row(i) - centre);
  if (!o.velocity_per_node.empty()) {
    Points given(static_cast<Eigen::Index>(o.velocity_per_node.size()), 3);
    for (std::size_t k = 0; k < o.velocity_per_node.size(); ++k)
      given.row(static_cast<Eigen::Index>(k)) << o.velocity_per_node[k][0], o.velocity_per_node[k][1], o.velocity_per_node[k][2];
    s.initial_velocities += on_dofs(given, node_dof, n, 1e-12 * (1 + given.cwiseAbs().maxCoeff()), "initial.velocity.per_node",
                                    "velocities", s.grid ? "grid nodes" : "file vertices");
  }
}

}  // namespace malha
