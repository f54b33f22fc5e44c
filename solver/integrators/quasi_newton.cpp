#include "malha/solver/integrators/quasi_newton.hpp"

#include <algorithm>

#include "malha/solver/timing.hpp"

namespace malha {

QuasiNewton::QuasiNewton(std::shared_ptr<const Problem> problem, const IntegratorOptions& options)
    : Integrator(*problem->elastic), problem_(std::move(problem)), model_(*problem_->elastic), options_(options) {
  check_integrator_inputs(*problem_, options_);
  dofs_ = DofMap(problem_->fixed);
  const Points& rest = model_.rest_positions();
  size_ = std::max(1e-3, (rest.colwise().maxCoeff() - rest.colwise().minCoeff()).norm());
  newton_ = options_.initial_hessian == InitialHessian::newton;
  if (newton_) {
    H_ = BlockHessian(model_.pattern(), dofs_.free_index(), dofs_.num_free());
    newton_factor(options_.dt);  // the analysis and the memory check at set-up; the first step factors
  } else {
    S_ = model_.rest_stiffness();
    reduced_ = EliminatedSystem(S_, dofs_);
    initial_hessian(options_.dt);  // analysis, factorization and the memory check at set-up
  }
  stats_.active_solver = options_.solver;
}

QuasiNewton::NewtonFactor& QuasiNewton::newton_factor(double h) {
  auto own = std::find_if(newton_factors_.begin(), newton_factors_.end(), [h](const NewtonFactor& f) { return f.h == h; });
  if (own != newton_factors_.end()) {
    NewtonFactor f = std::move(*own);  // most recently used last
    newton_factors_.erase(own);
    newton_factors_.push_back(std::move(f));
    return newton_factors_.back();
  }
  NewtonFactor f;
  f.h = h;
  f.solver = make_linear_solver(options_.solver);
  f.solver->analyze(H_.matrix());
  check_factor_memory(*f.solver);
  stats_.symbolic_analyses += f.solver->analyses();
  if (newton_factors_.size() == 3) newton_factors_.pop_front();
  newton_factors_.push_back(std::move(f));
  return newton_factors_.back();
}

void QuasiNewton::factor_newton(NewtonFactor& f, const Points& frozen_at, const Points& x) {
  auto t0 = Clock::now();
  const double h = f.h;
  assemble_step_hessian(*problem_, dofs_, frozen_at, x, h, H_);
  stats_.assembly += seconds_since(t0);
  t0 = Clock::now();
  const FactorStatus status = f.solver->factorize(H_.matrix());
  stats_.factorization += seconds_since(t0);
  ++stats_.factorizations;
  if (status != FactorStatus::ok)
    throw SolverError("step " + std::to_string(stats_.steps + 1) + ": the quasi-Newton initial Hessian is not positive definite");
  f.frozen_at = frozen_at;
  f.at = x;
  f.refresh_due = false;
}

bool QuasiNewton::solve_newton(const Eigen::MatrixXd& q, Eigen::MatrixXd& r) const {
  // The block matrix orders the unknowns DOF by DOF, x y z each.
  const Eigen::Index nf = q.rows();
  flat_q_.resize(3 * nf, 1);
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int i = 0; i < 3; ++i) flat_q_(3 * f + i, 0) = q(f, i);
  if (!newton_in_use_->solver->solve(flat_q_, flat_r_)) return false;
  r.resize(nf, 3);
  for (Eigen::Index f = 0; f < nf; ++f)
    for (int i = 0; i < 3; ++i) r(f, i) = flat_r_(3 * f + i, 0);
  return true;
}

IntegratorHistory QuasiNewton::history() const {
  // BDF2's steps, then per Newton factor (least recently used first) where it was made:
  // points frozen_at, at; numbers h, refresh_due.
  IntegratorHistory h = history_.save();
  for (const NewtonFactor& f : newton_factors_) {
    h.points.push_back(f.frozen_at);
    h.points.push_back(f.at);
    h.numbers.push_back(f.h);
    h.numbers.push_back(f.refresh_due ? 1.0 : 0.0);
  }
  return h;
}

void QuasiNewton::restore_history(const IntegratorHistory& h) {
  const auto n = static_cast<Eigen::Index>(model_.num_dofs());
  const std::size_t factors = h.points.size() >= 4 ? (h.points.size() - 4) / 2 : 0;
  if (h.points.size() < 4 || h.points.size() != 4 + 2 * factors || h.numbers.size() != 3 + 2 * factors ||
      (!newton_ && factors > 0) || factors > 3)
    throw Error("the quasi-Newton integrator's history does not fit");
  IntegratorHistory steps = h;
  steps.points.resize(4);
  steps.numbers.resize(3);
  history_.restore(steps, n);
  if (!newton_) return;
  newton_factors_.clear();
  newton_in_use_ = nullptr;
  for (std::size_t k = 0; k < factors; ++k) {
    const Points &frozen_at = h.points[4 + 2 * k], &at = h.points[5 + 2 * k];
    const double step = h.numbers[3 + 2 * k];
    if (!(step > 0) || (at.rows() != 0 && (at.rows() != n || frozen_at.rows() != n)))
      throw Error("the quasi-Newton integrator's history does not fit this problem");
    NewtonFactor& f = newton_factor(step);
    if (at.rows() != 0) factor_newton(f, frozen_at, at);  // the same matrix, the same factor
    f.refresh_due = h.numbers[4 + 2 * k] != 0;
  }
}

void QuasiNewton::set_dt(double dt) {
  if (!(dt > 0)) throw Error("time step dt must be > 0");
  options_.dt = dt;
}

LinearSolver& QuasiNewton::initial_hessian(double h) {
  for (auto& [key, solver] : factors_)
    if (key == h) return *solver;
  auto t0 = Clock::now();
  SparseMatrix A = S_;
  const std::vector<int>& diag = model_.diagonal_index();
  for (std::size_t i = 0; i < diag.size(); ++i) {
    const auto d = static_cast<Eigen::Index>(i);
    A.valuePtr()[diag[i]] += problem_->mass[d] / (h * h) + problem_->damping[d] / h;
  }
  reduced_.reduce(A.valuePtr());
  std::unique_ptr<LinearSolver> solver = make_linear_solver(options_.solver);
  solver->analyze(reduced_.matrix());
  check_factor_memory(*solver);
  stats_.assembly += seconds_since(t0);
  t0 = Clock::now();
  if (solver->factorize(reduced_.matrix()) != FactorStatus::ok)
    throw SolverError("the quasi-Newton initial Hessian M/h^2 + C/h + S is not positive definite");
  stats_.factorization += seconds_since(t0);
  ++stats_.factorizations;
  stats_.symbolic_analyses += solver->analyses();
  if (factors_.size() == 3) factors_.pop_front();
  factors_.emplace_back(h, std::move(solver));
  return *factors_.back().second;
}

void QuasiNewton::direction(LinearSolver* H0) {
  q_ = g_;
  const bool solved = pairs_.apply_inverse(q_, d_, [&](const Eigen::MatrixXd& in, Eigen::MatrixXd& out) {
    return H0 ? H0->solve(in, out) : solve_newton(in, out);
  });
  if (!solved || !d_.allFinite()) throw SolverError("step: the quasi-Newton back-substitution is not finite");
  d_ = -d_;
}

void QuasiNewton::step(State& s, const Points& F) {
  const double dt = options_.dt, t_next = s.t + dt;
  const std::string where = "step " + std::to_string(stats_.steps + 1);
  auto t0 = Clock::now();
  const IncrementalPotential phi(*problem_, options_.time_scheme, in_contact_ ? nullptr : &history_, s, F, dt);
  stats_.assembly += seconds_since(t0);
  // Start where the step would go without forces, the fixed DOFs on their paths.
  Points x = phi.first_guess(dofs_, t_next);
  // The factor (timed on its own): the rest matrix of this step length, or the Newton
  // matrix, refreshed at this step's start when due or made for another h.
  LinearSolver* H0 = newton_ ? nullptr : &initial_hessian(phi.h());
  if (newton_) {
    newton_in_use_ = &newton_factor(phi.h());
    if (newton_in_use_->refresh_due) factor_newton(*newton_in_use_, phi.frozen_at(), x);
  }
  const long iterations_before = stats_.iterations;
  t0 = Clock::now();
  const double tol = step_tolerance(options_, dt, size_);
  pairs_.clear();
  double value = phi.value_and_gradient(x, full_gradient_);
  dofs_.free_rows(full_gradient_, g_);
  bool converged = false;
  double solve_seconds = 0;
  const std::vector<int>& free = dofs_.free_dofs();
  for (int iter = 0; iter < most_iterations && !converged; ++iter) {
    count_iteration();
    const auto ts = Clock::now();
    direction(H0);
    solve_seconds += seconds_since(ts);
    ++stats_.linear_solves;
    double slope = g_.cwiseProduct(d_).sum();
    if (!(slope < 0)) {  // the pairs lost positive definiteness: start them afresh
      pairs_.clear();
      direction(H0);
      slope = g_.cwiseProduct(d_).sum();
    }
    // Backtracking line search on the potential (Armijo), full step first; the gradient comes
    // with each trial's value (the full step is nearly always taken).
    double step = 1.0, trial_value = 0;
    for (int halvings = 0;; ++halvings) {
      trial_ = x;
      for (Eigen::Index c = 0; c < 3; ++c)
        for (std::size_t f = 0; f < free.size(); ++f) trial_(free[f], c) += step * d_(static_cast<Eigen::Index>(f), c);
      trial_value = phi.value_and_gradient(trial_, full_gradient_);
      if (acceptable_step(value, trial_value, slope, step) || halvings == 30) break;
      step *= 0.5;
    }
    if (!std::isfinite(trial_value)) throw SolverError(where + ": the quasi-Newton iterate is not finite");
    dofs_.free_rows(full_gradient_, g_new_);
    const double full_step = d_.cwiseAbs().maxCoeff();
    pairs_.add(step, d_, g_new_, g_);
    std::swap(x, trial_);
    value = trial_value;
    std::swap(g_, g_new_);
    // The full quasi-Newton step estimates how far the iterate still is from the minimum; the
    // move the line search allowed may be small for another reason (no decrease found).
    converged = full_step < tol;
    stats_.last_residual = full_step / size_;
  }
  stats_.solve += solve_seconds;
  stats_.assembly += seconds_since(t0) - solve_seconds;
  if (!converged) ++stats_.unconverged_steps;
  stats_.solver_error_sum += stats_.last_residual * size_;
  if (newton_ && stats_.iterations - iterations_before > refresh_after) newton_in_use_->refresh_due = true;
  phi.finish(s, std::move(x), dt, history_, where);
  ++stats_.steps;
}

}  // namespace malha
