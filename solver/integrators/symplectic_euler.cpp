#include "solver/integrators/symplectic_euler.hpp"

#include <algorithm>

#include "solver/timing.hpp"

namespace malha {

SymplecticEuler::SymplecticEuler(std::shared_ptr<const Problem> problem, const IntegratorOptions& options)
    : problem_(std::move(problem)), options_(options) {
  check_integrator_inputs(*problem_, options_);
  dofs_ = DofMap(problem_->fixed);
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
  const std::string where = "step " + std::to_string(stats_.steps + 1) + " (t = " + std::to_string(t_next) + ")";
  const auto t0 = Clock::now();
  const Points force = F - p.elastic->elastic_force(s.R);
  Points V = ((p.mass.array() / (p.mass.array() + dt * p.damping.array())).matrix().asDiagonal() * s.V) +
             (dt / (p.mass.array() + dt * p.damping.array())).matrix().asDiagonal() * force;
  Points R = s.R + dt * V;
  // Fixed points on their paths; their velocity is the path's over the step.
  const Points Xc = p.fixed.positions_at(t_next);
  const std::vector<std::uint32_t>& fixed = dofs_.fixed_dofs();
  for (std::size_t i = 0; i < fixed.size(); ++i) {
    const std::uint32_t d = fixed[i];
    R.row(d) = Xc.row(static_cast<Eigen::Index>(i));
    V.row(d) = (R.row(d) - s.R.row(d)) / dt;
  }
  stats_.assembly += seconds_since(t0);
  if (!R.allFinite() || !V.allFinite())
    throw SolverError(where + ": the explicit step is not finite; the run became unstable past its step limit (try a smaller dt)");
  if ((R - s.R).cwiseAbs().maxCoeff() > divergence_limit_)
    throw SolverError(where + ": a node moved more than ten times the surface's size in one step: the explicit scheme "
                              "diverged past its step limit, dt ~ h sqrt(mass per area / eta) (try a smaller dt or an "
                              "implicit integrator)");
  s.R = std::move(R);
  s.V = std::move(V);
  s.t = t_next;
  stats_.last_residual = 0;  // nothing is solved
  ++stats_.steps;
}

}  // namespace malha
