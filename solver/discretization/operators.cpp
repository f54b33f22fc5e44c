#include "malha/solver/discretization/operators.hpp"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <cmath>

#include "malha/topology/error.hpp"

namespace malha {

namespace {
using Triplets = std::vector<Eigen::Triplet<double, int>>;

void add_row(Triplets& t, int row, std::initializer_list<std::pair<Vertex, double>> terms) {
  for (const auto& [v, c] : terms) {
    if (!v.valid()) return;  // natural boundary condition: the whole row is zero
  }
  for (const auto& [v, c] : terms) t.emplace_back(row, static_cast<int>(v.idx()), c);
}

RowSparseMatrix from_triplets(std::size_t rows, std::size_t cols, const Triplets& t) {
  RowSparseMatrix m(static_cast<int>(rows), static_cast<int>(cols));
  m.setFromTriplets(t.begin(), t.end());  // sums repeated DOFs (e.g. a step onto the same pole)
  m.prune(0.0);                           // and drops the exact zeros that leaves
  m.makeCompressed();
  return m;
}
// The rows of grid_operators in the grid's terms (GridLayout), in its row order.
std::shared_ptr<const GridLayout> grid_layout(const GridSurface& g, const std::vector<NodeStencil>& stencil, std::size_t rows) {
  auto layout = std::make_shared<GridLayout>();
  layout->h1 = g.h1;
  layout->h2 = g.h2;
  const int cell_cols = g.node_cols - 1;
  for (int m = 0; m + 1 < g.node_rows; ++m)
    for (int n = 0; n < cell_cols; ++n)
      layout->cell.push_back({g.node_vertex[g.node(m, n)], g.node_vertex[g.node(m + 1, n)], g.node_vertex[g.node(m, n + 1)],
                              g.node_vertex[g.node(m + 1, n + 1)]});
  layout->nodes.resize(g.num_nodes());
  for (int m = 0; m < g.node_rows; ++m)
    for (int n = 0; n < g.node_cols; ++n) {
      GridLayout::Node& node = layout->nodes[g.node(m, n)];
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j) {
          // The node is corner (i, j) of cell (m - i, n - j).
          const int cm = m - i, cn = n - j;
          if (cm < 0 || cn < 0 || cm + 1 >= g.node_rows || cn + 1 >= g.node_cols) continue;
          node.rows[static_cast<std::size_t>(2 * i + j)] = 4 * (cm * cell_cols + cn) + 2 * i + j;
        }
      if (stencil.empty()) continue;
      const NodeStencil& s = stencil[g.node(m, n)];
      for (int k = 0; k < 2; ++k) {
        node.has[k] = s.prev[k].valid() && s.next[k].valid();
        if (node.has[k]) node.along[k] = {s.prev[k].idx(), s.center.idx(), s.next[k].idx()};
      }
    }
  layout->frame.assign(rows, {1.0, 0.0, 1.0});
  return layout;
}

}  // namespace

DifferenceOperators grid_operators(const GridSurface& g, bool with_bending) {
  DifferenceOperators ops;
  ops.num_dofs = g.mesh.num_vertices();
  ops.has_bending = with_bending;
  const double h1 = g.h1, h2 = g.h2;
  std::vector<NodeStencil> stencil;
  if (with_bending) {
    stencil.resize(g.num_nodes());
    for (int m = 0; m < g.node_rows; ++m)
      for (int n = 0; n < g.node_cols; ++n) stencil[g.node(m, n)] = node_stencil(g, m, n);
  }
  Triplets d[2], h11, h22, h12;
  int row = 0;
  for (int m = 0; m + 1 < g.node_rows; ++m)
    for (int n = 0; n + 1 < g.node_cols; ++n) {
      const Vertex v00 = g.vertex(m, n), v10 = g.vertex(m + 1, n), v01 = g.vertex(m, n + 1), v11 = g.vertex(m + 1, n + 1);
      for (int i = 0; i < 2; ++i)
        for (int j = 0; j < 2; ++j) {
          // Corner (m + i, n + j): the cell's a1 edge on side j and a2 edge on side i.
          const Vertex a1_from = j ? v01 : v00, a1_to = j ? v11 : v10;
          const Vertex a2_from = i ? v10 : v00, a2_to = i ? v11 : v01;
          add_row(d[0], row, {{a1_to, 1.0 / h1}, {a1_from, -1.0 / h1}});
          add_row(d[1], row, {{a2_to, 1.0 / h2}, {a2_from, -1.0 / h2}});
          const Vertex corner = g.vertex(m + i, n + j);
          ops.row_dof.push_back(corner.idx());
          if (with_bending) {
            const NodeStencil& s = stencil[g.node(m + i, n + j)];
            add_row(h11, row, {{s.next[0], 1 / (h1 * h1)}, {s.center, -2 / (h1 * h1)}, {s.prev[0], 1 / (h1 * h1)}});
            add_row(h22, row, {{s.next[1], 1 / (h2 * h2)}, {s.center, -2 / (h2 * h2)}, {s.prev[1], 1 / (h2 * h2)}});
            const double c = 1 / (h1 * h2);
            add_row(h12, row, {{v11, c}, {v10, -c}, {v01, -c}, {v00, c}});
          }
          ++row;
        }
    }
  const std::size_t rows = ops.row_dof.size();
  ops.grid = grid_layout(g, stencil, rows);
  ops.weight = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(rows), 0.25 * h1 * h2);
  for (int k = 0; k < 2; ++k) ops.D[k] = from_triplets(rows, ops.num_dofs, d[k]);
  if (with_bending) {
    ops.H11 = from_triplets(rows, ops.num_dofs, h11);
    ops.H22 = from_triplets(rows, ops.num_dofs, h22);
    ops.H12 = from_triplets(rows, ops.num_dofs, h12);
  }
  return ops;
}

void to_rest_frame(DifferenceOperators& ops, const Points& rest) {
  const std::size_t rows = ops.num_rows();
  const Eigen::MatrixX3d g1 = ops.D[0] * rest, g2 = ops.D[1] * rest;
  Triplets d[2], h11, h12, h22;
  std::shared_ptr<GridLayout> layout = ops.grid ? std::make_shared<GridLayout>(*ops.grid) : nullptr;
  auto add = [](Triplets& t, int q, const RowSparseMatrix& A, double c) {
    if (c == 0.0) return;
    for (RowSparseMatrix::InnerIterator it(A, q); it; ++it) t.emplace_back(q, static_cast<int>(it.col()), c * it.value());
  };
  for (int q = 0; q < static_cast<int>(rows); ++q) {
    const double G11 = g1.row(q).squaredNorm(), G12 = g1.row(q).dot(g2.row(q)), G22 = g2.row(q).squaredNorm();
    const double det = G11 * G22 - G12 * G12;
    if (!(G11 > 0) || !(det > 1e-12 * G11 * G22)) {
      ops.weight[q] = 0;  // a cell corner with no rest area: the cell's other corners carry it
      if (layout) layout->frame[static_cast<std::size_t>(q)] = {0.0, 0.0, 0.0};
      continue;
    }
    const double L11 = std::sqrt(G11), L21 = G12 / L11, L22 = std::sqrt(det) / L11;
    const double m11 = 1 / L11, m21 = -L21 / (L11 * L22), m22 = 1 / L22;  // L^-1
    if (layout) {
      // Composed with the frame the rows had (the identity from grid_operators).
      const auto& f = layout->frame[static_cast<std::size_t>(q)];
      layout->frame[static_cast<std::size_t>(q)] = {m11 * f[0], m21 * f[0] + m22 * f[1], m22 * f[2]};
    }
    ops.weight[q] *= L11 * L22;                                               // sqrt(det G0)
    add(d[0], q, ops.D[0], m11);
    add(d[1], q, ops.D[0], m21);
    add(d[1], q, ops.D[1], m22);
    if (ops.has_bending) {
      add(h11, q, ops.H11, m11 * m11);
      add(h12, q, ops.H11, m11 * m21);
      add(h12, q, ops.H12, m11 * m22);
      add(h22, q, ops.H11, m21 * m21);
      add(h22, q, ops.H12, 2 * m21 * m22);
      add(h22, q, ops.H22, m22 * m22);
    }
  }
  ops.grid = layout;
  for (int k = 0; k < 2; ++k) ops.D[k] = from_triplets(rows, ops.num_dofs, d[k]);
  if (ops.has_bending) {
    ops.H11 = from_triplets(rows, ops.num_dofs, h11);
    ops.H12 = from_triplets(rows, ops.num_dofs, h12);
    ops.H22 = from_triplets(rows, ops.num_dofs, h22);
  }
}

namespace {

// A mesh row's triangle: its vertices, polygon, share of the polygon, and the frame its first
// differences are taken in (3D unit axes along a1 and across it, and the normal).
struct RowTriangle {
  std::array<std::uint32_t, 3> vertices;
  std::uint32_t face;
  double share;
  Eigen::Vector3d axis1, axis2, normal;
};

// Second differences of a mesh, one set per row (Terzopoulos's B_ij = n . r_ij in the row's
// frame, as a grid's), in two passes.
//
// First, each row's triangle fits a quadratic. The first differences of the piecewise-linear
// surface jump across each edge; for a constant r_ij the jump across an edge with outward
// in-plane normal m is m . (g' - g), g and g' the slopes of the two triangles (the neighbour
// unfolded into this triangle's plane about the edge). Three edges give three equations for
// r_11, r_12, r_22, exact for a quadratic surface. A polygon's triangles across an edge (its
// neighbours' or, across a diagonal, its own) are taken at their shares. A boundary edge has a
// mirror image of the triangle beyond it that does not bend (that edge's jump is zero).
//
// That fit alone is not consistent on an irregular triangulation: each triangle's quadratic
// has its own slope across a shared edge, so the energy's variation does not pass the patch
// test and a cantilever hung 8-11% low at every resolution. So, second, each edge gets one slope
// across it, the mean of what the quadratics on its two sides say at its midpoint, and each
// row's r_ij is recovered from those by Green's theorem, as Morley's element does:
// A r_ij = sum_e |e| (s_e - m_e . g) m_ei m_ej, s_e the edge's slope along m_e. Exact for a
// quadratic (both fits are), and two triangles now agree on what crosses their edge.
constexpr double kMostIllConditioned = 50;  // a right isosceles triangle's is 5.8, an equilateral one's 3.0

using EdgeRows = std::vector<std::pair<std::uint64_t, std::uint32_t>>;  // (edge key, row), sorted
std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) { return (std::uint64_t{std::min(a, b)} << 32) | std::max(a, b); }

EdgeRows rows_by_edge(const std::vector<RowTriangle>& rows) {
  EdgeRows by_edge;
  by_edge.reserve(3 * rows.size());
  for (std::uint32_t r = 0; r < rows.size(); ++r)
    for (int i = 0; i < 3; ++i)
      by_edge.emplace_back(edge_key(rows[r].vertices[static_cast<std::size_t>(i)], rows[r].vertices[static_cast<std::size_t>((i + 1) % 3)]), r);
  std::sort(by_edge.begin(), by_edge.end());
  return by_edge;
}

// One row's quadratic fit: r_ij = sum_k h[c][k] R(dofs[k]) (c = 11, 12, 22), and per edge i
// its outward normal m[i], length and what the fit says the slope across it is at its
// midpoint, m . g + sum_c slope(i, c) r_c (g the triangle's own slope, lin(i, v) its hats').
struct TriangleFit {
  bool bends = false;  // not a sliver
  std::vector<std::uint32_t> dofs;
  std::array<std::vector<double>, 3> h;
  Eigen::Matrix3d lin = Eigen::Matrix3d::Zero(), slope = Eigen::Matrix3d::Zero();
  std::array<Eigen::Vector2d, 3> m;
  std::array<double, 3> length{};
  double area = 0;
  std::array<std::vector<std::pair<std::uint32_t, double>>, 3> beyond;  // (row, share) across each edge
  std::array<std::vector<std::pair<std::uint32_t, double>>, 3> beside;  // (row, share) on this side, this row first
};

// Slopes of the linear interpolant over three chart points: the hat functions' gradients.
std::array<Eigen::Vector2d, 3> hats(const Eigen::Vector2d q[3]) {
  Eigen::Matrix2d A;
  A << (q[1] - q[0]).transpose(), (q[2] - q[0]).transpose();
  const Eigen::Matrix2d Ai = A.inverse();  // g = Ai (f1 - f0, f2 - f0)
  return {-Ai.col(0) - Ai.col(1), Ai.col(0), Ai.col(1)};
}
// r_11, r_12, r_22's basis of the symmetric 2 x 2 Hessians.
Eigen::Matrix2d hessian_basis(int c) {
  Eigen::Matrix2d B = Eigen::Matrix2d::Zero();
  if (c == 0) B(0, 0) = 1;
  if (c == 1) B(0, 1) = B(1, 0) = 1;
  if (c == 2) B(1, 1) = 1;
  return B;
}
// The interpolant's slope over the chart points q of the quadratic 1/2 x^T B_c x.
Eigen::Vector2d quadratic_slope(const Eigen::Vector2d q[3], const std::array<Eigen::Vector2d, 3>& g, int c) {
  const Eigen::Matrix2d B = hessian_basis(c);
  Eigen::Vector2d s = Eigen::Vector2d::Zero();
  for (int v = 0; v < 3; ++v) s += 0.5 * q[v].dot(B * q[v]) * g[static_cast<std::size_t>(v)];
  return s;
}

std::uint32_t local_dof(std::vector<std::uint32_t>& dofs, std::uint32_t dof) {
  for (std::uint32_t k = 0; k < dofs.size(); ++k)
    if (dofs[k] == dof) return k;
  dofs.push_back(dof);
  return static_cast<std::uint32_t>(dofs.size() - 1);
}

// The rows with row r's edge i (a to b, outward normal m) sorted into fit's beside and beyond
// at their shares: those of r's polygon whose third corner lies on r's side (r first), and
// every other, whose third corners this returns.
std::vector<std::uint32_t> sort_sides(std::uint32_t r, int i, const std::vector<RowTriangle>& rows, const EdgeRows& by_edge,
                                      const Points& rest, const Eigen::Vector3d& m, TriangleFit& fit) {
  const RowTriangle& t = rows[r];
  const std::uint32_t ia = t.vertices[static_cast<std::size_t>(i)], ib = t.vertices[static_cast<std::size_t>((i + 1) % 3)];
  const Eigen::Vector3d a = rest.row(ia).transpose();
  std::vector<std::uint32_t> corners;
  fit.beside[static_cast<std::size_t>(i)].emplace_back(r, t.share);
  const std::uint64_t key = edge_key(ia, ib);
  for (auto it = std::lower_bound(by_edge.begin(), by_edge.end(), std::make_pair(key, std::uint32_t{0}));
       it != by_edge.end() && it->first == key; ++it) {
    const std::uint32_t other = it->second;
    if (other == r) continue;
    std::uint32_t corner = 0;
    for (std::uint32_t v : rows[other].vertices)
      if (v != ia && v != ib) corner = v;
    const bool same_polygon = rows[other].face == t.face;
    if (same_polygon && (rest.row(corner).transpose() - a).dot(m) <= 0) {  // this side of a diagonal
      fit.beside[static_cast<std::size_t>(i)].emplace_back(other, rows[other].share);
      continue;
    }
    fit.beyond[static_cast<std::size_t>(i)].emplace_back(other, rows[other].share);
    corners.push_back(corner);
  }
  return corners;
}

TriangleFit fit_quadratic(std::uint32_t r, const std::vector<RowTriangle>& rows, const EdgeRows& by_edge, const Points& rest) {
  const RowTriangle& t = rows[r];
  TriangleFit fit;
  fit.dofs.assign(t.vertices.begin(), t.vertices.end());
  const Eigen::Vector3d origin = rest.row(t.vertices[0]).transpose();
  auto chart = [&](const Eigen::Vector3d& x) { return Eigen::Vector2d((x - origin).dot(t.axis1), (x - origin).dot(t.axis2)); };
  Eigen::Vector2d own[3];
  for (int v = 0; v < 3; ++v) own[v] = chart(rest.row(t.vertices[static_cast<std::size_t>(v)]).transpose());
  const auto own_g = hats(own);
  fit.area = 0.5 * std::abs((own[1] - own[0]).x() * (own[2] - own[0]).y() - (own[1] - own[0]).y() * (own[2] - own[0]).x());
  Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
  std::array<std::vector<std::pair<std::uint32_t, double>>, 3> jump;  // per edge: (local dof, coefficient)
  for (int i = 0; i < 3; ++i) {
    const std::uint32_t ia = t.vertices[static_cast<std::size_t>(i)], ib = t.vertices[static_cast<std::size_t>((i + 1) % 3)],
                        io = t.vertices[static_cast<std::size_t>((i + 2) % 3)];
    const Eigen::Vector3d a = rest.row(ia).transpose(), b = rest.row(ib).transpose(), o = rest.row(io).transpose();
    const Eigen::Vector3d along = (b - a).normalized();
    Eigen::Vector3d m = along.cross(t.normal);
    if (m.dot(o - a) > 0) m = -m;  // outward from the triangle
    const Eigen::Vector2d m2(m.dot(t.axis1), m.dot(t.axis2));
    fit.m[static_cast<std::size_t>(i)] = m2;
    fit.length[static_cast<std::size_t>(i)] = (own[(i + 1) % 3] - own[i]).norm();
    auto unfolded = [&](const Eigen::Vector3d& x) {
      const double s = (x - a).dot(along);
      return chart(a + s * along + ((x - a) - s * along).norm() * m);
    };
    const std::vector<std::uint32_t> corners = sort_sides(r, i, rows, by_edge, rest, m, fit);
    auto& beyond = fit.beyond[static_cast<std::size_t>(i)];
    double total = 0;
    for (const auto& [other, share] : beyond) total += share;
    for (int v = 0; v < 3; ++v) fit.lin(i, v) = m2.dot(own_g[static_cast<std::size_t>(v)]);
    const Eigen::Vector2d mid = 0.5 * (own[i] + own[(i + 1) % 3]);
    for (int c = 0; c < 3; ++c) fit.slope(i, c) = m2.dot(hessian_basis(c) * mid - quadratic_slope(own, own_g, c));
    const Eigen::Vector2d edge_q[2] = {chart(a), chart(b)};
    if (beyond.empty()) {  // the boundary's unbending mirror image: calibration only
      const Eigen::Vector2d q[3] = {edge_q[0], edge_q[1], unfolded(o)};
      const auto g = hats(q);
      for (int c = 0; c < 3; ++c) P(i, c) = m2.dot(quadratic_slope(q, g, c) - quadratic_slope(own, own_g, c));
      continue;
    }
    for (std::size_t k = 0; k < beyond.size(); ++k) {
      beyond[k].second /= total;
      const double w = beyond[k].second;
      const Eigen::Vector2d q[3] = {edge_q[0], edge_q[1], unfolded(rest.row(corners[k]).transpose())};
      const auto g = hats(q);
      for (int c = 0; c < 3; ++c) P(i, c) += w * m2.dot(quadratic_slope(q, g, c) - quadratic_slope(own, own_g, c));
      const std::uint32_t dofs[3] = {ia, ib, corners[k]};
      for (int v = 0; v < 3; ++v) jump[static_cast<std::size_t>(i)].emplace_back(local_dof(fit.dofs, dofs[v]), w * m2.dot(g[static_cast<std::size_t>(v)]));
    }
    for (int v = 0; v < 3; ++v) jump[static_cast<std::size_t>(i)].emplace_back(v, -fit.lin(i, v));
  }
  // A sliver (a UV sphere's pole triangles, ever thinner as its columns multiply) measures
  // curvature ill-conditioned, with an error that grows with refinement: its rows stay empty
  // and it carries no bending (its area's bending energy is lost, as at a grid's pole rows).
  const Eigen::Vector3d sigma = Eigen::JacobiSVD<Eigen::Matrix3d>(P).singularValues();
  if (!(sigma[2] > sigma[0] / kMostIllConditioned)) return fit;
  fit.bends = true;
  const Eigen::Matrix3d Pi = P.inverse();
  for (int c = 0; c < 3; ++c) {
    fit.h[static_cast<std::size_t>(c)].assign(fit.dofs.size(), 0.0);
    for (int i = 0; i < 3; ++i)
      for (const auto& [k, coef] : jump[static_cast<std::size_t>(i)]) fit.h[static_cast<std::size_t>(c)][k] += Pi(c, i) * coef;
  }
  return fit;
}

// coefficient * (the slope fit f says crosses its edge i, outward) added to the combination
// (dofs, coefs) of DOF positions.
void add_edge_slope(const TriangleFit& f, int i, double coefficient, std::vector<std::uint32_t>& dofs, std::vector<double>& coefs) {
  auto add = [&](std::uint32_t dof, double c) {
    const std::uint32_t k = local_dof(dofs, dof);
    if (k == coefs.size()) coefs.push_back(0.0);
    coefs[k] += coefficient * c;
  };
  for (int v = 0; v < 3; ++v) add(f.dofs[static_cast<std::size_t>(v)], f.lin(i, v));
  for (int c = 0; c < 3; ++c)
    for (std::size_t k = 0; k < f.dofs.size(); ++k) add(f.dofs[k], f.slope(i, c) * f.h[static_cast<std::size_t>(c)][k]);
}

int edge_index(const TriangleFit& f, std::uint32_t a, std::uint32_t b) {
  for (int i = 0; i < 3; ++i) {
    const std::uint32_t p = f.dofs[static_cast<std::size_t>(i)], q = f.dofs[static_cast<std::size_t>((i + 1) % 3)];
    if ((p == a && q == b) || (p == b && q == a)) return i;
  }
  throw Error("internal: a row across an edge does not have it");
}

// Row r's r_11, r_12, r_22 from the slopes its edges share (Morley's recovery, above): the
// fit's own, plus per edge (|e| / A) (s_e - s_fit) m_ei m_ej. s_e is the mean of the outward
// slopes the bending fits on this side say (a polygon's triangles with the edge; a triangle's
// own) and the opposite of those beyond (whose outward is the other way), each side at its
// shares: every row with the edge sees the same s_e.
void add_recovered_rows(std::uint32_t r, const std::vector<TriangleFit>& fits, Triplets h[3]) {
  const TriangleFit& f = fits[r];
  std::vector<std::uint32_t> dofs = f.dofs;
  std::array<std::vector<double>, 3> coefs = f.h;
  auto bending_share = [&](const std::vector<std::pair<std::uint32_t, double>>& side) {
    double total = 0;
    for (const auto& [other, share] : side)
      if (fits[other].bends) total += share;
    return total;
  };
  for (int i = 0; i < 3; ++i) {
    const auto& beside = f.beside[static_cast<std::size_t>(i)];
    const auto& beyond = f.beyond[static_cast<std::size_t>(i)];
    const double here = bending_share(beside), there = bending_share(beyond);
    if (!(there > 0)) continue;  // a boundary, or only slivers beyond: the fit's own slope
    std::vector<std::uint32_t> edge_dofs;
    std::vector<double> correction;  // s_e - s_fit
    add_edge_slope(f, i, -1.0, edge_dofs, correction);
    const std::uint32_t a = f.dofs[static_cast<std::size_t>(i)], b = f.dofs[static_cast<std::size_t>((i + 1) % 3)];
    for (const auto& [other, share] : beside)
      if (fits[other].bends) add_edge_slope(fits[other], edge_index(fits[other], a, b), 0.5 * share / here, edge_dofs, correction);
    for (const auto& [other, share] : beyond)
      if (fits[other].bends) add_edge_slope(fits[other], edge_index(fits[other], a, b), -0.5 * share / there, edge_dofs, correction);
    const Eigen::Vector2d& m = f.m[static_cast<std::size_t>(i)];
    const double scale = f.length[static_cast<std::size_t>(i)] / f.area, basis[3] = {m.x() * m.x(), m.x() * m.y(), m.y() * m.y()};
    std::vector<std::uint32_t> local(edge_dofs.size());
    for (std::size_t k = 0; k < edge_dofs.size(); ++k) local[k] = local_dof(dofs, edge_dofs[k]);
    for (auto& c : coefs) c.resize(dofs.size(), 0.0);
    for (std::size_t k = 0; k < edge_dofs.size(); ++k)
      for (int c = 0; c < 3; ++c) coefs[static_cast<std::size_t>(c)][local[k]] += scale * basis[c] * correction[k];
  }
  for (int c = 0; c < 3; ++c)
    for (std::size_t k = 0; k < dofs.size(); ++k)
      h[c].emplace_back(static_cast<int>(r), static_cast<int>(dofs[k]), coefs[static_cast<std::size_t>(c)][k]);
}

void add_second_differences(DifferenceOperators& ops, const std::vector<RowTriangle>& rows, const Points& rest) {
  const EdgeRows by_edge = rows_by_edge(rows);
  std::vector<TriangleFit> fits;
  fits.reserve(rows.size());
  for (std::uint32_t r = 0; r < rows.size(); ++r) fits.push_back(fit_quadratic(r, rows, by_edge, rest));
  Triplets h[3];
  for (std::uint32_t r = 0; r < rows.size(); ++r)
    if (fits[r].bends) add_recovered_rows(r, fits, h);
  ops.H11 = from_triplets(rows.size(), ops.num_dofs, h[0]);
  ops.H12 = from_triplets(rows.size(), ops.num_dofs, h[1]);
  ops.H22 = from_triplets(rows.size(), ops.num_dofs, h[2]);
  ops.has_bending = true;
  for (const RowTriangle& t : rows) ops.row_triangle.push_back(t.vertices);
}

}  // namespace

// Larger polygons are refused: each is k (k - 2) triangles.
constexpr std::size_t kMostPolygonCorners = 512;

DifferenceOperators mesh_operators(const HalfedgeMesh& mesh, const Points& rest,
                                   const std::vector<std::vector<Eigen::Vector2d>>* face_uv, bool with_bending) {
  DifferenceOperators ops;
  std::vector<RowTriangle> row_triangles;
  ops.num_dofs = mesh.num_vertices();
  Triplets d[2];
  std::vector<double> weights;
  // A triangle mesh's sizes (a quad has four rows): one import of a million triangles spent a
  // tenth of its time growing these.
  const std::size_t expected = mesh.num_faces();
  for (Triplets& t : d) t.reserve(3 * expected);
  weights.reserve(expected);
  ops.row_dof.reserve(expected);
  int row = 0;
  // UV orientation: +1 where the texture runs counter-clockwise seen along the face's own
  // normal; each connected shell must agree with itself (a mirrored chart inside one would flip
  // a1 against a2 across a seam). Shells may differ: a mirrored chart as a whole changes no
  // energy (it turns a2, and the 12 terms enter squared).
  VertexData<std::uint32_t> shell;
  std::vector<int> first_sign;
  if (face_uv) first_sign.assign(mesh.connected_components(shell), 0);
  for (Face f : mesh.faces()) {
    const std::vector<Vertex> vs = mesh.vertices(f);
    const std::size_t k = vs.size();
    const std::vector<Eigen::Vector2d>* uv = face_uv ? &(*face_uv)[f.idx()] : nullptr;
    Eigen::Vector3d face_normal = Eigen::Vector3d::Zero();  // Newell: the face's own winding
    for (std::size_t i = 0; i < k; ++i)
      face_normal += Eigen::Vector3d(rest.row(vs[i].idx())).cross(Eigen::Vector3d(rest.row(vs[(i + 1) % k].idx())));
    // A k-gon is the mean of its k fan triangulations (a quad: both diagonals at half weight),
    // so no diagonal is preferred. Each distinct triangle is one row, its vertices in index
    // order: the rows do not depend on where the face starts or which way it runs.
    // A polygon of k corners has k (k - 2) fan triangles: sorted and merged, not searched
    // one by one (a 400-gon took a minute that way).
    if (k > kMostPolygonCorners)
      throw Error("face " + std::to_string(f.idx() + 1) + " has " + std::to_string(k) + " corners, more than " +
                  std::to_string(kMostPolygonCorners) + ": a polygon is the mean of its fan triangulations (k (k - 2) " +
                  "triangles), so triangulate a polygon this large first");
    std::vector<std::array<std::uint32_t, 3>> fans;
    fans.reserve(k == 3 ? 1 : k * (k - 2));
    for (std::size_t s = 0; s < (k == 3 ? 1 : k); ++s)
      for (std::size_t i = 1; i + 1 < k; ++i) {
        std::array<std::uint32_t, 3> t = {vs[s].idx(), vs[(s + i) % k].idx(), vs[(s + i + 1) % k].idx()};
        std::sort(t.begin(), t.end());
        fans.push_back(t);
      }
    std::sort(fans.begin(), fans.end());
    const double fan_share = k == 3 ? 1.0 : 1.0 / static_cast<double>(k);
    std::vector<std::pair<std::array<std::uint32_t, 3>, double>> triangles;
    for (const std::array<std::uint32_t, 3>& t : fans) {
      if (!triangles.empty() && triangles.back().first == t) triangles.back().second += fan_share;
      else triangles.push_back({t, fan_share});
    }
    double face_area = 0;
    for (const auto& [tri, share] : triangles) {
      const Eigen::Vector3d a = rest.row(tri[0]), b = rest.row(tri[1]), c = rest.row(tri[2]);
      const Eigen::Vector3d n = (b - a).cross(c - a);
      const double area = 0.5 * n.norm();
      // A triangle with no rest area (two corners of a quad on one point, as at an unwelded
      // pole) carries no strain: the face's other triangles stand for it, as a grid's pole rows do.
      if (!(area > 1e-14 * std::max({(b - a).squaredNorm(), (c - a).squaredNorm(), (c - b).squaredNorm()}))) continue;
      face_area += area;
      const Eigen::Vector3d e1 = (b - a).normalized(), e2 = n.normalized().cross(e1);
      // Rest coordinates in the triangle's frame; gradients of the three hat functions.
      const Eigen::Vector2d p[3] = {{0, 0}, {(b - a).dot(e1), (b - a).dot(e2)}, {(c - a).dot(e1), (c - a).dot(e2)}};
      // The frame's axes: the edge's direction, or with texture coordinates dx/du.
      Eigen::Vector2d axis1(1, 0);
      if (uv) {
        Eigen::Vector2d w[3];
        for (int i = 0; i < 3; ++i)
          for (std::size_t corner = 0; corner < k; ++corner)
            if (vs[corner].idx() == tri[static_cast<std::size_t>(i)]) w[i] = (*uv)[corner];
        Eigen::Matrix2d J, P;
        J << w[1] - w[0], w[2] - w[0];
        P << p[1] - p[0], p[2] - p[0];
        const double det = J.determinant(), scale = (w[1] - w[0]).squaredNorm() + (w[2] - w[0]).squaredNorm();
        if (!(std::abs(det) > 1e-12 * scale))
          throw Error("face " + std::to_string(f.idx() + 1) + ": its texture coordinates (vt) have no area, so they give no parameter directions");
        // det P > 0 along n; turned to the face's own normal, det J's sign is the texture's turn.
        const int sign = (det > 0) == (n.dot(face_normal) > 0) ? 1 : -1;
        int& shell_sign = first_sign[shell[vs[0]]];
        if (shell_sign == 0) shell_sign = sign;
        if (sign != shell_sign)
          throw Error("face " + std::to_string(f.idx() + 1) + ": its texture coordinates (vt) are flipped against the faces before it "
                      "in its shell (a mirrored chart): parameters \"uv\" needs one orientation per shell");
        axis1 = (P * J.inverse()).col(0).normalized();
      }
      const Eigen::Vector2d axis2(-axis1.y(), axis1.x());
      for (int i = 0; i < 3; ++i) {
        const Eigen::Vector2d& pj = p[(i + 1) % 3];
        const Eigen::Vector2d& pk = p[(i + 2) % 3];
        // grad phi_i is perpendicular to the opposite edge, |grad| = 1 / height.
        const Eigen::Vector2d grad = Eigen::Vector2d(pj.y() - pk.y(), pk.x() - pj.x()) / (2 * area);
        d[0].emplace_back(row, static_cast<int>(tri[static_cast<std::size_t>(i)]), grad.dot(axis1));
        d[1].emplace_back(row, static_cast<int>(tri[static_cast<std::size_t>(i)]), grad.dot(axis2));
      }
      weights.push_back(share * area);
      ops.row_dof.push_back(tri[0]);
      const Eigen::Vector3d unit = n.normalized();
      row_triangles.push_back({tri, f.idx(), share, axis1.x() * e1 + axis1.y() * e2, axis2.x() * e1 + axis2.y() * e2, unit});
      ++row;
    }
    if (!(face_area > 0)) throw Error("face " + std::to_string(f.idx()) + " has zero rest area");
  }
  for (int k = 0; k < 2; ++k) ops.D[k] = from_triplets(ops.row_dof.size(), ops.num_dofs, d[k]);
  ops.weight = Eigen::Map<const Eigen::VectorXd>(weights.data(), static_cast<Eigen::Index>(weights.size()));
  if (with_bending) add_second_differences(ops, row_triangles, rest);
  return ops;
}

}  // namespace malha
