#pragma once
// Terzopoulos's simplified elastic model on difference operators (MODEL.md sections 1-2):
//   alpha_ij = eta_ij (D_i r . D_j r - G0_ij),   beta_ij = xi_ij (n . H_ij r - B0_ij)
//   K(r) = sum_ij D_i^T diag(w alpha_ij) D_j + sum_ij H_ij^T diag(w beta_ij) H_ij
// with w the quadrature weights, so e = K(r) r is the elastic force on each DOF (force, not
// force per area) and the stretch part of e is exactly the gradient of
//   E_stretch = 1/4 sum_q w_q sum_ij eta_ij (G_ij - G0_ij)^2.
// K is assembled on a sparsity pattern fixed at set-up: each step only refills values.
#include <optional>
#include <vector>

#include "solver/geometry.hpp"
#include "solver/operators.hpp"

namespace malha {

/// Per-quadrature-point material. Columns are the tensor components 11, 12 (= 21), 22.
struct Material {
  Eigen::MatrixX3d eta;  ///< stretch stiffness eta_ij
  Eigen::MatrixX3d xi;   ///< bending stiffness xi_ij (all zero: bending is not built)
  /// The paper's Figure 6: a constant beta_ij in place of xi (B - B0). Meant for flat rest
  /// shapes: the constant-beta force pulls every surface toward flat.
  std::optional<double> constant_beta;

  /// Tension-field membrane: the stretch weights [alpha11 alpha12; alpha12 alpha22] at each
  /// point are projected onto the positive semi-definite matrices, so a compressed membrane
  /// buckles instead of pushing back. K is then positive semi-definite and the lagged scheme
  /// loses its compression instability. Off (the paper's model) by default.
  bool tension_field = false;

  static Material uniform(std::size_t rows, double eta, double xi = 0.0);
  bool needs_bending() const { return constant_beta.has_value() || (xi.size() > 0 && xi.maxCoeff() != 0.0); }
};

/// The weights alpha_ij and beta_ij at every quadrature point (columns 11, 12, 22).
struct ElasticWeights {
  Eigen::MatrixX3d alpha, beta;
};

class ElasticModel {
 public:
  /// `rest` gives G0 and B0. `faces` supplies normals for curvature. Throws Error when the
  /// material's size does not match the operators or bending is asked of operators without it.
  ElasticModel(DifferenceOperators ops, Material material, const Points& rest, FaceList faces);

  std::size_t num_dofs() const { return ops_.num_dofs; }
  const DifferenceOperators& operators() const { return ops_; }
  const Material& material() const { return material_; }
  bool has_bending() const { return bending_; }

  /// Metric G (columns 11, 12, 22) at every quadrature point of positions R.
  Eigen::MatrixX3d metric(const Points& R) const;
  /// Curvature B = n . H r (columns 11, 12, 22); zero without bending operators.
  Eigen::MatrixX3d curvature(const Points& R) const;
  const Eigen::MatrixX3d& rest_metric() const { return G0_; }
  const Points& rest_positions() const { return rest_; }
  const Eigen::MatrixX3d& rest_curvature() const { return B0_; }

  ElasticWeights weights(const Points& R) const;

  /// The fixed sparsity pattern of K: every entry any step can fill, diagonal included.
  const SparseMatrix& pattern() const { return pattern_; }
  /// Position of each diagonal entry in pattern().valuePtr().
  const std::vector<int>& diagonal_index() const { return diag_; }

  /// Refills `K` (a copy of pattern()) with K for the given weights. No allocation.
  void assemble(const ElasticWeights& w, SparseMatrix& K) const;
  /// K(R) on the fixed pattern.
  SparseMatrix stiffness(const Points& R) const;
  /// The elastic force e = K(R) R.
  Points elastic_force(const Points& R) const;

  /// 1/4 sum w eta (G - G0)^2 and 1/4 sum w xi (B - B0)^2 (MODEL.md's energy, scaled so that
  /// the stretch force is its exact gradient); with a constant beta the bending energy is
  /// 1/2 sum w beta |H r|^2, whose gradient the constant-beta force is.
  double stretch_energy(const Points& R) const;
  double bending_energy(const Points& R) const;

 private:
  // One group of K contributions: value += weight * coefficient(term, row) * factor. Rows
  // whose coefficient and entries are bound to agree (the cell corners that share an edge
  // for alpha11 and alpha22, the corners at one node for beta11 and beta22) share one group,
  // with their quadrature weights summed.
  struct Group {
    std::uint32_t row;  // representative row
    std::uint8_t term;  // 0..2: alpha 11, 12, 22; 3..5: beta 11, 12, 22
    double weight;
    std::uint32_t first, last;
  };
  void build_pattern();

  DifferenceOperators ops_;
  Material material_;
  FaceList faces_;
  bool bending_ = false;
  Points rest_;
  Eigen::MatrixX3d G0_, B0_;
  SparseMatrix pattern_;
  std::vector<int> diag_;
  std::vector<Group> groups_;
  std::vector<int> target_;
  std::vector<double> factor_;
};

}  // namespace malha
