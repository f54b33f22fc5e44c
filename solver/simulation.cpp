#include "solver/simulation.hpp"

#include <chrono>

#include "solver/implicit_stepper.hpp"
#include <limits>

namespace malha {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::unique_ptr<Stepper> make_stepper(const ElasticModel& model, const Eigen::VectorXd& mass, Eigen::VectorXd damping,
                                      FixedPoints fixed, const StepperOptions& options) {
  if (options.integrator == Integrator::implicit)
    return std::make_unique<ImplicitEulerStepper>(model, mass, std::move(damping), std::move(fixed), options);
  return std::make_unique<SemiImplicitStepper>(model, mass, std::move(damping), std::move(fixed), options);
}
}  // namespace

Simulation::Simulation(const ElasticModel& model, Eigen::VectorXd mass, Eigen::VectorXd damping, FixedPoints fixed,
                       StepperOptions options, ExternalForces forces, FaceList faces, Collisions collisions)
    : mass_(std::move(mass)), forces_(std::move(forces)), faces_(std::move(faces)),
      collisions_(std::move(collisions)), held_(model.num_dofs(), 0), dt_(options.dt),
      min_distance_(std::numeric_limits<double>::infinity()) {
  for (const FixedPoint& p : fixed.points()) held_[p.dof] = 1;
  stepper_ = make_stepper(model, mass_, std::move(damping), std::move(fixed), options);
}

void Simulation::advance(State& s) {
  if (collisions_.empty()) {
    stepper_->step(s, forces_.evaluate(s.R, mass_, faces_));
    return;
  }
  auto t0 = Clock::now();
  const int k = collisions_.substeps(s.R, s.V, forces_.gravity.norm(), s.t, dt_);
  collision_seconds_ += since(t0);
  const double h = dt_ / k;
  if (k > 1) stepper_->set_dt(h);
  for (int i = 0; i < k; ++i) {
    const Points F = forces_.evaluate(s.R, mass_, faces_);
    t0 = Clock::now();
    const Points normals = collisions_.needs_normals() ? vertex_normals(faces_, s.R) : Points();
    const Points C = collisions_.forces(s.R, s.V, mass_, F, normals, s.t, h);
    collision_seconds_ += since(t0);
    const Points before = s.R;
    stepper_->step(s, F + C);
    t0 = Clock::now();
    projections_ += collisions_.project(s.R, s.V, before, s.t, h, held_, min_distance_);
    collision_seconds_ += since(t0);
  }
  if (k > 1) stepper_->set_dt(dt_);
  extra_substeps_ += k - 1;
}

}  // namespace malha
