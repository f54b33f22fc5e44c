#pragma once
// An implicit step (backward Euler or BDF2, IncrementalPotential) minimized by L-BFGS whose
// initial Hessian is a constant matrix factored once per step length (Liu, Bouaziz and Kavan,
// "Quasi-Newton Methods for Real-Time Simulation of Hyperelastic Materials", 2017):
//   H0 = M/h^2 + C/h + S,   S = the elastic terms' rest stiffness (ElasticTerm::add_rest_stiffness),
// one scalar N x N matrix for x, y and z alike, so each iteration costs a gradient, an energy
// or two for the line search and one back-substitution with three right-hand sides, never a
// factorization. It takes every term with an energy, like ImplicitNewton; being implicit it
// has no stability limit in dt.
#include <deque>
#include <memory>

#include "solver/integrators/dof_map.hpp"
#include "solver/integrators/incremental_potential.hpp"
#include "solver/integrators/integrator.hpp"

namespace malha {

class QuasiNewton final : public Integrator {
 public:
  /// Throws Error as ImplicitNewton does.
  QuasiNewton(std::shared_ptr<const Problem> problem, const IntegratorOptions& options);

  void step(State& s, const Points& F) override;
  void set_dt(double dt) override;
  IntegratorHistory history() const override { return history_.save(); }
  void restore_history(const IntegratorHistory& h) override {
    history_.restore(h, static_cast<Eigen::Index>(model_.num_dofs()));
  }

  /// Curvature pairs L-BFGS keeps.
  static constexpr int memory = 8;
  static constexpr int most_iterations = 200;

 private:
  /// The factorization of H0 for step length h (made on first use; the last few are kept,
  /// as contact substeps and BDF2's first step alternate h).
  LinearSolver& initial_hessian(double h);
  /// H^-1 g by the two-loop recursion over the stored pairs, H0 in the middle.
  Eigen::MatrixXd apply_inverse(const Eigen::MatrixXd& g, LinearSolver& H0) const;

  std::shared_ptr<const Problem> problem_;
  const ElasticModel& model_;
  IntegratorOptions options_;
  DofMap dofs_;
  double size_ = 1;
  SparseMatrix S_;  // rest stiffness on the full pattern
  EliminatedSystem reduced_;
  std::deque<std::pair<double, std::unique_ptr<LinearSolver>>> factors_;
  // L-BFGS pairs (s_k, y_k) over the free rows, newest last, and 1 / (s_k . y_k).
  std::deque<Eigen::MatrixXd> s_, y_;
  std::deque<double> rho_;
  StepHistory history_;
};

}  // namespace malha
