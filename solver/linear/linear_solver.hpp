#pragma once
// Sparse linear solvers behind one small interface: symbolic analysis once per simulation
// (the pattern never changes), numeric factorization per step, three right-hand sides.
#include <memory>
#include <string>

#include "malha/solver/types.hpp"
#include "malha/topology/enum_names.hpp"

namespace malha {

enum class LinearSolverKind {
  cholmod_supernodal,  ///< SuiteSparse CHOLMOD, supernodal LL^T (symmetric positive definite)
  cholmod_simplicial,  ///< SuiteSparse CHOLMOD, simplicial LDL^T (a negative pivot in D is
                       ///< reported as not positive definite)
  umfpack,             ///< SuiteSparse UMFPACK LU (any square matrix)
  eigen_ldlt,          ///< Eigen SimplicialLDLT, for comparison (negative pivots reported too)
  eigen_lu,            ///< Eigen SparseLU, for comparison
};

template <>
struct EnumNames<LinearSolverKind> {
  static constexpr std::pair<LinearSolverKind, const char*> table[] = {
      {LinearSolverKind::cholmod_supernodal, "cholmod-supernodal"},
      {LinearSolverKind::cholmod_simplicial, "cholmod-simplicial"},
      {LinearSolverKind::umfpack, "umfpack"},
      {LinearSolverKind::eigen_ldlt, "eigen-ldlt"},
      {LinearSolverKind::eigen_lu, "eigen-lu"}};
};
inline std::string to_string(LinearSolverKind k) { return name_of(k); }
/// Whether the method needs a symmetric matrix.
bool requires_symmetric(LinearSolverKind k);

/// Outcome of a numeric factorization: expected numerical outcomes are a status, not a throw.
enum class FactorStatus { ok, not_positive_definite, singular };

class LinearSolver {
 public:
  virtual ~LinearSolver() = default;
  virtual LinearSolverKind kind() const = 0;
  /// Symbolic analysis of the pattern (ordering, elimination tree). Call once.
  virtual void analyze(const SparseMatrix& A) = 0;
  /// Numeric factorization of a matrix with the analysed pattern.
  virtual FactorStatus factorize(const SparseMatrix& A) = 0;
  /// Solves A X = B for all columns of B; false if the solve produced non-finite values.
  virtual bool solve(const Eigen::MatrixXd& B, Eigen::MatrixXd& X) = 0;
  /// How many times analyze() ran (the benchmark checks it stays 1).
  int analyses() const { return analyses_; }
  /// Entries of the factor the last analyze() found (CHOLMOD's symbolic analysis); 0 where the
  /// method does not say before it factors.
  virtual double factor_entries() const { return 0; }
  /// The memory the numeric factorization will take, from the symbolic analysis: CHOLMOD's and
  /// Eigen's LDL^T from their entries, UMFPACK's own peak estimate; 0 where the analysis does
  /// not tell (Eigen's SparseLU finds its fill only while factoring).
  virtual double factor_bytes() const { return 12 * factor_entries(); }

 protected:
  int analyses_ = 0;
};

std::unique_ptr<LinearSolver> make_linear_solver(LinearSolverKind kind);

/// Refuses (Error, with the estimate) a factor whose values and indices would not fit in
/// memory_limit(), before the numeric factorization allocates it.
void check_factor_memory(const LinearSolver& solver);

}  // namespace malha
