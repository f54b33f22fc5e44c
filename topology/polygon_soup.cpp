#include "malha/topology/polygon_soup.hpp"

#include <string>

#include "malha/topology/error.hpp"

namespace malha {

PolygonSoup soup_from_arrays(const Eigen::Ref<const Eigen::MatrixX3d>& positions, const Eigen::Ref<const FaceArray>& faces) {
  if (faces.rows() > 0 && faces.cols() < 3)
    throw TopologyError("faces: " + std::to_string(faces.cols()) + " corners per face; a face needs at least 3");
  PolygonSoup soup;
  soup.positions = positions;
  soup.face_vertices.reserve(static_cast<std::size_t>(faces.size()));
  for (Eigen::Index f = 0; f < faces.rows(); ++f) {
    for (Eigen::Index c = 0; c < faces.cols(); ++c) {
      const int v = faces(f, c);
      if (v < 0 || v >= positions.rows())
        throw TopologyError("faces[" + std::to_string(f) + "][" + std::to_string(c) + "]: vertex " + std::to_string(v) +
                            " is outside 0.." + std::to_string(positions.rows() - 1));
      soup.face_vertices.push_back(static_cast<std::uint32_t>(v));
    }
    soup.face_start.push_back(static_cast<std::uint32_t>(soup.face_vertices.size()));
  }
  return soup;
}

}  // namespace malha
