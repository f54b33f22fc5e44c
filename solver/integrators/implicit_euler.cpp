#include "solver/integrators/implicit_euler.hpp"

#include <algorithm>

#include "solver/timing.hpp"

namespace malha {

ImplicitEuler::ImplicitEuler(std::shared_ptr<const Problem> problem, const IntegratorOptions& options)
    : problem_(std::move(problem)), model_(*problem_->elastic), options_(options) {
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

void ImplicitEuler::set_dt(double dt) {
  if (!(dt > 0)) throw Error("time step dt must be > 0");
  options_.dt = dt;
}

double ImplicitEuler::potential(const Points& x, const Points& R, const Points& V, const Points& F,
                                const std::vector<Points>& frozen) const {
  const double dt = options_.dt;
  const Points inertial = x - R - dt * V, moved = x - R;
  return 0.5 / (dt * dt) * problem_->mass.dot(inertial.rowwise().squaredNorm()) +
         0.5 / dt * problem_->damping.dot(moved.rowwise().squaredNorm()) + model_.step_energy(x, frozen) -
         (F.array() * x.array()).sum();
}

void ImplicitEuler::step(State& s, const Points& F) {
  const double dt = options_.dt, t_next = s.t + dt;
  const Eigen::VectorXd& mass = problem_->mass;
  const Eigen::VectorXd& damping = problem_->damping;
  Points x = s.R + dt * s.V;  // predictor
  const Points Xc = problem_->fixed.positions_at(t_next);
  for (std::size_t i = 0; i < dofs_.fixed_dofs().size(); ++i) x.row(dofs_.fixed_dofs()[i]) = Xc.row(static_cast<Eigen::Index>(i));
  const std::vector<int>& free = dofs_.free_dofs();
  const int nf = dofs_.num_free();
  const double tol = 1e-7 * size_;  // 0.1 micrometre on a metre-sized sheet
  const std::vector<int>& diag = model_.diagonal_index();
  const std::vector<Points> frozen = model_.freeze(s.R);  // bending's normals, at the step's start
  bool converged = false;
  Eigen::MatrixXd b(3 * nf, 1), delta;
  for (int iter = 0; iter < 30 && !converged; ++iter) {
    // Assemble: the gradient of the incremental potential and its Hessian at x.
    auto t0 = Clock::now();
    const Points grad = (mass / (dt * dt)).asDiagonal() * (x - s.R - dt * s.V) + (damping / dt).asDiagonal() * (x - s.R) +
                        model_.step_gradient(x, frozen) - F;
    // Reduce: free rows only (the fixed DOFs sit on their paths already).
    for (int f = 0; f < nf; ++f)
      for (int i = 0; i < 3; ++i) b(3 * f + i, 0) = -grad(free[static_cast<std::size_t>(f)], i);
    H_.set_zero();
    for (const int dof : free) H_.add_identity(diag[static_cast<std::size_t>(dof)], mass[dof] / (dt * dt) + damping[dof] / dt);
    model_.add_hessian(x, frozen, H_);
    stats_.assembly += seconds_since(t0);
    // Solve.
    t0 = Clock::now();
    if (solver_->factorize(H_.matrix()) != FactorStatus::ok)
      throw SolverError("step " + std::to_string(stats_.steps + 1) + ": the Newton matrix is not positive definite");
    stats_.factorization += seconds_since(t0);
    t0 = Clock::now();
    if (!solver_->solve(b, delta)) throw SolverError("step " + std::to_string(stats_.steps + 1) + ": Newton solve not finite");
    stats_.solve += seconds_since(t0);
    ++stats_.linear_solves;
    // Scatter, with a backtracking line search on the potential (Armijo).
    t0 = Clock::now();
    Points dx = Points::Zero(x.rows(), 3);
    for (int f = 0; f < nf; ++f)
      for (int i = 0; i < 3; ++i) dx(free[static_cast<std::size_t>(f)], i) = delta(3 * f + i, 0);
    const double phi0 = potential(x, s.R, s.V, F, frozen), slope = -(b.array() * delta.array()).sum();
    double step = 1.0;
    Points trial = x + dx;
    for (int ls = 0; ls < 20 && potential(trial, s.R, s.V, F, frozen) > phi0 + 1e-4 * step * slope; ++ls) {
      step *= 0.5;
      trial = x + step * dx;
    }
    x = std::move(trial);
    stats_.assembly += seconds_since(t0);
    converged = step * dx.cwiseAbs().maxCoeff() < tol;
  }
  if (!converged) ++stats_.unconverged_steps;
  if (!x.allFinite()) throw SolverError("step " + std::to_string(stats_.steps + 1) + ": the solution is not finite");
  s.V = (x - s.R) / dt;
  s.R = std::move(x);
  s.t = t_next;
  ++stats_.steps;
}

}  // namespace malha
