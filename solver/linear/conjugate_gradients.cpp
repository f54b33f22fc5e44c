#include "solver/linear/conjugate_gradients.hpp"

namespace malha {

CgOutcome preconditioned_cg(const SparseMatrix& A, const Eigen::MatrixXd& B, LinearSolver& preconditioner,
                            double tolerance, int max_iterations, Eigen::MatrixXd& X) {
  const Eigen::Index cols = B.cols();
  CgOutcome out;
  Eigen::MatrixXd R = B - A * X;
  Eigen::VectorXd limit(cols), rz(cols);
  Eigen::Array<bool, Eigen::Dynamic, 1> done(cols);
  for (Eigen::Index j = 0; j < cols; ++j) {
    limit[j] = tolerance * B.col(j).norm();
    done[j] = R.col(j).norm() <= limit[j];
  }
  if (done.all()) {
    out.converged = true;
    return out;
  }
  Eigen::MatrixXd Z, P, Q;
  if (!preconditioner.solve(R, Z)) return out;
  P = Z;
  for (Eigen::Index j = 0; j < cols; ++j) rz[j] = R.col(j).dot(Z.col(j));
  while (out.iterations < max_iterations) {
    Q = A * P;
    ++out.iterations;
    for (Eigen::Index j = 0; j < cols; ++j) {
      if (done[j]) continue;
      const double curvature = P.col(j).dot(Q.col(j));
      if (!(curvature > 0)) return out;  // A is not positive definite along P_j
      const double alpha = rz[j] / curvature;
      X.col(j) += alpha * P.col(j);
      R.col(j) -= alpha * Q.col(j);
      done[j] = R.col(j).norm() <= limit[j];
    }
    if (done.all()) {
      out.converged = true;
      return out;
    }
    if (!preconditioner.solve(R, Z)) return out;
    for (Eigen::Index j = 0; j < cols; ++j) {
      if (done[j]) continue;
      const double next = R.col(j).dot(Z.col(j));
      P.col(j) = Z.col(j) + (next / rz[j]) * P.col(j);
      rz[j] = next;
    }
  }
  return out;
}

}  // namespace malha
