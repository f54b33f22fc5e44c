#pragma once
// Which time integrator advances a problem, and how it solves.
#include <optional>
#include <string>

#include "malha/solver/integrators/fixed_points.hpp"
#include "malha/solver/linear/linear_solver.hpp"

namespace malha {

enum class IntegratorKind {
  paper,     ///< the paper's semi-implicit scheme with lagged weights (PaperScheme)
  implicit,  ///< an implicit step solved by Newton's method (ImplicitNewton)
  quasi_newton,  ///< an implicit step solved by L-BFGS on a constant pre-factored matrix (QuasiNewton)
  explicit_euler,  ///< symplectic Euler, no system solved, conditionally stable (SymplecticEuler)
};
template <>
struct EnumNames<IntegratorKind> {
  static constexpr std::pair<IntegratorKind, const char*> table[] = {{IntegratorKind::paper, "paper"},
                                                                     {IntegratorKind::implicit, "implicit"},
                                                                     {IntegratorKind::quasi_newton, "quasi_newton"},
                                                                     {IntegratorKind::explicit_euler, "explicit"}};
};
inline std::string to_string(IntegratorKind i) { return name_of(i); }

/// The time discretization of the implicit integrators (IncrementalPotential).
enum class TimeScheme {
  backward_euler,  ///< first order, strongly damping
  bdf2,            ///< second order (BDF2), backward Euler on a step without history
};
template <>
struct EnumNames<TimeScheme> {
  static constexpr std::pair<TimeScheme, const char*> table[] = {{TimeScheme::backward_euler, "backward_euler"},
                                                                 {TimeScheme::bdf2, "bdf2"}};
};
inline std::string to_string(TimeScheme t) { return name_of(t); }

/// The quasi-Newton integrator's initial Hessian (QuasiNewton says what each costs).
enum class InitialHessian {
  newton,  ///< the potential's own Hessian, refreshed when a step's iterations climb
  rest,    ///< a constant scalar matrix from the rest stiffness
};
template <>
struct EnumNames<InitialHessian> {
  static constexpr std::pair<InitialHessian, const char*> table[] = {{InitialHessian::newton, "newton"},
                                                                     {InitialHessian::rest, "rest"}};
};

struct IntegratorOptions {
  IntegratorKind kind = IntegratorKind::paper;
  double dt = 0.03;
  ConstraintMethod constraints = ConstraintMethod::elimination;
  LinearSolverKind solver = LinearSolverKind::cholmod_supernodal;
  TimeScheme time_scheme = TimeScheme::backward_euler;
  /// The paper's scheme: conjugate gradients, preconditioned by an earlier step's
  /// factorization M, stop when their error estimate M^-1 (b - A x) is below this times the
  /// rest surface's size at every node; 0 factors every step and solves directly.
  double linear_tolerance = 1e-11;
  /// The implicit integrators: a step has converged when its last iteration moved no node by
  /// more than this times the rest surface's size.
  double step_tolerance = 1e-7;
  /// The implicit integrators, when > 0 (metres per simulated second), instead of
  /// step_tolerance: a step of length dt has converged when its last full step moves no node
  /// more than this times dt, so the steps' summed residuals (RunStatistics::solver_error_sum)
  /// stay below this times the simulated time when every step converges.
  double solver_error_per_second = 0;
  InitialHessian initial_hessian = InitialHessian::rest;
};

/// The implicit integrators' stopping distance (metres) for a step of length dt on a surface of
/// rest size `size`: solver_error_per_second * dt when set, step_tolerance * size otherwise.
inline double step_tolerance(const IntegratorOptions& o, double dt, double size) {
  return o.solver_error_per_second > 0 ? o.solver_error_per_second * dt : o.step_tolerance * size;
}

}  // namespace malha
