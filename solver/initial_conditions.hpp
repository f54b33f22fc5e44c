#pragma once
// The state a run starts from (MODEL.md section 3): a shape other than the rest shape and a
// velocity field made of a uniform part, a rigid spin about a point and per-node values.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "malha/solver/types.hpp"

namespace malha {

struct Problem;

struct InitialOptions {
  std::array<double, 3> velocity{0, 0, 0};          ///< uniform, m/s
  std::array<double, 3> angular_velocity{0, 0, 0};  ///< rad/s about `about`
  /// The spin's centre; default the centre of mass of the initial shape.
  std::optional<std::array<double, 3>> about;
  /// Added to the rest, per node in the per-node fields' layout (grid nodes, file vertices).
  std::vector<std::array<double, 3>> velocity_per_node;
  /// Positions at t = 0, one per vertex of the output layout (the rows of a frame the
  /// program writes; a mesh's own file vertices), or empty: the rest shape.
  Points shape;
  std::string shape_file;  ///< where `shape` came from, for messages
};

/// Fills problem.initial_positions and problem.initial_velocities (called once the problem's
/// mass and fixed points are known). `node_dof` maps the per-node layout to DOFs. Throws
/// OptionError, by key path under "initial", for a shape or field of the wrong size, copies of
/// one DOF (a welded seam) given different positions or velocities, and a shape that moves a
/// fixed point from where its path starts.
void set_initial_conditions(const InitialOptions& o, const std::vector<std::uint32_t>& node_dof, Problem& problem);

}  // namespace malha
