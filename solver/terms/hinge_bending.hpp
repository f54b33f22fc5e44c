#pragma once
// The bending an imported mesh's scene names with "bending": "hinges" (meshes bend by the
// grid's energy on second differences otherwise): the discrete-shell hinge energy (Grinspun
// et al. 2003),
//   E = sum_edges k_e Phi_e (theta_e - theta0_e)^2,   k_e = xi * |e0|^2 / (2 (A0 + A0')),
// theta_e the signed angle between the unit normals of the edge's two triangles and theta0_e
// its rest value; Phi_e is 1 unless a triangle has lost most of its area, and then fades the
// hinge out (hinge_bending.cpp says why). A polygon mesh takes the mean of the energies of its triangulations (a
// quad's two diagonals at half weight each, an n-gon's n fans at 1/n): no diagonal is
// preferred, and a quad folded along a diagonal bends like any other fold. It is a true
// potential: the force is its exact gradient. The Hessian given to implicit integrators is
// each hinge's exact one projected to positive semi-definite (its negative eigenvalues set to
// zero). The Gauss-Newton part 2 k Phi grad(theta) grad(theta)^T alone, used before, leaves
// out (theta - theta0) grad^2(theta): on a curved or folded mesh Newton then converged
// linearly and refactored at nearly every iteration (a 561-vertex torus hung from a vertex:
// from its 30th step on, 30 iterations a step, unconverged, 0.3-1 s a step). The paper's scheme takes the
// scalar stiffness of the rest hinges, 2 k w w^T with w the normal component of grad(theta)
// at rest, implicitly and the rest of the force as a lagged load.
#include <array>
#include <vector>

#include "malha/solver/terms/hinge_set.hpp"
#include "malha/solver/terms/term.hpp"
#include "malha/topology/polygon_soup.hpp"

namespace malha {

class HingeBendingTerm final : public ElasticTerm {
 public:
  /// `faces` oriented consistently (outward on closed components); `xi` per DOF (isotropic).
  /// The hinges are HingeSet's: every edge shared by two faces, every diagonal.
  HingeBendingTerm(const FaceList& faces, const Points& rest, const Eigen::VectorXd& xi);

  std::string name() const override { return "bending"; }
  double energy(const Points& R) const override;
  bool is_potential() const override { return true; }
  void add_force(const Points& R, Points& F) const override;
  double add_step_energy_and_gradient(const Points& R, const Points& frozen, Points& G) const override;

  void pattern_entries(std::vector<std::pair<int, int>>& entries) const override;
  void bind(const SparseMatrix& pattern) override;
  void add_lagged_stiffness(const Points& R, double* values) const override;
  void add_lagged_load(const Points& R, Points& b) const override;
  bool has_hessian() const override { return true; }
  void add_hessian(const Points& R, const Points& frozen, BlockHessian& H) const override;

  std::size_t num_hinges() const { return set_.hinges().size(); }
  /// Every hinge's angle at R.
  Eigen::VectorXd angles(const Points& R) const;
  /// Hinge k's energy Hessian over its dofs (3 per dof, h.dofs order) at R: exact up to its
  /// finite differences, or (`projected`) with its negative eigenvalues clamped to zero, as
  /// add_hessian assembles it.
  Eigen::MatrixXd hinge_hessian(std::size_t k, const Points& R, bool projected) const;

 private:
  // The factor that fades hinge k out as one of its triangles loses its area (see the .cpp);
  // d Phi / dx per dof into `gradient` when given.
  double fade(std::size_t k, const Points& R, std::vector<Eigen::Vector3d>* gradient) const;
  // Hinge k's energy gradient over its dofs (fade_gradient: scratch); returns its turn.
  double hinge_gradient(std::size_t k, const Points& R, std::vector<Eigen::Vector3d>& out,
                        std::vector<Eigen::Vector3d>& fade_gradient) const;
  // Its exact Hessian (central differences of hinge_gradient) into H; X is restored.
  void exact_hessian(std::size_t k, Points& X, Eigen::MatrixXd& H) const;
  // The energy, and its gradient added to G when given, in one pass over the hinges.
  double evaluate(const Points& R, Points* G) const;

  HingeSet set_;
  Points rest_;
  std::vector<double> stiffness_;                    // k per hinge
  std::vector<std::array<double, 2>> rest_area2_;    // |vector area|^2 of its triangles at rest
  SparseMatrix pattern_;
  std::vector<double> constant_values_;  // the rest hinges' scalar stiffness, pattern order
  SparseMatrix constant_matrix_;         // the same values as a matrix on the pattern
  std::vector<std::vector<int>> slots_;  // per hinge: pattern slot of every dof pair
};

}  // namespace malha
