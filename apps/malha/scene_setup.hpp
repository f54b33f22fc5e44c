#pragma once
// From a checked scene to the parts of a simulation: surface, operators, model, masses,
// forces, fixed points, stepper options, and the output layout.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "io/scene.hpp"
#include "solver/elastic_model.hpp"
#include "solver/forces.hpp"
#include "solver/simulation.hpp"
#include "topology/mesh_report.hpp"

namespace malha::app {

struct SimulationSetup {
  io::Scene scene;
  std::string surface_description;  ///< e.g. "sphere 17x16 welded"
  std::optional<GridSurface> grid;
  HalfedgeMesh mesh;
  FaceList faces;
  Points rest;
  std::unique_ptr<ElasticModel> model;
  Eigen::VectorXd mass, damping;
  ExternalForces forces;
  FixedPoints fixed;
  StepperOptions options;
  Collisions collisions;
  /// Output frames: faces over output vertices and the DOF of each output vertex (the grid's
  /// vertices for generators; the file's own vertex layout for meshes).
  PolygonSoup output_soup;
  std::vector<std::uint32_t> output_dof;
  /// DOF pairs that coincide at rest but are separate DOFs (unwelded seams): their distance
  /// is the seam gap. Empty when every seam is welded.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> seam_pairs;
  bool closed = false;
};

/// Throws InputError (naming the scene file and key) for references that do not exist, and
/// Error for combinations the solver refuses.
SimulationSetup build_simulation(const io::Scene& scene);

/// The scene's initial state: rest positions (fixed points where their paths start) and the
/// scene's initial velocity on every free node.
State initial_state(const SimulationSetup& s);

/// The runner for the scene: forces, contacts and the paper's step.
Simulation make_simulation(const SimulationSetup& s);

/// Largest distance between DOFs that coincide at rest (0 when none).
double max_seam_gap(const SimulationSetup& s, const Points& R);

/// Output positions in the output layout.
PolygonSoup output_frame(const SimulationSetup& s, const Points& R);

}  // namespace malha::app
