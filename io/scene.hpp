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

/// A rigid obstacle, sampled (solver/obstacle.hpp has the force and its constants).
struct ObstacleSpec {
  std::string key_path;       ///< "obstacles[i]"
  std::string kind;           ///< sphere, box, plane, mesh
  std::array<double, 3> center{0, 0, 0};  ///< sphere and box centre; a point on the plane
  double radius = 0.5;                    ///< sphere
  std::array<double, 3> box_size{1, 1, 1};
  std::array<double, 3> normal{0, 1, 0};  ///< plane
  double plane_size = 4.0;                ///< side of the sampled square plate
  std::string mesh_path;                  ///< mesh (resolved beside the scene)
  std::optional<double> mesh_weld = -1.0;
  bool vertices_only = false;             ///< "sampling": "vertices" instead of "faces"
  double spacing = 0;                     ///< sample spacing; 0: epsilon
  double epsilon = 0.02, strength = 980.0, decay = 0.0, friction = 0.0;
  std::string force = "samples";          ///< or "terzopoulos" (sphere and plane only)
  std::vector<double> times;              ///< optional path: keyframes of rigid motion,
  std::vector<std::array<double, 3>> offsets;    ///< translation and
  std::vector<std::array<double, 3>> rotations;  ///< rotation vector (radians) about the
                                                 ///< obstacle's centre / point / box centre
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
  /// Optional per-node fields in place of the constants: one value per grid node (row-major,
  /// m * node_cols + n, closing rows and columns included) or per file vertex for meshes.
  /// Per-node eta and xi are isotropic (the same for 11, 12 and 22).
  std::vector<double> eta_field, xi_field, density_field, damping_field;
  std::string mass_lumping = "area";
  // Time.
  double dt = 0.03;
  long steps = 200;
  std::optional<double> duration;  ///< when given, steps = duration / dt
  // Loads.
  std::array<double, 3> gravity{0, -9.8, 0};
  double pressure = 0;
  std::vector<ForceSpec> forces;
  std::vector<FixedSpec> fixed;
  std::vector<ObstacleSpec> obstacles;
  std::array<double, 3> initial_velocity{0, 0, 0};
  std::string integrator = "paper";  ///< or "implicit"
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
