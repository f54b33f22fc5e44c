#include "malha/solver/integrators/paper_scheme.hpp"

#include <algorithm>

#include "malha/solver/linear/conjugate_gradients.hpp"
#include "malha/solver/memory_limit.hpp"
#include "malha/solver/timing.hpp"

namespace malha {

PaperScheme::PaperScheme(std::shared_ptr<const Problem> problem, const IntegratorOptions& options)
    : PaperScheme(std::move(problem), options, make_linear_solver(options.solver)) {}

PaperScheme::PaperScheme(std::shared_ptr<const Problem> problem, IntegratorOptions options,
                         std::unique_ptr<LinearSolver> solver)
    : Integrator(*problem->elastic), problem_(std::move(problem)), model_(*problem_->elastic), options_(options), solver_(std::move(solver)) {
  if (!solver_) throw Error("no linear solver");
  options_.solver = solver_->kind();
  check_integrator_inputs(*problem_, options_);
  dofs_ = DofMap(problem_->fixed);
  set_dt(options_.dt);
  A_ = model_.pattern();
  const Points& rest = model_.rest_positions();
  size_ = std::max(1e-3, (rest.colwise().maxCoeff() - rest.colwise().minCoeff()).norm());
  divergence_limit_ = 10.0 * size_;
  if (options_.constraints == ConstraintMethod::elimination) {
    eliminated_ = EliminatedSystem(A_, dofs_);
    solver_->analyze(eliminated_.matrix());
    check_factor_memory(*solver_);
  } else {
    const int n = static_cast<int>(model_.num_dofs());
    for (int b = 0; b < n; ++b)
      for (int k = A_.outerIndexPtr()[b]; k < A_.outerIndexPtr()[b + 1]; ++k) {
        const int a = A_.innerIndexPtr()[k];
        if (a != b && problem_->fixed.is_fixed(static_cast<std::uint32_t>(a))) zeroed_.push_back(k);
      }
    solver_->analyze(A_);
    check_factor_memory(*solver_);
  }
  stats_.symbolic_analyses = solver_->analyses();
  stats_.active_solver = solver_->kind();
}

void PaperScheme::set_dt(double dt) {
  if (!(dt > 0)) throw Error("time step dt must be > 0");
  if (dt != options_.dt || lhs_diag_.size() == 0) switch_factor(dt);
}

void PaperScheme::switch_factor(double dt) {
  if (lhs_diag_.size() > 0 && reuses_factor()) {
    // Park the factor in use under its dt and take up dt's, if one was kept.
    auto own = std::find_if(parked_.begin(), parked_.end(), [dt](const Parked& p) { return p.dt == dt; });
    Parked current{options_.dt, std::move(solver_), std::move(factored_at_), refactor_due_};
    if (own != parked_.end()) {
      solver_ = std::move(own->solver);
      factored_at_ = std::move(own->factored_at);
      refactor_due_ = own->refactor_due;
      *own = std::move(current);
    } else {
      solver_ = make_linear_solver(current.solver->kind());
      solver_->analyze(eliminated_.matrix());
      stats_.symbolic_analyses += solver_->analyses();
      factored_at_.resize(0, 3);
      refactor_due_ = false;
      if (solver_->factor_bytes() > memory_limit()) {
        // No room for another factor: the one in use serves the new length, refactored.
        solver_ = std::move(current.solver);
      } else {
        if (parked_.size() == most_parked) parked_.erase(parked_.begin());
        parked_.push_back(std::move(current));
      }
    }
  } else {
    factored_at_.resize(0, 3);  // the factor in use was of another A
  }
  set_diagonals(dt);
}

void PaperScheme::set_diagonals(double dt) {
  options_.dt = dt;
  lhs_diag_ = problem_->mass / (dt * dt) + problem_->damping / (2 * dt);  // eq. 23
  velocity_coef_ = problem_->mass / dt - problem_->damping / 2;            // eq. 24
}

FactorStatus PaperScheme::factorize(const SparseMatrix& A) {
  FactorStatus st = solver_->factorize(A);
  if (st == FactorStatus::not_positive_definite && !fallback_) {
    // Cholesky found the matrix indefinite (large compression makes K indefinite): go on with
    // LU, which pivots, for the rest of the run, and say so in the summary.
    analyses_before_fallback_ = solver_->analyses();
    fallback_ = make_linear_solver(LinearSolverKind::umfpack);
    fallback_->analyze(A);
    stats_.fallback_step = stats_.steps;
    std::swap(solver_, fallback_);
    st = solver_->factorize(A);
    stats_.active_solver = solver_->kind();
    stats_.symbolic_analyses = solver_->analyses() + analyses_before_fallback_;
  }
  return st;
}

FactorStatus PaperScheme::factor_and_solve(const SparseMatrix& A, const Eigen::MatrixXd& b, Eigen::MatrixXd& x, bool& solved) {
  auto t0 = Clock::now();
  const FactorStatus status = factorize(A);
  stats_.factorization += seconds_since(t0);
  t0 = Clock::now();
  solved = status == FactorStatus::ok && solver_->solve(b, x);
  stats_.solve += seconds_since(t0);
  return status;
}

bool PaperScheme::reuses_factor() const { return reuses_factor_of(solver_->kind()); }

bool PaperScheme::reuses_factor_of(LinearSolverKind kind) const {
  // Conjugate gradients need a symmetric A and a positive definite preconditioner.
  return options_.linear_tolerance > 0 && options_.constraints == ConstraintMethod::elimination && requires_symmetric(kind);
}

void PaperScheme::assemble_matrix(const Points& R) {
  model_.assemble(R, A_);
  double* a = A_.valuePtr();
  const std::vector<int>& diag = model_.diagonal_index();
  for (std::size_t i = 0; i < diag.size(); ++i) a[diag[i]] += lhs_diag_[static_cast<Eigen::Index>(i)];
  if (options_.constraints == ConstraintMethod::elimination) eliminated_.reduce(a);
}

IntegratorHistory PaperScheme::history() const {
  // The factor in use, then each parked one with its dt: points [at, at_1, ...], numbers
  // [due, dt_1, due_1, ...].
  IntegratorHistory h;
  h.points.push_back(factored_at_);
  h.numbers.push_back(refactor_due_ ? 1.0 : 0.0);
  for (const Parked& p : parked_) {
    h.points.push_back(p.factored_at);
    h.numbers.push_back(p.dt);
    h.numbers.push_back(p.refactor_due ? 1.0 : 0.0);
  }
  return h;
}

void PaperScheme::refactor_at(const Points& at) {
  factored_at_.resize(0, 3);
  if (at.rows() == 0 || !reuses_factor()) return;
  // The same matrix as the one the interrupted run had factored: the same factor, bit for bit.
  assemble_matrix(at);
  if (factorize(eliminated_.matrix()) != FactorStatus::ok)
    throw SolverError("resuming: the factorization the checkpoint was using failed");
  factored_at_ = at;
}

void PaperScheme::restore_history(const IntegratorHistory& h) {
  const auto n = static_cast<Eigen::Index>(model_.num_dofs());
  const std::size_t parked = h.points.empty() ? 0 : h.points.size() - 1;
  bool fits = !h.points.empty() && h.numbers.size() == 1 + 2 * parked && parked <= most_parked;
  for (const Points& P : h.points) fits = fits && (P.rows() == 0 || P.rows() == n);
  // A parked factor was made at a state: never an empty one.
  for (std::size_t k = 0; fits && k < parked; ++k)
    fits = h.numbers[1 + 2 * k] > 0 && h.numbers[1 + 2 * k] != options_.dt && h.points[1 + k].rows() == n;
  if (!fits) throw Error("the paper scheme's history does not fit this problem");
  // Each parked factor made again at its own dt, in the saved order, then the one in use.
  const double dt = options_.dt;
  parked_.clear();
  std::unique_ptr<LinearSolver> own = std::move(solver_);
  for (std::size_t k = 0; k < parked && reuses_factor_of(own->kind()); ++k) {
    set_diagonals(h.numbers[1 + 2 * k]);
    solver_ = make_linear_solver(own->kind());
    solver_->analyze(eliminated_.matrix());
    stats_.symbolic_analyses += solver_->analyses();
    refactor_at(h.points[1 + k]);
    parked_.push_back(Parked{options_.dt, std::move(solver_), std::move(factored_at_), h.numbers[2 + 2 * k] != 0});
  }
  solver_ = std::move(own);
  set_diagonals(dt);
  refactor_at(h.points[0]);
  refactor_due_ = h.numbers[0] != 0;
}

void PaperScheme::step(State& s, const Points& F) {
  const double dt = options_.dt;
  const double t_next = s.t + dt;
  const std::string where = "step " + std::to_string(stats_.steps + 1) + " (t = " + std::to_string(t_next) + ")";
  // Assemble: A = K(R_t) + M/dt^2 + C/(2 dt) and g (eqs. 22-24).
  auto t0 = Clock::now();
  assemble_matrix(s.R);
  double* a = A_.valuePtr();
  const std::vector<int>& diag = model_.diagonal_index();
  Points g = F + lhs_diag_.asDiagonal() * s.R + velocity_coef_.asDiagonal() * s.V;  // eq. 24
  if (model_.has_lagged_load()) model_.add_lagged_load(s.R, g);

  // Reduce, solve, scatter.
  const Points Xc = problem_->fixed.positions_at(t_next);
  Points R_next(s.R.rows(), 3);
  FactorStatus status = FactorStatus::ok;
  Eigen::MatrixXd x;
  bool solved = false;
  if (options_.constraints == ConstraintMethod::elimination) {
    const Eigen::MatrixXd b = eliminated_.rhs(g, Xc);
    stats_.assembly += seconds_since(t0);
    if (reuses_factor() && factored_at_.rows() > 0 && !refactor_due_) {
      // Warm start from the motion so far: R_t + dt V_t.
      t0 = Clock::now();
      x = dofs_.free_rows(s.R + dt * s.V);
      const CgOutcome cg =
          preconditioned_cg(eliminated_.matrix(), b, *solver_, options_.linear_tolerance * size_, most_iterations, x);
      stats_.solve += seconds_since(t0);
      stats_.iterations += cg.iterations;
      solved = cg.converged && x.allFinite();
      stats_.last_residual = cg.error / size_;
      refactor_due_ = cg.iterations > refactor_after;
    }
    if (!solved) {
      stats_.last_residual = 0;
      status = factor_and_solve(eliminated_.matrix(), b, x, solved);
      ++stats_.factorizations;
      if (status == FactorStatus::ok) {
        factored_at_ = s.R;
        refactor_due_ = false;
      }
    }
    if (solved) dofs_.scatter(x, Xc, R_next);
  } else {
    for (int k : zeroed_) a[k] = 0.0;
    // The paper: the fixed node's row keeps only its diagonal A_ii = K_ii + L_i, and f = 0,
    // V = 0 there, so its right-hand side is L_i (L_i = m/dt^2 + c/(2dt)) times where its
    // path puts it. Read literally for the position, A_ii r_i = L_i target drifts toward the
    // origin by K_ii / A_ii of the position vector each step (a sheet at x = 100 diverges).
    // Written for the displacement, A_ii (r_i - r_i,t) = L_i (target - r_i,t): the same row
    // for a node at the origin, and anywhere else a node that never leaves a fixed target and
    // lags a moving one by K_ii / A_ii of each step's motion.
    const std::vector<std::uint32_t>& fixed = dofs_.fixed_dofs();
    for (std::size_t i = 0; i < fixed.size(); ++i) {
      const std::uint32_t d = fixed[i];
      g.row(d) = a[diag[d]] * s.R.row(d) + lhs_diag_[d] * (Xc.row(static_cast<Eigen::Index>(i)) - s.R.row(d));
    }
    stats_.assembly += seconds_since(t0);
    status = factor_and_solve(A_, g, x, solved);
    ++stats_.factorizations;
    stats_.last_residual = 0;
    if (solved) R_next = x;
  }
  if (status != FactorStatus::ok)
    throw SolverError(where + ": the system matrix is singular for " + to_string(solver_->kind()));
  if (!solved || !R_next.allFinite())
    throw SolverError(where + ": the solution is not finite; the run became unstable (try a smaller dt)");
  // Lagged weights make the scheme conditionally stable; a run past its limit grows without
  // bound long before it overflows. Stop it while the numbers still say where it went wrong.
  if ((R_next - s.R).cwiseAbs().maxCoeff() > divergence_limit_)
    throw SolverError(where + ": a node moved more than ten times the surface's size in one step: the run diverged "
                              "past the lagged scheme's stability limit (try a smaller dt, a coarser grid, more "
                              "mass, or compression: tension_field)");
  s.V = (R_next - s.R) / dt;  // eq. 25
  s.R = std::move(R_next);
  s.t = t_next;
  stats_.solver_error_sum += stats_.last_residual * size_;
  ++stats_.steps;
  ++stats_.linear_solves;
}

}  // namespace malha
