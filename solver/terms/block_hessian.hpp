#pragma once
// The 3N x 3N Hessian over the free DOFs, on a pattern fixed at set-up: every entry (a, b) of
// the elastic model's scalar pattern between two free DOFs becomes a 3 x 3 block. Terms add
// their blocks by the scalar entry's slot, so they never see the free/fixed numbering; blocks
// that touch a fixed DOF are dropped (the fixed unknowns are eliminated).
#include <vector>

#include "malha/solver/types.hpp"

namespace malha {

class BlockHessian {
 public:
  BlockHessian() = default;
  /// `free_index[d]` is DOF d's index among the free DOFs, or -1 when d is fixed.
  BlockHessian(const SparseMatrix& pattern, const std::vector<int>& free_index, int num_free);

  /// The reduced matrix (3 num_free square), values as added since the last set_zero().
  const SparseMatrix& matrix() const { return H_; }
  void set_zero();
  /// Whether scalar pattern slot k joins two free DOFs.
  bool active(int k) const { return block_[9 * static_cast<std::size_t>(k)] >= 0; }
  /// Adds b to the block of scalar pattern slot k (nothing when it touches a fixed DOF).
  void add(int k, const Eigen::Matrix3d& b);
  /// Adds v times the 3 x 3 identity to the block of slot k.
  void add_identity(int k, double v);

 private:
  SparseMatrix H_;
  std::vector<int> block_;  // 9 value slots of H_ per scalar pattern slot (or -1)
};

}  // namespace malha
