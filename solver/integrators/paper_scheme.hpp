#pragma once
// The paper's time stepping (MODEL.md section 3, eqs. 22-25), weights lagged one step:
//   A_t = K(R_t) + M/dt^2 + C/(2 dt)
//   g_t = F_t + (M/dt^2 + C/(2 dt)) R_t + (M/dt - C/2) V_t
//   A_t R_{t+dt} = g_t,   V_{t+dt} = (R_{t+dt} - R_t) / dt
// One factorization serves x, y and z. Fixed points by elimination (the DOF map) or by the
// paper's rows. The pattern of A never changes, so symbolic analysis runs once.
// A changes little from one step to the next: with elimination and a Cholesky solver, a step
// is solved by conjugate gradients preconditioned by the factorization of an earlier step's A,
// until their error estimate is below options.linear_tolerance times the surface's size at
// every node, and A is factored afresh only when that takes too many
// iterations (or fails: A no longer positive definite). linear_tolerance 0 factors every step.
// Each step length keeps its own factor (the last few lengths): contact substeps do not
// throw away the full step's factor.
#include <memory>

#include "malha/solver/integrators/dof_map.hpp"
#include "malha/solver/integrators/integrator.hpp"

namespace malha {

class PaperScheme final : public Integrator {
 public:
  /// Throws Error for a non-positive dt, a non-positive mass, every DOF fixed, or paper_rows
  /// with a symmetric-only solver.
  PaperScheme(std::shared_ptr<const Problem> problem, const IntegratorOptions& options);
  /// The same with a linear solver of the caller's (options.solver is then ignored).
  PaperScheme(std::shared_ptr<const Problem> problem, IntegratorOptions options, std::unique_ptr<LinearSolver> solver);

  void step(State& s, const Points& F) override;
  void set_dt(double dt) override;
  const IntegratorOptions& options() const { return options_; }
  /// The state the factorization in use was made at (checkpoints: a resumed run refactors
  /// the same matrix and goes on bit for bit).
  IntegratorHistory history() const override;
  void restore_history(const IntegratorHistory& h) override;

  /// More conjugate-gradient iterations than this in one step factor A afresh at the next.
  static constexpr int refactor_after = 6;
  /// A step whose iterations reach this is solved by a fresh factorization at once.
  static constexpr int most_iterations = 25;

 private:
  FactorStatus factorize(const SparseMatrix& A);
  /// A with dt's diagonal at R, on the pattern, fixed rows eliminated or zeroed (values in A_).
  void assemble_matrix(const Points& R);
  bool reuses_factor() const;
  bool reuses_factor_of(LinearSolverKind kind) const;
  /// M/dt^2 + C/(2 dt) and M/dt - C/2 for dt (eqs. 23-24).
  void set_diagonals(double dt);
  /// Numeric factorization of A, then A x = b; both timed. `solved` is false on any failure.
  FactorStatus factor_and_solve(const SparseMatrix& A, const Eigen::MatrixXd& b, Eigen::MatrixXd& x, bool& solved);

  std::shared_ptr<const Problem> problem_;
  const ElasticModel& model_;
  IntegratorOptions options_;
  DofMap dofs_;
  Eigen::VectorXd lhs_diag_;       // M/dt^2 + C/(2 dt)
  Eigen::VectorXd velocity_coef_;  // M/dt - C/2
  SparseMatrix A_;                 // full system on the fixed pattern
  EliminatedSystem eliminated_;
  // Paper rows: value slots of A to zero (off-diagonal entries of fixed rows).
  std::vector<int> zeroed_;
  std::unique_ptr<LinearSolver> solver_, fallback_;
  double size_ = 1;              // rest bounding-box diagonal
  double divergence_limit_ = 0;  // largest believable one-step move
  int analyses_before_fallback_ = 0;
  // Factor reuse: the positions the factorization in use was made at (empty: none yet, or
  // dt changed since), and whether the last step asked for a fresh one.
  Points factored_at_;
  bool refactor_due_ = false;
  // The factors of other step lengths, kept while the factor is reused: contact substeps
  // alternate between dt and dt / k, and each length keeps its own factor (one per length,
  // not one per change).
  struct Parked {
    double dt;
    std::unique_ptr<LinearSolver> solver;
    Points factored_at;
    bool refactor_due;
  };
  std::vector<Parked> parked_;
  static constexpr std::size_t most_parked = 3;
  /// Sets the dt-dependent diagonals, parking the factor in use and taking up dt's own.
  void switch_factor(double dt);
  /// Factors the matrix at `at` for the current dt again (a checkpoint's factor, bit for bit).
  void refactor_at(const Points& at);
};

}  // namespace malha
