#pragma once
// The evaluation kernels of a grid's stretch and bending (solver/DESIGN.md, kernels and
// threads). A grid's rows come four to a cell and four to a node (GridLayout), so the kernels
// work on cells and nodes instead of rows: a cell's four corner rows take their first
// differences from the cell's four edges, and the four rows on a node share its two central
// second differences. Per-row data is laid out per corner (structure of arrays), so the pass
// over cells or nodes has no branches and no calls and the compiler runs it on SIMD lanes.
//
// Each evaluation is a few passes without allocation, over scratch arrays kept per calling
// thread (malha::scratch): cells (or nodes) write their corners' forces into a buffer, 12 per
// cell for stretch (corner-major) and, for bending, 6 stencil and 4 x 3 cross components per
// node, then 3 per cell; (bending only) each cell's raw cross difference is taken first and its
// rows' cross forces summed after; every DOF adds its entries of the buffer in one fixed
// order. The result is bit-identical for any thread count: each pass's elements are
// independent, a DOF's additions have one order, and the energy is summed over cells in order.
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "malha/solver/discretization/operators.hpp"

namespace malha {

/// The scatter's transpose: per DOF, the buffer entries it adds, in order.
struct DofGather {
  std::vector<std::uint32_t> start;  // per DOF, then the entry count
  std::vector<std::uint32_t> entry;  // buffer index of component x (y and z follow at +stride)
  std::vector<double> coef;          // empty: every coefficient is 1
  std::size_t stride = 0;
  /// G(d, j) += sign sum_e coef_e buffer[entry_e + j stride] for every DOF d.
  void add(const double* buffer, double sign, Points& G) const;
};

/// Stretch, 1/4 sum_q w sum_ij eta_ij (G_ij - G0_ij)^2 with G in the rows' frames.
class GridStretchKernel {
 public:
  GridStretchKernel() = default;
  /// Per row: its weight, eta (11, 12, 22) and rest metric; the layout's frames.
  GridStretchKernel(const GridLayout& layout, const Eigen::VectorXd& weight, const Eigen::MatrixX3d& eta,
                    const Eigen::MatrixX3d& G0, std::size_t num_dofs);

  bool empty() const { return cells_ == 0; }
  /// The energy at R; with G, sign times its gradient is added to G.
  double evaluate(const Points& R, Points* G, double sign) const;
  /// Floating-point operations of one evaluation with gradient.
  double flops() const;

 private:
  std::size_t cells_ = 0;
  double i1_ = 0, i2_ = 0;
  // corner_[4 c + k] the DOF of corner k (v00, v10, v01, v11) of cell c (the indices of one
  // cell together: one base register for the gather); the rows' values as a structure of
  // arrays, row_[(9 k + v) cells + c] value v of the row at corner k = 2 i + j of cell c:
  // m11, m21, m22, w eta11, w eta12, w eta22, G0 11, 12, 22.
  std::vector<std::uint32_t> corner_;
  std::vector<double> row_;
  DofGather gather_;
};

/// Bending with the normals frozen, 1/2 sum_q sum_c s_c (n_q . (H_c' r)_q - B0_c)^2 over the
/// components c = 11, 12, 22 in the rows' frames, n_q the normal of row q's DOF: a grid node's
/// four rows share one normal, read once and dotted with the node's stencils once.
class GridBendingKernel {
 public:
  /// Indices stored per node (index_ below).
  static constexpr std::size_t kNodeIndices = 11;

  GridBendingKernel() = default;
  /// Per row: s (the multiplicity of each component times w xi) and B0; the layout's frames.
  GridBendingKernel(const GridLayout& layout, const Eigen::MatrixX3d& s, const Eigen::MatrixX3d& B0, std::size_t num_dofs);

  bool empty() const { return nodes_ == 0; }
  /// The energy at R with normals n (one per DOF); with G, sign times its gradient in R (n
  /// held) is added to G. Throws Error when n is not one per DOF.
  double evaluate(const Points& R, const Points& n, Points* G, double sign) const;
  double flops() const;

 private:
  std::size_t nodes_ = 0, cells_ = 0;
  double i11_ = 0, i22_ = 0, i12_ = 0;
  std::size_t num_dofs_ = 0;
  // Per node, kNodeIndices indices together, index_[kNodeIndices p + k]: k = 0..5 the stencils
  // along a1 and a2 (prev, center, next; the center three times where the stencil leaves the
  // surface, which makes its second difference exactly 0); 6 the node's DOF (its normal's);
  // 7 + r the cell of the row in slot r (the node's corner of its cell, GridLayout::Node::rows;
  // the cell of another of the node's rows, with zero weights, where there is none). The rows' values as a structure of arrays,
  // row_[(9 r + v) nodes + p]: m11, m21, m22, s11, s12, s22, B0 11, 12, 22. cell_corner_[4 c + v]
  // the corners of cell c, for its cross difference.
  std::vector<std::uint32_t> index_, cell_corner_;
  std::vector<double> row_;
  // Per cell: where its four rows' cross forces are in the buffer, cell_rows_[k cells + c].
  std::vector<std::uint32_t> cell_rows_;
  DofGather gather_;
};

}  // namespace malha
