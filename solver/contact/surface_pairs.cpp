#include "malha/solver/contact/surface_pairs.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "malha/solver/contact/collect_impl.hpp"
#include "malha/solver/state.hpp"

namespace malha {

namespace {

struct Box {
  Eigen::Array3d lo, hi;
  bool overlaps(const Box& o) const { return (lo <= o.hi).all() && (o.lo <= hi).all(); }
};

template <std::size_t K>
Box swept_box(const std::array<std::uint32_t, K>& nodes, const Points& X0, const Points& X1, double margin) {
  Box b{Eigen::Array3d::Constant(HUGE_VAL), Eigen::Array3d::Constant(-HUGE_VAL)};
  for (std::uint32_t v : nodes)
    for (const Points* X : {&X0, &X1}) {
      const Eigen::Array3d x = X->row(v).transpose().array();
      b.lo = b.lo.min(x);
      b.hi = b.hi.max(x);
    }
  b.lo -= margin;
  b.hi += margin;
  return b;
}

// A uniform grid of cells over all boxes: 21 bits per axis, packed into one key.
struct CellGrid {
  Eigen::Array3d origin;
  double size = 1;
  static constexpr int kBits = 21;

  Eigen::Array3i cell(const Eigen::Array3d& x) const {
    return ((x - origin) / size).floor().cast<int>().max(0).min((1 << kBits) - 1);
  }
  static std::uint64_t key(int i, int j, int k) {
    return (static_cast<std::uint64_t>(i) << (2 * kBits)) | (static_cast<std::uint64_t>(j) << kBits) | static_cast<std::uint64_t>(k);
  }
};

CellGrid make_grid(const std::vector<Box>& boxes) {
  CellGrid g;
  Eigen::Array3d lo = Eigen::Array3d::Constant(HUGE_VAL), hi = -lo;
  double mean = 0;
  for (const Box& b : boxes) {
    lo = lo.min(b.lo);
    hi = hi.max(b.hi);
    mean += (b.hi - b.lo).maxCoeff();
  }
  mean /= static_cast<double>(boxes.size());
  g.origin = lo;
  // Cells as large as a typical element, doubled until the elements fill at most 27 cells
  // each on average: one large triangle (a coarse obstacle's face) then spans many small
  // cells instead of making every cell as large as itself.
  const double extent = (hi - lo).maxCoeff();
  if (!std::isfinite(extent) || !std::isfinite(mean)) throw SolverError("self-contact: positions that are not finite");
  g.size = std::max({mean, extent / ((1 << CellGrid::kBits) - 2), 1e-300});
  const double budget = 27.0 * static_cast<double>(boxes.size());
  while (g.size < extent) {  // one cell over everything holds every box once
    double cells = 0;
    for (const Box& b : boxes) cells += ((g.cell(b.hi) - g.cell(b.lo)).cast<double>() + 1).prod();
    if (cells <= budget) break;
    g.size *= 2;
  }
  return g;
}

// Elements in cells: every element's cells sorted by cell then element, and each element's
// lowest cell.
struct CellEntries {
  std::vector<std::pair<std::uint64_t, std::uint32_t>> sorted;
  std::vector<Eigen::Array3i> lowest;
};

CellEntries cell_entries(const CellGrid& g, const std::vector<Box>& boxes) {
  CellEntries c;
  auto& entries = c.sorted;
  for (std::uint32_t e = 0; e < boxes.size(); ++e) {
    const Eigen::Array3i a = g.cell(boxes[e].lo), b = g.cell(boxes[e].hi);
    c.lowest.push_back(a);
    for (int i = a[0]; i <= b[0]; ++i)
      for (int j = a[1]; j <= b[1]; ++j)
        for (int k = a[2]; k <= b[2]; ++k) entries.emplace_back(CellGrid::key(i, j, k), e);
  }
  std::sort(entries.begin(), entries.end());
  return c;
}

// Calls found(e) for every element e of `cells` whose box overlaps `query`, once each: a pair
// is reported only in the cell that holds the lower corner of the two boxes' overlap, which
// is the larger of their lowest cells (cell() is monotone).
template <class Found>
void overlapping(const CellGrid& g, const CellEntries& cells, const std::vector<Box>& boxes, const Box& query, Found&& found) {
  const auto& entries = cells.sorted;
  const Eigen::Array3i a = g.cell(query.lo), b = g.cell(query.hi);
  // A query within one cell meets each element there once: no corner test needed.
  const bool one_cell = (a == b).all();
  for (int i = a[0]; i <= b[0]; ++i)
    for (int j = a[1]; j <= b[1]; ++j)
      for (int k = a[2]; k <= b[2]; ++k) {
        const std::uint64_t key = CellGrid::key(i, j, k);
        auto it = std::lower_bound(entries.begin(), entries.end(), std::make_pair(key, std::uint32_t{0}));
        for (; it != entries.end() && it->first == key; ++it) {
          const Box& other = boxes[it->second];
          if (!query.overlaps(other)) continue;
          if (!one_cell && (a.max(cells.lowest[it->second]) != Eigen::Array3i(i, j, k)).any()) continue;
          found(it->second);
        }
      }
}

}  // namespace

bool SurfaceElements::boxes_meet(const ElementPair& p, const Points& X0, const Points& X1, double margin) {
  if (p.kind == PairKind::point_triangle) {
    const Box point = swept_box(std::array<std::uint32_t, 1>{p.nodes[0]}, X0, X1, 0.0);
    const Box tri = swept_box(std::array<std::uint32_t, 3>{p.nodes[1], p.nodes[2], p.nodes[3]}, X0, X1, margin);
    return point.overlaps(tri);
  }
  Box a = swept_box(std::array<std::uint32_t, 2>{p.nodes[0], p.nodes[1]}, X0, X1, 0.0);
  Box b = swept_box(std::array<std::uint32_t, 2>{p.nodes[2], p.nodes[3]}, X0, X1, 0.0);
  for (Box* x : {&a, &b}) {
    x->lo -= margin / 2;
    x->hi += margin / 2;
  }
  return a.overlaps(b);
}

SurfaceElements::SurfaceElements(const FaceList& faces, std::size_t num_dofs,
                                 const std::vector<std::pair<std::uint32_t, std::uint32_t>>& seam_pairs)
    : node_class_(num_dofs) {
  for (std::size_t f = 0; f < faces.num_faces(); ++f) {
    const std::uint32_t* v = faces.face_begin(f);
    for (std::size_t k = 1; k + 1 < faces.face_size(f); ++k) triangles_.push_back({v[0], v[k], v[k + 1]});
  }
  for (const auto& t : triangles_)
    for (int k = 0; k < 3; ++k) edges_.push_back({std::min(t[k], t[(k + 1) % 3]), std::max(t[k], t[(k + 1) % 3])});
  std::sort(edges_.begin(), edges_.end());
  edges_.erase(std::unique(edges_.begin(), edges_.end()), edges_.end());
  // Seam partners as one node: the smallest DOF of each chain of pairs names the class.
  std::iota(node_class_.begin(), node_class_.end(), 0u);
  auto find = [&](std::uint32_t v) {
    while (node_class_[v] != v) v = node_class_[v] = node_class_[node_class_[v]];
    return v;
  };
  for (const auto& [a, b] : seam_pairs) {
    const std::uint32_t ra = find(a), rb = find(b);
    node_class_[std::max(ra, rb)] = std::min(ra, rb);
  }
  for (std::uint32_t v = 0; v < node_class_.size(); ++v) node_class_[v] = find(v);
}

void SurfaceElements::add_solid(const std::vector<std::uint32_t>& triangles, std::size_t num_vertices, std::string name,
                                double friction) {
  const auto first = static_cast<std::uint32_t>(node_class_.size());
  for (std::uint32_t v : triangles)
    if (v >= num_vertices) throw Error(name + ": a triangle names vertex " + std::to_string(v) + " of " + std::to_string(num_vertices));
  solids_.push_back({first, std::move(name), friction});
  for (std::size_t v = 0; v < num_vertices; ++v) node_class_.push_back(first + static_cast<std::uint32_t>(v));
  std::vector<std::array<std::uint32_t, 2>> edges;
  for (std::size_t k = 0; k + 2 < triangles.size(); k += 3) {
    const std::array<std::uint32_t, 3> t{first + triangles[k], first + triangles[k + 1], first + triangles[k + 2]};
    triangles_.push_back(t);
    for (int i = 0; i < 3; ++i) edges.push_back({std::min(t[i], t[(i + 1) % 3]), std::max(t[i], t[(i + 1) % 3])});
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  edges_.insert(edges_.end(), edges.begin(), edges.end());
}

int SurfaceElements::solid_of(std::uint32_t v) const {
  int k = -1;
  for (std::size_t i = 0; i < solids_.size() && solids_[i].first <= v; ++i) k = static_cast<int>(i);
  return k;
}

std::string SurfaceElements::node_name(std::uint32_t v) const {
  const int k = solid_of(v);
  if (k < 0) return "DOF " + std::to_string(v);
  const Solid& s = solids_[static_cast<std::size_t>(k)];
  return "vertex " + std::to_string(v - s.first) + " of " + s.name;
}

double SurfaceElements::friction(const ElementPair& p, double own) const {
  if (solids_.empty()) return own;
  // A pair holds at most one solid's element, the first or the second.
  const int k = std::max(solid_of(p.nodes[0]), solid_of(p.nodes[3]));
  return k < 0 ? own : solids_[static_cast<std::size_t>(k)].friction;
}

bool SurfaceElements::excluded(const ElementPair& p) const {
  const int split = p.kind == PairKind::point_triangle ? 1 : 2;
  // An element is all the surface's or all one solid's: its first node tells which.
  if (!solids_.empty() && p.nodes[0] >= solids_.front().first && p.nodes[split] >= solids_.front().first) return true;
  for (int i = 0; i < split; ++i)
    for (int j = split; j < 4; ++j)
      if (node_class_[p.nodes[i]] == node_class_[p.nodes[j]]) return true;
  return false;
}

std::vector<ElementPair> SurfaceElements::candidates(const Points& X0, const Points& X1, double margin) const {
  std::vector<ElementPair> out;
  if (triangles_.empty()) return out;
  std::vector<Box> tri_boxes, edge_boxes, point_boxes;
  tri_boxes.reserve(triangles_.size());
  for (const auto& t : triangles_) tri_boxes.push_back(swept_box(t, X0, X1, margin));
  for (const auto& e : edges_) edge_boxes.push_back(swept_box(e, X0, X1, 0.0));
  for (std::uint32_t v = 0; v < node_class_.size(); ++v) point_boxes.push_back(swept_box(std::array<std::uint32_t, 1>{v}, X0, X1, 0.0));
  // Points against triangles (the triangles' boxes carry the whole margin), on cells the size
  // of a triangle's box.
  const CellGrid grid = make_grid(tri_boxes);
  const auto tri_cells = cell_entries(grid, tri_boxes);
  out = contact_detail::collect<ElementPair>(point_boxes.size(), [&](std::size_t i, std::vector<ElementPair>& found) {
    const auto v = static_cast<std::uint32_t>(i);
    overlapping(grid, tri_cells, tri_boxes, point_boxes[v], [&](std::uint32_t t) {
      const ElementPair p{PairKind::point_triangle, {v, triangles_[t][0], triangles_[t][1], triangles_[t][2]}};
      if (!excluded(p)) found.push_back(p);
    });
  });
  // Edges against edges: each box grown by half the margin, each pair once (first < second).
  for (Box& b : edge_boxes) {
    b.lo -= margin / 2;
    b.hi += margin / 2;
  }
  const CellGrid edge_grid = make_grid(edge_boxes);
  const auto edge_cells = cell_entries(edge_grid, edge_boxes);
  const std::vector<ElementPair> edge_pairs =
      contact_detail::collect<ElementPair>(edge_boxes.size(), [&](std::size_t i, std::vector<ElementPair>& found) {
        const auto e = static_cast<std::uint32_t>(i);
        overlapping(edge_grid, edge_cells, edge_boxes, edge_boxes[e], [&](std::uint32_t f) {
          if (f <= e) return;
          const ElementPair p{PairKind::edge_edge, {edges_[e][0], edges_[e][1], edges_[f][0], edges_[f][1]}};
          if (!excluded(p)) found.push_back(p);
        });
      });
  out.insert(out.end(), edge_pairs.begin(), edge_pairs.end());
  return out;
}

}  // namespace malha
