#pragma once
// RowBlocks' evaluation, for the terms' .cpp files that instantiate it (kept out of
// row_blocks.hpp so that a change to the kernel rebuilds only them).
#include "malha/solver/terms/block_scatter_impl.hpp"
#include "malha/solver/terms/row_blocks.hpp"

namespace malha {

template <int Ops>
template <class RowFn>
double RowBlocks<Ops>::evaluate(const Points& R, Points* G, double sign, RowFn&& fn) const {
  auto rows = [&](std::size_t b, const double* xl, double* fl, auto gradient) {
    constexpr bool kGradient = decltype(gradient)::value;
    double energy = 0;
    for (std::uint32_t q = block_row_[b]; q < block_row_[b + 1]; ++q) {
      // Each operator's own entries of the row (no zero coefficients to multiply).
      const std::uint32_t* start = entry_start_.data() + static_cast<std::size_t>(Ops) * q;
      double d[Ops][3] = {};
      for (int o = 0; o < Ops; ++o)
        for (std::uint32_t e = start[o]; e < start[o + 1]; ++e) {
          const Entry& en = entries_[e];
          const double* p = xl + 3 * en.local;
          d[o][0] += en.coef * p[0];
          d[o][1] += en.coef * p[1];
          d[o][2] += en.coef * p[2];
        }
      double f[Ops][3] = {};
      energy += fn(static_cast<int>(q), d, f);
      if constexpr (kGradient) {
        for (int o = 0; o < Ops; ++o)
          for (std::uint32_t e = start[o]; e < start[o + 1]; ++e) {
            const Entry& en = entries_[e];
            double* p = fl + 3 * en.local;
            p[0] += en.coef * f[o][0];
            p[1] += en.coef * f[o][1];
            p[2] += en.coef * f[o][2];
          }
      }
    }
    return energy;
  };
  return scatter_.evaluate(R, G, sign, rows);
}

}  // namespace malha
