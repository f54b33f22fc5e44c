#include "topology/weld.hpp"

#include <array>
#include <cmath>
#include <cstring>
#include <numeric>
#include <unordered_map>

#include "topology/error.hpp"
#include "topology/soup_analysis.hpp"

namespace malha {

double default_weld_tolerance(const Eigen::MatrixX3d& positions) {
  if (positions.rows() == 0) return 0.0;
  const Eigen::RowVector3d lo = positions.colwise().minCoeff(), hi = positions.colwise().maxCoeff();
  return 1e-6 * (hi - lo).norm();
}

namespace {
constexpr std::uint32_t kUnset = 0xffffffffu;
struct UnionFind {
  std::vector<std::uint32_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  std::uint32_t find(std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  // The smaller index becomes the root, so a cluster's representative is its first vertex.
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (a < b) parent[b] = a; else parent[a] = b;
  }
};

struct CellHash {
  std::size_t operator()(const std::array<std::int64_t, 3>& c) const noexcept {
    // Unsigned: wraps instead of overflowing (the keys may be raw bit patterns).
    const auto u = [](std::int64_t x) { return static_cast<std::uint64_t>(x); };
    return static_cast<std::size_t>(u(c[0]) * 73856093u ^ u(c[1]) * 19349663u ^ u(c[2]) * 83492791u);
  }
};
}  // namespace

WeldResult weld_vertices(const PolygonSoup& soup, double tolerance) {
  if (!(tolerance >= 0.0) || !std::isfinite(tolerance))
    throw Error("weld tolerance must be a finite number >= 0, got " + std::to_string(tolerance));
  const std::size_t nv = soup.num_vertices();
  UnionFind uf(nv);
  // Vertices at exactly the same position first, in one pass: they have the same neighbours,
  // so only the first of them enters the spatial grid. A file with 300,000 vertices on one
  // point is then linear, not a comparison of every pair.
  std::unordered_map<std::array<std::int64_t, 3>, std::uint32_t, CellHash> exact;
  exact.reserve(nv);
  std::vector<char> duplicate(nv, 0);
  for (std::uint32_t v = 0; v < nv; ++v) {
    std::array<std::int64_t, 3> bits;
    for (int k = 0; k < 3; ++k) {
      const double x = soup.positions(v, k) == 0.0 ? 0.0 : soup.positions(v, k);  // -0 is 0
      std::memcpy(&bits[static_cast<std::size_t>(k)], &x, sizeof x);
    }
    const auto [it, fresh] = exact.emplace(bits, v);
    if (!fresh) {
      uf.unite(it->second, v);
      duplicate[v] = 1;
    }
  }
  // Cells of edge `cell` so every pair closer than the tolerance lies in neighbouring cells.
  const double cell = tolerance > 0.0 ? tolerance : 1.0;
  std::unordered_map<std::array<std::int64_t, 3>, std::vector<std::uint32_t>, CellHash> grid;
  grid.reserve(nv);
  const double tol2 = tolerance * tolerance;
  for (std::uint32_t v = 0; v < nv; ++v) {
    if (duplicate[v]) continue;
    const Eigen::RowVector3d p = soup.positions.row(v);
    std::array<std::int64_t, 3> c;
    for (int k = 0; k < 3; ++k) c[static_cast<std::size_t>(k)] = static_cast<std::int64_t>(std::floor(p[k] / cell));
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        for (std::int64_t dz = -1; dz <= 1; ++dz) {
          auto it = grid.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it == grid.end()) continue;
          for (std::uint32_t w : it->second)
            if ((soup.positions.row(w) - p).squaredNorm() <= tol2) uf.unite(v, w);
        }
    grid[c].push_back(v);
  }
  WeldResult r;
  r.file_to_vertex.assign(nv, 0);
  std::vector<std::uint32_t> root_index(nv, kUnset);
  std::uint32_t count = 0;
  for (std::uint32_t v = 0; v < nv; ++v) {
    const std::uint32_t root = uf.find(v);
    if (root_index[root] == kUnset) root_index[root] = count++;
    r.file_to_vertex[v] = root_index[root];
  }
  r.merged = nv - count;
  r.soup.positions.resize(count, 3);
  for (std::uint32_t v = 0; v < nv; ++v)
    if (uf.find(v) == v) r.soup.positions.row(r.file_to_vertex[v]) = soup.positions.row(v);
  r.soup.face_start = soup.face_start;
  r.soup.face_vertices.resize(soup.face_vertices.size());
  for (std::size_t c = 0; c < soup.face_vertices.size(); ++c)
    r.soup.face_vertices[c] = r.file_to_vertex[soup.face_vertices[c]];
  return r;
}

SeamReport find_seams(const PolygonSoup& file_soup, const PolygonSoup& welded_soup) {
  SeamReport s;
  const EdgeTable t = build_edge_table(welded_soup);
  auto file_edge = [&](std::uint32_t c) {
    const std::uint32_t f = t.corner_face[c];
    const std::uint32_t n = c + 1 == file_soup.face_start[f + 1] ? file_soup.face_start[f] : c + 1;
    std::uint32_t a = file_soup.face_vertices[c], b = file_soup.face_vertices[n];
    if (a > b) std::swap(a, b);
    return std::make_pair(a, b);
  };
  UnionFind curves(welded_soup.num_vertices());
  std::vector<char> on_seam(welded_soup.num_vertices(), 0);
  for (std::size_t e = 0; e < t.num_edges(); ++e) {
    if (t.valence(e) < 2 || t.a[e] == t.b[e]) continue;  // a == b: collapsed at a welded pole
    const std::uint32_t* cs = t.corners.data() + t.corner_start[e];
    bool seam = false;
    for (std::size_t i = 1; i < t.valence(e); ++i) seam |= file_edge(cs[i]) != file_edge(cs[0]);
    if (!seam) continue;
    ++s.edges;
    curves.unite(t.a[e], t.b[e]);
    on_seam[t.a[e]] = on_seam[t.b[e]] = 1;
  }
  for (std::uint32_t v = 0; v < on_seam.size(); ++v)
    if (on_seam[v] && curves.find(v) == v) ++s.curves;
  return s;
}

}  // namespace malha
