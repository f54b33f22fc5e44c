#include "malha/solver/integrators/fixed_points.hpp"

#include <algorithm>

#include "malha/topology/error.hpp"

namespace malha {

Trajectory::Trajectory(Eigen::RowVector3d fixed_at) : times_{0.0}, positions_{fixed_at} {}

Trajectory::Trajectory(std::vector<double> times, std::vector<Eigen::RowVector3d> positions)
    : times_(std::move(times)), positions_(std::move(positions)) {
  if (times_.empty() || times_.size() != positions_.size())
    throw Error("a path needs one position per keyframe time, at least one");
  for (std::size_t i = 1; i < times_.size(); ++i)
    if (!(times_[i] > times_[i - 1])) throw Error("path keyframe times must increase strictly");
}

Eigen::RowVector3d Trajectory::at(double t) const {
  if (t <= times_.front()) return positions_.front();
  if (t >= times_.back()) return positions_.back();
  const auto it = std::upper_bound(times_.begin(), times_.end(), t);
  const std::size_t k = static_cast<std::size_t>(it - times_.begin());
  const double s = (t - times_[k - 1]) / (times_[k] - times_[k - 1]);
  return (1 - s) * positions_[k - 1] + s * positions_[k];
}

FixedPoints::FixedPoints(std::vector<FixedPoint> points, std::size_t num_dofs)
    : points_(std::move(points)), fixed_index_(num_dofs, -1) {
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const std::uint32_t d = points_[i].dof;
    if (d >= num_dofs) throw Error("fixed point " + std::to_string(i) + ": vertex " + std::to_string(d) + " does not exist");
    if (fixed_index_[d] >= 0)
      throw Error("fixed points " + std::to_string(fixed_index_[d]) + " and " + std::to_string(i) +
                  " hold the same vertex " + std::to_string(d));
    fixed_index_[d] = static_cast<int>(i);
  }
}

Points FixedPoints::positions_at(double t) const {
  Points X(static_cast<Eigen::Index>(points_.size()), 3);
  for (std::size_t i = 0; i < points_.size(); ++i) X.row(static_cast<Eigen::Index>(i)) = points_[i].path.at(t);
  return X;
}

double FixedPoints::max_drift(const Points& R, double t) const {
  double d = 0;
  for (const FixedPoint& p : points_) d = std::max(d, (R.row(p.dof) - p.path.at(t)).norm());
  return d;
}

}  // namespace malha
