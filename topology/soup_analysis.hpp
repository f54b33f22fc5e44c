#pragma once
// Stage two of the import: check, clean and orient a polygon soup before any half-edge exists.
#include <cstdint>
#include <string>
#include <vector>

#include "malha/topology/polygon_soup.hpp"

namespace malha {

/// The undirected edges of a soup with the face corners that use them (compressed rows).
/// Corner c is the directed edge from `face_vertices[c]` to the next vertex of its face.
struct EdgeTable {
  std::vector<std::uint32_t> a, b;             ///< endpoints of edge e, a[e] < b[e]
  std::vector<std::uint32_t> corner_start{0};  ///< corners of e: corners[corner_start[e]..[e+1])
  std::vector<std::uint32_t> corners;
  std::vector<std::uint32_t> corner_edge;      ///< edge of each corner
  std::vector<std::uint32_t> corner_face;      ///< face of each corner

  std::size_t num_edges() const { return a.size(); }
  std::size_t valence(std::size_t e) const { return corner_start[e + 1] - corner_start[e]; }
};

/// Builds the edge table in O(corners) by bucketing on the smaller endpoint.
EdgeTable build_edge_table(const PolygonSoup& soup);

/// Throws TopologyError when a face has fewer than three vertices or an index is out of range.
void check_soup_indices(const PolygonSoup& soup);

/// What clean_soup removed or repaired.
struct SoupRepair {
  std::size_t collapsed_corners = 0;  ///< consecutive repeats (a,a,b,c -> a,b,c), e.g. welded poles
  std::size_t degenerate_faces = 0;   ///< dropped: fewer than 3 distinct vertices, or a vertex twice
  std::size_t repeated_faces = 0;     ///< dropped: same vertex set as an earlier face
  long first_degenerate_face = -1;    ///< input index of the first one dropped, for messages
  long first_repeated_face = -1;
  std::vector<std::uint32_t> kept_faces;  ///< input face index of each output face
};

/// Collapses consecutive repeated vertices and drops degenerate and repeated faces. If `edges`
/// is given it receives the edge table of the result (built on the way anyway).
PolygonSoup clean_soup(const PolygonSoup& soup, SoupRepair& repair, EdgeTable* edges = nullptr);

/// Result of making face orientations consistent across every two-face edge.
struct Orientation {
  bool orientable = true;
  std::size_t flipped_faces = 0;
  long first_flipped_face = -1;
  long conflict_face = -1;  ///< a face whose neighbours demand both orientations (non-orientable)
  long conflict_edge_a = -1, conflict_edge_b = -1;
};

/// Flips faces of `soup` in place, component by component, so that every edge shared by two
/// faces is traversed in opposite directions. The first face of each component keeps its
/// orientation. Edges with more than two faces do not constrain orientation. The edge table's
/// corner records are updated to the flipped faces.
Orientation orient_faces(PolygonSoup& soup, EdgeTable& edges);

}  // namespace malha
