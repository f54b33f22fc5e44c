#include "malha/solver/terms/operator_products.hpp"

#include <algorithm>
#include <limits>
#include <unordered_map>

#include "malha/solver/linear/sparse_slots.hpp"
#include "malha/topology/error.hpp"

namespace malha {

void OperatorProducts::row_key(std::uint8_t tag, double material, const std::uint32_t* dof, const RowSparseMatrix& op,
                               std::uint32_t row, std::string& key) {
  key.assign(reinterpret_cast<const char*>(&tag), 1);
  key.append(reinterpret_cast<const char*>(&material), sizeof material);
  if (dof) key.append(reinterpret_cast<const char*>(dof), sizeof *dof);
  for (RowSparseMatrix::InnerIterator it(op, static_cast<int>(row)); it; ++it) {
    const int c = static_cast<int>(it.col());
    const double v = it.value();
    key.append(reinterpret_cast<const char*>(&c), sizeof c);
    key.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
}

void OperatorProducts::pattern_entries(std::vector<std::pair<int, int>>& entries) const {
  for (const Product& p : products_)
    for (int q = 0; q < p.left->outerSize(); ++q)
      for (RowSparseMatrix::InnerIterator l(*p.left, q); l; ++l)
        for (RowSparseMatrix::InnerIterator r(*p.right, q); r; ++r)
          entries.emplace_back(static_cast<int>(l.col()), static_cast<int>(r.col()));
}

void OperatorProducts::bind(const SparseMatrix& pattern, const Eigen::VectorXd& weight, const ShareKey& share) {
  // Grouped by (row, slot), so that each step reads a coefficient once per group: rows in
  // order, then slots in order, each slot's products in the order given. Walked in that order
  // directly (a list of every entry, sorted, took twice the memory the groups keep).
  std::vector<const Product*> by_slot;
  for (const Product& p : products_) by_slot.push_back(&p);
  std::stable_sort(by_slot.begin(), by_slot.end(), [](const Product* x, const Product* y) { return x->slot < y->slot; });
  groups_.clear();
  target_.clear();
  factor_.clear();
  std::unordered_map<std::string, std::size_t> shared;
  std::string key;
  const int rows = products_.empty() ? 0 : static_cast<int>(products_.front().left->outerSize());
  for (int q = 0; q < rows; ++q)
    for (std::size_t first = 0; first < by_slot.size();) {
      const std::uint8_t slot = by_slot[first]->slot;
      std::size_t end = first;
      while (end < by_slot.size() && by_slot[end]->slot == slot) ++end;
      const auto row = static_cast<std::uint32_t>(q);
      const double w = weight[q];
      bool empty = true;
      for (std::size_t k = first; k < end && empty; ++k)
        empty = !RowSparseMatrix::InnerIterator(*by_slot[k]->left, q) || !RowSparseMatrix::InnerIterator(*by_slot[k]->right, q);
      if (!empty && share && share(row, slot, key)) {
        const auto [it, fresh] = shared.emplace(key, groups_.size());
        if (!fresh) {
          groups_[it->second].weight += w;
          empty = true;
        }
      }
      if (!empty) {
        Group g{row, slot, w, static_cast<std::uint32_t>(target_.size()), 0};
        for (std::size_t k = first; k < end; ++k) {
          const Product& p = *by_slot[k];
          for (RowSparseMatrix::InnerIterator l(*p.left, q); l; ++l)
            for (RowSparseMatrix::InnerIterator r(*p.right, q); r; ++r) {
              target_.push_back(slot_of(pattern, static_cast<int>(l.col()), static_cast<int>(r.col())));
              factor_.push_back(p.scale * l.value() * r.value());
            }
        }
        if (target_.size() > std::numeric_limits<std::uint32_t>::max())
          throw Error("the stiffness matrix has more than 2^32 products to assemble: the surface is too large for one model");
        g.last = static_cast<std::uint32_t>(target_.size());
        groups_.push_back(g);
      }
      first = end;
    }
}

}  // namespace malha
