#include "solver/implicit_stepper.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <chrono>

namespace malha {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
using Mat6 = Eigen::Matrix<double, 6, 6>;
}  // namespace

ImplicitEulerStepper::ImplicitEulerStepper(const ElasticModel& model, Eigen::VectorXd mass, Eigen::VectorXd damping,
                                           FixedPoints fixed, StepperOptions options)
    : model_(model), mass_(std::move(mass)), damping_(std::move(damping)), fixed_(std::move(fixed)), options_(options) {
  const int n = static_cast<int>(model_.num_dofs());
  check_integrator_inputs(model_, mass_, damping_, fixed_, options_.dt);
  if (model_.has_bending() && !model_.material().constant_beta)
    throw Error("the implicit integrator takes bending only as a constant beta: xi-based bending has no potential");
  if (model_.material().tension_field) throw Error("tension_field belongs to the paper's integrator");
  if (options_.constraints != ConstraintMethod::elimination) throw Error("the implicit integrator holds fixed points by elimination");
  const Points& rest = model_.rest_positions();
  size_ = std::max(1e-3, (rest.colwise().maxCoeff() - rest.colwise().minCoeff()).norm());

  // The reduced pattern: every scalar entry (a, b) of K between free DOFs becomes a 3x3 block.
  const SparseMatrix& P = model_.pattern();
  auto for_free_pairs = [&](auto&& fn) {  // fn(pattern index, free a, free b)
    for (int b = 0; b < n; ++b)
      for (int k = P.outerIndexPtr()[b]; k < P.outerIndexPtr()[b + 1]; ++k) {
        const int fa = fixed_.free_index(static_cast<std::uint32_t>(P.innerIndexPtr()[k]));
        const int fb = fixed_.free_index(static_cast<std::uint32_t>(b));
        if (fa >= 0 && fb >= 0) fn(k, fa, fb);
      }
  };
  std::vector<Eigen::Triplet<double, int>> trip;
  for_free_pairs([&](int, int fa, int fb) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) trip.emplace_back(3 * fa + i, 3 * fb + j, 0.0);
  });
  const int nf = 3 * static_cast<int>(fixed_.free_dofs().size());
  H_.resize(nf, nf);
  H_.setFromTriplets(trip.begin(), trip.end());
  H_.makeCompressed();
  auto slot = [&](int r, int c) {
    const int* begin = H_.innerIndexPtr() + H_.outerIndexPtr()[c];
    const int* end = H_.innerIndexPtr() + H_.outerIndexPtr()[c + 1];
    return static_cast<int>(std::lower_bound(begin, end, r) - H_.innerIndexPtr());
  };
  block_.assign(static_cast<std::size_t>(P.nonZeros()) * 9, -1);
  for_free_pairs([&](int k, int fa, int fb) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) block_[static_cast<std::size_t>(9 * k + 3 * i + j)] = slot(3 * fa + i, 3 * fb + j);
  });
  // Constant-beta bending is linear: its block-diagonal part of H never changes.
  constant_values_.assign(static_cast<std::size_t>(H_.nonZeros()), 0.0);
  if (model_.has_bending()) {
    ElasticWeights w;
    w.alpha = Eigen::MatrixX3d::Zero(static_cast<Eigen::Index>(model_.operators().num_rows()), 3);
    w.beta = Eigen::MatrixX3d::Constant(w.alpha.rows(), 3, *model_.material().constant_beta);
    SparseMatrix Kb = P;
    model_.assemble(w, Kb);
    for (int k = 0; k < Kb.nonZeros(); ++k)
      for (int i = 0; i < 3; ++i) {
        const int s = block_[static_cast<std::size_t>(9 * k + 4 * i)];
        if (s >= 0) constant_values_[static_cast<std::size_t>(s)] += Kb.valuePtr()[k];
      }
  }
  // Per quadrature row: the DOFs its two differences touch and the pattern entries between them.
  const DifferenceOperators& ops = model_.operators();
  auto pattern_index = [&](int a, int b) {
    const int* begin = P.innerIndexPtr() + P.outerIndexPtr()[b];
    const int* end = P.innerIndexPtr() + P.outerIndexPtr()[b + 1];
    return static_cast<int>(std::lower_bound(begin, end, a) - P.innerIndexPtr());
  };
  row_start_.push_back(0);
  pair_start_.push_back(0);
  for (int q = 0; q < static_cast<int>(ops.num_rows()); ++q) {
    std::vector<std::pair<int, std::array<double, 2>>> local;
    for (int d = 0; d < 2; ++d)
      for (RowSparseMatrix::InnerIterator it(ops.D[d], q); it; ++it) {
        auto f = std::find_if(local.begin(), local.end(), [&](const auto& e) { return e.first == it.col(); });
        if (f == local.end()) {
          local.push_back({static_cast<int>(it.col()), {0.0, 0.0}});
          f = local.end() - 1;
        }
        f->second[static_cast<std::size_t>(d)] += it.value();
      }
    for (const auto& [dof, c] : local) {
      row_dofs_.push_back(dof);
      row_coef_.push_back(c[0]);
      row_coef_.push_back(c[1]);
    }
    for (const auto& [a, ca] : local)
      for (const auto& [b, cb] : local) row_pairs_.push_back(pattern_index(a, b));
    row_start_.push_back(static_cast<int>(row_dofs_.size()));
    pair_start_.push_back(static_cast<int>(row_pairs_.size()));
  }
  solver_ = make_linear_solver(options_.solver);
  solver_->analyze(H_);
}

void ImplicitEulerStepper::set_dt(double dt) {
  if (!(dt > 0)) throw Error("time step dt must be > 0");
  options_.dt = dt;
}

double ImplicitEulerStepper::potential(const Points& x, const Points& R, const Points& V, const Points& F) const {
  const double dt = options_.dt;
  const Points inertial = x - R - dt * V, moved = x - R;
  return 0.5 / (dt * dt) * mass_.dot(inertial.rowwise().squaredNorm()) +
         0.5 / dt * damping_.dot(moved.rowwise().squaredNorm()) + model_.stretch_energy(x) +
         model_.bending_energy(x) - (F.array() * x.array()).sum();
}

void ImplicitEulerStepper::assemble_hessian(const Points& x) {
  const DifferenceOperators& ops = model_.operators();
  const Material& mat = model_.material();
  const Eigen::MatrixX3d d1 = ops.D[0] * x, d2 = ops.D[1] * x;
  const Eigen::MatrixX3d& G0 = model_.rest_metric();
  double* h = H_.valuePtr();
  std::copy(constant_values_.begin(), constant_values_.end(), h);
  const double dt = options_.dt;
  for (const int dof : fixed_.free_dofs()) {
    const double d = mass_[dof] / (dt * dt) + damping_[dof] / dt;
    const int k = model_.diagonal_index()[static_cast<std::size_t>(dof)];
    for (int i = 0; i < 3; ++i) h[block_[static_cast<std::size_t>(9 * k + 4 * i)]] += d;
  }
  for (int q = 0; q < static_cast<int>(ops.num_rows()); ++q) {
    const Eigen::Vector3d g[2] = {d1.row(q).transpose(), d2.row(q).transpose()};
    const double eta[2][2] = {{mat.eta(q, 0), mat.eta(q, 1)}, {mat.eta(q, 1), mat.eta(q, 2)}};
    double alpha[2][2];
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) alpha[i][j] = eta[i][j] * (g[i].dot(g[j]) - G0(q, i + j));
    // d^2 E / dg_k dg_l = w [alpha_kl I + delta_kl sum_j eta_kj g_j g_j^T + eta_kl g_l g_k^T]
    Mat6 Hq = Mat6::Zero();
    for (int k = 0; k < 2; ++k)
      for (int l = 0; l < 2; ++l) {
        Eigen::Matrix3d b = alpha[k][l] * Eigen::Matrix3d::Identity() + eta[k][l] * g[l] * g[k].transpose();
        if (k == l)
          for (int j = 0; j < 2; ++j) b += eta[k][j] * g[j] * g[j].transpose();
        Hq.block<3, 3>(3 * k, 3 * l) = b;
      }
    Hq *= ops.weight[q];
    // With equal eta the non-alpha part is positive semi-definite, so a positive
    // semi-definite alpha needs no projection; otherwise clamp negative eigenvalues.
    const bool isotropic = eta[0][0] == eta[0][1] && eta[0][1] == eta[1][1];
    const bool alpha_psd = alpha[0][0] >= 0 && alpha[1][1] >= 0 && alpha[0][0] * alpha[1][1] >= alpha[0][1] * alpha[0][1];
    if (!(isotropic && alpha_psd)) {
      Eigen::SelfAdjointEigenSolver<Mat6> es(Hq);
      const Eigen::Matrix<double, 6, 1> lam = es.eigenvalues().cwiseMax(0.0);
      Hq = es.eigenvectors() * lam.asDiagonal() * es.eigenvectors().transpose();
    }
    const int m = row_start_[static_cast<std::size_t>(q) + 1] - row_start_[static_cast<std::size_t>(q)];
    const int* dofs = row_dofs_.data() + row_start_[static_cast<std::size_t>(q)];
    const double* c = row_coef_.data() + 2 * row_start_[static_cast<std::size_t>(q)];
    const int* pairs = row_pairs_.data() + pair_start_[static_cast<std::size_t>(q)];
    for (int a = 0; a < m; ++a) {
      if (fixed_.free_index(static_cast<std::uint32_t>(dofs[a])) < 0) continue;
      for (int b = 0; b < m; ++b) {
        if (fixed_.free_index(static_cast<std::uint32_t>(dofs[b])) < 0) continue;
        // 3x3 block: sum_{k,l} c_a^k c_b^l Hq_{kl}
        Eigen::Matrix3d blk = Eigen::Matrix3d::Zero();
        for (int k = 0; k < 2; ++k)
          for (int l = 0; l < 2; ++l) blk += c[2 * a + k] * c[2 * b + l] * Hq.block<3, 3>(3 * k, 3 * l);
        const int* slots = block_.data() + 9 * pairs[a * m + b];
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) h[slots[3 * i + j]] += blk(i, j);
      }
    }
  }
}

void ImplicitEulerStepper::step(State& s, const Points& F) {
  const double dt = options_.dt, t_next = s.t + dt;
  Points x = s.R + dt * s.V;  // predictor
  for (const FixedPoint& p : fixed_.points()) x.row(p.dof) = p.path.at(t_next);
  const std::vector<int>& free = fixed_.free_dofs();
  const int nf = static_cast<int>(free.size());
  const double tol = 1e-7 * size_;  // 0.1 micrometre on a metre-sized sheet
  bool converged = false;
  Eigen::MatrixXd b(3 * nf, 1), delta;
  for (int iter = 0; iter < 30 && !converged; ++iter) {
    auto t0 = Clock::now();
    // Gradient of the incremental potential at x (free DOFs).
    const Points grad = (mass_ / (dt * dt)).asDiagonal() * (x - s.R - dt * s.V) +
                        (damping_ / dt).asDiagonal() * (x - s.R) + model_.elastic_force(x) - F;
    for (int f = 0; f < nf; ++f)
      for (int i = 0; i < 3; ++i) b(3 * f + i, 0) = -grad(free[static_cast<std::size_t>(f)], i);
    assemble_hessian(x);
    timings_.assembly += since(t0);
    t0 = Clock::now();
    if (solver_->factorize(H_) != FactorStatus::ok)
      throw SolverError("step " + std::to_string(timings_.steps + 1) + ": the Newton matrix is not positive definite");
    timings_.factorization += since(t0);
    t0 = Clock::now();
    if (!solver_->solve(b, delta)) throw SolverError("step " + std::to_string(timings_.steps + 1) + ": Newton solve not finite");
    timings_.solve += since(t0);
    ++newton_iterations_;
    // Backtracking line search on the potential (Armijo).
    t0 = Clock::now();
    Points dx = Points::Zero(x.rows(), 3);
    for (int f = 0; f < nf; ++f)
      for (int i = 0; i < 3; ++i) dx(free[static_cast<std::size_t>(f)], i) = delta(3 * f + i, 0);
    const double phi0 = potential(x, s.R, s.V, F), slope = -(b.array() * delta.array()).sum();
    double step = 1.0;
    Points trial = x + dx;
    for (int ls = 0; ls < 20 && potential(trial, s.R, s.V, F) > phi0 + 1e-4 * step * slope; ++ls) {
      step *= 0.5;
      trial = x + step * dx;
    }
    x = std::move(trial);
    timings_.assembly += since(t0);
    converged = step * dx.cwiseAbs().maxCoeff() < tol;
  }
  if (!converged) ++unconverged_steps_;
  if (!x.allFinite()) throw SolverError("step " + std::to_string(timings_.steps + 1) + ": the solution is not finite");
  s.V = (x - s.R) / dt;
  s.R = std::move(x);
  s.t = t_next;
  ++timings_.steps;
}

}  // namespace malha
