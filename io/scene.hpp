#pragma once
// Scene files (JSON): what to simulate, with a default for every parameter, so a minimal
// scene is a few lines. This layer only reads and checks; apps/ turn a Scene into a solver.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "topology/grid.hpp"

namespace malha::io {

/// Where a fixed point or a force is applied.
struct NodeRef {
  enum class By { node, vertex, nearest } by = By::node;
  int m = 0, n = 0;               ///< grid index (generators only)
  long vertex = 0;                ///< vertex index (of the file, for meshes)
  std::array<double, 3> near{};   ///< the vertex nearest to this rest position
  std::string key_path;           ///< e.g. "fixed[1]", for error messages
};

struct FixedSpec {
  NodeRef at;
  /// Optional path: keyframes (time, offset from the rest position).
  std::vector<double> times;
  std::vector<std::array<double, 3>> offsets;
};

struct ForceSpec {
  NodeRef at;
  std::array<double, 3> force{};
};

struct Scene {
  std::string file;  ///< the scene file, for messages; relative mesh paths resolve beside it
  // Surface: a generator, or a mesh file.
  std::optional<GridSpec> grid;
  std::string mesh_path;
  std::optional<double> mesh_weld;  ///< nullopt: no welding; < 0: default relative tolerance
  // Material (MODEL.md; the paper's eta = 0.3, xi = 0).
  std::array<double, 3> eta{0.3, 0.3, 0.3}, xi{0, 0, 0};
  std::optional<double> constant_beta;
  std::string compression = "paper";  ///< "paper" or "tension_field"
  double density = 1.0, damping = 1.0;  ///< per unit rest area
  std::string mass_lumping = "area";
  // Time.
  double dt = 0.03;
  long steps = 200;
  // Loads.
  std::array<double, 3> gravity{0, -9.8, 0};
  double pressure = 0;
  std::vector<ForceSpec> forces;
  std::vector<FixedSpec> fixed;
  std::string constraints = "elimination";
  std::string solver = "auto";
  // Output.
  long output_every = 10;
  std::vector<std::string> formats{"obj"};
};

/// Reads and checks a scene. Throws InputError: `FILE:LINE: ...` for JSON syntax, and
/// `FILE: KEY.PATH: ...` for unknown keys, wrong types and out-of-range values.
Scene read_scene(const std::string& path);
Scene parse_scene(const std::string& text, const std::string& name);

}  // namespace malha::io
