#pragma once
// BlockScatter's evaluation, for the kernels' .cpp files that instantiate it (kept out of
// block_scatter.hpp so that a change to the loop rebuilds only them).
#include <algorithm>
#include <type_traits>

#include "malha/solver/parallel.hpp"
#include "malha/solver/terms/block_scatter.hpp"

namespace malha {

template <bool Gradient, class BlockFn>
double BlockScatter::block(std::size_t b, const double* x, Eigen::Index n, double* out, Eigen::Index out_stride,
                           double sign, BlockFn& fn) const {
  const std::uint32_t first = start_[b], k = start_[b + 1] - first;
  double stack_x[3 * kStackDofs], stack_f[3 * kStackDofs];
  std::vector<double> heap;  // a block wider than kStackDofs DOFs (one wide polygon row) only
  double* xl = stack_x;
  double* fl = stack_f;
  if (k > kStackDofs) {
    heap.resize(6 * static_cast<std::size_t>(k));
    xl = heap.data();
    fl = heap.data() + 3 * k;
  }
  for (std::uint32_t a = 0; a < k; ++a) {
    const Eigen::Index c = dofs_[first + a];
    xl[3 * a] = x[c];
    xl[3 * a + 1] = x[c + n];
    xl[3 * a + 2] = x[c + 2 * n];
  }
  if (!Gradient) return fn(b, static_cast<const double*>(xl), static_cast<double*>(nullptr), std::false_type{});
  std::fill(fl, fl + 3 * k, 0.0);
  const double energy = fn(b, static_cast<const double*>(xl), fl, std::true_type{});
  // out: the global G (stride n, at each DOF) or this block's part of the buffer (stride 0,
  // consecutive), the same sums either way.
  if (out_stride) {
    for (std::uint32_t a = 0; a < k; ++a) {
      double* o = out + dofs_[first + a];
      o[0] += sign * fl[3 * a];
      o[out_stride] += sign * fl[3 * a + 1];
      o[2 * out_stride] += sign * fl[3 * a + 2];
    }
  } else {
    // Written, not added: the buffer then holds exactly what one thread would add.
    for (std::uint32_t a = 0; a < k; ++a)
      for (int j = 0; j < 3; ++j) out[3 * (first + a) + j] = sign * fl[3 * a + j];
  }
  return energy;
}

template <class BlockFn>
double BlockScatter::evaluate(const Points& R, Points* G, double sign, BlockFn&& fn) const {
  const std::size_t blocks = num_blocks(), chunks = (blocks + kChunk - 1) / kChunk;
  const Eigen::Index n = R.rows();
  const double* x = R.data();
  // Fixed chunks, summed in order: the energy does not depend on the thread count.
  double small[64];
  std::vector<double> large(chunks > 64 ? chunks : 0);
  double* chunk_energy = chunks > 64 ? large.data() : small;
  const int team = threads();
  const bool threaded = team > 1 && chunks >= kMinParallelChunks;
  // The threaded path's buffer: the calling thread's, so concurrent simulations never share it.
  double* buffer = G && threaded ? scratch(kBlockScatterScratch, 3 * dofs_.size()) : nullptr;
  const auto count = static_cast<long>(chunks);
#ifdef _OPENMP
#pragma omp parallel for schedule(static) num_threads(team) if (threaded)
#endif
  for (long c = 0; c < count; ++c) {
    const std::size_t b0 = static_cast<std::size_t>(c) * kChunk, b1 = std::min(blocks, b0 + kChunk);
    double e = 0;
    for (std::size_t b = b0; b < b1; ++b) {
      if (!G)
        e += block<false>(b, x, n, nullptr, 0, sign, fn);
      else if (threaded)
        e += block<true>(b, x, n, buffer, 0, sign, fn);
      else
        e += block<true>(b, x, n, G->data(), n, sign, fn);
    }
    chunk_energy[c] = e;
  }
  if (G && threaded) {
    // Each DOF's block forces added in block order, as one thread adds them.
    double* g = G->data();
    const auto dofs = static_cast<long>(slot_start_.size()) - 1;
#ifdef _OPENMP
#pragma omp parallel for schedule(static) num_threads(team)
#endif
    for (long d = 0; d < dofs; ++d) {
      double acc[3] = {g[d], g[d + n], g[d + 2 * n]};
      for (std::uint32_t s = slot_start_[static_cast<std::size_t>(d)]; s < slot_start_[static_cast<std::size_t>(d) + 1]; ++s) {
        acc[0] += buffer[3 * slots_[s]];
        acc[1] += buffer[3 * slots_[s] + 1];
        acc[2] += buffer[3 * slots_[s] + 2];
      }
      g[d] = acc[0];
      g[d + n] = acc[1];
      g[d + 2 * n] = acc[2];
    }
  }
  double energy = 0;
  for (std::size_t c = 0; c < chunks; ++c) energy += chunk_energy[c];
  return energy;
}

}  // namespace malha
