#include "malha/solver/energy_balance.hpp"

#include <cmath>
#include <sstream>

namespace malha {

namespace {
double kinetic(const Eigen::VectorXd& m, const Points& V) { return 0.5 * m.dot(V.rowwise().squaredNorm()); }

// The works of one substep from its start and end: the loads' (F less gravity, whose work the
// ledger books as potential), the contact's and the damping's (at the mean velocity), over the
// displacement. One pass with no temporaries: in Eigen's expressions the six arrays of N made
// these a twentieth of an explicit 64^2 step.
struct SubstepWork {
  double loads = 0, contact = 0, damping = 0;
};
SubstepWork substep_work(const Problem& p, const State& before, const State& after, const Points& F, const Points& C) {
  SubstepWork w;
  const Eigen::Index n = after.R.rows();
  const bool contact = C.size() > 0;
  for (Eigen::Index c = 0; c < 3; ++c) {
    const double* r0 = before.R.col(c).data();
    const double* r1 = after.R.col(c).data();
    const double* v0 = before.V.col(c).data();
    const double* v1 = after.V.col(c).data();
    const double* f = F.col(c).data();
    const double g = p.gravity[c];
    for (Eigen::Index i = 0; i < n; ++i) {
      const double dr = r1[i] - r0[i];
      w.loads += (f[i] - p.mass[i] * g) * dr;
      w.damping += p.damping[i] * (0.5 * (v0[i] + v1[i])) * dr;
    }
    if (contact) {
      const double* cc = C.col(c).data();
      for (Eigen::Index i = 0; i < n; ++i) w.contact += cc[i] * (r1[i] - r0[i]);
    }
  }
  return w;
}
}  // namespace

EnergyBalance::EnergyBalance(std::shared_ptr<const Problem> problem, const State& s, const Integrator& integrator)
    : problem_(std::move(problem)) {
  const Problem& p = *problem_;
  checked_ = true;
  for (const ElasticTerm* t : p.elastic->terms()) checked_ = checked_ && t->balances();
  for (const FixedPoint& f : p.fixed.points()) handles_move_ = handles_move_ || f.path.moves();
  ledger_.kinetic = kinetic(p.mass, s.V);
  book_elastic(integrator.elastic_at(s.R, false));
  ledger_.gravity = -(p.mass.transpose() * s.R).dot(p.gravity);
  throughput_ = mechanical();
  mechanical_at_least_ = mechanical();
}

void EnergyBalance::book_elastic(const ElasticEvaluation& e) {
  ledger_.stretch = e.stretch();
  ledger_.bending = e.bending();
}

void EnergyBalance::substep(const State& before, const State& after, const Points& F, const Points& C,
                            const Integrator& integrator) {
  const Problem& p = *problem_;
  const double old_mech = mechanical(), old_gravity = ledger_.gravity;
  ledger_.kinetic = kinetic(p.mass, after.V);
  const ElasticEvaluation& end = integrator.elastic_at(after.R, handles_move_);
  book_elastic(end);
  ledger_.gravity = -(p.mass.transpose() * after.R).dot(p.gravity);
  const auto [loads, contact, damping] = substep_work(p, before, after, F, C);
  double handles = 0;
  if (handles_move_) {
    const Points dR = after.R - before.R;
    const Points v_mean = 0.5 * (before.V + after.V);
    // What the handle must push with for its DOF to follow the path: m a + c v + e - F - C.
    // The elastic force at both ends: the end's just booked, the start's the one the explicit
    // scheme stepped with (the other integrators' is evaluated here).
    const double dt = after.t - before.t;
    const Points& e_end = end.force;
    const Points& e_start = integrator.elastic_at(before.R, true).force;
    for (const FixedPoint& f : p.fixed.points()) {
      const Eigen::Index i = f.dof;
      const Eigen::RowVector3d e = 0.5 * (e_start.row(i) + e_end.row(i));
      Eigen::RowVector3d push = p.mass[i] * (after.V.row(i) - before.V.row(i)) / dt + p.damping[i] * v_mean.row(i) + e - F.row(i);
      if (C.size()) push -= C.row(i);
      handles += push.dot(dR.row(i));
    }
  }
  ledger_.loads_work += loads;
  ledger_.contact_work += contact;
  ledger_.handle_work += handles;
  ledger_.damping_dissipated += damping;
  ledger_.residual += (mechanical() - old_mech) + (ledger_.gravity - old_gravity) - loads - contact - handles + damping;
  throughput_ += std::abs(loads) + std::abs(contact) + std::abs(handles) + std::abs(damping) + std::abs(ledger_.gravity - old_gravity);
  if (ledger_.residual < least_residual_) {
    least_residual_ = ledger_.residual;
    mechanical_at_least_ = mechanical();
  }
}

void EnergyBalance::correction(const State& after, const Integrator& integrator, double EnergyLedger::*into) {
  const Problem& p = *problem_;
  const double old = mechanical() + ledger_.gravity;
  ledger_.kinetic = kinetic(p.mass, after.V);
  book_elastic(integrator.elastic_at(after.R, false));
  ledger_.gravity = -(p.mass.transpose() * after.R).dot(p.gravity);
  const double w = mechanical() + ledger_.gravity - old;  // the net's work, by definition
  ledger_.*into += w;
  throughput_ += std::abs(w);
}

std::optional<std::string> EnergyBalance::divergence() const {
  const double created = ledger_.residual - least_residual_;
  // Without a potential (the paper's xi-bending, tension-field stretch) the force is not the
  // energy's gradient and some residual is the model's, not the integrator's: only a gross
  // excess stops the run, energy created beyond all the energy that ever flowed through it (a
  // sheet that blew up to several times its size and settled there, which no other test sees).
  const double allowance = checked_ ? std::max(mechanical_at_least_, 1e-3 * throughput_) : std::max(mechanical_at_least_, throughput_);
  if (!(created > allowance) && std::isfinite(created)) return std::nullopt;
  std::ostringstream why;
  why << "the energy balance shows " << created << " J created by the integrator that no work explains, more than the "
      << allowance << (checked_ ? " J of motion and deformation the surface had" : " J that flowed through the run (the model has no potential, so only a gross excess counts)")
      << ": the run diverged (try a smaller dt or the implicit integrator)";
  return why.str();
}

}  // namespace malha
