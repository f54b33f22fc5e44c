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

/// Which time integrator advances the surface.
enum class Integrator {
  paper,     ///< the paper's semi-implicit scheme with lagged weights (SemiImplicitStepper)
  implicit,  ///< backward Euler solved by Newton's method (ImplicitEulerStepper)
};
std::string to_string(Integrator i);

struct StepperOptions {
  Integrator integrator = Integrator::paper;
  double dt = 0.03;
  ConstraintMethod constraints = ConstraintMethod::elimination;
  LinearSolverKind solver = LinearSolverKind::cholmod_supernodal;
};

/// Seconds spent in each part of the steps so far.
struct StepTimings {
  double assembly = 0, factorization = 0, solve = 0;
  long steps = 0;
};

/// Checks what every integrator needs: dt > 0, one positive mass and one damping >= 0 per DOF,
/// at least one free DOF. Throws Error.
void check_integrator_inputs(const ElasticModel& model, const Eigen::VectorXd& mass, const Eigen::VectorXd& damping,
                             const FixedPoints& fixed, double dt);

/// What every time integrator offers the simulation loop.
class Stepper {
 public:
  virtual ~Stepper() = default;
  /// Advances `s` by dt under the external forces F (evaluated at s.t by the caller).
  /// Throws SolverError when the system is singular or the result is not finite.
  virtual void step(State& s, const Points& F) = 0;
  /// Changes the step length (substeps near contact); the pattern and its analysis stay.
  virtual void set_dt(double dt) = 0;
  virtual const StepTimings& timings() const = 0;
  virtual LinearSolverKind active_solver() const = 0;
  /// The step at which Cholesky found the matrix not positive definite and LU took over, or -1.
  virtual long fallback_step() const = 0;
  virtual int symbolic_analyses() const = 0;
  /// Linear systems solved so far: one per step for the paper's scheme, one per Newton
  /// iteration for the implicit one.
  virtual long linear_solves() const = 0;
  /// Steps whose nonlinear iteration stopped at its cap before converging (0 for the paper's).
  virtual long unconverged_steps() const { return 0; }
};

class SemiImplicitStepper final : public Stepper {
 public:
  /// `mass` and `damping` are per DOF (already integrated over each DOF's area). Throws Error
  /// for a non-positive dt, a non-positive mass, or paper_rows with a symmetric-only solver.
  SemiImplicitStepper(const ElasticModel& model, Eigen::VectorXd mass, Eigen::VectorXd damping,
                      FixedPoints fixed, StepperOptions options);
  /// The same with a linear solver of the caller's (options.solver is then ignored).
  SemiImplicitStepper(const ElasticModel& model, Eigen::VectorXd mass, Eigen::VectorXd damping,
                      FixedPoints fixed, StepperOptions options, std::unique_ptr<LinearSolver> solver);

  void step(State& s, const Points& F) override;
  void set_dt(double dt) override;
  const StepTimings& timings() const override { return timings_; }
  LinearSolverKind active_solver() const override { return solver_->kind(); }
  long fallback_step() const override { return fallback_step_; }
  int symbolic_analyses() const override;
  long linear_solves() const override { return timings_.steps; }

  const StepperOptions& options() const { return options_; }
  const FixedPoints& fixed() const { return fixed_; }

 private:
  void build_elimination();
  void build_paper_rows();
  FactorStatus factorize(const SparseMatrix& A);
  /// Numeric factorization of A, then A x = b; both timed. `solved` is false on any failure.
  FactorStatus factor_and_solve(const SparseMatrix& A, const Eigen::MatrixXd& b, Eigen::MatrixXd& x, bool& solved);

  const ElasticModel& model_;
  Eigen::VectorXd mass_, damping_;
  FixedPoints fixed_;
  StepperOptions options_;
  Eigen::VectorXd lhs_diag_;      // M/dt^2 + C/(2 dt)
  Eigen::VectorXd velocity_coef_;  // M/dt - C/2
  SparseMatrix K_, A_;            // full system on the fixed pattern
  // Elimination: A_ff and A_fc gathered from A's values.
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
