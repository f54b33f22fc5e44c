#pragma once
// Shared numeric types of the solver.
#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace malha {

using SparseMatrix = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
using RowSparseMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;
/// Positions, velocities or forces: one row per degree of freedom (a mesh vertex), x y z.
using Points = Eigen::MatrixX3d;

}  // namespace malha
