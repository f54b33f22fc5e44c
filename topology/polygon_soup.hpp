#pragma once
// A polygon soup: positions plus faces as vertex-index lists, the first stage of the
// two-stage import (parse and check every token, then validate and build).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace malha {

/// Faces as vertex-index lists in compressed rows: face f uses
/// `face_vertices[face_start[f] .. face_start[f+1])`, counter-clockwise seen from outside.
/// The one face container of the project: soups, meshes' face lists and the solver's
/// geometry all use it.
struct FaceList {
  std::vector<std::uint32_t> face_start{0};
  std::vector<std::uint32_t> face_vertices;

  std::size_t num_faces() const { return face_start.size() - 1; }
  std::size_t face_size(std::size_t f) const { return face_start[f + 1] - face_start[f]; }
  const std::uint32_t* face_begin(std::size_t f) const { return face_vertices.data() + face_start[f]; }
  const std::uint32_t* face_end(std::size_t f) const { return face_vertices.data() + face_start[f + 1]; }

  /// Appends one face; indices are not checked here (see analyze_soup).
  template <class Range>
  void add_face(const Range& vertices) {
    for (auto v : vertices) face_vertices.push_back(static_cast<std::uint32_t>(v));
    face_start.push_back(static_cast<std::uint32_t>(face_vertices.size()));
  }
  void add_face(std::initializer_list<std::uint32_t> vertices) { add_face<std::initializer_list<std::uint32_t>>(vertices); }
};

/// Positions (one row per vertex) and their faces.
struct PolygonSoup : FaceList {
  Eigen::MatrixX3d positions;
  /// Texture coordinates (an OBJ's vt: u, v) and each face corner's vt index, -1 for a corner
  /// without one; both empty when the file has no vt (OFF, or an OBJ without them).
  Eigen::MatrixX2d uv;
  std::vector<std::int32_t> corner_uv;

  std::size_t num_vertices() const { return static_cast<std::size_t>(positions.rows()); }
};

/// Faces of one size as an array, one row per face (F x 3 triangles, F x 4 quads).
using FaceArray = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// A soup from a caller's arrays (positions N x 3, faces F x k, counter-clockwise seen from
/// outside), copied. Throws TopologyError naming the face and corner of an index outside the
/// positions, or faces of fewer than 3 corners. Everything else (degenerate or repeated faces,
/// orientation) is the topology report's and build_surface's to find.
PolygonSoup soup_from_arrays(const Eigen::Ref<const Eigen::MatrixX3d>& positions, const Eigen::Ref<const FaceArray>& faces);

}  // namespace malha
