#include "malha/solver/terms/block_hessian.hpp"

#include "malha/solver/linear/sparse_slots.hpp"

namespace malha {

BlockHessian::BlockHessian(const SparseMatrix& P, const std::vector<int>& free_index, int num_free) {
  const int n = static_cast<int>(P.cols());
  auto for_free_pairs = [&](auto&& fn) {  // fn(pattern slot, free a, free b)
    for (int b = 0; b < n; ++b)
      for (int k = P.outerIndexPtr()[b]; k < P.outerIndexPtr()[b + 1]; ++k) {
        const int fa = free_index[static_cast<std::size_t>(P.innerIndexPtr()[k])];
        const int fb = free_index[static_cast<std::size_t>(b)];
        if (fa >= 0 && fb >= 0) fn(k, fa, fb);
      }
  };
  std::vector<Eigen::Triplet<double, int>> trip;
  for_free_pairs([&](int, int fa, int fb) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) trip.emplace_back(3 * fa + i, 3 * fb + j, 0.0);
  });
  H_.resize(3 * num_free, 3 * num_free);
  H_.setFromTriplets(trip.begin(), trip.end());
  H_.makeCompressed();
  block_.assign(static_cast<std::size_t>(P.nonZeros()) * 9, -1);
  for_free_pairs([&](int k, int fa, int fb) {
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        block_[static_cast<std::size_t>(9 * k + 3 * i + j)] = slot_of(H_, 3 * fa + i, 3 * fb + j);
  });
}

void BlockHessian::set_zero() { H_.coeffs().setZero(); }

void BlockHessian::add(int k, const Eigen::Matrix3d& b) {
  const int* slots = block_.data() + 9 * static_cast<std::size_t>(k);
  if (slots[0] < 0) return;
  double* h = H_.valuePtr();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) h[slots[3 * i + j]] += b(i, j);
}

void BlockHessian::add_identity(int k, double v) {
  const int* slots = block_.data() + 9 * static_cast<std::size_t>(k);
  if (slots[0] < 0) return;
  double* h = H_.valuePtr();
  for (int i = 0; i < 3; ++i) h[slots[4 * i]] += v;
}

}  // namespace malha
