#include "malha/solver/integrators/lbfgs_pairs.hpp"

#include <cmath>
#include <utility>

#include "malha/topology/error.hpp"

namespace malha {

namespace {

// Four partial sums in a fixed order: the loops vectorize and the result does not depend on
// anything but the inputs.
double dot(const double* a, const double* b, Eigen::Index n) {
  double p[4] = {0, 0, 0, 0};
  Eigen::Index i = 0;
  for (; i + 4 <= n; i += 4)
    for (int l = 0; l < 4; ++l) p[l] += a[i + l] * b[i + l];
  for (; i < n; ++i) p[0] += a[i] * b[i];
  return (p[0] + p[1]) + (p[2] + p[3]);
}

// v += a x, and returns w . v (the new v): one pass where two would read v twice.
double axpy_dot(double a, const double* x, double* v, const double* w, Eigen::Index n) {
  double p[4] = {0, 0, 0, 0};
  Eigen::Index i = 0;
  for (; i + 4 <= n; i += 4)
    for (int l = 0; l < 4; ++l) {
      v[i + l] += a * x[i + l];
      p[l] += w[i + l] * v[i + l];
    }
  for (; i < n; ++i) {
    v[i] += a * x[i];
    p[0] += w[i] * v[i];
  }
  return (p[0] + p[1]) + (p[2] + p[3]);
}

void axpy(double a, const double* x, double* v, Eigen::Index n) {
  for (Eigen::Index i = 0; i < n; ++i) v[i] += a * x[i];
}

}  // namespace

LbfgsPairs::LbfgsPairs(int memory) {
  if (memory < 1) throw Error("L-BFGS needs a memory of at least one pair");
  const auto m = static_cast<std::size_t>(memory);
  s_.resize(m), y_.resize(m), rho_.resize(m), alpha_.resize(m);
}

bool LbfgsPairs::add(double step, const Eigen::MatrixXd& d, const Eigen::MatrixXd& g_new, const Eigen::MatrixXd& g) {
  // Written into the spare pair first, so that a refused pair leaves the oldest one intact.
  spare_s_.resize(d.rows(), d.cols());
  spare_y_.resize(d.rows(), d.cols());
  const Eigen::Index n = d.size();
  double sy = 0, ss = 0, yy = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double s = step * d.data()[i], y = g_new.data()[i] - g.data()[i];
    spare_s_.data()[i] = s;
    spare_y_.data()[i] = y;
    sy += s * y;
    ss += s * s;
    yy += y * y;
  }
  if (!(sy > 1e-12 * std::sqrt(ss * yy))) return false;  // keep only pairs of positive curvature
  const int memory = static_cast<int>(s_.size());
  std::size_t k;
  if (count_ < memory) {
    k = slot(count_++);
  } else {
    k = slot(0);
    first_ = (first_ + 1) % s_.size();
  }
  std::swap(s_[k], spare_s_);
  std::swap(y_[k], spare_y_);
  rho_[k] = 1.0 / sy;
  return true;
}

void LbfgsPairs::first_loop(Eigen::MatrixXd& q) {
  // Newest to oldest: alpha_i = rho_i s_i . q, q -= alpha_i y_i; each pass also takes the
  // next (older) pair's dot product with the updated q.
  if (count_ == 0) return;
  const Eigen::Index n = q.size();
  std::size_t k = slot(count_ - 1);
  alpha_[k] = rho_[k] * dot(s_[k].data(), q.data(), n);
  for (int i = count_ - 1; i > 0; --i) {
    const std::size_t older = slot(i - 1);
    alpha_[older] = rho_[older] * axpy_dot(-alpha_[k], y_[k].data(), q.data(), s_[older].data(), n);
    k = older;
  }
  axpy(-alpha_[k], y_[k].data(), q.data(), n);
}

void LbfgsPairs::second_loop(Eigen::MatrixXd& r) const {
  // Oldest to newest: beta = rho_i y_i . r, r += (alpha_i - beta) s_i, fused the same way.
  if (count_ == 0) return;
  const Eigen::Index n = r.size();
  std::size_t k = slot(0);
  double beta = rho_[k] * dot(y_[k].data(), r.data(), n);
  for (int i = 0; i + 1 < count_; ++i) {
    const std::size_t newer = slot(i + 1);
    beta = rho_[newer] * axpy_dot(alpha_[k] - beta, s_[k].data(), r.data(), y_[newer].data(), n);
    k = newer;
  }
  axpy(alpha_[k] - beta, s_[k].data(), r.data(), n);
}

}  // namespace malha
