#pragma once
// The fused evaluation kernel of the terms built on difference operators in general (meshes;
// grids have their own, solver/terms/grid_kernels.hpp). A term's energy is a sum over
// quadrature rows q of E_q(d_1, ..., d_Ops), d_k = (D_k r)_q the row's k-th operator applied to
// the positions (a 3-vector), and its gradient is sum_q sum_k D_k^T dE_q/dd_k. RowBlocks
// evaluates both in one pass over compact per-element data: consecutive rows that share their
// DOFs (a polygon's triangles) form a block; per block it gathers the DOFs' positions once,
// runs every row, and adds the block's forces to its DOFs (BlockScatter, which also makes the
// result independent of the thread count).
#include <array>
#include <cstdint>
#include <vector>

#include "malha/solver/terms/block_scatter.hpp"
#include "malha/solver/types.hpp"

namespace malha {

template <int Ops>
class RowBlocks {
 public:
  RowBlocks() = default;
  /// `ops`: Ops operators of equal shape (rows x DOFs). Consecutive rows join one block while
  /// their DOFs together number at most `max_dofs` (a wider row is a block of its own).
  RowBlocks(const std::array<const RowSparseMatrix*, Ops>& ops, int max_dofs);

  std::size_t num_blocks() const { return scatter_.num_blocks(); }
  std::size_t num_rows() const { return block_row_.empty() ? 0 : block_row_.back(); }
  /// Bytes of per-element data one evaluation reads (the bench's traffic estimate).
  std::size_t bytes() const;
  /// Floating-point operations of one evaluation with gradient, `row_flops` being what the
  /// term's row function does: a multiply and an add per entry and component, gathering the
  /// differences and scattering the forces.
  double flops(double row_flops) const { return 12.0 * static_cast<double>(entries_.size()) + row_flops * static_cast<double>(num_rows()); }

  /// sum_q fn(q, d, f): fn gets the row's d[k][0..2] = (D_k R)_q and returns E_q; with G, it
  /// also writes f[k][0..2] = dE_q/dd_k and sign * sum_q sum_k D_k^T f_k is added to G
  /// (rows x 3, as R). One evaluation at a time per thread (BlockScatter::evaluate).
  template <class RowFn>
  double evaluate(const Points& R, Points* G, double sign, RowFn&& fn) const;

 private:
  BlockScatter scatter_;
  std::vector<std::uint32_t> block_row_;  // first row of each block, then the row count
  struct Entry {
    double coef;
    std::uint32_t local;  // the block-local DOF
  };
  // Row q's entries of operator o: [entry_start_[q Ops + o], entry_start_[q Ops + o + 1]).
  std::vector<std::uint32_t> entry_start_;
  std::vector<Entry> entries_;
};

}  // namespace malha
