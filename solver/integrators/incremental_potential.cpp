#include "malha/solver/integrators/incremental_potential.hpp"

namespace malha {

void assemble_step_hessian(const Problem& problem, const DofMap& dofs, const Points& frozen_at, const Points& x, double h,
                           BlockHessian& H) {
  const ElasticModel& model = *problem.elastic;
  const std::vector<int>& diag = model.diagonal_index();
  H.set_zero();
  for (const int dof : dofs.free_dofs())
    H.add_identity(diag[static_cast<std::size_t>(dof)], problem.mass[dof] / (h * h) + problem.damping[dof] / h);
  model.add_hessian(x, model.freeze(frozen_at), H);
}

bool StepHistory::continues(const State& s, double dt) const {
  // Bitwise: anything that moved the state after the step (a contact projection) breaks it.
  return dt == dt_ && s.t == last_.t && s.R.rows() == last_.R.rows() && s.R == last_.R && s.V == last_.V;
}

void StepHistory::record(const State& before, const State& after, double dt) {
  previous_ = before;
  last_ = after;
  dt_ = dt;
}

IntegratorHistory StepHistory::save() const {
  IntegratorHistory h;
  h.points = {previous_.R, previous_.V, last_.R, last_.V};
  h.numbers = {previous_.t, last_.t, dt_};
  return h;
}

void StepHistory::restore(const IntegratorHistory& h, Eigen::Index dofs) {
  if (h.points.size() != 4 || h.numbers.size() != 3) throw Error("the implicit step history does not fit this integrator");
  // Its states all taken (after a step), or none yet (before the first).
  for (const Points& P : h.points)
    if (P.rows() != h.points[0].rows() || (P.rows() != 0 && P.rows() != dofs))
      throw Error("the implicit step history does not fit this problem");
  previous_ = State{h.points[0], h.points[1], h.numbers[0]};
  last_ = State{h.points[2], h.points[3], h.numbers[1]};
  dt_ = h.numbers[2];
}

IncrementalPotential::IncrementalPotential(const Problem& problem, TimeScheme scheme, const StepHistory* history,
                                           const State& s, const Points& F, double dt)
    : problem_(problem), F_(F), scheme_(scheme) {
  if (scheme_ == TimeScheme::bdf2 && !(history && history->continues(s, dt))) scheme_ = TimeScheme::backward_euler;
  if (scheme_ == TimeScheme::bdf2) {
    const State& p = history->previous();
    h_ = 2.0 * dt / 3.0;
    z_ = (4.0 * s.R - p.R) / 3.0;
    y_ = z_ + h_ * (4.0 * s.V - p.V) / 3.0;
    // What the terms freeze (bending's normals) taken at the linear extrapolation to the
    // step's end, 2 R_n - R_{n-1}: frozen at R_n the lag alone would make the scheme first
    // order in dt.
    frozen_at_ = 2.0 * s.R - p.R;
  } else {
    h_ = dt;
    z_ = s.R;
    y_ = s.R + dt * s.V;
    frozen_at_ = s.R;
  }
  frozen_ = problem_.elastic->freeze(frozen_at_);
  inertia_ = problem_.mass / (h_ * h_) + problem_.damping / h_;
}

Points IncrementalPotential::first_guess(const DofMap& dofs, double t_next) const {
  Points x = y_;
  const Points Xc = problem_.fixed.positions_at(t_next);
  for (std::size_t i = 0; i < dofs.fixed_dofs().size(); ++i) x.row(dofs.fixed_dofs()[i]) = Xc.row(static_cast<Eigen::Index>(i));
  return x;
}

void IncrementalPotential::finish(State& s, Points x, double dt, StepHistory& history, const std::string& where) const {
  if (!x.allFinite()) throw SolverError(where + ": the solution is not finite");
  const State before = s;
  s.V = velocity(x);
  s.R = std::move(x);
  s.t += dt;
  history.record(before, s, dt);
}

double IncrementalPotential::value(const Points& x) const {
  return 0.5 / (h_ * h_) * problem_.mass.dot((x - y_).rowwise().squaredNorm()) +
         0.5 / h_ * problem_.damping.dot((x - z_).rowwise().squaredNorm()) + problem_.elastic->step_energy(x, frozen_) -
         (F_.array() * x.array()).sum();
}

double IncrementalPotential::value_and_gradient(const Points& x, Points& gradient) const {
  const Points inertial = x - y_, moved = x - z_;
  gradient = (problem_.mass / (h_ * h_)).asDiagonal() * inertial + (problem_.damping / h_).asDiagonal() * moved - F_;
  const double elastic = problem_.elastic->add_step_energy_and_gradient(x, frozen_, gradient);
  return 0.5 / (h_ * h_) * problem_.mass.dot(inertial.rowwise().squaredNorm()) +
         0.5 / h_ * problem_.damping.dot(moved.rowwise().squaredNorm()) + elastic - (F_.array() * x.array()).sum();
}

Points IncrementalPotential::gradient(const Points& x) const {
  return (problem_.mass / (h_ * h_)).asDiagonal() * (x - y_) + (problem_.damping / h_).asDiagonal() * (x - z_) +
         problem_.elastic->step_gradient(x, frozen_) - F_;
}

}  // namespace malha
