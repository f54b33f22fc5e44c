#include "malha/solver/integrators/implicit_newton.hpp"

#include <algorithm>

#include "malha/solver/timing.hpp"

namespace malha {

ImplicitNewton::ImplicitNewton(std::shared_ptr<const Problem> problem, const IntegratorOptions& options)
    : Integrator(*problem->elastic), problem_(std::move(problem)), model_(*problem_->elastic), options_(options) {
  check_integrator_inputs(*problem_, options_);
  dofs_ = DofMap(problem_->fixed);
  const Points& rest = model_.rest_positions();
  size_ = std::max(1e-3, (rest.colwise().maxCoeff() - rest.colwise().minCoeff()).norm());
  H_ = BlockHessian(model_.pattern(), dofs_.free_index(), dofs_.num_free());
  solver_ = make_linear_solver(options_.solver);
  solver_->analyze(H_.matrix());
  check_factor_memory(*solver_);
  stats_.symbolic_analyses = solver_->analyses();
  stats_.active_solver = solver_->kind();
}

void ImplicitNewton::set_dt(double dt) {
  if (!(dt > 0)) throw Error("time step dt must be > 0");
  options_.dt = dt;
}

IntegratorHistory ImplicitNewton::history() const {
  IntegratorHistory h = history_.save();
  h.points.push_back(factored_frozen_at_);
  h.points.push_back(factored_at_);
  h.numbers.push_back(factored_h_);
  return h;
}

void ImplicitNewton::restore_history(const IntegratorHistory& h) {
  if (h.points.size() != 6 || h.numbers.size() != 4) throw Error("the implicit integrator's history does not fit");
  IntegratorHistory steps = h;
  steps.points.resize(4);
  steps.numbers.resize(3);
  const auto n = static_cast<Eigen::Index>(model_.num_dofs());
  history_.restore(steps, n);
  factored_frozen_at_.resize(0, 3);
  factored_at_.resize(0, 3);
  if (h.points[5].rows() == 0) return;
  if (h.points[4].rows() != n || h.points[5].rows() != n || !(h.numbers[3] > 0))
    throw Error("the implicit integrator's history does not fit this problem");
  factor_at(h.points[4], h.points[5], h.numbers[3]);  // the same matrix, the same factor
}

void ImplicitNewton::factor_at(const Points& frozen_at, const Points& x, double h) {
  auto t0 = Clock::now();
  assemble_step_hessian(*problem_, dofs_, frozen_at, x, h, H_);
  stats_.assembly += seconds_since(t0);
  t0 = Clock::now();
  const FactorStatus status = solver_->factorize(H_.matrix());
  stats_.factorization += seconds_since(t0);
  ++stats_.factorizations;
  if (status != FactorStatus::ok)
    throw SolverError("step " + std::to_string(stats_.steps + 1) + ": the Newton matrix is not positive definite");
  factored_frozen_at_ = frozen_at;
  factored_at_ = x;
  factored_h_ = h;
}

void ImplicitNewton::step(State& s, const Points& F) {
  const double dt = options_.dt, t_next = s.t + dt;
  const IncrementalPotential phi(*problem_, options_.time_scheme, in_contact_ ? nullptr : &history_, s, F, dt);
  Points x = phi.first_guess(dofs_, t_next);
  const std::vector<int>& free = dofs_.free_dofs();
  const int nf = dofs_.num_free();
  const double tol = step_tolerance(options_, dt, size_);
  // A factorization made for another h (dt changed, or the scheme's first step) would slow
  // the iteration to a crawl: refactor at once.
  bool refactor = factored_at_.rows() == 0 || factored_h_ != phi.h();
  bool converged = false;
  double last_move = 0, value = phi.value(x);
  Eigen::MatrixXd b(3 * nf, 1), delta;
  for (int iter = 0; iter < most_iterations && !converged; ++iter) {
    count_iteration();
    auto t0 = Clock::now();
    const Points grad = phi.gradient(x);
    for (int f = 0; f < nf; ++f)
      for (int i = 0; i < 3; ++i) b(3 * f + i, 0) = -grad(free[static_cast<std::size_t>(f)], i);
    stats_.assembly += seconds_since(t0);
    if (refactor) factor_at(phi.frozen_at(), x, phi.h());
    const bool fresh = refactor;
    t0 = Clock::now();
    if (!solver_->solve(b, delta)) throw SolverError("step " + std::to_string(stats_.steps + 1) + ": Newton solve not finite");
    stats_.solve += seconds_since(t0);
    ++stats_.linear_solves;
    // Scatter, with a backtracking line search on the potential (Armijo). The matrix is
    // positive definite, fresh or not, so the direction descends.
    t0 = Clock::now();
    Points dx = Points::Zero(x.rows(), 3);
    for (int f = 0; f < nf; ++f)
      for (int i = 0; i < 3; ++i) dx(free[static_cast<std::size_t>(f)], i) = delta(3 * f + i, 0);
    const double slope = -(b.array() * delta.array()).sum();
    double step = 1.0;
    Points trial = x + dx;
    double trial_value = phi.value(trial);
    int halvings = 0;
    for (; halvings < 20 && !acceptable_step(value, trial_value, slope, step); ++halvings) {
      step *= 0.5;
      trial = x + step * dx;
      trial_value = phi.value(trial);
    }
    stats_.assembly += seconds_since(t0);
    const double move = step * dx.cwiseAbs().maxCoeff();
    // A reused factorization earns its keep while every iteration at least halves the move
    // with a full step; otherwise the next iteration refactors (a stale direction that the
    // line search had to shorten is not trusted for convergence either).
    refactor = halvings > 0 || (iter > 0 && move > 0.5 * last_move);
    x = std::move(trial);
    value = trial_value;
    // The full Newton step (not the move the line search allowed) estimates the error; with a
    // reused factorization the first step's estimate is not trusted (its matrix may be stiffer
    // than the true one), so it converges only from the second iteration on.
    converged = dx.cwiseAbs().maxCoeff() < tol && (fresh || iter > 0);
    stats_.last_residual = dx.cwiseAbs().maxCoeff() / size_;
    last_move = move;
  }
  if (!converged) ++stats_.unconverged_steps;
  stats_.solver_error_sum += stats_.last_residual * size_;
  phi.finish(s, std::move(x), dt, history_, "step " + std::to_string(stats_.steps + 1));
  ++stats_.steps;
}

}  // namespace malha
