#include "malha/solver/terms/grid_kernels.hpp"

#include <algorithm>
#include <limits>

#include "malha/solver/parallel.hpp"
#include "malha/solver/simd_clones_impl.hpp"
#include "malha/topology/error.hpp"

namespace malha {

// The cell and node passes run on AVX2 lanes where the CPU has them (solver/simd_clones_impl.hpp).

namespace {
// The passes take kCellLanes cells (kNodeLanes nodes) at a time, and the rows' values are stored in
// blocks of as many, value after value (an array of structures of arrays): one block is one
// contiguous run of memory, where 36 separate arrays would be 36 streams for the prefetcher.
constexpr std::size_t kCellLanes = 64, kNodeLanes = 16, kRowValues = 36;
std::size_t blocked(std::size_t e, std::size_t v, std::size_t lanes) { return ((e / lanes) * kRowValues + v) * lanes + e % lanes; }
std::size_t padded(std::size_t n, std::size_t lanes) { return (n + lanes - 1) / lanes * lanes; }
// The unit of parallel work: whole lane blocks, so a pass finds its block at s0 / lanes.
constexpr std::size_t kChunkElements = 256;
static_assert(kChunkElements % kCellLanes == 0 && kChunkElements % kNodeLanes == 0, "chunks hold whole lane blocks");

// Fewer elements than this run on one thread (BlockScatter's 8 chunks of 128).
constexpr std::size_t kMinParallel = 1024;

[[maybe_unused]] bool threaded(std::size_t elements) { return threads() > 1 && elements >= kMinParallel; }

// pass(e0, e1) over elements 0 .. count in chunks of kChunkElements, on the kernels' threads.
template <class Pass>
void for_each_chunk(std::size_t count, Pass&& pass) {
  const auto chunks = static_cast<long>((count + kChunkElements - 1) / kChunkElements);
#ifdef _OPENMP
#pragma omp parallel for schedule(static) num_threads(threads()) if (threaded(count))
#endif
  for (long k = 0; k < chunks; ++k) {
    const std::size_t e0 = static_cast<std::size_t>(k) * kChunkElements;
    pass(e0, std::min(count, e0 + kChunkElements));
  }
}

// Per-DOF lists from (DOF, buffer index, coefficient) triples, kept in the order given.
DofGather make_gather(std::size_t num_dofs, std::size_t stride, const std::vector<std::uint32_t>& dof,
                      const std::vector<std::uint32_t>& entry, const std::vector<double>& coef) {
  DofGather g;
  g.stride = stride;
  g.start.assign(num_dofs + 1, 0);
  for (std::uint32_t d : dof) {
    if (d >= num_dofs) throw Error("grid kernel: DOF " + std::to_string(d) + " of " + std::to_string(num_dofs));
    ++g.start[d + 1];
  }
  for (std::size_t d = 0; d < num_dofs; ++d) g.start[d + 1] += g.start[d];
  g.entry.resize(dof.size());
  if (!coef.empty()) g.coef.resize(dof.size());
  std::vector<std::uint32_t> next(g.start.begin(), g.start.end() - 1);
  for (std::size_t k = 0; k < dof.size(); ++k) {
    const std::uint32_t at = next[dof[k]]++;
    g.entry[at] = entry[k];
    if (!coef.empty()) g.coef[at] = coef[k];
  }
  return g;
}

double sum_in_order(const double* v, std::size_t n) {
  double s = 0;
  for (std::size_t k = 0; k < n; ++k) s += v[k];
  return s;
}

// The kernels' scratch arrays (malha::scratch): per calling thread, so concurrent simulations
// of one problem do not share them.
constexpr int kForce = 0, kEnergy = 1, kCross = 2;
}  // namespace

void DofGather::add(const double* buffer, double sign, Points& G) const {
  const auto dofs = static_cast<long>(start.size()) - 1;
  const Eigen::Index n = G.rows();
  double* g = G.data();
  const bool unit = coef.empty();
#ifdef _OPENMP
#pragma omp parallel for schedule(static) num_threads(threads()) if (threaded(static_cast<std::size_t>(dofs)))
#endif
  for (long d = 0; d < dofs; ++d) {
    double acc[3] = {0, 0, 0};
    for (std::uint32_t e = start[static_cast<std::size_t>(d)]; e < start[static_cast<std::size_t>(d) + 1]; ++e) {
      const double c = unit ? 1.0 : coef[e];
      const double* b = buffer + entry[e];
      acc[0] += c * b[0];
      acc[1] += c * b[stride];
      acc[2] += c * b[2 * stride];
    }
    g[d] += sign * acc[0];
    g[d + n] += sign * acc[1];
    g[d + 2 * n] += sign * acc[2];
  }
}

// ---- stretch ---------------------------------------------------------------------------------

GridStretchKernel::GridStretchKernel(const GridLayout& layout, const Eigen::VectorXd& weight, const Eigen::MatrixX3d& eta,
                                     const Eigen::MatrixX3d& G0, std::size_t num_dofs)
    : cells_(layout.cell.size()), i1_(1 / layout.h1), i2_(1 / layout.h2) {
  if (static_cast<std::size_t>(weight.size()) != 4 * cells_ || static_cast<std::size_t>(eta.rows()) != 4 * cells_)
    throw Error("grid stretch kernel: rows do not match the grid's cells");
  if (12 * cells_ > std::numeric_limits<std::uint32_t>::max()) throw Error("grid stretch kernel: too many cells for its indices");
  corner_.resize(4 * cells_);
  row_.assign(kRowValues * padded(cells_, kCellLanes), 0.0);
  std::vector<std::uint32_t> dof, entry;
  for (std::size_t c = 0; c < cells_; ++c)
    for (std::size_t k = 0; k < 4; ++k) {
      corner_[4 * c + k] = layout.cell[c][k];
      const auto q = static_cast<Eigen::Index>(4 * c + k);
      const auto& m = layout.frame[static_cast<std::size_t>(q)];
      const double values[9] = {m[0], m[1], m[2], weight[q] * eta(q, 0), weight[q] * eta(q, 1), weight[q] * eta(q, 2),
                                G0(q, 0), G0(q, 1), G0(q, 2)};
      for (std::size_t v = 0; v < 9; ++v) row_[blocked(c, 9 * k + v, kCellLanes)] = values[v];
      dof.push_back(layout.cell[c][k]);
      entry.push_back(static_cast<std::uint32_t>(3 * k * cells_ + c));
    }
  gather_ = make_gather(num_dofs, cells_, dof, entry, {});
}

// Per cell: the edges 24, per corner row the frame 9, metric 18, energy 9, stress 18, edge
// forces 15, the corners' forces 24; the gather 6 per entry.
double GridStretchKernel::flops() const { return static_cast<double>(cells_) * (24 + 4 * 69 + 24 + 4 * 6); }

namespace {
// The row at corner (I, J) of cell c: the a1 edge on side J and the a2 edge on side I, in the
// row's frame; adds its energy to e and its forces on the edges to f1[J] and f2[I].
template <int I, int J, bool Gradient>
inline __attribute__((always_inline)) void stretch_row(const double* __restrict row, std::size_t l,
                                                       const double (&e1)[2][3], const double (&e2)[2][3], double (&f1)[2][3],
                                                       double (&f2)[2][3], double& e) {
  constexpr int k = 2 * I + J;
  auto at = [&](int v) { return row[static_cast<std::size_t>(9 * k + v) * kCellLanes + l]; };
  const double m11 = at(0), m21 = at(1), m22 = at(2);
  const double d1[3] = {m11 * e1[J][0], m11 * e1[J][1], m11 * e1[J][2]};
  const double d2[3] = {m21 * e1[J][0] + m22 * e2[I][0], m21 * e1[J][1] + m22 * e2[I][1], m21 * e1[J][2] + m22 * e2[I][2]};
  const double s11 = d1[0] * d1[0] + d1[1] * d1[1] + d1[2] * d1[2] - at(6);
  const double s12 = d1[0] * d2[0] + d1[1] * d2[1] + d1[2] * d2[2] - at(7);
  const double s22 = d2[0] * d2[0] + d2[1] * d2[1] + d2[2] * d2[2] - at(8);
  const double a11 = at(3) * s11, a12 = at(4) * s12, a22 = at(5) * s22;
  e += 0.25 * (a11 * s11 + 2 * a12 * s12 + a22 * s22);
  if (!Gradient) return;
#pragma GCC unroll 3
  for (int t = 0; t < 3; ++t) {
    const double g1 = a11 * d1[t] + a12 * d2[t], g2 = a12 * d1[t] + a22 * d2[t];
    f1[J][t] += m11 * g1 + m21 * g2;
    f2[I][t] += m22 * g2;
  }
}

// Cells c0 .. c1 of stretch, kCellLanes at a time: a first loop gathers each cell's edges into a
// small local array (indexed loads, which the vectorizer does not take), a second runs the
// rows over contiguous arrays, with no branches and no calls, on SIMD lanes.
template <bool Gradient>
inline __attribute__((always_inline)) void stretch_cells(std::size_t c0, std::size_t c1, std::size_t cells,
                                                         const double* __restrict x, Eigen::Index n,
                                                         const std::uint32_t* __restrict corner, const double* __restrict row,
                                                         double i1, double i2, double* __restrict force, double* __restrict energy) {
  for (std::size_t s0 = c0; s0 < c1; s0 += kCellLanes) {
    const std::size_t lanes = std::min(kCellLanes, c1 - s0);
    double edge[12][kCellLanes];  // e1[0], e1[1], e2[0], e2[1], x y z each
    for (std::size_t l = 0; l < lanes; ++l) {
      const std::size_t c = s0 + l;
      const std::uint32_t v00 = corner[4 * c], v10 = corner[4 * c + 1], v01 = corner[4 * c + 2], v11 = corner[4 * c + 3];
#pragma GCC unroll 3
      for (int t = 0; t < 3; ++t) {
        const double p00 = x[v00 + t * n], p10 = x[v10 + t * n], p01 = x[v01 + t * n], p11 = x[v11 + t * n];
        edge[t][l] = (p10 - p00) * i1;
        edge[3 + t][l] = (p11 - p01) * i1;
        edge[6 + t][l] = (p01 - p00) * i2;
        edge[9 + t][l] = (p11 - p10) * i2;
      }
    }
    double out[12][kCellLanes], en[kCellLanes];  // the corners' forces and the energy, stored below
    const double* block = row + (s0 / kCellLanes) * kRowValues * kCellLanes;
    for (std::size_t l = 0; l < lanes; ++l) {
      double e1[2][3], e2[2][3], f1[2][3] = {}, f2[2][3] = {};
#pragma GCC unroll 3
      for (int t = 0; t < 3; ++t) {
        e1[0][t] = edge[t][l];
        e1[1][t] = edge[3 + t][l];
        e2[0][t] = edge[6 + t][l];
        e2[1][t] = edge[9 + t][l];
      }
      double e = 0;
      stretch_row<0, 0, Gradient>(block, l, e1, e2, f1, f2, e);
      stretch_row<0, 1, Gradient>(block, l, e1, e2, f1, f2, e);
      stretch_row<1, 0, Gradient>(block, l, e1, e2, f1, f2, e);
      stretch_row<1, 1, Gradient>(block, l, e1, e2, f1, f2, e);
      en[l] = e;
      if (!Gradient) continue;
#pragma GCC unroll 3
      for (int t = 0; t < 3; ++t) {
        const double a0 = f1[0][t] * i1, a1 = f1[1][t] * i1, b0 = f2[0][t] * i2, b1 = f2[1][t] * i2;
        out[0 + t][l] = -a0 - b0;  // v00
        out[3 + t][l] = a0 - b1;   // v10
        out[6 + t][l] = -a1 + b0;  // v01
        out[9 + t][l] = a1 + b1;   // v11
      }
    }
    // Stored from local arrays: the vectorizer cannot tell the buffer's corner-major runs apart.
    for (std::size_t l = 0; l < lanes; ++l) energy[s0 + l] = en[l];
    if (Gradient)
      for (std::size_t k = 0; k < 12; ++k)
        for (std::size_t l = 0; l < lanes; ++l) force[k * cells + s0 + l] = out[k][l];
  }
}

MALHA_SIMD_CLONES void stretch_cells_gradient(std::size_t c0, std::size_t c1, std::size_t cells, const double* x, Eigen::Index n,
                                              const std::uint32_t* corner, const double* row, double i1, double i2, double* force,
                                              double* energy) {
  stretch_cells<true>(c0, c1, cells, x, n, corner, row, i1, i2, force, energy);
}
MALHA_SIMD_CLONES void stretch_cells_energy(std::size_t c0, std::size_t c1, std::size_t cells, const double* x, Eigen::Index n,
                                            const std::uint32_t* corner, const double* row, double i1, double i2, double* force,
                                            double* energy) {
  stretch_cells<false>(c0, c1, cells, x, n, corner, row, i1, i2, force, energy);
}
}  // namespace

double GridStretchKernel::evaluate(const Points& R, Points* G, double sign) const {
  double* force = scratch(kForce, 12 * cells_);
  double* energy = scratch(kEnergy, cells_);
  for_each_chunk(cells_, [&](std::size_t c0, std::size_t c1) {
    if (G)
      stretch_cells_gradient(c0, c1, cells_, R.data(), R.rows(), corner_.data(), row_.data(), i1_, i2_, force, energy);
    else
      stretch_cells_energy(c0, c1, cells_, R.data(), R.rows(), corner_.data(), row_.data(), i1_, i2_, force, energy);
  });
  if (G) gather_.add(force, sign, *G);
  return sum_in_order(energy, cells_);
}

// ---- bending ---------------------------------------------------------------------------------

GridBendingKernel::GridBendingKernel(const GridLayout& layout, const Eigen::MatrixX3d& s, const Eigen::MatrixX3d& B0,
                                     std::size_t num_dofs)
    : nodes_(layout.nodes.size()),
      cells_(layout.cell.size()),
      i11_(1 / (layout.h1 * layout.h1)),
      i22_(1 / (layout.h2 * layout.h2)),
      i12_(1 / (layout.h1 * layout.h2)),
      num_dofs_(num_dofs) {
  if (static_cast<std::size_t>(s.rows()) != 4 * cells_) throw Error("grid bending kernel: rows do not match the grid's cells");
  if (21 * nodes_ > std::numeric_limits<std::uint32_t>::max()) throw Error("grid bending kernel: too many nodes for its indices");
  const std::size_t N = nodes_, S = nodes_;  // the buffer's stride: nodes outnumber cells
  index_.resize(kNodeIndices * N);
  cell_corner_.resize(4 * cells_);
  for (std::size_t c = 0; c < cells_; ++c)
    for (std::size_t v = 0; v < 4; ++v) cell_corner_[4 * c + v] = layout.cell[c][v];
  row_.assign(kRowValues * padded(N, kNodeLanes), 0.0);
  cell_rows_.resize(4 * cells_);
  // The gather's entries: each node's stencils (prev +1, center -2, next +1), then each cell's
  // summed cross forces (v00 +1, v10 -1, v01 -1, v11 +1).
  std::vector<std::uint32_t> dof, entry;
  std::vector<double> coef;
  std::vector<std::uint32_t> node_of_row(4 * cells_);
  for (std::size_t p = 0; p < N; ++p) {
    const GridLayout::Node& node = layout.nodes[p];
    // The node's own DOF (row 4 c + 2 i + j sits at corner (i, j) of cell c, which is
    // cell[c][i + 2 j] in v00, v10, v01, v11 order) and one of its rows.
    std::uint32_t center = 0, some_row = 0;
    for (std::int32_t q : node.rows)
      if (q >= 0) {
        some_row = static_cast<std::uint32_t>(q);
        const std::uint32_t i = (some_row % 4) / 2, j = some_row % 2;
        center = layout.cell[some_row / 4][i + 2 * j];
        break;
      }
    for (std::size_t k = 0; k < 2; ++k) {
      const double c3[3] = {1, -2, 1};
      for (std::size_t t = 0; t < 3; ++t) {
        index_[kNodeIndices * p + 3 * k + t] = node.has[k] ? node.along[k][t] : center;
        if (!node.has[k]) continue;
        dof.push_back(node.along[k][t]);
        entry.push_back(static_cast<std::uint32_t>(3 * k * S + p));
        coef.push_back(c3[t]);
      }
    }
    index_[kNodeIndices * p + 6] = center;
    for (std::size_t r = 0; r < 4; ++r) {
      const std::int32_t q = node.rows[r];
      // An absent slot reads the node's own cell: with its zero weights it adds nothing, and a
      // non-finite position elsewhere cannot reach this node through it.
      index_[kNodeIndices * p + 7 + r] = (q >= 0 ? static_cast<std::uint32_t>(q) : some_row) / 4;
      if (q < 0) continue;  // zero weights: the slot contributes exactly nothing
      const auto qi = static_cast<Eigen::Index>(q);
      const auto& m = layout.frame[static_cast<std::size_t>(q)];
      const double values[9] = {m[0], m[1], m[2], s(qi, 0), s(qi, 1), s(qi, 2), B0(qi, 0), B0(qi, 1), B0(qi, 2)};
      for (std::size_t v = 0; v < 9; ++v) row_[blocked(p, 9 * r + v, kNodeLanes)] = values[v];
      node_of_row[static_cast<std::size_t>(q)] = static_cast<std::uint32_t>(p);
    }
  }
  const double c4[4] = {1, -1, -1, 1};
  for (std::size_t c = 0; c < cells_; ++c) {
    for (std::size_t k = 0; k < 4; ++k)  // row 4c + k sits in slot k of its node
      cell_rows_[k * cells_ + c] = static_cast<std::uint32_t>((6 + 3 * k) * S + node_of_row[4 * c + k]);
    for (std::size_t v = 0; v < 4; ++v) {
      dof.push_back(layout.cell[c][v]);
      entry.push_back(static_cast<std::uint32_t>(18 * S + c));
      coef.push_back(c4[v]);
    }
  }
  gather_ = make_gather(num_dofs, S, dof, entry, coef);
}

// Per node: two stencils 24 and their normal components 10; per slot the cross difference 12,
// its normal component 6, the frame 14, energy 9, weights 14, forces 21; the cells' sums 9; the
// gather 6 per entry (6 a node, 4 a cell).
double GridBendingKernel::flops() const {
  return static_cast<double>(nodes_) * (24 + 10 + 4 * 76 + 36) + static_cast<double>(cells_) * (9 + 24);
}

namespace {
constexpr std::size_t kNodeIndices = GridBendingKernel::kNodeIndices;
struct BendingArrays {
  const std::uint32_t* index;  // kNodeIndices per node
  const double* row;
  const double* cross;         // per cell, its raw cross difference, x y z arrays of `cells`
  std::size_t cells;
};

// Slot R of a node: its row's curvatures from the normal components A, B of the node's second
// differences and its cell's cross difference w (gathered, raw), in the row's frame; adds its
// energy to e and its forces along the normal to ga and gb (the stencils'), and returns its
// cross force in v.
template <int R, bool Gradient>
inline __attribute__((always_inline)) void bending_slot(const double* __restrict row, std::size_t l, double i12,
                                                        const double (&nv)[3], const double (&w)[3], double A, double B,
                                                        double (&ga)[3], double (&gb)[3], double (&v)[3], double& e) {
  auto at = [&](int k) { return row[static_cast<std::size_t>(9 * R + k) * kNodeLanes + l]; };
  const double X = (nv[0] * w[0] + nv[1] * w[1] + nv[2] * w[2]) * i12;
  // The row's frame: H' = L^-1 [H11 H12; H12 H22] L^-T.
  const double m11 = at(0), m21 = at(1), m22 = at(2);
  const double b11 = m11 * m11 * A, b12 = m11 * m21 * A + m11 * m22 * X, b22 = m21 * m21 * A + 2 * m21 * m22 * X + m22 * m22 * B;
  const double r11 = b11 - at(6), r12 = b12 - at(7), r22 = b22 - at(8);
  const double g11 = at(3) * r11, g12 = at(4) * r12, g22 = at(5) * r22;
  e += 0.5 * (g11 * r11 + g12 * r12 + g22 * r22);
  if (!Gradient) return;
  const double dA = g11 * m11 * m11 + g12 * m11 * m21 + g22 * m21 * m21;
  const double dB = g22 * m22 * m22;
  const double dX = (g12 * m11 * m22 + 2 * g22 * m21 * m22) * i12;
#pragma GCC unroll 3
  for (int t = 0; t < 3; ++t) {
    ga[t] += dA * nv[t];
    gb[t] += dB * nv[t];
    v[t] = dX * nv[t];
  }
}

// Nodes p0 .. p1 of bending, kNodeLanes at a time: a first loop gathers each node's second
// differences and normal, and per slot its cell's cross difference; a second runs the slots
// over contiguous arrays on SIMD lanes. The normal is the DOF's (nrm, one per DOF).
template <bool Gradient>
inline __attribute__((always_inline)) void bending_nodes(std::size_t p0, std::size_t p1, std::size_t N, const double* __restrict x,
                                                         Eigen::Index n, const double* __restrict nrm, const BendingArrays& arr,
                                                         double i11, double i22, double i12, double* __restrict force,
                                                         double* __restrict energy) {
  for (std::size_t s0 = p0; s0 < p1; s0 += kNodeLanes) {
    const std::size_t lanes = std::min(kNodeLanes, p1 - s0);
    double in[21][kNodeLanes];  // a, b, the normal, then per slot the raw cross difference
    for (std::size_t l = 0; l < lanes; ++l) {
      const std::size_t p = s0 + l;
      const std::uint32_t* ix = arr.index + kNodeIndices * p;
      for (int t = 0; t < 3; ++t) {
        const Eigen::Index o = t * n;
        in[t][l] = (x[ix[0] + o] + x[ix[2] + o] - 2 * x[ix[1] + o]) * i11;
        in[3 + t][l] = (x[ix[3] + o] + x[ix[5] + o] - 2 * x[ix[4] + o]) * i22;
      }
      for (int t = 0; t < 3; ++t) in[6 + t][l] = nrm[ix[6] + t * n];
#pragma GCC unroll 4
      for (std::size_t r = 0; r < 4; ++r) {
        const std::uint32_t c = ix[7 + r];
#pragma GCC unroll 3
        for (int t = 0; t < 3; ++t) in[9 + 3 * r + t][l] = arr.cross[c + static_cast<std::size_t>(t) * arr.cells];
      }
    }
    double out[18][kNodeLanes], en[kNodeLanes];  // the stencils' forces, each slot's cross force; the energy
    const double* block = arr.row + (s0 / kNodeLanes) * kRowValues * kNodeLanes;
    for (std::size_t l = 0; l < lanes; ++l) {
      double a[3], b[3], nv[3], ga[3] = {0, 0, 0}, gb[3] = {0, 0, 0}, w[4][3], v[4][3];
#pragma GCC unroll 3
      for (int t = 0; t < 3; ++t) {
        a[t] = in[t][l];
        b[t] = in[3 + t][l];
        nv[t] = in[6 + t][l];
#pragma GCC unroll 4
        for (int r = 0; r < 4; ++r) w[r][t] = in[9 + 3 * r + t][l];
      }
      const double A = nv[0] * a[0] + nv[1] * a[1] + nv[2] * a[2], B = nv[0] * b[0] + nv[1] * b[1] + nv[2] * b[2];
      double e = 0;
      bending_slot<0, Gradient>(block, l, i12, nv, w[0], A, B, ga, gb, v[0], e);
      bending_slot<1, Gradient>(block, l, i12, nv, w[1], A, B, ga, gb, v[1], e);
      bending_slot<2, Gradient>(block, l, i12, nv, w[2], A, B, ga, gb, v[2], e);
      bending_slot<3, Gradient>(block, l, i12, nv, w[3], A, B, ga, gb, v[3], e);
      en[l] = e;
      if (!Gradient) continue;
#pragma GCC unroll 3
      for (int t = 0; t < 3; ++t) {
        out[t][l] = ga[t] * i11;
        out[3 + t][l] = gb[t] * i22;
#pragma GCC unroll 4
        for (int r = 0; r < 4; ++r) out[6 + 3 * r + t][l] = v[r][t];
      }
    }
    for (std::size_t l = 0; l < lanes; ++l) energy[s0 + l] = en[l];
    if (Gradient)
      for (std::size_t k = 0; k < 18; ++k)
        for (std::size_t l = 0; l < lanes; ++l) force[k * N + s0 + l] = out[k][l];
  }
}

MALHA_SIMD_CLONES void bending_nodes_gradient(std::size_t p0, std::size_t p1, std::size_t N, const double* x, Eigen::Index n,
                                              const double* nrm, const BendingArrays& arr, double i11, double i22, double i12,
                                              double* force, double* energy) {
  bending_nodes<true>(p0, p1, N, x, n, nrm, arr, i11, i22, i12, force, energy);
}
MALHA_SIMD_CLONES void bending_nodes_energy(std::size_t p0, std::size_t p1, std::size_t N, const double* x, Eigen::Index n,
                                            const double* nrm, const BendingArrays& arr, double i11, double i22, double i12,
                                            double* force, double* energy) {
  bending_nodes<false>(p0, p1, N, x, n, nrm, arr, i11, i22, i12, force, energy);
}
}  // namespace

double GridBendingKernel::evaluate(const Points& R, const Points& n, Points* G, double sign) const {
  if (static_cast<std::size_t>(n.rows()) != num_dofs_ || static_cast<std::size_t>(R.rows()) != num_dofs_)
    throw Error("grid bending kernel: " + std::to_string(R.rows()) + " positions and " + std::to_string(n.rows()) +
                " normals for " + std::to_string(num_dofs_) + " DOFs");
  double* force = scratch(kForce, 21 * nodes_);
  double* energy = scratch(kEnergy, nodes_);
  double* w = scratch(kCross, 3 * cells_);
  // Each cell's cross difference v11 - v10 - v01 + v00 once, for the four rows that share it.
  {
    const double* x = R.data();
    const Eigen::Index rn = R.rows();
    const auto cells = static_cast<long>(cells_);
#ifdef _OPENMP
#pragma omp parallel for schedule(static) num_threads(threads()) if (threaded(cells_))
#endif
    for (long c = 0; c < cells; ++c) {
      const std::uint32_t* v = cell_corner_.data() + 4 * c;
      for (Eigen::Index t = 0; t < 3; ++t)
        w[static_cast<std::size_t>(c) + static_cast<std::size_t>(t) * cells_] =
            x[v[3] + t * rn] - x[v[1] + t * rn] - x[v[2] + t * rn] + x[v[0] + t * rn];
    }
  }
  const BendingArrays arr{index_.data(), row_.data(), w, cells_};
  const std::size_t S = nodes_;
  for_each_chunk(nodes_, [&](std::size_t p0, std::size_t p1) {
    if (G)
      bending_nodes_gradient(p0, p1, S, R.data(), R.rows(), n.data(), arr, i11_, i22_, i12_, force, energy);
    else
      bending_nodes_energy(p0, p1, S, R.data(), R.rows(), n.data(), arr, i11_, i22_, i12_, force, energy);
  });
  if (G) {
    // Each cell's four rows' cross forces, summed in corner order.
    double* f = force;
    const auto cells = static_cast<long>(cells_);
#ifdef _OPENMP
#pragma omp parallel for schedule(static) num_threads(threads()) if (threaded(cells_))
#endif
    for (long c = 0; c < cells; ++c)
      for (std::size_t t = 0; t < 3; ++t) {
        const auto ci = static_cast<std::size_t>(c);
        double v = 0;
        for (std::size_t k = 0; k < 4; ++k) v += f[cell_rows_[k * cells_ + ci] + t * S];
        f[(18 + t) * S + ci] = v;
      }
    gather_.add(force, sign, *G);
  }
  return sum_in_order(energy, nodes_);
}

}  // namespace malha
