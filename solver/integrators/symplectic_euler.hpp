#pragma once
// The explicit baseline: symplectic (semi-implicit) Euler, velocity first, then position with
// the new velocity:
//   V_{t+dt} = (M V_t + dt (F_t - e(R_t))) / (M + dt C),   R_{t+dt} = R_t + dt V_{t+dt}
// with e the elastic force of every term (ElasticModel::elastic_force, the paper's xi-bending
// and tension-field stretch included, as no potential is needed). Damping is taken at the new
// velocity: a diagonal, so it costs nothing and removes damping's own step limit, leaving the
// elastic one, dt below about h sqrt(mu / eta) (h the node spacing, mu the mass per area).
// No system is solved; past the limit the motion grows without bound, which the step reports
// like the paper's scheme does. Fixed points are put on their paths.
#include <memory>

#include "malha/solver/integrators/dof_map.hpp"
#include "malha/solver/integrators/integrator.hpp"

namespace malha {

class SymplecticEuler final : public Integrator {
 public:
  /// Throws Error as check_integrator_inputs() does.
  SymplecticEuler(std::shared_ptr<const Problem> problem, const IntegratorOptions& options);

  void step(State& s, const Points& F) override;
  void set_dt(double dt) override;

 private:
  std::shared_ptr<const Problem> problem_;
  IntegratorOptions options_;
  DofMap dofs_;
  double divergence_limit_ = 0;  // largest believable one-step move
  Points R_, V_;                 // the step's result before it is taken
  // Per node m / (m + dt c) and dt / (m + dt c) for the step length they were made for, so
  // that a step divides nothing.
  Eigen::VectorXd keep_, push_;
  double coefficients_dt_ = 0;
};

}  // namespace malha
