#pragma once
// The gather-evaluate-scatter loop that every fused kernel runs (solver/DESIGN.md, kernels and
// threads). A term's energy is a sum over blocks of small groups of DOFs (a grid cell's four
// corners, a node and its neighbours, a polygon's corners); per block the loop gathers the
// block's positions once into a local array, lets the term's block function compute the
// block's energy and forces on those local DOFs, and adds the forces to the global gradient.
//
// On several threads the blocks run in parallel and write their forces to a buffer, which a
// second pass adds per DOF in block order: the additions on each DOF are then the same, in the
// same order, as one thread's, and energies are summed over fixed chunks of blocks in chunk
// order whatever the thread count, so results are bit-identical for 1, 2 or N threads.
#include <cstdint>
#include <vector>

#include "malha/solver/types.hpp"

namespace malha {

/// The scratch array (malha::scratch) of BlockScatter's threaded path.
constexpr int kBlockScatterScratch = 3;

class BlockScatter {
 public:
  /// Blocks this many blocks to a chunk: the unit of parallel work and of the energy's sum.
  static constexpr std::size_t kChunk = 128;
  /// Fewer chunks than this run on one thread (a 32^2 grid's cells are 8 chunks).
  static constexpr std::size_t kMinParallelChunks = 8;
  /// Blocks up to this many DOFs gather onto the stack; wider ones (a wide polygon) allocate.
  static constexpr std::uint32_t kStackDofs = 32;

  BlockScatter() = default;
  /// Block b's DOFs are dofs[start[b]] .. dofs[start[b + 1] - 1] (a DOF may appear twice in one
  /// block: its two local copies then get their own forces, both added); DOFs < num_dofs.
  BlockScatter(std::vector<std::uint32_t> start, std::vector<std::uint32_t> dofs, std::size_t num_dofs);

  std::size_t num_blocks() const { return start_.empty() ? 0 : start_.size() - 1; }
  /// Bytes of the DOF lists one evaluation reads.
  std::size_t bytes() const { return sizeof(std::uint32_t) * (start_.size() + dofs_.size()); }

  /// sum_b fn(b, x, f, grad): x[3 a + j] is component j of the block's a-th DOF in R; with G,
  /// grad is std::true_type, f (zeroed, as x) takes dE_b/dx and sign * f is added to G (rows x
  /// 3, as R); without, grad is std::false_type and f is null. The threaded path's buffer is
  /// the calling thread's scratch array kBlockScatterScratch (malha::scratch): one evaluation
  /// at a time per thread, none allocating after the first.
  template <class BlockFn>
  double evaluate(const Points& R, Points* G, double sign, BlockFn&& fn) const;

 private:
  template <bool Gradient, class BlockFn>
  double block(std::size_t b, const double* x, Eigen::Index n, double* out, Eigen::Index out_stride, double sign,
               BlockFn& fn) const;

  std::vector<std::uint32_t> start_;       // each block's first slot in dofs_, then the slot count
  std::vector<std::uint32_t> dofs_;        // the global DOF of every slot
  std::vector<std::uint32_t> slot_start_;  // per global DOF: its slots, in order
  std::vector<std::uint32_t> slots_;
};

}  // namespace malha
