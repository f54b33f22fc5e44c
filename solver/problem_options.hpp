#pragma once
// The typed description of a problem (solver/DESIGN.md, data flow): what a scene
// file says, with every choice an enum and every reference typed, checked by build_problem().
// Files are already read: a mesh surface or obstacle arrives as a polygon soup.
#include <array>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "malha/solver/contact/obstacle.hpp"
#include "malha/solver/contact/self_contact.hpp"
#include "malha/solver/discretization/lumping.hpp"
#include "malha/solver/initial_conditions.hpp"
#include "malha/solver/integrators/integrator_options.hpp"
#include "malha/solver/terms/bending.hpp"
#include "malha/topology/grid.hpp"
#include "malha/topology/polygon_soup.hpp"

namespace malha {

/// What a mesh's strain is measured against.
enum class MeshParameters {
  intrinsic,  ///< each face's own orthonormal frame (an edge's direction first): isotropic only
  uv,         ///< the file's texture coordinates (vt) as (a1, a2): the frame's first axis along a1
};
template <>
struct EnumNames<MeshParameters> {
  static constexpr std::pair<MeshParameters, const char*> table[] = {{MeshParameters::intrinsic, "intrinsic"},
                                                                     {MeshParameters::uv, "uv"}};
};

/// A surface imported from a file.
struct MeshSurfaceOptions {
  PolygonSoup soup;
  std::string file;                   ///< for messages
  std::optional<double> weld = -1.0;  ///< nullopt: no welding; < 0: the default relative tolerance
  MeshParameters parameters = MeshParameters::intrinsic;
};
using SurfaceOptions = std::variant<GridSpec, MeshSurfaceOptions>;

enum class Compression {
  paper,          ///< alpha may go negative: a compressed membrane pushes back
  tension_field,  ///< alpha projected onto positive semi-definite matrices
};
template <>
struct EnumNames<Compression> {
  static constexpr std::pair<Compression, const char*> table[] = {{Compression::paper, "paper"},
                                                                  {Compression::tension_field, "tension_field"}};
};

/// What the material constants mean on a curved grid (MODEL.md section 6).
enum class Metric {
  physical,  ///< strain in an orthonormal rest frame, rows weighted by rest area: eta, xi and
             ///< density are material constants per unit rest area (default)
  paper,     ///< the paper's parametric sums: G - G0 un-normalised, rows weighted by h1 h2 / 4
};
template <>
struct EnumNames<Metric> {
  static constexpr std::pair<Metric, const char*> table[] = {{Metric::physical, "physical"}, {Metric::paper, "paper"}};
};

struct MaterialOptions {
  Metric metric = Metric::physical;
  std::array<double, 3> eta{0.3, 0.3, 0.3}, xi{0, 0, 0};  ///< components 11, 12, 22
  std::optional<double> constant_beta;
  BendingForm bending = BendingForm::energy;
  Compression compression = Compression::paper;
  double density = 1.0, damping = 1.0;  ///< per unit rest area
  /// Per-node fields in place of the constants (empty: constant): one value per grid node
  /// (row-major m * node_cols + n, closing rows and columns included) or per file vertex.
  /// Per-node eta and xi are isotropic.
  std::vector<double> eta_per_node, xi_per_node, density_per_node, damping_per_node;
  MassLumping mass_lumping = MassLumping::area;
};

/// Where a fixed point or a force is applied.
struct NodeRef {
  enum class By { node, vertex, nearest } by = By::node;
  long m = 0, n = 0;              ///< grid index (generators only)
  long vertex = 0;                ///< vertex index (of the file, for meshes)
  std::array<double, 3> near{};   ///< the vertex nearest to this rest position
  std::string key_path;           ///< e.g. "fixed[1]", for error messages
};

struct FixedOptions {
  NodeRef at;
  /// Optional path: keyframes (time, offset from the rest position).
  std::vector<double> times;
  std::vector<std::array<double, 3>> offsets;
};

struct ForceOptions {
  NodeRef at;
  std::array<double, 3> force{};
};

enum class ObstacleShape { sphere, box, plane, mesh };
template <>
struct EnumNames<ObstacleShape> {
  static constexpr std::pair<ObstacleShape, const char*> table[] = {
      {ObstacleShape::sphere, "sphere"}, {ObstacleShape::box, "box"}, {ObstacleShape::plane, "plane"}, {ObstacleShape::mesh, "mesh"}};
};

/// A rigid obstacle, sampled (contact/obstacle.hpp has the force and its constants).
struct ObstacleOptions {
  std::string key_path;  ///< "obstacles[i]"
  ObstacleShape shape = ObstacleShape::sphere;
  std::array<double, 3> center{0, 0, 0};  ///< sphere and box centre; a point on the plane
  double radius = 0.5;                    ///< sphere
  std::array<double, 3> box_size{1, 1, 1};
  std::array<double, 3> normal{0, 1, 0};  ///< plane
  double plane_size = 4.0;                ///< side of the sampled square plate
  PolygonSoup mesh;                       ///< mesh obstacles
  std::string mesh_file;                  ///< for messages
  std::optional<double> mesh_weld = -1.0;
  bool vertices_only = false;             ///< sample the vertices only, not the faces
  double spacing = 0;                     ///< sample spacing; 0: epsilon
  ContactParameters contact;
  /// Optional path: keyframes of rigid motion (translation and rotation vector in radians
  /// about the obstacle's centre / point / bounding-box centre).
  std::vector<double> times;
  std::vector<std::array<double, 3>> offsets, rotations;
};

struct ProblemOptions {
  SurfaceOptions surface = GridSpec{};
  MaterialOptions material;
  std::array<double, 3> gravity{0, -9.8, 0};
  double pressure = 0;
  std::vector<ForceOptions> forces;
  std::vector<FixedOptions> fixed;
  /// Clamps: each node named (or, with `row`, every node of a grid row) is held at rest with
  /// every node it shares a face with, so that position and tangent are both held (a fixed
  /// row alone is a hinge). On a grid's edge row the clamp line is half a spacing inward.
  struct Clamp {
    NodeRef at;
    std::optional<long> row;  ///< a whole grid row in place of `at`
  };
  std::vector<Clamp> clamps;
  std::vector<ObstacleOptions> obstacles;
  /// "self_collision": the surface against itself (off when absent).
  std::optional<SelfContactParameters> self_contact;
  InitialOptions initial;
  IntegratorKind integrator = IntegratorKind::paper;
  TimeScheme time_scheme = TimeScheme::backward_euler;
  double dt = 0.03;
  /// IntegratorOptions::linear_tolerance and step_tolerance.
  double linear_tolerance = 1e-11, step_tolerance = 1e-7;
  /// IntegratorOptions::solver_error_per_second (0: step_tolerance applies).
  double solver_error_per_second = 0;
  InitialHessian initial_hessian = InitialHessian::rest;  ///< quasi-Newton's
  ConstraintMethod constraints = ConstraintMethod::elimination;
  /// nullopt: chosen from measurements (build_problem says which in Problem::integrator).
  std::optional<LinearSolverKind> solver;
  /// Most substeps one step may take near obstacles; a step that needs more stops the run.
  long max_substeps = 10000;
  long max_step_iterations = 100000;  ///< Problem::max_step_iterations
};

}  // namespace malha
