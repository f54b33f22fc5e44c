#include "malha/solver/contact/collision.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace malha {

Collisions::Collisions(std::vector<Obstacle> obstacles) : obstacles_(std::move(obstacles)) {}

bool Collisions::needs_normals() const {
  for (const Obstacle& o : obstacles_)
    if (o.parameters().force == ContactForce::terzopoulos) return true;
  return false;
}

void ContactSearch::update(const std::vector<Obstacle>& obstacles, const Points& R, double t) {
  contacts_.resize(obstacles.size());
  for (std::size_t k = 0; k < obstacles.size(); ++k) {
    contacts_[k].resize(static_cast<std::size_t>(R.rows()));
    for (Eigen::Index i = 0; i < R.rows(); ++i) contacts_[k][static_cast<std::size_t>(i)] = obstacles[k].nearest(R.row(i).transpose(), t);
  }
  R_ = R;
  t_ = t;
}

void ContactSearch::refresh(const std::vector<Obstacle>& obstacles, const Points& R, const std::vector<Eigen::Index>& nodes) {
  for (const Eigen::Index i : nodes) {
    for (std::size_t k = 0; k < obstacles.size(); ++k)
      contacts_[k][static_cast<std::size_t>(i)] = obstacles[k].nearest(R.row(i).transpose(), t_);
    R_.row(i) = R.row(i);
  }
}

Points Collisions::forces(const Points& R, const Points& V, const Eigen::VectorXd& mass, const Points& F_other,
                          const Points& normals, double t, double dt) const {
  ContactSearch search;
  search.update(obstacles_, R, t);
  return forces(R, V, mass, F_other, normals, t, dt, search);
}

Points Collisions::forces(const Points& R, const Points& V, const Eigen::VectorXd& mass, const Points& F_other,
                          const Points& normals, double t, double dt, const ContactSearch& search) const {
  Points F = Points::Zero(R.rows(), 3);
  for (std::size_t k = 0; k < obstacles_.size(); ++k) {
    const Obstacle& o = obstacles_[k];
    const ContactParameters& p = o.parameters();
    const double lambda = p.decay_length(), tail = std::exp(-p.cutoff_decays);
    for (Eigen::Index i = 0; i < R.rows(); ++i) {
      const Eigen::Vector3d r = R.row(i).transpose();
      double magnitude = 0;
      Eigen::Vector3d n;
      if (p.force != ContactForce::terzopoulos) {
        const SampleContact& c = search.at(k, i);
        if (!c.found) continue;
        // Saturate once the node reaches a sample's centre: deeper makes no sense and would overflow.
        magnitude = mass[i] * p.strength * (std::exp(std::min(-c.gap, p.epsilon) / lambda) - tail);
        n = c.direction;
      } else {
        const std::optional<double> h = o.implicit(r, t);
        if (!h) continue;
        const double gap = *h - p.epsilon;
        if (gap > p.cutoff()) continue;
        // Terzopoulos: along the deformable surface's own normal, whichever way it points.
        magnitude = mass[i] * p.strength * (std::exp(std::min(-gap, p.epsilon) / lambda) - tail);
        n = normals.row(i).transpose();
        if (n.squaredNorm() == 0) continue;
      }
      if (magnitude <= 0) continue;
      Eigen::Vector3d f = magnitude * n;
      if (p.friction > 0) {
        // Coulomb: the tangential force that would stop the relative sliding this step,
        // limited to friction * normal force.
        const Eigen::Vector3d v_rel = V.row(i).transpose() - o.velocity(r, t, dt);
        Eigen::Vector3d stop = -(mass[i] * v_rel / dt + F_other.row(i).transpose());
        stop -= stop.dot(n) * n;
        const double limit = p.friction * magnitude, s = stop.norm();
        f += s <= limit ? stop : Eigen::Vector3d(stop * (limit / s));
      }
      F.row(i) += f.transpose();
    }
  }
  return F;
}

long Collisions::substeps(const Points& R, const Points& V, double accel, double t, double dt, const ContactSearch& search) const {
  long k = 1;
  for (std::size_t ob = 0; ob < obstacles_.size(); ++ob) {
    const Obstacle& o = obstacles_[ob];
    const ContactParameters& p = o.parameters();
    const double lambda = p.decay_length();
    for (Eigen::Index i = 0; i < R.rows(); ++i) {
      const Eigen::Vector3d r = R.row(i).transpose();
      // Bound on how far the node can go relative to the obstacle this step (twice the
      // ballistic estimate: elastic forces accelerate nodes too).
      const double travel = 2 * ((V.row(i).transpose() - o.velocity(r, t, dt)).norm() * dt + 0.5 * accel * dt * dt);
      const double reach = p.epsilon + p.cutoff() + travel;
      const SampleContact& c = search.at(ob, i);
      double gap = std::numeric_limits<double>::infinity();
      if (c.found) gap = c.gap;
      else if (travel > p.cutoff()) {
        // A fast node: look farther, by its distance to the nearest sample (the samples' spheres
        // are what it can meet). Not a tangent plane's distance: beside a box's or a blade's
        // edge the nearest sample's plane puts a node 8 cm away within a millimetre (or behind
        // it, inside), asking for the stiffest substeps there are; and behind a plate a plane
        // says negative however far the node is. A node truly inside is the safety net's
        // (project()).
        gap = o.sample_distance(r, t) - p.epsilon;
      }
      if (!(gap < reach)) continue;
      double need = std::ceil(travel / (0.25 * p.epsilon));
      if (gap < p.cutoff()) {
        // Contact stiffness: omega^2 = strength * exp(-gap / lambda) / lambda; keep omega dt_sub <= 0.5.
        const double omega = std::sqrt(p.strength * std::exp(std::min(-gap, p.epsilon) / lambda) / lambda);
        need = std::max(need, std::ceil(2 * omega * dt));
      }
      k = std::max(k, need < 1e9 ? static_cast<long>(need) : 1000000000L);
    }
  }
  return k;
}

long Collisions::project(Points& R, Points& V, const Points& R_before, double t, double dt, const std::vector<char>& held,
                         double& min_distance, ContactSearch& search) const {
  long moved = 0;
  std::vector<Eigen::Index> put_back;  // nodes moved: the search is stale for them
  std::vector<char> stale(static_cast<std::size_t>(R.rows()), 0);
  for (std::size_t ob = 0; ob < obstacles_.size(); ++ob) {
    const Obstacle& o = obstacles_[ob];
    const double floor = 0.25 * o.parameters().epsilon;
    for (Eigen::Index i = 0; i < R.rows(); ++i) {
      const Eigen::Vector3d r = R.row(i).transpose();
      if (stale[static_cast<std::size_t>(i)]) search.refresh(obstacles_, R, {i});  // moved by an earlier obstacle
      const SampleContact& c = search.at(ob, i);
      if (!c.found) continue;
      const Eigen::Vector3d v_obstacle = o.velocity(r, t - dt, dt);
      // The side the node came from, judged against the same sample's tangent plane (the
      // obstacle moved by v_obstacle dt meanwhile).
      const Eigen::Vector3d before = R_before.row(i).transpose() + v_obstacle * dt;
      const double d_new = c.signed_distance, d_old = d_new + (before - r).dot(c.normal);
      // A closed obstacle's inside is never the side a node belongs to, even if it came from
      // there (a force that pulled it in, a step that overshot): outside is always +.
      const double side = o.closed() || d_old >= 0 ? 1.0 : -1.0;
      const bool inside = o.closed() && d_new < 0;  // put back even when already leaving
      if (held[static_cast<std::size_t>(i)] || side * d_new >= floor || (side * (d_new - d_old) >= 0 && !inside)) {
        min_distance = std::min(min_distance, d_new);
        continue;
      }
      min_distance = std::min(min_distance, side * floor);
      R.row(i) += ((side * floor - d_new) * c.normal).transpose();
      const Eigen::Vector3d v_rel = V.row(i).transpose() - v_obstacle;
      const double vn = v_rel.dot(c.normal);
      if (side * vn < 0) V.row(i) -= (vn * c.normal).transpose();
      ++moved;
      if (!stale[static_cast<std::size_t>(i)]) put_back.push_back(i);
      stale[static_cast<std::size_t>(i)] = 1;
    }
  }
  search.refresh(obstacles_, R, put_back);
  return moved;
}

double Collisions::min_distance(const Points& R, double t) const {
  double d = std::numeric_limits<double>::infinity();
  for (const Obstacle& o : obstacles_)
    for (Eigen::Index i = 0; i < R.rows(); ++i) d = std::min(d, o.signed_distance(R.row(i).transpose(), t));
  return d;
}

}  // namespace malha
