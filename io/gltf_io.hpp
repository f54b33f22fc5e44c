#pragma once
// A run as one animated glTF 2.0 asset (.glb, binary): the surface as a triangle mesh whose
// frames are morph targets, played by a weights animation at the frames' simulated times (frame
// k is target k at weight 1, linearly blended between frames), and each obstacle as a node with
// its shape as a triangle mesh, moved by translation and rotation channels when it moves. Blender,
// three.js and game engines open it as one asset. Positions are float32, as glTF has them.
#include <string>
#include <vector>

#include "malha/solver/types.hpp"

namespace malha::io {

struct GltfRun {
  std::vector<std::uint32_t> triangles;  ///< the surface's triangles, three vertex indices each
  std::vector<Points> frames;            ///< every frame's vertex positions (the same rows each)
  std::vector<double> times;             ///< every frame's simulated time, increasing
  struct Obstacle {
    std::string name;
    Points vertices;                                  ///< its shape, in the modelled pose
    std::vector<std::uint32_t> triangles;             ///< three vertex indices each
    std::vector<Eigen::Matrix<double, 3, 4>> poses;   ///< [Q | o] at each frame's time
  };
  std::vector<Obstacle> obstacles;
  std::string generator;  ///< asset.generator, e.g. "malha 0.1.0"
};

/// The .glb bytes. Throws Error for frames of different sizes, times that do not increase (as
/// float32), or an index out of range.
std::string format_glb(const GltfRun& run);

}  // namespace malha::io
