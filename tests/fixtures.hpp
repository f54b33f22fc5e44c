#pragma once
// Small procedural fixtures shared by the test suites.
#include "malha/topology/grid.hpp"

namespace malha::testing {

/// A generated grid surface of the given kind, size and seam treatment (default dimensions).
inline GridSurface make_test_grid(GridKind kind, SeamTreatment seams, int rows, int cols) {
  GridSpec s;
  s.kind = kind;
  s.rows = rows;
  s.cols = cols;
  s.seams = seams;
  return make_grid(s);
}

}  // namespace malha::testing
