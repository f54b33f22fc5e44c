#pragma once
// Bending of an imported mesh (a general polygon mesh has no second differences): the
// discrete-shell hinge energy (Grinspun et al. 2003),
//   E = sum_edges k_e Phi_e (theta_e - theta0_e)^2,   k_e = xi * 3 |e0|^2 / (A0 + A0'),
// theta_e the signed angle between the unit normals of the edge's two triangles and theta0_e
// its rest value; Phi_e is 1 unless a triangle has lost most of its area, and then fades the
// hinge out (hinge_bending.cpp says why). A polygon mesh takes the mean of the energies of its triangulations (a
// quad's two diagonals at half weight each, an n-gon's n fans at 1/n): no diagonal is
// preferred, and a quad folded along a diagonal bends like any other fold. It is a true
// potential: the force is its exact gradient. The Hessian given to
// implicit integrators is its Gauss-Newton part 2 k Phi grad(theta) grad(theta)^T (positive
// semi-definite, exact at every state where theta = theta0); the paper's scheme takes the
// scalar stiffness of the rest hinges, 2 k w w^T with w the normal component of grad(theta)
// at rest, implicitly and the rest of the force as a lagged load.
#include <array>
#include <vector>

#include "solver/terms/term.hpp"
#include "topology/polygon_soup.hpp"

namespace malha {

class HingeBendingTerm final : public ElasticTerm {
 public:
  /// `faces` oriented consistently (outward on closed components); `xi` per DOF (isotropic).
  /// Every edge shared by exactly two faces is a hinge, and every diagonal of a triangulation.
  HingeBendingTerm(FaceList faces, const Points& rest, const Eigen::VectorXd& xi);

  std::string name() const override { return "bending"; }
  double energy(const Points& R) const override;
  bool is_potential() const override { return true; }
  void add_force(const Points& R, Points& F) const override;

  void pattern_entries(std::vector<std::pair<int, int>>& entries) const override;
  void bind(const SparseMatrix& pattern) override;
  void add_lagged_stiffness(const Points& R, double* values) const override;
  void add_lagged_load(const Points& R, Points& b) const override;
  bool has_hessian() const override { return true; }
  void add_hessian(const Points& R, const Points& frozen, BlockHessian& H) const override;

  std::size_t num_hinges() const { return hinges_.size(); }
  /// Every hinge's angle at R.
  Eigen::VectorXd angles(const Points& R) const;

 private:
  struct Hinge {
    std::uint32_t face[2];  // triangles: 0 runs tail -> tip along the edge, 1 tip -> tail
    std::uint32_t tail, tip;
    double stiffness, rest_angle;
    double rest_area2[2];  // |vector area|^2 of each triangle at rest
    std::vector<std::uint32_t> dofs;  // every vertex of both faces
  };
  // theta and d theta / d x for the hinge's dofs (3 per dof).
  double angle(const Hinge& h, const Points& R, std::vector<Eigen::Vector3d>* gradient) const;
  static double turn(const Hinge& h, double theta);
  // The factor that fades a hinge out as one of its triangles loses its area (see the .cpp).
  double fade(const Hinge& h, const Points& R, std::vector<Eigen::Vector3d>* gradient) const;

  FaceList faces_;  // the triangles of every triangulation
  Points rest_;
  std::vector<Hinge> hinges_;
  SparseMatrix pattern_;
  std::vector<double> constant_values_;  // the rest hinges' scalar stiffness, pattern order
  SparseMatrix constant_matrix_;         // the same values as a matrix on the pattern
  std::vector<std::vector<int>> slots_;  // per hinge: pattern slot of every dof pair
};

}  // namespace malha
