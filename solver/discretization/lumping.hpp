#pragma once
// Mass and damping lumping: a per-DOF density field integrated over the area each DOF stands
// for (MODEL.md section 2).
#include <string>

#include "malha/solver/discretization/operators.hpp"
#include "malha/topology/enum_names.hpp"

namespace malha {

/// How a DOF's mass (and damping) is found from the density field.
enum class MassLumping {
  area,       ///< density times the rest-surface area the DOF stands for (physical; default)
  parameter,  ///< density times the parameter-space weight of its quadrature points (the
              ///< paper's sums: a welded pole, the sum of a whole row, comes out far too heavy)
};
template <>
struct EnumNames<MassLumping> {
  static constexpr std::pair<MassLumping, const char*> table[] = {{MassLumping::area, "area"},
                                                                  {MassLumping::parameter, "parameter"}};
};
inline std::string to_string(MassLumping m) { return name_of(m); }

/// Per-DOF integral of a per-DOF density (mass from mu, damping from gamma).
Eigen::VectorXd lump(const Eigen::VectorXd& density, MassLumping lumping, const DifferenceOperators& ops,
                     const FaceList& faces, const Points& rest);

}  // namespace malha
