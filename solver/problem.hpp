#pragma once
// A problem the solver owns (solver/DESIGN.md, data flow): the surface and its discretization, the elastic
// terms, masses and damping, external loads, fixed points and their paths, obstacles and the
// integrator's options, built once from typed options. A running simulation shares it; nothing
// in it changes while one runs.
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "malha/solver/contact/obstacle.hpp"
#include "malha/solver/discretization/lumping.hpp"
#include "malha/solver/integrators/integrator_options.hpp"
#include "malha/solver/problem_options.hpp"
#include "malha/solver/state.hpp"
#include "malha/solver/terms/elastic_model.hpp"
#include "malha/solver/terms/loads.hpp"
#include "malha/topology/grid.hpp"

namespace malha {

/// Bad options: the message is `KEY.PATH: what is wrong` (the scene reader adds the file).
class OptionError : public Error {
 public:
  OptionError(const std::string& key_path, const std::string& what)
      : Error(key_path.empty() ? what : key_path + ": " + what), key_path_(key_path) {}
  const std::string& key_path() const { return key_path_; }

 private:
  std::string key_path_;
};

struct Problem {
  // The surface.
  std::string description;          ///< e.g. "sphere 17x16 welded"
  std::optional<GridSurface> grid;  ///< generated surfaces only
  HalfedgeMesh mesh;
  Points rest;                      ///< rest positions, one row per DOF
  FaceList faces;                        ///< closed components oriented outward
  std::size_t reoriented_components = 0;  ///< closed components whose file faced inward
  bool closed = false;
  /// DOF pairs that coincide at rest but are separate DOFs (unwelded seams): their distance
  /// is the seam gap. Empty when every seam is welded.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> seam_pairs;
  /// Output frames: faces over output vertices and the DOF of each output vertex (the grid's
  /// vertices for generators; the file's own vertex layout for meshes).
  PolygonSoup output_soup;
  std::vector<std::uint32_t> output_dof;

  // The model.
  std::shared_ptr<const ElasticModel> elastic;
  Eigen::VectorXd mass, damping;  ///< per DOF, integrated over each DOF's area
  MassLumping mass_lumping = MassLumping::area;
  Eigen::RowVector3d gravity = {0, -9.8, 0};
  ExternalLoads loads;
  FixedPoints fixed;
  std::vector<Obstacle> obstacles;
  /// The surface against itself (self_contact.hpp); nullopt: off, and nothing of it is built.
  std::optional<SelfContactParameters> self_contact;
  long max_substeps = 10000;  ///< most substeps one step may take near obstacles
  /// Most work one step may take: Newton or L-BFGS iterations over all its substeps, a substep
  /// without any counting one (Simulation::advance stops the step beyond it).
  long max_step_iterations = 100000;
  /// The state at t = 0 (solver/initial_conditions.hpp): the rest shape and no velocity
  /// unless the scene says otherwise.
  Points initial_positions, initial_velocities;

  // How it is integrated.
  IntegratorOptions integrator;

  std::size_t num_dofs() const { return mesh.num_vertices(); }
  /// The initial positions and velocities, fixed points where their paths start and still.
  State initial_state() const;
  /// Largest distance between DOFs that coincide at rest (0 when none).
  double max_seam_gap(const Points& R) const;
  /// Positions in the output layout.
  PolygonSoup output_frame(const Points& R) const;
};

/// Builds and checks a problem. Throws OptionError naming the option's key path for
/// references that do not exist and combinations the solver refuses, and InputError naming a
/// mesh file for meshes the solver cannot take (not orientable, degenerate triangles).
std::shared_ptr<const Problem> build_problem(const ProblemOptions& options);

}  // namespace malha
