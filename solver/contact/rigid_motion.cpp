#include "malha/solver/contact/rigid_motion.hpp"

#include <algorithm>

#include "malha/topology/error.hpp"

namespace malha {

RigidMotion::RigidMotion(std::vector<double> times, std::vector<Eigen::Vector3d> offsets,
                         std::vector<Eigen::Vector3d> rotations, const Eigen::Vector3d& pivot)
    : times_(std::move(times)), offsets_(std::move(offsets)), pivot_(pivot) {
  if (times_.empty() || offsets_.size() != times_.size() || rotations.size() != times_.size())
    throw Error("a rigid path needs one translation and one rotation per keyframe, at least one");
  for (std::size_t i = 1; i < times_.size(); ++i)
    if (!(times_[i] > times_[i - 1])) throw Error("path keyframe times must increase strictly");
  for (const Eigen::Vector3d& r : rotations) {
    const double angle = r.norm();
    rotations_.push_back(angle > 0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, r / angle))
                                   : Eigen::Quaterniond::Identity());
  }
}

void RigidMotion::pose(double t, Eigen::Quaterniond& q, Eigen::Vector3d& offset) const {
  if (times_.empty()) {
    q = Eigen::Quaterniond::Identity();
    offset.setZero();
    return;
  }
  if (t <= times_.front() || times_.size() == 1) {
    q = rotations_.front();
    offset = offsets_.front();
    return;
  }
  if (t >= times_.back()) {
    q = rotations_.back();
    offset = offsets_.back();
    return;
  }
  const std::size_t k = static_cast<std::size_t>(std::upper_bound(times_.begin(), times_.end(), t) - times_.begin());
  const double s = (t - times_[k - 1]) / (times_[k] - times_[k - 1]);
  q = rotations_[k - 1].slerp(s, rotations_[k]);
  offset = (1 - s) * offsets_[k - 1] + s * offsets_[k];
}

Eigen::Vector3d RigidMotion::to_local(const Eigen::Vector3d& world, double t) const {
  if (times_.empty()) return world;
  Eigen::Quaterniond q;
  Eigen::Vector3d o;
  pose(t, q, o);
  return q.conjugate() * (world - pivot_ - o) + pivot_;
}

Eigen::Vector3d RigidMotion::to_world(const Eigen::Vector3d& local, double t) const {
  if (times_.empty()) return local;
  Eigen::Quaterniond q;
  Eigen::Vector3d o;
  pose(t, q, o);
  return q * (local - pivot_) + pivot_ + o;
}

Eigen::Vector3d RigidMotion::direction_to_world(const Eigen::Vector3d& local, double t) const {
  if (times_.empty()) return local;
  Eigen::Quaterniond q;
  Eigen::Vector3d o;
  pose(t, q, o);
  return q * local;
}

Eigen::Vector3d RigidMotion::velocity(const Eigen::Vector3d& world, double t, double dt) const {
  if (!moves()) return Eigen::Vector3d::Zero();
  return (to_world(to_local(world, t), t + dt) - world) / dt;
}

}  // namespace malha
