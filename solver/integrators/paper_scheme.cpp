#include "solver/integrators/paper_scheme.hpp"

#include <algorithm>

#include "solver/timing.hpp"

namespace malha {

PaperScheme::PaperScheme(std::shared_ptr<const Problem> problem, const IntegratorOptions& options)
    : PaperScheme(std::move(problem), options, make_linear_solver(options.solver)) {}

PaperScheme::PaperScheme(std::shared_ptr<const Problem> problem, IntegratorOptions options,
                         std::unique_ptr<LinearSolver> solver)
    : problem_(std::move(problem)), model_(*problem_->elastic), options_(options), solver_(std::move(solver)) {
  if (!solver_) throw Error("no linear solver");
  options_.solver = solver_->kind();
  check_integrator_inputs(*problem_, options_);
  dofs_ = DofMap(problem_->fixed);
  set_dt(options_.dt);
  A_ = model_.pattern();
  const Points& rest = model_.rest_positions();
  divergence_limit_ = 10.0 * std::max(1e-3, (rest.colwise().maxCoeff() - rest.colwise().minCoeff()).norm());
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

void PaperScheme::step(State& s, const Points& F) {
  const double dt = options_.dt;
  const double t_next = s.t + dt;
  const std::string where = "step " + std::to_string(stats_.steps + 1) + " (t = " + std::to_string(t_next) + ")";
  // Assemble: A = K(R_t) + M/dt^2 + C/(2 dt) and g (eqs. 22-24).
  auto t0 = Clock::now();
  model_.assemble(s.R, A_);
  double* a = A_.valuePtr();
  const std::vector<int>& diag = model_.diagonal_index();
  for (std::size_t i = 0; i < diag.size(); ++i) a[diag[i]] += lhs_diag_[static_cast<Eigen::Index>(i)];
  Points g = F + lhs_diag_.asDiagonal() * s.R + velocity_coef_.asDiagonal() * s.V;  // eq. 24
  if (model_.has_lagged_load()) model_.add_lagged_load(s.R, g);

  // Reduce, solve, scatter.
  const Points Xc = problem_->fixed.positions_at(t_next);
  Points R_next(s.R.rows(), 3);
  FactorStatus status;
  Eigen::MatrixXd x;
  bool solved = false;
  if (options_.constraints == ConstraintMethod::elimination) {
    eliminated_.reduce(a);
    const Eigen::MatrixXd b = eliminated_.rhs(g, Xc);
    stats_.assembly += seconds_since(t0);
    status = factor_and_solve(eliminated_.matrix(), b, x, solved);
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
  ++stats_.steps;
  ++stats_.linear_solves;
}

}  // namespace malha
