#pragma once
// An implicit step (backward Euler or BDF2, IncrementalPotential) minimized by L-BFGS whose
// initial Hessian is a factored matrix, reused over many iterations and steps, so that each
// iteration costs a gradient, an energy or two for the line search and one back-substitution,
// rarely a factorization. Two initial Hessians (IntegratorOptions::initial_hessian):
//  - rest (default): a constant scalar matrix factored once per step length (Liu, Bouaziz and
//    Kavan, "Quasi-Newton Methods for Real-Time Simulation of Hyperelastic Materials", 2017),
//    H0 = M/h^2 + C/h + S, S the terms' rest stiffness (ElasticTerm::add_rest_stiffness), one
//    N x N matrix for x, y and z alike: a third of the unknowns and never refactored, but as
//    stiff across a sheet as along it, so the pairs must find the soft normal direction;
//  - newton: the potential's own (projected) Hessian, M/h^2 + C/h + grad^2 E, over
//    the free DOFs as 3 x 3 blocks, factored at some step's start and kept while it serves:
//    refreshed at the next step's start once a step needs more than refresh_after iterations.
//    Newton on a stale factor: where the surface has turned since, the pairs correct it.
//    On the 64^2 stiff sheet it takes 2.9 iterations a step where rest takes 7.4, but its
//    back-substitution costs 4x the scalar one's and it refreshes every ~4 steps: 2.4x the
//    wall time (bench_kernels' SceneStep rows have both).
// It takes every term with an energy, like ImplicitNewton; being implicit it has no stability
// limit in dt.
#include <deque>
#include <memory>

#include "malha/solver/integrators/dof_map.hpp"
#include "malha/solver/integrators/incremental_potential.hpp"
#include "malha/solver/integrators/integrator.hpp"
#include "malha/solver/integrators/lbfgs_pairs.hpp"

namespace malha {

class QuasiNewton final : public Integrator {
 public:
  /// Throws Error as ImplicitNewton does.
  QuasiNewton(std::shared_ptr<const Problem> problem, const IntegratorOptions& options);

  void step(State& s, const Points& F) override;
  void set_dt(double dt) override;
  IntegratorHistory history() const override;
  void restore_history(const IntegratorHistory& h) override;

  /// Curvature pairs L-BFGS keeps.
  static constexpr int memory = 8;
  static constexpr int most_iterations = 200;
  /// A step that needs more iterations than this refreshes the Newton initial Hessian.
  static constexpr int refresh_after = 3;

 private:
  /// The factorization of H0 for step length h (made on first use; the last few are kept,
  /// as contact substeps and BDF2's first step alternate h).
  LinearSolver& initial_hessian(double h);
  /// d_ = -H^-1 g_ by the two-loop recursion over the stored pairs, H0 (or the Newton factor
  /// in use, when null) in the middle.
  void direction(LinearSolver* H0);
  // A Newton initial Hessian for one step length h: where it was factored, and whether the
  // next step of that length refreshes it. The last few lengths keep theirs (contact
  // substeps and BDF2's first step alternate h), as the rest matrices are kept.
  struct NewtonFactor {
    double h = 0;
    std::unique_ptr<LinearSolver> solver;
    Points frozen_at, at;
    bool refresh_due = true;
  };
  /// The Newton factor of step length h, made (analysed, not factored) on first use.
  NewtonFactor& newton_factor(double h);
  /// H0^-1 q for the Newton initial Hessian in use (q: free rows x 3).
  bool solve_newton(const Eigen::MatrixXd& q, Eigen::MatrixXd& r) const;
  /// Factors M/h^2 + C/h + grad^2 E(x) into `f`, what the terms freeze taken at `frozen_at`.
  void factor_newton(NewtonFactor& f, const Points& frozen_at, const Points& x);

  std::shared_ptr<const Problem> problem_;
  const ElasticModel& model_;
  IntegratorOptions options_;
  DofMap dofs_;
  double size_ = 1;
  SparseMatrix S_;  // rest stiffness on the full pattern
  EliminatedSystem reduced_;
  std::deque<std::pair<double, std::unique_ptr<LinearSolver>>> factors_;
  LbfgsPairs pairs_{memory};  // cleared at each step's start
  // The iteration's vectors, kept so that their storage is allocated once: gradients and the
  // direction over the free rows (free x 3), the recursion's input, the full gradient, a trial.
  Eigen::MatrixXd g_, g_new_, d_, q_;
  Points full_gradient_, trial_;
  StepHistory history_;
  // The Newton initial Hessian: where it was factored, and whether the next step refreshes it.
  bool newton_ = false;
  BlockHessian H_;
  std::deque<NewtonFactor> newton_factors_;  // least recently used first
  NewtonFactor* newton_in_use_ = nullptr;
  mutable Eigen::MatrixXd flat_q_, flat_r_;
};

}  // namespace malha
