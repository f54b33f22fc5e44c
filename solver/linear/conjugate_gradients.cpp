#include "malha/solver/linear/conjugate_gradients.hpp"

namespace malha {

CgOutcome preconditioned_cg(const SparseMatrix& A, const Eigen::MatrixXd& B, LinearSolver& preconditioner,
                            double limit, int max_iterations, Eigen::MatrixXd& X) {
  const Eigen::Index cols = B.cols();
  CgOutcome out;
  Eigen::MatrixXd R = B - A * X, Z, P, Q;
  Eigen::VectorXd rz(cols);
  Eigen::Array<bool, Eigen::Dynamic, 1> done(cols);
  Eigen::ArrayXd estimate = Eigen::ArrayXd::Zero(cols);
  // Z = M^-1 R is both the next search direction's source and the error estimate.
  auto precondition = [&]() {
    if (!preconditioner.solve(R, Z)) return false;
    for (Eigen::Index j = 0; j < cols; ++j) {
      if (done[j]) continue;
      estimate[j] = Z.col(j).cwiseAbs().maxCoeff();
      done[j] = estimate[j] <= limit;
    }
    out.error = estimate.maxCoeff();
    return true;
  };
  done.setConstant(false);
  if (!precondition()) return out;
  P = Z;
  for (Eigen::Index j = 0; j < cols; ++j) rz[j] = R.col(j).dot(Z.col(j));
  while (!done.all()) {
    if (out.iterations == max_iterations) return out;
    Q = A * P;
    ++out.iterations;
    for (Eigen::Index j = 0; j < cols; ++j) {
      if (done[j]) continue;
      const double curvature = P.col(j).dot(Q.col(j));
      if (!(curvature > 0)) return out;  // A is not positive definite along P_j
      const double alpha = rz[j] / curvature;
      X.col(j) += alpha * P.col(j);
      R.col(j) -= alpha * Q.col(j);
    }
    if (!precondition()) return out;
    for (Eigen::Index j = 0; j < cols; ++j) {
      if (done[j]) continue;
      const double next = R.col(j).dot(Z.col(j));
      P.col(j) = Z.col(j) + (next / rz[j]) * P.col(j);
      rz[j] = next;
    }
  }
  out.converged = true;
  return out;
}

}  // namespace malha
