#include "malha/solver/terms/block_scatter.hpp"

#include "malha/topology/error.hpp"

namespace malha {

BlockScatter::BlockScatter(std::vector<std::uint32_t> start, std::vector<std::uint32_t> dofs, std::size_t num_dofs)
    : start_(std::move(start)), dofs_(std::move(dofs)) {
  if (start_.empty() || start_.front() != 0 || start_.back() != dofs_.size())
    throw Error("block scatter: block starts do not cover the DOF list");
  for (std::uint32_t d : dofs_)
    if (d >= num_dofs) throw Error("block scatter: a block names DOF " + std::to_string(d) + " of " + std::to_string(num_dofs));
  // The gather order: every DOF's slots, in block order.
  slot_start_.assign(num_dofs + 1, 0);
  for (std::uint32_t d : dofs_) ++slot_start_[d + 1];
  for (std::size_t d = 0; d < num_dofs; ++d) slot_start_[d + 1] += slot_start_[d];
  slots_.resize(dofs_.size());
  std::vector<std::uint32_t> next(slot_start_.begin(), slot_start_.end() - 1);
  for (std::size_t s = 0; s < dofs_.size(); ++s) slots_[next[dofs_[s]]++] = static_cast<std::uint32_t>(s);
}

}  // namespace malha
