#include "malha/solver/contact/self_contact.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <tuple>

#include "malha/solver/contact/collect_impl.hpp"
#include "malha/solver/state.hpp"

namespace malha {

namespace {

constexpr double kRepulsionRate = 0.1;

// Contacts are applied one after another, so their order decides the bits: one order by the
// pair's kind and nodes, whichever list or search found them (a resumed run has no list yet).
void sort_canonically(std::vector<SelfContactContact>& contacts) {
  std::sort(contacts.begin(), contacts.end(), [](const SelfContactContact& a, const SelfContactContact& b) {
    return std::tie(a.pair.kind, a.pair.nodes) < std::tie(b.pair.kind, b.pair.nodes);
  });
}

// sum_i w_i X_i over the pair's nodes.
Vec3 combine(const ElementPair& p, const std::array<double, 4>& w, const Points& X) {
  Vec3 s = Vec3::Zero();
  for (int i = 0; i < 4; ++i) s += w[i] * X.row(p.nodes[i]).transpose();
  return s;
}

}  // namespace

SelfContact::SelfContact(SurfaceElements elements, const SelfContactParameters& parameters, Eigen::VectorXd inverse_mass)
    : elements_(std::move(elements)), parameters_(parameters), inverse_mass_(std::move(inverse_mass)) {
  if (static_cast<std::size_t>(inverse_mass_.size()) != elements_.num_nodes())
    throw Error("self-contact: " + std::to_string(inverse_mass_.size()) + " inverse masses for " +
                std::to_string(elements_.num_nodes()) + " nodes (the surface's DOFs and the solids' vertices)");
  for (std::uint32_t v = 0; v < elements_.num_nodes(); ++v)
    if (elements_.solid_of(v) >= 0) inverse_mass_[v] = 0;
}

std::string SelfContact::describe(const ElementPair& p) const {
  const auto name = [&](int i) { return elements_.node_name(p.nodes[static_cast<std::size_t>(i)]); };
  if (p.kind == PairKind::point_triangle)
    return name(0) + " and the triangle of " + name(1) + ", " + name(2) + ", " + name(3);
  return "the edge of " + name(0) + ", " + name(1) + " and the edge of " + name(2) + ", " + name(3);
}

// Distances between elements change only with the nodes' motion relative to each other: the
// list holds while every node is within h / 2 of where it was plus one common translation
// (the mean), so a falling or carried surface keeps its list.
bool SelfContact::near_list_holds(const Points& X) const {
  if (near_at_.rows() != X.rows()) return false;
  const double slack = parameters_.thickness / 2;
  const Points moved = X - near_at_;
  const Eigen::RowVector3d common = moved.colwise().mean();
  return (moved.rowwise() - common).rowwise().squaredNorm().maxCoeff() <= slack * slack;
}

const std::vector<ElementPair>& SelfContact::near_pairs(const Points& X) {
  if (near_list_holds(X)) return near_;
  const double reach = 2 * parameters_.thickness;
  const std::vector<ElementPair> candidates = elements_.candidates(X, X, reach);
  near_ = contact_detail::collect<ElementPair>(candidates.size(), [&](std::size_t i, std::vector<ElementPair>& out) {
    if (malha::closest(candidates[i].kind, positions(candidates[i], X)).distance < reach) out.push_back(candidates[i]);
  });
  near_at_ = X;
  ++broad_phases_;
  return near_;
}

std::vector<SelfContact::Contact> SelfContact::close_pairs(const Points& X, double reach) const {
  // The list covers X only for reach <= h; a probe without one searches.
  const bool listed = reach <= parameters_.thickness && near_list_holds(X);
  std::vector<ElementPair> searched;
  if (!listed) searched = elements_.candidates(X, X, reach);
  const std::vector<ElementPair>& pairs = listed ? near_ : searched;
  std::vector<Contact> out = contact_detail::collect<Contact>(pairs.size(), [&](std::size_t i, std::vector<Contact>& found) {
    const ElementPair& p = pairs[i];
    const PairGeometry g = malha::closest(p.kind, positions(p, X));
    if (!(g.distance < reach)) return;
    const Vec3 separation = combine(p, g.weights, X);
    found.push_back({p, g, g.distance > 0 ? Vec3(separation / g.distance) : Vec3::Zero()});
  });
  sort_canonically(out);
  return out;
}

SelfContact::Closest SelfContact::closest(const Points& X, double reach) const {
  Closest best;
  for (const Contact& c : close_pairs(X, reach))
    if (c.geometry.distance < best.distance) best = {c.geometry.distance, c.pair};
  return best;
}

Eigen::VectorXd SelfContact::separation_field(const Points& X) const {
  Eigen::VectorXd out = Eigen::VectorXd::Constant(X.rows(), parameters_.thickness);
  for (const Contact& c : close_pairs(X, parameters_.thickness))
    for (std::uint32_t v : c.pair.nodes) out[v] = std::min(out[v], c.geometry.distance);
  return out;
}

// Raises the pair's relative normal velocity (of the substep's mean motion D / dt) to at
// least `target`, then takes Coulomb friction out of its tangential part with the normal
// impulse as the bound. Every node moves by its weight over its mass; fixed points (inverse
// mass 0) do not. Returns whether anything changed.
bool SelfContact::apply_impulse(const Contact& c, Points& D, Points& V1, double dt, double target) const {
  const ElementPair& p = c.pair;
  const std::array<double, 4>& w = c.geometry.weights;
  double s = 0;
  for (int i = 0; i < 4; ++i) s += w[i] * w[i] * inverse_mass_[p.nodes[i]];
  if (!(s > 0) || c.normal.squaredNorm() == 0) return false;
  const Vec3 u = combine(p, w, D) / dt;
  const double un = u.dot(c.normal);
  if (!(un < target)) return false;
  const double normal_change = target - un;
  Vec3 change = normal_change * c.normal;
  const Vec3 tangential = u - un * c.normal;
  const double slip = tangential.norm();
  const double mu = elements_.friction(p, parameters_.friction);
  if (slip > 0 && mu > 0) change -= std::min(slip, mu * normal_change) / slip * tangential;
  for (int i = 0; i < 4; ++i) {
    const Eigen::RowVector3d dv = (w[i] * inverse_mass_[p.nodes[i]] / s) * change.transpose();
    D.row(p.nodes[i]) += dt * dv;
    V1.row(p.nodes[i]) += dv;
  }
  return true;
}

void SelfContact::repel(const Points& X0, Points& D, Points& V1, double dt, SelfContactReport& report) {
  const double h = parameters_.thickness;
  near_pairs(X0);
  const bool known = last_end_.rows() == X0.rows() && last_end_ == X0;
  const std::vector<Contact> contacts = known ? std::move(last_close_) : close_pairs(X0, h);
  last_end_.resize(0, 3);  // taken: a retry from X0 searches again
  report.close_pairs = static_cast<long>(contacts.size());
  // Each pair leaves separating at a tenth of its overlap per substep (Bridson et al.'s cap on
  // the repulsion spring): a velocity, not a change of position, so that a node pressed
  // between the surface and an obstacle is slowed by the obstacle's force instead of being
  // put inside its reach.
  for (const Contact& c : contacts) apply_impulse(c, D, V1, dt, kRepulsionRate * (h - c.geometry.distance) / dt);
}

std::vector<SelfContact::Contact> SelfContact::approaching(const Points& X0, const Points& D) {
  const double delta = SelfContactParameters::kGuarantee * parameters_.thickness;
  const Points X1 = X0 + D;
  const bool listed = near_list_holds(X0) && near_list_holds(X1);
  if (!listed) ++broad_phases_;
  std::vector<ElementPair> searched;
  if (!listed) searched = elements_.candidates(X0, X1, delta);
  const std::vector<ElementPair>& pairs = listed ? near_ : searched;
  std::vector<Contact> hits = contact_detail::collect<Contact>(pairs.size(), [&](std::size_t k, std::vector<Contact>& found) {
    const ElementPair& p = pairs[k];
    // The list holds more than the search would: the same box test keeps the same pairs, so
    // a resumed run (whose list is new) finds what an uninterrupted one does.
    if (listed && !SurfaceElements::boxes_meet(p, X0, X1, delta)) return;
    const std::array<Vec3, 4> x = positions(p, X0), dx = positions(p, D);
    const std::optional<double> t = approach_time(p.kind, x, dx, delta);
    if (!t) return;
    std::array<Vec3, 4> y;
    for (int i = 0; i < 4; ++i) y[i] = x[i] + *t * dx[i];
    const PairGeometry g = malha::closest(p.kind, y);
    Vec3 separation = Vec3::Zero();
    for (int i = 0; i < 4; ++i) separation += g.weights[i] * y[i];
    const Vec3 normal = g.distance > 0 ? Vec3(separation / g.distance) : Vec3::Zero();
    // A pair already within h / 2 (advancement says 0) counts only while it approaches: one
    // leaving is what repulsion made it do.
    if (*t == 0 && combine(p, g.weights, D).dot(normal) >= 0) return;
    found.push_back({p, g, normal});
  });
  sort_canonically(hits);
  return hits;
}

bool SelfContact::inside_free_zone(const ElementPair& p) {
  std::uint32_t root = p.nodes[0];
  while (zone_[root] != root) root = zone_[root];
  for (std::uint32_t v : p.nodes) {
    if (inverse_mass_[v] == 0) return false;
    std::uint32_t r = v;
    while (zone_[r] != r) r = zone_[r];
    if (r != root) return false;
  }
  return true;
}

// Every zone of two or more nodes moves rigidly over the substep: its mean velocity becomes
// the rigid velocity with the zone's momentum and angular momentum about its centre of mass.
void SelfContact::rigid_zones(const std::vector<Contact>& hits, const Points& X0, Points& D, Points& V1, double dt,
                              const std::vector<SolidStep>& solids, SelfContactReport& report) {
  auto find = [&](std::uint32_t v) {
    while (zone_[v] != v) v = zone_[v] = zone_[zone_[v]];
    return v;
  };
  for (const Contact& c : hits)
    for (int i = 1; i < 4; ++i) {
      const std::uint32_t a = find(c.pair.nodes[0]), b = find(c.pair.nodes[i]);
      if (a != b) zone_[std::max(a, b)] = std::min(a, b);
    }
  std::vector<std::vector<std::uint32_t>> zones(zone_.size());
  for (std::uint32_t v = 0; v < zone_.size(); ++v) zones[find(v)].push_back(v);
  long nodes = 0;
  for (const std::vector<std::uint32_t>& z : zones) {
    if (z.size() < 2) continue;
    nodes += static_cast<long>(z.size());
    const bool held = std::any_of(z.begin(), z.end(), [&](std::uint32_t v) { return inverse_mass_[v] == 0; });
    double m = 0;
    Vec3 xc = Vec3::Zero(), vc = Vec3::Zero();
    for (std::uint32_t v : z) {
      if (held) break;
      const double mv = 1 / inverse_mass_[v];
      m += mv;
      xc += mv * X0.row(v).transpose();
      vc += mv * D.row(v).transpose() / dt;
    }
    Vec3 omega = Vec3::Zero();
    const SolidStep carried = held ? carrier(z, solids) : SolidStep::Zero();
    if (!held) {
      xc /= m;
      vc /= m;
      Vec3 L = Vec3::Zero();
      Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
      for (std::uint32_t v : z) {
        const double mv = 1 / inverse_mass_[v];
        const Vec3 r = X0.row(v).transpose() - xc;
        L += mv * r.cross(Vec3(D.row(v).transpose() / dt - vc));
        I += mv * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
      }
      // Collinear nodes have no inertia about their line: the least-squares omega.
      omega = I.completeOrthogonalDecomposition().solve(L);
    }
    for (std::uint32_t v : z) {
      if (held && inverse_mass_[v] == 0) continue;
      const Vec3 r = X0.row(v).transpose() - xc;
      const Vec3 x = X0.row(v).transpose();
      const Eigen::RowVector3d d = held ? Eigen::RowVector3d((carried.leftCols<3>() * x + carried.col(3)).transpose())
                                        : Eigen::RowVector3d(dt * (vc + omega.cross(r)).transpose());
      V1.row(v) += (d - D.row(v)) / dt;
      D.row(v) = d;
    }
  }
  report.zone_nodes = nodes;
}

// A zone held by one solid's nodes moves as that solid does, so that contact with a moving
// obstacle resolves; with a fixed point in it, or two solids, it stays where it was (and may
// not resolve while what holds it moves).
SolidStep SelfContact::carrier(const std::vector<std::uint32_t>& zone, const std::vector<SolidStep>& solids) const {
  int solid = -1;
  for (std::uint32_t v : zone) {
    if (inverse_mass_[v] != 0) continue;
    const int k = elements_.solid_of(v);
    if (k < 0 || (solid >= 0 && k != solid)) return SolidStep::Zero();
    solid = k;
  }
  return solid >= 0 && static_cast<std::size_t>(solid) < solids.size() ? solids[static_cast<std::size_t>(solid)]
                                                                       : SolidStep::Zero();
}

// The close pairs at the pass's end, where the next pass starts. (Passing the listed pairs'
// distances there on to the next pass's times of approach saved nothing measurable: 37.5
// against 37.9 ms a step on bench_self_contact's mesh floor.)
void SelfContact::end_pass(const Points& X1) {
  last_close_ = contact_detail::collect<Contact>(near_.size(), [&](std::size_t i, std::vector<Contact>& close) {
    const ElementPair& p = near_[i];
    const PairGeometry g = malha::closest(p.kind, positions(p, X1));
    if (!(g.distance < parameters_.thickness)) return;
    const Vec3 separation = combine(p, g.weights, X1);
    close.push_back({p, g, g.distance > 0 ? Vec3(separation / g.distance) : Vec3::Zero()});
  });
  sort_canonically(last_close_);
  last_end_ = X1;
}

SelfContactReport SelfContact::filter(const Points& X0, Points& X1, Points& V1_out, double dt,
                                      const std::vector<SolidStep>& solids) {
  SelfContactReport report;
  broad_phases_ = 0;
  if (!X1.allFinite() || !V1_out.allFinite())
    throw SolverError("self-contact: the step left positions or velocities that are not finite");
  // Changed only once the pass succeeds: a step that fails leaves the integrator's state whole.
  Points V1 = V1_out;
  Points D = X1 - X0;
  repel(X0, D, V1, dt, report);
  std::vector<Contact> hits = approaching(X0, D);
  // A caught pair leaves separating as a close pair does: stopped dead it would end just
  // above h / 2, where the next step's conservative advancement can no longer tell it from
  // an approaching one.
  const double h = parameters_.thickness;
  for (int round = 0; round < parameters_.impulse_rounds && !hits.empty(); ++round) {
    for (const Contact& c : hits)
      report.impulses += apply_impulse(c, D, V1, dt, kRepulsionRate * std::max(0.0, h - c.geometry.distance) / dt);
    hits = approaching(X0, D);
  }
  if (!hits.empty()) {
    zone_.resize(static_cast<std::size_t>(X0.rows()));
    std::iota(zone_.begin(), zone_.end(), 0u);
    while (!hits.empty()) {
      if (report.zone_rounds == parameters_.max_zone_rounds)
        throw SolverError("self-contact: impact zones did not resolve in " + std::to_string(report.zone_rounds) +
                          " rounds; " + describe(hits.front().pair) + " still come within " +
                          std::to_string(SelfContactParameters::kGuarantee * parameters_.thickness) +
                          " (a zone that holds moving fixed points, or two obstacles, cannot move rigidly: lower dt, "
                          "or raise self_collision.max_zone_rounds)");
      rigid_zones(hits, X0, D, V1, dt, solids, report);
      ++report.zone_rounds;
      hits = approaching(X0, D);
      // A pair inside one free zone moves rigidly, so it does not approach (advancement may
      // still flag it when it starts just above h / 2).
      hits.erase(std::remove_if(hits.begin(), hits.end(), [&](const Contact& c) { return inside_free_zone(c.pair); }),
                 hits.end());
    }
  }
  // The solids' rows stay as given (their D is never changed): X0 + (X1 - X0) need not be X1
  // to the bit, and the next pass's start, placed from the obstacle's pose, must match.
  const auto first_solid = static_cast<Eigen::Index>(elements_.first_solid_node());
  X1.topRows(first_solid) = X0.topRows(first_solid) + D.topRows(first_solid);
  V1_out = V1;
  near_pairs(X1);  // the next pass starts here
  end_pass(X1);
  for (const Contact& c : last_close_) report.min_separation = std::min(report.min_separation, c.geometry.distance);
  report.broad_phases = broad_phases_;
  return report;
}

}  // namespace malha
