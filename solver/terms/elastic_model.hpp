#pragma once
// The surface's internal elastic energy (MODEL.md sections 1-2) as a list of terms, stretch
// and (when a scene asks for it) bending, on one scalar pattern fixed at set-up:
//   K(r) = sum_ij D_i^T diag(w alpha_ij) D_j + sum_ij H_ij^T diag(w beta_ij) H_ij
// with w the quadrature weights, so e = K(r) r is the elastic force on each DOF (force, not
// force per area). Each step only refills values on the pattern.
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "malha/solver/discretization/operators.hpp"
#include "malha/solver/terms/bending.hpp"
#include "malha/solver/terms/hinge_bending.hpp"
#include "malha/solver/terms/stretch.hpp"

namespace malha {

/// Per-quadrature-point material. Columns are the tensor components 11, 12 (= 21), 22.
struct Material {
  Eigen::MatrixX3d eta;  ///< stretch stiffness eta_ij
  Eigen::MatrixX3d xi;   ///< bending stiffness xi_ij (all zero: bending is not built)
  /// The paper's Figure 6: a constant beta_ij in place of xi (B - B0). Meant for flat rest
  /// shapes: the constant-beta force pulls every surface toward flat.
  std::optional<double> constant_beta;
  /// Tension-field membrane (StretchTerm). Off (the paper's model) by default.
  bool tension_field = false;
  /// Which xi-based bending (BendingTerm): the energy's gradient (default) or the paper's.
  BendingForm bending = BendingForm::energy;

  static Material uniform(std::size_t rows, double eta, double xi = 0.0);
  bool needs_bending() const { return constant_beta.has_value() || (xi.size() > 0 && xi.maxCoeff() != 0.0); }
};

/// The elastic model evaluated at one state: each term's energy and, when asked, the elastic
/// force e there (ElasticModel::evaluate).
struct ElasticEvaluation {
  Points R;                    ///< the positions it was evaluated at
  std::vector<double> energy;  ///< per term, in ElasticModel::terms() order
  Points force;                ///< e at R (empty unless asked for)
  bool has_force = false;
  double stretch() const { return energy.empty() ? 0.0 : energy[0]; }
  /// Every term's energy but stretch's (the ledger's bending column).
  double bending() const;
  /// Whether it was taken at exactly these positions (bitwise).
  bool at(const Points& X) const;
};

class ElasticModel {
 public:
  /// `rest` gives G0 and B0; `faces` supply normals for curvature. Throws Error when the
  /// material's size does not match the operators or bending is asked of operators without it.
  /// `mesh_bending`: an imported mesh's bending other than the second differences (its hinges,
  /// where its scene names them; null: none).
  ElasticModel(DifferenceOperators ops, Material material, const Points& rest, FaceList faces,
               std::unique_ptr<ElasticTerm> mesh_bending = nullptr);

  std::size_t num_dofs() const { return ops_->num_dofs; }
  const DifferenceOperators& operators() const { return *ops_; }
  bool has_bending() const { return bending_ != nullptr || mesh_bending_ != nullptr; }
  const StretchTerm& stretch() const { return *stretch_; }
  /// The second-difference bending term (grids and imported meshes), or
  /// null when the scene has none (then it costs nothing).
  const BendingTerm* bending() const { return bending_.get(); }
  /// An imported mesh's hinge-based bending term, or null (meshes bend by second differences,
  /// bending(), unless their scene names the hinges).
  const ElasticTerm* mesh_bending() const { return mesh_bending_.get(); }
  /// An imported mesh's hinge bending, or null.
  const HingeBendingTerm* hinges() const { return dynamic_cast<const HingeBendingTerm*>(mesh_bending_.get()); }
  /// Every term, stretch first.
  const std::vector<const ElasticTerm*>& terms() const { return terms_; }
  const Points& rest_positions() const { return rest_; }

  /// The fixed sparsity pattern of K: every entry any step can fill, diagonal included.
  const SparseMatrix& pattern() const {
    bind_matrices();
    return pattern_;
  }
  /// Position of each diagonal entry in pattern().valuePtr().
  const std::vector<int>& diagonal_index() const {
    bind_matrices();
    return diag_;
  }

  /// Refills `K` (a copy of pattern()) with the lagged K(R) of every term. No allocation.
  void assemble(const Points& R, SparseMatrix& K) const;
  /// K(R) on the fixed pattern.
  SparseMatrix stiffness(const Points& R) const;
  /// The sum of the terms' rest stiffness (ElasticTerm::add_rest_stiffness) on the pattern.
  SparseMatrix rest_stiffness() const;
  /// Adds every term's lagged load b(R) (the force the lagged matrix leaves out) to b.
  void add_lagged_load(const Points& R, Points& b) const;
  /// Whether some term has a lagged load (the paper's scheme then evaluates them).
  bool has_lagged_load() const {
    return mesh_bending_ || (bending_ && bending_->form() == BendingForm::energy && !bending_->constant_beta());
  }
  /// The elastic force e = -sum of the terms' forces (the sign of MODEL.md: it enters the
  /// left-hand side; K(R) R where every term's force is K R).
  Points elastic_force(const Points& R) const;

  /// What the terms freeze over a step that starts at R (implicit integrators).
  std::vector<Points> freeze(const Points& R) const;
  double step_energy(const Points& R, const std::vector<Points>& frozen) const;
  /// d step_energy / dR.
  Points step_gradient(const Points& R, const std::vector<Points>& frozen) const;
  /// step_energy, with its gradient added to G.
  double add_step_energy_and_gradient(const Points& R, const std::vector<Points>& frozen, Points& G) const;

  double stretch_energy(const Points& R) const { return stretch_->energy(R); }
  double bending_energy(const Points& R) const {
    return (bending_ ? bending_->energy(R) : 0.0) + (mesh_bending_ ? mesh_bending_->energy(R) : 0.0);
  }
  double energy(const Points& R) const { return stretch_energy(R) + bending_energy(R); }
  /// Every term's energy at R and, with `force`, the elastic force e (as elastic_force(), the
  /// gradient where the terms have a potential) in one pass per term, into `out` (its arrays
  /// are reused: no allocation once they have the size). Energies are those energy() gives,
  /// bit for bit.
  void evaluate(const Points& R, bool force, ElasticEvaluation& out) const;
  /// Whether every term has a Hessian (the implicit integrators need one).
  bool has_hessian() const;
  /// Adds every term's (projected) Hessian of step_energy at R to H.
  void add_hessian(const Points& R, const std::vector<Points>& frozen, BlockHessian& H) const;

 private:
  std::shared_ptr<const DifferenceOperators> ops_;
  std::unique_ptr<StretchTerm> stretch_;
  std::unique_ptr<BendingTerm> bending_;
  std::unique_ptr<ElasticTerm> mesh_bending_;
  std::vector<const ElasticTerm*> terms_;
  Points rest_;
  // The pattern, and the terms bound to it, are made the first time a matrix is asked for
  // (once, whichever thread asks): an explicit run never asks. Two explicit steps of a
  // 6.3e4-vertex irregular sphere with bending took 18 s and 1.4 GB with them made up front,
  // 2.7 s and 0.36 GB without.
  void bind_matrices() const;
  mutable SparseMatrix pattern_;
  mutable std::vector<int> diag_;
  std::unique_ptr<std::once_flag> bound_ = std::make_unique<std::once_flag>();
};

}  // namespace malha
