#pragma once
// An implicit step as the minimization of an incremental potential (the variational form of
// implicit time stepping): x_{n+1} = argmin Phi(x),
//   Phi(x) = 1/(2h^2) |x - y|_M^2 + 1/(2h) |x - z|_C^2 + E(x) - F . x,
// stationary where M (x - y)/h^2 + C (x - z)/h + grad E(x) = F. The time scheme gives h, z, w
// and y = z + h w; the new velocity is (x - z)/h:
//   backward Euler  h = dt,      z = R_n,                  w = V_n
//   BDF2            h = 2 dt/3,  z = (4 R_n - R_{n-1})/3,  w = (4 V_n - V_{n-1})/3
// E is the elastic model's step energy, bending's normals frozen at R_n (backward Euler) or at
// 2 R_n - R_{n-1} (BDF2, so the lag is second order too). The implicit
// integrators differ only in how they minimize Phi.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "malha/solver/integrators/dof_map.hpp"
#include "malha/solver/integrators/integrator.hpp"

namespace malha {

/// The step before the current one, which BDF2 needs; a step that does not continue the last
/// one this integrator took (the first, one after a contact projection moved the state, or
/// after dt changed) falls back to backward Euler.
class StepHistory {
 public:
  /// Whether the last recorded step ended exactly at `s` with this dt.
  bool continues(const State& s, double dt) const;
  /// Remembers a step from `before` to `after` of length dt.
  void record(const State& before, const State& after, double dt);
  const State& previous() const { return previous_; }

  IntegratorHistory save() const;
  /// Throws Error when `h` is not what save() gives for `dofs` DOFs.
  void restore(const IntegratorHistory& h, Eigen::Index dofs);

 private:
  State previous_, last_;  // the step's start and end
  double dt_ = 0;
};

/// H = M/h^2 + C/h + grad^2 E(x) over the free DOFs (E's projected Hessian, what the terms
/// freeze taken at `frozen_at`): the Hessian of a step's potential, which Newton's method and
/// quasi-Newton's Newton initial Hessian factor.
void assemble_step_hessian(const Problem& problem, const DofMap& dofs, const Points& frozen_at, const Points& x, double h,
                           BlockHessian& H);

/// Armijo's sufficient decrease from `value` to `trial` for a step of directional derivative
/// `slope` (< 0), or a change at the potential's rounding level: near the minimum a converging
/// step lowers the potential by less than the value's last bits can show, and shortening it
/// for that would stall the iteration above a tight tolerance.
inline bool acceptable_step(double value, double trial, double slope, double step) {
  if (trial <= value + 1e-4 * step * slope) return true;
  return std::abs(trial - value) <= 64 * std::numeric_limits<double>::epsilon() * std::max(std::abs(value), std::abs(trial));
}

class IncrementalPotential {
 public:
  /// `history` null or not continuing: backward Euler.
  IncrementalPotential(const Problem& problem, TimeScheme scheme, const StepHistory* history, const State& s,
                       const Points& F, double dt);

  /// The scheme this step uses (BDF2 needs a step to continue).
  TimeScheme scheme() const { return scheme_; }
  double h() const { return h_; }
  /// y = z + h w, where the step would go without forces (the natural first guess).
  const Points& predictor() const { return y_; }
  /// m/h^2 + c/h per DOF: the inertia's and damping's share of the Hessian.
  const Eigen::VectorXd& inertia() const { return inertia_; }
  const std::vector<Points>& frozen() const { return frozen_; }
  /// The positions the frozen state was taken at.
  const Points& frozen_at() const { return frozen_at_; }

  double value(const Points& x) const;
  /// dPhi/dx at x (every row; the fixed DOFs' rows are the caller's to ignore).
  Points gradient(const Points& x) const;
  /// value(x), with the gradient written to `gradient`.
  double value_and_gradient(const Points& x, Points& gradient) const;
  /// The velocity at the end of a step to x.
  Points velocity(const Points& x) const { return (x - z_) / h_; }
  /// The first iterate: the predictor, with the fixed DOFs on their paths at the step's end.
  Points first_guess(const DofMap& dofs, double t_next) const;
  /// Ends the step from `s` at x (a minimizer of this potential): positions, velocity and
  /// time into `s`, the step into `history`. Throws SolverError when x is not finite.
  void finish(State& s, Points x, double dt, StepHistory& history, const std::string& where) const;

 private:
  const Problem& problem_;
  const Points& F_;
  TimeScheme scheme_;
  double h_;
  Points y_, z_, frozen_at_;
  Eigen::VectorXd inertia_;
  std::vector<Points> frozen_;
};

}  // namespace malha
