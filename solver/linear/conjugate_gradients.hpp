#pragma once
// Preconditioned conjugate gradients on the columns of A X = B together (x, y and z of the
// paper's scheme share A), the preconditioner being a factorization of an earlier matrix on
// the same pattern. A matrix that changes little from step to step is then solved by a few
// back-substitutions instead of a new factorization.
#include "malha/solver/linear/linear_solver.hpp"

namespace malha {

struct CgOutcome {
  /// Iterations (each: one product with A and one preconditioner solve, all columns at once).
  int iterations = 0;
  /// Every column's error estimate reached the limit.
  bool converged = false;
  /// The largest entry of the last error estimate M^-1 (B - A X) over every column.
  double error = 0;
};

/// Improves X (the initial guess on entry) until the preconditioned residual
/// M^-1 (B - A X), the error M^-1 A (A^-1 B - X) of X, that is nearly the error itself while
/// M is near A, has no entry above `limit` in any column, or max_iterations pass. (A plain
/// residual norm relative to B says little about the error where A is ill-conditioned, as a
/// stiff plate's is.) A must be symmetric and `preconditioner` M a factorization of a
/// symmetric positive definite matrix; a search direction of non-positive curvature (A not
/// positive definite) ends it unconverged.
CgOutcome preconditioned_cg(const SparseMatrix& A, const Eigen::MatrixXd& B, LinearSolver& preconditioner,
                            double limit, int max_iterations, Eigen::MatrixXd& X);

}  // namespace malha
