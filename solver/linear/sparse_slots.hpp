#pragma once
// Where an entry lives in a compressed column-major matrix: the solver fills matrices on a
// pattern fixed at set-up by writing straight into valuePtr(), so every assembler needs the
// slot of (row, col) once, when it precomputes.
#include <algorithm>

#include "malha/solver/types.hpp"

namespace malha {

/// Index into A.valuePtr() of entry (row, col), which must be in A's pattern (compressed).
inline int slot_of(const SparseMatrix& A, int row, int col) {
  const int* begin = A.innerIndexPtr() + A.outerIndexPtr()[col];
  const int* end = A.innerIndexPtr() + A.outerIndexPtr()[col + 1];
  return static_cast<int>(std::lower_bound(begin, end, row) - A.innerIndexPtr());
}

}  // namespace malha
