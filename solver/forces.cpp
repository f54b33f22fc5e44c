#include "solver/forces.hpp"

namespace malha {

std::string to_string(MassLumping m) { return m == MassLumping::area ? "area" : "parameter"; }

Eigen::VectorXd lump(const Eigen::VectorXd& density, MassLumping lumping, const DifferenceOperators& ops,
                     const FaceList& faces, const Points& rest) {
  Eigen::VectorXd measure;
  if (lumping == MassLumping::area) {
    measure = vertex_areas(faces, rest);
  } else {
    measure = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(ops.num_dofs));
    for (std::size_t q = 0; q < ops.num_rows(); ++q) measure[ops.row_dof[q]] += ops.weight[static_cast<Eigen::Index>(q)];
  }
  return density.cwiseProduct(measure);
}

Points ExternalForces::evaluate(const Points& R, const Eigen::VectorXd& mass, const FaceList& faces) const {
  Points F = mass * gravity;
  if (pressure != 0) F += pressure * vertex_area_vectors(faces, R);
  for (const auto& [dof, f] : nodal) F.row(dof) += f;
  return F;
}

}  // namespace malha
