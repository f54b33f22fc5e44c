#pragma once
// Bending (MODEL.md sections 1-2, 6) from the second differences H_ij at every quadrature row,
// in one of three forms:
//  - energy (default): E = 1/2 sum_q w_q sum_ij xi_ij (n_q . H_ij r - B0_ij)^2, B = n . H r the
//    curvature at the row's vertex normal n_q. With the normals frozen its force
//      f = -sum_ij H_ij^T (w xi_ij (n . H_ij r - B0_ij)) n
//    is linear and restoring for either sign of curvature, and its Hessian
//    sum_ij H_ij^T diag(w xi_ij) H_ij (x) n n^T is positive semi-definite. Implicit integrators
//    freeze the normals at each step's start; the paper's scheme takes the isotropic part
//    sum_ij H_ij^T diag(w xi_ij) H_ij implicitly and the rest as a lagged load;
//  - paper: beta_ij = xi_ij (B_ij - B0_ij) in sum_ij H_ij^T diag(w beta_ij) H_ij, the paper's
//    form, which has no potential (its force is quadratic in curvature and pushes the wrong
//    way for one sign of it: every dynamic run diverges); energy() reports
//    1/4 sum w xi (B - B0)^2;
//  - constant beta (the paper's Figure 6): beta in place of xi (B - B0); the force is the exact
//    gradient of 1/2 sum w beta |H r|^2, which pulls every surface toward flat.
#include <memory>
#include <optional>

#include "malha/solver/discretization/geometry.hpp"
#include "malha/solver/discretization/operators.hpp"
#include "malha/solver/terms/operator_products.hpp"
#include "malha/solver/terms/grid_kernels.hpp"
#include "malha/solver/terms/row_blocks.hpp"
#include "malha/solver/terms/term.hpp"
#include "malha/topology/enum_names.hpp"
#include "malha/topology/polygon_soup.hpp"

namespace malha {

/// Which bending: the energy form (grids and meshes alike), the paper's form (grids only), or
/// the discrete-shell hinges (imported meshes only; HingeBendingTerm, not this class).
enum class BendingForm { energy, paper, hinges };
template <>
struct EnumNames<BendingForm> {
  static constexpr std::pair<BendingForm, const char*> table[] = {{BendingForm::energy, "energy"},
                                                                  {BendingForm::paper, "paper"},
                                                                  {BendingForm::hinges, "hinges"}};
};

class BendingTerm final : public ElasticTerm {
 public:
  /// `xi` (rows x 3, columns 11, 12, 22) is ignored when `constant_beta` is given. Throws
  /// Error when the operators were built without second differences or sizes differ.
  BendingTerm(std::shared_ptr<const DifferenceOperators> ops, Eigen::MatrixX3d xi, std::optional<double> constant_beta,
              BendingForm form, const Points& rest, FaceList faces);

  std::string name() const override { return "bending"; }
  double energy(const Points& R) const override;
  /// Exactly only for a constant beta; the energy form is the gradient of its energy with the
  /// normals frozen (step_energy), the paper's form has no potential at all.
  bool is_potential() const override { return constant_beta_.has_value(); }
  bool balances() const override { return is_potential() || form_ == BendingForm::energy; }
  void add_force(const Points& R, Points& F) const override;

  void pattern_entries(std::vector<std::pair<int, int>>& entries) const override { products_.pattern_entries(entries); }
  void bind(const SparseMatrix& pattern) override;
  void add_lagged_stiffness(const Points& R, double* values) const override;
  void add_lagged_load(const Points& R, Points& b) const override;

  Points freeze(const Points& R) const override;
  double step_energy(const Points& R, const Points& frozen) const override;
  void add_step_gradient(const Points& R, const Points& frozen, Points& G) const override;
  double add_step_energy_and_gradient(const Points& R, const Points& frozen, Points& G) const override;
  bool has_hessian() const override { return constant_beta_.has_value() || form_ == BendingForm::energy; }
  std::string without_hessian(const std::string& integrator) const override {
    return "the " + integrator + " integrator needs a bending energy: \"bending\": \"energy\" or constant_beta "
           "(the paper's xi-bending has no potential)";
  }
  void add_hessian(const Points& R, const Points& frozen, BlockHessian& H) const override;

  /// Floating-point operations of one frozen-normal energy-and-gradient evaluation (the bench's count).
  double evaluation_flops() const;
  /// Curvature B = n . H r (columns 11, 12, 22) at the rows' vertex normals.
  Eigen::MatrixX3d curvature(const Points& R) const;
  const Eigen::MatrixX3d& rest_curvature() const { return B0_; }
  /// xi_ij per row (columns 11, 12, 22).
  const Eigen::MatrixX3d& xi() const { return xi_; }
  std::optional<double> constant_beta() const { return constant_beta_; }
  BendingForm form() const { return form_; }
  /// The unit normal at every row's vertex (what the energy form freezes, which freeze() keeps
  /// once per DOF on grids, where a row's normal is its DOF's, and per row on meshes, where it
  /// is its triangle's).
  Points row_normals(const Points& R) const;

 private:
  bool linear() const { return constant_beta_.has_value(); }
  Eigen::MatrixX3d curvature(const Points& R, const Points& normals) const;
  /// The energy form with the normals n (as freeze() keeps them) frozen; adds sign times its
  /// gradient to G (none: energy only).
  double frozen_energy(const Points& R, const Points& n, double sign, Points* G) const;

  std::shared_ptr<const DifferenceOperators> ops_;
  Eigen::MatrixX3d xi_, B0_;
  std::optional<double> constant_beta_;
  BendingForm form_;
  FaceList faces_;
  VertexFaces incident_;  // faces_ per vertex, for the normals' gather
  OperatorProducts products_;
  Eigen::MatrixX3d s_;    // multiplicity w xi_ij per row, the energy form's row weights
  RowBlocks<3> blocks_;   // the fused energy and gradient over H11, H12, H22 (meshes)
  GridBendingKernel grid_;  // the same over a grid's nodes (grids)
  SparseMatrix pattern_;
  // The constant matrix: K of a constant beta, or sum_ij H_ij^T diag(w xi_ij) H_ij of the
  // energy form, in pattern order.
  std::vector<double> constant_values_;
  SparseMatrix constant_matrix_;  // the same values as a matrix on the pattern
  // Energy-form Hessian: per (operator, row) its entries' DOFs and coefficients and the
  // pattern slots between every pair of them.
  struct RowEntries {
    std::vector<int> start, dofs, pair_start, pairs;
    std::vector<double> coef;
  };
  RowEntries rows_[3];
};

}  // namespace malha
