#pragma once
// Mass lumping and external forces: gravity, per-node forces, uniform pressure.
#include <string>
#include <utility>
#include <vector>

#include "solver/geometry.hpp"
#include "solver/operators.hpp"

namespace malha {

/// How a DOF's mass (and damping) is found from the density field (MODEL.md section 2).
enum class MassLumping {
  area,       ///< density times the rest-surface area the DOF stands for (physical; default)
  parameter,  ///< density times the parameter-space weight of its quadrature points (the
              ///< paper's sums: a welded pole, the sum of a whole row, comes out far too heavy)
};
std::string to_string(MassLumping m);

/// Per-DOF integral of a per-DOF density (mass from mu, damping from gamma).
Eigen::VectorXd lump(const Eigen::VectorXd& density, MassLumping lumping, const DifferenceOperators& ops,
                     const FaceList& faces, const Points& rest);

struct ExternalForces {
  Eigen::RowVector3d gravity = {0, -9.8, 0};  ///< acceleration; the force is m g
  double pressure = 0;                        ///< uniform, along the outward normal (closed surfaces)
  std::vector<std::pair<std::uint32_t, Eigen::RowVector3d>> nodal;  ///< (DOF, force)

  /// F at positions R (pressure follows the current normals and areas).
  Points evaluate(const Points& R, const Eigen::VectorXd& mass, const FaceList& faces) const;
};

}  // namespace malha
