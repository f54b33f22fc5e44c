#pragma once
// The broad phase of self-contact: the surface as triangles (polygons fanned from their first
// corner) and edges, and the point-triangle and edge-edge pairs whose boxes overlap, found
// with a uniform grid of cells sorted by cell (a spatial hash without hash collisions) that
// is rebuilt at every query, so that it follows the moving surface.
//
// Pairs whose elements share a node are never candidates (they touch by construction), and
// the two DOFs of an unwelded seam pair count as one node for this (they coincide at rest).
// Rigid solids (mesh obstacles' faces) may join after the surface: their vertices are numbered
// after its DOFs, and a pair of two solids' elements is never a candidate (their motion is
// prescribed; only the surface is changed).
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "malha/solver/contact/proximity.hpp"
#include "malha/solver/types.hpp"
#include "malha/topology/polygon_soup.hpp"

namespace malha {

/// One candidate: its kind and its four nodes (PairKind's order).
struct ElementPair {
  PairKind kind;
  std::array<std::uint32_t, 4> nodes;
};

class SurfaceElements {
 public:
  SurfaceElements() = default;
  /// Triangles and edges of `faces` over `num_dofs` DOFs; `seam_pairs` coincide at rest.
  SurfaceElements(const FaceList& faces, std::size_t num_dofs,
                  const std::vector<std::pair<std::uint32_t, std::uint32_t>>& seam_pairs);

  const std::vector<std::array<std::uint32_t, 3>>& triangles() const { return triangles_; }
  const std::vector<std::array<std::uint32_t, 2>>& edges() const { return edges_; }
  std::size_t num_nodes() const { return node_class_.size(); }

  /// Appends a rigid solid: `triangles` (three indices each) over `num_vertices` new nodes,
  /// numbered from num_nodes(); `name` names it in messages ("obstacles[1]"); `friction` is
  /// the Coulomb coefficient of contact with it.
  void add_solid(const std::vector<std::uint32_t>& triangles, std::size_t num_vertices, std::string name, double friction = 0);
  std::size_t num_solids() const { return solids_.size(); }
  /// The first solid's first node: num_nodes() without solids.
  std::size_t first_solid_node() const { return solids_.empty() ? node_class_.size() : solids_.front().first; }
  /// The solid that node v belongs to, -1 for the surface's own nodes.
  int solid_of(std::uint32_t v) const;
  /// "DOF 12", or "vertex 3 of obstacles[1]".
  std::string node_name(std::uint32_t v) const;
  /// The Coulomb coefficient of a pair: its solid's, or `own` (the surface's with itself).
  double friction(const ElementPair& p, double own) const;

  /// Point-triangle and edge-edge pairs, no two sharing a node, whose elements' boxes over
  /// the motion from X0 to X1, each grown by `margin`, overlap. In a fixed order (points and
  /// first edges ascending, their partners in the order of the cells), the same on every
  /// call with the same arguments.
  std::vector<ElementPair> candidates(const Points& X0, const Points& X1, double margin) const;
  /// Whether candidates(X0, X1, margin) would hold pair `p` (its boxes meet, the same
  /// arithmetic): what a caller filtering a list of its own tests, to find the same pairs.
  static bool boxes_meet(const ElementPair& p, const Points& X0, const Points& X1, double margin);

 private:
  /// Whether the pair is never a candidate: its elements share a node, or both are solids'.
  bool excluded(const ElementPair& p) const;

  struct Solid {
    std::uint32_t first;  // its first node
    std::string name;
    double friction;
  };
  std::vector<std::array<std::uint32_t, 3>> triangles_;
  std::vector<std::array<std::uint32_t, 2>> edges_;
  std::vector<std::uint32_t> node_class_;  // a DOF's seam partner's class is its own
  std::vector<Solid> solids_;
};

/// The pair's four positions in `X`.
inline std::array<Vec3, 4> positions(const ElementPair& p, const Points& X) {
  std::array<Vec3, 4> x;
  for (int i = 0; i < 4; ++i) x[i] = X.row(p.nodes[i]).transpose();
  return x;
}

}  // namespace malha
