#include "malha/topology/weld.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <numeric>

#include "malha/topology/error.hpp"
#include "malha/topology/soup_analysis.hpp"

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

// Whether some point of [a0, a1) is within sqrt(tol2) of some point of [b0, b1): the larger
// set is split at its median along its box's longest axis until a pair of boxes is out of reach
// (no), wholly within reach (yes: any pair), or small enough to compare pair by pair. Two dense
// cells whose points are all just out of reach cost O(n log n) this way, not |a| x |b|.
// `comparisons` counts the point distances evaluated.
bool any_within(const Eigen::MatrixX3d& P, std::uint32_t* a0, std::uint32_t* a1, std::uint32_t* b0, std::uint32_t* b1,
                double tol2, std::size_t& comparisons) {
  const auto box = [&](const std::uint32_t* f, const std::uint32_t* l, Eigen::RowVector3d& lo, Eigen::RowVector3d& hi) {
    lo = hi = P.row(*f);
    for (const std::uint32_t* v = f + 1; v != l; ++v) {
      lo = lo.cwiseMin(P.row(*v));
      hi = hi.cwiseMax(P.row(*v));
    }
  };
  Eigen::RowVector3d alo, ahi, blo, bhi;
  box(a0, a1, alo, ahi);
  box(b0, b1, blo, bhi);
  double near2 = 0, far2 = 0;
  for (int k = 0; k < 3; ++k) {
    const double gap = std::max({0.0, alo[k] - bhi[k], blo[k] - ahi[k]});
    const double span = std::max(ahi[k] - blo[k], bhi[k] - alo[k]);
    near2 += gap * gap;
    far2 += span * span;
  }
  if (near2 > tol2) return false;
  if (far2 <= tol2) return true;
  const auto na = static_cast<std::size_t>(a1 - a0), nb = static_cast<std::size_t>(b1 - b0);
  if (na * nb <= 256) {
    for (const std::uint32_t* v = a0; v != a1; ++v)
      for (const std::uint32_t* w = b0; w != b1; ++w) {
        ++comparisons;
        if ((P.row(*v) - P.row(*w)).squaredNorm() <= tol2) return true;
      }
    return false;
  }
  if (nb > na) {  // split the larger set
    std::swap(a0, b0);
    std::swap(a1, b1);
    std::swap(alo, blo);
    std::swap(ahi, bhi);
  }
  int axis = 0;
  (ahi - alo).maxCoeff(&axis);
  std::uint32_t* mid = a0 + (a1 - a0) / 2;
  std::nth_element(a0, mid, a1, [&](std::uint32_t x, std::uint32_t y) { return P(x, axis) < P(y, axis); });
  return any_within(P, a0, mid, b0, b1, tol2, comparisons) || any_within(P, mid, a1, b0, b1, tol2, comparisons);
}

// Lexicographic order and equality of three integers, written out (std::array's call memcmp
// for equality, and the sorts below compare millions of keys).
bool less3(const std::array<std::int64_t, 3>& a, const std::array<std::int64_t, 3>& b) {
  return a[0] != b[0] ? a[0] < b[0] : a[1] != b[1] ? a[1] < b[1] : a[2] < b[2];
}
bool equal3(const std::array<std::int64_t, 3>& a, const std::array<std::int64_t, 3>& b) {
  return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
}

}  // namespace

WeldResult weld_vertices(const PolygonSoup& soup, double tolerance) {
  if (!(tolerance >= 0.0) || !std::isfinite(tolerance))
    throw Error("weld tolerance must be a finite number >= 0, got " + std::to_string(tolerance));
  const std::size_t nv = soup.num_vertices();
  WeldResult r;
  UnionFind uf(nv);
  // Vertices at exactly the same position first, in one pass: they have the same neighbours,
  // so only the first of them enters the spatial grid. A file with 300,000 vertices on one
  // point is then linear, not a comparison of every pair.
  // (Sorted, not hashed: flat arrays keep a million-vertex import fast.)
  std::vector<std::array<std::int64_t, 3>> bits(nv);
  for (std::uint32_t v = 0; v < nv; ++v)
    for (int k = 0; k < 3; ++k) {
      const double x = soup.positions(v, k) == 0.0 ? 0.0 : soup.positions(v, k);  // -0 is 0
      std::memcpy(&bits[v][static_cast<std::size_t>(k)], &x, sizeof x);
    }
  std::vector<std::uint32_t> order(nv);
  std::iota(order.begin(), order.end(), 0u);
  std::sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return equal3(bits[a], bits[b]) ? a < b : less3(bits[a], bits[b]); });
  std::vector<char> duplicate(nv, 0);
  for (std::size_t i = 1; i < nv; ++i)
    if (equal3(bits[order[i]], bits[order[i - 1]])) {
      uf.unite(order[i - 1], order[i]);
      duplicate[order[i]] = 1;
    }
  bits.clear();
  bits.shrink_to_fit();
  // The rest on a grid of cells of side tolerance / sqrt(3): the points of one cell are all
  // within the tolerance of each other (a cell's diagonal is the tolerance), so each cell is
  // one cluster at once, and only cells up to two apart can hold a close pair. A pair of cells
  // is looked at only while their clusters are apart and their boxes within reach, and then only
  // whether one close pair exists (any_within): a cloud of 300,000 jittered points is linear, and
  // two dense cells all just out of reach are n log n, not quadratic.
  const double tol2 = tolerance * tolerance;
  if (tolerance > 0.0) {
    const double side = tolerance / std::sqrt(3.0);
    constexpr double kFar = 4.0e18;  // cell indices beyond this are clamped (and not trusted)
    using Cell = std::array<std::int64_t, 3>;
    // Each point's cell, then the points sorted by cell: a cell is a run of `sorted`.
    std::vector<Cell> cell_of(nv);
    std::vector<char> clamped_point(nv, 0);
    std::vector<std::uint32_t> sorted;
    sorted.reserve(nv);
    for (std::uint32_t v = 0; v < nv; ++v) {
      if (duplicate[v]) continue;
      for (int k = 0; k < 3; ++k) {
        double i = std::floor(soup.positions(v, k) / side);
        if (!(std::abs(i) <= kFar)) {
          i = i > 0 ? kFar : -kFar;
          clamped_point[v] = 1;
        }
        cell_of[v][static_cast<std::size_t>(k)] = static_cast<std::int64_t>(i);
      }
      sorted.push_back(v);
    }
    std::sort(sorted.begin(), sorted.end(), [&](std::uint32_t a, std::uint32_t b) {
      return equal3(cell_of[a], cell_of[b]) ? a < b : less3(cell_of[a], cell_of[b]);
    });
    struct Members {
      std::uint32_t* first;
      std::uint32_t* last;
      bool exact = true;  // no clamped coordinate: every member is within the tolerance of every other
      std::uint32_t front() const { return *first; }
    };
    std::vector<Cell> cells;
    std::vector<Members> members;
    for (std::size_t i = 0; i < sorted.size();) {
      std::size_t j = i;
      Members m{sorted.data() + i, sorted.data() + i, true};
      while (j < sorted.size() && equal3(cell_of[sorted[j]], cell_of[sorted[i]])) m.exact = m.exact && !clamped_point[sorted[j++]];
      m.last = sorted.data() + j;
      cells.push_back(cell_of[sorted[i]]);
      members.push_back(m);
      i = j;
    }
    cell_of.clear();
    cell_of.shrink_to_fit();
    auto close = [&](std::uint32_t a, std::uint32_t b) {
      return (soup.positions.row(a) - soup.positions.row(b)).squaredNorm() <= tol2;
    };
    // Two exact cells are each one cluster: one close pair joins them (any_within); a clamped
    // cell's members are compared one by one.
    std::vector<std::uint32_t> scratch_a, scratch_b;
    auto join_if_close = [&](const Members& a, const Members& b) {
      if (a.exact && b.exact) {
        scratch_a.assign(a.first, a.last);
        scratch_b.assign(b.first, b.last);
        if (any_within(soup.positions, scratch_a.data(), scratch_a.data() + scratch_a.size(), scratch_b.data(),
                       scratch_b.data() + scratch_b.size(), tol2, r.comparisons))
          uf.unite(a.front(), b.front());
        return;
      }
      for (const std::uint32_t* v = a.first; v != a.last; ++v)
        for (const std::uint32_t* w = b.first; w != b.last; ++w) {
          ++r.comparisons;
          if (close(*v, *w)) uf.unite(*v, *w);
        }
    };
    for (const Members& m : members) {
      if (m.exact) {
        for (const std::uint32_t* v = m.first; v != m.last; ++v) uf.unite(m.front(), *v);
      } else {
        for (const std::uint32_t* v = m.first; v != m.last; ++v)
          for (const std::uint32_t* w = v + 1; w != m.last; ++w)
            if (++r.comparisons, close(*v, *w)) uf.unite(*v, *w);
      }
    }
    // Pairs of cells up to two apart: for each offset o (once per pair: o > 0 in lexicographic
    // order) the cells c + o come in the sorted order of the cells c, so one merge walk per
    // offset finds every pair, reading the cells in order (a million-vertex import spent most
    // of its time in hash lookups at random places before).
    for (std::int64_t dx = 0; dx <= 2; ++dx)
      for (std::int64_t dy = -2; dy <= 2; ++dy)
        for (std::int64_t dz = -2; dz <= 2; ++dz) {
          if (!(dx > 0 || (dx == 0 && (dy > 0 || (dy == 0 && dz > 0))))) continue;
          // The gap between two such cells' boxes: more than the tolerance, and no pair is close.
          double gap2 = 0;
          for (const std::int64_t o : {dx, dy, dz}) {
            const double g = (static_cast<double>(std::abs(o)) - 1.0) * side;
            if (g > 0) gap2 += g * g;
          }
          std::size_t j = 0;
          for (std::size_t ci = 0; ci < cells.size() && j < cells.size(); ++ci) {
            const Cell target = {cells[ci][0] + dx, cells[ci][1] + dy, cells[ci][2] + dz};
            while (j < cells.size() && less3(cells[j], target)) ++j;
            if (j == cells.size() || !equal3(cells[j], target)) continue;
            const Members &m = members[ci], &other = members[j];
            const bool exact_pair = m.exact && other.exact;
            if (exact_pair && gap2 > tol2) continue;
            if (exact_pair && uf.find(m.front()) == uf.find(other.front())) continue;
            join_if_close(m, other);
          }
        }
  }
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
