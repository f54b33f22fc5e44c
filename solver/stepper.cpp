#include "solver/stepper.hpp"

#include <algorithm>
#include <chrono>

namespace malha {

namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
}  // namespace

std::string to_string(Integrator i) { return i == Integrator::paper ? "paper" : "implicit"; }

void check_integrator_inputs(const ElasticModel& model, const Eigen::VectorXd& mass, const Eigen::VectorXd& damping,
                             const FixedPoints& fixed, double dt) {
  const auto n = static_cast<Eigen::Index>(model.num_dofs());
  if (!(dt > 0)) throw Error("time step dt must be > 0");
  if (mass.size() != n || damping.size() != n) throw Error("mass and damping need one value per DOF");
  if (!(mass.minCoeff() > 0)) throw Error("every DOF needs a positive mass (a vertex with no area and no density?)");
  if (!(damping.minCoeff() >= 0)) throw Error("damping must be >= 0");
  if (fixed.free_dofs().empty()) throw Error("every vertex is fixed: nothing to simulate");
}

SemiImplicitStepper::SemiImplicitStepper(const ElasticModel& model, Eigen::VectorXd mass,
                                         Eigen::VectorXd damping, FixedPoints fixed,
                                         StepperOptions options)
    : SemiImplicitStepper(model, std::move(mass), std::move(damping), std::move(fixed), options,
                          make_linear_solver(options.solver)) {}

SemiImplicitStepper::SemiImplicitStepper(const ElasticModel& model, Eigen::VectorXd mass,
                                         Eigen::VectorXd damping, FixedPoints fixed,
                                         StepperOptions options, std::unique_ptr<LinearSolver> solver)
    : model_(model), mass_(std::move(mass)), damping_(std::move(damping)), fixed_(std::move(fixed)),
      options_(options), solver_(std::move(solver)) {
  if (!solver_) throw Error("no linear solver");
  options_.solver = solver_->kind();
  check_integrator_inputs(model_, mass_, damping_, fixed_, options_.dt);
  if (options_.constraints == ConstraintMethod::paper_rows && requires_symmetric(options_.solver))
    throw Error("the paper's row method makes the system unsymmetric: use umfpack or eigen-lu, not " +
                to_string(options_.solver));
  set_dt(options_.dt);
  K_ = model_.pattern();
  A_ = model_.pattern();
  divergence_limit_ = 10.0 * std::max(1e-3, (model_.rest_positions().colwise().maxCoeff() -
                                              model_.rest_positions().colwise().minCoeff()).norm());
  if (options_.constraints == ConstraintMethod::elimination)
    build_elimination();
  else
    build_paper_rows();
}

void SemiImplicitStepper::build_elimination() {
  const int n = static_cast<int>(model_.num_dofs());
  const int nf = static_cast<int>(fixed_.free_dofs().size()), nc = static_cast<int>(fixed_.size());
  std::vector<Eigen::Triplet<double, int>> tff, tfc;
  for (int b = 0; b < n; ++b)
    for (int k = A_.outerIndexPtr()[b]; k < A_.outerIndexPtr()[b + 1]; ++k) {
      const int a = A_.innerIndexPtr()[k];
      const int fa = fixed_.free_index(static_cast<std::uint32_t>(a));
      if (fa < 0) continue;  // fixed rows leave the system
      const int fb = fixed_.free_index(static_cast<std::uint32_t>(b));
      if (fb >= 0) tff.emplace_back(fa, fb, static_cast<double>(k));
      else tfc.emplace_back(fa, fixed_.fixed_index(static_cast<std::uint32_t>(b)), static_cast<double>(k));
    }
  // The triplet values carry the source slot in A; read them back after compression.
  auto build = [](SparseMatrix& M, int rows, int cols, const auto& t, std::vector<int>& source) {
    M.resize(rows, cols);
    M.setFromTriplets(t.begin(), t.end());
    M.makeCompressed();
    source.resize(static_cast<std::size_t>(M.nonZeros()));
    for (Eigen::Index k = 0; k < M.nonZeros(); ++k) source[static_cast<std::size_t>(k)] = static_cast<int>(M.valuePtr()[k]);
  };
  build(Aff_, nf, nf, tff, ff_source_);
  build(Afc_, nf, std::max(nc, 0), tfc, fc_source_);
  solver_->analyze(Aff_);
}

void SemiImplicitStepper::build_paper_rows() {
  const int n = static_cast<int>(model_.num_dofs());
  for (int b = 0; b < n; ++b)
    for (int k = A_.outerIndexPtr()[b]; k < A_.outerIndexPtr()[b + 1]; ++k) {
      const int a = A_.innerIndexPtr()[k];
      if (a != b && fixed_.is_fixed(static_cast<std::uint32_t>(a))) zeroed_.push_back(k);
    }
  solver_->analyze(A_);
}

void SemiImplicitStepper::set_dt(double dt) {
  if (!(dt > 0)) throw Error("time step dt must be > 0");
  options_.dt = dt;
  lhs_diag_ = mass_ / (dt * dt) + damping_ / (2 * dt);  // eq. 23
  velocity_coef_ = mass_ / dt - damping_ / 2;            // eq. 24
}

FactorStatus SemiImplicitStepper::factorize(const SparseMatrix& A) {
  FactorStatus st = solver_->factorize(A);
  if (st == FactorStatus::not_positive_definite && !fallback_) {
    // Cholesky found the matrix indefinite (large compression makes K indefinite): go on with
    // LU, which pivots, for the rest of the run, and say so in the summary.
    analyses_before_fallback_ = solver_->analyses();
    fallback_ = make_linear_solver(LinearSolverKind::umfpack);
    fallback_->analyze(A);
    fallback_step_ = timings_.steps;
    std::swap(solver_, fallback_);
    st = solver_->factorize(A);
  }
  return st;
}

FactorStatus SemiImplicitStepper::factor_and_solve(const SparseMatrix& A, const Eigen::MatrixXd& b, Eigen::MatrixXd& x,
                                                   bool& solved) {
  auto t0 = Clock::now();
  const FactorStatus status = factorize(A);
  timings_.factorization += seconds_since(t0);
  t0 = Clock::now();
  solved = status == FactorStatus::ok && solver_->solve(b, x);
  timings_.solve += seconds_since(t0);
  return status;
}

int SemiImplicitStepper::symbolic_analyses() const {
  return solver_->analyses() + (fallback_ ? analyses_before_fallback_ : 0);
}

void SemiImplicitStepper::step(State& s, const Points& F) {
  const double dt = options_.dt;
  const double t_next = s.t + dt;
  auto t0 = Clock::now();
  model_.assemble(model_.weights(s.R), K_);
  double* a = A_.valuePtr();
  std::copy(K_.valuePtr(), K_.valuePtr() + K_.nonZeros(), a);
  const std::vector<int>& diag = model_.diagonal_index();
  for (std::size_t i = 0; i < diag.size(); ++i) a[diag[i]] += lhs_diag_[static_cast<Eigen::Index>(i)];
  Points g = F + lhs_diag_.asDiagonal() * s.R + velocity_coef_.asDiagonal() * s.V;  // eq. 24

  Points R_next(s.R.rows(), 3);
  FactorStatus status;
  Eigen::MatrixXd x;
  bool solved = false;
  if (options_.constraints == ConstraintMethod::elimination) {
    for (std::size_t k = 0; k < ff_source_.size(); ++k) Aff_.valuePtr()[k] = a[ff_source_[k]];
    for (std::size_t k = 0; k < fc_source_.size(); ++k) Afc_.valuePtr()[k] = a[fc_source_[k]];
    Eigen::MatrixXd Xc(static_cast<Eigen::Index>(fixed_.size()), 3);
    for (std::size_t i = 0; i < fixed_.size(); ++i) Xc.row(static_cast<Eigen::Index>(i)) = fixed_.points()[i].path.at(t_next);
    const std::vector<int>& free = fixed_.free_dofs();
    Eigen::MatrixXd b(static_cast<Eigen::Index>(free.size()), 3);
    for (std::size_t i = 0; i < free.size(); ++i) b.row(static_cast<Eigen::Index>(i)) = g.row(free[i]);
    if (Xc.rows() > 0) b -= Afc_ * Xc;
    timings_.assembly += seconds_since(t0);
    status = factor_and_solve(Aff_, b, x, solved);
    for (std::size_t i = 0; i < free.size() && solved; ++i) R_next.row(free[i]) = x.row(static_cast<Eigen::Index>(i));
    for (std::size_t i = 0; i < fixed_.size(); ++i) R_next.row(fixed_.points()[i].dof) = Xc.row(static_cast<Eigen::Index>(i));
  } else {
    for (int k : zeroed_) a[k] = 0.0;
    // The paper: f = 0 and V = 0 at a fixed node, so g_i = (m/dt^2 + c/(2dt)) r_i, with r_i
    // where the node's path puts it next.
    for (const FixedPoint& p : fixed_.points()) g.row(p.dof) = lhs_diag_[p.dof] * p.path.at(t_next);
    timings_.assembly += seconds_since(t0);
    status = factor_and_solve(A_, g, x, solved);
    if (solved) R_next = x;
  }
  if (status != FactorStatus::ok)
    throw SolverError("step " + std::to_string(timings_.steps + 1) + " (t = " + std::to_string(t_next) +
                      "): the system matrix is singular for " + to_string(solver_->kind()));
  if (!solved || !R_next.allFinite())
    throw SolverError("step " + std::to_string(timings_.steps + 1) + " (t = " + std::to_string(t_next) +
                      "): the solution is not finite; the run became unstable (try a smaller dt)");
  // Lagged weights make the scheme conditionally stable; a run past its limit grows without
  // bound long before it overflows. Stop it while the numbers still say where it went wrong.
  if ((R_next - s.R).cwiseAbs().maxCoeff() > divergence_limit_)
    throw SolverError("step " + std::to_string(timings_.steps + 1) + " (t = " + std::to_string(t_next) +
                      "): a node moved more than ten times the surface's size in one step: the run diverged "
                      "past the lagged scheme's stability limit (try a smaller dt, a coarser grid, more "
                      "mass, or compression: tension_field)");
  s.V = (R_next - s.R) / dt;  // eq. 25
  s.R = std::move(R_next);
  s.t = t_next;
  ++timings_.steps;
}

}  // namespace malha
