#pragma once
// Bending (MODEL.md sections 1-2): second differences H_ij at every quadrature row and the
// paper's lagged matrix sum_ij H_ij^T diag(w beta_ij) H_ij, in one of two forms:
//  - xi-based, beta_ij = xi_ij (B_ij - B0_ij) with B = n . H r at the row's vertex normal:
//    the paper's form, which has no potential (its force is quadratic in curvature);
//    energy() reports 1/4 sum w xi (B - B0)^2 for the summary;
//  - the paper's Figure 6: a constant beta in place of xi (B - B0). The force is then linear,
//    the exact gradient of 1/2 sum w beta |H r|^2, which pulls every surface toward flat.
#include <memory>
#include <optional>

#include "solver/discretization/operators.hpp"
#include "solver/terms/operator_products.hpp"
#include "solver/terms/term.hpp"

namespace malha {

class BendingTerm final : public ElasticTerm {
 public:
  /// `xi` (rows x 3, columns 11, 12, 22) is ignored when `constant_beta` is given. Throws
  /// Error when the operators were built without second differences or sizes differ.
  BendingTerm(std::shared_ptr<const DifferenceOperators> ops, Eigen::MatrixX3d xi, std::optional<double> constant_beta,
              const Points& rest, FaceList faces);

  std::string name() const override { return "bending"; }
  double energy(const Points& R) const override;
  bool is_potential() const override { return constant_beta_.has_value(); }
  void add_force(const Points& R, Points& F) const override;

  void pattern_entries(std::vector<std::pair<int, int>>& entries) const override { products_.pattern_entries(entries); }
  void bind(const SparseMatrix& pattern) override;
  void add_lagged_stiffness(const Points& R, double* values) const override;
  bool has_hessian() const override { return constant_beta_.has_value(); }
  void add_hessian(const Points& R, BlockHessian& H) const override;

  /// Curvature B = n . H r (columns 11, 12, 22) at the rows' vertex normals.
  Eigen::MatrixX3d curvature(const Points& R) const;
  const Eigen::MatrixX3d& rest_curvature() const { return B0_; }
  std::optional<double> constant_beta() const { return constant_beta_; }

 private:
  std::shared_ptr<const DifferenceOperators> ops_;
  Eigen::MatrixX3d xi_, B0_;
  std::optional<double> constant_beta_;
  FaceList faces_;
  OperatorProducts products_;
  SparseMatrix pattern_;
  std::vector<double> constant_values_;  // K of a constant beta, in pattern order
};

}  // namespace malha
