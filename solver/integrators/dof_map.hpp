#pragma once
// The free/fixed split of the DOFs that every integrator shares (libigl's
// min_quad_with_fixed, PolyFEM's full-to-reduced map): fixed unknowns never enter a
// factorization. Precompute once from the pattern, then per solve: reduce the values, build
// the right-hand side from the fixed DOFs' known positions, solve, scatter back.
#include <vector>

#include "malha/solver/integrators/fixed_points.hpp"

namespace malha {

class DofMap {
 public:
  DofMap() = default;
  /// Throws Error when every DOF is fixed.
  explicit DofMap(const FixedPoints& fixed);

  std::size_t num_dofs() const { return free_index_.size(); }
  int num_free() const { return static_cast<int>(free_dofs_.size()); }
  /// The DOFs that are not fixed, in increasing order: the unknowns an elimination keeps.
  const std::vector<int>& free_dofs() const { return free_dofs_; }
  /// Each DOF's index among the free ones, or -1 when fixed.
  const std::vector<int>& free_index() const { return free_index_; }
  int free_index(std::uint32_t dof) const { return free_index_[dof]; }
  /// Index of each DOF among the fixed points (FixedPoints order), or -1 when free.
  int fixed_index(std::uint32_t dof) const { return fixed_index_[dof]; }
  const std::vector<std::uint32_t>& fixed_dofs() const { return fixed_dofs_; }

  /// The free rows of a per-DOF matrix (num_free x cols).
  Eigen::MatrixXd free_rows(const Points& full) const;
  /// The same into `out`, whose storage is reused when it has the size already.
  void free_rows(const Points& full, Eigen::MatrixXd& out) const;
  /// Free unknowns (one row per free DOF) and fixed positions (one row per fixed point) back
  /// into one per-DOF matrix.
  void scatter(const Eigen::MatrixXd& free, const Points& fixed, Points& full) const;

 private:
  std::vector<int> free_dofs_, free_index_, fixed_index_;
  std::vector<std::uint32_t> fixed_dofs_;
};

/// A scalar system A x = g on a fixed pattern with the fixed unknowns eliminated:
///   A_ff x_f = g_f - A_fc x_c.
/// A_ff stays symmetric when A is, so Cholesky applies; fixed unknowns move by exactly 0.
class EliminatedSystem {
 public:
  EliminatedSystem() = default;
  EliminatedSystem(const SparseMatrix& pattern, const DofMap& dofs);
  /// Refills A_ff and A_fc from the values of a matrix on the pattern.
  void reduce(const double* values);
  /// A_ff, on a pattern that never changes (analyse it once).
  const SparseMatrix& matrix() const { return Aff_; }
  /// g_f - A_fc X_c, with X_c the fixed positions (one row per fixed point).
  Eigen::MatrixXd rhs(const Points& g, const Points& Xc) const;

 private:
  std::vector<int> free_dofs_;
  SparseMatrix Aff_, Afc_;
  std::vector<int> ff_source_, fc_source_;
};

}  // namespace malha
