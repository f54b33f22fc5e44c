#include "malha/solver/terms/operator_products.hpp"

#include <algorithm>
#include <unordered_map>

#include "malha/solver/linear/sparse_slots.hpp"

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
  struct Raw {
    std::uint32_t row;
    std::uint8_t slot;
    int a, b;
    double factor;
  };
  std::vector<Raw> raw;
  for (const Product& p : products_)
    for (int q = 0; q < p.left->outerSize(); ++q)
      for (RowSparseMatrix::InnerIterator l(*p.left, q); l; ++l)
        for (RowSparseMatrix::InnerIterator r(*p.right, q); r; ++r)
          raw.push_back({static_cast<std::uint32_t>(q), p.slot, static_cast<int>(l.col()), static_cast<int>(r.col()),
                         p.scale * l.value() * r.value()});
  // Group by (row, slot) so that each step reads a coefficient once per group.
  std::stable_sort(raw.begin(), raw.end(), [](const Raw& x, const Raw& y) {
    return x.row != y.row ? x.row < y.row : x.slot < y.slot;
  });
  groups_.clear();
  target_.clear();
  factor_.clear();
  std::unordered_map<std::string, std::size_t> shared;
  std::string key;
  for (std::size_t k = 0; k < raw.size();) {
    const std::uint32_t q = raw[k].row;
    const std::uint8_t slot = raw[k].slot;
    std::size_t end = k;
    while (end < raw.size() && raw[end].row == q && raw[end].slot == slot) ++end;
    const double w = weight[static_cast<Eigen::Index>(q)];
    if (share && share(q, slot, key)) {
      const auto [it, fresh] = shared.emplace(key, groups_.size());
      if (!fresh) {
        groups_[it->second].weight += w;
        k = end;
        continue;
      }
    }
    Group g{q, slot, w, static_cast<std::uint32_t>(target_.size()), 0};
    for (; k < end; ++k) {
      target_.push_back(slot_of(pattern, raw[k].a, raw[k].b));
      factor_.push_back(raw[k].factor);
    }
    g.last = static_cast<std::uint32_t>(target_.size());
    groups_.push_back(g);
  }
}

}  // namespace malha
