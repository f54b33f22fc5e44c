#pragma once
// Prescribed rigid motion of an obstacle: keyframed translation and rotation about a pivot,
// linear in translation and spherical-linear in rotation between keyframes, held before the
// first and after the last. The obstacle's samples stay in its own frame; queries map points in.
#include <Eigen/Geometry>
#include <vector>

namespace malha {

class RigidMotion {
 public:
  RigidMotion() = default;  ///< never moves
  /// Keyframe times (strictly increasing), translations, and rotation vectors (axis times angle
  /// in radians) about `pivot`. Throws Error for mismatched sizes or times that do not increase.
  RigidMotion(std::vector<double> times, std::vector<Eigen::Vector3d> offsets,
              std::vector<Eigen::Vector3d> rotations, const Eigen::Vector3d& pivot);

  bool moves() const { return times_.size() > 1; }
  Eigen::Vector3d to_local(const Eigen::Vector3d& world, double t) const;
  Eigen::Vector3d to_world(const Eigen::Vector3d& local, double t) const;
  /// A direction in the obstacle's frame, seen in the world at time t.
  Eigen::Vector3d direction_to_world(const Eigen::Vector3d& local, double t) const;
  /// Velocity of the obstacle's material point at `world` (time t), over [t, t + dt].
  Eigen::Vector3d velocity(const Eigen::Vector3d& world, double t, double dt) const;

 private:
  void pose(double t, Eigen::Quaterniond& q, Eigen::Vector3d& offset) const;
  std::vector<double> times_;
  std::vector<Eigen::Vector3d> offsets_;
  std::vector<Eigen::Quaterniond> rotations_;
  Eigen::Vector3d pivot_ = Eigen::Vector3d::Zero();
};

}  // namespace malha
