#include "malha/topology/mesh_generators.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <random>

#include "malha/topology/error.hpp"

namespace malha {

namespace {

constexpr double kPi = 3.14159265358979323846;

void require(bool ok, const std::string& what) {
  if (!ok) throw Error("generator: " + what);
}

// Uniform in [lo, hi) from the generator's own stream, so every platform makes the same file
// (std::uniform_real_distribution's algorithm is the library's choice; mt19937's is not).
struct Random {
  std::mt19937 engine;
  explicit Random(unsigned seed) : engine(seed) {}
  double operator()(double lo, double hi) { return lo + (hi - lo) * (static_cast<double>(engine()) / 4294967296.0); }
};

Eigen::MatrixX3d to_matrix(const std::vector<Eigen::Vector3d>& points) {
  Eigen::MatrixX3d out(static_cast<Eigen::Index>(points.size()), 3);
  for (std::size_t i = 0; i < points.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = points[i].transpose();
  return out;
}

}  // namespace

ExportedGrid exported_grid(const GridSpec& spec, bool with_uv) {
  GridSpec unwelded = spec;
  unwelded.seams = SeamTreatment::terzopoulos;  // one vertex per node: the exporter's layout
  const GridSurface g = make_grid(unwelded);
  ExportedGrid out;
  out.node_rows = g.node_rows;
  out.node_cols = g.node_cols;
  const bool sphere = spec.kind == GridKind::sphere;
  // The cells' corners, counter-clockwise from outside (the grid's own order); a sphere's pole
  // cells keep one pole corner.
  std::vector<std::vector<std::size_t>> cells;
  for (int m = 0; m + 1 < g.node_rows; ++m)
    for (int n = 0; n + 1 < g.node_cols; ++n) {
      std::vector<std::size_t> c{g.node(m, n), g.node(m + 1, n), g.node(m + 1, n + 1), g.node(m, n + 1)};
      if (sphere && m == 0) c.erase(c.begin() + 3);
      else if (sphere && m + 2 == g.node_rows) c.erase(c.begin() + 2);
      cells.push_back(std::move(c));
    }
  out.node_vertex.assign(g.num_nodes(), -1);
  std::vector<std::size_t> used;
  for (const auto& c : cells)
    for (std::size_t k : c)
      if (out.node_vertex[k] < 0) out.node_vertex[k] = 0, used.push_back(k);
  std::sort(used.begin(), used.end());
  out.soup.positions.resize(static_cast<Eigen::Index>(used.size()), 3);
  if (with_uv) out.soup.uv.resize(static_cast<Eigen::Index>(used.size()), 2);
  for (std::size_t i = 0; i < used.size(); ++i) {
    const std::size_t k = used[i];
    out.node_vertex[k] = static_cast<long>(i);
    const auto row = static_cast<Eigen::Index>(i);
    out.soup.positions.row(row) = g.positions.row(g.node_vertex[k]);
    if (with_uv) {
      const double m = static_cast<double>(k / static_cast<std::size_t>(g.node_cols));
      const double n = static_cast<double>(k % static_cast<std::size_t>(g.node_cols));
      out.soup.uv.row(row) << m / (g.node_rows - 1), n / (g.node_cols - 1);
    }
  }
  for (const auto& c : cells) {
    std::vector<std::uint32_t> f;
    for (std::size_t k : c) f.push_back(static_cast<std::uint32_t>(out.node_vertex[k]));
    out.soup.add_face(f);
    if (with_uv)
      for (std::uint32_t v : f) out.soup.corner_uv.push_back(static_cast<std::int32_t>(v));
  }
  return out;
}

PolygonSoup irregular_sphere(int rings, double radius, unsigned seed) {
  // Fewer than 4 rings can fan the 3-vertex polar ring onto a much longer one and fold a strip
  // triangle inward; 1000 rings make about 1.3 million vertices.
  require(rings >= 4 && rings <= 1000, "an irregular sphere takes 4 to 1000 rings");
  require(std::isfinite(radius) && radius > 0, "the radius must be a finite number > 0");
  Random rnd(seed);
  const double h = kPi / (rings + 1);
  std::vector<Eigen::Vector3d> points;
  auto point = [&](double theta, double phi) {
    points.emplace_back(radius * std::sin(theta) * std::cos(phi), radius * std::cos(theta), -radius * std::sin(theta) * std::sin(phi));
    return static_cast<std::uint32_t>(points.size() - 1);
  };
  // Each ring's vertices and their angles around the axis, increasing from the ring's phase.
  std::vector<std::vector<std::uint32_t>> ids(static_cast<std::size_t>(rings));
  std::vector<std::vector<double>> angles(static_cast<std::size_t>(rings));
  const std::uint32_t north = point(0, 0);
  for (int k = 0; k < rings; ++k) {
    const double theta = h * (k + 1);
    int count = static_cast<int>(std::lround(2 * kPi * std::sin(theta) / h * rnd(0.75, 1.25)));
    count = std::max(count, 3);
    if (k == 0) count = 3;                              // the north pole's valence
    if (k == rings - 1) count = std::max(count, 11);    // the south pole's
    const double phase = rnd(0, 2 * kPi);
    for (int i = 0; i < count; ++i) {
      const double phi = phase + 2 * kPi * (i + rnd(-0.25, 0.25)) / count;
      angles[static_cast<std::size_t>(k)].push_back(phi);
      ids[static_cast<std::size_t>(k)].push_back(point(theta + h * rnd(-0.15, 0.15), phi));
    }
  }
  const std::uint32_t south = point(kPi, 0);
  PolygonSoup soup;
  const std::vector<std::uint32_t>& first = ids.front();
  for (std::size_t i = 0; i < first.size(); ++i) soup.add_face({north, first[i], first[(i + 1) % first.size()]});
  // The strip between two rings: walk both by angle from a matched pair, always stepping the
  // ring whose next vertex comes first; triangles (a, b, next) face outward as a grid cell's do.
  for (std::size_t k = 0; k + 1 < ids.size(); ++k) {
    const auto &A = ids[k], &B = ids[k + 1];
    const auto &alpha = angles[k], &beta = angles[k + 1];
    auto wrap = [](double a) { return a - 2 * kPi * std::floor(a / (2 * kPi)); };
    std::size_t j0 = 0;
    for (std::size_t j = 1; j < B.size(); ++j)
      if (std::abs(wrap(beta[j] - alpha[0] + kPi) - kPi) < std::abs(wrap(beta[j0] - alpha[0] + kPi) - kPi)) j0 = j;
    const double b0 = alpha[0] + wrap(beta[j0] - alpha[0] + kPi) - kPi;
    auto a_at = [&](std::size_t i) { return i == A.size() ? alpha[0] + 2 * kPi : alpha[0] + wrap(alpha[i] - alpha[0]); };
    auto b_at = [&](std::size_t t) {
      return t == B.size() ? b0 + 2 * kPi : b0 + wrap(beta[(j0 + t) % B.size()] - beta[j0]);
    };
    std::size_t ia = 0, ib = 0;
    while (ia < A.size() || ib < B.size()) {
      const std::uint32_t a = A[ia % A.size()], b = B[(j0 + ib) % B.size()];
      const bool step_b = ia == A.size() || (ib < B.size() && b_at(ib + 1) < a_at(ia + 1));
      if (step_b) soup.add_face({a, b, B[(j0 + ib + 1) % B.size()]}), ++ib;
      else soup.add_face({a, b, A[(ia + 1) % A.size()]}), ++ia;
    }
  }
  const std::vector<std::uint32_t>& last = ids.back();
  for (std::size_t i = 0; i < last.size(); ++i) soup.add_face({last[i], south, last[(i + 1) % last.size()]});
  soup.positions = to_matrix(points);
  return soup;
}

PolygonSoup genus2(int level, double size) {
  // The smoothing costs level^3: level 60 (about 700,000 triangles) takes a few seconds.
  require(level >= 1 && level <= 60, "the genus-2 surface's level must be in [1, 60]");
  require(std::isfinite(size) && size > 0, "the size must be a finite number > 0");
  const int a = level, I = 3 * a, J = 5 * a;
  // The slab's plan: 3 x 5 blocks of a x a cells, the blocks (1, 1) and (1, 3) cut out.
  auto in = [&](int i, int j) {
    if (i < 0 || j < 0 || i >= I || j >= J) return false;
    return !(i / a == 1 && (j / a == 1 || j / a == 3));
  };
  // Lattice points (i, j, k): k = 0 the bottom, k = a the top, 0 < k < a on the walls.
  std::map<std::array<int, 3>, std::uint32_t> index;
  std::vector<Eigen::Vector3d> points;
  auto vertex = [&](int i, int j, int k) {
    auto [it, fresh] = index.try_emplace({i, j, k}, static_cast<std::uint32_t>(points.size()));
    if (fresh) points.emplace_back(i, j, k - 0.5 * a);
    return it->second;
  };
  std::vector<std::array<std::uint32_t, 4>> quads;
  for (int i = 0; i < I; ++i)
    for (int j = 0; j < J; ++j) {
      if (!in(i, j)) continue;
      quads.push_back({vertex(i, j, a), vertex(i + 1, j, a), vertex(i + 1, j + 1, a), vertex(i, j + 1, a)});  // top: +z
      quads.push_back({vertex(i, j, 0), vertex(i, j + 1, 0), vertex(i + 1, j + 1, 0), vertex(i + 1, j, 0)});  // bottom
      // Each edge of the plan's outline, directed with the cell on its left, raises a wall
      // facing away from the cell.
      const std::array<std::array<int, 6>, 4> edges{{{i, j, i + 1, j, i, j - 1},
                                                     {i + 1, j, i + 1, j + 1, i + 1, j},
                                                     {i + 1, j + 1, i, j + 1, i, j + 1},
                                                     {i, j + 1, i, j, i - 1, j}}};
      for (const auto& e : edges) {
        if (in(e[4], e[5])) continue;
        for (int k = 0; k < a; ++k)
          quads.push_back({vertex(e[0], e[1], k), vertex(e[2], e[3], k), vertex(e[2], e[3], k + 1), vertex(e[0], e[1], k + 1)});
      }
    }
  // Taubin smoothing over the quads' edges rounds the slab without shrinking it.
  std::vector<std::vector<std::uint32_t>> neighbours(points.size());
  for (const auto& q : quads)
    for (int c = 0; c < 4; ++c) {
      neighbours[q[c]].push_back(q[(c + 1) % 4]);
      neighbours[q[(c + 1) % 4]].push_back(q[c]);
    }
  for (auto& n : neighbours) {
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
  }
  for (int it = 0; it < 10 * a; ++it)
    for (double factor : {0.5, -0.53}) {
      std::vector<Eigen::Vector3d> moved = points;
      for (std::size_t v = 0; v < points.size(); ++v) {
        Eigen::Vector3d mean = Eigen::Vector3d::Zero();
        for (std::uint32_t w : neighbours[v]) mean += points[w];
        mean /= static_cast<double>(neighbours[v].size());
        moved[v] = points[v] + factor * (mean - points[v]);
      }
      points = std::move(moved);
    }
  PolygonSoup soup;
  for (const auto& q : quads) {  // split along the shorter diagonal
    if ((points[q[0]] - points[q[2]]).norm() <= (points[q[1]] - points[q[3]]).norm()) {
      soup.add_face({q[0], q[1], q[2]});
      soup.add_face({q[0], q[2], q[3]});
    } else {
      soup.add_face({q[1], q[2], q[3]});
      soup.add_face({q[1], q[3], q[0]});
    }
  }
  const double scale = size / 5.0 / a;
  const Eigen::Vector3d centre(1.5 * a, 2.5 * a, 0);
  for (Eigen::Vector3d& p : points) p = (p - centre) * scale;
  soup.positions = to_matrix(points);
  return soup;
}

PolygonSoup quad_sphere(int n, double radius, double triangles, unsigned seed) {
  require(n >= 1 && n <= 300, "the quad sphere's n must be in [1, 300]");  // 540,000 quads
  require(std::isfinite(radius) && radius > 0, "the radius must be a finite number > 0");
  require(triangles >= 0 && triangles <= 1, "the fraction of triangles must be in [0, 1]");  // NaN fails too
  Random rnd(seed);
  std::map<std::array<int, 3>, std::uint32_t> index;
  std::vector<Eigen::Vector3d> points;
  auto vertex = [&](std::array<int, 3> ijk) {
    auto [it, fresh] = index.try_emplace(ijk, static_cast<std::uint32_t>(points.size()));
    if (fresh) {
      // The cube's lattice, evened out along its faces by the tangent, onto the sphere.
      Eigen::Vector3d p;
      for (int d = 0; d < 3; ++d) p[d] = std::tan(kPi / 4 * (2.0 * ijk[static_cast<std::size_t>(d)] / n - 1));
      points.push_back(radius * p.normalized());
    }
    return it->second;
  };
  PolygonSoup soup;
  for (int d = 0; d < 3; ++d)
    for (int side : {0, n}) {
      const int u = (d + 1) % 3, v = (d + 2) % 3;  // (u, v, d) right-handed: u x v = +d
      for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) {
          std::array<std::uint32_t, 4> q;
          const int corners[4][2] = {{a, b}, {a + 1, b}, {a + 1, b + 1}, {a, b + 1}};
          for (int c = 0; c < 4; ++c) {
            std::array<int, 3> ijk{};
            ijk[static_cast<std::size_t>(d)] = side;
            ijk[static_cast<std::size_t>(u)] = corners[c][0];
            ijk[static_cast<std::size_t>(v)] = corners[c][1];
            q[static_cast<std::size_t>(c)] = vertex(ijk);
          }
          if (side == 0) std::swap(q[1], q[3]);  // the face at -d looks the other way
          if (rnd(0, 1) < triangles) {
            const int s = rnd(0, 1) < 0.5 ? 0 : 1;
            soup.add_face({q[s], q[s + 1], q[s + 2]});
            soup.add_face({q[s], q[s + 2], q[(s + 3) % 4]});
          } else {
            soup.add_face({q[0], q[1], q[2], q[3]});
          }
        }
    }
  soup.positions = to_matrix(points);
  return soup;
}

}  // namespace malha
