#pragma once
// Mesh construction in one place: from a polygon soup to a validated half-edge mesh (weld,
// clean, orient, build), with the map back to the file's vertex layout and the record of the
// seams that stay open.
#include <utility>
#include <vector>

#include "malha/topology/mesh_report.hpp"

namespace malha {

/// A soup turned into a mesh, with the map back to the file's vertex layout.
struct Surface {
  HalfedgeMesh mesh;
  Eigen::MatrixX3d positions;                 ///< one row per mesh vertex
  std::vector<std::uint32_t> file_to_vertex;  ///< file vertex -> mesh vertex
  /// Open seams: pairs (a, b), a < b, of distinct mesh vertices that coincide (within 1e-9 of
  /// the bounding-box diagonal); a is the first vertex of its coincident cluster. Empty when
  /// welding closed every seam.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> seam_pairs;
  TopologyReport report;
};

/// Welds (if asked), cleans, orients and builds. Throws TopologyError for indices out of range
/// and for a non-orientable surface (the message names the face where orientation conflicts).
Surface build_surface(const PolygonSoup& soup, const BuildOptions& options = {});

/// Pairs (first, other) of points that coincide within `tolerance` but are listed separately,
/// `first` the lowest index of its cluster; sorted.
std::vector<std::pair<std::uint32_t, std::uint32_t>> coincident_pairs(const Eigen::MatrixX3d& points, double tolerance);

}  // namespace malha
