#pragma once
// The paper's time stepping (MODEL.md section 3, eqs. 22-25), weights lagged one step:
//   A_t = K(R_t) + M/dt^2 + C/(2 dt)
//   g_t = F_t + (M/dt^2 + C/(2 dt)) R_t + (M/dt - C/2) V_t
//   A_t R_{t+dt} = g_t,   V_{t+dt} = (R_{t+dt} - R_t) / dt
// One factorization per step serves x, y and z. Fixed points by elimination or by the paper's
// rows (constraints.hpp). The pattern of A never changes, so symbolic analysis runs once.
#include <memory>

#include "solver/constraints.hpp"
#include "solver/elastic_model.hpp"
#include "solver/linear_solver.hpp"
#include "topology/error.hpp"

namespace malha {

/// A run that cannot go on: singular system, non-finite state.
class SolverError : public Error {
 public:
  using Error::Error;
};

struct State {
  Points R, V;
  double t = 0;
};

struct StepperOptions {
  double dt = 0.03;
  ConstraintMethod constraints = ConstraintMethod::elimination;
  LinearSolverKind solver = LinearSolverKind::cholmod_supernodal;
};

/// Seconds spent in each part of the steps so far.
struct StepTimings {
  double assembly = 0, factorization = 0, solve = 0;
  long steps = 0;
};

class SemiImplicitStepper {
 public:
  /// `mass` and `damping` are per DOF (already integrated over each DOF's area). Throws Error
  /// for a non-positive dt, a non-positive mass, or paper_rows with a symmetric-only solver.
  SemiImplicitStepper(const ElasticModel& model, Eigen::VectorXd mass, Eigen::VectorXd damping,
                      FixedPoints fixed, StepperOptions options);
  /// The same with a linear solver of the caller's (options.solver is then ignored).
  SemiImplicitStepper(const ElasticModel& model, Eigen::VectorXd mass, Eigen::VectorXd damping,
                      FixedPoints fixed, StepperOptions options, std::unique_ptr<LinearSolver> solver);

  /// Advances `s` by dt under the external forces F (evaluated at s.t by the caller).
  /// Throws SolverError when the system is singular or the result is not finite.
  void step(State& s, const Points& F);

  /// Changes the step length (substeps near contact); the pattern and its analysis stay.
  void set_dt(double dt);

  const StepperOptions& options() const { return options_; }
  const FixedPoints& fixed() const { return fixed_; }
  const StepTimings& timings() const { return timings_; }
  /// The solver in use now and whether (and at which step) it replaced the requested one
  /// because Cholesky found the matrix not positive definite.
  LinearSolverKind active_solver() const { return solver_->kind(); }
  long fallback_step() const { return fallback_step_; }
  int symbolic_analyses() const;

 private:
  void build_elimination();
  void build_paper_rows();
  FactorStatus factorize(const SparseMatrix& A);

  const ElasticModel& model_;
  Eigen::VectorXd mass_, damping_;
  FixedPoints fixed_;
  StepperOptions options_;
  Eigen::VectorXd lhs_diag_;      // M/dt^2 + C/(2 dt)
  Eigen::VectorXd velocity_coef_;  // M/dt - C/2
  SparseMatrix K_, A_;            // full system on the fixed pattern
  // Elimination: A_ff and A_fc gathered from A's values.
  std::vector<int> free_dofs_, dof_to_free_;
  SparseMatrix Aff_, Afc_;
  std::vector<int> ff_source_, fc_source_;
  // Paper rows: value slots of A to zero (off-diagonal entries of fixed rows).
  std::vector<int> zeroed_;
  std::unique_ptr<LinearSolver> solver_, fallback_;
  long fallback_step_ = -1;
  double divergence_limit_ = 0;  // largest believable one-step move
  int analyses_before_fallback_ = 0;
  StepTimings timings_;
};

}  // namespace malha
