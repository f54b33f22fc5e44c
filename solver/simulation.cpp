#include "malha/solver/simulation.hpp"

#include <algorithm>
#include <limits>

#include "malha/solver/contact/obstacle_faces.hpp"
#include "malha/solver/discretization/geometry.hpp"
#include "malha/solver/timing.hpp"

namespace malha {

Simulation::Simulation(std::shared_ptr<const Problem> problem) : Simulation(problem, problem->integrator) {}

Simulation::Simulation(std::shared_ptr<const Problem> problem, const IntegratorOptions& options)
    : problem_(std::move(problem)),
      monitor_(std::make_unique<Monitor>()),
      collisions_(problem_->obstacles),
      held_(problem_->num_dofs(), 0),
      dt_(options.dt),
      min_distance_(std::numeric_limits<double>::infinity()) {
  for (const FixedPoint& p : problem_->fixed.points()) held_[p.dof] = 1;
  if (problem_->self_contact) {
    const Problem& p = *problem_;
    SurfaceElements elements = contact_elements(p.faces, p.num_dofs(), p.seam_pairs, p.obstacles);
    // Mesh obstacles' vertices follow the DOFs with no mass (SelfContact gives them 0).
    Eigen::VectorXd inverse_mass = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(elements.num_nodes()));
    inverse_mass.head(p.mass.size()) = p.mass.cwiseInverse();
    for (std::size_t i = 0; i < held_.size(); ++i)
      if (held_[i]) inverse_mass[static_cast<Eigen::Index>(i)] = 0;
    self_contact_.emplace(std::move(elements), *p.self_contact, std::move(inverse_mass));
  }
  integrator_ = make_integrator(problem_, options);
  monitor_->max_work = problem_->max_step_iterations;
  integrator_->set_iteration_hook([m = monitor_.get()] { m->iteration(); });
}

void Simulation::set_watch(StepWatch watch) { monitor_->watch = std::move(watch); }

void Simulation::Monitor::begin_substep(long i) {
  at.substep = i;
  substep_iterations = 0;
  check();
}

void Simulation::Monitor::iteration() {
  ++substep_iterations;
  ++at.work;
  check();
}

void Simulation::Monitor::end_substep() {
  if (substep_iterations > 0) return;
  ++at.work;
  check();
}

// A stated bound on one step's work, so that no step runs unbounded (an iteration that cannot
// converge on every one of many substeps), then the watch.
void Simulation::Monitor::check() const {
  if (at.work > max_work)
    throw SolverError("step " + std::to_string(at.step) + " (t = " + std::to_string(at.t) + "): " + std::to_string(at.work) +
                      " inner iterations in " + std::to_string(at.substep) + " of its " + std::to_string(at.substeps) +
                      " substeps, more than max_step_iterations = " + std::to_string(max_work) +
                      " (iterations that do not converge, or contact that needs very many substeps: lower dt or raise "
                      "max_step_iterations)");
  if (watch && !watch(at)) throw StepAbandoned(at.step);
}

void Simulation::begin(const State& s) {
  balance_ = EnergyBalance(problem_, s, *integrator_);
  started_ = true;
}

Simulation::Snapshot Simulation::snapshot() const {
  return {steps_, extra_substeps_, most_substeps_, projections_, collision_seconds_, min_distance_,
          integrator_->statistics(), self_totals_, integrator_->history(), balance_.snapshot()};
}

void Simulation::restore(const Snapshot& s) {
  steps_ = s.steps;
  extra_substeps_ = s.extra_substeps;
  most_substeps_ = s.most_substeps;
  projections_ = s.projections;
  collision_seconds_ = s.collision_seconds;
  min_distance_ = s.min_distance;
  self_totals_ = s.self_contact;
  integrator_->continue_statistics(s.statistics);
  integrator_->restore_history(s.history);
  balance_ = EnergyBalance(problem_, problem_->initial_state(), *integrator_);
  balance_.restore(s.energy);
  started_ = true;
}

void Simulation::advance(State& s) {
  const Problem& p = *problem_;
  if (!started_) begin(s);
  const long iterations_before = integrator_->statistics().iterations;
  last_step_ = StepReport{};
  monitor_->at = StepPosition{steps_ + 1, s.t, 0, 1, 0};
  if (collisions_.empty()) {
    monitor_->begin_substep(1);
    const Points F = p.loads.force(s.R);
    const State before = s;
    integrator_->step(s, F);
    balance_.substep(before, s, F, Points(), *integrator_);
    resolve_self_contact(before, s, dt_);
    monitor_->end_substep();
    last_step_.substeps = 1;
    last_step_.residual = integrator_->statistics().last_residual;
  } else {
    advance_with_contact(s);
  }
  last_step_.iterations = integrator_->statistics().iterations - iterations_before;
  ++steps_;
  if (const std::optional<std::string> why = balance_.divergence())
    throw SolverError("step " + std::to_string(steps_) + " (t = " + std::to_string(s.t) + "): " + *why);
}

long Simulation::run(State& s, long steps, const StepCallback& after_step) {
  for (long k = 0; k < steps; ++k) {
    advance(s);
    if (after_step && !after_step(s, last_step_)) return k + 1;
  }
  return steps;
}

void Simulation::resolve_self_contact(const State& before, State& s, double h) {
  if (!self_contact_) return;
  const auto t0 = Clock::now();
  const Points R = s.R, V = s.V;
  SelfContactReport r;
  if (has_contact_faces(problem_->obstacles)) {
    // The obstacles' faces where they are at the substep's start and end.
    const std::vector<Obstacle>& obstacles = problem_->obstacles;
    Points X1 = with_contact_faces(s.R, obstacles, s.t), V1 = with_contact_faces(s.V, obstacles, s.t, false);
    r = self_contact_->filter(with_contact_faces(before.R, obstacles, before.t), X1, V1, h,
                              contact_face_steps(obstacles, before.t, s.t));
    s.R = X1.topRows(s.R.rows());
    s.V = V1.topRows(s.V.rows());
  } else {
    r = self_contact_->filter(before.R, s.R, s.V, h);
  }
  StepReport& step = last_step_;
  step.close_pairs = std::max(step.close_pairs, r.close_pairs);
  step.impulses += r.impulses;
  step.zone_rounds += r.zone_rounds;
  step.min_separation = std::min(step.min_separation, r.min_separation);
  SelfContactTotals& total = self_totals_;
  total.impulses += r.impulses;
  total.zone_rounds += r.zone_rounds;
  total.most_close_pairs = std::max(total.most_close_pairs, r.close_pairs);
  total.most_zone_nodes = std::max(total.most_zone_nodes, r.zone_nodes);
  total.min_separation = std::min(total.min_separation, r.min_separation);
  total.broad_phases += r.broad_phases;
  // Contact's work is the change it made: booked with the obstacles' contact work.
  if (s.R != R || s.V != V) balance_.correction(s, *integrator_, &EnergyLedger::contact_work);
  total.seconds += seconds_since(t0);
}

void Simulation::advance_with_contact(State& s) {
  const Problem& p = *problem_;
  auto t0 = Clock::now();
  // One search per substep: this one was made after the last substep unless the caller moved
  // the state since.
  if (!search_.matches(s.R, s.t)) search_.update(collisions_.obstacles(), s.R, s.t);
  const long needed = collisions_.substeps(s.R, s.V, p.gravity.norm(), s.t, dt_, search_);
  collision_seconds_ += seconds_since(t0);
  if (needed > p.max_substeps)
    throw SolverError("step " + std::to_string(steps_ + 1) + " (t = " + std::to_string(s.t) + "): contact needs " +
                      std::to_string(needed) + " substeps, more than max_substeps = " + std::to_string(p.max_substeps) +
                      " (a node very fast near an obstacle, or a contact too stiff for dt: lower dt or strength, or raise "
                      "max_substeps)");
  const int k = static_cast<int>(needed);
  monitor_->at.substeps = k;
  most_substeps_ = std::max(most_substeps_, static_cast<long>(k));
  const double h = dt_ / k;
  if (k > 1) integrator_->set_dt(h);
  for (int i = 0; i < k; ++i) {
    monitor_->begin_substep(i + 1);
    const Points F = p.loads.force(s.R);
    t0 = Clock::now();
    const Points normals = collisions_.needs_normals() ? vertex_normals(p.faces, s.R) : Points();
    const Points C = collisions_.forces(s.R, s.V, p.mass, F, normals, s.t, h, search_);
    collision_seconds_ += seconds_since(t0);
    const State before = s;
    integrator_->set_contact(C.size() > 0 && C.cwiseAbs().maxCoeff() > 0);
    integrator_->step(s, F + C);
    balance_.substep(before, s, F, C, *integrator_);
    last_step_.residual = std::max(last_step_.residual, integrator_->statistics().last_residual);
    t0 = Clock::now();
    search_.update(collisions_.obstacles(), s.R, s.t);
    const long moved = collisions_.project(s.R, s.V, before.R, s.t, h, held_, min_distance_, search_);
    collision_seconds_ += seconds_since(t0);
    if (moved) balance_.correction(s, *integrator_);
    projections_ += moved;
    const Points R = s.R;
    resolve_self_contact(before, s, h);
    // Nodes self-contact moved are searched again, so that the next substep's search is at (R, t).
    std::vector<Eigen::Index> changed;
    for (Eigen::Index j = 0; j < R.rows(); ++j)
      if (R.row(j) != s.R.row(j)) changed.push_back(j);
    if (!changed.empty()) search_.refresh(collisions_.obstacles(), s.R, changed);
    monitor_->end_substep();
  }
  if (k > 1) integrator_->set_dt(dt_);
  extra_substeps_ += k - 1;
  last_step_.substeps = k;
}

}  // namespace malha
