#pragma once
// A fully implicit integrator: each step minimizes the incremental potential of backward Euler
// or BDF2 (IncrementalPotential) by Newton's method with a backtracking line search. Every
// elastic term gives its Hessian, projected onto the positive semi-definite matrices where it
// is not, so every Newton system is symmetric positive definite (Cholesky) and the scheme has
// no stability limit in dt. Unlike the paper's scheme x, y and z couple: 3N x 3N systems.
// A factorization is reused by the next Newton iterations and steps while the iteration
// keeps converging fast (each iteration shrinks the step by at least half) and refactored
// otherwise; symbolic analysis runs once. Terms without a Hessian (xi-based bending,
// tension-field stretch) stay with the paper's scheme.
#include <memory>

#include "malha/solver/integrators/dof_map.hpp"
#include "malha/solver/integrators/incremental_potential.hpp"
#include "malha/solver/integrators/integrator.hpp"

namespace malha {

class ImplicitNewton final : public Integrator {
 public:
  /// Throws Error for terms without a Hessian, the paper's row method (elimination only), or
  /// the same bad inputs as PaperScheme.
  ImplicitNewton(std::shared_ptr<const Problem> problem, const IntegratorOptions& options);

  void step(State& s, const Points& F) override;
  void set_dt(double dt) override;
  /// BDF2's previous step, and the state the factorization in use was made at.
  IntegratorHistory history() const override;
  void restore_history(const IntegratorHistory& h) override;

  static constexpr int most_iterations = 30;

 private:
  /// Assembles the Newton matrix at x (what the terms freeze taken at `frozen_at`, inertia
  /// m/h^2 + c/h) and factors it. Throws SolverError when it is not positive definite.
  void factor_at(const Points& frozen_at, const Points& x, double h);

  std::shared_ptr<const Problem> problem_;
  const ElasticModel& model_;
  IntegratorOptions options_;
  DofMap dofs_;
  double size_ = 1;  // rest bounding-box diagonal, for tolerances
  BlockHessian H_;   // reduced 3 Nf x 3 Nf Newton matrix, pattern fixed
  std::unique_ptr<LinearSolver> solver_;
  StepHistory history_;
  // The factorization in use: where it was made (the frozen state's positions, the iterate,
  // h) so a resumed run rebuilds the same one; empty when there is none.
  Points factored_frozen_at_, factored_at_;
  double factored_h_ = 0;
};

}  // namespace malha
