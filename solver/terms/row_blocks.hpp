#pragma once
// The fused evaluation kernel of the terms built on difference operators (solver/DESIGN.md,
// kernels and threads). A term's energy is a sum over quadrature rows q of
// E_q(d_1, ..., d_Ops), d_k = (D_k r)_q the row's k-th operator applied to the positions (a
// 3-vector), and its gradient is sum_q sum_k D_k^T dE_q/dd_k. RowBlocks evaluates both in one
// pass over compact per-element data: consecutive rows that share their DOFs (a grid cell's
// four corners, a polygon's triangles) form a block; per block it gathers the DOFs' positions
// once, runs every row, and adds the block's forces to its DOFs.
//
// On several threads the blocks run in parallel and write their forces to a buffer, which a
// second pass adds per DOF in block order: the additions on each DOF are then the same, in the
// same order, as one thread's, and energies are summed over fixed chunks of blocks in chunk
// order whatever the thread count, so results are bit-identical for 1, 2 or N threads.
#include <array>
#include <cstdint>
#include <vector>

#include "malha/solver/types.hpp"

namespace malha {

template <int Ops>
class RowBlocks {
 public:
  /// Blocks this many blocks to a chunk: the unit of parallel work and of the energy's sum.
  static constexpr std::size_t kChunk = 128;
  /// Fewer chunks than this run on one thread (a 32^2 grid's cells are 8 chunks).
  static constexpr std::size_t kMinParallelChunks = 8;

  RowBlocks() = default;
  /// `ops`: Ops operators of equal shape (rows x DOFs). Consecutive rows join one block while
  /// their DOFs together number at most `max_dofs` (a wider row is a block of its own).
  RowBlocks(const std::array<const RowSparseMatrix*, Ops>& ops, int max_dofs);

  std::size_t num_blocks() const { return block_row_.empty() ? 0 : block_row_.size() - 1; }
  std::size_t num_rows() const { return block_row_.empty() ? 0 : block_row_.back(); }
  /// Bytes of per-element data one evaluation reads (the bench's traffic estimate).
  std::size_t bytes() const;
  /// Floating-point operations of one evaluation with gradient, `row_flops` being what the
  /// term's row function does: a multiply and an add per entry and component, gathering the
  /// differences and scattering the forces.
  double flops(double row_flops) const { return 12.0 * static_cast<double>(entries_.size()) + row_flops * static_cast<double>(num_rows()); }

  /// sum_q fn(q, d, f): fn gets the row's d[k][0..2] = (D_k R)_q and returns E_q; with G, it
  /// also writes f[k][0..2] = dE_q/dd_k and sign * sum_q sum_k D_k^T f_k is added to G
  /// (rows x 3, as R). Not re-entrant: one evaluation of one RowBlocks at a time (it keeps
  /// the threaded path's buffer, so a step allocates nothing).
  template <class RowFn>
  double evaluate(const Points& R, Points* G, double sign, RowFn&& fn) const;

 private:
  template <bool Gradient, class RowFn>
  double block(std::size_t b, const double* x, Eigen::Index n, double* out, Eigen::Index out_stride, double sign,
               RowFn& fn) const;

  std::vector<std::uint32_t> block_row_;    // first row of each block, then the row count
  std::vector<std::uint32_t> block_dof_;    // each block's first entry in dofs_
  std::vector<std::uint32_t> dofs_;         // the global DOF of every block-local DOF
  struct Entry {
    double coef;
    std::uint32_t local;  // the block-local DOF
  };
  // Row q's entries of operator o: [entry_start_[q Ops + o], entry_start_[q Ops + o + 1]).
  std::vector<std::uint32_t> entry_start_;
  std::vector<Entry> entries_;
  std::vector<std::uint32_t> slot_start_;   // per global DOF: its positions in dofs_, in order
  std::vector<std::uint32_t> slots_;
  mutable std::vector<double> buffer_;      // block forces on the threaded path
};

}  // namespace malha
