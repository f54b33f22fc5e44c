#pragma once
// Contact forces between the deforming surface's nodes and rigid obstacles, Coulomb friction,
// and the step subdivision near contact that keeps nodes from tunnelling (MODEL.md 4.3).
// The nearest-sample search is the expensive part: it runs once per substep (ContactSearch)
// and serves the substep size, the forces and the safety net alike.
#include <vector>

#include "malha/solver/contact/obstacle.hpp"

namespace malha {

/// Every node's nearest sample of every obstacle at one configuration (R, t).
class ContactSearch {
 public:
  /// Searches all nodes.
  void update(const std::vector<Obstacle>& obstacles, const Points& R, double t);
  /// Searches again the nodes that moved since update() (R is their new configuration).
  void refresh(const std::vector<Obstacle>& obstacles, const Points& R, const std::vector<Eigen::Index>& nodes);
  /// Whether the search describes exactly this configuration.
  bool matches(const Points& R, double t) const { return t == t_ && R.rows() == R_.rows() && R == R_; }
  const SampleContact& at(std::size_t obstacle, Eigen::Index node) const {
    return contacts_[obstacle][static_cast<std::size_t>(node)];
  }

 private:
  std::vector<std::vector<SampleContact>> contacts_;
  Points R_;
  double t_ = 0;
};

class Collisions {
 public:
  Collisions() = default;
  explicit Collisions(std::vector<Obstacle> obstacles);
  bool empty() const { return obstacles_.empty(); }
  const std::vector<Obstacle>& obstacles() const { return obstacles_; }
  bool needs_normals() const;

  /// Contact and friction forces at positions R, velocities V, time t, from a search at (R, t).
  /// `F_other` are the other external forces this step (friction holds against their
  /// tangential part too); `normals` are the surface's vertex normals (only read by
  /// Terzopoulos's force).
  Points forces(const Points& R, const Points& V, const Eigen::VectorXd& mass, const Points& F_other,
                const Points& normals, double t, double dt, const ContactSearch& search) const;
  /// The same, searching itself.
  Points forces(const Points& R, const Points& V, const Eigen::VectorXd& mass, const Points& F_other,
                const Points& normals, double t, double dt) const;

  /// How many substeps a step of length dt needs: near an obstacle no node may travel more
  /// than a quarter of epsilon in one substep (so it meets the sample spheres instead of
  /// passing them) and the contact force's stiffness must stay resolved. `accel` bounds the
  /// acceleration from other forces (gravity). `search` is at (R, t). Not capped here (at most
  /// 1e9): the simulation refuses more than its problem's max_substeps.
  long substeps(const Points& R, const Points& V, double accel, double t, double dt, const ContactSearch& search) const;

  /// The safety net behind the penalty force: a node that came within epsilon / 4 of an
  /// obstacle's sampled surface (measured along the nearest sample's normal, on the outside of
  /// a closed obstacle and on the side it came from of a plate) is put back at epsilon / 4 and
  /// loses its approaching velocity. Only nodes within the contact force's reach of a sample
  /// are seen (the search is local): the substeps keep a node that comes from outside from
  /// getting deeper than that, but a node placed or carried deep inside is not found. The penalty
  /// force's work is bounded where a node aims between samples, so without this a fast enough
  /// node slips through a thin plate. `search` is at (R, t) on entry and is brought up to date
  /// for the nodes put back. Returns how many nodes were put back, and lowers `min_distance` to
  /// the smallest signed distance of a node within reach afterwards. Nodes with `held[i]` set
  /// (fixed points) are never moved.
  long project(Points& R, Points& V, const Points& R_before, double t, double dt, const std::vector<char>& held,
               double& min_distance, ContactSearch& search) const;

  /// Smallest signed distance of a node to an obstacle surface (negative: inside), over all
  /// nodes (an unbounded search: for reports, not for every substep).
  double min_distance(const Points& R, double t) const;

 private:
  std::vector<Obstacle> obstacles_;
};

}  // namespace malha
