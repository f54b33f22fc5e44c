#include "malha/topology/grid.hpp"

#include <algorithm>
#include <cmath>

#include "malha/topology/error.hpp"
#include "malha/topology/surface.hpp"

namespace malha {

namespace {
void require(bool ok, const std::string& what) {
  if (!ok) throw Error("grid: " + what);
}
}  // namespace

GridSurface make_grid(const GridSpec& spec) {
  constexpr double pi = 3.14159265358979323846;
  const int M = spec.rows, N = spec.cols;
  GridSurface g;
  g.spec = spec;
  // Which node each node coincides with when welded (its canonical node), and its position.
  bool close_rows = false, close_cols = false;
  switch (spec.kind) {
    case GridKind::plane:
      require(M >= 2 && N >= 2, "a plane needs at least 2 x 2 nodes");
      require(spec.width > 0 && spec.length > 0, "plane width and length must be > 0");
      g.node_rows = M;
      g.node_cols = N;
      g.h1 = spec.length / (M - 1);
      g.h2 = spec.width / (N - 1);
      break;
    case GridKind::cylinder:
      require(M >= 2 && N >= 3, "a cylinder needs at least 2 rows and 3 columns");
      require(spec.radius > 0 && spec.height > 0, "cylinder radius and height must be > 0");
      g.node_rows = M;
      g.node_cols = N + 1;
      close_cols = true;
      g.h1 = spec.height / (M - 1);
      g.h2 = 2 * pi * spec.radius / N;
      break;
    case GridKind::sphere:
      require(M >= 3 && N >= 4 && N % 2 == 0,
              "a sphere needs at least 3 rows and an even number (>= 4) of columns");
      require(spec.radius > 0, "sphere radius must be > 0");
      g.node_rows = M;
      g.node_cols = N + 1;
      close_cols = true;
      g.h1 = pi * spec.radius / (M - 1);
      g.h2 = 2 * pi * spec.radius / N;
      break;
    case GridKind::torus:
      require(M >= 3 && N >= 3, "a torus needs at least 3 x 3 nodes");
      require(spec.radius > spec.tube && spec.tube > 0, "torus needs radius > tube > 0");
      g.node_rows = M + 1;
      g.node_cols = N + 1;
      close_rows = close_cols = true;
      g.h1 = 2 * pi * spec.tube / M;
      g.h2 = 2 * pi * spec.radius / N;
      break;
  }
  const bool welded = spec.seams == SeamTreatment::welded;
  const std::size_t nn = static_cast<std::size_t>(g.node_rows) * g.node_cols;
  std::vector<std::size_t> canonical(nn);
  std::vector<Eigen::Vector3d> node_pos(nn);
  for (int m = 0; m < g.node_rows; ++m)
    for (int n = 0; n < g.node_cols; ++n) {
      const std::size_t k = g.node(m, n);
      int cm = m, cn = n;
      if (close_rows && m == g.node_rows - 1) cm = 0;
      if (close_cols && n == g.node_cols - 1) cn = 0;
      if (spec.kind == GridKind::sphere && (m == 0 || m == g.node_rows - 1)) cn = 0;
      canonical[k] = g.node(cm, cn);
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      switch (spec.kind) {
        case GridKind::plane:  // normal +y: d/da1 (z) x d/da2 (x)
          p = {n * g.h2 - spec.width / 2, 0.0, m * g.h1 - spec.length / 2};
          break;
        case GridKind::cylinder: {  // axis y, normal outward
          const double th = 2 * pi * (cn) / N;
          p = {spec.radius * std::cos(th), m * g.h1 - spec.height / 2, spec.radius * std::sin(th)};
          break;
        }
        case GridKind::sphere: {  // row 0 is the north pole (+y); normal outward
          const double th = pi * m / (M - 1), ph = 2 * pi * (cn) / N;
          const double s = (m == 0 || m == M - 1) ? 0.0 : std::sin(th);
          const double c = m == 0 ? 1.0 : (m == M - 1 ? -1.0 : std::cos(th));
          p = {spec.radius * s * std::cos(ph), spec.radius * c, -spec.radius * s * std::sin(ph)};
          break;
        }
        case GridKind::torus: {  // tube angle u (rows), ring angle v (columns); normal outward
          const double u = 2 * pi * cm / M, v = 2 * pi * cn / N;
          const double rr = spec.radius + spec.tube * std::cos(u);
          p = {rr * std::cos(v), spec.tube * std::sin(u), rr * std::sin(v)};
          break;
        }
      }
      node_pos[k] = p;
    }
  // Vertices: one per canonical node when welded, one per node otherwise.
  g.node_vertex.assign(nn, 0);
  g.node_is_quadrature.assign(nn, 1);
  std::uint32_t nv = 0;
  for (std::size_t k = 0; k < nn; ++k) {
    if (!welded || canonical[k] == k) {
      g.node_vertex[k] = nv++;
      g.vertex_node.push_back(static_cast<std::uint32_t>(k));
    } else {
      g.node_vertex[k] = g.node_vertex[canonical[k]];
    }
  }
  for (std::size_t k = 0; k < nn; ++k)
    if (g.node_vertex[k] != g.node_vertex[canonical[k]]) g.seam_pairs.emplace_back(g.node_vertex[canonical[k]], g.node_vertex[k]);
  std::sort(g.seam_pairs.begin(), g.seam_pairs.end());
  g.seam_pairs.erase(std::unique(g.seam_pairs.begin(), g.seam_pairs.end()), g.seam_pairs.end());
  if (welded)
    for (int m = 0; m < g.node_rows; ++m)
      for (int n = 0; n < g.node_cols; ++n)
        if ((close_rows && m == g.node_rows - 1) || (close_cols && n == g.node_cols - 1))
          g.node_is_quadrature[g.node(m, n)] = 0;
  g.soup.positions.resize(nv, 3);
  for (std::uint32_t v = 0; v < nv; ++v) g.soup.positions.row(v) = node_pos[g.vertex_node[v]];
  for (int m = 0; m + 1 < g.node_rows; ++m)
    for (int n = 0; n + 1 < g.node_cols; ++n)
      g.soup.add_face({g.node_vertex[g.node(m, n)], g.node_vertex[g.node(m + 1, n)],
                       g.node_vertex[g.node(m + 1, n + 1)], g.node_vertex[g.node(m, n + 1)]});
  // The generator's soup has exactly the vertices above (no welding): building keeps numbering.
  Surface s = build_surface(g.soup);
  g.soup = PolygonSoup{};
  g.soup.positions = s.positions;
  for (Face f : s.mesh.faces()) {
    std::vector<std::uint32_t> vs;
    for (Vertex v : s.mesh.vertices(f)) vs.push_back(v.idx());
    g.soup.add_face(vs);
  }
  g.mesh = std::move(s.mesh);
  g.positions = std::move(s.positions);
  return g;
}

}  // namespace malha
