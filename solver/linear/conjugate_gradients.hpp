#pragma once
// Preconditioned conjugate gradients on the columns of A X = B together (x, y and z of the
// paper's scheme share A), the preconditioner being a factorization of an earlier matrix on
// the same pattern. A matrix that changes little from step to step is then solved by a few
// back-substitutions instead of a new factorization.
#include "solver/linear/linear_solver.hpp"

namespace malha {

struct CgOutcome {
  /// Iterations (each: one product with A and one preconditioner solve, all columns at once).
  int iterations = 0;
  /// Every column reached ||B_j - A X_j|| <= tolerance ||B_j||.
  bool converged = false;
};

/// Improves X (the initial guess on entry) until every column's residual is below
/// tolerance times its right-hand side's norm, or max_iterations pass. A must be symmetric
/// and `preconditioner` a factorization of a symmetric positive definite matrix; a search
/// direction of non-positive curvature (A not positive definite) ends it unconverged.
CgOutcome preconditioned_cg(const SparseMatrix& A, const Eigen::MatrixXd& B, LinearSolver& preconditioner,
                            double tolerance, int max_iterations, Eigen::MatrixXd& X);

}  // namespace malha
