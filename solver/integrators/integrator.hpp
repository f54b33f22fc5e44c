#pragma once
// What every time integrator offers the simulation loop, and the statistics they collect.
// Integrators are peers: each reads assemble -> reduce (DofMap) -> solve -> scatter over the
// same terms, and a new one is one more file here plus a line in make_integrator().
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "malha/solver/problem.hpp"

namespace malha {

/// What the steps so far cost and how they went: one struct for every integrator.
struct RunStatistics {
  double assembly = 0, factorization = 0, solve = 0;  ///< seconds
  long steps = 0;
  /// Linear systems solved: one per step for the paper's scheme, one per Newton iteration
  /// for the implicit one.
  long linear_solves = 0;
  /// Numeric factorizations (the paper's scheme with a reused factor refactors only when
  /// conjugate gradients say so; the quasi-Newton integrator once per step length).
  long factorizations = 0;
  /// Inner iterations: conjugate-gradient iterations of the paper's scheme with a reused
  /// factor, Newton iterations, or L-BFGS iterations.
  long iterations = 0;
  /// What the last step left unsolved, relative to the rest surface's size: the implicit
  /// integrators' last full (Newton or quasi-Newton) step, the conjugate gradients' error
  /// estimate of the paper's scheme with a reused factor; 0 for a direct solve (rounding) and
  /// the explicit scheme (nothing is solved).
  double last_residual = 0;
  /// Every step's residual in metres (last_residual times the size), summed: a first-order
  /// estimate of how far this run is from the one whose every step were solved exactly (each
  /// step's shortfall carried on unchanged). The largest node distance from a run converged
  /// to 1e-12 was 0.04 to 2.1 times it on Figures 1 and 5: Newton's last step overstates what
  /// it leaves (it converges quadratically), L-BFGS's can understate it.
  double solver_error_sum = 0;
  /// Steps whose nonlinear iteration stopped at its cap before converging.
  long unconverged_steps = 0;
  int symbolic_analyses = 0;
  /// The step at which Cholesky found the matrix not positive definite and LU took over, or -1.
  long fallback_step = -1;
  LinearSolverKind active_solver = LinearSolverKind::cholmod_supernodal;
};

/// What an integrator carries from one step to the next beyond the state (BDF2's previous
/// step, the state a reused factorization was made at): a checkpoint saves it so that a resumed
/// run continues bit for bit.
struct IntegratorHistory {
  std::vector<Points> points;
  std::vector<double> numbers;
};

class Integrator {
 public:
  /// `model`: the problem's elastic model, which must outlive the integrator.
  explicit Integrator(const ElasticModel& model) : evaluated_model_(model) {}
  virtual ~Integrator() = default;
  /// Advances `s` by dt under the external forces F (evaluated at s.t by the caller).
  /// Throws SolverError when the system is singular or the result is not finite.
  virtual void step(State& s, const Points& F) = 0;
  /// Changes the step length (substeps near contact); the pattern and its analysis stay.
  virtual void set_dt(double dt) = 0;
  /// Whether the next steps' forces include contact: stiff penalty springs evaluated at the
  /// step's start. BDF2 then takes backward-Euler steps: with a stiff force held explicit it
  /// creates energy (the energy balance stops Figure 5's drop at first contact), while backward
  /// Euler's damping keeps the explicit contact stable, as in the paper's scheme.
  void set_contact(bool in_contact) { in_contact_ = in_contact; }
  const RunStatistics& statistics() const { return stats_; }
  virtual IntegratorHistory history() const { return {}; }
  /// Takes up a history that history() gave (on the same problem and options). Throws Error
  /// when it does not fit.
  virtual void restore_history(const IntegratorHistory& h) {
    if (!h.points.empty() || !h.numbers.empty()) throw Error("this integrator keeps no history");
  }
  /// The elastic model's energies (and with `force` its force) at R: one of the last two
  /// states this integrator or its caller evaluated, or evaluated now. A step evaluates its
  /// state anyway (the explicit scheme its force); the energy balance books what is here,
  /// so the two share one evaluation. The two most recent evaluations are kept: a reference
  /// stays valid through the next call and ends at the one after.
  const ElasticEvaluation& elastic_at(const Points& R, bool force) const;
  /// Called at every inner iteration (a Newton or L-BFGS iteration), after statistics() has
  /// counted it: the simulation's watch over long steps. It may throw to abandon the step,
  /// which leaves the integrator fit only for destruction.
  void set_iteration_hook(std::function<void()> hook) { iteration_hook_ = std::move(hook); }
  /// Continues the statistics of an earlier part of the run (a resumed checkpoint).
  void continue_statistics(const RunStatistics& earlier) {
    const LinearSolverKind active = stats_.active_solver;
    const int analyses = stats_.symbolic_analyses;
    stats_ = earlier;
    stats_.active_solver = active;
    stats_.symbolic_analyses += analyses;
  }

 protected:
  RunStatistics stats_;
  bool in_contact_ = false;
  /// Evaluations always include the force (an integrator that reads it every step).
  bool evaluates_force_ = false;
  /// Counts one inner iteration and tells the hook.
  void count_iteration() {
    ++stats_.iterations;
    if (iteration_hook_) iteration_hook_();
  }

 private:
  std::function<void()> iteration_hook_;
  const ElasticModel& evaluated_model_;
  mutable ElasticEvaluation evaluated_[2];
  mutable int newest_ = 0;
};

/// Why an integrator cannot take a problem: the option's key and the reason.
struct OptionRefusal {
  std::string key, what;
};
/// The rules each integrator states for itself (the implicit ones need a Hessian of every
/// term and elimination; the paper's rows need an unsymmetric solver), or nullopt.
std::optional<OptionRefusal> integrator_refusal(const Problem& problem, const IntegratorOptions& options);

/// Checks what every integrator needs: dt > 0, one positive mass and one damping >= 0 per DOF,
/// at least one free DOF, and integrator_refusal(). Throws Error.
void check_integrator_inputs(const Problem& problem, const IntegratorOptions& options);

/// The integrator options.kind names, sharing the problem.
std::unique_ptr<Integrator> make_integrator(std::shared_ptr<const Problem> problem, const IntegratorOptions& options);

}  // namespace malha
