#include "malha/solver/discretization/lumping.hpp"

#include "malha/solver/discretization/geometry.hpp"

namespace malha {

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

}  // namespace malha
