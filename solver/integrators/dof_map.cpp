#include "malha/solver/integrators/dof_map.hpp"

#include "malha/topology/error.hpp"

namespace malha {

DofMap::DofMap(const FixedPoints& fixed) {
  const std::size_t n = fixed.num_dofs();
  free_index_.assign(n, -1);
  fixed_index_.assign(n, -1);
  for (std::size_t d = 0; d < n; ++d) {
    fixed_index_[d] = fixed.fixed_index(static_cast<std::uint32_t>(d));
    if (fixed_index_[d] < 0) {
      free_index_[d] = static_cast<int>(free_dofs_.size());
      free_dofs_.push_back(static_cast<int>(d));
    }
  }
  for (const FixedPoint& p : fixed.points()) fixed_dofs_.push_back(p.dof);
  if (free_dofs_.empty()) throw Error("every vertex is fixed: nothing to simulate");
}

Eigen::MatrixXd DofMap::free_rows(const Points& full) const {
  Eigen::MatrixXd out;
  free_rows(full, out);
  return out;
}

void DofMap::free_rows(const Points& full, Eigen::MatrixXd& out) const {
  const auto n = static_cast<Eigen::Index>(free_dofs_.size());
  out.resize(n, full.cols());
  for (Eigen::Index c = 0; c < full.cols(); ++c) {  // column by column: both are column-major
    const double* from = full.col(c).data();
    double* to = out.col(c).data();
    for (Eigen::Index i = 0; i < n; ++i) to[i] = from[free_dofs_[static_cast<std::size_t>(i)]];
  }
}

void DofMap::scatter(const Eigen::MatrixXd& free, const Points& fixed, Points& full) const {
  for (std::size_t i = 0; i < free_dofs_.size(); ++i) full.row(free_dofs_[i]) = free.row(static_cast<Eigen::Index>(i));
  for (std::size_t i = 0; i < fixed_dofs_.size(); ++i) full.row(fixed_dofs_[i]) = fixed.row(static_cast<Eigen::Index>(i));
}

EliminatedSystem::EliminatedSystem(const SparseMatrix& A, const DofMap& dofs) : free_dofs_(dofs.free_dofs()) {
  const int n = static_cast<int>(A.cols());
  const int nf = dofs.num_free(), nc = static_cast<int>(dofs.fixed_dofs().size());
  std::vector<Eigen::Triplet<double, int>> tff, tfc;
  for (int b = 0; b < n; ++b)
    for (int k = A.outerIndexPtr()[b]; k < A.outerIndexPtr()[b + 1]; ++k) {
      const int fa = dofs.free_index(static_cast<std::uint32_t>(A.innerIndexPtr()[k]));
      if (fa < 0) continue;  // fixed rows leave the system
      const int fb = dofs.free_index(static_cast<std::uint32_t>(b));
      if (fb >= 0) tff.emplace_back(fa, fb, static_cast<double>(k));
      else tfc.emplace_back(fa, dofs.fixed_index(static_cast<std::uint32_t>(b)), static_cast<double>(k));
    }
  // The triplet values carry the source slot in A; read them back after compression.
  auto build = [](SparseMatrix& M, int rows, int cols, const auto& t, std::vector<int>& source) {
    M.resize(rows, cols);
    M.setFromTriplets(t.begin(), t.end());
    M.makeCompressed();
    source.resize(static_cast<std::size_t>(M.nonZeros()));
    for (Eigen::Index k = 0; k < M.nonZeros(); ++k) source[static_cast<std::size_t>(k)] = static_cast<int>(M.valuePtr()[k]);
  };
  build(Aff_, nf, nf, tff, ff_source_);
  build(Afc_, nf, nc, tfc, fc_source_);
}

void EliminatedSystem::reduce(const double* values) {
  for (std::size_t k = 0; k < ff_source_.size(); ++k) Aff_.valuePtr()[k] = values[ff_source_[k]];
  for (std::size_t k = 0; k < fc_source_.size(); ++k) Afc_.valuePtr()[k] = values[fc_source_[k]];
}

Eigen::MatrixXd EliminatedSystem::rhs(const Points& g, const Points& Xc) const {
  Eigen::MatrixXd b(static_cast<Eigen::Index>(free_dofs_.size()), 3);
  for (std::size_t i = 0; i < free_dofs_.size(); ++i) b.row(static_cast<Eigen::Index>(i)) = g.row(free_dofs_[i]);
  if (Xc.rows() > 0) b -= Afc_ * Xc;
  return b;
}

}  // namespace malha
