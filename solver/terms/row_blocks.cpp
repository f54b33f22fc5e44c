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
  std::vector<std::uint32_t> block_start{0}, dofs;
  block_row_.push_back(0);
  entry_start_.push_back(0);
  auto close_block = [&](std::uint32_t next_row) {
    dofs.insert(dofs.end(), block.begin(), block.end());
    block_row_.push_back(next_row);
    block_start.push_back(static_cast<std::uint32_t>(dofs.size()));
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
  scatter_ = BlockScatter(std::move(block_start), std::move(dofs), static_cast<std::size_t>(cols));
}

template <int Ops>
std::size_t RowBlocks<Ops>::bytes() const {
  return scatter_.bytes() + sizeof(std::uint32_t) * (block_row_.size() + entry_start_.size()) + sizeof(Entry) * entries_.size();
}

template class RowBlocks<2>;
template class RowBlocks<3>;

}  // namespace malha
