#pragma once
// The hinges of a polygon mesh, for hinge_bending (the isotropic bending of imported meshes):
// the triangulations, their hinges and the hinge angle. A polygon is taken as the mean
// of its triangulations (a triangle itself; a quad's two, 1/2 each; an n-gon's n fans, 1/n
// each), so no diagonal is preferred. A hinge is a pair of triangles that share an edge: of two
// polygons sharing it (one hinge per pair of their triangulations, weighted by the product of
// their weights), or a diagonal inside one triangulation (its weight).
#include <vector>

#include "malha/solver/types.hpp"
#include "malha/topology/polygon_soup.hpp"

namespace malha {

class HingeSet {
 public:
  struct Hinge {
    std::uint32_t face[2];  // triangles: 0 runs tail -> tip along the edge, 1 tip -> tail
    std::uint32_t tail, tip;
    double weight;                    // the triangulations' weights (1 on a triangle mesh)
    double rest_angle;
    std::vector<std::uint32_t> dofs;  // every vertex of both triangles, sorted
  };

  /// `polygons` oriented consistently; every edge shared by exactly two polygons (with
  /// opposite directions) and every diagonal is a hinge; edges of degenerate rest triangles are not.
  HingeSet(const FaceList& polygons, const Points& rest);

  const std::vector<Hinge>& hinges() const { return hinges_; }
  /// The triangles of every triangulation.
  const FaceList& triangles() const { return triangles_; }

  /// The triangle's vector area (its normal times its area).
  Eigen::Vector3d area_vector(std::uint32_t triangle, const Points& R) const;
  /// The hinge's signed dihedral angle at R, and d angle / d x of its dofs (3 per dof).
  double angle(const Hinge& h, const Points& R, std::vector<Eigen::Vector3d>* gradient) const;
  /// angle - rest angle on (-pi, pi]: a hinge folded through +-pi has turned a little, not 2 pi.
  static double turn(const Hinge& h, double theta);
  /// Where `dof` sits in h.dofs.
  static std::size_t slot(const Hinge& h, std::uint32_t dof);

 private:
  FaceList triangles_;
  std::vector<Hinge> hinges_;
};

}  // namespace malha
