#pragma once
// Fixed points (MODEL.md section 4.1): nodes held in place, or moved on a prescribed path
// (a scripted handle). Two treatments, chosen per scene (the integrators apply them through
// the DOF map, dof_map.hpp):
//  - elimination: the fixed unknowns leave the system and their known values move to the
//    right-hand side; the system stays symmetric (Cholesky) and fixed points move by exactly 0;
//  - paper_rows: the paper's method: the node's row of A is zeroed except the diagonal,
//    f = 0 and V = 0 there; unsymmetric (LU). Written for the displacement, so the kept K_ii
//    lets a node lag its path by K_ii / (K_ii + m/dt^2 + c/(2 dt)) of each step's motion (a
//    fixed target is held exactly), not drift toward the coordinate origin.
#include <string>
#include <vector>

#include "malha/solver/types.hpp"
#include "malha/topology/enum_names.hpp"

namespace malha {

enum class ConstraintMethod { elimination, paper_rows };
template <>
struct EnumNames<ConstraintMethod> {
  static constexpr std::pair<ConstraintMethod, const char*> table[] = {{ConstraintMethod::elimination, "elimination"},
                                                                       {ConstraintMethod::paper_rows, "paper_rows"}};
};
inline std::string to_string(ConstraintMethod m) { return name_of(m); }

/// A piecewise-linear path through keyframes (time, position), held before the first and
/// after the last keyframe. A single keyframe is a point that never moves.
class Trajectory {
 public:
  Trajectory() = default;
  explicit Trajectory(Eigen::RowVector3d fixed_at);
  /// Keyframe times must increase strictly; throws Error otherwise.
  Trajectory(std::vector<double> times, std::vector<Eigen::RowVector3d> positions);
  Eigen::RowVector3d at(double t) const;
  bool moves() const { return times_.size() > 1; }

 private:
  std::vector<double> times_;
  std::vector<Eigen::RowVector3d> positions_;
};

struct FixedPoint {
  std::uint32_t dof;
  Trajectory path;
};

/// The set of fixed DOFs, each at most once (a later entry for the same DOF is an error).
class FixedPoints {
 public:
  FixedPoints() = default;
  /// Throws Error when a DOF is out of range or listed twice.
  FixedPoints(std::vector<FixedPoint> points, std::size_t num_dofs);
  const std::vector<FixedPoint>& points() const { return points_; }
  std::size_t size() const { return points_.size(); }
  bool empty() const { return points_.empty(); }
  bool is_fixed(std::uint32_t dof) const { return fixed_index_[dof] >= 0; }
  /// Index of the DOF among the fixed points, or -1.
  int fixed_index(std::uint32_t dof) const { return fixed_index_[dof]; }
  std::size_t num_dofs() const { return fixed_index_.size(); }
  /// Where every fixed DOF's path puts it at time t, one row per fixed point.
  Points positions_at(double t) const;
  /// Largest distance of a fixed DOF from where its path says it should be at time t.
  double max_drift(const Points& R, double t) const;

 private:
  std::vector<FixedPoint> points_;
  std::vector<int> fixed_index_;
};

}  // namespace malha
