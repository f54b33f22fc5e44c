#pragma once
// The state a time integrator advances, and the error that ends a run.
#include "malha/solver/types.hpp"
#include "malha/topology/error.hpp"

namespace malha {

/// Positions and velocities (one row per DOF) at time t.
struct State {
  Points R, V;
  double t = 0;
};

/// A run that cannot go on: singular system, non-finite state, divergence.
class SolverError : public Error {
 public:
  using Error::Error;
};

}  // namespace malha
