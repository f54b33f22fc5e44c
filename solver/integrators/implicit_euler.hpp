#pragma once
// A fully implicit integrator for comparison with the paper's lagged scheme: backward Euler,
//   M (x - R - dt V) / dt^2 + C (x - R) / dt + grad E(x) = F,
// solved by Newton's method on the incremental potential with a backtracking line search.
// Every elastic term gives its Hessian, projected onto the positive semi-definite matrices
// where it is not, so every Newton system is symmetric positive definite (Cholesky) and the
// scheme has no stability limit in dt. Unlike the paper's scheme x, y and z couple: one
// 3N x 3N factorization per Newton iteration. Terms without a Hessian (xi-based bending,
// tension-field stretch) stay with the paper's scheme.
#include <memory>

#include "solver/integrators/dof_map.hpp"
#include "solver/integrators/integrator.hpp"

namespace malha {

class ImplicitEuler final : public Integrator {
 public:
  /// Throws Error for terms without a Hessian, the paper's row method (elimination only), or
  /// the same bad inputs as PaperScheme.
  ImplicitEuler(std::shared_ptr<const Problem> problem, const IntegratorOptions& options);

  void step(State& s, const Points& F) override;
  void set_dt(double dt) override;

 private:
  double potential(const Points& x, const Points& R, const Points& V, const Points& F, const std::vector<Points>& frozen) const;

  std::shared_ptr<const Problem> problem_;
  const ElasticModel& model_;
  IntegratorOptions options_;
  DofMap dofs_;
  double size_ = 1;  // rest bounding-box diagonal, for tolerances
  BlockHessian H_;   // reduced 3 Nf x 3 Nf Newton matrix, pattern fixed
  std::unique_ptr<LinearSolver> solver_;
};

}  // namespace malha
