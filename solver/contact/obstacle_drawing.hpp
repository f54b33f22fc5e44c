#pragma once
// An obstacle's surface as triangles, for pictures and exports only: the solver sees samples
// (obstacle.hpp). Each shape is drawn as itself, in the obstacle's modelled pose, so a viewer or
// a glTF file places it with the same pose matrix as the samples.
#include <cstdint>
#include <vector>

#include "malha/solver/types.hpp"

namespace malha {

struct ObstacleDrawing {
  Points vertices;                      ///< in the modelled pose
  std::vector<std::uint32_t> triangles;  ///< three vertex indices each, counter-clockwise outward
  bool smooth = true;                    ///< shade with vertex normals (a sphere, a mesh), or flat (a box, a plate)
};

/// A latitude-longitude sphere of `rings` x 2 `rings` quads (poles as triangle fans).
ObstacleDrawing sphere_drawing(const Eigen::Vector3d& center, double radius, int rings = 24);
/// The six faces of an axis-aligned box.
ObstacleDrawing box_drawing(const Eigen::Vector3d& center, const Eigen::Vector3d& size);
/// The rectangle origin + u a + v b, u, v in [0, 1], facing a x b.
ObstacleDrawing rectangle_drawing(const Eigen::Vector3d& origin, const Eigen::Vector3d& a, const Eigen::Vector3d& b);

}  // namespace malha
