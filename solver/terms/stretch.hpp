#pragma once
// Stretch (MODEL.md sections 1-2): the metric G_ij = D_i r . D_j r at every quadrature row and
// the energy 1/4 sum_q w_q sum_ij eta_ij (G_ij - G0_ij)^2, whose gradient is
//   e = sum_ij D_i^T diag(w alpha_ij) D_j r,   alpha_ij = eta_ij (G_ij - G0_ij),
// the paper's lagged matrix K(r) r with the weights alpha frozen at r.
// With `tension_field`, [alpha11 alpha12; alpha12 alpha22] is projected onto the positive
// semi-definite matrices at each row: a compressed membrane buckles instead of pushing back
// (then the force is not the gradient of the energy above).
#include <memory>

#include "malha/solver/discretization/operators.hpp"
#include "malha/solver/terms/grid_kernels.hpp"
#include "malha/solver/terms/operator_products.hpp"
#include "malha/solver/terms/row_blocks.hpp"
#include "malha/solver/terms/term.hpp"

namespace malha {

class StretchTerm final : public ElasticTerm {
 public:
  /// `eta`: one row per quadrature row, columns 11, 12, 22. Throws Error for a size mismatch.
  StretchTerm(std::shared_ptr<const DifferenceOperators> ops, Eigen::MatrixX3d eta, bool tension_field, const Points& rest);

  std::string name() const override { return "stretch"; }
  double energy(const Points& R) const override;
  bool is_potential() const override { return !tension_field_; }
  void add_force(const Points& R, Points& F) const override;

  void pattern_entries(std::vector<std::pair<int, int>>& entries) const override { products_.pattern_entries(entries); }
  void bind(const SparseMatrix& pattern) override;
  void add_lagged_stiffness(const Points& R, double* values) const override;
  /// sum_q w (2 eta11 G0_11 D1^T D1 + 2 eta22 G0_22 D2^T D2): the Hessian at rest along each
  /// parameter direction's own tangent, 2 eta_ii g_i g_i^T, given to every direction (the
  /// lagged alpha vanishes at rest and would leave out the stiffest part).
  void add_rest_stiffness(const Points& rest, double* values) const override;
  bool has_hessian() const override { return !tension_field_; }
  std::string without_hessian(const std::string& integrator) const override {
    return "compression: tension_field belongs to the paper's integrator, not " + integrator;
  }
  void add_step_gradient(const Points& R, const Points& frozen, Points& G) const override;
  double add_step_energy_and_gradient(const Points& R, const Points& frozen, Points& G) const override;
  void add_hessian(const Points& R, const Points& frozen, BlockHessian& H) const override;

  /// Floating-point operations of one energy-and-gradient evaluation (the bench's count).
  double evaluation_flops() const;
  /// Metric G (columns 11, 12, 22) at every quadrature row of positions R.
  Eigen::MatrixX3d metric(const Points& R) const;
  const Eigen::MatrixX3d& rest_metric() const { return G0_; }
  /// alpha_ij at R (tension-field projected when asked).
  Eigen::MatrixX3d alpha(const Points& R) const;
  const Eigen::MatrixX3d& eta() const { return eta_; }
  bool tension_field() const { return tension_field_; }

 private:
  /// Adds sign times the energy's gradient K(R) R to G (none: energy only); returns the energy.
  double add_gradient(const Points& R, double sign, Points* G) const;

  std::shared_ptr<const DifferenceOperators> ops_;
  Eigen::MatrixX3d eta_, G0_;
  bool tension_field_;
  OperatorProducts products_;
  RowBlocks<2> blocks_;    // the fused energy and gradient over D1, D2 (meshes)
  GridStretchKernel grid_;  // the same over a grid's cells (grids without the tension field)
  // Per quadrature row for the Hessian: its DOFs, their D1 and D2 coefficients, and the
  // pattern slots between every pair of them.
  std::vector<int> row_start_, row_dofs_, row_pairs_, pair_start_;
  std::vector<double> row_coef_;
};

}  // namespace malha
