#pragma once
// Parametric generators: an M x N grid of nodes over a parameter domain, the surface it makes
// in R^3, and the record of which nodes are the same point (the seams).
//
// Node layout (Terzopoulos's): every direction has its full set of nodes, including the ones
// that close a periodic direction. A cylinder with N columns around has nodes n = 0..N, and
// column N lies on column 0; a sphere's rows m = 0 and m = M-1 are its poles, every node of them
// on the pole. Welded, those nodes map to one vertex (one degree of freedom); unwelded
// (`SeamTreatment::terzopoulos`), every node is its own vertex. The two differ only there.
//
// Units: a1 and a2 are arc length on the rest surface (scene length units), so h1, h2 are the
// rest spacings and refining the grid of the same physical surface converges.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "malha/topology/enum_names.hpp"
#include "malha/topology/halfedge_mesh.hpp"

namespace malha {

enum class GridKind { plane, cylinder, sphere, torus };
enum class SeamTreatment { welded, terzopoulos };

template <>
struct EnumNames<GridKind> {
  static constexpr std::pair<GridKind, const char*> table[] = {
      {GridKind::plane, "plane"}, {GridKind::cylinder, "cylinder"}, {GridKind::sphere, "sphere"}, {GridKind::torus, "torus"}};
};
template <>
struct EnumNames<SeamTreatment> {
  static constexpr std::pair<SeamTreatment, const char*> table[] = {{SeamTreatment::welded, "welded"},
                                                                    {SeamTreatment::terzopoulos, "terzopoulos"}};
};
inline std::string to_string(GridKind k) { return name_of(k); }
inline std::string to_string(SeamTreatment s) { return name_of(s); }

struct GridSpec {
  GridKind kind = GridKind::plane;
  /// Plane: nodes along a1 (z) and a2 (x). Cylinder: rows along the axis, columns around.
  /// Sphere: rows pole to pole (both poles included), columns around (even).
  /// Torus: rows around the tube, columns around the axis. Periodic directions count distinct
  /// nodes; the layout adds the closing row or column.
  int rows = 16, cols = 16;
  double width = 1.0, length = 1.0;   ///< plane: extent along a2 (x) and a1 (z)
  double radius = 0.5, height = 1.0;  ///< cylinder, sphere (radius); torus tube radius: tube
  double tube = 0.2;                  ///< torus tube radius (radius is the ring radius)
  SeamTreatment seams = SeamTreatment::welded;
};

struct GridSurface {
  GridSpec spec;
  int node_rows = 0, node_cols = 0;  ///< node layout, closing rows/columns included
  double h1 = 0, h2 = 0;             ///< parameter spacings (rest arc length)
  std::vector<std::uint32_t> node_vertex;  ///< node (m, n) at m * node_cols + n -> vertex
  /// False only for nodes that duplicate another node to close a periodic direction while
  /// welded (column N of a welded cylinder): they are no separate point of the surface, and
  /// grid_stencils() skips them so that no node is listed twice.
  std::vector<char> node_is_quadrature;
  std::vector<std::uint32_t> vertex_node;  ///< a representative node of each vertex
  /// The seam record: pairs (a, b) of distinct vertices whose nodes are the same point of the
  /// surface (a cylinder's column N and column 0, a sphere's pole nodes) left unwelded by
  /// Terzopoulos's treatment; a is the vertex of the canonical node. Sorted; empty when welded.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> seam_pairs;
  HalfedgeMesh mesh;
  Eigen::MatrixX3d positions;  ///< rest positions, one row per vertex
  PolygonSoup soup;            ///< the faces over vertices (poles as triangles when welded)

  std::size_t node(int m, int n) const { return static_cast<std::size_t>(m) * node_cols + n; }
  Vertex vertex(int m, int n) const { return Vertex(node_vertex[node(m, n)]); }
  bool in_grid(int m, int n) const { return m >= 0 && n >= 0 && m < node_rows && n < node_cols; }
  std::size_t num_nodes() const { return node_vertex.size(); }
};

/// Builds the grid. Throws Error for sizes too small for the kind (plane 2x2, cylinder 2x3,
/// sphere 3x4 with even columns, torus 3x3) or non-positive dimensions.
GridSurface make_grid(const GridSpec& spec);

}  // namespace malha
