#pragma once
// The shape every elastic term's lagged matrix has (MODEL.md section 2):
//   K_term = sum_slots sum_q w_q c_slot(q) L_slot^T e_q e_q^T R_slot
// for pairs of difference operators (L, R) and one scalar coefficient per quadrature row and
// slot (alpha_ij for stretch, beta_ij for bending). This precomputes, once, where each product
// lands in the shared pattern, so a step only multiplies coefficients into fixed slots.
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "malha/solver/types.hpp"

namespace malha {

class OperatorProducts {
 public:
  struct Product {
    const RowSparseMatrix* left;
    const RowSparseMatrix* right;
    std::uint8_t slot;  ///< which coefficient column multiplies it
    double scale;       ///< multiplicity (2 for a symmetric mixed term counted once)
  };
  /// Writes into `key` what decides a (row, slot) group's coefficient and entries; rows with
  /// equal keys are bound to agree and share one group, their weights summed. Returns false
  /// where the coefficient of the slot is not determined by such a key.
  using ShareKey = std::function<bool(std::uint32_t row, std::uint8_t slot, std::string& key)>;

  /// The ShareKey of a row whose coefficient is fixed by a tag (the slot), a material value,
  /// an optional DOF (where a normal is taken) and the row's entries of `op`.
  static void row_key(std::uint8_t tag, double material, const std::uint32_t* dof, const RowSparseMatrix& op, std::uint32_t row,
                      std::string& key);

  OperatorProducts() = default;
  explicit OperatorProducts(std::vector<Product> products) : products_(std::move(products)) {}

  void pattern_entries(std::vector<std::pair<int, int>>& entries) const;
  void bind(const SparseMatrix& pattern, const Eigen::VectorXd& weight, const ShareKey& share);

  /// values[slot of (a, b)] += w_q * coefficient(q, slot) * L(q, a) R(q, b) * scale.
  template <class Coefficient>
  void add_to(double* values, Coefficient coefficient) const {
    for (const Group& g : groups_) {
      const double c = g.weight * coefficient(g.row, g.slot);
      if (c == 0.0) continue;
      for (std::uint32_t k = g.first; k < g.last; ++k) values[target_[k]] += c * factor_[k];
    }
  }

 private:
  struct Group {
    std::uint32_t row;  // representative row
    std::uint8_t slot;
    double weight;
    std::uint32_t first, last;
  };
  std::vector<Product> products_;
  std::vector<Group> groups_;
  std::vector<int> target_;
  std::vector<double> factor_;
};

}  // namespace malha
