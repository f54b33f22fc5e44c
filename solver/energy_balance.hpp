#pragma once
// The energy balance of a run (MODEL.md section 6: lagged weights create energy that only a
// balance shows). Over every substep the change of kinetic, elastic and gravitational energy
// must equal the work the other loads, the contacts, the collision safety net and moving fixed
// points did, minus what damping dissipated; what is left is energy the integrator created
// (positive) or removed (negative, numerical damping):
//   residual = dKE + dE_elastic + dE_gravity - W_loads - W_contact - W_net - W_handles + D.
// Work is evaluated as the integrators apply the loads: forces at the substep's start times
// the displacement; dissipation with the mean of the two velocities.
#include <optional>
#include <string>

#include "malha/solver/integrators/integrator.hpp"
#include "malha/solver/problem.hpp"

namespace malha {

/// Energies and work so far (joules, in scene units).
struct EnergyLedger {
  double kinetic = 0, stretch = 0, bending = 0, gravity = 0;  ///< at the current state
  double loads_work = 0;     ///< nodal forces and pressure
  double contact_work = 0;   ///< contact and friction forces
  double net_work = 0;       ///< the collision safety net's corrections
  double handle_work = 0;    ///< fixed points moved along their paths
  double damping_dissipated = 0;
  double residual = 0;       ///< energy the integrator created (> 0) or removed (< 0)
};

class EnergyBalance {
 public:
  EnergyBalance() = default;
  /// Starts the ledger at state `s`. Elastic energies and forces come from `integrator`'s
  /// evaluations (Integrator::elastic_at): what its step computed is not computed again.
  EnergyBalance(std::shared_ptr<const Problem> problem, const State& s, const Integrator& integrator);

  /// After one substep from `before` to `after` under loads F (gravity included) and contact
  /// forces C, both evaluated at `before`.
  void substep(const State& before, const State& after, const Points& F, const Points& C, const Integrator& integrator);
  /// After the safety net (or self-contact) changed the state to `after` (same time): its
  /// work is the change, booked `into` one of the ledger's works.
  void correction(const State& after, const Integrator& integrator, double EnergyLedger::*into = &EnergyLedger::net_work);

  const EnergyLedger& ledger() const { return ledger_; }

  /// Everything the balance carries from step to step (a checkpoint's part of it).
  struct Snapshot {
    EnergyLedger ledger;
    double throughput = 0, least_residual = 0, mechanical_at_least = 0;
  };
  Snapshot snapshot() const { return {ledger_, throughput_, least_residual_, mechanical_at_least_}; }
  void restore(const Snapshot& s) {
    ledger_ = s.ledger;
    throughput_ = s.throughput;
    least_residual_ = s.least_residual;
    mechanical_at_least_ = s.mechanical_at_least;
  }
  /// Whether every elastic term is a potential, so that the residual means what it says
  /// (xi-bending in the paper's form and tension-field stretch have none).
  bool checked() const { return checked_; }
  /// Why the run must be stopped, if the integrator created more energy since its least
  /// created moment than both the surface's whole kinetic and elastic energy then and 1e-3 of
  /// the energy that has flowed through the run (the larger of the two): it is no longer the
  /// scene's physics. Where the balance is not checked (no potential), only energy created beyond
  /// all that flowed through the run counts. nullopt while the balance holds.
  std::optional<std::string> divergence() const;

 private:
  void book_elastic(const ElasticEvaluation& e);
  double mechanical() const { return ledger_.kinetic + ledger_.stretch + ledger_.bending; }

  std::shared_ptr<const Problem> problem_;
  EnergyLedger ledger_;
  bool checked_ = false, handles_move_ = false;
  double throughput_ = 0;        // sum of |work| and |d E_gravity| over the run, plus the start
  double least_residual_ = 0;    // running minimum of the residual
  double mechanical_at_least_ = 0;
};

}  // namespace malha
