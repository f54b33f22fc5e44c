#pragma once
// The topology report that says what a soup is (counts, Euler characteristic, genus) and what
// had to be repaired on the way to a half-edge mesh. Building the mesh itself: surface.hpp.
#include <optional>
#include <string>
#include <vector>

#include "malha/topology/halfedge_mesh.hpp"
#include "malha/topology/weld.hpp"

namespace malha {

struct TopologyReport {
  std::size_t vertices = 0, edges = 0, faces = 0;
  std::size_t boundary_loops = 0, components = 0;
  long euler_characteristic = 0;
  /// Sum of the genera of the components, when every component is closed and orientable.
  std::optional<long> genus;
  bool closed = false, manifold = true, orientable = true;

  // What was repaired or found on the way (all zero for a clean closed mesh).
  std::size_t welded_vertices = 0, seam_edges = 0, seam_curves = 0;
  std::size_t reoriented_faces = 0;
  std::size_t degenerate_faces = 0, repeated_faces = 0, collapsed_corners = 0;
  std::size_t unreferenced_vertices = 0;
  std::size_t nonmanifold_edges = 0, nonmanifold_vertices = 0;
  /// One sentence per problem, for people.
  std::vector<std::string> problems;
};

struct BuildOptions {
  /// Weld vertices closer than this; nullopt: no welding; a negative value: the default
  /// relative tolerance (default_weld_tolerance).
  std::optional<double> weld_tolerance;
};

/// The report alone; unlike build_surface it also describes non-orientable soups.
TopologyReport diagnose_surface(const PolygonSoup& soup, const BuildOptions& options = {});
/// The same, with a note when the other choice of welding (none, against the default
/// tolerance a simulation welds an imported surface with) has other boundary loops, closure or
/// genus: a report of a file is then never at odds with what a simulation of it builds.
TopologyReport diagnose_with_weld_note(const PolygonSoup& soup, const BuildOptions& options = {});

}  // namespace malha
