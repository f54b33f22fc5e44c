#pragma once
// One scene step: external and contact forces, the paper's step, and its subdivision near
// obstacles (the paper's remedy for collisions that start between two steps). The step length
// is restored after every subdivided step.
#include "solver/collision.hpp"
#include "solver/forces.hpp"
#include "solver/stepper.hpp"

#include <memory>

namespace malha {

class Simulation {
 public:
  /// options.integrator picks the paper's scheme or the implicit one.
  Simulation(const ElasticModel& model, Eigen::VectorXd mass, Eigen::VectorXd damping, FixedPoints fixed,
             StepperOptions options, ExternalForces forces, FaceList faces, Collisions collisions);

  /// Advances by the scene's dt (one or more substeps). Throws SolverError as the stepper does.
  void advance(State& s);

  const Stepper& stepper() const { return *stepper_; }
  const Collisions& collisions() const { return collisions_; }
  /// Substeps beyond one per scene step, summed over the run.
  long extra_substeps() const { return extra_substeps_; }
  double collision_seconds() const { return collision_seconds_; }
  /// Nodes put back by the collision safety net (Collisions::project), summed over the run.
  long projections() const { return projections_; }
  /// Smallest signed node-obstacle distance seen after any substep among nodes within the
  /// contact force's reach (+inf while none has been; frames add the exact distance).
  double min_obstacle_distance() const { return min_distance_; }

 private:
  std::unique_ptr<Stepper> stepper_;
  Eigen::VectorXd mass_;
  ExternalForces forces_;
  FaceList faces_;
  Collisions collisions_;
  std::vector<char> held_;  // fixed DOFs: the collision safety net leaves them where they are
  double dt_;
  long extra_substeps_ = 0;
  double collision_seconds_ = 0;
  long projections_ = 0;
  double min_distance_;
};

}  // namespace malha
