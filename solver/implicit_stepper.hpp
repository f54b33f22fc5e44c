#pragma once
// A fully implicit integrator for comparison with the paper's lagged scheme: backward Euler,
//   M (x - R - dt V) / dt^2 + C (x - R) / dt + grad E(x) = F,
// solved by Newton's method on the incremental potential with a backtracking line search.
// The stretch Hessian is exact per quadrature point and projected onto the positive
// semi-definite matrices where compression makes it indefinite, so every Newton system is
// symmetric positive definite (Cholesky) and the scheme has no stability limit in dt. Unlike
// the paper's scheme x, y and z couple: one 3N x 3N factorization per Newton iteration.
// Bending is supported only as a constant beta (a true energy); xi-based bending, whose
// frozen-normal force has no potential, and the tension-field option stay with the paper's
// scheme.
#include <memory>
#include <vector>

#include "solver/stepper.hpp"

namespace malha {

class ImplicitEulerStepper final : public Stepper {
 public:
  /// Throws Error for xi-based bending, tension_field, the paper's row method (elimination
  /// only), or the same bad inputs as SemiImplicitStepper.
  ImplicitEulerStepper(const ElasticModel& model, Eigen::VectorXd mass, Eigen::VectorXd damping,
                       FixedPoints fixed, StepperOptions options);

  void step(State& s, const Points& F) override;
  void set_dt(double dt) override;
  const StepTimings& timings() const override { return timings_; }
  LinearSolverKind active_solver() const override { return solver_->kind(); }
  long fallback_step() const override { return -1; }
  int symbolic_analyses() const override { return solver_->analyses(); }
  /// Newton iterations over the run.
  long linear_solves() const override { return newton_iterations_; }
  /// Steps that reached the iteration cap unconverged.
  long unconverged_steps() const override { return unconverged_steps_; }

 private:
  double potential(const Points& x, const Points& R, const Points& V, const Points& F) const;
  void assemble_hessian(const Points& x);

  const ElasticModel& model_;
  Eigen::VectorXd mass_, damping_;
  FixedPoints fixed_;
  StepperOptions options_;
  double size_ = 1;                     // rest bounding-box diagonal, for tolerances
  SparseMatrix H_;                       // reduced 3 Nf x 3 Nf Newton matrix, pattern fixed
  std::vector<double> constant_values_;  // constant-beta bending in H_'s slots
  std::vector<int> block_;               // per scalar pattern entry: 9 slots in H_ (or -1)
  // Per quadrature row: its DOFs, their difference coefficients and the pattern entries.
  std::vector<int> row_start_, row_dofs_;
  std::vector<double> row_coef_;         // 2 per DOF: D1 and D2 coefficients
  std::vector<int> row_pairs_;           // m x m scalar-pattern indices per row
  std::vector<int> pair_start_;
  std::unique_ptr<LinearSolver> solver_;
  StepTimings timings_;
  long newton_iterations_ = 0, unconverged_steps_ = 0;
};

}  // namespace malha
