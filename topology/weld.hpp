#pragma once
// Welding: coincident vertices become one vertex, as an imported mesh's UV seams need.
#include <cstdint>
#include <vector>

#include "malha/topology/polygon_soup.hpp"

namespace malha {

/// The default weld tolerance: 1e-6 of the bounding-box diagonal (0 for an empty soup).
double default_weld_tolerance(const Eigen::MatrixX3d& positions);

struct WeldResult {
  PolygonSoup soup;                         ///< same faces, indices into the welded vertices
  std::vector<std::uint32_t> file_to_vertex;  ///< file vertex -> welded vertex
  std::size_t merged = 0;                   ///< file vertices that were merged into another one
  std::size_t comparisons = 0;              ///< point distances evaluated (the cost welding took)
};

/// Merges vertices closer than `tolerance` (absolute; 0 merges only identical positions).
/// Clusters are transitive: a chain of close points becomes one vertex, placed at the
/// position of its lowest-numbered file vertex. Faces keep their corner layout.
/// Throws Error for a negative or non-finite tolerance.
WeldResult weld_vertices(const PolygonSoup& soup, double tolerance);

/// Where the welded seams run: edges that two faces share only after welding.
struct SeamReport {
  std::size_t edges = 0;   ///< welded edges whose two sides came from different file edges
  std::size_t curves = 0;  ///< connected seam curves
};

/// Compares the welded soup's edges with the file soup's (same face layout).
SeamReport find_seams(const PolygonSoup& file_soup, const PolygonSoup& welded_soup);

}  // namespace malha
