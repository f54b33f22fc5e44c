#pragma once
// A mesh file's own layout, kept so that a simulation's frames are that file with only its
// positions (and an OBJ's normals) changed: texture coordinates, vt and vn indices, face order,
// groups, materials (mtllib / usemtl), smoothing groups, comments, line endings and an OFF's
// colours stay byte for byte, so a textured model keeps its texture in every frame.
#include <string>
#include <vector>

#include "malha/io/mesh_io.hpp"

namespace malha::io {

class MeshLayout {
 public:
  /// The layout of `text`, a file that parse_obj / parse_off (by `format`) accepted.
  static MeshLayout from_text(const std::string& text, MeshFormat format);

  MeshFormat format() const { return format_; }
  std::size_t num_vertices() const { return vertices_; }
  std::size_t num_normals() const { return normals_; }

  /// The file with `positions` (one row per file vertex) in place of its own. An OBJ's every
  /// vn is recomputed from the deformed faces: the sum of the vector areas of the faces whose
  /// corners use it, normalized (a vn shared around a vertex is its area-weighted normal, a vn
  /// per face that face's normal; one no corner uses stays as written). Throws Error when
  /// positions do not fit.
  std::string format_with(const Eigen::MatrixX3d& positions) const;

 private:
  // The file as pieces: text kept as it is, or a vertex / normal line written anew from its
  // index, followed by the rest of the original line (extra values, comment, line end).
  struct Piece {
    enum class Kind { text, vertex, normal } kind = Kind::text;
    std::size_t index = 0;
    std::string text;  // the kept text, or the rest of the line after its three numbers
  };
  MeshFormat format_ = MeshFormat::obj;
  std::vector<Piece> pieces_;
  std::size_t vertices_ = 0, normals_ = 0;
  // OBJ: each face's corners as (vertex, normal or -1).
  std::vector<std::vector<std::pair<long, long>>> faces_;
};

}  // namespace malha::io
