// The DOF map every integrator shares: free/fixed numbering, elimination of the fixed unknowns
// from a system on a fixed pattern, and scatter back.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "malha/solver/integrators/dof_map.hpp"
#include "malha/solver/terms/block_hessian.hpp"
#include "malha/topology/error.hpp"

namespace malha {
namespace {

// A symmetric positive definite 6 x 6 system on a tridiagonal-plus-corner pattern:
//   0 - 1 - 2 - 3 - 4 - 5, and 0 - 5
SparseMatrix system() {
  std::vector<Eigen::Triplet<double, int>> t;
  for (int i = 0; i < 6; ++i) {
    t.emplace_back(i, i, 4.0 + i);
    const int j = (i + 1) % 6;
    t.emplace_back(i, j, -1.0 - 0.1 * i);
    t.emplace_back(j, i, -1.0 - 0.1 * i);
  }
  SparseMatrix A(6, 6);
  A.setFromTriplets(t.begin(), t.end());
  A.makeCompressed();
  return A;
}

FixedPoints fixed_1_and_4() {
  return FixedPoints({{4, Trajectory(Eigen::RowVector3d(1, 2, 3))}, {1, Trajectory(Eigen::RowVector3d(-1, 0, 5))}}, 6);
}

TEST(DofMap, NumbersFreeDofsInOrderAndFixedOnesByTheirPoints) {
  const DofMap m(fixed_1_and_4());
  EXPECT_EQ(m.free_dofs(), (std::vector<int>{0, 2, 3, 5}));
  EXPECT_EQ(m.free_index(3), 2);
  EXPECT_EQ(m.free_index(1), -1);
  EXPECT_EQ(m.fixed_index(4), 0);
  EXPECT_EQ(m.fixed_index(1), 1);
  EXPECT_THROW(DofMap(FixedPoints({{0, Trajectory(Eigen::RowVector3d::Zero())}}, 1)), Error);
}

TEST(DofMap, EliminationSolvesTheConstrainedSystemAndHoldsFixedValuesExactly) {
  const SparseMatrix A = system();
  const FixedPoints fixed = fixed_1_and_4();
  const DofMap m(fixed);
  EliminatedSystem e(A, m);
  e.reduce(A.valuePtr());
  Points g(6, 3);
  for (int i = 0; i < 6; ++i) g.row(i) << i, 1.0 - i, 0.5 * i * i;
  const Points Xc = fixed.positions_at(0.0);
  const Eigen::MatrixXd x = Eigen::MatrixXd(e.matrix()).ldlt().solve(e.rhs(g, Xc));
  Points R = Points::Zero(6, 3);
  m.scatter(x, Xc, R);
  EXPECT_EQ(R.row(4), Eigen::RowVector3d(1, 2, 3));
  EXPECT_EQ(R.row(1), Eigen::RowVector3d(-1, 0, 5));
  // The free rows of A R = g hold; the fixed rows are replaced by the constraints.
  const Points residual = Eigen::MatrixXd(A) * R - g;
  for (int d : m.free_dofs()) EXPECT_LT(residual.row(d).norm(), 1e-12) << "row " << d;
  EXPECT_GT(residual.row(4).norm(), 1e-3) << "a fixed row's equation is not imposed";
}

TEST(DofMap, BlockHessianDropsEveryBlockThatTouchesAFixedDof) {
  const SparseMatrix A = system();
  const DofMap m(fixed_1_and_4());
  BlockHessian H(A, m.free_index(), m.num_free());
  EXPECT_EQ(H.matrix().rows(), 12);
  H.set_zero();
  for (int k = 0; k < A.nonZeros(); ++k) H.add_identity(k, A.valuePtr()[k]);
  // Equal to the free-free block of A, kron I3.
  const Eigen::MatrixXd Ad(A), Hd(H.matrix());
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b)
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          EXPECT_EQ(Hd(3 * a + i, 3 * b + j), i == j ? Ad(m.free_dofs()[a], m.free_dofs()[b]) : 0.0);
}

}  // namespace
}  // namespace malha
