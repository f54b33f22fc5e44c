#pragma once
// One scene step: external loads and contact forces, the integrator's step, and its
// subdivision near obstacles (the paper's remedy for collisions that start between two
// steps). The step length is restored after every subdivided step. A simulation shares the
// problem it runs and owns its integrator and contact state.
#include <functional>
#include <limits>
#include <memory>
#include <stdexcept>

#include "malha/solver/contact/collision.hpp"
#include "malha/solver/contact/self_contact.hpp"
#include "malha/solver/energy_balance.hpp"
#include "malha/solver/integrators/integrator.hpp"

namespace malha {

/// Self-contact over a run so far (zeros and +inf while the scene has none).
struct SelfContactTotals {
  long impulses = 0, zone_rounds = 0, most_close_pairs = 0, most_zone_nodes = 0;
  long broad_phases = 0;  ///< element-pair searches (the rest reused the pass's near list)
  double seconds = 0;
  double min_separation = std::numeric_limits<double>::infinity();  ///< among pairs closer than h
};

/// Where a scene step in progress is: its number and start time, the substep under way (from
/// 1) of how many, and its work so far: the Newton or L-BFGS iterations of all its substeps, a
/// substep without any (the explicit scheme's, the paper's) counting one.
struct StepPosition {
  long step = 0;
  double t = 0;
  long substep = 0, substeps = 0, work = 0;
};
/// Thrown by Simulation::advance() when its watch asks to abandon the step in progress.
class StepAbandoned : public std::runtime_error {
 public:
  explicit StepAbandoned(long step) : std::runtime_error("step " + std::to_string(step) + " abandoned"), step_(step) {}
  long step() const { return step_; }

 private:
  long step_;
};

class Simulation {
 public:
  /// Runs `problem` with its own integrator options.
  explicit Simulation(std::shared_ptr<const Problem> problem);
  /// The same with other integrator options (for comparisons).
  Simulation(std::shared_ptr<const Problem> problem, const IntegratorOptions& options);

  /// Starts the energy balance at `s` (advance() does so at its first call otherwise).
  void begin(const State& s);

  /// What a simulation carries from step to step besides the state: its counters, the
  /// integrator's statistics and history, and the energy balance (what a checkpoint saves).
  struct Snapshot {
    long steps = 0, extra_substeps = 0, most_substeps = 1, projections = 0;
    double collision_seconds = 0, min_distance = 0;
    RunStatistics statistics;
    SelfContactTotals self_contact;
    IntegratorHistory history;
    EnergyBalance::Snapshot energy;
  };
  Snapshot snapshot() const;
  /// Continues from a snapshot taken by a simulation of the same problem.
  void restore(const Snapshot& s);
  /// Advances by the scene's dt (one or more substeps). Throws SolverError as the integrator
  /// does, when the energy balance shows the run diverged (EnergyBalance::divergence), and when
  /// the step's work passes the problem's max_step_iterations.
  void advance(State& s);
  /// Called at every substep's start and every inner iteration of a step (a long step can show
  /// its progress, and be stopped): returning false abandons the step, and advance() throws
  /// StepAbandoned. The state and this simulation are then fit only for destruction: continue
  /// from a snapshot and state saved before the step, in a new simulation.
  using StepWatch = std::function<bool(const StepPosition&)>;
  void set_watch(StepWatch watch);

  /// Scene steps advanced so far (a restored simulation counts from its snapshot's).
  long steps() const { return steps_; }
  const Problem& problem() const { return *problem_; }
  const Integrator& integrator() const { return *integrator_; }
  const RunStatistics& statistics() const { return integrator_->statistics(); }
  const Collisions& collisions() const { return collisions_; }
  /// The energy balance since the first advance().
  const EnergyBalance& energy() const { return balance_; }
  /// What the last scene step took: its substeps, inner iterations (all substeps together)
  /// and the largest residual the integrator left in any of them (RunStatistics::last_residual).
  /// With self-contact, also its pairs closer than h (the most at any substep's start), its
  /// continuous impulses and impact-zone rounds (all substeps together) and the smallest
  /// separation at any substep's end (+inf without self-contact or without close pairs).
  struct StepReport {
    long substeps = 0, iterations = 0;
    double residual = 0;
    long close_pairs = 0, impulses = 0, zone_rounds = 0;
    double min_separation = std::numeric_limits<double>::infinity();
  };
  const StepReport& last_step() const { return last_step_; }
  /// Called after every scene step with the state and that step's report (last_step());
  /// returning false stops the run after that step.
  using StepCallback = std::function<bool(const State&, const StepReport&)>;
  /// Advances up to `steps` scene steps, calling `after_step` (when given) after each. Returns
  /// the steps taken: fewer when the callback stopped the run. A SolverError propagates as
  /// from advance().
  long run(State& s, long steps, const StepCallback& after_step = {});

  /// Substeps beyond one per scene step, summed over the run.
  long extra_substeps() const { return extra_substeps_; }
  /// The most substeps any one step took.
  long most_substeps() const { return most_substeps_; }
  double collision_seconds() const { return collision_seconds_; }
  /// Nodes put back by the collision safety net (Collisions::project), summed over the run.
  long projections() const { return projections_; }
  /// Smallest signed node-obstacle distance seen after any substep among nodes within the
  /// contact force's reach (+inf while none has been; frames add the exact distance).
  double min_obstacle_distance() const { return min_distance_; }
  /// Whether the scene has self-contact, and what it did so far.
  bool has_self_contact() const { return self_contact_.has_value(); }
  const SelfContactTotals& self_contact() const { return self_totals_; }

 private:
  void advance_with_contact(State& s);
  // Self-contact's pass after the substep from `before` to `s` of length h.
  void resolve_self_contact(const State& before, State& s, double h);

  // Counts a step's work for its bound and its watch. On the heap, so that the integrator's
  // iteration hook stays valid when the simulation moves.
  struct Monitor {
    StepWatch watch;
    long max_work = 0;
    StepPosition at;
    long substep_iterations = 0;
    void begin_substep(long i);
    void iteration();
    void end_substep();
    void check() const;
  };

  std::shared_ptr<const Problem> problem_;
  std::unique_ptr<Monitor> monitor_;
  std::unique_ptr<Integrator> integrator_;
  Collisions collisions_;
  std::optional<SelfContact> self_contact_;
  SelfContactTotals self_totals_;
  ContactSearch search_;
  EnergyBalance balance_;
  bool started_ = false;
  std::vector<char> held_;  // fixed DOFs: the collision safety net leaves them where they are
  double dt_;
  long steps_ = 0;  // scene steps advanced
  StepReport last_step_;
  long extra_substeps_ = 0, most_substeps_ = 1;
  double collision_seconds_ = 0;
  long projections_ = 0;
  double min_distance_;
};

}  // namespace malha
