#include <algorithm>
#include <numeric>

#include "malha/topology/surface.hpp"

#include "malha/topology/error.hpp"

namespace malha {

namespace {

struct Prepared {
  PolygonSoup soup;  // welded, cleaned, oriented
  EdgeTable edges;
  Orientation orientation;
  std::vector<std::uint32_t> file_to_vertex;
  TopologyReport report;
  double weld_tolerance = -1;  // the tolerance the soup was welded at; < 0: not welded
};

Prepared prepare(const PolygonSoup& file_soup, const BuildOptions& options) {
  check_soup_indices(file_soup);
  Prepared p;
  TopologyReport& r = p.report;
  const PolygonSoup* source = &file_soup;
  WeldResult weld;
  if (options.weld_tolerance) {
    const double tol = *options.weld_tolerance < 0 ? default_weld_tolerance(file_soup.positions)
                                                   : *options.weld_tolerance;
    weld = weld_vertices(file_soup, tol);
    p.weld_tolerance = tol;
    r.welded_vertices = weld.merged;
    if (weld.merged > 0) {
      const SeamReport seams = find_seams(file_soup, weld.soup);
      r.seam_edges = seams.edges;
      r.seam_curves = seams.curves;
    }
    p.file_to_vertex = std::move(weld.file_to_vertex);
    source = &weld.soup;
  } else {
    p.file_to_vertex.resize(file_soup.num_vertices());
    std::iota(p.file_to_vertex.begin(), p.file_to_vertex.end(), 0u);
  }
  SoupRepair repair;
  p.soup = clean_soup(*source, repair, &p.edges);
  r.degenerate_faces = repair.degenerate_faces;
  r.repeated_faces = repair.repeated_faces;
  r.collapsed_corners = repair.collapsed_corners;
  p.orientation = orient_faces(p.soup, p.edges);
  r.orientable = p.orientation.orientable;
  r.reoriented_faces = p.orientation.flipped_faces;

  r.vertices = p.soup.num_vertices();
  r.edges = p.edges.num_edges();
  r.faces = p.soup.num_faces();
  r.euler_characteristic = static_cast<long>(r.vertices) - static_cast<long>(r.edges) +
                           static_cast<long>(r.faces);
  std::vector<char> used(r.vertices, 0);
  for (auto v : p.soup.face_vertices) used[v] = 1;
  r.unreferenced_vertices = static_cast<std::size_t>(std::count(used.begin(), used.end(), 0));
  for (std::size_t e = 0; e < p.edges.num_edges(); ++e)
    if (p.edges.valence(e) > 2) ++r.nonmanifold_edges;

  auto say = [&](std::size_t n, const std::string& what, const std::string& example = "") {
    if (n) r.problems.push_back(std::to_string(n) + " " + what + (example.empty() ? "" : ", first " + example));
  };
  auto face_name = [](long f) { return f >= 0 ? "face " + std::to_string(f) + " (0-based, as in the file)" : std::string(); };
  long first_unused = -1;
  for (std::size_t v = 0; v < used.size() && first_unused < 0; ++v)
    if (!used[v]) first_unused = static_cast<long>(v);
  std::string first_nonmanifold;
  for (std::size_t e = 0; e < p.edges.num_edges() && first_nonmanifold.empty(); ++e)
    if (p.edges.valence(e) > 2)
      first_nonmanifold = "edge (" + std::to_string(p.edges.a[e]) + ", " + std::to_string(p.edges.b[e]) + ") with " +
                          std::to_string(p.edges.valence(e)) + " faces";
  const long first_flipped =
      p.orientation.first_flipped_face >= 0 ? static_cast<long>(repair.kept_faces[static_cast<std::size_t>(p.orientation.first_flipped_face)]) : -1;
  if (r.welded_vertices)
    r.problems.push_back("welded " + std::to_string(r.welded_vertices) + " coincident vertices; " +
                         std::to_string(r.seam_edges) + " seam edges in " +
                         std::to_string(r.seam_curves) + " seam curves closed");
  say(r.collapsed_corners, "repeated consecutive face corners collapsed");
  say(r.degenerate_faces, "degenerate faces dropped (fewer than 3 distinct vertices)", face_name(repair.first_degenerate_face));
  say(r.repeated_faces, "repeated faces dropped", face_name(repair.first_repeated_face));
  say(r.unreferenced_vertices, "vertices used by no face", "vertex " + std::to_string(first_unused));
  if (r.orientable) say(r.reoriented_faces, "faces re-oriented to agree with their neighbours", face_name(first_flipped));
  say(r.nonmanifold_edges, "non-manifold edges (more than two faces)", first_nonmanifold);
  if (!r.orientable)
    r.problems.push_back("surface is not orientable: face " +
                         std::to_string(repair.kept_faces[static_cast<std::size_t>(p.orientation.conflict_face)]) +
                         " meets its neighbours with both orientations across edge (" +
                         std::to_string(p.orientation.conflict_edge_a) + ", " +
                         std::to_string(p.orientation.conflict_edge_b) + ")");
  return p;
}

// Counts that need connectivity: components, boundary loops, genus. On the half-edge mesh when
// there is one; from the soup alone for non-orientable surfaces.
void count_from_mesh(const HalfedgeMesh& mesh, TopologyReport& r) {
  VertexData<std::uint32_t> comp;
  // One report describes one mesh: the one built, after its non-manifold vertices were split
  // and its non-manifold edges cut, so that V - E + F, the components, the boundary loops and
  // the genus all fit together (the problems list says what was split and cut).
  r.vertices = mesh.num_vertices();
  r.edges = mesh.num_edges();
  r.faces = mesh.num_faces();
  r.euler_characteristic = static_cast<long>(r.vertices) - static_cast<long>(r.edges) + static_cast<long>(r.faces);
  r.components = mesh.connected_components(comp);
  r.boundary_loops = mesh.boundary_loops().size();
  r.closed = r.boundary_loops == 0 && r.faces > 0;
  r.manifold = r.nonmanifold_edges == 0 && r.nonmanifold_vertices == 0;
  if (!r.manifold || !r.orientable || !r.closed || r.unreferenced_vertices) return;
  // Genus per closed orientable component: chi_c = 2 - 2 g_c.
  std::vector<long> chi(r.components, 0);
  for (Vertex v : mesh.vertices()) chi[comp[v]] += 1;
  for (Edge e : mesh.edges()) chi[comp[mesh.tail(mesh.halfedge(e))]] -= 1;
  for (Face f : mesh.faces()) chi[comp[mesh.tail(mesh.halfedge(f))]] += 1;
  long g = 0;
  for (long c : chi) g += (2 - c) / 2;
  r.genus = g;
}

void count_from_soup(const Prepared& p, TopologyReport& r) {
  std::vector<std::uint32_t> parent(r.vertices);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (std::size_t e = 0; e < p.edges.num_edges(); ++e)
    parent[find(p.edges.a[e])] = find(p.edges.b[e]);
  r.components = 0;
  for (std::uint32_t v = 0; v < r.vertices; ++v) r.components += find(v) == v;
  // Boundary loops: components of the graph of one-face edges.
  std::iota(parent.begin(), parent.end(), 0u);
  std::vector<char> on_boundary(r.vertices, 0);
  for (std::size_t e = 0; e < p.edges.num_edges(); ++e)
    if (p.edges.valence(e) == 1) {
      parent[find(p.edges.a[e])] = find(p.edges.b[e]);
      on_boundary[p.edges.a[e]] = on_boundary[p.edges.b[e]] = 1;
    }
  r.boundary_loops = 0;
  for (std::uint32_t v = 0; v < r.vertices; ++v) r.boundary_loops += on_boundary[v] && find(v) == v;
  r.closed = r.boundary_loops == 0 && r.faces > 0;
  r.manifold = r.nonmanifold_edges == 0;
  r.genus.reset();
}

void note_build(const BuildLog& log, TopologyReport& r) {
  r.nonmanifold_vertices = log.nonmanifold_vertices;
  if (log.nonmanifold_vertices)
    r.problems.push_back(std::to_string(log.nonmanifold_vertices) +
                         " non-manifold vertices (several face fans) split, first vertex " +
                         std::to_string(log.split_vertex_source.front()));
}

}  // namespace

Surface build_surface(const PolygonSoup& soup, const BuildOptions& options) {
  Prepared p = prepare(soup, options);
  if (!p.orientation.orientable) throw TopologyError(p.report.problems.back());
  Surface s;
  BuildLog log;
  s.mesh = HalfedgeMesh::from_soup(p.soup, p.edges, &log);
  s.positions.resize(static_cast<Eigen::Index>(s.mesh.num_vertices()), 3);
  s.positions.topRows(p.soup.positions.rows()) = p.soup.positions;
  for (std::size_t i = 0; i < log.split_vertex_source.size(); ++i)
    s.positions.row(static_cast<Eigen::Index>(p.soup.num_vertices() + i)) =
        p.soup.positions.row(log.split_vertex_source[i]);
  s.file_to_vertex = std::move(p.file_to_vertex);
  s.report = std::move(p.report);
  note_build(log, s.report);
  count_from_mesh(s.mesh, s.report);
  // 1e-9 of the size: far below any weld tolerance, so only seams left open on purpose. A soup
  // welded at that tolerance or more has no such pair left except the vertices the build split
  // off a non-manifold one (then the whole search runs).
  const double coincident = 1e-3 * default_weld_tolerance(s.positions);
  if (!(p.weld_tolerance >= coincident) || !log.split_vertex_source.empty())
    s.seam_pairs = coincident_pairs(s.positions, coincident);
  return s;
}

std::vector<std::pair<std::uint32_t, std::uint32_t>> coincident_pairs(const Eigen::MatrixX3d& points, double tolerance) {
  PolygonSoup pts;
  pts.positions = points;
  const WeldResult w = weld_vertices(pts, tolerance);
  std::vector<long> first(w.soup.num_vertices(), -1);
  std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (std::size_t k = 0; k < w.file_to_vertex.size(); ++k) {
    long& f = first[w.file_to_vertex[k]];
    if (f < 0) f = static_cast<long>(k);
    else pairs.emplace_back(static_cast<std::uint32_t>(f), static_cast<std::uint32_t>(k));
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

TopologyReport diagnose_with_weld_note(const PolygonSoup& soup, const BuildOptions& options) {
  TopologyReport r = diagnose_surface(soup, options);
  BuildOptions other;
  if (!options.weld_tolerance) other.weld_tolerance = -1.0;
  const TopologyReport q = diagnose_surface(soup, other);
  if (q.boundary_loops == r.boundary_loops && q.closed == r.closed && q.genus == r.genus) return r;
  const std::string says = std::to_string(q.boundary_loops) + (q.boundary_loops == 1 ? " boundary loop, " : " boundary loops, ") +
                           (q.closed ? "closed" : "not closed") + (q.genus ? ", genus " + std::to_string(*q.genus) : "");
  if (options.weld_tolerance)
    r.problems.push_back("unwelded, as the file has it: " + says);
  else
    r.problems.push_back("welded as a simulation welds it (the default tolerance): " + says + ", " +
                         std::to_string(q.welded_vertices) + " vertices merged");
  return r;
}

TopologyReport diagnose_surface(const PolygonSoup& soup, const BuildOptions& options) {
  Prepared p = prepare(soup, options);
  if (!p.orientation.orientable) {
    count_from_soup(p, p.report);
    return p.report;
  }
  BuildLog log;
  const HalfedgeMesh mesh = HalfedgeMesh::from_soup(p.soup, p.edges, &log);
  note_build(log, p.report);
  count_from_mesh(mesh, p.report);
  return p.report;
}

}  // namespace malha
