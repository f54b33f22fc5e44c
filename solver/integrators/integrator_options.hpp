#pragma once
// Which time integrator advances a problem, and how it solves.
#include <optional>
#include <string>

#include "solver/integrators/fixed_points.hpp"
#include "solver/linear/linear_solver.hpp"

namespace malha {

enum class IntegratorKind {
  paper,     ///< the paper's semi-implicit scheme with lagged weights (PaperScheme)
  implicit,  ///< backward Euler solved by Newton's method (ImplicitEuler)
};
template <>
struct EnumNames<IntegratorKind> {
  static constexpr std::pair<IntegratorKind, const char*> table[] = {{IntegratorKind::paper, "paper"},
                                                                     {IntegratorKind::implicit, "implicit"}};
};
inline std::string to_string(IntegratorKind i) { return name_of(i); }

struct IntegratorOptions {
  IntegratorKind kind = IntegratorKind::paper;
  double dt = 0.03;
  ConstraintMethod constraints = ConstraintMethod::elimination;
  LinearSolverKind solver = LinearSolverKind::cholmod_supernodal;
};

}  // namespace malha
