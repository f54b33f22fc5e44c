#pragma once
// Self-contact of the deforming surface (its own points, edges and triangles): a pass after
// every substep of every integrator that takes the substep's motion from X0 to X1 and changes
// it so that no two elements that share no node come closer than half the thickness h at any
// time of the straight-line motion, in three stages (Bridson, Fedkiw and Anderson 2002;
// Harmon et al. 2008):
//   1. repulsion: pairs closer than h at X0 lose their approaching velocity (an inelastic
//      impulse, with Coulomb friction) and leave separating at a tenth of their overlap per
//      substep;
//   2. continuous impulses: pairs whose motion brings them within h / 2 (proximity.hpp's
//      conservative advancement) lose their approaching velocity at that moment, a few rounds;
//   3. impact zones: the nodes of pairs that still approach are merged into zones that move
//      rigidly (their momentum and angular momentum kept), until none approaches. A rigid
//      motion that is linear in time never brings two of its points closer, so this ends,
//      at worst with every node of the surface in one zone. A zone that holds a fixed point
//      stays where it was; where its fixed points move, the zones may not succeed within
//      their bound, and then the step fails (SolverError naming the elements).
// The velocity changes apply to both the substep's mean velocity (X1 - X0) / dt and the
// integrator's end velocity; fixed points never move. Rigid solids among the elements (mesh
// obstacles' faces, surface_pairs.hpp) have no mass, their own friction, and follow their own
// motion: a zone that holds one solid's nodes (and no fixed point) moves with that solid.
//
// The broad phase runs only when the surface has moved: the pass keeps the pairs closer than
// 2 h at some configuration (a Verlet list), and while no node is more than h / 2 from where it
// was then (after one translation common to all), no other pair can be closer than h (each
// element's points moved at most h / 2 relative to the other's), at the configurations
// themselves or anywhere on the straight path between two of them.
#include <cstdint>
#include <limits>
#include <vector>

#include "malha/solver/contact/surface_pairs.hpp"

namespace malha {

/// A scene's "self_collision".
struct SelfContactParameters {
  double thickness = 0;  ///< h: the gap contact keeps; the guarantee is h / 2
  double friction = 0;   ///< Coulomb coefficient
  int impulse_rounds = 8;      ///< continuous-impulse rounds before impact zones
  int max_zone_rounds = 200;   ///< impact-zone rounds before the step fails
  /// Fraction of h below which no two elements come at any step's end.
  static constexpr double kGuarantee = 0.5;
};

/// What one pass did.
struct SelfContactReport {
  long close_pairs = 0;      ///< pairs closer than h at the substep's start
  long impulses = 0;         ///< continuous impulses applied
  long zone_rounds = 0;      ///< impact-zone rounds
  long zone_nodes = 0;       ///< nodes in impact zones
  long broad_phases = 0;     ///< element-pair searches the pass ran
  /// Smallest distance between elements sharing no node at the substep's end, among pairs
  /// closer than h (+inf when none is).
  double min_separation = std::numeric_limits<double>::infinity();
};

/// A solid's displacement over a substep as [A | b]: x(t1) - x(t0) = A x(t0) + b.
using SolidStep = Eigen::Matrix<double, 3, 4>;

/// One pair in contact: its closest points and unit normal (from the second element toward
/// the first) at the configuration it was found in.
struct SelfContactContact {
  ElementPair pair;
  PairGeometry geometry;
  Vec3 normal;
};

class SelfContact {
 public:
  SelfContact() = default;
  /// `inverse_mass` per node, 0 for fixed points; a solid's nodes are given 0 whatever it says.
  SelfContact(SurfaceElements elements, const SelfContactParameters& parameters, Eigen::VectorXd inverse_mass);

  const SelfContactParameters& parameters() const { return parameters_; }
  const SurfaceElements& elements() const { return elements_; }

  /// Changes the substep's end positions X1 and velocities V1 (from X0, over dt) as the
  /// header says; `solids` holds each solid's step (none: they stay). Throws SolverError when
  /// the impact zones do not resolve.
  SelfContactReport filter(const Points& X0, Points& X1, Points& V1_out, double dt, const std::vector<SolidStep>& solids = {});

  /// Smallest distance at X between elements sharing no node, among those within `reach`
  /// (+inf when none is), with the pair's nodes.
  struct Closest {
    double distance = std::numeric_limits<double>::infinity();
    ElementPair pair{};
  };
  Closest closest(const Points& X, double reach) const;
  /// Per DOF: the distance at X from its elements to the nearest element sharing no node with
  /// them, where that is below h; h elsewhere (a field to colour by).
  Eigen::VectorXd separation_field(const Points& X) const;

 private:
  using Contact = SelfContactContact;
  std::vector<Contact> close_pairs(const Points& X, double reach) const;
  bool near_list_holds(const Points& X) const;
  const std::vector<ElementPair>& near_pairs(const Points& X);
  void repel(const Points& X0, Points& D, Points& V1, double dt, SelfContactReport& report);
  std::vector<Contact> approaching(const Points& X0, const Points& D);
  bool apply_impulse(const Contact& c, Points& D, Points& V1, double dt, double target) const;
  void end_pass(const Points& X1);
  bool inside_free_zone(const ElementPair& p);  // all four nodes in one zone without fixed points
  void rigid_zones(const std::vector<Contact>& hits, const Points& X0, Points& D, Points& V1, double dt,
                   const std::vector<SolidStep>& solids, SelfContactReport& report);
  /// A held zone's motion: its one solid's step, or none (zero) with a fixed point or two solids.
  SolidStep carrier(const std::vector<std::uint32_t>& zone, const std::vector<SolidStep>& solids) const;
  std::string describe(const ElementPair& p) const;

  SurfaceElements elements_;
  SelfContactParameters parameters_;
  Eigen::VectorXd inverse_mass_;
  std::vector<std::uint32_t> zone_;  // impact zones, as a union-find over nodes
  std::vector<ElementPair> near_;    // pairs closer than 2 h at near_at_
  Points near_at_;
  std::vector<Contact> last_close_;  // close_pairs(last_end_, h): the next pass's start
  Points last_end_;
  long broad_phases_ = 0;  // this pass's
};

}  // namespace malha
