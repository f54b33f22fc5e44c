#include "malha/solver/terms/row_blocks.hpp"

#include <algorithm>

#include "malha/topology/error.hpp"

namespace malha {

template <int Ops>
RowBlocks<Ops>::RowBlocks(const std::array<const RowSparseMatrix*, Ops>& ops, int max_dofs) {
  const Eigen::Index rows = ops[0]->rows(), cols = ops[0]->cols();
  for (const RowSparseMatrix* D : ops)
    if (D->rows() != rows || D->cols() != cols) throw Error("row blocks: the operators differ in shape");
  // Each row's DOFs (the union over its operators), to group rows into blocks.
  std::vector<std::uint32_t> row_dofs;
  auto row_union = [&](Eigen::Index q) {
    row_dofs.clear();
    for (const RowSparseMatrix* D : ops)
      for (RowSparseMatrix::InnerIterator it(*D, q); it; ++it) {
        const auto dof = static_cast<std::uint32_t>(it.col());
        if (std::find(row_dofs.begin(), row_dofs.end(), dof) == row_dofs.end()) row_dofs.push_back(dof);
      }
  };
  std::vector<std::uint32_t> block;  // the open block's DOFs
  block_row_.push_back(0);
  block_dof_.push_back(0);
  entry_start_.push_back(0);
  auto close_block = [&](std::uint32_t next_row) {
    dofs_.insert(dofs_.end(), block.begin(), block.end());
    block_row_.push_back(next_row);
    block_dof_.push_back(static_cast<std::uint32_t>(dofs_.size()));
    block.clear();
  };
  for (Eigen::Index q = 0; q < rows; ++q) {
    row_union(q);
    std::size_t added = 0;
    for (std::uint32_t d : row_dofs) added += std::find(block.begin(), block.end(), d) == block.end();
    if (!block.empty() && static_cast<int>(block.size() + added) > max_dofs) close_block(static_cast<std::uint32_t>(q));
    for (std::uint32_t d : row_dofs)
      if (std::find(block.begin(), block.end(), d) == block.end()) block.push_back(d);
    for (const RowSparseMatrix* D : ops) {
      for (RowSparseMatrix::InnerIterator it(*D, q); it; ++it) {
        const auto at = std::find(block.begin(), block.end(), static_cast<std::uint32_t>(it.col()));
        entries_.push_back(Entry{it.value(), static_cast<std::uint32_t>(at - block.begin())});
      }
      entry_start_.push_back(static_cast<std::uint32_t>(entries_.size()));
    }
  }
  if (rows > 0) close_block(static_cast<std::uint32_t>(rows));
  // The gather order: every DOF's positions in dofs_, in block order.
  slot_start_.assign(static_cast<std::size_t>(cols) + 1, 0);
  for (std::uint32_t d : dofs_) ++slot_start_[d + 1];
  for (std::size_t d = 0; d < static_cast<std::size_t>(cols); ++d) slot_start_[d + 1] += slot_start_[d];
  slots_.resize(dofs_.size());
  std::vector<std::uint32_t> next(slot_start_.begin(), slot_start_.end() - 1);
  for (std::size_t s = 0; s < dofs_.size(); ++s) slots_[next[dofs_[s]]++] = static_cast<std::uint32_t>(s);
}

template <int Ops>
std::size_t RowBlocks<Ops>::bytes() const {
  return sizeof(std::uint32_t) * (block_row_.size() + block_dof_.size() + dofs_.size() + entry_start_.size()) +
         sizeof(Entry) * entries_.size();
}

template class RowBlocks<2>;
template class RowBlocks<3>;

}  // namespace malha
