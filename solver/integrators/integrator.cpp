#include "malha/solver/integrators/integrator.hpp"

#include "malha/solver/integrators/implicit_newton.hpp"
#include "malha/solver/integrators/paper_scheme.hpp"
#include "malha/solver/integrators/quasi_newton.hpp"
#include "malha/solver/integrators/symplectic_euler.hpp"

namespace malha {

const ElasticEvaluation& Integrator::elastic_at(const Points& R, bool force) const {
  force = force || evaluates_force_;
  for (int k : {newest_, 1 - newest_}) {
    ElasticEvaluation& e = evaluated_[k];
    if (e.at(R) && (e.has_force || !force)) {
      newest_ = k;
      return e;
    }
  }
  newest_ = 1 - newest_;  // the older one goes
  evaluated_model_.evaluate(R, force, evaluated_[newest_]);
  return evaluated_[newest_];
}

std::optional<OptionRefusal> integrator_refusal(const Problem& p, const IntegratorOptions& o) {
  if (o.constraints == ConstraintMethod::paper_rows && requires_symmetric(o.solver))
    return OptionRefusal{"solver", "'" + to_string(o.solver) +
                                       "' needs a symmetric matrix, but paper_rows makes it unsymmetric: use umfpack or eigen-lu"};
  if (o.kind == IntegratorKind::explicit_euler) {
    if (o.constraints != ConstraintMethod::elimination)
      return OptionRefusal{"constraints", "the explicit integrator puts fixed points on their paths; paper_rows are rows of a system it never solves"};
  } else if (o.kind != IntegratorKind::paper) {
    // Every term the model holds, in its order: each says why it has no Hessian.
    const std::string name = to_string(o.kind);
    for (const ElasticTerm* t : p.elastic->terms())
      if (!t->has_hessian()) return OptionRefusal{"integrator", t->without_hessian(name)};
    if (o.constraints != ConstraintMethod::elimination)
      return OptionRefusal{"integrator", "the " + name + " integrator holds fixed points by elimination, not paper_rows"};
  }
  return std::nullopt;
}

void check_integrator_inputs(const Problem& p, const IntegratorOptions& o) {
  const auto n = static_cast<Eigen::Index>(p.num_dofs());
  if (!(o.dt > 0)) throw Error("time step dt must be > 0");
  if (p.mass.size() != n || p.damping.size() != n) throw Error("mass and damping need one value per DOF");
  if (!(p.mass.minCoeff() > 0)) throw Error("every DOF needs a positive mass (a vertex with no area and no density?)");
  if (!(p.damping.minCoeff() >= 0)) throw Error("damping must be >= 0");
  if (p.fixed.size() >= p.num_dofs()) throw Error("every vertex is fixed: nothing to simulate");
  if (const std::optional<OptionRefusal> r = integrator_refusal(p, o)) throw Error(r->key + ": " + r->what);
}

std::unique_ptr<Integrator> make_integrator(std::shared_ptr<const Problem> problem, const IntegratorOptions& options) {
  if (options.kind == IntegratorKind::implicit) return std::make_unique<ImplicitNewton>(std::move(problem), options);
  if (options.kind == IntegratorKind::quasi_newton) return std::make_unique<QuasiNewton>(std::move(problem), options);
  if (options.kind == IntegratorKind::explicit_euler) return std::make_unique<SymplecticEuler>(std::move(problem), options);
  if (options.kind == IntegratorKind::paper) return std::make_unique<PaperScheme>(std::move(problem), options);
  // A kind added to IntegratorKind without its integrator here, or a value cast from elsewhere:
  // never run another method in its place.
  throw Error("integrator: kind " + std::to_string(static_cast<int>(options.kind)) + " has no integrator");
}

}  // namespace malha
