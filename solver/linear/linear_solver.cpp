#include "malha/solver/linear/linear_solver.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>
#include <Eigen/UmfPackSupport>

#include <algorithm>
#include <cstdio>

#include "malha/solver/memory_limit.hpp"
#include "malha/topology/error.hpp"

namespace malha {

bool requires_symmetric(LinearSolverKind k) {
  return k != LinearSolverKind::umfpack && k != LinearSolverKind::eigen_lu;
}

namespace {

// After cholmod_analyze the factor is symbolic: a simplicial one knows its column counts, a
// supernodal one the size of its value array.
double cholmod_factor_entries(const cholmod_factor* L) {
  if (!L) return 0;
  if (L->is_super) return static_cast<double>(L->xsize);
  if (!L->ColCount || L->itype != CHOLMOD_INT) return 0;
  const int* count = static_cast<const int*>(L->ColCount);
  double n = 0;
  for (std::size_t j = 0; j < L->n; ++j) n += count[j];
  return n;
}

// Solves on a CHOLMOD factor through cholmod_solve2 with its result and workspaces kept from
// one solve to the next: Eigen's solve lets cholmod_solve allocate, permute into and free
// three dense matrices every time, which on a 64^2 sheet's quasi-Newton iterations cost as much
// as the triangular solves themselves.
template <class Base>
class ReusingCholmod : public Base {
 public:
  ReusingCholmod() = default;
  ReusingCholmod(const ReusingCholmod&) = delete;
  ReusingCholmod& operator=(const ReusingCholmod&) = delete;
  ~ReusingCholmod() {
    for (cholmod_dense** d : {&x_, &y_, &e_}) cholmod_free_dense(d, &this->cholmod());
  }
  /// X = A^-1 B; false where CHOLMOD fails.
  bool solve_reusing(const Eigen::MatrixXd& B, Eigen::MatrixXd& X) {
    if (!this->m_cholmodFactor || this->info() != Eigen::Success) return false;
    cholmod_dense b{};
    b.nrow = static_cast<std::size_t>(B.rows());
    b.ncol = static_cast<std::size_t>(B.cols());
    b.nzmax = b.nrow * b.ncol;
    b.d = b.nrow;
    b.x = const_cast<double*>(B.data());  // read only: CHOLMOD copies B before it permutes
    b.xtype = CHOLMOD_REAL;
    b.dtype = CHOLMOD_DOUBLE;
    if (!cholmod_solve2(CHOLMOD_A, this->m_cholmodFactor, &b, nullptr, &x_, nullptr, &y_, &e_, &this->cholmod())) return false;
    X.resize(B.rows(), B.cols());
    for (Eigen::Index c = 0; c < B.cols(); ++c)
      std::copy_n(static_cast<const double*>(x_->x) + static_cast<std::size_t>(c) * x_->d, B.rows(), X.col(c).data());
    return true;
  }

 private:
  cholmod_dense *x_ = nullptr, *y_ = nullptr, *e_ = nullptr;
};

class SupernodalLLT : public ReusingCholmod<Eigen::CholmodSupernodalLLT<SparseMatrix>> {
 public:
  double factor_entries() const { return cholmod_factor_entries(this->m_cholmodFactor); }
};

// CHOLMOD's simplicial LDL^T factors an indefinite matrix without complaint (no pivoting, D
// may turn negative); reading D lets it report "not positive definite" like LL^T does, so the
// stepper can switch to LU, which pivots, instead of trusting an unstable factorization.
class CheckedCholmodLDLT : public ReusingCholmod<Eigen::CholmodSimplicialLDLT<SparseMatrix>> {
 public:
  bool positive_pivots() const {
    const cholmod_factor* L = this->m_cholmodFactor;
    if (!L || L->is_super || L->is_ll || L->itype != CHOLMOD_INT) return true;
    const int* p = static_cast<const int*>(L->p);
    const double* x = static_cast<const double*>(L->x);
    for (std::size_t j = 0; j < L->n; ++j)
      if (!(x[p[j]] > 0)) return false;  // D_j is the first entry of column j
    return true;
  }
  double factor_entries() const { return cholmod_factor_entries(this->m_cholmodFactor); }
};

// UMFPACK's symbolic analysis estimates the numeric factorization's peak memory.
class SizedUmfPackLU : public Eigen::UmfPackLU<SparseMatrix> {
 public:
  double factor_bytes() const {
    const double units = m_umfpackInfo[UMFPACK_PEAK_MEMORY_ESTIMATE], unit = m_umfpackInfo[UMFPACK_SIZE_OF_UNIT];
    return units > 0 && unit > 0 ? units * unit : 0;
  }
};

// Eigen's LDL^T counts each column's entries of L in its symbolic analysis.
class SizedSimplicialLDLT : public Eigen::SimplicialLDLT<SparseMatrix> {
 public:
  double factor_entries() const {
    return m_nonZerosPerCol.cast<double>().sum() + static_cast<double>(m_nonZerosPerCol.size());
  }
};

template <class Impl>
bool positive_pivots(const Impl&) {
  return true;
}
template <class Impl>
double factor_entries(const Impl&) {
  return 0;
}
template <class Impl>
double factor_bytes(const Impl& f) {
  return 12 * factor_entries(f);  // a value and a row index per entry
}
double factor_bytes(const SizedUmfPackLU& f) { return f.factor_bytes(); }
double factor_entries(const SizedUmfPackLU& f) { return f.factor_bytes() / 12; }
double factor_entries(const SizedSimplicialLDLT& f) { return f.factor_entries(); }
double factor_entries(const CheckedCholmodLDLT& f) { return f.factor_entries(); }
double factor_entries(const SupernodalLLT& f) { return f.factor_entries(); }
bool positive_pivots(const CheckedCholmodLDLT& f) { return f.positive_pivots(); }
bool positive_pivots(const SizedSimplicialLDLT& f) { return (f.vectorD().array() > 0).all(); }

// One adapter for every Eigen-style solver: they share analyzePattern/factorize/solve.
template <class Impl, LinearSolverKind Kind, bool Cholesky>
class EigenStyleSolver final : public LinearSolver {
 public:
  EigenStyleSolver() {
    // CHOLMOD prints "not positive definite" itself; that outcome is a status here.
    if constexpr (Kind == LinearSolverKind::cholmod_supernodal || Kind == LinearSolverKind::cholmod_simplicial)
      impl_.cholmod().print = 0;
  }
  LinearSolverKind kind() const override { return Kind; }
  void analyze(const SparseMatrix& A) override {
    impl_.analyzePattern(A);
    ++analyses_;
  }
  FactorStatus factorize(const SparseMatrix& A) override {
    impl_.factorize(A);
    if (impl_.info() == Eigen::Success && positive_pivots(impl_)) return FactorStatus::ok;
    return Cholesky ? FactorStatus::not_positive_definite : FactorStatus::singular;
  }
  bool solve(const Eigen::MatrixXd& B, Eigen::MatrixXd& X) override {
    if constexpr (Kind == LinearSolverKind::cholmod_supernodal || Kind == LinearSolverKind::cholmod_simplicial) {
      if (!impl_.solve_reusing(B, X)) return false;
    } else {
      X = impl_.solve(B);
      if (impl_.info() != Eigen::Success) return false;
    }
    return X.allFinite();
  }
  double factor_entries() const override { return malha::factor_entries(impl_); }
  double factor_bytes() const override { return malha::factor_bytes(impl_); }

 private:
  Impl impl_;
};

// CHOLMOD supernodal with an LL^T final factor; simplicial kept as LDL^T (no square roots).
using CholSuper = EigenStyleSolver<SupernodalLLT,
                                   LinearSolverKind::cholmod_supernodal, true>;
using CholSimp = EigenStyleSolver<CheckedCholmodLDLT, LinearSolverKind::cholmod_simplicial, true>;
using Umf = EigenStyleSolver<SizedUmfPackLU, LinearSolverKind::umfpack, false>;
using EigLdlt = EigenStyleSolver<SizedSimplicialLDLT, LinearSolverKind::eigen_ldlt, true>;
using EigLu = EigenStyleSolver<Eigen::SparseLU<SparseMatrix>, LinearSolverKind::eigen_lu, false>;

}  // namespace

void check_factor_memory(const LinearSolver& solver) {
  const double bytes = solver.factor_bytes();
  const double limit = memory_limit();
  if (bytes > limit) {
    char msg[200];
    std::snprintf(msg, sizeof msg, "the %s factorization needs about %.3g GB (from its symbolic analysis), more than the %.3g GB available",
                  to_string(solver.kind()).c_str(), bytes / 1e9, limit / 1e9);
    throw Error(std::string(msg) + " (set MALHA_MAX_MEMORY_BYTES to change the limit)");
  }
}

std::unique_ptr<LinearSolver> make_linear_solver(LinearSolverKind kind) {
  switch (kind) {
    case LinearSolverKind::cholmod_supernodal: return std::make_unique<CholSuper>();
    case LinearSolverKind::cholmod_simplicial: return std::make_unique<CholSimp>();
    case LinearSolverKind::umfpack: return std::make_unique<Umf>();
    case LinearSolverKind::eigen_ldlt: return std::make_unique<EigLdlt>();
    case LinearSolverKind::eigen_lu: return std::make_unique<EigLu>();
  }
  throw Error("unknown linear solver");
}

}  // namespace malha
