#pragma once
// L-BFGS's memory: the last few curvature pairs (s_k, y_k) = (x_{k+1} - x_k, g_{k+1} - g_k)
// and the two-loop recursion that applies the inverse Hessian they imply (Nocedal and Wright,
// Numerical Optimization, Algorithm 7.4), with an initial inverse H0^-1 in the middle.
//
// Vectors are the free DOFs' rows, free x 3, contiguous. The pairs' storage is allocated once
// and recycled (the iteration used to allocate a pair, a direction and its copies every time),
// and each axpy of the recursion is fused with the next pair's dot product, which saves one
// pass over the vector per pair.
#include <vector>

#include "malha/solver/types.hpp"

namespace malha {

class LbfgsPairs {
 public:
  /// Throws Error unless memory >= 1.
  explicit LbfgsPairs(int memory);

  int size() const { return count_; }
  void clear() { count_ = 0; }

  /// Keeps the pair s = step d, y = g_new - g when its curvature s.y is positive (relative to
  /// |s||y|), the oldest pair dropped beyond the memory; returns whether it was kept.
  bool add(double step, const Eigen::MatrixXd& d, const Eigen::MatrixXd& g_new, const Eigen::MatrixXd& g);

  /// r = H^-1 q by the two-loop recursion, H0^-1 applied by `solve(in, out)` (which returns
  /// false on failure, passed on); `q` is overwritten.
  template <class Solve>
  bool apply_inverse(Eigen::MatrixXd& q, Eigen::MatrixXd& r, Solve&& solve) {
    first_loop(q);
    if (!solve(q, r)) return false;
    second_loop(r);
    return true;
  }

 private:
  std::size_t slot(int i) const { return (first_ + static_cast<std::size_t>(i)) % s_.size(); }  // i-th oldest
  void first_loop(Eigen::MatrixXd& q);
  void second_loop(Eigen::MatrixXd& r) const;

  std::vector<Eigen::MatrixXd> s_, y_;
  Eigen::MatrixXd spare_s_, spare_y_;  // the next pair, until it is kept
  std::vector<double> rho_, alpha_;
  std::size_t first_ = 0;
  int count_ = 0;
};

}  // namespace malha
