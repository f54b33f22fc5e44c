#pragma once
// A physical term of the model (solver/DESIGN.md, terms). Every term gives its energy and
// its force; the elastic terms also give the stiffness each integrator needs: the paper's
// lagged-weight matrix K (eq. 22) and the Hessian of their energy (its positive semi-definite
// projection where the energy is not convex). A new energy is one new Term and its
// finite-difference test (tests/solver/terms/term_test.cpp); no integrator changes.
#include <string>

#include "malha/solver/types.hpp"
#include "malha/solver/terms/block_hessian.hpp"

namespace malha {

class Term {
 public:
  virtual ~Term() = default;
  virtual std::string name() const = 0;
  /// The term's energy at positions R (one row per DOF).
  virtual double energy(const Points& R) const = 0;
  /// Whether force() is exactly -d energy / dR. False for the paper's xi-bending, whose
  /// frozen-normal force has no potential (MODEL.md section 6); its energy() is then MODEL.md's
  /// energy expression, reported but not differentiated.
  virtual bool is_potential() const = 0;
  /// Whether the energy balance holds this term to its residual (EnergyBalance::checked):
  /// a potential, or a force that is the gradient of its energy with something frozen that
  /// turns slowly (the bending energy's normals: the balance charges that to the residual,
  /// second order in the step).
  virtual bool balances() const { return is_potential(); }
  /// Adds the term's force at R to F (rows x 3).
  virtual void add_force(const Points& R, Points& F) const = 0;
};

/// A term of the surface's internal elastic energy, assembled on the scalar pattern that the
/// elastic model shares among its terms (one entry per DOF pair, the same for x, y and z).
class ElasticTerm : public Term {
 public:
  /// Every (row, col) of the scalar pattern this term can fill, appended to `entries`.
  virtual void pattern_entries(std::vector<std::pair<int, int>>& entries) const = 0;
  /// Precomputes where the term writes in the final pattern (called once, after every term
  /// has given its entries).
  virtual void bind(const SparseMatrix& pattern) = 0;
  /// The paper's lagged-weight matrix (eq. 22): adds K_term(R) to `values` (pattern order),
  /// with K_term(R) R - b(R) = -force(R), b the lagged load below (zero for stretch, whose
  /// force is K(R) R; the bending energy and the hinges give a constant K and the rest as b).
  virtual void add_lagged_stiffness(const Points& R, double* values) const = 0;
  /// The part of the force the lagged matrix leaves out, at R: the paper's scheme solves
  /// (K(R_t) + M/dt^2 + ...) R_{t+dt} = F + b(R_t) + ..., so that -K(R) R + b(R) = force(R).
  /// Zero (nothing added) for terms whose force is K(R) R.
  virtual void add_lagged_load(const Points& R, Points& b) const {
    (void)R;
    (void)b;
  }

  // What implicit integrators use: the term's energy, gradient and Hessian with whatever the
  // term holds fixed over one step (the bending term: its rows' normals at the step's start)
  // frozen, so that a step's potential is exactly the function whose gradient and Hessian
  // Newton's method sees.
  /// The state frozen over a step that starts at R (empty for terms that freeze nothing).
  virtual Points freeze(const Points& R) const {
    (void)R;
    return Points();
  }
  virtual double step_energy(const Points& R, const Points& frozen) const {
    (void)frozen;
    return energy(R);
  }
  /// Adds d step_energy / dR (minus the force) to G.
  virtual void add_step_gradient(const Points& R, const Points& frozen, Points& G) const {
    (void)frozen;
    Points F = Points::Zero(R.rows(), 3);
    add_force(R, F);
    G -= F;
  }
  /// step_energy and add_step_gradient at once (terms override it to share the differences
  /// both need: quasi-Newton's line search evaluates both at every trial point).
  virtual double add_step_energy_and_gradient(const Points& R, const Points& frozen, Points& G) const {
    add_step_gradient(R, frozen, G);
    return step_energy(R, frozen);
  }
  /// Adds to `values` (pattern order) a constant scalar matrix near this term's Hessian at
  /// the rest positions, the same for x, y and z and positive semi-definite: what the
  /// quasi-Newton integrator factors once as its initial Hessian. The lagged matrix at rest by
  /// default (constant for the bending energy and the hinges).
  virtual void add_rest_stiffness(const Points& rest, double* values) const { add_lagged_stiffness(rest, values); }
  /// Whether add_hessian is available (a term without a potential has no Hessian).
  virtual bool has_hessian() const = 0;
  /// Why an implicit integrator (`integrator`, its name) cannot take this term, in the scene's
  /// words: what integrator_refusal() says for a term without a Hessian.
  virtual std::string without_hessian(const std::string& integrator) const {
    return "the " + integrator + " integrator needs the Hessian of every term, and " + name() + " has none";
  }
  /// Adds the Hessian of step_energy() at R, projected onto the positive semi-definite
  /// matrices where it is not, to H.
  virtual void add_hessian(const Points& R, const Points& frozen, BlockHessian& H) const = 0;
};

}  // namespace malha
