#include "malha/solver/integrators/symplectic_euler.hpp"

#include <algorithm>
#include <cmath>

#include "malha/solver/timing.hpp"

namespace malha {

SymplecticEuler::SymplecticEuler(std::shared_ptr<const Problem> problem, const IntegratorOptions& options)
    : Integrator(*problem->elastic), problem_(std::move(problem)), options_(options) {
  check_integrator_inputs(*problem_, options_);
  dofs_ = DofMap(problem_->fixed);
  evaluates_force_ = true;  // every step reads the force at its start
  const Points& rest = problem_->elastic->rest_positions();
  divergence_limit_ = 10.0 * std::max(1e-3, (rest.colwise().maxCoeff() - rest.colwise().minCoeff()).norm());
}

void SymplecticEuler::set_dt(double dt) {
  if (!(dt > 0)) throw Error("time step dt must be > 0");
  options_.dt = dt;
}

void SymplecticEuler::step(State& s, const Points& F) {
  const Problem& p = *problem_;
  const double dt = options_.dt, t_next = s.t + dt;
  const auto t0 = Clock::now();
  // The elastic force at the step's start: usually the one the energy balance had evaluated at
  // the last step's end.
  const Points& e = elastic_at(s.R, true).force;
  // One pass over the DOFs into the step's buffers: V = (m V + dt (F - e)) / (m + dt c),
  // R + dt V. The state changes only once the step is known to be finite.
  const Eigen::Index n = s.R.rows();
  if (coefficients_dt_ != dt || keep_.size() != n) {
    keep_.resize(n);
    push_.resize(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const double m = p.mass[i], denominator = m + dt * p.damping[i];
      keep_[i] = m / denominator;
      push_[i] = dt / denominator;
    }
    coefficients_dt_ = dt;
  }
  R_.resize(n, 3);
  V_.resize(n, 3);
  const double *r = s.R.data(), *v = s.V.data(), *f = F.data(), *el = e.data(), *keep = keep_.data(), *push = push_.data();
  double *r_new = R_.data(), *v_new = V_.data();
  double largest_move = 0, non_finite = 0;  // the latter stays 0 unless some velocity is inf or NaN
  for (Eigen::Index j = 0; j < 3; ++j)
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Index k = i + j * n;
      const double vk = keep[i] * v[k] + push[i] * (f[k] - el[k]);
      v_new[k] = vk;
      r_new[k] = r[k] + dt * vk;
      largest_move = std::max(largest_move, std::abs(r_new[k] - r[k]));
      non_finite += vk * 0.0;
    }
  const bool finite = non_finite == 0;
  // Fixed points on their paths; their velocity is the path's over the step.
  const std::vector<std::uint32_t>& fixed = dofs_.fixed_dofs();
  if (!fixed.empty()) {
    const Points Xc = p.fixed.positions_at(t_next);
    for (std::size_t i = 0; i < fixed.size(); ++i) {
      const std::uint32_t d = fixed[i];
      R_.row(d) = Xc.row(static_cast<Eigen::Index>(i));
      V_.row(d) = (R_.row(d) - s.R.row(d)) / dt;
    }
  }
  stats_.assembly += seconds_since(t0);
  auto where = [&] { return "step " + std::to_string(stats_.steps + 1) + " (t = " + std::to_string(t_next) + ")"; };
  if (!finite || !std::isfinite(largest_move))
    throw SolverError(where() + ": the explicit step is not finite; the run became unstable past its step limit (try a smaller dt)");
  if (largest_move > divergence_limit_)
    throw SolverError(where() + ": a node moved more than ten times the surface's size in one step: the explicit scheme "
                              "diverged past its step limit, dt ~ h sqrt(mass per area / eta) (try a smaller dt or an "
                              "implicit integrator)");
  s.R.swap(R_);  // the old state's arrays are the next step's buffers
  s.V.swap(V_);
  s.t = t_next;
  stats_.last_residual = 0;  // nothing is solved
  ++stats_.steps;
}

}  // namespace malha
